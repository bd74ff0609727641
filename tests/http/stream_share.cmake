# tests/http/stream_share.cmake — streams of one session at other sizes and JPEG qualities share
# each rendered frame (one render, one encode per size and quality); another shape gets its own
# renders; a new group starts at the session's scale. About 20 s here.
if(TARGET nocturne)
  find_program(NC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT NC_PYTHON3)
    find_program(NC_PYTHON3 python3 REQUIRED)
  endif()
  add_test(NAME http_stream_share
           COMMAND ${NC_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/test_stream_share.py
                   $<TARGET_FILE:nocturne>)
  set_tests_properties(http_stream_share PROPERTIES LABELS http TIMEOUT 120 SKIP_RETURN_CODE 77
                       RUN_SERIAL ON)
else()
  add_test(NAME http_stream_share
           COMMAND sh -c "echo 'http_stream_share: the nocturne server is not built' >&2; exit 1")
  set_tests_properties(http_stream_share PROPERTIES LABELS http)
endif()
