# armxfer::instances: a static library of the explicit instantiations listed in
# include/armxfer/instances.txx, for the arm sizes in ARMXFER_INSTANCE_ARMS and the source:target
# pairs in ARMXFER_INSTANCE_PAIRS. A program that links it compiles none of them itself (see the
# README's "Compilers and compile time"); the headers stay usable without it.
set(ARMXFER_INSTANCE_ARMS "5" CACHE STRING "arm sizes (joints, 2..7) whose PPO, training and evaluation armxfer::instances holds")
set(ARMXFER_INSTANCE_PAIRS "5:3" CACHE STRING "source:target arm pairs whose Mapping and recording armxfer::instances holds")

set(_dir ${CMAKE_CURRENT_BINARY_DIR})
set(_sources "")
set(_arm_list "")
foreach(n ${ARMXFER_INSTANCE_ARMS})
  if(NOT n MATCHES "^[2-7]$")
    message(FATAL_ERROR "ARMXFER_INSTANCE_ARMS: '${n}' is not an arm size of 2..7 joints")
  endif()
  set(ARM_N ${n})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/arm.cpp.in ${_dir}/arm_${n}.cpp @ONLY)
  list(APPEND _sources ${_dir}/arm_${n}.cpp)
  string(APPEND _arm_list " X(${n})")
endforeach()
include(${PROJECT_SOURCE_DIR}/cmake/arm_pairs.cmake)
armxfer_configure_pairs(ARMXFER_INSTANCE_PAIRS "${ARMXFER_INSTANCE_PAIRS}" ${CMAKE_CURRENT_SOURCE_DIR}/pair.cpp.in pair _sources)
string(REGEX REPLACE "([2-7]):([2-7]);?" " X(\\1, \\2)" _pair_list "${ARMXFER_INSTANCE_PAIRS}")
if(NOT _sources)
  message(FATAL_ERROR "ARMXFER_BUILD_INSTANCES is ON but ARMXFER_INSTANCE_ARMS and ARMXFER_INSTANCE_PAIRS are empty")
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/instance_list.hpp.in ${_dir}/include/armxfer/instance_list.hpp @ONLY)

add_library(armxfer_instances STATIC ${_sources} ${CMAKE_CURRENT_SOURCE_DIR}/abi.cpp)
add_library(armxfer::instances ALIAS armxfer_instances)
set_target_properties(armxfer_instances PROPERTIES EXPORT_NAME instances OUTPUT_NAME armxfer_instances)
find_package(Threads REQUIRED)
target_link_libraries(armxfer_instances PUBLIC armxfer Threads::Threads)
target_include_directories(armxfer_instances PUBLIC $<BUILD_INTERFACE:${_dir}/include>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Consumers see the extern template declarations; the library's own sources define them.
target_compile_definitions(armxfer_instances INTERFACE ARMXFER_INSTANCES=1)
# Eigen's fixed-size types are aligned, and so laid out, by the instruction set they are compiled
# for: a program must use the library's -march/-m flags, so they are passed on to it. One that
# does not fails to link, naming the alignment it was compiled with (abi.cpp).
string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type)
separate_arguments(_flags UNIX_COMMAND "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type}}")
foreach(f ${_flags})
  if(f MATCHES "^-m(arch|avx|sse|fma|f16c|bmi)")
    target_compile_options(armxfer_instances INTERFACE ${f})
  endif()
endforeach()
# The arithmetic and warnings of the project's own programs (see the top-level CMakeLists.txt).
target_link_libraries(armxfer_instances PRIVATE $<BUILD_INTERFACE:armxfer_project_options>)
install(TARGETS armxfer_instances EXPORT armxferTargets)
install(FILES ${_dir}/include/armxfer/instance_list.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/armxfer)
