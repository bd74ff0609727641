// dof_scatter_body.glsl — DoF step 2b, the talk's scatter: per 2x2 half-resolution block, nothing
// when every texel is in focus, else one merged quad or one quad per out-of-focus texel, as
// dof_classify.frag decided. Each quad is as wide as the CoC, goes to the foreground (left)
// or background (right) half of one double-width target, clipped to that half, and carries
// rgb = light, a = coverage, both divided by the bokeh's integral so one quad adds exactly its
// texel's light. Naive bench mode (dof_scatter_naive.geom: DOF_NAIVE): one quad per
// full-resolution pixel, no heuristic, no culling.
#include "common.glsl"
#include "dof.glsl"
layout(points) in;
layout(triangle_strip, max_vertices = 16) out;
layout(location = 0) flat in int v_id[];
layout(location = 0) out vec2 g_uv;
layout(location = 1) flat out vec4 g_weight;
layout(location = 2) flat out vec3 g_level;  // the level's width and origin in the atlas
layout(set = 0, binding = 1) uniform sampler2D u_colour;
layout(set = 0, binding = 2) uniform sampler2D u_cocz;
layout(set = 0, binding = 4) uniform sampler2D u_block;
layout(set = 0, binding = 5) uniform sampler2D u_sum;
// size.xy = input texels, z = full-res pixels per texel, w = naive; misc.x = 1 / mean bokeh
// texel, misc.y = share of the texture's width the shape spans, misc.z = its texels (gpu_shared.h)
layout(push_constant) uniform Push { NC_GPU_MEMBERS(NC_GPU_DOF_PUSH_FIELDS) } pc;

// norm: 1 for a merged block's quad, else its texel's entry of the normalisation table, exact
// for a quad centred on its texel (dof_quad_side)
void quad(vec2 centre, float coc_px, vec3 rgb, float cov, float norm) {
    // diameter in texels at least one, so that a small CoC still lands on a texel centre
    int index;
    float side = dof_quad_side(coc_px, float(pc.size.z), pc.misc.y, index);
    float inv = pc.misc.x / (side * side) * norm;
    // both layers share one viewport over the double-width target: the quad is clipped to its
    // layer's half here (exactly, uv with it), so nothing bleeds into the other half and the
    // rasteriser gets no viewport index to route
    vec2 n = vec2(pc.size.xy);
    vec2 lo = centre - 0.5 * side, hi = centre + 0.5 * side;
    vec2 clo = max(lo, vec2(0.0)), chi = min(hi, n);
    if (any(greaterThanEqual(clo, chi))) return;
    vec2 uv_lo = (clo - lo) / side, uv_hi = (chi - lo) / side;
    int layer = coc_px < 0.0 ? DOF_LAYER_FG : DOF_LAYER_BG;
    float x0 = float(layer) * n.x;
    vec2 scale = 2.0 / vec2(2.0 * n.x, n.y);
    vec4 w = vec4(rgb * inv, cov * inv);
    // the bokeh's mip level: the coarsest whose texels are no larger than the quad's texel
    // spacing (one level, the sampler does not blend two): its bilinear taps at the covered
    // texels sum to the integral within the calibration test's tolerance, and small bokehs
    // keep their shape (a coarser level widens them)
    int lod = int(min(max(floor(log2(pc.misc.z / side)), 0.0), 7.0));
    vec3 level = vec3(float(int(pc.misc.z) >> lod), dof_bokeh_origin(lod));
    for (int i = 0; i < 4; i++) {
        bvec2 corner = bvec2((i & 1) != 0, (i >> 1) != 0);
        vec2 q = mix(clo, chi, corner);
        gl_Position = vec4(vec2(q.x + x0, q.y) * scale - 1.0, 0.0, 1.0);
        g_uv = mix(uv_lo, uv_hi, corner);
        g_weight = w;
        g_level = level;
        EmitVertex();
    }
    EndPrimitive();
}

// One quad body, run once per quad this block emits: a software rasteriser runs every path of
// the shader for every invocation (masked), so separate calls for the merged quad, the own
// quads and the naive mode would each cost every block.
void main() {
    ivec2 n = pc.size.xy;
#ifdef DOF_NAIVE
    ivec2 p = ivec2(v_id[0] % n.x, v_id[0] / n.x);
    DofTexel t = dof_texel(u_colour, u_cocz, p);
    quad(vec2(p) + 0.5, t.coc, t.rgb, t.cov, t.norm);
#else
    int bw = (n.x + 1) / 2;
    ivec2 b = ivec2(v_id[0] % bw, v_id[0] / bw);
    vec4 k = texelFetch(u_block, b, 0);
    int count = k.x < 0.5 ? 0 : k.x < 1.5 ? 1 : 4;
    for (int i = 0; i < count; i++) {
        vec2 centre;
        float coc, cov, norm;
        vec3 rgb;
        if (count == 1) {
            vec4 s = texelFetch(u_sum, b, 0);
            centre = k.yz, coc = k.w, rgb = s.rgb, cov = s.a, norm = 1.0;
        } else {
            ivec2 p = 2 * b + ivec2(i & 1, i >> 1);
            if (any(greaterThanEqual(p, n))) continue;
            DofTexel t = dof_texel(u_colour, u_cocz, p);
            if (t.layer == DOF_LAYER_NONE) continue;
            centre = vec2(p) + 0.5, coc = t.coc, rgb = t.rgb, cov = t.cov, norm = t.norm;
        }
        quad(centre, coc, rgb, cov, norm);
    }
#endif
}
