/* rn_scene.c — the scene module's entry points (build/free), the growable builder the
 * generators append to, and the deterministic noise they share. The renderer calls
 * rn_scene_build once at startup and uploads the result; nothing here touches Vulkan. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rn_scene_int.h"

static bool grow(void **p, uint32_t *cap, uint32_t need, size_t elem) {
    if (need <= *cap) return true;
    uint32_t nc = *cap ? *cap : 64;
    while (nc < need) nc = nc > 0x7fffffffu ? need : nc * 2;
    void *q = rn_realloc(*p, (size_t)nc * elem);
    if (!q) return false;
    *p = q;
    *cap = nc;
    return true;
}

bool rn_sb_reserve(rn_sb *b, uint32_t add_vertices, uint32_t add_indices) {
    if (b->oom) return false;
    rn_scene *s = b->s;
    if (!grow((void **)&s->vertices, &b->cap_v, s->vertex_count + add_vertices,
              sizeof(rn_vertex)) ||
        !grow((void **)&s->indices, &b->cap_i, s->index_count + add_indices, sizeof(uint32_t))) {
        b->oom = true;
        return false;
    }
    return true;
}

void rn_sb_mesh_begin(rn_sb *b) {
    b->cur_first_index = b->s->index_count;
    b->cur_vertex_offset = b->s->vertex_count;
    b->mesh_open = true;
}

uint32_t rn_sb_mesh_end(rn_sb *b, const char *name, uint32_t material, bool cast_shadow) {
    rn_scene *s = b->s;
    b->mesh_open = false;
    if (b->oom) return UINT32_MAX;
    if (s->index_count == b->cur_first_index) return UINT32_MAX; /* empty: no mesh */
    if (!grow((void **)&s->meshes, &b->cap_mesh, s->mesh_count + 1, sizeof(rn_mesh))) {
        b->oom = true;
        return UINT32_MAX;
    }
    rn_mesh *m = &s->meshes[s->mesh_count];
    memset(m, 0, sizeof *m);
    snprintf(m->name, sizeof m->name, "%s", name);
    m->first_index = b->cur_first_index;
    m->index_count = s->index_count - b->cur_first_index;
    m->vertex_offset = (int32_t)b->cur_vertex_offset;
    m->material = material;
    m->cast_shadow = cast_shadow;
    for (int k = 0; k < 3; k++) {
        m->bounds_min[k] = INFINITY;
        m->bounds_max[k] = -INFINITY;
    }
    for (uint32_t i = b->cur_vertex_offset; i < s->vertex_count; i++)
        for (int k = 0; k < 3; k++) {
            float v = s->vertices[i].pos[k];
            if (v < m->bounds_min[k]) m->bounds_min[k] = v;
            if (v > m->bounds_max[k]) m->bounds_max[k] = v;
        }
    return s->mesh_count++;
}

bool rn_sb_mesh_lod(rn_sb *b, uint32_t parent, float parent_detail_m, uint32_t level,
                    float detail_m) {
    rn_scene *s = b->s;
    if (parent >= s->mesh_count || level >= s->mesh_count) return false;
    rn_mesh *p = &s->meshes[parent], *l = &s->meshes[level];
    if (p->lod_child || level != parent + 1u + p->lod_count || p->lod_count == UINT8_MAX)
        return false;
    if (!p->lod_count) p->lod_first = level;
    p->lod_count++;
    p->detail_m = parent_detail_m;
    l->detail_m = detail_m;
    l->lod_child = true;
    l->cast_shadow = false;
    for (int k = 0; k < 3; k++) {
        p->bounds_min[k] = fminf(p->bounds_min[k], l->bounds_min[k]);
        p->bounds_max[k] = fmaxf(p->bounds_max[k], l->bounds_max[k]);
    }
    return true;
}

