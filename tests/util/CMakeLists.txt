aben_add_test(util_test SOURCES progress_test.cpp log_test.cpp install_paths_test.cpp LIBS aben_util)
aben_add_test(box_test SOURCES box_test.cpp LIBS aben_util)
aben_add_test(hash_test SOURCES hash_test.cpp LIBS aben_util)
aben_add_test(atomic_file_test SOURCES atomic_file_test.cpp LIBS aben_util)
