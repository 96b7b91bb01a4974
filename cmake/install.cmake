# Install and export rules: find_package(armxfer CONFIG REQUIRED) from an installed prefix.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY include/armxfer DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The top-level target_include_directories() runs before GNUInstallDirs is included, so on a first
# configure (CMAKE_INSTALL_INCLUDEDIR not yet cached) its $<INSTALL_INTERFACE:...> is empty and the
# exported target would carry no include directory. Add the installed one here unless it is there.
get_target_property(_armxfer_include_dirs armxfer INTERFACE_INCLUDE_DIRECTORIES)
if(NOT "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>" IN_LIST _armxfer_include_dirs)
  target_include_directories(armxfer INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endif()
unset(_armxfer_include_dirs)
install(TARGETS armxfer EXPORT armxferTargets)
install(EXPORT armxferTargets NAMESPACE armxfer:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armxfer)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/armxferConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/armxferConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armxfer)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/armxferConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/armxferConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/armxferConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armxfer)
