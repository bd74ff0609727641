// billboard_cull_body.glsl — per light tile, the billboards a reflected eye ray of the tile may
// hit (pass_billboards.c; the half-resolution billboard reflections then test only those). One
// invocation per 16x16 tile, looping over the pixels the reflections trace from (every second
// one, sample 0 at 4x): the box bounding their surface points glossy enough to reflect
// billboards and the box bounding their reflected directions (specular normals, bumps and all)
// give a cone of rays from a sphere of origins; a billboard is kept when its bounding sphere
// meets that cone and, for a one-sided one, the origins are not all behind it. Conservative: a
// ray that hits a billboard exactly always finds it in its tile's list. The first invocation
// also copies the buffer's head and billboard records from the CPU's buffer, so the reflections
// read one buffer.
// Included by billboard_cull.comp (1x G-buffer) and billboard_cull_ms.comp (4x).
#include "common.glsl"
#define BB_CULL 1
#define BB_BUFFER_BINDING 3
#include "billboards.glsl"
layout(local_size_x = NC_GPU_LIGHT_CULL_GROUP, local_size_y = NC_GPU_LIGHT_CULL_GROUP) in;
#ifdef MSAA
layout(set = 0, binding = 1) uniform sampler2DMS u_depth;
layout(set = 0, binding = 2) uniform sampler2DMS u_normal;
layout(set = 0, binding = 5) uniform sampler2DMS u_spec;
#else
layout(set = 0, binding = 1) uniform sampler2D u_depth;
layout(set = 0, binding = 2) uniform sampler2D u_normal;
layout(set = 0, binding = 5) uniform sampler2D u_spec;
#endif
// the CPU's billboard buffer (pass_billboards.c upload_billboards): the same head and records
layout(std430, set = 0, binding = 4) readonly buffer Source {
    uvec4 head;
    vec4 sdf_lo;
    vec4 sdf_scale;
    Billboard bb[];
} src;

const uint TILE = uint(NC_GPU_LIGHT_TILE);
#if NC_GPU_BB_DIR_BINS != 8 || NC_GPU_BB_WORDS > 32
#error "the bins are written out for 8 of them, the words masked by one uint"
#endif

