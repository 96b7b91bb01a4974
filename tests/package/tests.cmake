# Package tests (LABELS package): armxfer consumed by a downstream project (examples/consumer),
# (a) as an installed package found with find_package, (b) as a source subdirectory, and (c) the
# installed version file refusing an incompatible version. Included by tests/CMakeLists.txt.
set(_pkg_dir "${PROJECT_BINARY_DIR}/package-tests")
set(_pkg_prefix "${_pkg_dir}/prefix")
set(_pkg_script "${CMAKE_CURRENT_LIST_DIR}/consume.cmake")
set(_pkg_consumer "${PROJECT_SOURCE_DIR}/examples/consumer")
# How the consumer is configured: same generator, compiler and build type as this build. Eigen and
# Boost are pointed at the ones this build found.
get_property(_pkg_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(_pkg_multi_config)
  set(_pkg_build_type "Release")
else()
  set(_pkg_build_type "${CMAKE_BUILD_TYPE}")
endif()
set(_pkg_common
  "-DGENERATOR=${CMAKE_GENERATOR}"
  "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
  "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
  "-DBUILD_TYPE=${_pkg_build_type}")
set(_pkg_deps)
foreach(dep Eigen3 Boost)
  if(${dep}_DIR)
    list(APPEND _pkg_deps "-D${dep}_DIR=${${dep}_DIR}")
  endif()
endforeach()
# CONSUMER_ARGS goes through the test command line '|'-separated (a ';' would not survive CTest).
string(REPLACE ";" "|" _pkg_deps_arg "${_pkg_deps}")

add_test(NAME package/install
  COMMAND "${CMAKE_COMMAND}" -DACTION=install "-DARMXFER_BINARY_DIR=${PROJECT_BINARY_DIR}"
          "-DPREFIX=${_pkg_prefix}" "-DBUILD_TYPE=${_pkg_build_type}" -P "${_pkg_script}")
set_tests_properties(package/install PROPERTIES
  LABELS package FIXTURES_SETUP armxfer_installed TIMEOUT 300)

# The installed armxfer::instances, when it is built with the pair the consumer uses.
set(_pkg_instances "")
if(TARGET armxfer::instances AND "5" IN_LIST ARMXFER_INSTANCE_ARMS AND "5:3" IN_LIST ARMXFER_INSTANCE_PAIRS)
  set(_pkg_instances "|-DARMXFER_CONSUME_INSTANCES=ON")
endif()
add_test(NAME package/find_package
  COMMAND "${CMAKE_COMMAND}" -DACTION=consume ${_pkg_common}
          "-DSOURCE_DIR=${_pkg_consumer}" "-DBINARY_DIR=${_pkg_dir}/consumer-package"
          "-DCONSUMER_ARGS=-DARMXFER_CONSUME_MODE=package|-DCMAKE_PREFIX_PATH=${_pkg_prefix}|${_pkg_deps_arg}${_pkg_instances}"
          -P "${_pkg_script}")
set_tests_properties(package/find_package PROPERTIES
  LABELS package FIXTURES_REQUIRED armxfer_installed TIMEOUT 300)

add_test(NAME package/version_mismatch
  COMMAND "${CMAKE_COMMAND}" -DACTION=configure_fails ${_pkg_common}
          "-DSOURCE_DIR=${_pkg_consumer}" "-DBINARY_DIR=${_pkg_dir}/consumer-version-9"
          "-DCONSUMER_ARGS=-DARMXFER_CONSUME_MODE=package|-DARMXFER_REQUIRED_VERSION=9.0|-DCMAKE_PREFIX_PATH=${_pkg_prefix}|${_pkg_deps_arg}"
          "-DEXPECT=compatible with requested version \"9\\.0\""
          -P "${_pkg_script}")
set_tests_properties(package/version_mismatch PROPERTIES
  LABELS package FIXTURES_REQUIRED armxfer_installed TIMEOUT 300)

add_test(NAME package/add_subdirectory
  COMMAND "${CMAKE_COMMAND}" -DACTION=consume ${_pkg_common}
          "-DSOURCE_DIR=${_pkg_consumer}" "-DBINARY_DIR=${_pkg_dir}/consumer-subdirectory"
          "-DCONSUMER_ARGS=-DARMXFER_CONSUME_MODE=subdirectory|-DARMXFER_SOURCE_DIR=${PROJECT_SOURCE_DIR}|${_pkg_deps_arg}"
          -P "${_pkg_script}")
set_tests_properties(package/add_subdirectory PROPERTIES LABELS package TIMEOUT 300)
