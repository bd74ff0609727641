# tests/http/queue.cmake — the render queue under heavy requests over HTTP (issue 14: shutdown
# during a long render, cancellation of abandoned frames, --max-cost, small frames not starved).
# About 40 s here; the queue's own unit test (srv_queue) is in http.cmake.
if(TARGET nocturne)
  find_program(NC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT NC_PYTHON3)
    find_program(NC_PYTHON3 python3 REQUIRED)
  endif()
  add_test(NAME http_queue COMMAND ${NC_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/test_queue.py
                                   $<TARGET_FILE:nocturne>)
  set_tests_properties(http_queue PROPERTIES LABELS http TIMEOUT 180 SKIP_RETURN_CODE 77
                       RUN_SERIAL ON)
else()
  add_test(NAME http_queue
           COMMAND sh -c "echo 'http_queue: the nocturne server is not built' >&2; exit 1")
  set_tests_properties(http_queue PROPERTIES LABELS http)
endif()
