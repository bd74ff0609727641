# tests/http/hardening.cmake — issue #14's HTTP hardening: the connection budget, the log, the
# request target and strict parsing (test_hardening_http.py, about 15 s), and a bounded fuzz run
# over raw sockets (test_http_fuzz.py, fixed seed). Both start a real server on 127.0.0.1.
if(TARGET nocturne)
  find_program(NC_HARDEN_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT NC_HARDEN_PYTHON3)
    find_program(NC_HARDEN_PYTHON3 python3 REQUIRED)
  endif()
  foreach(t hardening_http http_fuzz)
    add_test(NAME ${t}
             COMMAND ${NC_HARDEN_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/test_${t}.py
                     $<TARGET_FILE:nocturne>)
    set_tests_properties(${t} PROPERTIES LABELS http TIMEOUT 120 SKIP_RETURN_CODE 77 RUN_SERIAL ON)
  endforeach()
endif()
