# tests/render/after_dof.cmake — translucency composed after depth of field (label `render`,
# validation layers on, any validation error fails; skip 77 only without a Vulkan device): the
# street lamps' lens glows are the same with DoF on and off, hidden by the bust in front of them.
if(TARGET nc_renderer AND TARGET nc_testimg)
  function(nc_after_dof_test name)
    add_executable(test_render_${name} ${CMAKE_CURRENT_LIST_DIR}/test_render_${name}.c)
    target_link_libraries(test_render_${name} PRIVATE nc_renderer rn_heap nc_testimg nc_testlib rn_scene m)
    target_compile_definitions(test_render_${name} PRIVATE
                               RT_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/render-out")
    add_test(NAME render.${name} COMMAND test_render_${name})
    set_tests_properties(render.${name} PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 300)
  endfunction()
  nc_after_dof_test(after_dof)
endif()
