# tests/http/memory.cmake — the server's memory (issue 14): a 4096x2048 frame then idle gives its
# memory back (http_memory, about 30 s here), and 10,000 mixed small requests leave the RSS where
# it was after warm-up (http_soak, about 50 s on 2 cores).
if(TARGET nocturne)
  find_program(NC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT NC_PYTHON3)
    find_program(NC_PYTHON3 python3 REQUIRED)
  endif()
  foreach(t memory soak)
    add_test(NAME http_${t}
             COMMAND ${NC_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/test_${t}.py $<TARGET_FILE:nocturne>)
    set_tests_properties(http_${t} PROPERTIES LABELS http TIMEOUT 300 SKIP_RETURN_CODE 77
                         RUN_SERIAL ON)
  endforeach()
else()
  foreach(t memory soak)
    add_test(NAME http_${t} COMMAND sh -c
             "echo 'http_${t}: the nocturne server is not built (libmicrohttpd-dev?)' >&2; exit 1")
    set_tests_properties(http_${t} PROPERTIES LABELS http)
  endforeach()
endif()
