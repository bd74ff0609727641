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

// The radiance arriving at s along its reflected ray, before Fresnel.
vec3 reflection_radiance(ReflSample s) {
    return refl_fill(s);
}

#endif
