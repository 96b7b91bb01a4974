# Install and export rules: find_package(armxfer CONFIG REQUIRED) from an installed prefix.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY include/armxfer DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS armxfer EXPORT armxferTargets)
install(EXPORT armxferTargets NAMESPACE armxfer:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armxfer)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/armxferConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/armxferConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armxfer)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/armxferConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/armxferConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/armxferConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armxfer)
