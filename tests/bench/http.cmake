# tests/bench/http.cmake — bench_http, the HTTP load generator (built, not a CTest test):
#   build/tests/bench_http --server build/server/nocturne [--seconds 10] [--stream [W H]]
if(CURL_FOUND)
  add_executable(bench_http ${CMAKE_CURRENT_LIST_DIR}/bench_http.c)
  target_link_libraries(bench_http PRIVATE PkgConfig::CURL Threads::Threads m)
endif()
