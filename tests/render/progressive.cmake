# tests/render/progressive.cmake — progressive accumulation (rn_render_progressive, the stream's
# refinement of issue 15): steps of one sub-frame reach exactly accumulate=N (label `render`,
# validation layers on; skip 77 only without a Vulkan device).
if(TARGET nc_renderer AND TARGET nc_testimg)
  add_executable(test_render_progressive ${CMAKE_CURRENT_LIST_DIR}/test_render_progressive.c)
  target_link_libraries(test_render_progressive PRIVATE nc_renderer rn_heap nc_testimg nc_testlib
                        rn_scene m)
  target_compile_definitions(test_render_progressive PRIVATE
                             RT_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/render-out")
  add_test(NAME render.progressive COMMAND test_render_progressive)
  set_tests_properties(render.progressive PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
