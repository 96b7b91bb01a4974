# Compile-failure tests of the core layer (LABELS core): a reflected struct whose
# BOOST_HANA_ADAPT_STRUCT list misses a field must not compile, and the diagnostic must name both
# counts (armxfer_compile_test, tests/CMakeLists.txt). Included by tests/CMakeLists.txt.
armxfer_compile_test(core reflect_control_compiles reflect_field_list.cpp -DDEFINES=LIST_EVERY_FIELD -DEXPECT_SUCCESS=1)
armxfer_compile_test(core reflect_missing_field_does_not_compile reflect_field_list.cpp
  "-DEXPECT=ReflectedFieldListNamesEveryField<missing::Params, 2, 3>@@does not name every field")
