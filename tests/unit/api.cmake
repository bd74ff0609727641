# Unit tests of the request model (api/).
add_executable(test_api ${PROJECT_SOURCE_DIR}/tests/unit/test_api.c)
target_link_libraries(test_api PRIVATE nc_api nc_testlib)
add_test(NAME unit.api COMMAND test_api)
set_tests_properties(unit.api PROPERTIES LABELS unit)