uint32_t rn_lod_select(const rn_scene *s, uint32_t i, float px_per_m_at_1m, float dist_m) {
    const rn_mesh *m = &s->meshes[i];
    if (!m->lod_count || !(dist_m > 0.0f)) return i;
    float px_per_m = px_per_m_at_1m / dist_m;
    uint32_t best = i;
    for (uint32_t l = 0; l < m->lod_count; l++) {
        const rn_mesh *c = &s->meshes[m->lod_first + l];
        if (!(c->detail_m * px_per_m <= RN_LOD_MAX_PX)) break;
        best = m->lod_first + l;
    }
    return best;
}

uint32_t rn_sb_vertex(rn_sb *b, const rn_vertex *v) {
    if (!rn_sb_reserve(b, 1, 0)) return UINT32_MAX;
    rn_scene *s = b->s;
    s->vertices[s->vertex_count] = *v;
    return s->vertex_count++ - b->cur_vertex_offset;
}

void rn_sb_tri(rn_sb *b, uint32_t a, uint32_t c, uint32_t d) {
    if (!rn_sb_reserve(b, 0, 3)) return;
    rn_scene *s = b->s;
    s->indices[s->index_count++] = a;
    s->indices[s->index_count++] = c;
    s->indices[s->index_count++] = d;
}

uint32_t rn_sb_material(rn_sb *b, const rn_material *m) {
    rn_scene *s = b->s;
    if (b->oom) return 0;
    if (!grow((void **)&s->materials, &b->cap_mat, s->material_count + 1, sizeof(rn_material))) {
        b->oom = true;
        return 0;
    }
    s->materials[s->material_count] = *m;
    return s->material_count++;
}

void rn_sb_light(rn_sb *b, const rn_light *l) {
    rn_scene *s = b->s;
    if (b->oom) return;
    if (!grow((void **)&s->lights, &b->cap_light, s->light_count + 1, sizeof(rn_light))) {
        b->oom = true;
        return;
    }
    s->lights[s->light_count++] = *l;
}

static void push_occluder(rn_sb *b, const rn_occluder *o) {
    rn_scene *s = b->s;
    if (b->oom) return;
    if (!grow((void **)&s->occluders, &b->cap_occ, s->occluder_count + 1, sizeof(rn_occluder))) {
        b->oom = true;
        return;
    }
    s->occluders[s->occluder_count++] = *o;
}

void rn_sb_occluder_box(rn_sb *b, const float lo[3], const float hi[3]) {
    rn_occluder o = {.kind = RN_OCCLUDER_BOX};
    for (int k = 0; k < 3; k++) {
        o.a[k] = fminf(lo[k], hi[k]);
        o.b[k] = fmaxf(lo[k], hi[k]);
    }
    push_occluder(b, &o);
}

void rn_sb_occluder_capsule(rn_sb *b, const float a[3], const float c[3], float r) {
    rn_occluder o = {.kind = RN_OCCLUDER_CAPSULE, .radius = r};
    memcpy(o.a, a, sizeof o.a);
    memcpy(o.b, c, sizeof o.b);
    push_occluder(b, &o);
}

int32_t rn_sb_texture(rn_sb *b, const char *name, bool srgb, uint8_t **pixels) {
    rn_scene *s = b->s;
    *pixels = NULL;
    if (b->oom) return -1;
    if (!grow((void **)&s->textures, &b->cap_tex, s->texture_count + 1, sizeof(rn_texture))) {
        b->oom = true;
        return -1;
    }
    uint8_t *px = rn_calloc((size_t)s->tex_size * s->tex_size, 4);
    if (!px) {
        b->oom = true;
        return -1;
    }
    rn_texture *t = &s->textures[s->texture_count];
    memset(t, 0, sizeof *t);
    snprintf(t->name, sizeof t->name, "%s", name);
    t->srgb = srgb;
    t->rgba = px;
    int32_t layer = 0;
    for (uint32_t i = 0; i < s->texture_count; i++)
        if (s->textures[i].srgb == srgb) layer++;
    s->texture_count++;
    *pixels = px;
    return layer;
}

