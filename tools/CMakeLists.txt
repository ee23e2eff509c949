# tools: benchmarks (Google Benchmark) and helper programs; scripts live beside them
if(CATHLAB_BENCHMARKS)
  add_subdirectory(bench)
endif()
