# The stream's adaptive resolution controller (server/srv_scale.c) on synthetic render times
# (CPU only, no Vulkan, well under a second).
add_executable(test_srv_scale ${PROJECT_SOURCE_DIR}/tests/unit/test_srv_scale.c
                              ${PROJECT_SOURCE_DIR}/server/srv_scale.c)
target_link_libraries(test_srv_scale PRIVATE nc_testlib m)
add_test(NAME unit.srv_scale COMMAND test_srv_scale)
set_tests_properties(unit.srv_scale PROPERTIES LABELS unit TIMEOUT 30)
