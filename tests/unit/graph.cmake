# Frame-graph compiler unit tests (CPU only, no Vulkan device).
add_executable(test_graph ${PROJECT_SOURCE_DIR}/tests/unit/test_graph.c)
target_link_libraries(test_graph PRIVATE rn_graph nc_testlib)
add_test(NAME unit.graph COMMAND test_graph)
set_tests_properties(unit.graph PROPERTIES LABELS unit)
