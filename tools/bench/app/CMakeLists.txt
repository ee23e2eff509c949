cathlab_benchmark(bench_app latency_bench.cpp LIBS cathlab_session cathlab_rig)
cathlab_warnings(bench_app)
