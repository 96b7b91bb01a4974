# API docs: `cmake --build <dir> --target docs` writes HTML to <dir>/docs/html (needs Doxygen).
# Test docs/doxygen_warnings (LABELS docs) fails when Doxygen warns (undocumented public API, bad
# doc commands); it is skipped when Doxygen is not installed.
find_package(Doxygen)

# INPUT: the public headers, README.md if it exists at configure time, every docs/*.md guide, the
# results pages (docs/results/*.md), CONTRIBUTING.md and CHANGELOG.md.
set(_doc_input "${PROJECT_SOURCE_DIR}/include/armxfer")
set(ARMXFER_DOXYGEN_MAINPAGE "")
# (A glob, so the build re-runs CMake when README.md appears or goes.)
file(GLOB _doc_readme CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/README.m[d]")
if(_doc_readme)
  list(APPEND _doc_input "${_doc_readme}")
  set(ARMXFER_DOXYGEN_MAINPAGE "${_doc_readme}")
endif()
file(GLOB _doc_guides CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.md" "${CMAKE_CURRENT_SOURCE_DIR}/results/*.md"
     "${PROJECT_SOURCE_DIR}/CONTRIBUTING.m[d]" "${PROJECT_SOURCE_DIR}/CHANGELOG.m[d]")
list(APPEND _doc_input ${_doc_guides})
set(ARMXFER_DOXYGEN_INPUT "")
foreach(path ${_doc_input})
  string(APPEND ARMXFER_DOXYGEN_INPUT " \\\n                         \"${path}\"")
endforeach()

# Doxyfile for the `docs` target.
set(ARMXFER_DOXYGEN_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}")
set(ARMXFER_DOXYGEN_WARN_LOGFILE "${CMAKE_CURRENT_BINARY_DIR}/doxygen-warnings.log")
configure_file(Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile" @ONLY)
# Doxyfile for the warnings test: same settings, its own output and log, so a test run and a docs
# build never write the same files.
set(ARMXFER_DOXYGEN_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/check")
set(ARMXFER_DOXYGEN_WARN_LOGFILE "${CMAKE_CURRENT_BINARY_DIR}/check/doxygen-warnings.log")
configure_file(Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile.check" @ONLY)

if(DOXYGEN_FOUND)
  file(GLOB_RECURSE _doc_headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/armxfer/*.hpp"
       "${PROJECT_SOURCE_DIR}/include/armxfer/*.hxx")
  add_custom_command(
    OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/html/index.html"
    COMMAND "${CMAKE_COMMAND}" -E rm -f "${CMAKE_CURRENT_BINARY_DIR}/doxygen-warnings.log"
    COMMAND Doxygen::doxygen "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
    COMMAND "${CMAKE_COMMAND}" -DLOG=${CMAKE_CURRENT_BINARY_DIR}/doxygen-warnings.log
            -DMODE=report -P "${CMAKE_CURRENT_SOURCE_DIR}/check_doxygen.cmake"
    DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile" ${_doc_headers} ${_doc_guides} ${ARMXFER_DOXYGEN_MAINPAGE}
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    COMMENT "Doxygen: API docs in ${CMAKE_CURRENT_BINARY_DIR}/html"
    VERBATIM)
  add_custom_target(docs DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/html/index.html")
else()
  message(STATUS "Doxygen not found: no `docs` target; test docs/doxygen_warnings will be skipped")
endif()

if(ARMXFER_BUILD_TESTS)
  if(DOXYGEN_FOUND)
    add_test(NAME docs/doxygen_warnings
      COMMAND "${CMAKE_COMMAND}" "-DDOXYGEN_EXECUTABLE=${DOXYGEN_EXECUTABLE}"
              "-DDOXYFILE=${CMAKE_CURRENT_BINARY_DIR}/Doxyfile.check"
              "-DLOG=${CMAKE_CURRENT_BINARY_DIR}/check/doxygen-warnings.log" -DMODE=check
              -P "${CMAKE_CURRENT_SOURCE_DIR}/check_doxygen.cmake"
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
    set_tests_properties(docs/doxygen_warnings PROPERTIES LABELS docs TIMEOUT 300)
  else()
    # CMake 3.25 scripts cannot choose their exit code; with no doxygen the script only prints why
    # and exits 1, which is this test's skip code (a real check never runs in this branch).
    add_test(NAME docs/doxygen_warnings
      COMMAND "${CMAKE_COMMAND}" -DDOXYGEN_EXECUTABLE= -DMODE=check
              -P "${CMAKE_CURRENT_SOURCE_DIR}/check_doxygen.cmake")
    set_tests_properties(docs/doxygen_warnings PROPERTIES LABELS docs SKIP_RETURN_CODE 1)
  endif()
endif()
