# tests/unit/capture.cmake — encoders and decoders of renderer/capture, and nc_testimg.
add_executable(test_capture ${CMAKE_CURRENT_LIST_DIR}/test_capture.c)
target_link_libraries(test_capture PRIVATE rn_capture nc_testlib m)
find_program(NC_EXRHEADER exrheader)
if(NC_EXRHEADER)
  target_compile_definitions(test_capture PRIVATE NC_EXRHEADER="${NC_EXRHEADER}")
endif()
add_test(NAME unit.capture COMMAND test_capture)
set_tests_properties(unit.capture PROPERTIES LABELS unit)

add_executable(test_capture_image ${CMAKE_CURRENT_LIST_DIR}/test_capture_image.c)
target_link_libraries(test_capture_image PRIVATE nc_testimg nc_testlib m)
add_test(NAME unit.capture_image COMMAND test_capture_image)
set_tests_properties(unit.capture_image PROPERTIES LABELS unit)
