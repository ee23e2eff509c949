cathlab_benchmark(bench_rig latency_bench.cpp LIBS cathlab_rig cathlab_stats)
cathlab_warnings(bench_rig)
