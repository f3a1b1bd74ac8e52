# Summary statistics of repeated runs (mean, sample std, Welch's t-test) and the paper table
# built from them (tools/paper_table, launch_scripts/paper_table.sh).
aben_add_library(aben_stats
  SOURCES stats.cpp paper_table.cpp
  LIBS aben_util nlohmann_json::nlohmann_json)
# The t distribution is Boost.Math's (header-only): only stats.cpp includes it.
target_link_libraries(aben_stats PRIVATE Boost::headers)
