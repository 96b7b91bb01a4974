# A minimal downstream project that uses armxfer the two supported ways:
#
#   installed package:  cmake -S . -B build -DARMXFER_CONSUME_MODE=package -DCMAKE_PREFIX_PATH=<prefix>
#   source subdirectory: cmake -S . -B build -DARMXFER_CONSUME_MODE=subdirectory -DARMXFER_SOURCE_DIR=<armxfer source>
#
# With -DARMXFER_CONSUME_INSTANCES=ON it also builds consumer_instances, which links the compiled
# armxfer::instances (armxfer built with ARMXFER_BUILD_INSTANCES and arm 5, pair 5:3).
# tests/package/tests.cmake configures, builds and runs it both ways.
cmake_minimum_required(VERSION 3.25)
project(consumer CXX)

set(ARMXFER_CONSUME_MODE "package" CACHE STRING "How to get armxfer: package (find_package) or subdirectory (add_subdirectory)")
set_property(CACHE ARMXFER_CONSUME_MODE PROPERTY STRINGS package subdirectory)
# Default: this file lives in <armxfer source>/examples/consumer.
set(ARMXFER_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "armxfer's source tree (subdirectory mode)")
# The version asked of find_package (package mode). The tests set 9.0 to check it is refused.
set(ARMXFER_REQUIRED_VERSION "0.2" CACHE STRING "Version passed to find_package(armxfer) (package mode)")

if(ARMXFER_CONSUME_MODE STREQUAL "package")
  find_package(armxfer ${ARMXFER_REQUIRED_VERSION} CONFIG REQUIRED)
  message(STATUS "consumer: armxfer ${armxfer_VERSION} from ${armxfer_DIR}")
elseif(ARMXFER_CONSUME_MODE STREQUAL "subdirectory")
  if(NOT EXISTS "${ARMXFER_SOURCE_DIR}/CMakeLists.txt")
    message(FATAL_ERROR "ARMXFER_SOURCE_DIR = ${ARMXFER_SOURCE_DIR}: no CMakeLists.txt there")
  endif()
  add_subdirectory("${ARMXFER_SOURCE_DIR}" armxfer-build)
  message(STATUS "consumer: armxfer from source ${ARMXFER_SOURCE_DIR}")
else()
  message(FATAL_ERROR "ARMXFER_CONSUME_MODE = ${ARMXFER_CONSUME_MODE}: must be package or subdirectory")
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE armxfer::armxfer)

option(ARMXFER_CONSUME_INSTANCES "Also build consumer_instances, linking armxfer::instances" OFF)
if(ARMXFER_CONSUME_INSTANCES)
  add_executable(consumer_instances instances.cpp)
  target_link_libraries(consumer_instances PRIVATE armxfer::instances)
endif()
