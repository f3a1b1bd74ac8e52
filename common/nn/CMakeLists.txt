aben_add_library(aben_nn
  SOURCES
    activations.cpp
    gemm.cpp
    gradcheck.cpp
    linear.cpp
    lstm.cpp
    loss.cpp
    params.cpp
  LIBS Eigen3::Eigen BLAS::BLAS Threads::Threads)
