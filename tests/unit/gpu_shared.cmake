# What the CPU and the shaders share (shaders/gpu_shared.h): the C layouts against the SPIR-V
# the build embeds (CPU only, no Vulkan device).
add_executable(test_gpu_shared ${CMAKE_CURRENT_LIST_DIR}/test_gpu_shared.c)
target_include_directories(test_gpu_shared PRIVATE ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(test_gpu_shared PRIVATE nc_shaders nc_testlib)
add_test(NAME unit.gpu_shared COMMAND test_gpu_shared)
set_tests_properties(unit.gpu_shared PROPERTIES LABELS unit)
