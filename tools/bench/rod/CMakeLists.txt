# rod benchmarks: one Newton iteration (assemble + factor + solve) vs n, and the accuracy/time
# sweep that feeds plot_rod.py. Scenes come from tests/rod/scenes.hpp (shared with the tests).
cathlab_benchmark(bench_rod newton_bench.cpp LIBS cathlab_rod)
target_include_directories(bench_rod PRIVATE ${PROJECT_SOURCE_DIR}/tests/rod)
target_compile_definitions(bench_rod PRIVATE CATHLAB_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
cathlab_warnings(bench_rod)

add_executable(rod_sweep rod_sweep.cpp)
target_link_libraries(rod_sweep PRIVATE cathlab_rod)
target_include_directories(rod_sweep PRIVATE ${PROJECT_SOURCE_DIR}/tests/rod)
target_compile_definitions(rod_sweep PRIVATE CATHLAB_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
set_target_properties(rod_sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
cathlab_warnings(rod_sweep)

# instruction-count driver (valgrind --tool=callgrind) and result dump for before/after diffs
add_executable(rod_icount rod_icount.cpp)
target_link_libraries(rod_icount PRIVATE cathlab_rod)
target_include_directories(rod_icount PRIVATE ${PROJECT_SOURCE_DIR}/tests/rod)
target_compile_definitions(rod_icount PRIVATE CATHLAB_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
set_target_properties(rod_icount PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
cathlab_warnings(rod_icount)
