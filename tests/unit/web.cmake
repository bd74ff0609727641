# The web viewer's stream reader (the multipart parser, part headers and stream statistics of
# clients/web/index.html) under node: no browser, no server, no npm package; about a second.
# Without node it is a failing test that says so, never a missing one.
find_program(NC_NODE node)
if(NC_NODE)
  add_test(NAME unit.web_multipart
           COMMAND ${NC_NODE} ${PROJECT_SOURCE_DIR}/clients/web/test/multipart.test.mjs
                   ${PROJECT_SOURCE_DIR}/clients/web/index.html)
else()
  add_test(NAME unit.web_multipart
           COMMAND sh -c "echo 'unit.web_multipart: node not found (tools/test-deps.sh)' >&2; exit 1")
endif()
set_tests_properties(unit.web_multipart PROPERTIES LABELS unit TIMEOUT 60)
