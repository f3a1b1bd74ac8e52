aben_add_test(model_config_test SOURCES config_test.cpp LIBS aben_model)
aben_add_test(model_aben_test SOURCES aben_test.cpp LIBS aben_model)
aben_add_test(model_decode_test SOURCES decode_test.cpp LIBS aben_model)
aben_add_test(model_file_test SOURCES model_file_test.cpp LIBS aben_model)
