# api/ — request model: parsing, validation, canonical form, problem+json, openapi.json.
file(GLOB NC_API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(nc_api STATIC ${NC_API_SOURCES})
target_include_directories(nc_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nc_api PUBLIC PkgConfig::CJSON m)
