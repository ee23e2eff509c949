cathlab_benchmark(bench_wire wire_bench.cpp LIBS cathlab_shared)
