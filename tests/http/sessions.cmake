# tests/http/sessions.cmake — sessions and streams under hostile clients (issue 14): idle sessions
# expire (--session-ttl; http_session_ttl, about 25 s) and stream readers that take nothing are
# dropped after --stream-write-timeout (http_stream_timeout, about 10 s).
foreach(t session_ttl stream_timeout)
  if(TARGET nocturne)
    find_program(NC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
    if(NOT NC_PYTHON3)
      find_program(NC_PYTHON3 python3 REQUIRED)
    endif()
    add_test(NAME http_${t} COMMAND ${NC_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/test_${t}.py
                                    $<TARGET_FILE:nocturne>)
    set_tests_properties(http_${t} PROPERTIES LABELS http TIMEOUT 120 SKIP_RETURN_CODE 77
                         RUN_SERIAL ON)
  else()
    add_test(NAME http_${t}
             COMMAND sh -c "echo 'http_${t}: the nocturne server is not built' >&2; exit 1")
    set_tests_properties(http_${t} PROPERTIES LABELS http)
  endif()
endforeach()
