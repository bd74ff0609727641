# tests/http — the render server's tests. The queue's unit test (label unit) uses a fake
# backend; every `http` test starts a real `nocturne serve --port 0` with the real renderer on
# 127.0.0.1 (tests/http/harness.py) and exits 77 only when no Vulkan device exists at all. A
# missing test dependency is a failing test that names it, never a test that quietly does not
# exist (nc_http_missing below).
function(nc_http_missing name why)
  add_test(NAME ${name} COMMAND sh -c "echo '${name}: ${why}' >&2; exit 1")
  set_tests_properties(${name} PROPERTIES LABELS http)
endfunction()
add_executable(test_srv_queue ${CMAKE_CURRENT_LIST_DIR}/test_srv_queue.c)
target_link_libraries(test_srv_queue PRIVATE nc_srv_queue nc_testlib)
add_test(NAME srv_queue COMMAND test_srv_queue)
set_tests_properties(srv_queue PROPERTIES LABELS unit TIMEOUT 60)

# The http tests need the real server, so only once the renderer links (nc_renderer) they exist.
if(TARGET nocturne)
  find_program(NC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT NC_PYTHON3)
    find_program(NC_PYTHON3 python3 REQUIRED)
  endif()
  set(NC_HTTP_DIR ${CMAKE_CURRENT_LIST_DIR})
  foreach(t api bad_requests web faults)
    add_test(NAME http_${t}
             COMMAND ${NC_PYTHON3} ${NC_HTTP_DIR}/test_${t}.py $<TARGET_FILE:nocturne>)
    set_tests_properties(http_${t} PROPERTIES LABELS http TIMEOUT 600 SKIP_RETURN_CODE 77
                         RUN_SERIAL ON)
  endforeach()
  # The viewer in Debian's firefox-esr over WebDriver BiDi (puppeteer-core); about 10 s here. Fails
  # where /usr/bin/firefox-esr is absent (tools/test-deps.sh installs it); skips only without
  # Vulkan.
  add_test(NAME http_web_firefox
           COMMAND ${NC_PYTHON3} ${NC_HTTP_DIR}/test_web_firefox.py $<TARGET_FILE:nocturne>)
  set_tests_properties(http_web_firefox PROPERTIES LABELS http TIMEOUT 150 SKIP_RETURN_CODE 77
                       RUN_SERIAL ON)
  if(CURL_FOUND)
    add_executable(test_http_concurrency ${NC_HTTP_DIR}/test_concurrency.c)
    target_link_libraries(test_http_concurrency PRIVATE rn_capture nc_testlib PkgConfig::CURL
                          Threads::Threads)
    add_test(NAME http_concurrency
             COMMAND ${NC_PYTHON3} ${NC_HTTP_DIR}/harness.py $<TARGET_FILE:nocturne> --
                     $<TARGET_FILE:test_http_concurrency>)
    set_tests_properties(http_concurrency PROPERTIES LABELS http TIMEOUT 120 SKIP_RETURN_CODE 77
                         RUN_SERIAL ON)
  else()
    nc_http_missing(http_concurrency
                    "libcurl (libcurl4-openssl-dev) not found; tools/setup.sh installs it")
  endif()
  if(TARGET nocturne-cli)
    add_test(NAME http_clients
             COMMAND ${NC_PYTHON3} ${NC_HTTP_DIR}/test_clients.py $<TARGET_FILE:nocturne>
                     $<TARGET_FILE:nocturne-cli>)
    set_tests_properties(http_clients PROPERTIES LABELS http TIMEOUT 600 SKIP_RETURN_CODE 77
                         RUN_SERIAL ON)
  else()
    nc_http_missing(http_clients
                    "nocturne-cli is not built (libcurl not found; tools/setup.sh installs it)")
  endif()
else()
  # no server binary: libmicrohttpd (or the renderer) is missing
  foreach(t api bad_requests web web_firefox concurrency clients)
    nc_http_missing(http_${t}
                    "the nocturne server is not built (libmicrohttpd-dev missing? tools/setup.sh)")
  endforeach()
endif()
