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

# The include root of one module of common/: build/include/<module>/aben/<module> is a link to
# common/<module>, so its headers are included as "aben/<module>/x.hpp", as they are once
# installed, and a library sees only the modules it links (the build holds the layers).
function(aben_module_include_root module out_var)
  set(root "${CMAKE_BINARY_DIR}/include/${module}")
  if(NOT EXISTS "${root}/aben/${module}")
    file(MAKE_DIRECTORY "${root}/aben")
    file(CREATE_LINK "${CMAKE_SOURCE_DIR}/common/${module}" "${root}/aben/${module}" SYMBOLIC)
  endif()
  set(${out_var} "${root}" PARENT_SCOPE)
endfunction()

# aben_add_library(NAME SOURCES ... LIBS ...): a static library. Under common/<module> it is a
# public module (headers "aben/<module>/...", installed and exported as aben::<module or name>);
# elsewhere (components/, tools/) it is internal, with components/ as its include root.
function(aben_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  file(RELATIVE_PATH rel "${CMAKE_SOURCE_DIR}/common" "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT rel MATCHES "^\\.\\." AND NOT IS_ABSOLUTE "${rel}")
    aben_module_include_root("${rel}" root)
    target_include_directories(${name} PUBLIC "$<BUILD_INTERFACE:${root}>" "$<INSTALL_INTERFACE:include>")
    string(REGEX REPLACE "^aben_" "" export_name "${name}")
    set_target_properties(${name} PROPERTIES EXPORT_NAME "${export_name}")
    add_library(aben::${export_name} ALIAS ${name})
    set_property(GLOBAL APPEND PROPERTY ABEN_EXPORTED_LIBRARIES ${name})
  else()
    target_include_directories(${name} PUBLIC "${CMAKE_SOURCE_DIR}/components")
  endif()
  target_link_libraries(${name} PUBLIC ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# aben_add_executable(NAME SOURCES ... LIBS ...): a command-line program, written to build/bin/
# so scripts find every program in one place. The programs of components/ and tools/ are
# installed to bin/; benchmarks and test fixtures are not.
function(aben_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  if(CMAKE_CURRENT_SOURCE_DIR MATCHES "^${CMAKE_SOURCE_DIR}/(components|tools)/")
    install(TARGETS ${name} RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT programs)
  endif()
endfunction()

# aben_add_test(NAME SOURCES ... LIBS ... [TIMEOUT s] [LABELS ...] [FIXTURES ...]): a GoogleTest
# binary, each TEST registered with CTest (after the CTest FIXTURES it requires). Every test runs
# with the loopback DDS config and knows where the source tree, the build tree and shared/ are.
function(aben_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS;FIXTURES" ${ARGN})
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
  if("unit" IN_LIST ARG_LABELS)
    set_property(GLOBAL APPEND PROPERTY ABEN_UNIT_TEST_TARGETS ${name})
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES
      TIMEOUT ${ARG_TIMEOUT}
      LABELS "${ARG_LABELS}"
      FIXTURES_REQUIRED "${ARG_FIXTURES}"
      ENVIRONMENT "CYCLONEDDS_URI=${ABEN_CYCLONEDDS_URI};ABEN_SOURCE_DIR=${CMAKE_SOURCE_DIR};ABEN_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endfunction()
