aben_add_executable(aben-eval SOURCES main.cpp LIBS aben_metrics aben_metrics_referential aben_util CLI11::CLI11)
