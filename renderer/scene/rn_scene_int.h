/* rn_scene_int.h — private header of the scene module: the growable builder every generator
 * appends to, the deterministic hash/noise helpers, small vector maths, and the entry points of
 * the per-part generators (textures, street, bust, calibration). Nothing here is public. */
#ifndef RN_SCENE_INT_H
#define RN_SCENE_INT_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rn_scene.h"
#include "rn_fault.h" /* the generators allocate through rn_malloc & co. */

#define RN_SCENE_TEX_SIZE 512u

/* ---- builder: appends into the rn_scene arrays, growing them; the first failed allocation
 * sets `oom`, and every later append becomes a no-op so generators need not check each call.
 * The caller checks `oom` once and frees the half-built scene with rn_scene_free. */
typedef struct rn_sb {
    rn_scene *s;
    uint32_t cap_v, cap_i, cap_mesh, cap_mat, cap_light, cap_tex, cap_occ;
    bool oom;
    uint32_t cur_first_index; /* open mesh: first index, vertex offset */
    uint32_t cur_vertex_offset;
    bool mesh_open;
} rn_sb;

bool rn_sb_reserve(rn_sb *b, uint32_t add_vertices, uint32_t add_indices);
/* Starts a mesh; vertices/indices appended until rn_sb_mesh_end belong to it. Indices are
 * relative to the mesh's vertex_offset. */
void rn_sb_mesh_begin(rn_sb *b);
uint32_t rn_sb_mesh_end(rn_sb *b, const char *name, uint32_t material, bool cast_shadow);
/* Makes mesh `level`, the last one built, the next coarser level of detail of mesh `parent`
 * (whose levels so far are the meshes just before it); detail_m is each one's triangle edge
 * (rn_mesh). False when level does not follow parent's last level. */
bool rn_sb_mesh_lod(rn_sb *b, uint32_t parent, float parent_detail_m, uint32_t level,
                    float detail_m);
/* Local index (relative to the open mesh) of the appended vertex; UINT32_MAX on OOM. */
uint32_t rn_sb_vertex(rn_sb *b, const rn_vertex *v);
void rn_sb_tri(rn_sb *b, uint32_t a, uint32_t c, uint32_t d);
uint32_t rn_sb_material(rn_sb *b, const rn_material *m);
void rn_sb_light(rn_sb *b, const rn_light *l);
/* Static occluders of the distance-field volume (rn_occluder): an axis-aligned box [lo, hi], a
 * capsule around the segment a-c. */
void rn_sb_occluder_box(rn_sb *b, const float lo[3], const float hi[3]);
void rn_sb_occluder_capsule(rn_sb *b, const float a[3], const float c[3], float r);
/* Allocates a tex_size^2 RGBA texture; returns its layer index within its array (sRGB or
 * linear) or -1 on OOM; *pixels receives the buffer to fill. */
int32_t rn_sb_texture(rn_sb *b, const char *name, bool srgb, uint8_t **pixels);

/* ---- reflection billboards (rn_scene_billboards.c) ----
 * _place, before rn_scene_optimize merges the triangles: a billboard per emissive quad and round
 * glow sprite of the scene's meshes into s->billboards, each layer's source kept in the work;
 * _textures, once the texture pixels exist: the layers into s->billboard_pixels. Both false /
 * NULL on allocation failure (the scene keeps what it has; rn_scene_free frees it). */
typedef struct rn_bb_work rn_bb_work;
rn_bb_work *rn_scene_billboards_place(rn_scene *s);
bool rn_scene_billboards_textures(rn_scene *s, const rn_bb_work *w);
void rn_scene_billboards_free(rn_bb_work *w);

/* ---- geometry helpers (rn_scene_geom.c) ---- */
/* Planar quad: corner o, edges eu (along +u) and ev (along +v); uv = (|eu|,|ev|) metres times
 * uv_per_m from uv0; normal = normalize(eu x ev). sx,sy subdivisions. */
void rn_geom_quad(rn_sb *b, const float o[3], const float eu[3], const float ev[3], int sx, int sy,
                  float uv_per_m, const float uv0[2]);
/* Quad with explicit uv rectangle [u0,u1]x[v0,v1] (for atlas lookups). */
void rn_geom_quad_uv(rn_sb *b, const float o[3], const float eu[3], const float ev[3], float u0,
                     float v0, float u1, float v1);
/* Axis-aligned box [lo,hi], all six faces (skip_mask bit i skips face i: -x,+x,-y,+y,-z,+z). */
void rn_geom_box(rn_sb *b, const float lo[3], const float hi[3], float uv_per_m,
                 unsigned skip_mask);
/* Cylinder from a to b (caps optional), radius r, seg segments around. */
void rn_geom_cylinder(rn_sb *b, const float a[3], const float c[3], float r, int seg, bool caps);
/* UV sphere centre c radius r, pole along `axis` (unit); v = polar angle / pi from the pole. */
void rn_geom_sphere(rn_sb *b, const float c[3], float r, const float axis[3], int seg, int rings);
/* Icosphere (subdivided icosahedron) for the calibration spheres. */
void rn_geom_icosphere(rn_sb *b, const float c[3], float r, int subdiv);

/* ---- implicit surfaces (rn_scene_sdf.c): sparse surface nets over a bounded grid ---- */
typedef float (*rn_sdf_fn)(const float p[3], const void *user);
typedef void (*rn_uv_fn)(const float p[3], const float n[3], float uv[2], float tangent[4],
                         const void *user);
