aben_add_test(sim_referential_test SOURCES referential_test.cpp LIBS aben_sim)
aben_add_test(sim_generator_test SOURCES generator_test.cpp LIBS aben_sim)
aben_add_test(sim_vocabulary_test SOURCES vocabulary_test.cpp LIBS aben_sim)
