# tests/ — CTest with labels unit, render, http, fuzz. Each area adds its tests in a
# tests/<label>/<area>.cmake file, included here, so areas never edit the same file.
add_library(nc_testlib INTERFACE)
target_include_directories(nc_testlib INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common ${PROJECT_SOURCE_DIR})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/common/CMakeLists.txt)
  add_subdirectory(common)
endif()
file(GLOB NC_TEST_CMAKE_FILES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cmake ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cmake
     ${CMAKE_CURRENT_SOURCE_DIR}/http/*.cmake ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*.cmake
     ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cmake ${CMAKE_CURRENT_SOURCE_DIR}/passes/*.cmake)
list(SORT NC_TEST_CMAKE_FILES)
foreach(f ${NC_TEST_CMAKE_FILES})
  include(${f})
endforeach()
