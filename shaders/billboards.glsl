// billboards.glsl — what every shader of the billboard reflections shares (pass_billboards.c):
// the billboard buffer's layout (gpu_shared.h), the reflected ray against one billboard, the ~3
// nearest hits of a ray among its light tile's billboards, the distance-field volume and its
// sphere-traced soft visibility toward those hits, and the reflection-shadow mask's encoding and
// bilateral upsampling. Included by billboard_cull.comp (BB_CULL: it writes the buffer),
// refl_shadow.comp, billboard_view.frag and, through reflections.glsl, every lighting shader.
// The including shader defines BB_BUFFER_BINDING and, to trace, BB_SDF_BINDING.
#ifndef NC_BILLBOARDS_GLSL
#define NC_BILLBOARDS_GLSL
// the including shader enables GL_KHR_shader_subgroup_basic and _arithmetic (bb_trace)

#ifdef BB_CULL
#define BB_BUFFER_ACCESS writeonly
#else
#define BB_BUFFER_ACCESS readonly
#endif
// head: x billboards, y light tiles across, z tiles down, w bits 0-7 the reflections' pixel step
// (2: half resolution; 1: rn_renderer_set_billboards_full_res's reference), bit 8 "no culling"
// (rn_renderer_set_light_cull off); then the volume's placement
layout(std430, set = 0, binding = BB_BUFFER_BINDING) BB_BUFFER_ACCESS buffer BillboardBuf {
    uvec4 bb_head;
    vec4 sdf_lo;    // xyz the volume's low corner (m), w its largest voxel side (m)
    vec4 sdf_scale; // xyz 1 / the volume's extent (per m), w unused
    Billboard bb[NC_GPU_MAX_BILLBOARDS];
    uint bb_tiles[]; // NC_GPU_BB_TILE_UINTS per light tile
};

#ifndef BB_CULL
// How much a surface of this power reflects billboards (the cull keeps none for a tile where
// every sample is 0 here).
float bb_weight(float power) {
    return power < NC_GPU_BB_MIN_POWER ? 0.0
                                       : smoothstep(NC_GPU_BB_MIN_POWER, 2.0 * NC_GPU_BB_MIN_POWER, power);
}

// The specular lobe's width (radians, about) for a normalised Blinn-Phong power: what the
// reflection of a billboard is blurred by, per metre of the reflected ray.
float bb_lobe(float power) { return 1.0 / sqrt(power + 2.0); }

// Distance along the ray (o, r) to billboard i, or 1e30 when it misses (or is seen from behind,
// for a one-sided one); lc: the hit's coordinates on it, -1..1 along each half-axis (clamped),
// cov: how much of the lobe's footprint there (lobe * t wide, at most the billboard's half-size)
// falls inside it — a glossy reflection's edges are as blurred as its texture, not cut sharp by
// the exact ray, which on a bumpy surface would scatter the quad into single bright pixels.
float bb_intersect(uint i, vec3 o, vec3 r, float lobe, out vec2 lc, out float cov) {
    Billboard b = bb[i];
    float dn = dot(r, b.normal.xyz);
    bool two = (uint(b.normal.w) & NC_GPU_BB_TWO_SIDED) != 0u;
    float t = dot(b.center.xyz - o, b.normal.xyz) / (abs(dn) > 1e-6 ? dn : 1e-6);
    vec3 q = o + r * t - b.center.xyz;
    lc = vec2(dot(q, b.axis_u.xyz), dot(q, b.axis_v.xyz));
    vec2 h = vec2(b.axis_u.w, b.axis_v.w);
    vec2 soft = max(min(vec2(t * lobe), h), 1e-4);
    vec2 c = clamp(0.5 - (abs(lc) - 1.0) * h / soft, 0.0, 1.0);
    cov = c.x * c.y;
    lc = clamp(lc, -1.0, 1.0);
    bool hit = t > 1e-3 && cov > 0.0 && (dn < 0.0 || two);
    return hit ? t : 1e30;
}

// The nearest NC_GPU_BB_HITS billboards the ray hits, among those its tile's culling kept:
// t sorted ascending (1e30 where there is none), id -1 there, lc and cov as bb_intersect's.
struct BBHits {
    vec3 t;
    ivec3 id;
    vec3 cov;
    vec2 lc0, lc1, lc2; // no arrays, no dynamic indexing: see bb_trace
};

