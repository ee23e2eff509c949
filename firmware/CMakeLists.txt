# firmware: the portable logic built for the host (unit-tested in tests/firmware against a fake
# board), and — with CATHLAB_FIRMWARE=ON and arm-none-eabi-gcc found — both board images built as
# an external project with the cross toolchain (firmware/mcu/CMakeLists.txt).

set(CATHLAB_FW_LOGIC_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/logic/src/app.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/logic/src/command.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/logic/src/frame.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/logic/src/bench_encoder.cpp)

# host build of the logic: same sources and the same restrictions as on the MCU
add_library(cathlab_fw_logic STATIC ${CATHLAB_FW_LOGIC_SOURCES})
target_include_directories(cathlab_fw_logic PUBLIC logic/include)
target_link_libraries(cathlab_fw_logic PUBLIC cathlab_shared)
target_compile_definitions(cathlab_fw_logic PUBLIC CATHLAB_FW_VERSION="${PROJECT_VERSION}")
target_compile_options(cathlab_fw_logic PRIVATE -fno-exceptions -fno-rtti)
cathlab_warnings(cathlab_fw_logic)
# the App on a simulated board, for the host's simulated rig
add_subdirectory(boards/host_sim)
# the bench box (qemu + the netduino2 image) as a host process: cathlab rig emulate, the bench test
add_subdirectory(boards/qemu_netduino2/host)

if(NOT CATHLAB_FIRMWARE)
  return()
endif()
find_program(CATHLAB_ARM_GCC arm-none-eabi-gcc)
if(NOT CATHLAB_ARM_GCC)
  message(WARNING "CATHLAB_FIRMWARE is ON but arm-none-eabi-gcc was not found: firmware images skipped")
  return()
endif()

# the MCU's nanopb runtime: the Debian source package of exactly the installed generator's
# version, unpacked by tools/setup into .deps/ (never committed)
execute_process(COMMAND dpkg-query -W "-f=\${Version}" nanopb
                OUTPUT_VARIABLE _nanopb_deb_version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
string(REGEX REPLACE "-[^-]*$" "" _nanopb_upstream "${_nanopb_deb_version}")
set(CATHLAB_NANOPB_SRC ${PROJECT_SOURCE_DIR}/.deps/nanopb-${_nanopb_upstream} CACHE PATH
    "nanopb runtime sources for the MCU (tools/setup fetches them)")
if(NOT EXISTS ${CATHLAB_NANOPB_SRC}/pb_encode.c)
  message(FATAL_ERROR "firmware: nanopb ${_nanopb_upstream} sources not found in ${CATHLAB_NANOPB_SRC}; "
                      "run tools/setup (it fetches them with apt-get source), or configure with -DCATHLAB_FIRMWARE=OFF")
endif()

include(ExternalProject)
ExternalProject_Add(cathlab_firmware
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/mcu
  BINARY_DIR ${CMAKE_BINARY_DIR}/firmware-mcu
  CMAKE_ARGS
    -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/arm-none-eabi.cmake
    -DCMAKE_BUILD_TYPE=MinSizeRel
    -DCATHLAB_ROOT=${PROJECT_SOURCE_DIR}
    -DCATHLAB_NANOPB_SRC=${CATHLAB_NANOPB_SRC}
    -DCATHLAB_FW_VERSION=${PROJECT_VERSION}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  USES_TERMINAL_BUILD ON)
# where tests find the images
set(CATHLAB_FIRMWARE_DIR ${CMAKE_BINARY_DIR}/firmware-mcu CACHE INTERNAL "")
