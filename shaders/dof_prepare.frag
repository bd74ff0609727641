// dof_prepare.frag — DoF step 1: the half-resolution input of the scatter. Each half-res texel
// carries the full-res samples of its 2x2 footprint that share one layer: the foreground ones if
// any (they occlude), else the background ones; in-focus samples stay with the sharp
// full-resolution image. rgb = their light / 4 (energy-preserving under the later upsampling),
// a = their share of the footprint; CoC and depth are luminance-weighted so a tiny bright
// source (a lamp, a calibration sphere) keeps its own CoC against a dark surround.
// The naive bench mode runs it at full resolution (scale 1): one texel per pixel.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "dof.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out vec4 o_cocz;  // coc, z, quad normalisation
layout(set = 0, binding = 1) uniform sampler2D u_hdr;
layout(set = 0, binding = 2) uniform sampler2D u_depth;
layout(set = 0, binding = 3) uniform sampler2D u_norm;  // pass_dof.c bokeh_norm_table
// size.z = scale (gpu_shared.h)
layout(push_constant) uniform Push { NC_GPU_MEMBERS(NC_GPU_DOF_PUSH_FIELDS) } pc;

void main() {
    ivec2 hp = ivec2(gl_FragCoord.xy);
    ivec2 fmax = ivec2(frame.resolution.xy) - 1;
    int scale = pc.size.z;
    vec3 c[4];
    float k[4], z[4];
    int n = scale * scale;
    for (int i = 0; i < n; i++) {
        ivec2 p = min(hp * scale + ivec2(i & 1, i >> 1), fmax);
        c[i] = texelFetch(u_hdr, p, 0).rgb;
        z[i] = linear_depth(texelFetch(u_depth, p, 0).r);
        k[i] = dof_coc_px(z[i]);
    }
    bool fg = false, bg = false;
    for (int i = 0; i < n; i++) {
        fg = fg || k[i] <= -DOF_IN_FOCUS_PX;
        bg = bg || k[i] >= DOF_IN_FOCUS_PX;
    }
    vec3 rgb = vec3(0.0);
    float wsum = 0.0, ksum = 0.0, zsum = 0.0;
    bool take[4];
    for (int i = 0; i < n; i++) {
        take[i] = fg ? k[i] <= -DOF_IN_FOCUS_PX : bg ? k[i] >= DOF_IN_FOCUS_PX : true;
        if (!take[i]) continue;
        float w = luminance(c[i]) + 1e-4;
        rgb += c[i];
        wsum += w;
        ksum += w * k[i];
        zsum += w * min(z[i], 60000.0);
    }
    // Coverage. A tiny bright source against a dark surround with another CoC (a lamp before the
    // sky) sets the texel's CoC; the surround's samples, scattered with the source's smaller,
    // taller kernel at full weight, would make the layer's coverage exceed 1 where that overlaps
    // their own blur, and rgb / a would dim the source (16 % for an 11 px bokeh against a 22 px
    // sky). So a sample of another CoC keeps only the coverage density its own kernel would have
    // had at the centre: (kc / k)^2 when that kernel is wider. Its light still goes with the texel.
    float kc = ksum / wsum, similar = 0.0;
    for (int i = 0; i < n; i++) {
        float r = abs(kc) / max(abs(k[i]), 1e-3);
        if (take[i]) similar += abs(k[i] - kc) <= max(0.25 * abs(kc), 1.0) ? 1.0 : min(r * r, 1.0);
    }
    o_colour = vec4(rgb / float(n), similar / float(n));
    // the normalisation of this texel's own quad, for the CoC the scatter will read back
    // (rounded to half, as the target stores it)
    float kh = unpackHalf2x16(packHalf2x16(vec2(kc, 0.0))).x;
    int index;
    dof_quad_side(kh, float(scale), pc.misc.y, index);
    float norm = index >= 0 ? texelFetch(u_norm, ivec2(index, DOF_NORM_ROW_CENTRED), 0).r : 1.0;
    o_cocz = vec4(kc, zsum / wsum, norm, 0.0);
}
