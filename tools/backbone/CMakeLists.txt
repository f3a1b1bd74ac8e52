aben_add_executable(aben-backbone-train SOURCES train_main.cpp LIBS aben_features aben_vision aben_data CLI11::CLI11)
aben_add_executable(aben-features SOURCES features_main.cpp LIBS aben_features aben_vision aben_data CLI11::CLI11)
