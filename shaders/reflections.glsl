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
// The scene's reflection probes (pass_probes.c): one cube each, captured by the renderer (lit,
// emissives, sky), its levels prefiltered with normalised Phong lobes (gpu_shared.h: level l has
// power NC_GPU_PROBE_POWER0 / 4^l), and each probe's irradiance as 9 SH coefficients. A scene
// without probes (info.x == 0) falls back to the procedural sky.
layout(set = 0, binding = 12) uniform samplerCubeArray g_probes;
layout(std430, set = 0, binding = 13) readonly buffer Probes {
    NC_GPU_MEMBERS(NC_GPU_PROBE_FIELDS)
} probes;

// The blend of the two probes nearest p: probe i weighs max(d2 - d_i, 0), d2 the third-nearest
// distance, which is 0 for every probe but the two nearest and already 0 for the second where it
// stops being one of them, so the blend has no seams; with two probes d2 = d0 + d1 (inverse
// distance). Returns the three nearest distances; i0, i1 (at c0, c1): the two nearest probes,
// found with every lane loading the same probe (no per-lane gathers).
vec3 probe_nearest(vec3 p, out int i0, out int i1, out vec3 c0, out vec3 c1) {
    vec3 d = vec3(1e30);
    i0 = 0;
    i1 = 0;
    c0 = c1 = vec3(0.0);
    uint n = min(probes.info.x, uint(NC_GPU_MAX_PROBES));
    for (uint i = 0u; i < n; i++) {
        vec3 c = probes.pos[i].xyz;
        float di = distance(p, c);
        bool n0 = di < d.x, n1 = di < d.y;
        d = n0 ? vec3(di, d.xy) : n1 ? vec3(d.x, di, d.y) : vec3(d.xy, min(d.z, di));
        i1 = n0 ? i0 : n1 ? int(i) : i1;
        c1 = n0 ? c0 : n1 ? c : c1;
        i0 = n0 ? int(i) : i0;
        c0 = n0 ? c : c0;
    }
    if (n < 3u) d.z = d.x + d.y;
    return d;
}

// Parallax correction (a local cubemap): follow the ray from p along r to where it leaves the
// probes' box (the street's corridor) and look that point up from the probe at c, so a puddle
// reflects the window above it rather than the one the probe sees in that direction. From
// outside the box, the ray as it is.
vec3 probe_dir(vec3 p, vec3 r, vec3 c) {
    vec3 rs = mix(vec3(1e-6), r, greaterThan(abs(r), vec3(1e-6)));
    vec3 t = max((probes.box_min.xyz - p) / rs, (probes.box_max.xyz - p) / rs);
    float tx = min(min(t.x, t.y), t.z);
    return tx > 0.0 ? p + r * tx - c : r;
}

// The irradiance (over pi) at p of normal n: the nearest probes' SH9, blended. The loop runs
// over every probe with the same index in every lane (uniform loads; a per-lane probe index
// would gather 18 vec4s a sample), the weight zero for all but two; the nine terms are written
// out (a local array indexed in a loop lives in memory on llvmpipe, which cost more than the
// rest of this together).
vec3 probe_irradiance(vec3 p, vec3 n) {
    int i0, i1;
    vec3 c0, c1;
    vec3 d = probe_nearest(p, i0, i1, c0, c1);
    vec3 e = vec3(0.0);
    float wsum = 0.0;
    uint np = min(probes.info.x, uint(NC_GPU_MAX_PROBES));
    for (uint i = 0u; i < np; i++) {
        float w = max(d.z - distance(p, probes.pos[i].xyz), 0.0);
        uint b = i * 9u;
        vec3 ei = probes.sh[b].rgb * 0.282095 +
                  (probes.sh[b + 1u].rgb * n.y + probes.sh[b + 2u].rgb * n.z +
                   probes.sh[b + 3u].rgb * n.x) * 0.488603 +
                  (probes.sh[b + 4u].rgb * (n.x * n.y) + probes.sh[b + 5u].rgb * (n.y * n.z) +
                   probes.sh[b + 7u].rgb * (n.x * n.z)) * 1.092548 +
                  probes.sh[b + 6u].rgb * (0.315392 * (3.0 * n.z * n.z - 1.0)) +
                  probes.sh[b + 8u].rgb * (0.546274 * (n.x * n.x - n.y * n.y));
        e += w * ei;
        wsum += w;
    }
    return max(e / max(wsum, 1e-20), vec3(0.0));
}

vec3 refl_fill(ReflSample s) {
    if (!fx(NC_GPU_FX_IBL)) return vec3(0.0);
    vec3 sky = sky_radiance(normalize(vec3(s.r.x, max(s.r.y, -0.2), s.r.z)), false);
    // the level of the Phong lobe a Blinn-Phong power stands for (about a quarter of it)
    float lod = clamp(0.5 * log2(float(NC_GPU_PROBE_POWER0) / max(0.25 * s.power, 1e-3)), 0.0,
                      float(NC_GPU_PROBE_MIPS - 1));
    int i0, i1;
    vec3 c0, c1;
    vec3 d = probe_nearest(s.p, i0, i1, c0, c1);
    float a = max(d.z - d.x, 0.0), b = max(d.z - d.y, 0.0), w0 = a / max(a + b, 1e-20);
    vec3 r0 = textureLod(g_probes, vec4(probe_dir(s.p, s.r, c0), float(i0)), lod).rgb;
    vec3 r1 = textureLod(g_probes, vec4(probe_dir(s.p, s.r, c1), float(i1)), lod).rgb;
    return probes.info.x > 0u ? mix(r1, r0, w0) : sky;
}

// ---- planar reflection (planar_reflections) ----

// ---- billboard reflections (billboard_reflections) and their shadows (reflection_shadows) ----

// The radiance arriving at s along its reflected ray, before Fresnel.
vec3 reflection_radiance(ReflSample s) {
    return refl_fill(s);
}

#endif
