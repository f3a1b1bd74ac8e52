aben_add_test(mcap_test SOURCES mcap_test.cpp LIBS aben_mcap)
