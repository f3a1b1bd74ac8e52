# aben-decoder: ABEN decoding of encoded features (library aben_decoder + thin main).
aben_add_library(aben_decoder
  SOURCES decoder.cpp
  LIBS aben_component aben_model aben_text aben_dds aben_msg aben_util)
aben_add_executable(aben-decoder SOURCES main.cpp LIBS aben_decoder CLI11::CLI11)
