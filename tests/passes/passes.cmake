# tests/passes — the test build's extra passes: nc_renderer_probe is the renderer with
# pass_probe.c added through one list line (rn_test_passes.h), and nocturne_probe the server on
# it. http_new_pass (tests/http/test_new_pass.py) checks over HTTP that the pass's effect and
# view appear in /v1/effects, render, and that the real build has neither.
if(TARGET nc_renderer AND TARGET nocturne)
  add_library(nc_renderer_probe STATIC ${PROJECT_SOURCE_DIR}/renderer/passes/rn_passes.c
              ${CMAKE_CURRENT_LIST_DIR}/pass_probe.c)
  target_compile_definitions(nc_renderer_probe PRIVATE RN_WITH_TEST_PASSES)
  target_include_directories(nc_renderer_probe PRIVATE ${CMAKE_CURRENT_LIST_DIR})
  target_link_libraries(nc_renderer_probe PUBLIC nc_renderer_objs)
  add_executable(nocturne_probe ${PROJECT_SOURCE_DIR}/server/main.c)
  target_link_libraries(nocturne_probe PRIVATE rn_heap nc_server nc_srv_queue nc_renderer_probe
                        nc_api rn_capture PkgConfig::MHD PkgConfig::CJSON Threads::Threads m)
  add_test(NAME http_new_pass
           COMMAND ${NC_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/http/test_new_pass.py
                   $<TARGET_FILE:nocturne> $<TARGET_FILE:nocturne_probe>)
  set_tests_properties(http_new_pass PROPERTIES LABELS http TIMEOUT 300 SKIP_RETURN_CODE 77
                       RUN_SERIAL ON)
endif()
