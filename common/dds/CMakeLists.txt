# aben_dds: RAII C++ over the Cyclone DDS C API, QoS profiles, and the converters between
# the generated IDL types (aben_idl) and the domain types (aben_msg).
aben_add_library(aben_dds
  SOURCES convert.cpp endpoint.cpp error.cpp participant.cpp qos.cpp topics.cpp waitset.cpp
  LIBS aben_idl aben_msg aben_util CycloneDDS::ddsc Threads::Threads)
