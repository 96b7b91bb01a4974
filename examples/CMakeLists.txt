# Each examples/*.cpp is one short program a user can copy from.
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${example_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  set_target_properties(example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(example_${name} PRIVATE armxfer_project_options Threads::Threads)
endforeach()
# The downstream program links the compiled instances when they are built, as a user's would.
if(TARGET armxfer::instances)
  target_link_libraries(example_downstream_5_3 PRIVATE armxfer::instances)
endif()
