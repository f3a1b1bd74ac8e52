aben_add_library(aben_util
  SOURCES log.cpp progress.cpp
  LIBS Threads::Threads)
