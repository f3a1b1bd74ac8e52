aben_add_library(aben_tokenize_tool
  SOURCES tokenize_tool.cpp
  LIBS aben_text nlohmann_json::nlohmann_json)
target_include_directories(aben_tokenize_tool PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")

aben_add_executable(aben-tokenize
  SOURCES main.cpp
  LIBS aben_tokenize_tool aben_util CLI11::CLI11)
