# the firmware images, cross-built with cmake/arm-none-eabi.cmake as an external project of the
# main build (firmware/CMakeLists.txt). One executable per board folder, each from the same
# portable logic, the shared wire code, the generated nanopb messages and the nanopb runtime of
# the generator's exact version (Debian source, unpacked into .deps/ by tools/setup).
# After linking: .bin, a size line checked against the board's budget, and the worst stack
# users from -fstack-usage (report_size.cmake).
cmake_minimum_required(VERSION 3.25)
project(cathlab_firmware C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_EXECUTABLE_SUFFIX .elf)

set(ROOT ${CATHLAB_ROOT})
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(${ROOT}/cmake/nanopb.cmake)
cathlab_nanopb_generate(RIG_PB_SRCS ${CMAKE_BINARY_DIR}/gen ${ROOT}/proto/rig.proto)

set(COMMON_FLAGS -Os -g -ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su -Wall -Wextra)
set(CXX_FLAGS -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit)
set(FW_SOURCES
  ${ROOT}/firmware/logic/src/app.cpp
  ${ROOT}/firmware/logic/src/command.cpp
  ${ROOT}/firmware/logic/src/frame.cpp
  ${ROOT}/firmware/logic/src/bench_encoder.cpp
  ${ROOT}/shared/src/crc32.cpp
  ${ROOT}/shared/src/cobs.cpp
  ${ROOT}/shared/src/framing.cpp
  ${ROOT}/shared/src/codec.cpp
  ${ROOT}/firmware/boards/cortex_m/startup.cpp
  ${RIG_PB_SRCS}
  ${CATHLAB_NANOPB_SRC}/pb_common.c
  ${CATHLAB_NANOPB_SRC}/pb_encode.c
  ${CATHLAB_NANOPB_SRC}/pb_decode.c)

# cathlab_board(NAME folder CPU flags... FLASH_BUDGET bytes RAM_BUDGET bytes [SOURCES ...] [PINMAP json])
function(cathlab_board name)
  cmake_parse_arguments(B "" "FOLDER;FLASH_BUDGET;RAM_BUDGET;PINMAP;STACK_ROOTS" "CPU;SOURCES" ${ARGN})
  set(dir ${ROOT}/firmware/boards/${B_FOLDER})
  add_executable(${name} ${FW_SOURCES} ${B_SOURCES})
  target_include_directories(${name} PRIVATE ${ROOT}/firmware/logic/include ${ROOT}/shared/include
                             ${CMAKE_BINARY_DIR}/gen ${CATHLAB_NANOPB_SRC} ${ROOT}/firmware/boards/cortex_m ${dir}
                             ${CMAKE_BINARY_DIR}/${name}-gen)
  target_compile_definitions(${name} PRIVATE CATHLAB_FW_VERSION="${CATHLAB_FW_VERSION}")
  target_compile_options(${name} PRIVATE ${B_CPU} ${COMMON_FLAGS} $<$<COMPILE_LANGUAGE:CXX>:${CXX_FLAGS}>)
  target_link_options(${name} PRIVATE ${B_CPU} --specs=nano.specs --specs=nosys.specs -nostartfiles
                      -Wl,--gc-sections -Wl,-Map=${name}.map -Wl,--print-memory-usage
                      -L${ROOT}/firmware/boards/cortex_m -T${dir}/linker.ld)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS "${dir}/linker.ld;${ROOT}/firmware/boards/cortex_m/linker_common.ld")
  if(B_PINMAP)
    # the board's one pin map -> constexpr header
    set(hdr ${CMAKE_BINARY_DIR}/${name}-gen/pinmap.h)
    add_custom_command(OUTPUT ${hdr}
      COMMAND ${CMAKE_COMMAND} -DIN=${B_PINMAP} -DMECH=${ROOT}/hw-schematics/mechanics.json -DOUT=${hdr}
              -P ${ROOT}/cmake/gen_pinmap.cmake
      DEPENDS ${B_PINMAP} ${ROOT}/hw-schematics/mechanics.json ${ROOT}/cmake/gen_pinmap.cmake
      COMMENT "pinmap: ${B_PINMAP} -> pinmap.h")
    target_sources(${name} PRIVATE ${hdr})
  endif()
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> ${name}.bin
    COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:${name}> -DSIZE=${CMAKE_SIZE} -DNAME=${name}
            -DFLASH_BUDGET=${B_FLASH_BUDGET} -DRAM_BUDGET=${B_RAM_BUDGET} -DSU_DIR=${CMAKE_BINARY_DIR}/CMakeFiles/${name}.dir
            -P ${CMAKE_CURRENT_SOURCE_DIR}/report_size.cmake
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stack_report.py ${CMAKE_BINARY_DIR}/CMakeFiles/${name}.dir
            --roots ${B_STACK_ROOTS} --indirect Handler=tick_trampoline,pb_write=buf_write,pb_read=buf_read --recursion 2
    VERBATIM)
endfunction()

# the trainer box: STM32F411 (Cortex-M4; no floating point in the firmware, so soft-float ABI)
cathlab_board(cathlab_f411 FOLDER cathlab_f411
  CPU -mcpu=cortex-m4 -mthumb -mfloat-abi=soft
  SOURCES ${ROOT}/firmware/boards/cathlab_f411/board.cpp
  PINMAP ${ROOT}/firmware/boards/cathlab_f411/pinmap.json
  STACK_ROOTS main,DMA2_Stream7_IRQHandler,USART1_IRQHandler,TIM3_IRQHandler
  FLASH_BUDGET 32768 RAM_BUDGET 8192)

# the bench target: STM32F205 as qemu's netduino2 emulates it (Cortex-M3)
cathlab_board(qemu_netduino2 FOLDER qemu_netduino2
  CPU -mcpu=cortex-m3 -mthumb
  SOURCES ${ROOT}/firmware/boards/qemu_netduino2/board.cpp
  STACK_ROOTS main,USART1_IRQHandler,SysTick_Handler
  FLASH_BUDGET 65536 RAM_BUDGET 16384)
