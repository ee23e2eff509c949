# cathlab_rig: the host side of the rig wire — byte ports (libserialport, POSIX tty/pty), the
# link (handshake, reader thread, reconnect, statistics), calibration, the simulated rig,
# recordings. No SDL, no physics. The simulated rig runs the firmware's App on its host board
# (cathlab_fw_sim: only that board's header, board.h and the App are seen from here).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(cathlab_rig STATIC
  src/port_posix.cpp
  src/port_serial.cpp
  src/port_open.cpp
  src/pty.cpp
  src/link.cpp
  src/rig_state.cpp
  src/rig_input.cpp
  src/calibration.cpp
  src/calibration_io.cpp
  src/calibration_pass.cpp
  src/index_check.cpp
  src/sim_rig.cpp
  src/motion.cpp
  src/recording.cpp
  src/status_text.cpp)
target_include_directories(cathlab_rig PUBLIC include PRIVATE src)
target_link_libraries(cathlab_rig PUBLIC cathlab_shared Threads::Threads
                      PRIVATE cathlab_fw_sim PkgConfig::LIBSERIALPORT nlohmann_json::nlohmann_json)
cathlab_warnings(cathlab_rig)

# the box's defaults (baud rate, encoders, mechanics) from the same pin map and mechanics the
# firmware is built from, so a host at its defaults talks to a box built from this repository
set(_box_json ${PROJECT_SOURCE_DIR}/firmware/boards/cathlab_f411/pinmap.json)
set(_box_mech ${PROJECT_SOURCE_DIR}/hw-schematics/mechanics.json)
set(_box_hdr ${CMAKE_CURRENT_BINARY_DIR}/gen/cathlab_box/pinmap.h)
add_custom_command(OUTPUT ${_box_hdr}
  COMMAND ${CMAKE_COMMAND} -DIN=${_box_json} -DMECH=${_box_mech} -DOUT=${_box_hdr}
          -P ${PROJECT_SOURCE_DIR}/cmake/gen_pinmap.cmake
  DEPENDS ${_box_json} ${_box_mech} ${PROJECT_SOURCE_DIR}/cmake/gen_pinmap.cmake
  COMMENT "box defaults: pinmap.json + mechanics.json -> cathlab_box/pinmap.h")
target_sources(cathlab_rig PRIVATE ${_box_hdr})
target_include_directories(cathlab_rig PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen)