/* ---- noise ----
 * Lattice values come from rn_hash3i of the wrapped lattice coordinate, so every noise is
 * tileable over `per` cells and needs no tables or global state. The row variants walk a
 * texture row left to right and hash each lattice column once instead of once per texel:
 * textures are made of rows, and per-texel hashing was most of the scene's build time. */

static inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
static inline int wrapi(int i, int per) {
    if ((unsigned)i < (unsigned)per) return i; /* the common case: no division */
    int m = i % per;
    return m < 0 ? m + per : m;
}
static inline float lattice(int x, int y, uint32_t seed) {
    return rn_hash01(rn_hash3i(x, y, (int)seed));
}

float rn_vnoise2(float x, float y, int per, uint32_t seed) {
    float fx = floorf(x), fy = floorf(y);
    int ix = (int)fx, iy = (int)fy;
    float tx = fade(x - fx), ty = fade(y - fy);
    int x0 = wrapi(ix, per), y0 = wrapi(iy, per);
    int x1 = x0 + 1 == per ? 0 : x0 + 1, y1 = y0 + 1 == per ? 0 : y0 + 1;
    float c0 = rn_mixf(lattice(x0, y0, seed), lattice(x0, y1, seed), ty);
    float c1 = rn_mixf(lattice(x1, y0, seed), lattice(x1, y1, seed), ty);
    return rn_mixf(c0, c1, tx);
}

float rn_fbm2(float x, float y, int per, int oct, uint32_t seed) {
    float sum = 0.0f, amp = 0.5f, norm = 0.0f;
    for (int o = 0; o < oct; o++) {
        sum += amp * rn_vnoise2(x, y, per, seed + (uint32_t)o * 101u);
        norm += amp;
        amp *= 0.5f;
        x *= 2.0f;
        y *= 2.0f;
        per *= 2;
    }
    return sum / norm;
}

void rn_vnoise2_row_add(float x0, float dx, float y, int per, uint32_t seed, float amp, int count,
                        float *out) {
    float fy = floorf(y);
    float ty = fade(y - fy);
    int y0 = wrapi((int)fy, per), y1 = y0 + 1 == per ? 0 : y0 + 1;
    int cur = INT32_MIN; /* lattice column whose pair (c0, c1) is cached */
    float c0 = 0.0f, c1 = 0.0f;
    for (int i = 0; i < count; i++) {
        float x = x0 + (float)i * dx;
        int ix = (int)x; /* floor without the libm call: truncation, corrected below zero */
        if ((float)ix > x) ix--;
        float fx = (float)ix;
        if (ix != cur) {
            int xa = wrapi(ix, per), xb = xa + 1 == per ? 0 : xa + 1;
            if (ix == cur + 1) c0 = c1; /* walked one column right: reuse the shared column */
            else c0 = rn_mixf(lattice(xa, y0, seed), lattice(xa, y1, seed), ty);
            c1 = rn_mixf(lattice(xb, y0, seed), lattice(xb, y1, seed), ty);
            cur = ix;
        }
        out[i] += amp * rn_mixf(c0, c1, fade(x - fx));
    }
}

void rn_fbm2_row(float x0, float dx, float y, int per, int oct, uint32_t seed, int count,
                 float *out) {
    float amp = 0.5f, norm = 0.0f;
    for (int i = 0; i < count; i++) out[i] = 0.0f;
    for (int o = 0; o < oct; o++) {
        rn_vnoise2_row_add(x0, dx, y, per, seed + (uint32_t)o * 101u, amp, count, out);
        norm += amp;
        amp *= 0.5f;
        x0 *= 2.0f;
        dx *= 2.0f;
        y *= 2.0f;
        per *= 2;
    }
    float inv = 1.0f / norm;
    for (int i = 0; i < count; i++) out[i] *= inv;
}

