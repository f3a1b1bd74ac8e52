aben_add_executable(aben-sim SOURCES main.cpp LIBS aben_data CLI11::CLI11)
