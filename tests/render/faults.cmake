# tests/render/faults.cmake — render.faults: fault injection on the renderer's error paths
# (renderer/rn_fault.h), with validation layers on. Labels render and unit: it is also one of
# the tests tools/test.sh runs in the ASan/UBSan build (unit label), where a leak on a failure
# path fails it. Small frames keep it short there too.
if(TARGET nc_renderer AND TARGET nc_testimg)
  add_executable(test_render_faults ${CMAKE_CURRENT_LIST_DIR}/test_render_faults.c)
  target_link_libraries(test_render_faults PRIVATE nc_renderer rn_heap nc_testimg nc_testlib m)
  add_test(NAME render.faults COMMAND test_render_faults)
  set_tests_properties(render.faults PROPERTIES LABELS "render;unit" SKIP_RETURN_CODE 77
                       TIMEOUT 300 ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_LIST_DIR}/lsan.supp")
endif()