/* feature point of lattice cell (gx, gy) (unwrapped; hashed at its wrapped coordinate) */
static inline void feature(int gx, int gy, int per, uint32_t seed, float jitter, float *px,
                           float *py, uint32_t *h) {
    uint32_t hh = rn_hash3i(wrapi(gx, per), wrapi(gy, per), (int)seed);
    *px = (float)gx + 0.5f + jitter * (rn_hash01(hh) - 0.5f);
    *py = (float)gy + 0.5f + jitter * (rn_hash01(rn_hash_u32(hh)) - 0.5f);
    *h = hh;
}

/* nearest and second-nearest of the 3x3 cells' feature points (squared distances) */
static inline void worley_pick(const float fp[3][3][2], const uint32_t fh[3][3], float x, float y,
                               float *f1, float *f2, uint32_t *id, float *cx, float *cy) {
    float b1 = 1e18f, b2 = 1e18f, bx = 0.0f, by = 0.0f;
    uint32_t bid = 0;
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) {
            float dx = fp[j][i][0] - x, dy = fp[j][i][1] - y, d = dx * dx + dy * dy;
            if (d < b1) {
                b2 = b1;
                b1 = d;
                bid = fh[j][i];
                bx = fp[j][i][0];
                by = fp[j][i][1];
            } else if (d < b2) {
                b2 = d;
            }
        }
    *f1 = sqrtf(b1);
    *f2 = sqrtf(b2);
    if (id) *id = bid;
    if (cx) *cx = bx;
    if (cy) *cy = by;
}

void rn_worley2(float x, float y, int per, uint32_t seed, float jitter, float *f1, float *f2,
                uint32_t *id, float *cx, float *cy) {
    int ix = (int)floorf(x), iy = (int)floorf(y);
    float fp[3][3][2];
    uint32_t fh[3][3];
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++)
            feature(ix + i - 1, iy + j - 1, per, seed, jitter, &fp[j][i][0], &fp[j][i][1],
                    &fh[j][i]);
    worley_pick(fp, fh, x, y, f1, f2, id, cx, cy);
}

void rn_worley2_row(float x0, float dx, float y, int per, uint32_t seed, float jitter, int count,
                    float *f1, float *f2, uint32_t *id) {
    int iy = (int)floorf(y), cur = INT32_MIN;
    float fp[3][3][2];
    uint32_t fh[3][3];
    for (int k = 0; k < count; k++) {
        float x = x0 + (float)k * dx;
        int ix = (int)floorf(x);
        if (ix != cur) {
            /* slide the 3x3 window: one new column per lattice step to the right */
            int keep = ix == cur + 1 ? 2 : 0;
            for (int j = 0; j < 3; j++) {
                for (int i = 0; i < keep; i++) {
                    fp[j][i][0] = fp[j][i + 1][0];
                    fp[j][i][1] = fp[j][i + 1][1];
                    fh[j][i] = fh[j][i + 1];
                }
                for (int i = keep; i < 3; i++)
                    feature(ix + i - 1, iy + j - 1, per, seed, jitter, &fp[j][i][0], &fp[j][i][1],
                            &fh[j][i]);
            }
            cur = ix;
        }
        worley_pick(fp, fh, x, y, &f1[k], &f2[k], id ? &id[k] : NULL, NULL, NULL);
    }
}

void rn_tangent_from(const float n[3], const float t[3], const float bitan_hint[3], float out[4]) {
    float tt[3] = {t[0], t[1], t[2]};
    float d = rn_dot3(n, tt);
    for (int k = 0; k < 3; k++) tt[k] -= n[k] * d;
    if (rn_len3(tt) < 1e-6f) { /* degenerate: any perpendicular */
        float a[3] = {fabsf(n[0]) < 0.9f ? 1.0f : 0.0f, fabsf(n[0]) < 0.9f ? 0.0f : 1.0f, 0.0f};
        rn_cross3(a, n, tt);
    }
    rn_norm3(tt);
    float bt[3];
    rn_cross3(n, tt, bt);
    out[0] = tt[0];
    out[1] = tt[1];
    out[2] = tt[2];
    out[3] = (bitan_hint && rn_dot3(bt, bitan_hint) < 0.0f) ? -1.0f : 1.0f;
}

