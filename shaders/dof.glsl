// dof.glsl — bokeh depth of field (frame step 10), shared by its passes: the thin-lens circle
// of confusion of API.md, the half-resolution texel it works on, and the 1-or-4 scatter
// heuristic per 2x2 half-resolution block (used by the scatter geometry shader and by the
// `coc` debug view, so the view shows exactly what the scatter does).
#ifndef NC_DOF_GLSL
#define NC_DOF_GLSL

// Signed circle-of-confusion diameter in full-resolution pixels (+ behind the focus plane,
// - in front) for a view-axis distance in metres; mirrors rn_camera_coc_px() on the CPU.
float dof_coc_px(float depth_m) {
    float f = frame.lens.z;                       // mm
    float S = max(frame.lens.x * 1000.0, f * 1.0001);
    float d = min(depth_m, 1e9) * 1000.0;
    float c_mm = f * f / (frame.lens.y * (S - f)) * abs(d - S) / d;
    float px = c_mm * frame.lens.w;
    return d >= S ? px : -px;
}

// Pixels whose |CoC| is under this are in focus: they scatter nothing and are composited
// sharp from the full-resolution image.
#define DOF_IN_FOCUS_PX 1.0

#define DOF_LAYER_NONE (-1)
#define DOF_LAYER_FG 0
#define DOF_LAYER_BG 1

// One half-resolution texel as the prepare pass wrote it: rgb = the light of the full-res
// samples it carries divided by 4 (so upsampling preserves energy), cov = their share of the
// 2x2 footprint, coc / z = their (luminance-weighted) CoC and view depth, norm = the factor
// that makes this texel's own quad add exactly its light (dof_quad_side()).
struct DofTexel {
    vec3 rgb;
    float cov;
    float coc;
    float z;
    float norm;
    int layer;
};

// A bokeh quad's side in texels for a CoC in full-res pixels, `scale` full-res pixels per
// texel and the shape spanning `share` of the texture's width; up to DOF_NORM_MAX_SIDE texels
// rounded to 1 / DOF_NORM_STEPS, the steps of the quad normalisation table (pass_dof.c
// bokeh_norm_table; constants in gpu_shared.h), whose entry `index` is then exact for that side.
#include "gpu_shared.h"
#define DOF_NORM_STEPS float(NC_DOF_NORM_STEPS)
#define DOF_NORM_MAX_SIDE float(NC_DOF_NORM_MAX_SIDE)
#define DOF_NORM_ROW_CENTRED NC_DOF_NORM_ROW_CENTRED  // a quad centred on a texel: phase (1/2, 1/2)
// the table row of a quad centred at c (texels), c on the quarter-texel grid
// Where bokeh level m (NC_DOF_ATLAS texels square atlas; 128 >> m texels wide, one border texel
// around it) starts: pass_dof.c bokeh_origin, the same placement.
vec2 dof_bokeh_origin(int m) {
    return m == 0 ? vec2(1.0) : vec2(131.0, float(1 + 128 - (256 >> m) + 2 * (m - 1)));
}
int dof_norm_row(vec2 c) {
    ivec2 ph = ivec2(fract(c) * 4.0 + 0.5) & 3;
    return ph.y * 4 + ph.x;
}
float dof_quad_side(float coc_px, float scale, float share, out int index) {
    float side = max(abs(coc_px) / scale, 1.0) / share;
    index = -1;
    if (side > DOF_NORM_MAX_SIDE) return side;
    float i = floor((side - 1.0) * DOF_NORM_STEPS + 0.5);
    index = int(i);
    return 1.0 + i / DOF_NORM_STEPS;
}

DofTexel dof_texel(sampler2D colour, sampler2D cocz, ivec2 p) {
    vec4 c = texelFetch(colour, p, 0);
    vec3 k = texelFetch(cocz, p, 0).xyz;
    DofTexel t;
    t.rgb = c.rgb;
    t.cov = c.a;
    t.coc = k.x;
    t.z = k.y;
    t.norm = k.z;
    t.layer = abs(k.x) < DOF_IN_FOCUS_PX ? DOF_LAYER_NONE : (k.x < 0.0 ? DOF_LAYER_FG : DOF_LAYER_BG);
    return t;
}

