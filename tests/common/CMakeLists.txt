# tests/common/ — nc_testimg: PNG files, image comparison and golden checks for render tests.
add_library(nc_testimg STATIC nc_image.c)
target_include_directories(nc_testimg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nc_testimg PUBLIC rn_capture m)
