aben_add_test(metrics_golden_test SOURCES golden_test.cpp LIBS aben_metrics)
