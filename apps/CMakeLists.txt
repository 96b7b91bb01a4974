# The armxfer command-line program. Single-arm commands (train, eval, render) are instantiated for
# 2 to 7 joints (arm_N.cpp); the two-arm commands (study, record, fit-mapping, transfer-eval) for
# the source:target pairs in ARMXFER_CLI_PAIRS, two generated translation units each (a pair
# instantiates the whole study; its UNN stages compile separately).
set(ARMXFER_CLI_PAIRS "2:3" CACHE STRING "source:target arm pairs of the two-arm CLI commands (2..7 each)")
option(ARMXFER_CLI_ALL_PAIRS "Instantiate the two-arm commands for every pair of 2..7 joints (30 pairs)" OFF)
set(_pairs ${ARMXFER_CLI_PAIRS})
if(ARMXFER_CLI_ALL_PAIRS)
  set(_pairs "")
  foreach(n RANGE 2 7)
    foreach(m RANGE 2 7)
      if(NOT n EQUAL m)
        list(APPEND _pairs "${n}:${m}")
      endif()
    endforeach()
  endforeach()
endif()
set(_pair_sources "")
include(${PROJECT_SOURCE_DIR}/cmake/arm_pairs.cmake)
armxfer_configure_pairs(ARMXFER_CLI_PAIRS "${_pairs}" ${CMAKE_CURRENT_SOURCE_DIR}/pair.cpp.in pair _pair_sources)
# The study's UNN stages, in their own translation unit (study_unn.hpp) so both compile in parallel.
armxfer_configure_pairs(ARMXFER_CLI_PAIRS "${_pairs}" ${CMAKE_CURRENT_SOURCE_DIR}/unn.cpp.in unn _pair_sources)
string(REGEX REPLACE "([2-7]):([2-7]);?" "ARMXFER_PAIR(\\1, \\2)\n" _pair_list "${_pairs}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/pairs.inc.tmp "${_pair_list}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/pairs.inc.tmp ${CMAKE_CURRENT_BINARY_DIR}/pairs.inc COPYONLY)

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(armxfer_cli ${app_sources} ${_pair_sources})
set_target_properties(armxfer_cli PROPERTIES OUTPUT_NAME armxfer)
target_include_directories(armxfer_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(armxfer_cli PRIVATE armxfer_project_options CLI11::CLI11 Threads::Threads)
# The version the study writes into its files and stage keys: project(armxfer VERSION ...).
target_compile_definitions(armxfer_cli PRIVATE ARMXFER_VERSION="${PROJECT_VERSION}")
install(TARGETS armxfer_cli)
