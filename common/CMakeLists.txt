# Libraries, no main(). Each module folder has its own CMakeLists.txt.
aben_add_child_directories(.)
