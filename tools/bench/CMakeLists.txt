# Google Benchmarks, one folder per area; built to build/bench/
cathlab_add_subdirectories()
