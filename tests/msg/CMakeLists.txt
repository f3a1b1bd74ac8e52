aben_add_test(msg_test SOURCES validate_test.cpp LIBS aben_msg)
