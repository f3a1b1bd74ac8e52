# aben-metrics: joins instructions with references and scores each run (library
# aben_metrics_component + thin main).
aben_add_library(aben_metrics_component
  SOURCES metrics_component.cpp
  LIBS aben_component aben_metrics aben_sim aben_dds aben_msg aben_util nlohmann_json::nlohmann_json)
aben_add_executable(aben-metrics SOURCES main.cpp LIBS aben_metrics_component CLI11::CLI11)
