# navigation files: the catheter library and move scripts
cathlab_test(navio_tests catheter_json_test.cpp script_test.cpp LIBS cathlab_navio LABELS nav)
