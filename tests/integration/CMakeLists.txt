# Integration tests: real processes over the loopback DDS config. Each test binary depends
# on the programs it starts.
aben_add_test(dds_demo_test SOURCES dds_demo_test.cpp TIMEOUT 180 LABELS integration)
add_dependencies(dds_demo_test aben-demo-pub aben-demo-sub)
