# aben_dds: RAII C++ over the Cyclone DDS C API, QoS profiles, and the converters between
# the generated IDL types (aben_idl) and the domain types (aben_msg).
aben_add_library(aben_dds
  SOURCES convert.cpp endpoint.cpp error.cpp participant.cpp qos.cpp ros_convert.cpp serialized.cpp topics.cpp waitset.cpp
  LIBS aben_idl aben_msg aben_util CycloneDDS::ddsc Threads::Threads)

# The loopback configuration, built in: participants use it when CYCLONEDDS_URI is unset.
set(loopback_xml "${PROJECT_SOURCE_DIR}/launch_scripts/cyclonedds-loopback.xml")
file(READ "${loopback_xml}" ABEN_LOOPBACK_XML)
configure_file(builtin_config.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_config.hpp" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${loopback_xml}")
target_include_directories(aben_dds PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
