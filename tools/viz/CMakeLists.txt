aben_add_executable(aben-viz
  SOURCES main.cpp
  LIBS aben_train aben_util CLI11::CLI11)
