aben_add_executable(aben-eval SOURCES main.cpp LIBS aben_metrics aben_util CLI11::CLI11)
