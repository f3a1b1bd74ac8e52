aben_add_test(mcap_test SOURCES mcap_test.cpp LIBS aben_mcap)

# Foxglove's own readers from npm (js/: @mcap/core, @foxglove/rosmsg, rosmsg2-serialization,
# omgidl-parser, omgidl-serialization), installed into the build tree by a CTest fixture with
# `npm ci` from the committed package-lock.json (launch_scripts/setup.sh installs node and npm).
set(mcap_js_dir "${CMAKE_CURRENT_BINARY_DIR}/js")
foreach(f package.json package-lock.json read_mcap.js)
  configure_file(js/${f} "${mcap_js_dir}/${f}" COPYONLY)
endforeach()
find_program(ABEN_NPM npm)
find_program(ABEN_NODE node)
if(ABEN_NPM AND ABEN_NODE)
  add_test(NAME mcap_foxglove_readers_install
           COMMAND "${ABEN_NPM}" ci --no-audit --no-fund --loglevel=error WORKING_DIRECTORY "${mcap_js_dir}")
else()
  add_test(NAME mcap_foxglove_readers_install
           COMMAND sh -c "echo 'node and npm are missing: run launch_scripts/setup.sh' >&2; exit 1")
  set(ABEN_NODE node)
endif()
set_tests_properties(mcap_foxglove_readers_install PROPERTIES
  FIXTURES_SETUP mcap_foxglove_readers LABELS integration TIMEOUT 300)

# record --mcap of real traffic read by those readers, and play of the recording.
aben_add_test(mcap_record_test SOURCES mcap_record_test.cpp
  LIBS aben_data aben_vision aben_model aben_text aben_dds aben_mcap nlohmann_json::nlohmann_json
  TIMEOUT 300 LABELS integration FIXTURES mcap_foxglove_readers)
target_compile_definitions(mcap_record_test PRIVATE ABEN_MCAP_JS_DIR="${mcap_js_dir}" ABEN_NODE="${ABEN_NODE}")
add_dependencies(mcap_record_test aben-inspect aben-capture aben-encoder aben-decoder aben-metrics)
