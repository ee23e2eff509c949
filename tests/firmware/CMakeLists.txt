# firmware logic on the host, against a fake board, and the real target's pin map (label firmware)
find_package(nlohmann_json REQUIRED)
cathlab_test(firmware_tests
  counter_test.cpp debounce_test.cpp bench_encoder_test.cpp spsc_test.cpp app_test.cpp pinmap_test.cpp
  time_extend_test.cpp
  fake_board.cpp
  LIBS cathlab_fw_logic nlohmann_json::nlohmann_json LABELS firmware)
cathlab_warnings(firmware_tests)

# the App on the host_sim board (what the simulated rig runs); its own executable, since
# cathlab_fw_sim and fake_board.cpp both implement board.h
cathlab_test(firmware_sim_tests sim_board_test.cpp LIBS cathlab_fw_sim LABELS firmware)

# the host's default port settings against the F411 board's USART1 configuration: the board's
# usart_config.h with the host's generated copy of the same pin map (cathlab_rig's cathlab_box/)
cathlab_test(firmware_box_uart_tests box_uart_test.cpp LIBS cathlab_rig LABELS firmware)
target_include_directories(firmware_box_uart_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/boards/cathlab_f411)
cathlab_warnings(firmware_box_uart_tests)

# end-to-end bench test: the qemu image through a pty (needs the cross-built image and qemu)
find_program(CATHLAB_QEMU_SYSTEM_ARM qemu-system-arm)
if(TARGET cathlab_firmware AND CATHLAB_QEMU_SYSTEM_ARM)
  # one ctest entry (not discovered per case) so that it can carry its own timeout
  add_executable(firmware_bench_tests qemu_bench_test.cpp)
  # the host's real serial code: PosixPort + rig::Link, as the app talks to the box
  target_link_libraries(firmware_bench_tests PRIVATE cathlab_rig cathlab_fw_qemu cathlab_shared GTest::gtest GTest::gtest_main)
  # bench_info.h: what the bench board reports, checked against the DeviceInfo the host receives
  target_include_directories(firmware_bench_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/boards/qemu_netduino2)
  set_target_properties(firmware_bench_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  cathlab_warnings(firmware_bench_tests)
  target_compile_definitions(firmware_bench_tests PRIVATE
    QEMU_SYSTEM_ARM="${CATHLAB_QEMU_SYSTEM_ARM}"
    CATHLAB_QEMU_IMAGE="${CATHLAB_FIRMWARE_DIR}/qemu_netduino2.elf")
  add_dependencies(firmware_bench_tests cathlab_firmware)
  add_test(NAME firmware.qemu_bench COMMAND firmware_bench_tests)
  # the timeout is a hang guard only: pass and fail come from the frames' content and device time
  set_tests_properties(firmware.qemu_bench PROPERTIES LABELS firmware TIMEOUT 900)

  # `cathlab rig emulate` end to end: the program with its default image, read by the host's link
  cathlab_test(firmware_emulate_tests rig_emulate_test.cpp LIBS cathlab_rig cathlab_fw_qemu LABELS firmware)
  cathlab_warnings(firmware_emulate_tests)
  target_include_directories(firmware_emulate_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/boards/qemu_netduino2)
  target_compile_definitions(firmware_emulate_tests PRIVATE QEMU_SYSTEM_ARM="${CATHLAB_QEMU_SYSTEM_ARM}"
                             CATHLAB_PROGRAM="$<TARGET_FILE:cathlab>")
  add_dependencies(firmware_emulate_tests cathlab cathlab_firmware)
elseif(CATHLAB_FIRMWARE)
  message(STATUS "firmware: qemu bench test skipped (no cross-built image or no qemu-system-arm)")
endif()
