# aben-inspect: list / echo / hz / record / play of the aben topics.
aben_add_library(aben_inspect
  SOURCES inspect.cpp
  LIBS aben_component aben_dds aben_msg aben_util nlohmann_json::nlohmann_json)
target_include_directories(aben_inspect PUBLIC "${CMAKE_SOURCE_DIR}/tools")
aben_add_executable(aben-inspect SOURCES main.cpp LIBS aben_inspect CLI11::CLI11)
