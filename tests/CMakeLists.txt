include(GoogleTest)
# tests/ mirrors common/ and components/; integration/ starts real processes.
aben_add_child_directories(.)
