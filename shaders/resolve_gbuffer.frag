// resolve_gbuffer.frag — single-sampled albedo and normals from the 4x G-buffer for debug views
// and readback: those of the nearest sample (reverse Z: the largest depth), the one whose depth
// the 4x light cull keeps as the 1x depth (averaging normals or encoded values across different
// surfaces would invent a surface); zero where no sample saw a surface (the 4x targets are not
// cleared, pass_gbuffer.c).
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
    bool surface = dmax > 0.0;
    o_albedo = surface ? texelFetch(g_albedo, pix, best) : vec4(0.0);
    o_normal = surface ? texelFetch(g_normal, pix, best) : vec4(0.0);
}
