# One Catch2 executable per library layer, mirroring include/armxfer/<layer>/.
include(Catch)
# Each executable is a unity build: its files compile in translation units of up to 8 files
# (CMake's default batch), which share Catch2's header and the templates they instantiate.
# -DCMAKE_UNITY_BUILD_BATCH_SIZE=1 compiles the files one by one (a header change then rebuilds
# only the files that include it), 0 each layer as one unit.
add_library(armxfer_catch_main OBJECT catch_main.cpp)
# `cmake --build ... --target armxfer_tests` builds exactly what ctest needs (used by `make test`).
add_custom_target(armxfer_tests)
if(TARGET armxfer_cli)
  add_dependencies(armxfer_tests armxfer_cli)
endif()
if(TARGET armxfer_instances)
  add_dependencies(armxfer_tests armxfer_instances)  # package/install installs it
endif()
target_link_libraries(armxfer_catch_main PUBLIC Catch2::Catch2)
# The tests' standard: Catch2 defines its std::byte printer only in C++17 and later.
target_compile_features(armxfer_catch_main PRIVATE cxx_std_20)

# The layers whose tests are built (the gcc preset builds core only).
set(ARMXFER_TEST_LAYERS "core;kinematics;env;nn;rl;transfer;eval;io" CACHE STRING "test layers to build")
# One Catch2 executable of the tests in tests/LAYER/*.cpp, each case a CTest entry LAYER/<case>.
function(armxfer_add_layer_tests layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${layer}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${layer} ${sources} $<TARGET_OBJECTS:armxfer_catch_main>)
  set_target_properties(test_${layer} PROPERTIES UNITY_BUILD ON)
  target_link_libraries(test_${layer} PRIVATE armxfer_project_options Catch2::Catch2 Threads::Threads)
  target_compile_definitions(test_${layer} PRIVATE ARMXFER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ARMXFER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(armxfer_tests test_${layer})
  # -w NoTests: an entry whose name matches no case fails instead of passing with nothing run.
  catch_discover_tests(test_${layer} TEST_PREFIX "${layer}/" EXTRA_ARGS -w NoTests PROPERTIES LABELS ${layer})
  # ... and the entries are exactly the cases the binary lists.
  add_test(NAME ${layer}/every_case_registered
           COMMAND "${CMAKE_COMMAND}" "-DEXE=$<TARGET_FILE:test_${layer}>" "-DPREFIX=${layer}/"
                   "-DCTEST=${CMAKE_CTEST_COMMAND}" "-DBINARY_DIR=${PROJECT_BINARY_DIR}"
                   -P "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/catch_case_count.cmake")
  set_tests_properties(${layer}/every_case_registered PROPERTIES LABELS ${layer} TIMEOUT 60)
endfunction()

foreach(layer ${ARMXFER_TEST_LAYERS})
  armxfer_add_layer_tests(${layer})
endforeach()

# Compile-failure tests: armxfer_compile_test(LAYER NAME SOURCE [-DEXPECT=re1@@re2 | -DEXPECT_SUCCESS=1]
# [-DDEFINES=A|B]) runs the compiler with -fsyntax-only on LAYER/compile_fail/SOURCE, with the
# library's include paths, through expect_compile_error.cmake (LABELS LAYER).
set(_compile_test_includes
    "${PROJECT_SOURCE_DIR}/include|$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,|>|$<JOIN:$<TARGET_PROPERTY:Boost::headers,INTERFACE_INCLUDE_DIRECTORIES>,|>")
function(armxfer_compile_test layer name source)
  add_test(NAME ${layer}/${name}
           COMMAND "${CMAKE_COMMAND}" "-DCXX=${CMAKE_CXX_COMPILER}"
                   "-DSOURCE=${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${layer}/compile_fail/${source}"
                   "-DINCLUDES=${_compile_test_includes}" ${ARGN}
                   -P "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/expect_compile_error.cmake")
  set_tests_properties(${layer}/${name} PROPERTIES LABELS ${layer} TIMEOUT 300)
endfunction()

file(GLOB extra_cmake CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(f ${extra_cmake})
  include(${f})
endforeach()