void main() {
    uvec2 tile = gl_GlobalInvocationID.xy;
    ivec2 size = ivec2(frame.resolution.xy);
    uint tiles_x = (uint(size.x) + (TILE - 1u)) / TILE;
    uint tiles_y = (uint(size.y) + (TILE - 1u)) / TILE;
    uint count = min(src.head.x, uint(NC_GPU_MAX_BILLBOARDS));
    if (tile == uvec2(0u)) {
        bb_head = uvec4(count, tiles_x, tiles_y, src.head.w);
        sdf_lo = src.sdf_lo;
        sdf_scale = src.sdf_scale;
        for (uint i = 0u; i < count; i++) bb[i] = src.bb[i];
    }
    if (tile.x >= tiles_x || tile.y >= tiles_y) return;
    ivec2 p0i = ivec2(tile * TILE), p1i = min(p0i + int(TILE), size);
    vec3 plo = vec3(1e30), phi = vec3(-1e30), rlo = vec3(1.0), rhi = vec3(-1.0);
    vec3 eye = frame.cam_pos.xyz;
    // The rays the half-resolution billboard reflections trace (refl_shadow_body.glsl): from
    // the centre of every second pixel's sample 0 (x, y even), along the reflection about its
    // specular normal. Bounding those points and directions exactly takes a sixteenth of the
    // tile's samples at 4x and no pixel corners (all samples and corners: 55 ms of the 1280x720
    // street on llvmpipe).
    int stride = int(max(src.head.w & 0xffu, 1u)); // 1: the full-resolution reference
    bool keep_all = (src.head.w & 0x100u) != 0u;   // the cull's reference: no culling
    for (int y = p0i.y; y < p1i.y; y += stride)
        for (int x = p0i.x; x < p1i.x; x += stride) {
            float d = texelFetch(u_depth, ivec2(x, y), 0).r;
            vec4 gn = texelFetch(u_normal, ivec2(x, y), 0);
            float pw = texelFetch(u_spec, ivec2(x, y), 0).a;
            // only the samples that reflect billboards (reflections.glsl bb_weight)
            if (d <= 0.0 || spec_power_decode(pw) < NC_GPU_BB_MIN_POWER) continue;
            vec3 p = world_from_depth((vec2(x, y) + 0.5) * frame.resolution.zw, d);
            // nor those the planar reflection takes (refl_shadow_body.glsl skips them)
            if (planar_takes(p, oct_decode(gn.zw))) continue;
            plo = min(plo, p);
            phi = max(phi, p);
            vec3 r = reflect(normalize(p - eye), oct_decode(gn.zw));
            rlo = min(rlo, r);
            rhi = max(rhi, r);
        }
    uint base = (tile.y * tiles_x + tile.x) * uint(NC_GPU_BB_TILE_UINTS);
    bool any_sample = plo.x <= phi.x;
    // the directions are the traced ones exactly: widen the box by a little for rounding
    float widen = 0.01;
    rlo -= widen;
    rhi += widen;
    vec3 split = 0.5 * (rlo + rhi);
    bb_tiles[base] = floatBitsToUint(split.x);
    bb_tiles[base + 1u] = floatBitsToUint(split.y);
    bb_tiles[base + 2u] = floatBitsToUint(split.z);
    bb_tiles[base + 3u] = 0u;
    vec3 o = 0.5 * (plo + phi);
    float ro = 0.5 * length(phi - plo);
    // One list per eighth of the direction box (bump-mapped wet ground spreads its reflected
    // rays widely; a pixel's ray picks the list of its own eighth): the cone of each sub-box is
    // its centre's direction and its widest corner from it; a box around the origin holds every
    // direction.
    vec3 axes[NC_GPU_BB_DIR_BINS];
    vec2 cones[NC_GPU_BB_DIR_BINS]; // cos, sin of the half-angle (cos -1: every direction)
    for (int bin = 0; bin < NC_GPU_BB_DIR_BINS; bin++) {
        vec3 sel = vec3(bvec3((bin & 1) != 0, (bin & 2) != 0, (bin & 4) != 0));
        vec3 lo = mix(rlo, split, sel), hi = mix(split, rhi, sel);
        bool all_dirs = all(lessThanEqual(lo, vec3(0.0))) && all(greaterThanEqual(hi, vec3(0.0)));
        vec3 axis = all_dirs ? vec3(0.0, 1.0, 0.0) : normalize(0.5 * (lo + hi));
        float cc = 1.0;
        for (int c = 0; c < 8; c++) {
            vec3 k = vec3((c & 1) != 0 ? hi.x : lo.x, (c & 2) != 0 ? hi.y : lo.y,
                          (c & 4) != 0 ? hi.z : lo.z);
            cc = min(cc, dot(normalize(k), axis));
        }
        // past a right angle the corners no longer bound the cone (the directions within an
        // angle of the axis are no longer a convex set): take every direction
        cc = all_dirs || cc < 0.0 ? -1.0 : clamp(cc, -1.0, 1.0);
        axes[bin] = axis;
        cones[bin] = vec2(cc, sqrt(max(1.0 - cc * cc, 0.0)));
    }
    // Per billboard its sphere's terms once, then its test against every bin's cone; the masks
    // of 32 billboards at a time in registers, written once a word (a per-bin loop over every
    // billboard, into a local array of words indexed by the billboard, recomputed the terms
    // eight times and kept the words in memory on llvmpipe: 30 ms of the 1280x720 street).
    uint nw = any_sample ? (count + 31u) / 32u : 0u;
    uvec4 any_lo = uvec4(0u), any_hi = uvec4(0u); // bins 0-3, 4-7: which words have a bit
    for (uint w = 0u; w < nw; w++) {
        uvec4 m_lo = uvec4(0u), m_hi = uvec4(0u);
        uint n = min(count - w * 32u, 32u);
        for (uint k = 0u; k < n; k++) {
            Billboard b = src.bb[w * 32u + k];
            // bb_intersect's blurred edges reach half a half-axis beyond the billboard
            float rq = 1.5 * length(vec2(b.axis_u.w, b.axis_v.w)) + ro;
            vec3 dc = b.center.xyz - o;
            float L = length(dc);
            // a one-sided billboard shows only to origins in front of it
            bool two = (uint(b.normal.w) & NC_GPU_BB_TWO_SIDED) != 0u;
            bool front = two || dot(o - b.center.xyz, b.normal.xyz) >= -ro;
            // the sphere subtends s: kept where angle(dc, axis) <= cone + s, as cosines
            float ss = min(rq / max(L, 1e-6), 1.0), cs = sqrt(1.0 - ss * ss);
            bool near = front && L <= rq;
            uint bit = front || keep_all ? 1u << k : 0u;
            near = near || keep_all;
#define BB_BIN_KEEP(bin)                                                                           \
    ((near || cones[bin].x < -cs ||                                                                \
      dot(dc, axes[bin]) >= (cones[bin].x * cs - cones[bin].y * ss) * L)                           \
         ? bit                                                                                     \
         : 0u)
            m_lo |= uvec4(BB_BIN_KEEP(0), BB_BIN_KEEP(1), BB_BIN_KEEP(2), BB_BIN_KEEP(3));
            m_hi |= uvec4(BB_BIN_KEEP(4), BB_BIN_KEEP(5), BB_BIN_KEEP(6), BB_BIN_KEEP(7));
#undef BB_BIN_KEEP
        }
        uint wb = 1u << w, bb0 = base + 5u + w, st = uint(NC_GPU_BB_BIN_UINTS);
        bb_tiles[bb0] = m_lo.x;
        bb_tiles[bb0 + st] = m_lo.y;
        bb_tiles[bb0 + 2u * st] = m_lo.z;
        bb_tiles[bb0 + 3u * st] = m_lo.w;
        bb_tiles[bb0 + 4u * st] = m_hi.x;
        bb_tiles[bb0 + 5u * st] = m_hi.y;
        bb_tiles[bb0 + 6u * st] = m_hi.z;
        bb_tiles[bb0 + 7u * st] = m_hi.w;
        any_lo |= mix(uvec4(0u), uvec4(wb), notEqual(m_lo, uvec4(0u)));
        any_hi |= mix(uvec4(0u), uvec4(wb), notEqual(m_hi, uvec4(0u)));
    }
    // each bin's mask of words (the reader, bb_trace, reads only the words it names)
    uint b0 = base + 4u, st = uint(NC_GPU_BB_BIN_UINTS);
    bb_tiles[b0] = any_lo.x;
    bb_tiles[b0 + st] = any_lo.y;
    bb_tiles[b0 + 2u * st] = any_lo.z;
    bb_tiles[b0 + 3u * st] = any_lo.w;
    bb_tiles[b0 + 4u * st] = any_hi.x;
    bb_tiles[b0 + 5u * st] = any_hi.y;
    bb_tiles[b0 + 6u * st] = any_hi.z;
    bb_tiles[b0 + 7u * st] = any_hi.w;
}
