# Full backbone forwards (native CNN vs OpenCV DNN on the same convolutions, plus a GEMM baseline).
aben_add_executable(vision_backbone_bench
  SOURCES backbone_bench.cpp
  LIBS aben_vision nlohmann_json::nlohmann_json)
target_include_directories(vision_backbone_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")  # bench_util.hpp
