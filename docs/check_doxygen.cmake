# Runs Doxygen and fails when it warns. `cmake -DMODE=... -P check_doxygen.cmake`:
#
#   MODE=check   run DOXYGEN_EXECUTABLE on DOXYFILE (whose WARN_LOGFILE is LOG); fail with the
#                warnings printed if LOG is not empty. With DOXYGEN_EXECUTABLE empty, print that the
#                check is skipped and exit 1 (the test's SKIP_RETURN_CODE in that configuration).
#   MODE=report  print LOG's warnings and fail if there is one (used by the `docs` target, so that
#                `make docs` fails on a warning).
cmake_minimum_required(VERSION 3.25)

function(read_warnings out_var)
  set(text "")
  if(EXISTS "${LOG}")
    file(READ "${LOG}" text)
    string(STRIP "${text}" text)
  endif()
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

if(MODE STREQUAL "report")
  read_warnings(warnings)
  if(warnings)
    message(FATAL_ERROR "Doxygen warnings (${LOG}):\n${warnings}\n")
  endif()
  return()
endif()

if(NOT MODE STREQUAL "check")
  message(FATAL_ERROR "check_doxygen.cmake: MODE = ${MODE}: must be check or report")
endif()

if(NOT DOXYGEN_EXECUTABLE)
  message("docs/doxygen_warnings: SKIPPED: Doxygen was not found when the build was configured")
  message(FATAL_ERROR "skipped")  # exit code 1 = SKIP_RETURN_CODE
endif()

get_filename_component(log_dir "${LOG}" DIRECTORY)
file(REMOVE_RECURSE "${log_dir}")
file(MAKE_DIRECTORY "${log_dir}")
execute_process(COMMAND "${DOXYGEN_EXECUTABLE}" "${DOXYFILE}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "docs/doxygen_warnings: doxygen ${DOXYFILE} failed (exit ${rc})\n${out}")
endif()
if(NOT EXISTS "${LOG}")
  message(FATAL_ERROR "docs/doxygen_warnings: doxygen wrote no log at ${LOG}\n${out}")
endif()
read_warnings(warnings)
string(STRIP "${out}" out)
if(out)
  # Anything doxygen prints despite QUIET=YES (e.g. configuration problems) is a warning too.
  set(warnings "${out}\n${warnings}")
  string(STRIP "${warnings}" warnings)
endif()
if(warnings)
  string(REGEX MATCHALL "\n" lines "\n${warnings}")
  list(LENGTH lines count)
  # Plain message(): printed as is (FATAL_ERROR text gets re-wrapped, which breaks file:line).
  message("docs/doxygen_warnings: Doxygen reported ${count} warning line(s):\n${warnings}\n")
  message(FATAL_ERROR "docs/doxygen_warnings: ${count} Doxygen warning line(s); see above")
endif()
message(STATUS "docs/doxygen_warnings: no Doxygen warnings")
