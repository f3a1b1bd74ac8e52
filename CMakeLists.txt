# 3.22 and GCC 11 are Ubuntu 22.04's (ROS 2 Humble); nothing newer is used (docs/architecture.md).
cmake_minimum_required(VERSION 3.22)
project(aben VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ABEN_WERROR "Treat compiler warnings as errors" OFF)
option(ABEN_NATIVE "Compile for the building CPU (-march=native)" ON)
option(ABEN_EIGEN_USE_BLAS "Route every Eigen product through OpenBLAS (EIGEN_USE_BLAS); off: nn::gemm picks Eigen or OpenBLAS by CPU (docs/performance.md)" OFF)
option(ABEN_BUILD_BENCHMARKS "Build the benchmarks in benchmarks/" ON)
set(ABEN_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "The shared/ folder beside the checkout (golden metric cases, BERT vocab for tests)")

add_compile_options(-Wall -Wextra -Wshadow)
if(ABEN_WERROR)
  add_compile_options(-Werror)
endif()
if(ABEN_NATIVE)
  add_compile_options(-march=native)
  # GCC 12's avx512fintrin.h reads its own _mm512_undefined_*() values as uninitialized (GCC bug
  # 105593, fixed in GCC 13): a thousand false warnings wherever Eigen's AVX-512 packets inline.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    include(CheckCXXSourceCompiles)
    set(CMAKE_REQUIRED_FLAGS -march=native)
    check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() { return 0; }"
                              ABEN_NATIVE_HAS_AVX512)
    unset(CMAKE_REQUIRED_FLAGS)
    if(ABEN_NATIVE_HAS_AVX512)
      add_compile_options(-Wno-maybe-uninitialized -Wno-uninitialized)
    endif()
  endif()
endif()

set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs highgui videoio dnn)
set(BLA_VENDOR OpenBLAS)
find_package(BLAS REQUIRED)
find_package(GTest REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math (libboost-math-dev): common/stats

if(ABEN_EIGEN_USE_BLAS)
  # Must hold for every translation unit that includes Eigen, or the ODR breaks.
  add_compile_definitions(EIGEN_USE_BLAS)
endif()

# The loopback-only Cyclone DDS config every test and script uses.
set(ABEN_CYCLONEDDS_URI "file://${CMAKE_SOURCE_DIR}/launch_scripts/cyclonedds-loopback.xml")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(AbenHelpers)
include(AbenSanitizers)  # ABEN_SANITIZE, ABEN_FUZZ

enable_testing()

add_subdirectory(idl)
add_subdirectory(common)
aben_add_child_directories(components)
aben_add_child_directories(tools)
add_subdirectory(tests)
if(ABEN_BUILD_BENCHMARKS)
  aben_add_child_directories(benchmarks)
endif()
include(AbenLayers)
aben_check_layers()  # every include of "aben/<module>/..." is of a library the target links

include(AbenInstall)  # install rules, the CMake package and the .deb (cmake/AbenInstall.cmake)
