// dyn_refl_occluder.frag — the dynamic objects (the character) seen from the mirrored eye
// (pass_dyn_refl_shadow.c, through planar.vert): what the ground's reflected rays hit of them.
// Stores, per texel, how far along the reflected ray from the ground the occluder is (r) and its
// distance from the mirrored eye (g): the mask's quads are sized from them.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 v_pos;
layout(location = 0) out vec4 o_occ; // RG32F

void main() {
    vec3 eye = frame.cam_pos.xyz * vec3(1.0, -1.0, 1.0);
    float L = length(v_pos - eye);
    // the ray eye -> v_pos crosses y = 0 at this fraction of the way (the eye is below it)
    float s0 = frame.cam_pos.y / (v_pos.y + frame.cam_pos.y);
    o_occ = vec4(max((1.0 - s0) * L, 1e-4), L, 0.0, 0.0);
}
