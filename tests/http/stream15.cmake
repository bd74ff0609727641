# tests/http/stream15.cmake — the interactive stream of issue 15 (adaptive scale while
# parameters change, progressive refinement when they stop, keep-alives, one render shared by
# the streams of a session); about 30 s here.
if(TARGET nocturne)
  find_program(NC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT NC_PYTHON3)
    find_program(NC_PYTHON3 python3 REQUIRED)
  endif()
  add_test(NAME http_stream15 COMMAND ${NC_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/test_stream15.py
                                      $<TARGET_FILE:nocturne>)
  set_tests_properties(http_stream15 PROPERTIES LABELS http TIMEOUT 120 SKIP_RETURN_CODE 77
                       RUN_SERIAL ON)
else()
  add_test(NAME http_stream15
           COMMAND sh -c "echo 'http_stream15: the nocturne server is not built' >&2; exit 1")
  set_tests_properties(http_stream15 PROPERTIES LABELS http)
endif()
