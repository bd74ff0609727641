// reflections.glsl — the reflected radiance of one G-buffer sample, as the Samaritan talk
// composes it: "billboard reflections" (textured quads hit by the reflected eye ray, the ~3
// nearest composited front to back, shadowed by the distance field) over the fill, which is
// the planar reflection on the ground plane and the prefiltered scene cubemap (or the sky)
// everywhere else. Included by lighting_body.glsl (both MSAA passes, 1x, the reference), so
// every term works at edge samples as in pass 1. Each technique keeps to its own section.
#ifndef NC_REFLECTIONS_GLSL
#define NC_REFLECTIONS_GLSL

// One shading sample as the reflection terms see it.
struct ReflSample {
    ivec2 pix;   // the pixel (light-tile and half-resolution lookups)
    vec2 uv;     // the sample's screen position in [0, 1]
    vec3 p;      // world position
    vec3 n;      // specular normal (the wet material's water layer where there is one)
    vec3 v;      // unit vector toward the eye
    vec3 r;      // reflected eye ray, unit
    float power; // normalised Blinn-Phong specular power (roughness)
};

// ---- cubemap / sky fill (ibl) ----
vec3 refl_fill(ReflSample s) {
    if (!fx(NC_GPU_FX_IBL)) return vec3(0.0);
    return sky_radiance(normalize(vec3(s.r.x, max(s.r.y, -0.2), s.r.z)), false);
}

// ---- planar reflection (planar_reflections) ----

// ---- billboard reflections (billboard_reflections) and their shadows (reflection_shadows) ----
// The quads and their per-tile lists (binding 14, billboard_cull.comp), their texture array
// (15: premultiplied colour, alpha = opacity, mips), the distance-field volume (16) and the
// half-resolution reflection-shadow mask (17, refl_shadow.comp), all from pass_billboards.c.
#define BB_BUFFER_BINDING 14
#define BB_SDF_BINDING 16
#include "billboards.glsl"
layout(set = 0, binding = 15) uniform sampler2DArray u_bb_tex;
layout(set = 0, binding = 17) uniform usampler2D u_refl_shadow;

// One hit (t, id, coordinates lc, visibility times coverage v) behind what c holds (rgb colour,
// a transmittance). Glossy: the blur level is the footprint of the specular lobe at the hit's
// distance, at least the pixel's own footprint there, over the billboard's texel; the two levels
// around it are array layers read at their only level (RN_BILLBOARD_TEX_LEVELS). Selects, not
// products with 0, where there is no hit: past the frame's billboards the buffer holds whatever
// the memory held before (a NaN times 0 is a NaN).
vec4 bb_composite(vec4 c, float t, int id, vec2 lc, float v, float lobe, float pixel, float eye) {
    Billboard b = bb[max(id, 0)];
    float texel = 2.0 * min(b.axis_u.w, b.axis_v.w) / float(NC_GPU_BB_TEX_SIZE);
    float foot = max(t * lobe, (eye + t) * pixel);
    float lod = min(log2(max(foot / max(texel, 1e-4), 1.0)), float(NC_GPU_BB_TEX_LEVELS - 1));
    float l0 = floor(lod);
    float base = b.center.w * float(NC_GPU_BB_TEX_LEVELS);
    vec2 uv = vec2(0.5 + 0.5 * lc.x, 0.5 - 0.5 * lc.y);
    vec4 tx = mix(textureLod(u_bb_tex, vec3(uv, base + l0), 0.0),
                  textureLod(u_bb_tex, vec3(uv, base + min(l0 + 1.0, float(NC_GPU_BB_TEX_LEVELS - 1))), 0.0),
                  lod - l0);
    vec3 add = id >= 0 ? c.a * v * b.radiance.rgb * tx.rgb : vec3(0.0);
    float keep = id >= 0 ? 1.0 - v * b.radiance.a * tx.a : 1.0;
    return vec4(c.rgb + add, c.a * keep);
}

// The ~3 nearest billboards on s's reflected ray composited front to back over `fill`: each hit
// adds its colour (times what the nearer ones let through, its visibility through the static
// scene and its coverage of the lobe) and lets through 1 - its opacity (times the same); the fill
// shows through what is left.
vec3 refl_billboards(ReflSample s, vec3 fill) {
    float weight = bb_weight(s.power);
    if (!fx(NC_GPU_FX_BILLBOARD_REFLECTIONS) || weight <= 0.0) return fill;
    float lobe = bb_lobe(s.power);
    BBHits h = bb_trace(s.pix, s.p, s.r, lobe);
    vec4 vis = vec4(1.0);
    if (fx(NC_GPU_FX_REFLECTION_SHADOWS) && h.id.x >= 0) {
        float z = dot(s.p - frame.cam_pos.xyz, frame.cam_axis.xyz);
        vis = mask_upsample(u_refl_shadow, s.pix, z, s.n);
    }
    float pixel = 2.0 * frame.resolution.w / abs(frame.proj[1][1]);
    float eye = distance(s.p, frame.cam_pos.xyz);
    vec4 c = vec4(0.0, 0.0, 0.0, 1.0); // rgb colour so far, a what the nearer hits let through
    c = bb_composite(c, h.t.x, h.id.x, h.lc0, vis.x * h.cov.x, lobe, pixel, eye);
    c = bb_composite(c, h.t.y, h.id.y, h.lc1, vis.y * h.cov.y, lobe, pixel, eye);
    c = bb_composite(c, h.t.z, h.id.z, h.lc2, vis.z * h.cov.z, lobe, pixel, eye);
    return mix(fill, c.rgb + c.a * fill, weight);
}

// The radiance arriving at s along its reflected ray, before Fresnel.
vec3 reflection_radiance(ReflSample s) {
    return refl_billboards(s, refl_fill(s));
}

#endif
