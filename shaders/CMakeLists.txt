# shaders/ — GLSL compiled to SPIR-V by glslangValidator at build time and embedded as C arrays
# (generated headers in the build tree, never committed). A broken shader fails the build.
file(GLOB NC_SHADER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag
     ${CMAKE_CURRENT_SOURCE_DIR}/*.comp ${CMAKE_CURRENT_SOURCE_DIR}/*.geom
     ${CMAKE_CURRENT_SOURCE_DIR}/*.tesc ${CMAKE_CURRENT_SOURCE_DIR}/*.tese)
file(GLOB NC_SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.glsl ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
set(NC_SPV_DIR ${CMAKE_CURRENT_BINARY_DIR}/spv)
file(MAKE_DIRECTORY ${NC_SPV_DIR})
set(NC_SPV_HEADERS "")
set(NC_SHADER_TABLE "")
foreach(src ${NC_SHADER_SOURCES})
  get_filename_component(fname ${src} NAME)
  string(REPLACE "." "_" var ${fname})
  set(out ${NC_SPV_DIR}/${fname}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${GLSLANG} -V --target-env vulkan1.3 -I${CMAKE_CURRENT_SOURCE_DIR} --vn spv_${var} -o ${out} ${src}
    DEPENDS ${src} ${NC_SHADER_INCLUDES}
    COMMENT "glslang ${fname}" VERBATIM)
  list(APPEND NC_SPV_HEADERS ${out})
  string(APPEND NC_SHADER_TABLE "#include \"${fname}.h\"\nconst size_t spv_${var}_size = sizeof(spv_${var});\n")
  string(APPEND NC_SHADER_DECLS "extern const uint32_t spv_${var}[];\nextern const size_t spv_${var}_size;\n")
  string(APPEND NC_SHADER_LIST "    {spv_${var}, sizeof(spv_${var})},\n")
endforeach()
file(WRITE ${NC_SPV_DIR}/nc_shaders_all.h.in "/* generated: declarations of every embedded SPIR-V module */\n#ifndef NC_SHADERS_ALL_H\n#define NC_SHADERS_ALL_H\n#include <stddef.h>\n#include <stdint.h>\n${NC_SHADER_DECLS}typedef struct nc_shader_blob { const uint32_t *code; size_t size; } nc_shader_blob;\nextern const nc_shader_blob nc_shader_table[];\nextern const size_t nc_shader_count;\n#endif\n")
configure_file(${NC_SPV_DIR}/nc_shaders_all.h.in ${NC_SPV_DIR}/nc_shaders_all.h COPYONLY)
file(WRITE ${NC_SPV_DIR}/nc_shaders.c.in "/* generated: every embedded SPIR-V module */\n#include \"nc_shaders_all.h\"\n${NC_SHADER_TABLE}const nc_shader_blob nc_shader_table[] = {\n${NC_SHADER_LIST}};\nconst size_t nc_shader_count = sizeof nc_shader_table / sizeof nc_shader_table[0];\n")
configure_file(${NC_SPV_DIR}/nc_shaders.c.in ${NC_SPV_DIR}/nc_shaders.c COPYONLY)
add_library(nc_shaders STATIC ${NC_SPV_DIR}/nc_shaders.c ${NC_SPV_HEADERS})
target_include_directories(nc_shaders PUBLIC ${NC_SPV_DIR})
