# The installable CMake package: `cmake --install build --prefix P` writes P/lib/cmake/foliate/ with
# foliateConfig.cmake, foliateConfigVersion.cmake and the exported targets foliate::<stage> and foliate::foliate
# (the install rules of the libraries, headers and CLI sit beside their targets). tests/package builds a
# consumer against such a prefix.
include(CMakePackageConfigHelpers)
set(FOLIATE_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/foliate")
install(EXPORT foliateTargets NAMESPACE foliate:: DESTINATION "${FOLIATE_CMAKE_INSTALL_DIR}")
configure_package_config_file("${CMAKE_CURRENT_LIST_DIR}/foliateConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/package/foliateConfig.cmake"
                              INSTALL_DESTINATION "${FOLIATE_CMAKE_INSTALL_DIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/package/foliateConfigVersion.cmake"
                                 COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/package/foliateConfig.cmake"
              "${PROJECT_BINARY_DIR}/package/foliateConfigVersion.cmake"
              "${CMAKE_CURRENT_LIST_DIR}/FoliateCholmod.cmake" "${CMAKE_CURRENT_LIST_DIR}/FoliateOpenVDB.cmake"
        DESTINATION "${FOLIATE_CMAKE_INSTALL_DIR}")
