# Full backbone forwards (native CNN vs OpenCV DNN on the same convolutions, plus a GEMM baseline).
aben_add_executable(vision_backbone_bench
  SOURCES backbone_bench.cpp
  LIBS aben_vision nlohmann_json::nlohmann_json)
