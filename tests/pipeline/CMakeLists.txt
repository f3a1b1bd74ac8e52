# Integration tests of the distributed pipeline: real processes over the loopback config.
set(ABEN_PIPELINE_TOOLS aben-capture aben-encoder aben-decoder aben-metrics aben-eval)
# Every one starts the pipeline's processes, so every one depends on them.
foreach(test pipeline_test launch_script_test inspect_test distributed_test namespaces_test batching_test
    flow_control_test forged_peers_test integrity_test gateway_test)
  aben_add_test(${test} SOURCES ${test}.cpp
    LIBS aben_data aben_vision aben_model aben_text aben_dds nlohmann_json::nlohmann_json
    TIMEOUT 300 LABELS integration)
  add_dependencies(${test} ${ABEN_PIPELINE_TOOLS})
endforeach()
add_dependencies(inspect_test aben-inspect)
add_dependencies(gateway_test aben-gateway)
target_link_libraries(forged_peers_test PRIVATE aben_component)  # component::now_ns for the forged heartbeats
add_dependencies(launch_script_test aben-viz aben-sim aben-train)

aben_add_executable(aben-test-fixtures SOURCES make_fixtures_main.cpp
  LIBS aben_data aben_vision aben_model aben_text CLI11::CLI11)

# DDS Security end to end (SECURE=1 through launch_scripts/pipeline.sh, an attacker without
# credentials, identities publishing what is not theirs): a shell script over real processes.
add_test(NAME security_test COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh")
set_tests_properties(security_test PROPERTIES TIMEOUT 300 LABELS integration
  ENVIRONMENT "CYCLONEDDS_URI=${ABEN_CYCLONEDDS_URI};ABEN_SOURCE_DIR=${CMAKE_SOURCE_DIR};ABEN_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
