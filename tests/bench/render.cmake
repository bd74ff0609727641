# tests/bench/render.cmake — renderer benchmark (1280x720 closeup and street: per-pass GPU time,
# frame, readback, encodes, peak RSS); built, never run by CTest (timings are noisy).
if(TARGET nc_renderer)
  add_executable(bench_render ${CMAKE_CURRENT_LIST_DIR}/bench_render.c)
  target_link_libraries(bench_render PRIVATE nc_renderer rn_heap m)
endif()
if(TARGET nc_renderer)
  add_executable(bench_msaa ${CMAKE_CURRENT_LIST_DIR}/bench_msaa.c)
  target_link_libraries(bench_msaa PRIVATE nc_renderer rn_heap m)
endif()
if(TARGET nc_renderer)
  add_executable(frame_digest ${CMAKE_CURRENT_LIST_DIR}/frame_digest.c)
  target_link_libraries(frame_digest PRIVATE nc_renderer rn_heap m)
endif()
