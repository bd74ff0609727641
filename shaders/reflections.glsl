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

// The two probes nearest p, blended by distance: weights d2 - d0 and d2 - d1 (normalised), d2
// the third-nearest distance, so a probe's weight is already 0 where it stops being one of the
// two nearest and the blend has no seams; with only two probes d2 = d0 + d1 (inverse distance).
void probe_pair(vec3 p, out int i0, out int i1, out float w0) {
    float d0 = 1e30, d1 = 1e30, d2 = 1e30;
    i0 = 0;
    i1 = 0;
    uint n = min(probes.info.x, uint(NC_GPU_MAX_PROBES));
    for (uint i = 0u; i < n; i++) {
        float d = distance(p, probes.pos[i].xyz);
        if (d < d0) {
            d2 = d1; d1 = d0; i1 = i0; d0 = d; i0 = int(i);
        } else if (d < d1) {
            d2 = d1; d1 = d; i1 = int(i);
        } else if (d < d2) {
            d2 = d;
        }
    }
    if (n < 3u) d2 = d0 + d1;
    float a = max(d2 - d0, 0.0), b = max(d2 - d1, 0.0);
    w0 = n < 2u ? 1.0 : a / max(a + b, 1e-6);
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

// The irradiance (over pi) at p of normal n from the two nearest probes' SH9.
vec3 probe_irradiance(vec3 p, vec3 n) {
    int i0, i1;
    float w0;
    probe_pair(p, i0, i1, w0);
    float y[9] = float[](0.282095, 0.488603 * n.y, 0.488603 * n.z, 0.488603 * n.x,
                         1.092548 * n.x * n.y, 1.092548 * n.y * n.z,
                         0.315392 * (3.0 * n.z * n.z - 1.0), 1.092548 * n.x * n.z,
                         0.546274 * (n.x * n.x - n.y * n.y));
    vec3 e0 = vec3(0.0), e1 = vec3(0.0);
    for (int k = 0; k < 9; k++) {
        e0 += probes.sh[i0 * 9 + k].rgb * y[k];
        e1 += probes.sh[i1 * 9 + k].rgb * y[k];
    }
    return max(mix(e1, e0, w0), vec3(0.0));
}

vec3 refl_fill(ReflSample s) {
    if (!fx(NC_GPU_FX_IBL)) return vec3(0.0);
    vec3 sky = sky_radiance(normalize(vec3(s.r.x, max(s.r.y, -0.2), s.r.z)), false);
    // the level of the Phong lobe a Blinn-Phong power stands for (about a quarter of it)
    float lod = clamp(0.5 * log2(float(NC_GPU_PROBE_POWER0) / max(0.25 * s.power, 1e-3)), 0.0,
                      float(NC_GPU_PROBE_MIPS - 1));
    int i0, i1;
    float w0;
    probe_pair(s.p, i0, i1, w0);
    vec3 c0 = textureLod(g_probes, vec4(probe_dir(s.p, s.r, probes.pos[i0].xyz), float(i0)), lod).rgb;
    vec3 c1 = textureLod(g_probes, vec4(probe_dir(s.p, s.r, probes.pos[i1].xyz), float(i1)), lod).rgb;
    return probes.info.x > 0u ? mix(c1, c0, w0) : sky;
}

// ---- planar reflection (planar_reflections) ----

// ---- billboard reflections (billboard_reflections) and their shadows (reflection_shadows) ----

// The radiance arriving at s along its reflected ray, before Fresnel.
vec3 reflection_radiance(ReflSample s) {
    return refl_fill(s);
}

#endif
