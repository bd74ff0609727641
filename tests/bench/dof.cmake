# tests/bench/dof.cmake — DoF benchmark (talk's scatter vs the naive per-pixel reference); built,
# never run by CTest (timings are noisy on shared machines).
if(TARGET nc_renderer)
  add_executable(bench_dof ${CMAKE_CURRENT_LIST_DIR}/bench_dof.c)
  target_include_directories(bench_dof PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(bench_dof PRIVATE nc_renderer rn_heap m)
endif()
