# armxfer_configure_pairs(<what> <pairs> <template> <prefix> <sources_var>): for each source:target
# pair "N:M" of <pairs> (2..7 joints each; anything else stops the configure, naming <what> and the
# entry), configures <template> with PAIR_N and PAIR_M into
# ${CMAKE_CURRENT_BINARY_DIR}/<prefix>_N_M.cpp and appends that file to the list <sources_var>.
function(armxfer_configure_pairs what pairs template prefix sources_var)
  set(sources ${${sources_var}})
  foreach(p ${pairs})
    if(NOT p MATCHES "^([2-7]):([2-7])$")
      message(FATAL_ERROR "${what}: '${p}' is not source:target with 2..7 joints each")
    endif()
    set(PAIR_N ${CMAKE_MATCH_1})
    set(PAIR_M ${CMAKE_MATCH_2})
    set(f ${CMAKE_CURRENT_BINARY_DIR}/${prefix}_${PAIR_N}_${PAIR_M}.cpp)
    configure_file(${template} ${f} @ONLY)
    list(APPEND sources ${f})
  endforeach()
  set(${sources_var} ${sources} PARENT_SCOPE)
endfunction()
