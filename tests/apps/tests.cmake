# Tests of the `armxfer` command-line program's own commands (LABELS apps). Included by
# tests/CMakeLists.txt.
if(TARGET armxfer_cli)
  add_test(NAME apps/eval_lists_failed_episodes
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_eval.sh $<TARGET_FILE:armxfer_cli> ${PROJECT_BINARY_DIR}/cli-eval-test)
  set_tests_properties(apps/eval_lists_failed_episodes PROPERTIES LABELS apps TIMEOUT 120)
  add_test(NAME apps/commands_refuse_bad_input
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_refusals.sh $<TARGET_FILE:armxfer_cli> ${PROJECT_BINARY_DIR}/cli-refusals-test)
  set_tests_properties(apps/commands_refuse_bad_input PROPERTIES LABELS apps TIMEOUT 300)
  add_test(NAME apps/render_writes_svg
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_render.sh $<TARGET_FILE:armxfer_cli> ${PROJECT_BINARY_DIR}/cli-render-test)
  set_tests_properties(apps/render_writes_svg PROPERTIES LABELS apps TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()

# The study's own C++ tests (tests/apps/*.cpp, the headers of apps/): built with the full test
# layers only, as the program's pair translation unit they compile is the heaviest of the build.
if(TARGET armxfer_cli AND "transfer" IN_LIST ARMXFER_TEST_LAYERS)
  armxfer_add_layer_tests(apps)
  target_include_directories(test_apps PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  target_compile_definitions(test_apps PRIVATE ARMXFER_VERSION="${PROJECT_VERSION}")
endif()
