# Sanitizer and fuzzing builds (docs/reliability-fuzzing.md, launch_scripts/run_sanitizers.sh).
#   ABEN_SANITIZE=address,undefined  instruments every target (libraries, programs, tests), so the
#                                    unit tests run under ASan and UBSan;
#   ABEN_FUZZ=ON                     (clang only) adds libFuzzer's coverage instrumentation to
#                                    everything and builds the fuzz targets of tests/fuzz/.
set(ABEN_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (empty: none)")
option(ABEN_FUZZ "Build the libFuzzer targets in tests/fuzz/ (needs clang)" OFF)

if(ABEN_SANITIZE)
  # No recovery: a UBSan report fails the test that caused it instead of scrolling by.
  add_compile_options(-fsanitize=${ABEN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${ABEN_SANITIZE})
endif()

if(ABEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ABEN_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
  endif()
  if(NOT ABEN_SANITIZE)
    message(FATAL_ERROR "ABEN_FUZZ=ON needs ABEN_SANITIZE (e.g. address,undefined): a fuzzer without sanitizers finds only crashes")
  endif()
  # Coverage feedback from every parser the fuzz targets reach; the sanitizer runtime provides
  # the callbacks, so the unit tests of the same build link without libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
