# tests/render/cull.cmake — render.cull: CPU culling of meshes, clusters and shadow casters draws
# less and changes no preset beyond the goldens' tolerance (label `render`, validation layers on;
# skip 77 only without a Vulkan device). About 20 s here.
if(TARGET nc_renderer AND TARGET nc_testimg)
  add_executable(test_render_cull ${CMAKE_CURRENT_LIST_DIR}/test_render_cull.c)
  target_link_libraries(test_render_cull PRIVATE nc_renderer rn_heap nc_testimg nc_testlib m)
  add_test(NAME render.cull COMMAND test_render_cull)
  set_tests_properties(render.cull PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
