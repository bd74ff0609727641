# server/ — the nocturne executable: `nocturne render` (offline, renderer only) and `nocturne
# serve` (the HTTP server). The server modules form nc_server so tests can link the queue alone.
set(NC_WEB_INDEX ${PROJECT_SOURCE_DIR}/clients/web/index.html)
set(NC_WEB_C ${CMAKE_CURRENT_BINARY_DIR}/nc_web_index.c)
add_custom_command(OUTPUT ${NC_WEB_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${NC_WEB_INDEX} -DOUT=${NC_WEB_C} -DNAME=nc_web_index_html
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${NC_WEB_INDEX} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "embed web viewer" VERBATIM)

# The render queue with no HTTP and no renderer: unit-tested with a fake backend.
add_library(nc_srv_queue STATIC srv_queue.c)
target_include_directories(nc_srv_queue PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nc_srv_queue PUBLIC nc_api rn_status Vulkan::Headers Threads::Threads)

if(NOT MHD_FOUND)
  message(FATAL_ERROR "libmicrohttpd (libmicrohttpd-dev) is required for `nocturne serve`")
endif()
# Compiled whether or not the renderer links yet: the server needs only the renderer's headers.
add_library(nc_server OBJECT srv_main.c srv_http.c srv_router.c srv_frame.c srv_sessions.c
            srv_stream.c srv_scale.c srv_metrics.c srv_backend_rn.c ${NC_WEB_C})
target_include_directories(nc_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nc_server PRIVATE nc_api rn_status PkgConfig::MHD PkgConfig::CJSON Vulkan::Headers
                      Threads::Threads)
if(TARGET nc_renderer)
  add_executable(nocturne main.c)
  target_link_libraries(nocturne PRIVATE rn_heap nc_server nc_srv_queue nc_renderer nc_api rn_capture
                        PkgConfig::MHD PkgConfig::CJSON Threads::Threads m)
else()
  message(STATUS "nc_renderer not available yet: the nocturne executable is not built")
endif()
