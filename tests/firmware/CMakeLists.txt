# firmware logic on the host, against a fake board (label firmware)
cathlab_test(firmware_tests
  counter_test.cpp debounce_test.cpp bench_encoder_test.cpp app_test.cpp fake_board.cpp
  LIBS cathlab_fw_logic LABELS firmware)
cathlab_warnings(firmware_tests)
