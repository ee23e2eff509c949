cathlab_benchmark(bench_nav nav_bench.cpp LIBS cathlab_navio)
cathlab_warnings(bench_nav)
