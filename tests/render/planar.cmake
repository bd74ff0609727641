# tests/render/planar.cmake — render.planar: the planar reflection of the ground plane
# (pass_planar.c) on scene=mirror and the street: where a quad's reflection lies, that the toggle
# changes only ground pixels, and its cache across lens-only changes (label `render`, validation
# layers on; skip 77 only without a Vulkan device).
if(TARGET nc_renderer AND TARGET nc_testimg)
  add_executable(test_render_planar ${CMAKE_CURRENT_LIST_DIR}/test_render_planar.c)
  target_link_libraries(test_render_planar PRIVATE nc_renderer rn_heap nc_testimg nc_testlib rn_scene m)
  add_test(NAME render.planar COMMAND test_render_planar)
  set_tests_properties(render.planar PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
