# Tests of the example programs that read the CLI's files (LABELS examples). Included by
# tests/CMakeLists.txt.
if(TARGET armxfer_cli AND TARGET example_mapping_shift)
  add_dependencies(armxfer_tests example_mapping_shift)
  add_test(NAME examples/mapping_shift_matches_transfer_eval
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/mapping_shift.sh $<TARGET_FILE:armxfer_cli>
                   $<TARGET_FILE:example_mapping_shift> ${PROJECT_BINARY_DIR}/mapping-shift-test)
  set_tests_properties(examples/mapping_shift_matches_transfer_eval PROPERTIES LABELS examples TIMEOUT 300)
endif()
if(TARGET example_box_limit)
  add_dependencies(armxfer_tests example_box_limit)
  add_test(NAME examples/box_limit_null_step_fits_some
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/box_limit.sh $<TARGET_FILE:example_box_limit>)
  set_tests_properties(examples/box_limit_null_step_fits_some PROPERTIES LABELS examples TIMEOUT 60)
endif()
if(TARGET example_downstream_5_3 AND TARGET armxfer::instances)
  add_dependencies(armxfer_tests example_downstream_5_3)
  add_test(NAME examples/downstream_compiles_on_instances
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/instances.sh $<TARGET_FILE:example_downstream_5_3>
                   $<TARGET_OBJECTS:example_downstream_5_3>)
  set_tests_properties(examples/downstream_compiles_on_instances PROPERTIES LABELS examples TIMEOUT 120)
endif()
