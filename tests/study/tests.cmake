# Tests of `armxfer study` (LABELS study): the --quick study's outputs and numbers, its report in
# headless Chromium, the stage cache, a kill -9 in the middle of a run, two runs on one folder at once, the refusal of a bad
# configuration, and the stage keys that --plan prints. Included by
# tests/CMakeLists.txt after tests/eval/tests.cmake (alphabetical), which defines
# armxfer_add_html_check.
if(TARGET armxfer_cli)
  set(_study_dir ${PROJECT_BINARY_DIR}/study-test)
  add_test(NAME study/quick_outputs
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/study_quick.sh $<TARGET_FILE:armxfer_cli> ${_study_dir})
  set_tests_properties(study/quick_outputs PROPERTIES LABELS study TIMEOUT 900 SKIP_RETURN_CODE 77
                       FIXTURES_SETUP study_quick_report RUN_SERIAL TRUE)
  armxfer_add_html_check(study/report_html_chromium ${_study_dir}/quick/report.html study_quick_report LABELS study)
  add_test(NAME study/kill_resume_identical
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/kill_resume.sh $<TARGET_FILE:armxfer_cli> ${PROJECT_BINARY_DIR}/study-kill)
  set_tests_properties(study/kill_resume_identical PROPERTIES LABELS study TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  add_test(NAME study/two_runs_share_a_folder
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/two_runs.sh $<TARGET_FILE:armxfer_cli> ${PROJECT_BINARY_DIR}/study-two-runs)
  set_tests_properties(study/two_runs_share_a_folder PROPERTIES LABELS study TIMEOUT 900 RUN_SERIAL TRUE)
  add_test(NAME study/bad_config_refused
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/bad_config.sh $<TARGET_FILE:armxfer_cli> ${PROJECT_BINARY_DIR}/study-bad-config)
  set_tests_properties(study/bad_config_refused PROPERTIES LABELS study TIMEOUT 600)
  add_test(NAME study/plan_stage_keys
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/stage_keys.sh $<TARGET_FILE:armxfer_cli> ${PROJECT_BINARY_DIR}/study-stage-keys)
  set_tests_properties(study/plan_stage_keys PROPERTIES LABELS study TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
# The sweep's table (scripts/sweep.py), with a stand-in for armxfer: needs no build.
add_test(NAME study/sweep_table_keeps_finished_pairs
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/sweep_table.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/study-sweep-table)
set_tests_properties(study/sweep_table_keeps_finished_pairs PROPERTIES LABELS study TIMEOUT 120 SKIP_RETURN_CODE 77)
