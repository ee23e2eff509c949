# fuzz targets (label fuzz). One source per target defines LLVMFuzzerTestOneInput.
#  - CATHLAB_FUZZ=ON (clang, own build dir build-fuzz, see tools/run fuzz): libFuzzer binaries
#    build-fuzz/fuzz/fuzz_<target>, libraries instrumented with -fsanitize=fuzzer-no-link.
#  - normal and sanitizer builds: the same entry points linked with replay_main.cpp, one ctest
#    per target replaying its committed corpus tests/fuzz/corpus/<target>/ (seeds and every
#    input that once crashed), so a fixed bug stays fixed without libFuzzer.

set(CATHLAB_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(cathlab_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  foreach(lib ${F_LIBS})
    if(NOT TARGET ${lib})
      message(STATUS "fuzz: ${name} skipped (no ${lib} in this tree)")
      return()
    endif()
  endforeach()
  if(CATHLAB_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${F_SOURCES})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    set_property(GLOBAL APPEND PROPERTY CATHLAB_FUZZ_TARGETS ${exe})
  else()
    set(exe fuzz_replay_${name})
    add_executable(${exe} ${F_SOURCES} replay_main.cpp)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    add_test(NAME fuzz.${name}.corpus COMMAND ${exe} ${CATHLAB_FUZZ_CORPUS}/${name})
    set_tests_properties(fuzz.${name}.corpus PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
  cathlab_warnings(${exe})
endfunction()

cathlab_fuzz_target(frame SOURCES frame_fuzz.cpp LIBS cathlab_shared)
cathlab_fuzz_target(fw_command SOURCES fw_command_fuzz.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/fake_board.cpp
                    LIBS cathlab_fw_logic)
if(TARGET fuzz_fw_command)
  target_include_directories(fuzz_fw_command PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
elseif(TARGET fuzz_replay_fw_command)
  target_include_directories(fuzz_replay_fw_command PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
endif()
cathlab_fuzz_target(scene SOURCES scene_fuzz.cpp LIBS cathlab_vesselio)
cathlab_fuzz_target(vtp SOURCES vtp_fuzz.cpp LIBS cathlab_vesselio)
cathlab_fuzz_target(rod_problem SOURCES rod_problem_fuzz.cpp LIBS cathlab_rodio)
cathlab_fuzz_target(calibration SOURCES calibration_fuzz.cpp LIBS cathlab_rig)

if(CATHLAB_FUZZ)
  get_property(_all GLOBAL PROPERTY CATHLAB_FUZZ_TARGETS)
  add_custom_target(fuzz_all DEPENDS ${_all})
endif()
