// planar_sky.frag — the sky in the planar reflection image (pass_planar.c): drawn after the
// mirrored scene as a full-screen triangle at depth 0 (reverse Z: infinitely far) with the depth
// test, so only texels where nothing was hit run it, the sky seen through the mirror there: the
// main view's ray at that texel, reflected about y = 0. Alpha: a hit distance beyond anything in
// the scenes.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "lighting.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;

#define PLANAR_SKY_DIST 1000.0

void main() {
    vec3 dir = normalize(world_from_depth(v_uv, 1e-7) - frame.cam_pos.xyz);
    o_color = vec4(sky_radiance(dir * vec3(1.0, -1.0, 1.0), true), PLANAR_SKY_DIST);
}
