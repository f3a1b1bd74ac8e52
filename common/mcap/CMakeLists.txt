# aben_mcap: MCAP files (https://mcap.dev/spec) written and read without an MCAP library (none is
# packaged in Debian): uncompressed chunks with message indexes, and a summary section.
aben_add_library(aben_mcap SOURCES crc32.cpp records.cpp writer.cpp reader.cpp)
