aben_add_test(data_dataset_test SOURCES dataset_test.cpp LIBS aben_data)
# Generates the whole default data set (308 images): about a minute on 2 cores.
aben_add_test(data_full_dataset_test SOURCES full_dataset_test.cpp LIBS aben_data TIMEOUT 600 LABELS slow)
