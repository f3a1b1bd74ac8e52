# Install rules, the CMake package (find_package(aben CONFIG)) and the Debian package (cpack -G DEB).
# Layout under the prefix (docs/architecture.md, "Installed layout"):
#   bin/                 the programs
#   include/aben/<mod>/  the headers of every library of common/, included as <aben/<mod>/x.hpp>
#   include/aben/idl/    the idlc-generated C headers
#   lib/                 the static libraries; lib/cmake/aben/ the package files
#   share/aben/          idl/, models/, launch_scripts/, docs/
include(CMakePackageConfigHelpers)

get_property(ABEN_EXPORTED_LIBRARIES GLOBAL PROPERTY ABEN_EXPORTED_LIBRARIES)
install(TARGETS aben_idl ${ABEN_EXPORTED_LIBRARIES} EXPORT abenTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development)
install(DIRECTORY "${CMAKE_SOURCE_DIR}/common/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/aben"
        COMPONENT development FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY "${CMAKE_BINARY_DIR}/idl/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/aben/idl"
        COMPONENT development FILES_MATCHING PATTERN "*.h" PATTERN "CMakeFiles" EXCLUDE)

set(ABEN_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/aben")
install(EXPORT abenTargets NAMESPACE aben:: DESTINATION "${ABEN_CMAKE_DIR}" COMPONENT development)
configure_package_config_file("${CMAKE_SOURCE_DIR}/cmake/abenConfig.cmake.in"
                              "${CMAKE_BINARY_DIR}/abenConfig.cmake" INSTALL_DESTINATION "${ABEN_CMAKE_DIR}")
write_basic_package_version_file("${CMAKE_BINARY_DIR}/abenConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/abenConfig.cmake" "${CMAKE_BINARY_DIR}/abenConfigVersion.cmake"
        DESTINATION "${ABEN_CMAKE_DIR}" COMPONENT development)

# What the programs and scripts read: they look for it in ../share/aben beside their own folder.
set(ABEN_SHARE_DIR "${CMAKE_INSTALL_DATADIR}/aben")
install(DIRECTORY "${CMAKE_SOURCE_DIR}/idl/" DESTINATION "${ABEN_SHARE_DIR}/idl" COMPONENT data
        FILES_MATCHING PATTERN "*.idl")
install(DIRECTORY "${CMAKE_SOURCE_DIR}/models/" DESTINATION "${ABEN_SHARE_DIR}/models" COMPONENT data)
install(DIRECTORY "${CMAKE_SOURCE_DIR}/docs/" DESTINATION "${ABEN_SHARE_DIR}/docs" COMPONENT data)
install(FILES "${CMAKE_SOURCE_DIR}/README.md" DESTINATION "${ABEN_SHARE_DIR}/docs" COMPONENT data)
install(DIRECTORY "${CMAKE_SOURCE_DIR}/launch_scripts/" DESTINATION "${ABEN_SHARE_DIR}/launch_scripts"
        COMPONENT data FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
        WORLD_READ WORLD_EXECUTE)

# The Debian package: one .deb with everything above. Depends: the run-time libraries the programs
# link (computed by dpkg-shlibdeps) and what the programs read or the scripts call. Recommends
# (installed by apt by default): the -dev packages the headers and abenConfig.cmake need.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME aben)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_CONTACT "aben maintainers <maintainers@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Fetching instructions for domestic service robots (ABEN) over Cyclone DDS")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # aben_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "wordnet-base, procps")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "cmake, g++, cyclonedds-dev, libeigen3-dev, libopenblas-dev, libopencv-dev, nlohmann-json3-dev, libicu-dev, libstemmer-dev")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
