// scene.glsl — set 1: the scene's materials and texture arrays (bound once per frame).
#ifndef NC_SCENE_GLSL
#define NC_SCENE_GLSL

struct Material {
    vec4 albedo;    // rgb linear tint, a = base wetness
    vec4 spec;      // rgb F0, a = specular power
    vec4 emissive;  // rgb cd/m^2, a = uv scale
    vec4 sss;       // rgb scatter colour, a = radius (m)
    ivec4 tex;      // albedo layer, normal layer, emissive layer, flags
};

layout(std430, set = 1, binding = 0) readonly buffer Materials { Material materials[]; };
layout(set = 1, binding = 1) uniform sampler2DArray tex_srgb;
layout(set = 1, binding = 2) uniform sampler2DArray tex_linear;

#endif
