# Items per second of every captioning metric on synthetic fetching instructions (JSON out).
aben_add_executable(metrics_bench SOURCES metrics_bench.cpp LIBS aben_metrics nlohmann_json::nlohmann_json CLI11::CLI11)
target_include_directories(metrics_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")  # bench_util.hpp
