// lighting_body.glsl — deferred lighting of one G-buffer sample: every light of the pixel's
// tile with filtered shadows, diffuse on the diffuse normal and specular on the specular normal
// (two-layer wet material), the environment (sky) as image-based light, and the sky itself where
// no surface was drawn (emissive surfaces add theirs in a forward pass afterwards). Included by:
//   lighting.frag            single-sampled G-buffer
//   lighting_ms.frag         4x G-buffer pass 1: the edge heuristic, then edges are discarded and
//                            every other pixel is shaded once (mean of its samples), its stencil
//                            marked
//   lighting_ms_sample.frag  4x G-buffer, per sample (gl_SampleID) — the all-samples reference
//   lighting_edges.comp      4x G-buffer, per sample of each pixel of the edge list (LIGHTING_COMPUTE)
// The first three are fragment shaders writing their target; the compute variant stores samples.
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
#include "lighting.glsl"
#include "reflections.glsl"
#if !defined(LIGHTING_COMPUTE) && !(defined(MSAA) && !defined(PER_SAMPLE))
layout(early_fragment_tests) in;
#endif
#ifndef LIGHTING_COMPUTE
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
#endif
#ifdef MSAA
layout(set = 0, binding = 1) uniform sampler2DMS g_albedo;
layout(set = 0, binding = 2) uniform sampler2DMS g_spec;
layout(set = 0, binding = 3) uniform sampler2DMS g_normal;
layout(set = 0, binding = 4) uniform sampler2DMS g_depth;
#if defined(LIGHTING_COMPUTE)
#define GB(t) texelFetch(t, pix, sample_index)
#elif defined(PER_SAMPLE)
#define GB(t) texelFetch(t, pix, gl_SampleID)
#else
#include "msaa.glsl"
#endif
#else
layout(set = 0, binding = 1) uniform sampler2D g_albedo;
layout(set = 0, binding = 2) uniform sampler2D g_spec;
layout(set = 0, binding = 3) uniform sampler2D g_normal;
layout(set = 0, binding = 4) uniform sampler2D g_depth;
#define GB(t) texelFetch(t, pix, 0)
#endif
layout(set = 0, binding = 5) uniform sampler2DArrayShadow g_shadow;
layout(std430, set = 0, binding = 6) readonly buffer Tiles { uint tile_mask[]; };
// invocation counters: [0] pixels pass 1 shaded (after its discards), [1] samples shaded per
// sample (the MSAA statistics; a pipeline-statistics query also counts the fragments pass 1
// discards, and lavapipe's counts every rasterised pixel)
layout(std430, set = 0, binding = 7) buffer Counters { uint invocations[2]; };

// The radiance leaving one G-buffer sample toward the camera: albedo (linear) and gs (specular),
// nd/ns its diffuse and specular normals, d its depth (0: no surface, the sky), uv its position
// on the screen, surf the G-buffer's surface code (albedo alpha: id, wet and SSS bits).
vec3 shade_gbuffer(ivec2 pix, vec2 uv, float d, vec3 albedo, vec4 gs, vec3 nd, vec3 ns, float surf) {
    vec3 p_far = world_from_depth(uv, 1e-7);
    vec3 view_dir = normalize(p_far - frame.cam_pos.xyz);
    // view=reflections: the reflected radiance alone (below), black where no surface is
    bool refl_view = frame.flags.y == NC_GPU_VIEW_REFLECTIONS;
    if (d <= 0.0) {
        return refl_view ? vec3(0.0) : sky_radiance(view_dir, true);
    }
    vec3 f0 = gs.rgb * gs.rgb;
    float power = spec_power_decode(gs.a);
    vec3 p = world_from_depth(uv, d);
    vec3 v = -view_dir;
    // wet surfaces (gbuffer.frag's wet bit, set with wet on) reflect the lights with the
    // lengthy specular, stretched the more the glossier the water film, up to the frame's
    // stretch; the reflection fades at the light's reach, not its range
    bool wet_surf = (uint(surf * 255.0 + 0.5) & uint(NC_GPU_SURF_WET)) != 0u;
    float stretch = wet_surf ? mix(1.0, frame.near_far.z, smoothstep(256.0, 3000.0, power)) : 1.0;

    vec3 diffuse = vec3(0.0), specular = vec3(0.0);
    // only the lights the tile's culling kept (light_cull.comp)
    const uint TILE = uint(NC_GPU_LIGHT_TILE);
    uint tiles_x = (uint(frame.resolution.x) + (TILE - 1u)) / TILE;
    uint word = tile_mask[(uint(pix.y) / TILE) * tiles_x + uint(pix.x) / TILE];
    uint mask = word & LIGHT_MASK_ALL;
    // The filtered shadow lookups first, in a loop over the tile's shadowed lights only, each
    // kept by its layer. llvmpipe does not branch around the body of an if: a lookup guarded
    // by "this light casts a shadow" inside the light loop ran for every light of the tile, four
    // times as many as cast one (closeup), and was half the cost of the pass.
    uint smask = fx(NC_GPU_FX_SHADOWS) ? word >> uint(NC_GPU_MAX_LIGHTS) : 0u;
    vec4 sh_lo = vec4(1.0), sh_hi = vec4(1.0); // by shadow layer: 0..3, 4..7
    // Both loops test for their end at the bottom, with no continue: llvmpipe runs a loop's
    // body again as long as any lane is still in the loop, even when every lane then breaks at
    // its top, so a while loop paid one idle trip (a whole light) per pixel. An empty mask still
    // runs one trip, that stores nothing.
    for (;;) {
        int i = findLSB(smask);
        smask &= smask - 1u;
        Light L = frame.lights[max(i, 0)];
        int layer = i < 0 ? -1 : int(L.cone.z);
        float f = shadow_factor(g_shadow, max(layer, 0), L.shadow_mat, p, nd, uvec2(pix));
        sh_lo = mix(sh_lo, vec4(f), equal(ivec4(layer), ivec4(0, 1, 2, 3)));
        sh_hi = mix(sh_hi, vec4(f), equal(ivec4(layer), ivec4(4, 5, 6, 7)));
        if (smask == 0u) break;
    }
    for (;;) {
        int i = findLSB(mask);
        mask &= mask - 1u;
        Light L = frame.lights[max(i, 0)];
        vec3 l;
        float e_reach;
        float e = light_illuminance2(L, p, l, e_reach);
        float e_spec = wet_surf ? e_reach : e;
        float ndl = dot(nd, l), nsl = dot(ns, l);
        if (i >= 0 && !(e_spec <= 0.0) && !(ndl <= 0.0 && nsl <= 0.0)) {
            float sh = 1.0;
            if (L.cone.z >= 0.0 && fx(NC_GPU_FX_SHADOWS)) {
                int layer = int(L.cone.z);
                sh = layer < 4 ? sh_lo[layer & 3] : sh_hi[layer & 3];
            }
            vec3 E = L.color.rgb * e * sh, Es = L.color.rgb * e_spec * sh;
            diffuse += E * max(ndl, 0.0);
            specular += Es * max(nsl, 0.0) * spec_lengthy(ns, v, l, f0, power, stretch);
        }
        if (mask == 0u) break;
    }
    vec3 color = albedo / PI * diffuse + specular;
    // environment lighting: uniform ambient fill plus, with ibl, the sky as irradiance and as a
    // glossy reflection (Fresnel-weighted, roughness from the specular power)
    vec3 amb = frame.ambient.rgb;
    if (fx(NC_GPU_FX_IBL)) {
        vec3 irr = mix(frame.sky_horizon.rgb * 0.6, frame.sky_zenith.rgb, clamp(nd.y * 0.5 + 0.5, 0.0, 1.0));
        amb += irr;
    }
    // the reflected radiance (reflections.glsl: billboards over the planar reflection or the
    // cubemap fill), Fresnel-weighted with the roughness from the specular power
    if (fx(NC_GPU_FX_IBL) || fx(NC_GPU_FX_PLANAR_REFLECTIONS) || fx(NC_GPU_FX_BILLBOARD_REFLECTIONS)) {
        float nv = max(dot(ns, v), 0.0);
        vec3 F = f0 + (max(vec3(1.0 - min(power / 4096.0, 0.9)), f0) - f0) * pow(1.0 - nv, 5.0);
        ReflSample rs = ReflSample(pix, uv, p, ns, v, reflect(-v, ns), power);
        vec3 reflected = F * reflection_radiance(rs);
        if (refl_view) return reflected;
        color += reflected;
    }
    if (refl_view) return vec3(0.0);
    color += albedo * amb;
    return color;
}

