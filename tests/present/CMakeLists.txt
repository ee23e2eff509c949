find_package(SDL2 REQUIRED)
cathlab_test(present_tests presenter_test.cpp LIBS cathlab_present SDL2::SDL2 LABELS render)
