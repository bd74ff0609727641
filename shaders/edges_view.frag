// edges_view.frag — view=edges: edge pixels (the same heuristic that marks the stencil) in white
// over a dim copy of the albedo, so the edges can be checked against the geometry; black sky
// (the 4x G-buffer's colour is not cleared, pass_gbuffer.c).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "msaa.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(set = 0, binding = 1) uniform sampler2DMS g_depth;
layout(set = 0, binding = 2) uniform sampler2DMS g_normal;
layout(set = 0, binding = 3) uniform sampler2DMS g_albedo;
layout(set = 0, binding = 4) uniform sampler2DMS g_spec;
void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    MsaaPixel px = msaa_fetch(g_depth, g_normal, g_albedo, g_spec, pix);
    if (msaa_pixel_is_edge(px))
        o_color = vec4(1.0);
    else if (px.depth.x > 0.0)
        o_color = vec4(linear_to_srgb(albedo_decode(px.a0.rgb)) * 0.25, 1.0);
    else
        o_color = vec4(0.0, 0.0, 0.0, 1.0);
}
