# The filter that resamples a stream group's frame to its members' sizes (server/srv_scale.c,
# srv_resample_rgba8; CPU only, no Vulkan, well under a second).
add_executable(test_srv_resample ${PROJECT_SOURCE_DIR}/tests/unit/test_srv_resample.c
                                 ${PROJECT_SOURCE_DIR}/server/srv_scale.c)
target_link_libraries(test_srv_resample PRIVATE nc_testlib m)
add_test(NAME unit.srv_resample COMMAND test_srv_resample)
set_tests_properties(unit.srv_resample PROPERTIES LABELS unit TIMEOUT 30)
