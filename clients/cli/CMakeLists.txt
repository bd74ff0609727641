# clients/cli — nocturne-cli, the C command-line client on libcurl (HTTP only; no renderer).
if(CURL_FOUND)
  add_executable(nocturne-cli nocturne_cli.c)
  target_link_libraries(nocturne-cli PRIVATE PkgConfig::CURL)
else()
  message(WARNING "libcurl not found: nocturne-cli is not built")
endif()
