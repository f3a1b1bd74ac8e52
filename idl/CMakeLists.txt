# The only generated target: every IDL file of idl/ compiled by idlc into one C library.
file(GLOB ABEN_IDL_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.idl")
if(ABEN_IDL_FILES)
  idlc_generate(TARGET aben_idl FILES ${ABEN_IDL_FILES} WARNINGS no-implicit-extensibility)
else()
  add_library(aben_idl INTERFACE)
endif()
