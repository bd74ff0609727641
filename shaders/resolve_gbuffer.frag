// resolve_gbuffer.frag — single-sampled albedo and normals from the 4x G-buffer for debug views
// and readback: those of the nearest sample (reverse Z: the largest depth), the one whose depth
// resolve_depth.frag keeps (averaging normals or encoded values across different surfaces would
// invent a surface).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_albedo;
layout(location = 1) out vec4 o_normal;
layout(set = 0, binding = 1) uniform sampler2DMS g_albedo;
layout(set = 0, binding = 2) uniform sampler2DMS g_normal;
layout(set = 0, binding = 3) uniform sampler2DMS g_depth;
void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    int best = 0;
    float dmax = texelFetch(g_depth, pix, 0).r;
    for (int s = 1; s < 4; s++) {
        float d = texelFetch(g_depth, pix, s).r;
        if (d > dmax) { dmax = d; best = s; }
    }
    o_albedo = texelFetch(g_albedo, pix, best);
    o_normal = texelFetch(g_normal, pix, best);
}
