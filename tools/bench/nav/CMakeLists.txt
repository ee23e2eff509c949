cathlab_benchmark(bench_nav nav_bench.cpp LIBS cathlab_navio cathlab_stats)
cathlab_warnings(bench_nav)

# instruction-count driver for valgrind --tool=callgrind (load-independent per-step figures)
add_executable(nav_icount nav_icount.cpp)
target_link_libraries(nav_icount PRIVATE cathlab_navio)
set_target_properties(nav_icount PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
cathlab_warnings(nav_icount)

# worst-case step time / iterations on the hardening walk, and why substeps fail
add_executable(nav_worst nav_worst.cpp)
target_link_libraries(nav_worst PRIVATE cathlab_nav cathlab_vessel cathlab_stats)
target_include_directories(nav_worst PRIVATE ${PROJECT_SOURCE_DIR}/tests/nav)
set_target_properties(nav_worst PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
cathlab_warnings(nav_worst)
