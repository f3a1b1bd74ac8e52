aben_add_test(stats_test SOURCES stats_test.cpp paper_table_test.cpp LIBS aben_stats)

# launch_scripts/paper_table.sh end to end on a tiny data set, killed once and resumed.
add_test(NAME paper_table_script_test COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/paper_table_script_test.sh")
set_tests_properties(paper_table_script_test PROPERTIES TIMEOUT 300 LABELS integration
  ENVIRONMENT "ABEN_SOURCE_DIR=${CMAKE_SOURCE_DIR};ABEN_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ABEN_SHARED_DIR=${ABEN_SHARED_DIR}")
