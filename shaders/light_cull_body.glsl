// light_cull.comp — tiled light culling (Andersson 2011, the same year as Samaritan): one
// workgroup per 16x16 pixel tile reduces the tile's depth range, bounds the tile's visible
// surfaces with a sphere, and keeps the lights whose range sphere and (for spots) cone reach it
// (cone test after Wronski 2017). The lighting pass then loops only over the tile's mask, so a
// pixel pays for the lamps that can light it, not for every lamp in view. Integer atomics on
// positive float bits keep the reduction order-independent, so the result is deterministic.
// Included by light_cull.comp (1x depth) and light_cull_ms.comp (every sample of 4x depth).
#include "common.glsl"
layout(local_size_x = 16, local_size_y = 16) in;
#ifdef MSAA
layout(set = 0, binding = 1) uniform sampler2DMS u_depth;
#define NSAMPLES 4
#else
layout(set = 0, binding = 1) uniform sampler2D u_depth;
#define NSAMPLES 1
#endif
layout(std430, set = 0, binding = 2) writeonly buffer Tiles { uint tile_mask[]; };
shared uint s_zmin, s_zmax, s_mask;

void main() {
    ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
    uint t = gl_LocalInvocationIndex;
    if (t == 0u) { s_zmin = 0x7f7fffffu; s_zmax = 0u; s_mask = 0u; }
    barrier();
    ivec2 size = ivec2(frame.resolution.xy);
    if (all(lessThan(pix, size))) {
        float lo = 3.4e38, hi = 0.0;
        for (int k = 0; k < NSAMPLES; k++) {
            float d = texelFetch(u_depth, pix, k).r;
            if (d > 0.0) {
                float z = linear_depth(d);
                lo = min(lo, z);
                hi = max(hi, z);
            }
        }
        if (hi > 0.0) {
            atomicMin(s_zmin, floatBitsToUint(lo));
            atomicMax(s_zmax, floatBitsToUint(hi));
        }
    }
    barrier();
    uint count = frame.flags.z;
    if (s_zmax > 0u && t < count) {
        float zn = uintBitsToFloat(s_zmin), zf = uintBitsToFloat(s_zmax);
        // tile rectangle in NDC, widened by one pixel for jitter and filtering
        vec2 p0 = (vec2(gl_WorkGroupID.xy * 16u) - 1.0) * frame.resolution.zw * 2.0 - 1.0;
        vec2 p1 = (vec2(gl_WorkGroupID.xy * 16u + 16u) + 1.0) * frame.resolution.zw * 2.0 - 1.0;
        float sx = 1.0 / frame.proj[0][0], sy = 1.0 / frame.proj[1][1];
        // view-space corners at the near and far depth of the tile (camera looks down -Z)
        vec3 c[8];
        for (int k = 0; k < 8; k++) {
            vec2 n = vec2((k & 1) != 0 ? p1.x : p0.x, (k & 2) != 0 ? p1.y : p0.y);
            float z = (k & 4) != 0 ? zf : zn;
            c[k] = vec3(n.x * sx * z, n.y * sy * z, -z);
        }
        vec3 center = vec3(0.0);
        for (int k = 0; k < 8; k++) center += c[k];
        center *= 0.125;
        float radius = 0.0;
        for (int k = 0; k < 8; k++) radius = max(radius, distance(center, c[k]));
        Light L = frame.lights[t];
        vec3 lp = (frame.view * vec4(L.pos_radius.xyz, 1.0)).xyz;
        float range = L.color.w;
        bool keep = distance(lp, center) < range + radius;
        if (keep && L.dir_type.w < 0.5) {
            vec3 ld = normalize((frame.view * vec4(L.dir_type.xyz, 0.0)).xyz);
            float cos_a = L.cone.x, sin_a = sqrt(max(1.0 - cos_a * cos_a, 0.0));
            vec3 v = center - lp;
            float vlen2 = dot(v, v);
            float v1 = dot(v, ld);
            float closest = cos_a * sqrt(max(vlen2 - v1 * v1, 0.0)) - v1 * sin_a;
            keep = !(closest > radius || v1 > radius + range || v1 < -radius);
        }
        if (keep) atomicOr(s_mask, 1u << t);
    }
    barrier();
    if (t == 0u) {
        uint tiles_x = (uint(size.x) + 15u) / 16u;
        tile_mask[gl_WorkGroupID.y * tiles_x + gl_WorkGroupID.x] = s_mask;
    }
}
