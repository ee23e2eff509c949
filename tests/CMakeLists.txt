# GoogleTest suites, one folder per area, one <module>_test.cpp per module
cathlab_add_subdirectories()
