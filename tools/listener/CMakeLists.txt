aben_add_executable(aben-listener-train
  SOURCES main.cpp
  LIBS aben_train aben_util CLI11::CLI11)
