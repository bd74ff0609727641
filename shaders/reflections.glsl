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

// The irradiance (over pi) at p of normal n: the two nearest probes' irradiance cubes (cubes
// info.x + i of the array: pass_probes.c evaluates each probe's SH9 into every texel), blended
// as refl_fill blends their radiance. One filtered lookup a probe, at the level of 8-texel
// faces (the SH's lobes are far wider than a texel): summing the SH9 terms over the probes was
// 36 vec4 loads a sample, gathers on llvmpipe, and cost more than every other reflection term.
vec3 probe_irradiance(vec3 p, vec3 n) {
    int i0, i1;
    vec3 c0, c1;
    vec3 d = probe_nearest(p, i0, i1, c0, c1);
    float a = max(d.z - d.x, 0.0), b = max(d.z - d.y, 0.0), w0 = a / max(a + b, 1e-20);
    float base = float(probes.info.x), lod = float(NC_GPU_PROBE_IRR_LOD);
    vec3 e0 = textureLod(g_probes, vec4(n, base + float(i0)), lod).rgb;
    vec3 e1 = textureLod(g_probes, vec4(n, base + float(i1)), lod).rgb;
    return mix(e1, e0, w0);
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
// pass_planar.c's image: the scene seen from the camera mirrored about the ground plane y = 0,
// at half the frame's size, rgb the radiance, a the distance from the mirrored eye to what was
// hit; level k blurred over ~2^k texels. A 1x1 stand-in (never read) when the effect is off.
layout(set = 0, binding = 10) uniform sampler2D g_planar;

// Whether s lies on the mirrored plane (common.glsl planar_takes).
bool refl_on_ground(ReflSample s) { return planar_takes(s.p, s.n); }

// The angular radius (radians) a reflection of specular power `power` is blurred over: the
// reflected lobe of normalised Blinn-Phong, about 2 / sqrt(power + 2), less that of the highest
// power the G-buffer encodes (8192, "roughness 0": a mirror, no blur).
float refl_spread(float power) {
    return max(2.0 / sqrt(power + 2.0) - 2.0 / sqrt(8192.0 + 2.0), 0.0);
}

// The planar reflection along s's reflected ray into c, where it applies (false elsewhere: the
// caller takes the fill). The hit distance D comes from the image itself at the sample's own
// screen position (a point on the plane is where the mirrored view sees it too), from level 1
// (2x2 texels averaged): at a reflected edge (a kerb against the sky) D jumps, and so would the
// blur level within a pixel that MSAA pass 1 shades once at its centre (render.msaa). The
// reflected ray's point at that distance, mirrored, projected by the frame's view-projection,
// is where the mirrored view shows it: a flat normal lands on s.uv, a bumped normal's xz
// (cobbles, water ripples) moves the lookup by as much as its tilt turns the ray, more for
// farther hits. The level: refl_spread(power) times D, in texels of level 0 at the path's
// length eye -> p -> hit (a level k texel is about 2^k of those, blurred over as many:
// planar_mips.comp). Billboard reflections composite over what this returns
// (reflection_radiance).
bool refl_planar(ReflSample s, out vec3 c) {
    c = vec3(0.0);
    if (!refl_on_ground(s)) return false;
    float eye_dist = distance(frame.cam_pos.xyz, s.p);
    float hit = textureLod(g_planar, s.uv, 1.0).a;
    float D = max(hit - eye_dist, 0.0);
    vec4 clip = frame.view_proj * vec4((s.p + s.r * D) * vec3(1.0, -1.0, 1.0), 1.0);
    vec2 uv = clip.w > 1e-4 ? clip.xy / clip.w * 0.5 + 0.5 : s.uv;
    float spread = refl_spread(s.power);
    float texel = (eye_dist + D) * 2.0 / (abs(frame.proj[1][1]) * float(textureSize(g_planar, 0).y));
    float lod = log2(max(D * spread / texel, 1.0));
    c = textureLod(g_planar, uv, lod).rgb;
    return true;
}

// ---- dynamic reflection shadows (reflection_shadows; pass_dyn_refl_shadow.c) ----
// The share of a ground sample's reflection that the dynamic objects (the character) block, seen
// from the mirrored eye: quads per occluding texel, sized from how far above the ground they
// are (soft where high, sharp at the feet). A 1x1 zero stand-in when there is none.
layout(set = 0, binding = 11) uniform sampler2D g_dyn_shadow;

// What of s's reflection gets past the dynamic objects (1 off the ground plane, with the effect
// off, or nothing dynamic in the mirror): the fill below, the billboard hits and the lights'
// specular reflections on the ground (lighting_body.glsl) multiply by it; a light's highlight
// at s comes along s's reflected ray, which the mask says the character blocks (the mask keeps
// no depth: a light nearer than the character along that ray is darkened too). The planar
// reflection does not: the character is in its image. Looked up at the sample's own
// screen position (a ground point's place in the mirrored view), without the bumped normal's
// offset: the mask is a soft quarter-size image.
float refl_dyn_visibility(ReflSample s) {
    if (!fx(NC_GPU_FX_REFLECTION_SHADOWS) || !(frame.cam_pos.y > 1e-3) || !(abs(s.p.y) < 0.01) ||
        !(s.n.y > 0.7))
        return 1.0;
    return 1.0 - clamp(textureLod(g_dyn_shadow, s.uv, 0.0).r, 0.0, 1.0);
}

// ---- billboard reflections (billboard_reflections) and their shadows (reflection_shadows) ----
// Traced and composited at half resolution by pass_billboards.c (refl_shadow*.comp: the ~3
// nearest billboards on each texel's reflected ray, front to back, each times its visibility
// through the distance field and its coverage of the lobe); binding 17 holds the premultiplied
// colour and the transmittance left for the fill, with each texel's depth and normal.
#define BB_BUFFER_BINDING 14
#include "billboards.glsl"
layout(set = 0, binding = 17) uniform usampler2D u_refl_shadow;

// The billboards on s's reflected ray over `fill`: the half-resolution composite upsampled
// bilaterally (a texel of another surface lends s nothing), its colour plus what it lets through
// of the fill, faded in by the surface's gloss (bb_weight).
vec3 refl_billboards(ReflSample s, vec3 fill) {
    float weight = bb_weight(s.power);
    if (!fx(NC_GPU_FX_BILLBOARD_REFLECTIONS) || weight <= 0.0) return fill;
    float z = dot(s.p - frame.cam_pos.xyz, frame.cam_axis.xyz);
    float vis0;
    vec4 c = bb_refl_upsample(u_refl_shadow, s.pix, z, s.n, vis0);
    return mix(fill, c.rgb + c.a * fill, weight);
}

// The radiance arriving at s along its reflected ray, before Fresnel.
vec3 reflection_radiance(ReflSample s) {
    // On the ground plane the planar reflection is the exact one (the mirrored scene with its
    // emissives and the character): nothing composites over it. Elsewhere, or with it off, the
    // billboards over the cubemap fill, and on the ground what the character blocks of those.
    vec3 c;
    if (refl_planar(s, c)) return c;
    return refl_billboards(s, refl_fill(s)) * refl_dyn_visibility(s);
}

#endif
