// dof_classify.frag — DoF step 2a, one fragment per 2x2 half-resolution block: the talk's 1-or-4
// decision (dof.glsl) and, for a merged block, its one quad (light-weighted centre, CoC, summed
// light and coverage). Done here, on every core, so that the geometry shader — one thread on a
// software rasteriser — only reads a decision and emits.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "dof.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_block;  // mode, centre x, y (texels), CoC (full-res px)
layout(location = 1) out vec4 o_sum;    // merged rgb, coverage
layout(set = 0, binding = 1) uniform sampler2D u_colour;
layout(set = 0, binding = 2) uniform sampler2D u_cocz;
layout(set = 0, binding = 3) uniform sampler2D u_norm;  // pass_dof.c bokeh_norm_table
// size.xy = texels, w = 1: never merge (gpu_shared.h)
layout(push_constant) uniform Push { NC_GPU_MEMBERS(NC_GPU_DOF_PUSH_FIELDS) } pc;

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    DofTexel t[4];
    dof_block(u_colour, u_cocz, b, pc.size.xy, t);
    int mode = dof_block_mode(t);
    if (pc.size.w != 0 && mode == DOF_MODE_ONE) mode = DOF_MODE_FOUR;   // bench: never merge
    o_block = vec4(float(mode), 0.0, 0.0, 0.0);
    o_sum = vec4(0.0);
    if (mode != DOF_MODE_ONE) return;
    vec3 rgb = vec3(0.0);
    vec2 c = vec2(0.0);
    float cov = 0.0, coc = 0.0, ws = 0.0;
    for (int i = 0; i < 4; i++) {
        // the light's centroid: a highlight's bokeh stays where the highlight is
        float w = luminance(t[i].rgb) + 1e-4;
        rgb += t[i].rgb;
        cov += t[i].cov;
        c += w * (vec2(2 * b + ivec2(i & 1, i >> 1)) + 0.5);
        coc += w * t[i].coc;
        ws += w;
    }
    // the centre snapped to a quarter texel, where the normalisation table makes the quad's
    // fragments sum to exactly the block's light
    vec2 centre = floor(c / ws * 4.0 + 0.5) * 0.25;
    coc /= ws;
    int index;
    dof_quad_side(coc, float(pc.size.z), pc.misc.y, index);
    float norm = index >= 0 ? texelFetch(u_norm, ivec2(index, dof_norm_row(centre)), 0).r : 1.0;
    o_block = vec4(float(mode), centre, coc);
    o_sum = vec4(rgb, cov) * norm;
}
