aben_add_library(aben_nn
  SOURCES
    activations.cpp
    adam.cpp
    batchnorm.cpp
    bf16.cpp
    checkpoint.cpp
    conv.cpp
    dropout.cpp
    embedding.cpp
    gemm.cpp
    gradcheck.cpp
    linear.cpp
    loss.cpp
    lstm.cpp
    params.cpp
    pooling.cpp
  LIBS aben_util Eigen3::Eigen BLAS::BLAS Threads::Threads)
