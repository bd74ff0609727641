# renderer/scene — CPU-side scene generation (demo street, calibration scene). No Vulkan here,
# so it builds and is unit-tested on machines without a GPU.
file(GLOB RN_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(rn_scene STATIC ${RN_SCENE_SOURCES})
target_include_directories(rn_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..
                           ${PROJECT_SOURCE_DIR})
# Debian's libmeshoptimizer-dev (tools/setup.sh): simplification and cache/fetch reordering
find_package(meshoptimizer REQUIRED CONFIG)
target_link_libraries(rn_scene PUBLIC rn_status PkgConfig::CJSON Threads::Threads m
                      PRIVATE meshoptimizer::meshoptimizer)
