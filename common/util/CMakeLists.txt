aben_add_library(aben_util
  SOURCES log.cpp progress.cpp install_paths.cpp hash.cpp atomic_file.cpp
  LIBS Threads::Threads)
# The source tree is the fallback for shipped files of programs run from a build tree.
target_compile_definitions(aben_util PRIVATE ABEN_UTIL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
