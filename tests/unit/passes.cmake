# The pass list as data (no device): its order, views and the blackboard checks.
if(TARGET nc_renderer)
  add_executable(test_passes ${CMAKE_CURRENT_LIST_DIR}/test_passes.c)
  target_link_libraries(test_passes PRIVATE nc_renderer nc_testlib m)
  add_test(NAME unit.passes COMMAND test_passes)
  set_tests_properties(unit.passes PROPERTIES LABELS unit)
endif()