typedef struct rn_sdf_desc {
    rn_sdf_fn sdf;
    rn_uv_fn uv; /* uv + tangent (xyz, w) for a surface point with normal n */
    const void *user;
    float lo[3], hi[3]; /* grid domain */
    float cell;         /* cell size (m) */
    float u_wrap;       /* if > 0, triangles whose u spans more than half of it get seam copies */
} rn_sdf_desc;
/* Polygonises sdf < 0 into the open mesh. Returns false on OOM. */
bool rn_sdf_mesh(rn_sb *b, const rn_sdf_desc *d);

/* ---- generators ---- */
typedef struct rn_tex_ids {
    int32_t cobble_alb, cobble_nrm, asphalt_alb, asphalt_nrm, brick_alb, brick_nrm, plaster_alb,
        plaster_nrm, window_emi, neon_emi, skin_alb, skin_nrm, coat_alb, coat_nrm, iris_alb,
        metal_alb, metal_nrm;
} rn_tex_ids;
bool rn_scene_textures(rn_sb *b, rn_tex_ids *t);
/* The same in two halves, so geometry can be generated meanwhile: _begin allocates every layer
 * (filling *t) and starts a second thread on the pixels; _end generates on the calling thread
 * whatever is left, joins, and frees the work. Between the two the caller may append geometry
 * to b but must not add textures. _end returns false (b->oom set) on allocation failure; always
 * call it, also when _begin returned NULL. rn_scene_textures = _begin + _end. */
typedef struct rn_tex_work rn_tex_work;
rn_tex_work *rn_scene_textures_begin(rn_sb *b, rn_tex_ids *t);
bool rn_scene_textures_end(rn_sb *b, rn_tex_work *w);
void rn_scene_street(rn_sb *b, const rn_tex_ids *t);
void rn_scene_bust(rn_sb *b, const rn_tex_ids *t);
void rn_scene_calibration(rn_sb *b);
void rn_scene_mirror(rn_sb *b);
/* The API's calibration sphere positions (d = 1,2,4,8,16; k = 0.2 .. -0.2). */
#define RN_CALIB_SPHERES 5
#define RN_CALIB_RADIUS_M 0.002f
#define RN_CALIB_RADIANCE 1000.0f
void rn_calib_sphere_pos(int i, float out[3]);

/* ---- deterministic hashing / noise (no global state) ---- */
static inline uint32_t rn_hash_u32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}
static inline uint32_t rn_hash3i(int x, int y, int z) {
    /* one mixing round over a linear combination: cheap enough for per-texel noise */
    return rn_hash_u32((uint32_t)x * 0x8da6b343u + (uint32_t)y * 0xd8163841u +
                       (uint32_t)z * 0xcb1ab31fu + 0x9e3779b9u);
}
static inline float rn_hash01(uint32_t h) { return (float)(h >> 8) * (1.0f / 16777216.0f); }

/* Tileable value noise over a period of `per` lattice cells. */
float rn_vnoise2(float x, float y, int per, uint32_t seed);
/* fBm of rn_vnoise2, `oct` octaves, each octave doubles the period (stays tileable). */
float rn_fbm2(float x, float y, int per, int oct, uint32_t seed);
/* Tileable Worley: f1, f2 distances and the id of the nearest feature point, in cell units. */
void rn_worley2(float x, float y, int per, uint32_t seed, float jitter, float *f1, float *f2,
                uint32_t *id, float *cx, float *cy);
/* Row forms for texture generation: sample i is at (x0 + i*dx, y), i < count; each lattice
 * column is hashed once per row, not once per sample. rn_vnoise2_row_add adds amp * noise to
 * out[i]; rn_fbm2_row overwrites out[i]; rn_worley2_row writes f1/f2 (and id when not NULL). */
void rn_vnoise2_row_add(float x0, float dx, float y, int per, uint32_t seed, float amp, int count,
                        float *out);
void rn_fbm2_row(float x0, float dx, float y, int per, int oct, uint32_t seed, int count,
                 float *out);
void rn_worley2_row(float x0, float dx, float y, int per, uint32_t seed, float jitter, int count,
                    float *f1, float *f2, uint32_t *id);

/* ---- vectors ---- */
static inline void rn_v3set(float o[3], float x, float y, float z) {
    o[0] = x;
    o[1] = y;
    o[2] = z;
}
static inline float rn_dot3(const float a[3], const float c[3]) {
    return a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
}
static inline void rn_cross3(const float a[3], const float c[3], float o[3]) {
    float x = a[1] * c[2] - a[2] * c[1], y = a[2] * c[0] - a[0] * c[2],
          z = a[0] * c[1] - a[1] * c[0];
    o[0] = x;
    o[1] = y;
    o[2] = z;
}
static inline float rn_len3(const float a[3]) { return sqrtf(rn_dot3(a, a)); }
static inline void rn_norm3(float a[3]) {
    float l = rn_len3(a);
    if (l > 1e-20f) {
        a[0] /= l;
        a[1] /= l;
        a[2] /= l;
    }
}
/* fminf/fmaxf are library calls at -O2 on x86-64 (NaN rules); the SDFs call them millions of
 * times, and their inputs are never NaN */
static inline float rn_minf(float a, float c) { return a < c ? a : c; }
static inline float rn_maxf(float a, float c) { return a > c ? a : c; }
static inline float rn_clampf(float x, float lo, float hi) { return x < lo ? lo : x > hi ? hi : x; }
static inline float rn_mixf(float a, float c, float t) { return a + (c - a) * t; }
static inline float rn_smoothstepf(float e0, float e1, float x) {
    float t = rn_clampf((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}
/* Builds an orthonormal tangent for normal n from a preferred tangent direction t. */
void rn_tangent_from(const float n[3], const float t[3], const float bitan_hint[3], float out[4]);

#endif