/* ---- build / free ---- */

void rn_scene_free(rn_scene *s) {
    if (!s) return;
    for (uint32_t i = 0; i < s->texture_count; i++) free(s->textures[i].rgba);
    free(s->textures);
    free(s->vertices);
    free(s->indices);
    free(s->meshes);
    free(s->clusters);
    free(s->materials);
    free(s->lights);
    free(s->billboards);
    free(s->billboard_pixels);
    free(s->occluders);
    memset(s, 0, sizeof *s);
}

static void compute_bounds(rn_scene *s) {
    for (int k = 0; k < 3; k++) {
        s->bounds_min[k] = s->vertex_count ? INFINITY : 0.0f;
        s->bounds_max[k] = s->vertex_count ? -INFINITY : 0.0f;
    }
    for (uint32_t i = 0; i < s->vertex_count; i++)
        for (int k = 0; k < 3; k++) {
            float v = s->vertices[i].pos[k];
            if (v < s->bounds_min[k]) s->bounds_min[k] = v;
            if (v > s->bounds_max[k]) s->bounds_max[k] = v;
        }
    /* a mesh's bounds were taken as built: rn_scene_optimize may since have dropped (and
     * overwritten) vertices that no triangle uses any more */
    for (uint32_t i = 0; i < s->mesh_count; i++)
        for (int k = 0; k < 3; k++) {
            s->bounds_min[k] = fminf(s->bounds_min[k], s->meshes[i].bounds_min[k]);
            s->bounds_max[k] = fmaxf(s->bounds_max[k], s->meshes[i].bounds_max[k]);
        }
}

rn_status rn_scene_build(nc_scene_id id, rn_scene *out) {
    if (!out || (int)id < 0 || id >= NC_SCENE_COUNT) return RN_ERR_INVALID;
    memset(out, 0, sizeof *out);
    out->id = id;
    out->tex_size = RN_SCENE_TEX_SIZE;
    rn_sb b = {.s = out};
    rn_bb_work *bw = NULL;
    if (id == NC_SCENE_CALIBRATION || id == NC_SCENE_MIRROR) {
        if (id == NC_SCENE_CALIBRATION) rn_scene_calibration(&b);
        else rn_scene_mirror(&b);
        if (!b.oom && !(bw = rn_scene_billboards_place(out))) b.oom = true;
    } else {
        /* texture pixels on a second thread while this one builds the geometry */
        rn_tex_ids t;
        rn_tex_work *w = rn_scene_textures_begin(&b, &t);
        if (!b.oom) {
            rn_scene_street(&b, &t);
            uint32_t first = out->mesh_count;
            rn_scene_bust(&b, &t);
            for (uint32_t i = first; i < out->mesh_count; i++) out->meshes[i].dynamic = true;
        }
        /* the billboards read the quads as generated, before they are merged */
        if (!b.oom && !(bw = rn_scene_billboards_place(out))) b.oom = true;
        /* while the worker still makes textures (it touches only their pixels) */
        if (!b.oom && rn_scene_optimize(out) != RN_OK) b.oom = true;
        if (!rn_scene_textures_end(&b, w)) goto fail;
    }
    if (b.oom || (id != NC_SCENE_STREET && rn_scene_optimize(out) != RN_OK)) goto fail;
    if (!rn_scene_billboards_textures(out, bw)) goto fail;
    rn_scene_billboards_free(bw);
    compute_bounds(out);
    return RN_OK;
fail:
    rn_scene_billboards_free(bw);
    rn_scene_free(out);
    return RN_ERR_NO_MEMORY;
}
