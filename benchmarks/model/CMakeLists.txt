# The ABEN network at the sizes of the PyTorch reference figures (docs/performance.md, "Model").
aben_add_executable(model_bench
  SOURCES model_bench.cpp
  LIBS aben_model nlohmann_json::nlohmann_json)
target_include_directories(model_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")  # bench_util.hpp
