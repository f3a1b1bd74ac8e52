# A project that uses an installed aben: configure with
#   cmake -S examples/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<aben's install prefix>
cmake_minimum_required(VERSION 3.22)
project(aben_consumer LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(aben CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_executable(aben_consumer main.cpp)
target_link_libraries(aben_consumer PRIVATE aben::text aben::metrics nlohmann_json::nlohmann_json)
