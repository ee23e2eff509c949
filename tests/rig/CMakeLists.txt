cathlab_test(rig_tests
  spsc_queue_test.cpp port_test.cpp link_test.cpp rig_state_test.cpp
  calibration_test.cpp calibration_io_test.cpp motion_test.cpp recording_test.cpp status_text_test.cpp
  index_check_test.cpp calibration_pass_test.cpp
  LIBS cathlab_rig LABELS rig)
