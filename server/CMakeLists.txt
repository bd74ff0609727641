# server/ — the nocturne executable: `nocturne render` (offline, renderer only) and, once the
# HTTP server lands, `nocturne serve`.
add_executable(nocturne main.c)
target_link_libraries(nocturne PRIVATE nc_renderer nc_api rn_capture)
