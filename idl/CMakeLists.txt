# The only generated target: every IDL file of idl/ compiled by idlc into one static C
# library, aben_idl. (idlc_generate makes an INTERFACE target whose sources would be
# recompiled into every consumer; we compile them once here instead.)
file(GLOB ABEN_IDL_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.idl")
idlc_generate(TARGET aben_idl_generated FILES ${ABEN_IDL_FILES}
              INCLUDES "${CMAKE_CURRENT_SOURCE_DIR}"
              WARNINGS no-implicit-extensibility)
# The ROS 2 face (ros/aben_msgs): the ROS message types as rosidl derives them, same library.
file(GLOB ABEN_ROS_IDL_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/ros/*.idl")
idlc_generate(TARGET aben_ros_idl_generated FILES ${ABEN_ROS_IDL_FILES}
              INCLUDES "${CMAKE_CURRENT_SOURCE_DIR}/ros")
get_target_property(ABEN_IDL_SOURCES aben_idl_generated INTERFACE_SOURCES)
get_target_property(ABEN_ROS_IDL_SOURCES aben_ros_idl_generated INTERFACE_SOURCES)
list(APPEND ABEN_IDL_SOURCES ${ABEN_ROS_IDL_SOURCES})
list(FILTER ABEN_IDL_SOURCES INCLUDE REGEX "\\.c$")
add_library(aben_idl STATIC ${ABEN_IDL_SOURCES})
add_dependencies(aben_idl aben_idl_generated_generate aben_ros_idl_generated_generate)
target_include_directories(aben_idl PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>"
                                           "$<INSTALL_INTERFACE:include/aben/idl>")
target_link_libraries(aben_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(aben_idl PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE C EXPORT_NAME idl)
