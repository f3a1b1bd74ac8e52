# Helpers shared by every CMakeLists.txt of aben.

# Adds every direct child folder of DIR that has a CMakeLists.txt, so a new module
# needs no edit of its parent.
function(aben_add_child_directories dir)
  file(GLOB children RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}/${dir}"
       "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*")
  list(SORT children)
  foreach(child IN LISTS children)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt")
      add_subdirectory("${dir}/${child}")
    endif()
  endforeach()
endfunction()

# aben_add_library(NAME SOURCES ... LIBS ...): a static library under common/ or
# components/, with the repository's common/ as include root (#include "nn/linear.hpp").
function(aben_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC "${CMAKE_SOURCE_DIR}/common"
                                            "${CMAKE_SOURCE_DIR}/components")
  target_link_libraries(${name} PUBLIC ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# aben_add_executable(NAME SOURCES ... LIBS ...): a command-line program, written to
# build/bin/ so scripts find every program in one place.
function(aben_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
endfunction()

# aben_add_test(NAME SOURCES ... LIBS ... [TIMEOUT s] [LABELS ...]): a GoogleTest binary,
# each TEST registered with CTest. Every test runs with the loopback DDS config and
# knows where the source tree, the build tree and shared/ are.
function(aben_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(${name} PRIVATE "${CMAKE_SOURCE_DIR}/tests")  # support/ helpers
  target_compile_definitions(${name} PRIVATE
    ABEN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ABEN_BINARY_DIR="${CMAKE_BINARY_DIR}"
    ABEN_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    ABEN_SHARED_DIR="${ABEN_SHARED_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES
      TIMEOUT ${ARG_TIMEOUT}
      LABELS "${ARG_LABELS}"
      ENVIRONMENT "CYCLONEDDS_URI=${ABEN_CYCLONEDDS_URI};ABEN_SOURCE_DIR=${CMAKE_SOURCE_DIR};ABEN_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endfunction()
