aben_add_test(nn_core_test
  SOURCES gemm_test.cpp params_test.cpp linear_test.cpp activations_test.cpp loss_test.cpp
  LIBS aben_nn)
aben_add_test(nn_lstm_test SOURCES lstm_test.cpp LIBS aben_nn)
aben_add_test(nn_layers_test SOURCES conv_test.cpp norm_pool_test.cpp LIBS aben_nn)
aben_add_test(nn_training_test SOURCES training_test.cpp LIBS aben_nn)
aben_add_test(nn_checkpoint_test SOURCES checkpoint_test.cpp LIBS aben_nn)
aben_add_test(nn_bf16_test SOURCES bf16_test.cpp LIBS aben_nn)
aben_add_test(nn_winograd_test SOURCES winograd_test.cpp LIBS aben_nn)
