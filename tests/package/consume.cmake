# Package tests driver, run as `cmake -D... -P consume.cmake`. Every step is an execute_process;
# any unexpected result stops the script with FATAL_ERROR (so the CTest test fails).
#
#   ACTION=install          remove PREFIX, then `cmake --install ARMXFER_BINARY_DIR --prefix PREFIX`
#   ACTION=consume          configure + build + run the consumer (SOURCE_DIR) in BINARY_DIR
#   ACTION=configure_fails  configure the consumer and require failure whose output (whitespace runs
#                           made single spaces) matches the regex EXPECT
#
# Consumer configure inputs: GENERATOR, MAKE_PROGRAM, CXX_COMPILER, BUILD_TYPE, and CONSUMER_ARGS
# (extra -D arguments separated by '|', e.g. -DARMXFER_CONSUME_MODE=package|-DCMAKE_PREFIX_PATH=/p).
cmake_minimum_required(VERSION 3.25)

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "package test: ${what} failed (exit ${rc})\n  command: ${cmd}\n${out}")
  endif()
  message(STATUS "package test: ${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

foreach(var ACTION)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consume.cmake: -D${var}=... is required")
  endif()
endforeach()

if(ACTION STREQUAL "install")
  file(REMOVE_RECURSE "${PREFIX}")
  set(config_args)
  if(BUILD_TYPE)
    set(config_args --config "${BUILD_TYPE}")
  endif()
  run_step("install ${ARMXFER_BINARY_DIR} to ${PREFIX}"
           "${CMAKE_COMMAND}" --install "${ARMXFER_BINARY_DIR}" --prefix "${PREFIX}" ${config_args})
  foreach(f include/armxfer/core/types.hpp lib/cmake/armxfer/armxferConfig.cmake
            lib/cmake/armxfer/armxferConfigVersion.cmake lib/cmake/armxfer/armxferTargets.cmake)
    if(NOT EXISTS "${PREFIX}/${f}")
      message(FATAL_ERROR "package test: ${PREFIX}/${f} was not installed")
    endif()
  endforeach()
  return()
endif()

# Configure arguments shared by consume and configure_fails.
set(configure_args -S "${SOURCE_DIR}" -B "${BINARY_DIR}")
if(GENERATOR)
  list(APPEND configure_args -G "${GENERATOR}")
endif()
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_COMPILER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(BUILD_TYPE)
  list(APPEND configure_args "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")
endif()
string(REPLACE "|" ";" consumer_args "${CONSUMER_ARGS}")
list(APPEND configure_args ${consumer_args})

# Always start from an empty build directory: a stale cache would hide configure problems.
file(REMOVE_RECURSE "${BINARY_DIR}")

if(ACTION STREQUAL "configure_fails")
  execute_process(COMMAND "${CMAKE_COMMAND}" ${configure_args}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(rc EQUAL 0)
    message(FATAL_ERROR "package test: configure with ${consumer_args} succeeded but must fail\n${out}")
  endif()
  string(REGEX REPLACE "[ \t\r\n]+" " " flat "${out}")  # CMake wraps its messages
  if(NOT flat MATCHES "${EXPECT}")
    message(FATAL_ERROR "package test: configure failed (as it must), but not for the expected reason "
                        "(output does not match '${EXPECT}')\n${out}")
  endif()
  message(STATUS "package test: configure with ${consumer_args} refused, as it must be:\n${out}")
  return()
endif()

if(NOT ACTION STREQUAL "consume")
  message(FATAL_ERROR "consume.cmake: ACTION = ${ACTION}: must be install, consume or configure_fails")
endif()

run_step("configure consumer (${consumer_args})" "${CMAKE_COMMAND}" ${configure_args})
message("${step_output}")
set(build_args --build "${BINARY_DIR}")
if(BUILD_TYPE)
  list(APPEND build_args --config "${BUILD_TYPE}")
endif()
run_step("build consumer" "${CMAKE_COMMAND}" ${build_args})

# run_program(NAME EXPECT): runs the consumer's program NAME, which must print a line matching
# EXPECT. Single-config generators put it in BINARY_DIR, multi-config ones in BINARY_DIR/<config>.
function(run_program name expect)
  set(exe "${BINARY_DIR}/${name}${CMAKE_EXECUTABLE_SUFFIX}")
  if(NOT EXISTS "${exe}" AND BUILD_TYPE)
    set(exe "${BINARY_DIR}/${BUILD_TYPE}/${name}${CMAKE_EXECUTABLE_SUFFIX}")
  endif()
  if(NOT EXISTS "${exe}")
    message(FATAL_ERROR "package test: program ${name} not found in ${BINARY_DIR}")
  endif()
  run_step("run ${name}" "${exe}")
  message("${step_output}")
  if(NOT step_output MATCHES "${expect}")
    message(FATAL_ERROR "package test: the output of ${name} does not match '${expect}'")
  endif()
endfunction()

run_program(consumer "armxfer consumer: replay ok, range ok")
# consumer_instances, when the consumer was configured with ARMXFER_CONSUME_INSTANCES=ON.
if(CONSUMER_ARGS MATCHES "ARMXFER_CONSUME_INSTANCES=ON")
  run_program(consumer_instances "armxfer consumer_instances: 4 episodes on 5 joints, 4 through Mapping<5, 3>")
endif()
