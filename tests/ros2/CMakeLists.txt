# A ROS 2 client that nobody here wrote the server side of: aben-ros2-peer talks to
# aben-gateway over Fast DDS (Debian's libfastrtps, configured as rmw_fastrtps on a loopback-only
# host), with types fastddsgen makes from IDL derived from ros/aben_msgs/msg the way
# rosidl_generate_dds_interfaces derives it (idl/; not aben's idl/). serve_fastdds_test.sh runs it
# against launch_scripts/serve.sh.
find_program(ABEN_FASTDDSGEN fastddsgen)
find_package(fastcdr CONFIG QUIET)
find_package(fastrtps CONFIG QUIET)
if(NOT ABEN_FASTDDSGEN OR NOT fastcdr_FOUND OR NOT fastrtps_FOUND)
  message(STATUS "aben: Fast DDS or fastddsgen not found (Debian: libfastrtps-dev fastddsgen, "
                 "installed by launch_scripts/run_tests.sh): aben-ros2-peer and "
                 "serve_fastdds_test are skipped")
  return()
endif()

# One fastddsgen run per IDL file, each into the folder of its package (the generated headers
# include each other as "std_msgs/msg/Header_.h"). fastddsgen also writes the types a file
# includes beside it; only each file's own types are compiled.
set(ros2_idl_dir "${CMAKE_CURRENT_SOURCE_DIR}/idl")
set(ros2_gen_dir "${CMAKE_CURRENT_BINARY_DIR}/fastddsgen")
set(ros2_types
  builtin_interfaces/msg/Time_
  std_msgs/msg/Header_
  sensor_msgs/msg/Image_
  sensor_msgs/msg/RegionOfInterest_
  aben_msgs/msg/FetchQuery_
  aben_msgs/msg/FetchInstruction_)
set(ros2_idl_files "")
foreach(type IN LISTS ros2_types)
  list(APPEND ros2_idl_files "${ros2_idl_dir}/${type}.idl")
endforeach()
set(ros2_gen_sources "")
foreach(type IN LISTS ros2_types)
  get_filename_component(package_dir "${type}" DIRECTORY)
  set(outputs "${ros2_gen_dir}/${type}.h" "${ros2_gen_dir}/${type}.cxx"
              "${ros2_gen_dir}/${type}PubSubTypes.h" "${ros2_gen_dir}/${type}PubSubTypes.cxx")
  add_custom_command(OUTPUT ${outputs}
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${ros2_gen_dir}/${package_dir}"
    COMMAND "${ABEN_FASTDDSGEN}" -replace -I "${ros2_idl_dir}" -d "${ros2_gen_dir}/${package_dir}"
            "${ros2_idl_dir}/${type}.idl" > /dev/null
    DEPENDS ${ros2_idl_files}
    COMMENT "fastddsgen ${type}.idl"
    VERBATIM)
  list(APPEND ros2_gen_sources "${ros2_gen_dir}/${type}.cxx" "${ros2_gen_dir}/${type}PubSubTypes.cxx")
endforeach()

add_library(aben_ros2_fastdds_types STATIC ${ros2_gen_sources})
# SYSTEM: the generated headers are not ours to keep free of warnings.
target_include_directories(aben_ros2_fastdds_types SYSTEM PUBLIC "${ros2_gen_dir}")
target_link_libraries(aben_ros2_fastdds_types PUBLIC fastrtps fastcdr)
target_compile_options(aben_ros2_fastdds_types PRIVATE -w)

aben_add_executable(aben-ros2-peer
  SOURCES peer_main.cpp fastdds_peer.cpp query_samples.cpp
  LIBS aben_ros2_fastdds_types CLI11::CLI11 nlohmann_json::nlohmann_json
       opencv_core opencv_imgproc opencv_imgcodecs)

# End to end: serve.sh (the gateway and its workers) answering this peer, checked against the
# offline pipeline's sentences. Real processes over loopback; ROS_DOMAIN_ID private to the run.
add_test(NAME serve_fastdds_test COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/serve_fastdds_test.sh")
# The exchange is also recorded with aben-inspect record --mcap and read by Foxglove's readers
# (tests/mcap: the npm packages come with the mcap_foxglove_readers fixture).
set_tests_properties(serve_fastdds_test PROPERTIES TIMEOUT 600 LABELS integration
  FIXTURES_REQUIRED mcap_foxglove_readers
  ENVIRONMENT "CYCLONEDDS_URI=${ABEN_CYCLONEDDS_URI};ABEN_SOURCE_DIR=${CMAKE_SOURCE_DIR};ABEN_BIN_DIR=${CMAKE_BINARY_DIR}/bin;ABEN_MCAP_JS_DIR=${CMAKE_BINARY_DIR}/tests/mcap/js")
