# Items per second of every captioning metric on synthetic fetching instructions (JSON out).
aben_add_executable(metrics_bench SOURCES metrics_bench.cpp LIBS aben_metrics nlohmann_json::nlohmann_json CLI11::CLI11)
