# Checks that CTest runs every Catch2 case of one test binary: the cases CTest registered for it
# (catch_discover_tests) are exactly the cases the binary lists, one CTest entry per case.
#   cmake -DEXE=<test binary> -DPREFIX=<layer>/ -DCTEST=<ctest> -DBINARY_DIR=<build dir> -P catch_case_count.cmake
# A name with ';' would be split by catch_discover_tests into entries that match no case, so it is
# refused outright; every discovered entry also runs with `-w NoTests`, which fails an entry that
# matches nothing.
foreach(v EXE PREFIX CTEST BINARY_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "catch_case_count.cmake: -D${v}=... is required")
  endif()
endforeach()

execute_process(COMMAND "${EXE}" --list-test-names-only OUTPUT_VARIABLE listed RESULT_VARIABLE rc)
if(NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "${EXE} --list-test-names-only failed: ${rc}")
endif()
string(FIND "${listed}" ";" semicolon)
if(NOT semicolon EQUAL -1)
  message(FATAL_ERROR "a test name of ${EXE} contains ';', which CTest splits into cases that do not exist:\n${listed}")
endif()
# One case a non-empty line (counted by newlines, so that nothing is split as a CMake list).
string(REGEX REPLACE "\n[\n \t\r]*" "\n" listed "\n${listed}\n")
string(REGEX REPLACE "[^\n]" "" newlines "${listed}")
string(LENGTH "${newlines}" n_listed)
math(EXPR n_listed "${n_listed} - 1")

execute_process(COMMAND "${CTEST}" --test-dir "${BINARY_DIR}" -N --show-only=json-v1 -R "^${PREFIX}"
                OUTPUT_VARIABLE json RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ctest -N failed: ${rc}")
endif()
string(JSON n_tests LENGTH "${json}" tests)
set(n_registered 0)
set(missing_flag "")
if(n_tests GREATER 0)
  math(EXPR last "${n_tests} - 1")
  foreach(i RANGE ${last})
    string(JSON name GET "${json}" tests ${i} name)
    string(JSON n_args ERROR_VARIABLE no_command LENGTH "${json}" tests ${i} command)
    if(no_command OR n_args LESS 2)
      continue()
    endif()
    string(JSON exe GET "${json}" tests ${i} command 0)
    string(JSON spec GET "${json}" tests ${i} command 1)
    # catch_discover_tests escapes ',', '[' and ']' in the test spec.
    string(REGEX REPLACE "\\\\([],[])" "\\1" spec "${spec}")
    if(exe STREQUAL EXE AND name STREQUAL "${PREFIX}${spec}")
      math(EXPR n_registered "${n_registered} + 1")
      string(JSON args GET "${json}" tests ${i} command)
      if(NOT args MATCHES "\"-w\"[ \t\n,]*\"NoTests\"")
        string(APPEND missing_flag "\n  ${name}")
      endif()
    endif()
  endforeach()
endif()

if(NOT n_registered EQUAL n_listed)
  message(FATAL_ERROR "${EXE} lists ${n_listed} test cases, CTest registered ${n_registered} under ${PREFIX}")
endif()
if(missing_flag)
  message(FATAL_ERROR "these entries do not fail on an unmatched filter (-w NoTests):${missing_flag}")
endif()
message(STATUS "${PREFIX}: ${n_registered} Catch2 cases, each a CTest entry")
