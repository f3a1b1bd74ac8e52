# Items per second of every captioning metric on synthetic fetching instructions (JSON out).
aben_add_executable(metrics_bench SOURCES metrics_bench.cpp LIBS aben_metrics nlohmann_json::nlohmann_json CLI11::CLI11)
target_include_directories(metrics_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")  # bench_util.hpp
# Wall time, peak RSS and phases of the aben-eval process on 10,000 golden items (JSON out).
aben_add_executable(eval_bench SOURCES eval_bench.cpp LIBS nlohmann_json::nlohmann_json CLI11::CLI11)
target_include_directories(eval_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")
add_dependencies(eval_bench aben-eval)
