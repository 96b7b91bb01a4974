# Tests of the repository's wording (LABELS docs): scripts/check_wording.sh passes over every folder
# and top-level file that ships, and fails on a file that names a working period or a tracker
# reference.
add_test(NAME docs/product_wording
  COMMAND bash "${PROJECT_SOURCE_DIR}/scripts/check_wording.sh" README.md CONTRIBUTING.md CHANGELOG.md
          CMakeLists.txt CMakePresets.json Makefile .ci apps benchmarks cmake docs examples include scripts
          src tests
  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
set_tests_properties(docs/product_wording PROPERTIES LABELS docs)
add_test(NAME docs/product_wording_catches
  COMMAND bash "${CMAKE_CURRENT_LIST_DIR}/wording_catches.sh" "${PROJECT_SOURCE_DIR}/scripts/check_wording.sh"
          "${CMAKE_CURRENT_BINARY_DIR}/wording-catches")
set_tests_properties(docs/product_wording_catches PROPERTIES LABELS docs)
