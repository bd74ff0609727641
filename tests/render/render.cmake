# tests/render/render.cmake — render tests (label `render`): each executable creates one
# validating renderer and fails on any validation error; they skip (77) only without a Vulkan
# device. Small frames (160x90 .. 640x360) keep the whole label to a few minutes on lavapipe.
if(TARGET nc_renderer AND TARGET nc_testimg)
  set(RT_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/render-out)
  function(nc_render_test name)
    add_executable(test_render_${name} ${CMAKE_CURRENT_LIST_DIR}/test_render_${name}.c)
    target_link_libraries(test_render_${name} PRIVATE nc_renderer rn_heap nc_testimg nc_testlib m)
    target_compile_definitions(test_render_${name} PRIVATE RT_OUT_DIR="${RT_OUT_DIR}"
                               RT_GOLDEN_DIR="${CMAKE_CURRENT_LIST_DIR}/golden")
    add_test(NAME render.${name} COMMAND test_render_${name})
    set_tests_properties(render.${name} PROPERTIES LABELS render SKIP_RETURN_CODE 77 TIMEOUT 300)
  endfunction()

  nc_render_test(presets)
  nc_render_test(determinism)
  nc_render_test(lighting)
  nc_render_test(tonemap)
  nc_render_test(exr)
  nc_render_test(msaa)
  nc_render_test(goldens)
  nc_render_test(billboards)
  # cross-process determinism runs the real CLI twice
  if(TARGET nocturne)
    add_dependencies(test_render_determinism nocturne)
    target_compile_definitions(test_render_determinism PRIVATE RT_NOCTURNE="$<TARGET_FILE:nocturne>")
  endif()
  target_link_libraries(test_render_lighting PRIVATE rn_scene PkgConfig::CJSON)
  target_link_libraries(test_render_billboards PRIVATE rn_scene)
  target_link_libraries(test_render_exr PRIVATE PkgConfig::OPENEXR)
  target_link_libraries(test_render_goldens PRIVATE PkgConfig::OPENEXR)
endif()
