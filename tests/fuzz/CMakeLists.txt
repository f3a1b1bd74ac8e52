# libFuzzer targets, one per parser (docs/reliability-fuzzing.md). Built with ABEN_FUZZ=ON (clang,
# with ABEN_SANITIZE); launch_scripts/run_sanitizers.sh runs each for FUZZ_SECONDS. They are not
# CTest tests: a fuzzer runs until it finds something or its time is up.
if(NOT ABEN_FUZZ)
  return()
endif()

add_custom_target(aben_fuzz_targets)
# aben_add_fuzzer(NAME LIBS ...): tests/fuzz/NAME.cpp as build/fuzz/NAME, with its seed corpus
# tests/fuzz/corpus/NAME (the script copies it to a scratch folder the fuzzer may add to).
function(aben_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE ABEN_SHARED_DIR="${ABEN_SHARED_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/fuzz")
  add_dependencies(aben_fuzz_targets ${name})
endfunction()

aben_add_fuzzer(fuzz_tokenizer LIBS aben_text)
aben_add_fuzzer(fuzz_vocab LIBS aben_text)
aben_add_fuzzer(fuzz_dataset LIBS aben_data)
aben_add_fuzzer(fuzz_caption_io LIBS aben_metrics)
aben_add_fuzzer(fuzz_checkpoint LIBS aben_nn)
aben_add_fuzzer(fuzz_feature_cache LIBS aben_features)
aben_add_fuzzer(fuzz_dds_convert LIBS aben_dds)
aben_add_fuzzer(fuzz_mcap LIBS aben_mcap aben_util)
