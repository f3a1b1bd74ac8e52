# End-to-end latency and throughput of the DDS pipeline with 1 and 2 decoders (JSON out).
aben_add_executable(pipeline_bench SOURCES pipeline_bench.cpp
  LIBS aben_dds aben_component aben_data aben_vision aben_model aben_text CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(pipeline_bench PRIVATE ABEN_BENCH_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                                  ABEN_BENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(pipeline_bench aben-capture aben-encoder aben-decoder)