BBHits bb_trace(ivec2 pix, vec3 o, vec3 r, float lobe) {
    vec3 bt = vec3(1e30);
    ivec3 bi = ivec3(-1);
    const uint TILE = uint(NC_GPU_LIGHT_TILE);
    uint tile = (uint(pix.y) / TILE) * bb_head.y + uint(pix.x) / TILE;
    uint base = tile * uint(NC_GPU_BB_TILE_UINTS);
    vec3 split = uintBitsToFloat(uvec3(bb_tiles[base], bb_tiles[base + 1u], bb_tiles[base + 2u]));
    uint bin = uint(r.x > split.x) | uint(r.y > split.y) << 1 | uint(r.z > split.z) << 2;
    base += 4u + bin * uint(NC_GPU_BB_BIN_UINTS);
    // The loop runs over the union of the lists of the subgroup's lanes (each lane's own tile
    // and direction bin), the same for every lane: a superset of each lane's list (so the same
    // nearest hits), and control flow that never diverges. With each lane looping over its own
    // list, frames came out wrong where neighbouring lanes' lists differed (pass 2, whose lanes
    // are samples of any edge pixels, even differed from run to run) on llvmpipe. The loop tests
    // for its end at the bottom (llvmpipe runs a loop body again while any lane is still in it:
    // lighting_body.glsl's light loop) and keeps distances and ids only, by selects; the three
    // winners' coordinates are found again after it.
    uint words = subgroupOr(bb_tiles[base]);
    uint bits = 0u;
    int w = -1;
    for (;;) {
        if (bits == 0u) {
            w = findLSB(words);
            words &= words - 1u;
            bits = subgroupOr(w >= 0 ? bb_tiles[base + 1u + uint(max(w, 0))] : 0u);
        }
        int b = findLSB(bits);
        bits &= bits - 1u;
        int i = max(w, 0) * 32 + max(b, 0);
        vec2 lc;
        float cv;
        float t = bb_intersect(uint(i), o, r, lobe, lc, cv);
        t = b >= 0 ? t : 1e30;
        bool l0 = t < bt.x, l1 = t < bt.y, l2 = t < bt.z;
        bt.z = l1 ? bt.y : (l2 ? t : bt.z);
        bi.z = l1 ? bi.y : (l2 ? i : bi.z);
        bt.y = l0 ? bt.x : (l1 ? t : bt.y);
        bi.y = l0 ? bi.x : (l1 ? i : bi.y);
        bt.x = l0 ? t : bt.x;
        bi.x = l0 ? i : bi.x;
        if (bits == 0u && words == 0u) break;
    }
    // Written out for each hit: pass 2 (a compute shader of lanes from any pixels of the edge
    // list) gave results that depended on the lanes' grouping with these as loops over arrays
    BBHits h;
    h.t = bt;
    h.id = bi;
    float c0, c1, c2;
    bb_intersect(uint(max(bi.x, 0)), o, r, lobe, h.lc0, c0);
    bb_intersect(uint(max(bi.y, 0)), o, r, lobe, h.lc1, c1);
    bb_intersect(uint(max(bi.z, 0)), o, r, lobe, h.lc2, c2);
    h.cov = vec3(bi.x >= 0 ? c0 : 0.0, bi.y >= 0 ? c1 : 0.0, bi.z >= 0 ? c2 : 0.0);
    return h;
}
#endif

#ifdef BB_SDF_BINDING
layout(set = 0, binding = BB_SDF_BINDING) uniform sampler3D u_sdf;

// The static scene's signed distance at p (m): the volume's trilinear sample, plus the distance
// to the volume where p is outside it (nothing static is there).
float sdf_at(vec3 p) {
    vec3 uvw = (p - sdf_lo.xyz) * sdf_scale.xyz;
    vec3 outside = max(max(-uvw, uvw - 1.0), 0.0) / sdf_scale.xyz;
    return textureLod(u_sdf, uvw, 0.0).r + length(outside);
}

// Soft visibility of the hits h from o along r, by one sphere trace out to the farthest hit:
// each step jumps by the distance to the static scene; a hit's visibility is the smallest ratio
// k d / s over the steps before it, with s the distance to the nearer of the path's two ends (so
// neither the surface the ray leaves nor the one the billboard sits on shadows it), 0 where the
// path enters the scene. The last stretch before each hit (a voxel, more at grazing angles:
// windows sit in the wall's recess) is not traced.
// where the trace toward hit (t, id) stops (-1: no hit)
float bb_trace_end(float t, int id, vec3 r) {
    float c = abs(dot(r, bb[max(id, 0)].normal.xyz));
    float e = t - (0.25 + sdf_lo.w) / max(c, 0.25);
    return id >= 0 && e == e ? e : -1.0;
}

vec3 bb_visibility(BBHits h, vec3 o, vec3 r) {
    const float K = 6.0;
    float voxel = sdf_lo.w;
    vec3 vis = vec3(1.0);
    vec3 t_end = vec3(bb_trace_end(h.t.x, h.id.x, r), bb_trace_end(h.t.y, h.id.y, r),
                      bb_trace_end(h.t.z, h.id.z, r));
    float t_far = max(t_end.x, max(t_end.y, t_end.z));
    float t = 0.5 * voxel;
    for (int step = 0; step < 48; step++) {
        float d = sdf_at(o + r * t);
        vec3 s = max(min(vec3(t), t_end - t), vec3(0.05));
        vec3 v = d <= 0.02 ? vec3(0.0) : K * d / s;
        vis = mix(vis, min(vis, v), vec3(lessThan(vec3(t), t_end)));
        // a floor under the jump that grows with the distance: a ray grazing a wall still
        // reaches a far hit within the steps
        t += max(d, 0.25 * voxel + 0.02 * t);
        if (t >= t_far || max(vis.x, max(vis.y, vis.z)) <= 0.0) break;
    }
    return clamp(vis, 0.0, 1.0);
}
#endif

