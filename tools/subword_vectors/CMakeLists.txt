aben_add_library(aben_subword_vectors_tool
  SOURCES subword_vectors_tool.cpp
  LIBS aben_text aben_model aben_util)
target_include_directories(aben_subword_vectors_tool PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")

aben_add_executable(aben-subword-vectors
  SOURCES main.cpp
  LIBS aben_subword_vectors_tool aben_util CLI11::CLI11)
