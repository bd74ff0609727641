# tests/render/dof.cmake — bokeh depth of field render tests (label `render`, validation layers
# on, any validation error fails): the thin-lens calibration at 1280x720 (dof_calib.c) and the
# demo-scene properties (dof_scene.c). Skip (77) only without a Vulkan device.
if(TARGET nc_renderer AND TARGET nc_testimg)
  foreach(name dof_calib dof_scene)
    add_executable(test_render_${name} ${CMAKE_CURRENT_LIST_DIR}/${name}.c)
    target_link_libraries(test_render_${name} PRIVATE nc_renderer rn_heap nc_testimg nc_testlib m)
    add_test(NAME render.${name} COMMAND test_render_${name})
    set_tests_properties(render.${name} PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 600)
  endforeach()
endif()