// Scatter mode of a 2x2 block: 0 = nothing (all in focus), 1 = one merged quad, 2 = one quad
// per out-of-focus texel. Merging needs one layer and similar CoC; then how much colour, depth
// and coverage detail may be merged away grows with the blur: the block is 4x4 full-res pixels,
// nothing of it survives a bokeh several times wider, while a blur of a few pixels must keep it.
#define DOF_MODE_NONE 0
#define DOF_MODE_ONE 1
#define DOF_MODE_FOUR 2
#define DOF_MERGE_NARROW_PX 3.0  // |CoC| (full-res px) up to which the detail tolerance is tightest
#define DOF_MERGE_WIDE_PX 8.0   // |CoC| from which any detail merges
#define DOF_MERGE_COC_REL 0.15   // allowed CoC spread, relative (+ 0.5 px)
#define DOF_MERGE_LUM_REL 0.12   // allowed luminance contrast (max-min)/(max+min) when narrow
#define DOF_MERGE_CHROMA 0.08    // allowed chromaticity difference when narrow
#define DOF_MERGE_Z_REL 0.08     // allowed relative depth spread when narrow

int dof_block_mode(DofTexel t[4]) {
    bool any = false, all = true, one_layer = true;
    for (int i = 0; i < 4; i++) {
        any = any || t[i].layer != DOF_LAYER_NONE;
        all = all && t[i].layer != DOF_LAYER_NONE;
        one_layer = one_layer && t[i].layer == t[0].layer;
    }
    if (!any) return DOF_MODE_NONE;
    if (!all || !one_layer) return DOF_MODE_FOUR;
    float cmin = 1e30, cmax = 0.0, lmin = 1e30, lmax = 0.0, zmin = 1e30, zmax = 0.0, covmin = 1.0;
    vec3 chroma[4];
    for (int i = 0; i < 4; i++) {
        float a = abs(t[i].coc);
        cmin = min(cmin, a);
        cmax = max(cmax, a);
        float l = luminance(t[i].rgb);
        lmin = min(lmin, l);
        lmax = max(lmax, l);
        zmin = min(zmin, t[i].z);
        zmax = max(zmax, t[i].z);
        covmin = min(covmin, t[i].cov);
        chroma[i] = t[i].rgb / max(t[i].rgb.r + t[i].rgb.g + t[i].rgb.b, 1e-6);
    }
    if (cmax - cmin > DOF_MERGE_COC_REL * cmax + 0.5) return DOF_MODE_FOUR;
    float s = clamp((cmin - DOF_MERGE_NARROW_PX) / (DOF_MERGE_WIDE_PX - DOF_MERGE_NARROW_PX), 0.0, 1.0);
    if (s >= 1.0) return DOF_MODE_ONE;
    float loose = s * s;                              // 0 narrow .. 1 wide
    if (covmin < 0.99 - 0.75 * loose) return DOF_MODE_FOUR;   // a depth edge inside a texel
    if (lmax - lmin > mix(DOF_MERGE_LUM_REL, 1.0, loose) * (lmax + lmin) + 1e-5) return DOF_MODE_FOUR;
    if (zmax - zmin > mix(DOF_MERGE_Z_REL, 1.0, loose) * zmin) return DOF_MODE_FOUR;
    float dc = 0.0;
    for (int i = 1; i < 4; i++) {
        vec3 d = abs(chroma[i] - chroma[0]);
        dc = max(dc, max(d.r, max(d.g, d.b)));
    }
    return dc > mix(DOF_MERGE_CHROMA, 1.0, loose) ? DOF_MODE_FOUR : DOF_MODE_ONE;
}

// The 2x2 block b of texels (out-of-range texels count as in focus).
void dof_block(sampler2D colour, sampler2D cocz, ivec2 b, ivec2 n, out DofTexel t[4]) {
    for (int i = 0; i < 4; i++) {
        ivec2 q = 2 * b + ivec2(i & 1, i >> 1);
        t[i] = all(lessThan(q, n)) ? dof_texel(colour, cocz, q) : DofTexel(vec3(0.0), 0.0, 0.0, 0.0, 1.0, DOF_LAYER_NONE);
    }
}

#endif
