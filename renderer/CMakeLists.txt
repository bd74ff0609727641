# renderer/ — everything that makes pixels. Sub-libraries so CPU-only parts (graph compiler,
# scene generation, encoders) are testable without Vulkan.
add_library(rn_status STATIC rn_status.c rn_fault.c)
target_include_directories(rn_status PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Process-wide malloc tuning, for the programs that want it (never called by the library).
add_library(rn_heap STATIC rn_heap.c)
target_include_directories(rn_heap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Frame-graph compiler: CPU only (uses Vulkan's headers for enums, never a device).
add_library(rn_graph STATIC core/rn_graph.c core/rn_graph_dump.c)
target_include_directories(rn_graph PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(rn_graph PUBLIC Vulkan::Headers rn_status)

add_subdirectory(capture)
add_subdirectory(scene)

file(GLOB RN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/passes/*.c)
list(REMOVE_ITEM RN_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/core/rn_graph.c
     ${CMAKE_CURRENT_SOURCE_DIR}/core/rn_graph_dump.c)
if(RN_CORE_SOURCES)
  # Everything but the pass list, shared by the renderer and the test build's variant with extra
  # passes (tests/passes: nc_renderer_probe), so that variant compiles two files more, not all.
  list(REMOVE_ITEM RN_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/passes/rn_passes.c)
  add_library(nc_renderer_objs OBJECT ${RN_CORE_SOURCES} /usr/include/volk.c)
  set_source_files_properties(/usr/include/volk.c PROPERTIES COMPILE_OPTIONS "-w")
  target_include_directories(nc_renderer_objs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR}/core ${CMAKE_CURRENT_SOURCE_DIR}/passes
                             ${PROJECT_SOURCE_DIR}/shaders)
  target_link_libraries(nc_renderer_objs PUBLIC nc_api rn_graph rn_scene rn_capture rn_status
                        nc_shaders Vulkan::Headers Threads::Threads ${CMAKE_DL_LIBS} m)
  add_library(nc_renderer STATIC ${CMAKE_CURRENT_SOURCE_DIR}/passes/rn_passes.c)
  target_link_libraries(nc_renderer PUBLIC nc_renderer_objs)
endif()
