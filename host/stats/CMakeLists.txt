# cathlab_stats: the one definition of the summary statistics the tools report (p50 / p99 / max of
# timings), so that "p99" means the same number in cathlab run, cathlab soak and every benchmark.
add_library(cathlab_stats INTERFACE)
target_include_directories(cathlab_stats INTERFACE include)
