include(GoogleTest)
# tests/ mirrors common/ and components/; integration/ starts real processes.
aben_add_child_directories(.)

# `cmake --build . --target aben_unit_tests` builds what `ctest -L unit` runs and nothing else
# (the sanitizer build of launch_scripts/run_sanitizers.sh).
get_property(aben_unit_test_targets GLOBAL PROPERTY ABEN_UNIT_TEST_TARGETS)
add_custom_target(aben_unit_tests)
add_dependencies(aben_unit_tests ${aben_unit_test_targets})
