# Fuzz targets (libFuzzer), one per loader and for --set parsing and the environments' step
# (LABELS fuzz). Each tests/fuzz/NAME_fuzz.cpp defines LLVMFuzzerTestOneInput; its seed corpus is
# tests/fuzz/corpus/NAME/ and the inputs that once made it fail are tests/fuzz/regressions/NAME/.
# With ARMXFER_BUILD_FUZZERS (the sanitize preset: clang, ASan + UBSan) each is fuzz_NAME, linked
# with libFuzzer, and
# - the CTest entry fuzz/NAME_replays_corpus_and_regressions runs it once on both folders
#   (-runs=0: every input once, no mutation);
# - scripts/fuzz.sh fuzzes it (`make fuzz-smoke`: 20 s each).
# Included by tests/CMakeLists.txt.
set(ARMXFER_FUZZ_TARGETS container checkpoint dataset mapping json csv overrides env_step)
option(ARMXFER_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz/ and their replay tests (clang only)" OFF)
if(NOT ARMXFER_BUILD_FUZZERS)
  return()
endif()
add_custom_target(armxfer_fuzzers)
foreach(name ${ARMXFER_FUZZ_TARGETS})
  add_executable(fuzz_${name} ${CMAKE_CURRENT_LIST_DIR}/${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE armxfer_project_options)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  # libFuzzer's coverage on top of the build's sanitizers; -fsanitize=fuzzer links its main.
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(armxfer_fuzzers fuzz_${name})
  add_dependencies(armxfer_tests fuzz_${name})
  set(dirs ${CMAKE_CURRENT_LIST_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/regressions/${name})
    list(APPEND dirs ${CMAKE_CURRENT_LIST_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz/${name}_replays_corpus_and_regressions COMMAND fuzz_${name} -runs=0 ${dirs})
  set_tests_properties(fuzz/${name}_replays_corpus_and_regressions PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
