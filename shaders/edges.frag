// edges.frag — marks MSAA edge pixels in the stencil: fragments of non-edge pixels are discarded,
// the rest pass the (always) stencil test and write the reference value 1 to every sample.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "msaa.glsl"
layout(location = 0) in vec2 v_uv;
layout(set = 0, binding = 1) uniform sampler2DMS g_depth;
layout(set = 0, binding = 2) uniform sampler2DMS g_normal;
layout(set = 0, binding = 3) uniform sampler2DMS g_albedo;
void main() {
    if (!msaa_is_edge(g_depth, g_normal, g_albedo, ivec2(gl_FragCoord.xy))) discard;
}
