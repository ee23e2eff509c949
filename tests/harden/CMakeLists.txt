# hardening tests (label harden): random-manipulation properties of the navigation engine, the
# soak of the host path against the simulated rig (CI-sized), unplug / replug cycles
if(TARGET cathlab_nav)
  cathlab_test(harden_tests nav_property_test.cpp LIBS cathlab_nav cathlab_vessel LABELS harden)
  target_include_directories(harden_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/nav)
  cathlab_warnings(harden_tests)
endif()
if(TARGET cathlab_soak)
  cathlab_test(harden_soak_tests app_soak_test.cpp wire_soak_test.cpp LIBS cathlab_soak LABELS harden)
  cathlab_warnings(harden_soak_tests)
endif()
# regressions of the fuzz findings
if(TARGET cathlab_rig AND TARGET cathlab_rodio)
  cathlab_test(harden_input_tests input_regression_test.cpp LIBS cathlab_rig cathlab_rodio cathlab_vesselio LABELS harden)
  cathlab_warnings(harden_input_tests)
endif()
cathlab_test(harden_fw_tests fw_regression_test.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/fake_board.cpp
             LIBS cathlab_fw_logic LABELS harden)
target_include_directories(harden_fw_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
