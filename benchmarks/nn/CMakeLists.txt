find_package(OpenMP REQUIRED COMPONENTS CXX)

# Eigen's own product kernels vs OpenBLAS. Compiled WITHOUT EIGEN_USE_BLAS (-U after the
# project-wide -D) and without aben_nn, so both backends are what they claim to be.
aben_add_executable(nn_gemm_backends_bench
  SOURCES gemm_backends_bench.cpp
  LIBS aben_util Eigen3::Eigen BLAS::BLAS OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(nn_gemm_backends_bench PRIVATE -UEIGEN_USE_BLAS)

# The layers of aben_nn at ABEN's sizes (LSTM step, Conv2d forward / backward, vocab projection).
aben_add_executable(nn_layers_bench
  SOURCES layers_bench.cpp
  LIBS aben_nn nlohmann_json::nlohmann_json)
target_include_directories(nn_gemm_backends_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")  # bench_util.hpp
target_include_directories(nn_layers_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")  # bench_util.hpp

# The VAB's 3x3 convolution: im2col + GEMM against Winograd F(m, 3), per training pass.
aben_add_executable(nn_conv_bench
  SOURCES conv_bench.cpp
  LIBS aben_nn nlohmann_json::nlohmann_json)
target_include_directories(nn_conv_bench PRIVATE "${CMAKE_SOURCE_DIR}/benchmarks")  # bench_util.hpp
