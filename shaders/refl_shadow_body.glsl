// refl_shadow_body.glsl — the static reflection shadows at half resolution (pass_billboards.c):
// for the surface under each half-resolution texel (full-resolution pixel 2x, 2y; sample 0 at
// 4x), its reflected eye ray's nearest billboard hits as the lighting finds them, and their soft
// visibility through the distance field (billboards.glsl bb_visibility), stored with the texel's
// depth and normal for the lighting's bilateral upsampling (mask_upsample).
// Included by refl_shadow.comp (1x G-buffer) and refl_shadow_ms.comp (4x).
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
#define BB_BUFFER_BINDING 3
#define BB_SDF_BINDING 4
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
    ivec2 pix = min(q * 2, ivec2(frame.resolution.xy) - 1);
    float d = texelFetch(u_depth, pix, 0).r;
    vec3 n = oct_decode(texelFetch(u_normal, pix, 0).zw);
    vec3 vis = vec3(1.0);
    int hits = 0;
    float power = spec_power_decode(texelFetch(u_spec, pix, 0).a);
    if (d > 0.0 && bb_weight(power) > 0.0) {
        vec2 uv = (vec2(pix) + 0.5) * frame.resolution.zw;
        vec3 p = world_from_depth(uv, d);
        vec3 r = reflect(normalize(p - frame.cam_pos.xyz), n);
        BBHits h = bb_trace(pix, p, r, bb_lobe(power));
        hits = int(h.id.x >= 0) + int(h.id.y >= 0) + int(h.id.z >= 0);
        // leave the surface by a bit of a voxel first: the volume rounds its edges
        if (hits > 0) vis = bb_visibility(h, p + n * (0.5 * sdf_lo.w), r);
    }
    imageStore(u_mask, q, mask_encode(vis, hits, linear_depth(d), n));
}
