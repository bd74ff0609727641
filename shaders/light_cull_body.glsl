// light_cull.comp — tiled light culling (Andersson 2011, the same year as Samaritan): for each
// 16x16 pixel tile (NC_GPU_LIGHT_TILE), the depth range of its surfaces, a sphere bounding them,
// and the lights whose range sphere and (for spots) cone reach it (cone test after Wronski 2017).
// The lighting pass then loops only over the tile's mask, so a pixel pays for the lamps that can
// light it, not for every lamp in view. One invocation per tile, looping over its pixels: a
// workgroup per tile reducing through shared-memory atomics and barriers cost 14 ms at 1280x720 on
// lavapipe (18 at 4x), this 2.5 (3.7); min and max need no particular order, so the result is
// deterministic.
// Included by light_cull.comp (1x depth) and light_cull_ms.comp (every sample of 4x depth; it also
// stores each pixel's nearest sample as the frame's 1x depth).
#include "common.glsl"
layout(local_size_x = NC_GPU_LIGHT_CULL_GROUP, local_size_y = NC_GPU_LIGHT_CULL_GROUP) in;
const uint TILE = uint(NC_GPU_LIGHT_TILE);
#define SLICES 4
#ifdef MSAA
layout(set = 0, binding = 1) uniform sampler2DMS u_depth;
#define NSAMPLES 4
#else
layout(set = 0, binding = 1) uniform sampler2D u_depth;
#define NSAMPLES 1
#endif
layout(std430, set = 0, binding = 2) writeonly buffer Tiles { uint tile_mask[]; };
#ifdef MSAA
// the 1x depth the passes after the 4x ones use (depth of field, after-DoF, readback, debug
// views): each pixel's nearest sample (reverse Z: the largest value), so a silhouette pixel
// belongs to the foreground object; written here because this loop reads every sample anyway
layout(set = 0, binding = 3, r32f) uniform writeonly image2D u_depth_1x;
#endif
layout(push_constant) uniform Push { uint keep_all; } pc; // rn_renderer_set_light_cull(false): no culling
void main() {
    uvec2 tile = gl_GlobalInvocationID.xy;
    ivec2 size = ivec2(frame.resolution.xy);
    uint tiles_x = (uint(size.x) + (TILE - 1u)) / TILE;
    uint tiles_y = (uint(size.y) + (TILE - 1u)) / TILE;
    if (tile.x >= tiles_x || tile.y >= tiles_y) return;
    ivec2 p0i = ivec2(tile * TILE), p1i = min(p0i + int(TILE), size);
    // the tile's depth range over every pixel (and sample) that sees a surface: reverse Z, so
    // the nearest surface has the largest depth value
    float dmin = 2.0, dmax = 0.0;
    for (int y = p0i.y; y < p1i.y; y++)
        for (int x = p0i.x; x < p1i.x; x++) {
            float nearest = 0.0;
            for (int k = 0; k < NSAMPLES; k++) {
                float d = texelFetch(u_depth, ivec2(x, y), k).r;
                nearest = max(nearest, d);
                if (d > 0.0) dmin = min(dmin, d);
            }
            dmax = max(dmax, nearest);
#ifdef MSAA
            imageStore(u_depth_1x, ivec2(x, y), vec4(nearest));
#endif
        }
    uint count = frame.flags.z;
    uint mask = pc.keep_all != 0u ? (1u << count) - 1u : 0u; /* count <= NC_GPU_MAX_LIGHTS < 32 */
    if (dmax > 0.0 && pc.keep_all == 0u) {
        float zn = linear_depth(dmax), zf = linear_depth(dmin);
        // tile rectangle in NDC, widened by one pixel for jitter and filtering
        vec2 p0 = (vec2(tile * TILE) - 1.0) * frame.resolution.zw * 2.0 - 1.0;
        vec2 p1 = (vec2(tile * TILE + TILE) + 1.0) * frame.resolution.zw * 2.0 - 1.0;
        float sx = 1.0 / frame.proj[0][0], sy = 1.0 / frame.proj[1][1];
        // the tile's frustum between zn and zf, cut into SLICES slabs of equal depth ratio, each
        // bounded by a sphere: a deep tile (a street running to the horizon, a silhouette against
        // the far background) is a long thin pyramid whose one bounding sphere would take in
        // every lamp beside it
        vec3 center[SLICES];
        float radius[SLICES];
        for (int i = 0; i < SLICES; i++) {
            // the outer bounds exactly zn and zf (pow need not round to them)
            float za = i == 0 ? zn : zn * pow(zf / zn, float(i) / float(SLICES));
            float zb = i == SLICES - 1 ? zf : zn * pow(zf / zn, float(i + 1) / float(SLICES));
            // view-space corners at the slab's near and far depth (camera looks down -Z)
            vec3 c[8];
            for (int k = 0; k < 8; k++) {
                vec2 n = vec2((k & 1) != 0 ? p1.x : p0.x, (k & 2) != 0 ? p1.y : p0.y);
                float z = (k & 4) != 0 ? zb : za;
                c[k] = vec3(n.x * sx * z, n.y * sy * z, -z);
            }
            vec3 ctr = vec3(0.0);
            for (int k = 0; k < 8; k++) ctr += c[k];
            ctr *= 0.125;
            float rad = 0.0;
            for (int k = 0; k < 8; k++) rad = max(rad, distance(ctr, c[k]));
            center[i] = ctr;
            radius[i] = rad;
        }
        // a fixed trip count, the lights beyond the frame's masked off: with the loop bounded by
        // the frame UBO's light count, the process grew by 4 MB over 12 frames of a moving camera
        // (render.msaa's growth test; lavapipe inlines uniforms that bound loops and branches
        // and keeps a compiled variant per value)
        for (uint t = 0u; t < uint(NC_GPU_MAX_LIGHTS); t++) {
            Light L = frame.lights[t];
            vec3 lp = (frame.view * vec4(L.pos_radius.xyz, 1.0)).xyz;
            // the light's reach: its range, or with wet on the further reach of its reflections
            // in wet surfaces (lighting.glsl light_illuminance)
            float range = L.cone.w;
            vec3 ld = normalize((frame.view * vec4(L.dir_type.xyz, 0.0)).xyz);
            float cos_a = L.cone.x, sin_a = sqrt(max(1.0 - cos_a * cos_a, 0.0));
            bool keep = false;
            for (int i = 0; i < SLICES; i++) {
                bool near = distance(lp, center[i]) < range + radius[i];
                // spots: the cone against the sphere
                vec3 v = center[i] - lp;
                float vlen2 = dot(v, v);
                float v1 = dot(v, ld);
                float closest = cos_a * sqrt(max(vlen2 - v1 * v1, 0.0)) - v1 * sin_a;
                bool in_cone = !(closest > radius[i] || v1 > radius[i] + range || v1 < -radius[i]);
                keep = keep || (near && (LIGHT_IS_POINT(L) || in_cone));
            }
            mask |= keep && t < count ? 1u << t : 0u;
        }
    }
    // the kept lights that cast a shadow again in the upper half: the lighting pass filters
    // their shadow maps in a loop of its own (lighting_body.glsl)
    uint shadowed = 0u;
    for (uint t = 0u; t < uint(NC_GPU_MAX_LIGHTS); t++)
        shadowed |= frame.lights[t].cone.z >= 0.0 ? 1u << t : 0u;
    tile_mask[tile.y * tiles_x + tile.x] = mask | (mask & shadowed) << uint(NC_GPU_MAX_LIGHTS);
}
