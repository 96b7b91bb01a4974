# Fuzz targets (libFuzzer), one per loader and for --set parsing and the environments' step
# (LABELS fuzz). Each tests/fuzz/NAME_fuzz.cpp defines LLVMFuzzerTestOneInput; its seed corpus is
# tests/fuzz/corpus/NAME/ and the inputs that once made it fail are tests/fuzz/regressions/NAME/.
# - With ARMXFER_BUILD_FUZZERS (the `fuzz` preset, clang): fuzz_NAME, linked with libFuzzer,
#   which scripts/fuzz.sh runs (`make fuzz-smoke`: 20 s each).
# - In the sanitizer build: fuzz_replay_NAME, the same code with replay_main.cpp, and the CTest
#   entry fuzz/NAME_replays_corpus_and_regressions, which runs it on both folders.
# Included by tests/CMakeLists.txt.
set(ARMXFER_FUZZ_TARGETS container checkpoint dataset mapping json csv overrides env_step)
option(ARMXFER_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz/ (clang only)" OFF)
option(ARMXFER_FUZZ_REPLAY "Build the fuzz targets' replay tests (the sanitizer build)" OFF)
if(ARMXFER_BUILD_FUZZERS)
  add_custom_target(armxfer_fuzzers)
endif()
foreach(name ${ARMXFER_FUZZ_TARGETS})
  set(src ${CMAKE_CURRENT_LIST_DIR}/${name}_fuzz.cpp)
  if(ARMXFER_BUILD_FUZZERS)
    add_executable(fuzz_${name} ${src})
    target_link_libraries(fuzz_${name} PRIVATE armxfer_project_options)
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/apps)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(armxfer_fuzzers fuzz_${name})
  endif()
  if(ARMXFER_FUZZ_REPLAY)
    add_executable(fuzz_replay_${name} ${src} ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp)
    target_link_libraries(fuzz_replay_${name} PRIVATE armxfer_project_options)
    target_include_directories(fuzz_replay_${name} PRIVATE ${PROJECT_SOURCE_DIR}/apps)
    add_dependencies(armxfer_tests fuzz_replay_${name})
    set(dirs ${CMAKE_CURRENT_LIST_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/regressions/${name})
      list(APPEND dirs ${CMAKE_CURRENT_LIST_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz/${name}_replays_corpus_and_regressions COMMAND fuzz_replay_${name} ${dirs})
    set_tests_properties(fuzz/${name}_replays_corpus_and_regressions PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
endforeach()
