# tests/http — the render server's tests. The queue's unit test (label unit) uses a fake
# backend; every `http` test starts a real `nocturne serve --port 0` with the real renderer on
# 127.0.0.1 (tests/http/harness.py) and exits 77 only when no Vulkan device exists at all.
add_executable(test_srv_queue ${CMAKE_CURRENT_LIST_DIR}/test_srv_queue.c)
target_link_libraries(test_srv_queue PRIVATE nc_srv_queue nc_testlib)
add_test(NAME srv_queue COMMAND test_srv_queue)
set_tests_properties(srv_queue PROPERTIES LABELS unit TIMEOUT 60)
