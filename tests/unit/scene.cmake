# Scene generation: determinism, mesh validity, lights, presets, calibration positions, JSON.
add_executable(test_scene ${CMAKE_CURRENT_LIST_DIR}/test_scene.c)
target_link_libraries(test_scene PRIVATE rn_scene nc_testlib PkgConfig::CJSON m)
add_test(NAME unit.scene COMMAND test_scene)
set_tests_properties(unit.scene PROPERTIES LABELS unit TIMEOUT 120)

if(EXISTS ${PROJECT_SOURCE_DIR}/tools/scene_preview.c)
  add_executable(scene_preview ${PROJECT_SOURCE_DIR}/tools/scene_preview.c)
  target_link_libraries(scene_preview PRIVATE rn_scene PkgConfig::PNG m)
endif()
