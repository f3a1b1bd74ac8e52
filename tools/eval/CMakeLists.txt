aben_add_executable(aben-eval SOURCES main.cpp LIBS aben_metrics aben_metrics_referential aben_util CLI11::CLI11)
# --as-needed drops the shared libraries aben_data and aben_sim bring in (OpenCV, OpenBLAS) that
# aben-eval's objects never call: loading and relocating them was most of its start-up.
target_link_options(aben-eval PRIVATE "LINKER:-O1,--as-needed")