#ifdef BB_TEX_BINDING
layout(set = 0, binding = BB_TEX_BINDING) uniform sampler2DArray u_bb_tex;

// One hit (t, id, coordinates lc, visibility times coverage v) behind what c holds (rgb colour,
// a transmittance). Glossy: the blur level is the footprint of the specular lobe at the hit's
// distance, at least the pixel's own footprint there, over the billboard's texel; the two levels
// around it are array layers read at their only level (RN_BILLBOARD_TEX_LEVELS: llvmpipe's
// compute shaders take one texture lod for a group of lanes). Selects, not products with 0,
// where there is no hit: past the frame's billboards the buffer holds whatever the memory held
// before (a NaN times 0 is a NaN).
vec4 bb_composite(vec4 c, float t, int id, vec2 lc, float v, float lobe, float pixel, float eye) {
    Billboard b = bb[max(id, 0)];
    float texel = 2.0 * min(b.axis_u.w, b.axis_v.w) / float(NC_GPU_BB_TEX_SIZE);
    float foot = max(t * lobe, (eye + t) * pixel);
    float lod = min(log2(max(foot / max(texel, 1e-4), 1.0)), float(NC_GPU_BB_TEX_LEVELS - 1));
    float l0 = floor(lod);
    float base = b.center.w * float(NC_GPU_BB_TEX_LEVELS);
    vec2 uv = vec2(0.5 + 0.5 * lc.x, 0.5 - 0.5 * lc.y);
    vec4 tx = mix(textureLod(u_bb_tex, vec3(uv, base + l0), 0.0),
                  textureLod(u_bb_tex, vec3(uv, base + min(l0 + 1.0, float(NC_GPU_BB_TEX_LEVELS - 1))), 0.0),
                  lod - l0);
    vec3 add = id >= 0 ? c.a * v * b.radiance.rgb * tx.rgb : vec3(0.0);
    float keep = id >= 0 ? 1.0 - v * b.radiance.a * tx.a : 1.0;
    return vec4(c.rgb + add, c.a * keep);
}
#endif

// The half-resolution billboard reflections (refl_shadow.comp, RGBA32UI), per texel: x, w the
// composited hits' premultiplied colour and the transmittance left for the fill (halves: rg,
// then b and the transmittance), y the texel's view depth and the nearest hit's visibility
// (halves; -1 where the ray hits no billboard), z its specular normal (octahedral,
// packSnorm2x16): what the bilateral upsampling weighs by. A half keeps the depth to 1/2048 of
// itself, far finer than the upsampling's depth weight.
uvec4 bb_refl_encode(vec4 c, float vis0, float z, vec3 n) {
    return uvec4(packHalf2x16(c.rg), packHalf2x16(vec2(z, vis0)), packSnorm2x16(oct_encode(n)),
                 packHalf2x16(c.ba));
}

// The billboard reflections at full-resolution pixel pix (half-resolution texel pix / 2 is its
// own): the four nearest texels, bilinear weights times depth and normal similarity, so a texel
// of another surface (the foreground across a silhouette) lends this one neither its
// reflection nor its shadow. Where none is similar enough (a surface thinner than a texel, which
// none of them saw), no billboard: the fill alone, rather than another surface's reflection.
// Returns the colour and the transmittance; vis0: the nearest hit's visibility, weighed alike
// (below 0: no hit; the debug view).
vec4 bb_refl_upsample(usampler2D m, ivec2 pix, float z, vec3 n, out float vis0) {
    ivec2 size = textureSize(m, 0);
    // the full-resolution reference (a texel a pixel): its own texel
    if (size.x >= int(frame.resolution.x)) {
        uvec4 e = texelFetch(m, min(pix, size - 1), 0);
        vis0 = unpackHalf2x16(e.y).y;
        return vec4(unpackHalf2x16(e.x), unpackHalf2x16(e.w));
    }
    vec2 hp = vec2(pix) * 0.5;
    ivec2 b = ivec2(floor(hp));
    vec2 f = hp - vec2(b);
    vec4 sum = vec4(0.0);
    float vsum = 0.0, wsum = 0.0;
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++) {
            ivec2 q = clamp(b + ivec2(i, j), ivec2(0), size - 1);
            uvec4 e = texelFetch(m, q, 0);
            vec4 v = vec4(unpackHalf2x16(e.x), unpackHalf2x16(e.w));
            vec2 zv = unpackHalf2x16(e.y);
            vec3 nq = oct_decode(unpackSnorm2x16(e.z));
            float dz = abs(zv.x - z) / max(z, 1e-3);
            float w = (i == 1 ? f.x : 1.0 - f.x) * (j == 1 ? f.y : 1.0 - f.y) + 1e-3;
            w *= exp(-dz * 50.0) * pow(max(dot(n, nq), 0.0), 8.0);
            sum += w * v;
            vsum += w * zv.y;
            wsum += w;
        }
    vis0 = wsum > 1e-4 ? vsum / wsum : -1.0;
    return wsum > 1e-4 ? sum / wsum : vec4(0.0, 0.0, 0.0, 1.0);
}

#endif
