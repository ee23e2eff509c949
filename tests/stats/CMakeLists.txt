cathlab_test(stats_tests percentiles_test.cpp LIBS cathlab_stats LABELS shared)
