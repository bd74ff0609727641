# tests/bench/capture.cmake — encoder benchmark; built, never run by CTest (timings are noisy).
add_executable(bench_encode ${CMAKE_CURRENT_LIST_DIR}/bench_encode.c)
target_link_libraries(bench_encode PRIVATE rn_capture m)
