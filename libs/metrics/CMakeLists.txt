cf_library(metrics SOURCES src/error_stats.cpp src/transient_metrics.cpp
  src/latency_stats.cpp DEPS canefollow::geometry)
cf_test(metrics_test SOURCES test/error_stats_test.cpp test/transient_metrics_test.cpp
        test/latency_stats_test.cpp
        DEPS canefollow::metrics)
