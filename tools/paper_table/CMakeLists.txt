aben_add_executable(aben-paper-table SOURCES main.cpp LIBS aben_stats aben_data aben_util CLI11::CLI11)
