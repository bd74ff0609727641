# tests/render/memory.cmake — render.memory: rn_renderer_trim and the transient budget (label
# `render`, validation layers on; skip 77 only without a Vulkan device). One 3072x2048 frame:
# about 20 s here.
if(TARGET nc_renderer AND TARGET nc_testimg)
  add_executable(test_render_memory ${CMAKE_CURRENT_LIST_DIR}/test_render_memory.c)
  target_link_libraries(test_render_memory PRIVATE nc_renderer rn_heap nc_testimg nc_testlib m)
  add_test(NAME render.memory COMMAND test_render_memory)
  set_tests_properties(render.memory PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
