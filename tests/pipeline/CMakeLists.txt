# Integration tests of the distributed pipeline: real processes over the loopback config.
set(ABEN_PIPELINE_TOOLS aben-capture aben-encoder aben-decoder aben-metrics aben-eval)
aben_add_test(pipeline_test SOURCES pipeline_test.cpp
  LIBS aben_data aben_vision aben_model aben_text nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration)
add_dependencies(pipeline_test ${ABEN_PIPELINE_TOOLS})
aben_add_test(launch_script_test SOURCES launch_script_test.cpp
  LIBS aben_data aben_vision aben_model aben_text nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration)
aben_add_test(inspect_test SOURCES inspect_test.cpp
  LIBS aben_data aben_vision aben_model aben_text nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration)
add_dependencies(inspect_test ${ABEN_PIPELINE_TOOLS} aben-inspect)
aben_add_test(distributed_test SOURCES distributed_test.cpp
  LIBS aben_data aben_vision aben_model aben_text nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration)
add_dependencies(distributed_test ${ABEN_PIPELINE_TOOLS})
aben_add_test(namespaces_test SOURCES namespaces_test.cpp
  LIBS aben_data aben_vision aben_model aben_text nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration)
add_dependencies(namespaces_test ${ABEN_PIPELINE_TOOLS})
add_dependencies(launch_script_test ${ABEN_PIPELINE_TOOLS} aben-viz aben-sim)

aben_add_executable(aben-test-fixtures SOURCES make_fixtures_main.cpp
  LIBS aben_data aben_vision aben_model aben_text CLI11::CLI11)
