# tests/render/ibl.cmake — image-based lighting from the scene (label `render`, validation layers
# on, any validation error fails): the street's reflection probes against a brute-force
# convolution of their capture, SH9 irradiance, what the capture shows, the ibl toggle, and
# their rebuild after a cache drop and a device reset. Skip (77) only without a Vulkan device.
if(TARGET nc_renderer AND TARGET nc_testimg)
  add_executable(test_render_ibl ${CMAKE_CURRENT_LIST_DIR}/test_render_ibl.c)
  target_link_libraries(test_render_ibl PRIVATE nc_renderer rn_heap nc_testimg nc_testlib m)
  target_compile_definitions(test_render_ibl PRIVATE RT_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/render-out")
  add_test(NAME render.ibl COMMAND test_render_ibl)
  set_tests_properties(render.ibl PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
