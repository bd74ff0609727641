// refl_shadow_body.glsl — the billboard reflections at half resolution (pass_billboards.c):
// for the surface under each half-resolution texel (full-resolution pixel 2x, 2y; sample 0 at
// 4x), its reflected eye ray's nearest billboard hits, with reflection_shadows their soft
// visibility through the distance field (billboards.glsl bb_visibility), composited front to back
// (bb_composite), stored with the texel's depth and normal for the lighting's bilateral
// upsampling (bb_refl_upsample), which composites the result over its fill.
// Included by refl_shadow.comp (1x G-buffer) and refl_shadow_ms.comp (4x).
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
#define BB_BUFFER_BINDING 3
#define BB_SDF_BINDING 4
#define BB_TEX_BINDING 7
#include "billboards.glsl"
layout(local_size_x = NC_GPU_REFL_SHADOW_GROUP, local_size_y = NC_GPU_REFL_SHADOW_GROUP) in;
#ifdef MSAA
layout(set = 0, binding = 1) uniform sampler2DMS u_depth;
layout(set = 0, binding = 2) uniform sampler2DMS u_normal;
#else
layout(set = 0, binding = 1) uniform sampler2D u_depth;
layout(set = 0, binding = 2) uniform sampler2D u_normal;
#endif
layout(set = 0, binding = 5, rgba32ui) uniform writeonly uimage2D u_mask;
#ifdef MSAA
layout(set = 0, binding = 6) uniform sampler2DMS u_spec;
#else
layout(set = 0, binding = 6) uniform sampler2D u_spec;
#endif

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_mask);
    if (q.x >= size.x || q.y >= size.y) return;
    ivec2 pix = min(q * int(max(bb_head.w & 0xffu, 1u)), ivec2(frame.resolution.xy) - 1);
    float d = texelFetch(u_depth, pix, 0).r;
    vec3 n = oct_decode(texelFetch(u_normal, pix, 0).zw);
    vec3 vis = vec3(1.0);
    vec4 c = vec4(0.0, 0.0, 0.0, 1.0); // colour so far, transmittance left
    float vis0 = -1.0;
    float power = spec_power_decode(texelFetch(u_spec, pix, 0).a);
    vec2 uv = (vec2(pix) + 0.5) * frame.resolution.zw;
    vec3 p = world_from_depth(uv, max(d, 1e-7));
    // the ground the planar reflection takes is left out (the lighting reads none of it there)
    if (d > 0.0 && bb_weight(power) > 0.0 && !planar_takes(p, n)) {
        vec3 r = reflect(normalize(p - frame.cam_pos.xyz), n);
        float lobe = bb_lobe(power);
        BBHits h = bb_trace(pix, p, r, lobe);
        // leave the surface by a bit of a voxel first: the volume rounds its edges
        if (h.id.x >= 0 && fx(NC_GPU_FX_REFLECTION_SHADOWS))
            vis = bb_visibility(h, p + n * (0.5 * sdf_lo.w), r);
        vis0 = h.id.x >= 0 ? vis.x : -1.0;
        // the glossy level from the full-resolution pixel's footprint: the upsampling keeps
        // the texture as sharp as the lighting read it per pixel
        float pixel = 2.0 * frame.resolution.w / abs(frame.proj[1][1]);
        float eye = distance(p, frame.cam_pos.xyz);
        c = bb_composite(c, h.t.x, h.id.x, h.lc0, vis.x * h.cov.x, lobe, pixel, eye);
        c = bb_composite(c, h.t.y, h.id.y, h.lc1, vis.y * h.cov.y, lobe, pixel, eye);
        c = bb_composite(c, h.t.z, h.id.z, h.lc2, vis.z * h.cov.z, lobe, pixel, eye);
    }
    imageStore(u_mask, q, bb_refl_encode(c, vis0, linear_depth(d), n));
}
