aben_add_test(dds_convert_test SOURCES convert_test.cpp LIBS aben_dds)
aben_add_test(dds_qos_test SOURCES qos_test.cpp LIBS aben_dds)
aben_add_test(dds_topics_test SOURCES topics_test.cpp LIBS aben_dds)
aben_add_test(dds_pubsub_test SOURCES pubsub_test.cpp waitset_test.cpp LIBS aben_dds TIMEOUT 120)
