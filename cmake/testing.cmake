# helpers shared by tests/ and tools/bench/

# cathlab_test(NAME src... LIBS lib... [LABELS l...] [ONE_PROCESS suite...]) — one GoogleTest
# executable, its tests discovered by ctest (one process per test). A suite named in ONE_PROCESS
# runs as one ctest test, `<suite>.all`: its fixture's shared set-up (SetUpTestSuite, e.g. a live
# session run) then happens once instead of once per test.
function(cathlab_test name)
  cmake_parse_arguments(T "" "" "LIBS;LABELS;ONE_PROCESS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  cathlab_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${name} PRIVATE CATHLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             CATHLAB_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  if(T_ONE_PROCESS)
    list(TRANSFORM T_ONE_PROCESS APPEND ".*" OUTPUT_VARIABLE _suites)
    list(JOIN _suites ":" _filter)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${_filter}" PROPERTIES LABELS "${T_LABELS}")
    foreach(_suite ${T_ONE_PROCESS})
      add_test(NAME ${_suite}.all COMMAND ${name} --gtest_filter=${_suite}.*)
      set_tests_properties(${_suite}.all PROPERTIES LABELS "${T_LABELS}")
    endforeach()
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# cathlab_benchmark(NAME src... LIBS lib...) — one Google Benchmark executable in build/bench
function(cathlab_benchmark name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark benchmark::benchmark_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

# adds every immediate subdirectory of the current source dir that has a CMakeLists.txt,
# so that each concern lives in its own folder without a central list to edit
macro(cathlab_add_subdirectories)
  file(GLOB _children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _children)
  foreach(_child ${_children})
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_child}/CMakeLists.txt)
      add_subdirectory(${_child})
    endif()
  endforeach()
endmacro()