#ifndef LIGHTING_COMPUTE
void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
#if defined(MSAA) && !defined(PER_SAMPLE)
    // Samaritan's pass 1: "if heuristic(depth/normal) do discard, otherwise shade per pixel". A
    // discarded pixel keeps the stencil clear (pass 2 shades its samples); every other pixel
    // writes stencil 1 to all its samples.
    MsaaPixel px = msaa_fetch(g_depth, g_normal, g_albedo, g_spec, pix);
    if (msaa_pixel_is_edge(px)) discard;
    vec3 albedo = 0.25 * (albedo_decode(px.a0.rgb) + albedo_decode(px.a1.rgb) +
                          albedo_decode(px.a2.rgb) + albedo_decode(px.a3.rgb));
#endif
    {
        // one atomic per subgroup, not per invocation (helper invocations have no side effects)
        uint n = subgroupAdd(1u);
#ifdef PER_SAMPLE
        if (subgroupElect()) atomicAdd(invocations[1], n);
#else
        if (subgroupElect()) atomicAdd(invocations[0], n);
#endif
    }
#ifdef PER_SAMPLE
    vec2 uv = (vec2(pix) + gl_SamplePosition) * frame.resolution.zw;
#else
    vec2 uv = (vec2(pix) + 0.5) * frame.resolution.zw;
#endif
#if defined(MSAA) && !defined(PER_SAMPLE)
    // A non-edge pixel's samples see one surface, but may come from different triangles of it (a
    // pixel-rate G-buffer writes one value per triangle per pixel): shade the mean of the
    // samples, which to first order is the mean of shading each sample — what the all-samples
    // reference does. Their mean depth is the surface at the pixel centre (the sample pattern is
    // symmetric about it), where this pass shades; their normals' normalised mean (the
    // heuristic bounds their spread); specular colour and power are one material's and the
    // same on every sample of a non-edge pixel: sample 0's.
    float d = 0.25 * (px.depth.x + px.depth.y + px.depth.z + px.depth.w);
    vec3 nd = normalize(oct_decode(px.n0.xy) + oct_decode(px.n1.xy) + oct_decode(px.n2.xy) +
                        oct_decode(px.n3.xy));
    vec3 ns = normalize(oct_decode(px.n0.zw) + oct_decode(px.n1.zw) + oct_decode(px.n2.zw) +
                        oct_decode(px.n3.zw));
    o_color = vec4(shade_gbuffer(pix, uv, d, albedo, px.spec0, nd, ns, px.a0.a), 1.0);
#else
    vec4 gn = GB(g_normal);
    vec4 ga = GB(g_albedo);
    o_color = vec4(shade_gbuffer(pix, uv, GB(g_depth).r, albedo_decode(ga.rgb), GB(g_spec), oct_decode(gn.xy),
                                 oct_decode(gn.zw), ga.a), 1.0);
#endif
}
#endif
