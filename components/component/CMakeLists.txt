# aben_component: what every DDS component shares (options, heartbeat, node, load sharing,
# JSON views of the messages).
aben_add_library(aben_component
  SOURCES options.cpp status.cpp node.cpp msg_json.cpp wait_for.cpp
  LIBS aben_dds aben_msg aben_util CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
