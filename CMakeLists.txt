cmake_minimum_required(VERSION 3.25)
project(armxfer VERSION 0.2.0 DESCRIPTION "Policy transfer between planar robot arms" LANGUAGES CXX)

# ---- The library: header-only, Eigen 3.4 + Boost.Hana -------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED CONFIG COMPONENTS headers)
find_package(nlohmann_json 3 CONFIG REQUIRED)

add_library(armxfer INTERFACE)
add_library(armxfer::armxfer ALIAS armxfer)
target_include_directories(armxfer INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(armxfer INTERFACE cxx_std_20)
target_link_libraries(armxfer INTERFACE Eigen3::Eigen Boost::headers nlohmann_json::nlohmann_json)

include(cmake/install.cmake)

# ---- The flags of armxfer's own compiled code: its programs and the instances library ------------
# Our own targets use strict IEEE arithmetic (no FMA contraction), so a single Env and a lane of a
# VecEnv give bit-identical numbers whichever code path (scalar or SIMD) the compiler picks, and
# -fno-math-errno lets sqrt vectorize (armxfer never reads errno).
add_library(armxfer_project_options INTERFACE)
target_compile_options(armxfer_project_options INTERFACE -ffp-contract=off -fno-math-errno -Wall -Wextra -Wpedantic)
# GCC 12.0-12.2 floods -march=native AVX-512 builds with false (maybe-)uninitialized warnings from
# its own intrinsics headers (GCC bug 105593, fixed in 12.3).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 12.3)
  target_compile_options(armxfer_project_options INTERFACE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
target_link_libraries(armxfer_project_options INTERFACE armxfer::armxfer)

# ---- Optional: the compiled instances library (src/instances) ------------------------------------
option(ARMXFER_BUILD_INSTANCES "Build armxfer::instances: compiled instantiations for ARMXFER_INSTANCE_ARMS and _PAIRS"
       ${PROJECT_IS_TOP_LEVEL})
if(ARMXFER_BUILD_INSTANCES)
  add_subdirectory(src/instances)
endif()

if(NOT PROJECT_IS_TOP_LEVEL)
  return()
endif()

# ---- Everything below is this project's own programs ----------------------------------------------
option(ARMXFER_BUILD_TESTS "Build the Catch2 tests" ON)
option(ARMXFER_BUILD_APPS "Build the armxfer command-line program" ON)
option(ARMXFER_BUILD_EXAMPLES "Build the examples" ON)
option(ARMXFER_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)

find_package(Threads REQUIRED)
if(ARMXFER_BUILD_APPS OR ARMXFER_BUILD_EXAMPLES)
  find_package(CLI11 CONFIG REQUIRED)
endif()

if(ARMXFER_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(ARMXFER_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ARMXFER_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(benchmarks)
endif()
if(ARMXFER_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
add_subdirectory(docs)
