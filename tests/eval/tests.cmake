# Browser check of the HTML report (LABELS eval). Included by tests/CMakeLists.txt.
#
# eval/write_fixture_report runs the hidden Catch2 case "[fixture]" of test_eval, which writes a
# synthetic report (three charts, tables) into ${PROJECT_BINARY_DIR}/eval_report_fixture;
# eval/report_html_chromium then renders its report.html with headless Chromium through
# check_report_html.sh: every figure must render (non-empty SVG bounding box) and a 1280x2000
# screenshot must not be blank. Skipped (exit 77) where chromium is not installed.

# armxfer_add_html_check(<name> <html_path> <fixture> [LABELS <label>...] [TIMEOUT <seconds>])
#
# Adds CTest <name>: check_report_html.sh on <html_path>, writing its DOM dump, screenshot and logs
# to ${PROJECT_BINARY_DIR}/html-checks/<name with '/' as '_'>. It requires CTest fixture <fixture>
# (the test that writes the report; pass "" for none), is skipped with exit code 77 when chromium
# is missing, and gets LABELS (default: eval) and TIMEOUT (default: 300).
function(armxfer_add_html_check name html_path fixture)
  cmake_parse_arguments(PARSE_ARGV 3 _hc "" "TIMEOUT" "LABELS")
  if(NOT _hc_LABELS)
    set(_hc_LABELS eval)
  endif()
  if(NOT _hc_TIMEOUT)
    set(_hc_TIMEOUT 300)
  endif()
  string(REPLACE "/" "_" _hc_dir "${name}")
  add_test(NAME ${name}
           COMMAND bash "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/check_report_html.sh" "${html_path}"
                   "${PROJECT_BINARY_DIR}/html-checks/${_hc_dir}")
  set_tests_properties(${name} PROPERTIES LABELS "${_hc_LABELS}" SKIP_RETURN_CODE 77 TIMEOUT ${_hc_TIMEOUT})
  if(fixture)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED "${fixture}")
  endif()
endfunction()

if(TARGET test_eval)
  add_test(NAME eval/write_fixture_report COMMAND test_eval "[fixture]")
  set_tests_properties(eval/write_fixture_report PROPERTIES
    LABELS eval FIXTURES_SETUP eval_report_fixture TIMEOUT 120)
  armxfer_add_html_check(eval/report_html_chromium "${PROJECT_BINARY_DIR}/eval_report_fixture/report.html"
                         eval_report_fixture)
endif()
