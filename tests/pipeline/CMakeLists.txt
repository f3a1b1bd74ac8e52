# Integration tests of the distributed pipeline: real processes over the loopback config.
set(ABEN_PIPELINE_TOOLS aben-capture aben-encoder aben-decoder aben-metrics aben-eval)
aben_add_test(pipeline_test SOURCES pipeline_test.cpp
  LIBS aben_data aben_vision aben_model aben_text nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration)
add_dependencies(pipeline_test ${ABEN_PIPELINE_TOOLS})
