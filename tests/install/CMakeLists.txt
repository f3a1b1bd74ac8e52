# What a user of an installed aben sees. Two CTest fixtures make the trees once per ctest run:
#   aben_installed: `cmake --install` into build/test-install;
#   aben_deb:       `cpack -G DEB` into build/test-deb (aben_<version>_<arch>.deb).
# install_test builds and runs examples/consumer against the first; deb_test unpacks the .deb
# with dpkg-deb -x and runs aben-eval and the pipeline from it.
set(prefix "${CMAKE_BINARY_DIR}/test-install")
set(deb_dir "${CMAKE_BINARY_DIR}/test-deb")
add_test(NAME install_into_test_prefix
         COMMAND sh -c "rm -rf '${prefix}' && '${CMAKE_COMMAND}' --install '${CMAKE_BINARY_DIR}' --prefix '${prefix}'")
set_tests_properties(install_into_test_prefix PROPERTIES FIXTURES_SETUP aben_installed LABELS install TIMEOUT 300)
add_test(NAME package_test_deb
         COMMAND sh -c "rm -rf '${deb_dir}' && '${CMAKE_CPACK_COMMAND}' -G DEB --config '${CMAKE_BINARY_DIR}/CPackConfig.cmake' -B '${deb_dir}'")
set_tests_properties(package_test_deb PROPERTIES FIXTURES_SETUP aben_deb LABELS install TIMEOUT 900)

aben_add_test(install_test SOURCES install_test.cpp LIBS nlohmann_json::nlohmann_json
  TIMEOUT 600 LABELS install FIXTURES aben_installed)
target_compile_definitions(install_test PRIVATE ABEN_TEST_PREFIX="${prefix}")
aben_add_test(deb_test SOURCES deb_test.cpp LIBS nlohmann_json::nlohmann_json
  TIMEOUT 600 LABELS install FIXTURES aben_deb)
target_compile_definitions(deb_test PRIVATE ABEN_TEST_DEB_DIR="${deb_dir}")
add_dependencies(deb_test aben-eval)  # the build tree's aben-eval is the reference for the .deb's
