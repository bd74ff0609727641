/* rn_scene_billboards.c — the reflection billboards of a scene and its static occluders, both
 * derived at scene build for the reflection terms of the lighting (pass_billboards.c,
 * reflections.glsl). Billboards: every emissive quad of the scene's meshes (lit windows, shop
 * fronts, the neon sign, lamp lenses) becomes a textured quad whose layer is its region of the
 * emissive texture resampled into one small array (one layer per distinct region, so the 16
 * window variants share 16 layers; each with its blur levels), and every round lens-glow sprite a
 * camera-facing additive glow. Placement is read off the triangles before rn_scene_optimize merges
 * them; the layers are made once the texture pixels exist. Occluders: the exact box/capsule SDF the
 * distance-field volume is sampled from (the generators add the primitives with rn_sb_occluder_*).
 */
#include <stdlib.h>
#include <string.h>

#include "rn_scene_int.h"

#define BB_N RN_BILLBOARD_TEX_SIZE

#define BB_LEVEL_BYTES ((uint64_t)BB_N * BB_N * 4)

uint64_t rn_billboard_layer_bytes(void) { return BB_LEVEL_BYTES * RN_BILLBOARD_TEX_LEVELS; }

/* Where a layer's texels come from. */
typedef enum { SRC_WHITE = 0, SRC_GLOW, SRC_TEXTURE } src_kind;
typedef struct bb_src {
    src_kind kind;
    int32_t tex;        /* sRGB layer (SRC_TEXTURE) */
    float uv0[2];       /* uv at the quad's corner -u -v (scaled by the material's uv_scale) */
    float du[2], dv[2]; /* uv change across the whole u / v extent */
} bb_src;

struct rn_bb_work {
    bb_src *src;
    uint32_t count, cap;
};

static int32_t layer_of(rn_bb_work *w, const bb_src *s) {
    for (uint32_t i = 0; i < w->count; i++)
        if (memcmp(&w->src[i], s, sizeof *s) == 0) return (int32_t)i;
    if (w->count == w->cap) {
        uint32_t nc = w->cap ? w->cap * 2 : 32;
        bb_src *n = rn_realloc(w->src, nc * sizeof *n);
        if (!n) return -1;
        w->src = n;
        w->cap = nc;
    }
    w->src[w->count] = *s;
    return (int32_t)w->count++;
}

static bool push_billboard(rn_scene *s, uint32_t *cap, const rn_billboard *b) {
    if (s->billboard_count == *cap) {
        uint32_t nc = *cap ? *cap * 2 : 256;
        rn_billboard *n = rn_realloc(s->billboards, nc * sizeof *n);
        if (!n) return false;
        s->billboards = n;
        *cap = nc;
    }
    s->billboards[s->billboard_count++] = *b;
    return true;
}

/* A quad within a light's source radius is that light's emitter (a lamp's lens): its reflection
 * is the light's own specular term, and a billboard of it (tens of thousands of cd/m^2 in a few
 * centimetres) would only add it again, as sparkles on every bumpy surface. */
static bool is_light_source(const rn_scene *s, const float c[3]) {
    for (uint32_t i = 0; i < s->light_count; i++) {
        const rn_light *l = &s->lights[i];
        float d[3] = {c[0] - l->pos[0], c[1] - l->pos[1], c[2] - l->pos[2]};
        if (rn_len3(d) < l->radius_m) return true;
    }
    return false;
}

/* The emissive quads of one mesh: rn_geom_quad and rn_geom_quad_uv emit each quad as the
 * triangles (A, B, C), (A, C, D) of a parallelogram A B C D. */
static bool mesh_quads(rn_scene *s, rn_bb_work *w, uint32_t *cap, const rn_mesh *m,
                       const rn_material *mat) {
    const uint32_t *ix = s->indices + m->first_index;
    const rn_vertex *V = s->vertices + m->vertex_offset;
    for (uint32_t t = 0; t + 6 <= m->index_count; t += 6) {
        uint32_t a = ix[t], b = ix[t + 1], c = ix[t + 2];
        if (ix[t + 3] != a || ix[t + 4] != c) continue; /* not a quad's pair */
        uint32_t d = ix[t + 5];
        const float *A = V[a].pos, *B = V[b].pos, *C = V[c].pos, *D = V[d].pos;
        float par = 0.0f;
        for (int k = 0; k < 3; k++) par += fabsf(A[k] + C[k] - B[k] - D[k]);
        if (par > 1e-3f) continue; /* not a parallelogram */
        rn_billboard bb = {.opacity = 1.0f};
        for (int k = 0; k < 3; k++) {
            bb.center[k] = 0.5f * (A[k] + C[k]);
            bb.half_u[k] = 0.5f * (B[k] - A[k]);
            bb.half_v[k] = 0.5f * (D[k] - A[k]);
            bb.radiance[k] = mat->emissive[k];
        }
        if (is_light_source(s, bb.center)) continue;
        bb_src src = {.kind = SRC_WHITE};
        if (mat->emissive_tex >= 0) {
            float sc = mat->uv_scale > 0.0f ? mat->uv_scale : 1.0f;
            src.kind = SRC_TEXTURE;
            src.tex = mat->emissive_tex;
            for (int k = 0; k < 2; k++) {
                src.uv0[k] = V[a].uv[k] * sc;
                src.du[k] = (V[b].uv[k] - V[a].uv[k]) * sc;
                src.dv[k] = (V[d].uv[k] - V[a].uv[k]) * sc;
            }
        }
        int32_t layer = layer_of(w, &src);
        if (layer < 0) return false;
        bb.layer = (uint32_t)layer;
        if (!push_billboard(s, cap, &bb)) return false;
    }
    return true;
}

/* The round lens-glow sprites (pass_after_dof.c's flare_sprite: four corners at the centre, uv =
 * each corner's offset): the glow of the lamp in the air, additive, turned toward the eye. The
 * streaks (much wider than tall) are a lens effect, not something a puddle mirrors. */
static bool mesh_glows(rn_scene *s, rn_bb_work *w, uint32_t *cap, const rn_mesh *m,
                       const rn_material *mat) {
    const uint32_t *ix = s->indices + m->first_index;
    const rn_vertex *V = s->vertices + m->vertex_offset;
    bb_src src = {.kind = SRC_GLOW};
    for (uint32_t t = 0; t + 6 <= m->index_count; t += 6) {
        const rn_vertex *v0 = &V[ix[t]], *v3 = &V[ix[t + 1]];
        float rx = fabsf(v0->uv[0]), ry = fabsf(v0->uv[1]);
        if (rx > 4.0f * ry || fabsf(v3->uv[0]) != rx) continue;
        int32_t layer = layer_of(w, &src);
        if (layer < 0) return false;
        rn_billboard bb = {.opacity = 0.0f,
                           .layer = (uint32_t)layer,
                           .flags = RN_BILLBOARD_TWO_SIDED | RN_BILLBOARD_FACE_EYE};
        memcpy(bb.center, v0->pos, sizeof bb.center);
        rn_v3set(bb.half_u, rx, 0, 0);
        rn_v3set(bb.half_v, 0, ry, 0);
        memcpy(bb.radiance, mat->emissive, sizeof bb.radiance);
        if (!push_billboard(s, cap, &bb)) return false;
    }
    return true;
}

rn_bb_work *rn_scene_billboards_place(rn_scene *s) {
    rn_bb_work *w = rn_calloc(1, sizeof *w);
    if (!w) return NULL;
    bb_src white = {.kind = SRC_WHITE};
    uint32_t cap = 0;
    bool ok = layer_of(w, &white) == 0; /* layer 0: plain white, for tests and untextured lights */
    for (uint32_t i = 0; ok && i < s->mesh_count; i++) {
        const rn_mesh *m = &s->meshes[i];
        const rn_material *mat = &s->materials[m->material];
        if (!(mat->flags & RN_MAT_EMISSIVE) || m->lod_child || m->shadow_only) continue;
        /* (unlit emitters too: the mirror scene's quads; the calibration spheres have no quads) */
        if (mat->flags & RN_MAT_AFTER_DOF) ok = mesh_glows(s, w, &cap, m, mat);
        else ok = mesh_quads(s, w, &cap, m, mat);
    }
    if (!ok) {
        rn_scene_billboards_free(w);
        return NULL;
    }
    return w;
}

void rn_scene_billboards_free(rn_bb_work *w) {
    if (!w) return;
    free(w->src);
    free(w);
}

static float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}
static uint8_t linear_to_srgb8(float c) {
    c = rn_clampf(c, 0.0f, 1.0f);
    float e = c <= 0.0031308f ? c * 12.92f : 1.055f * powf(c, 1.0f / 2.4f) - 0.055f;
    return (uint8_t)(e * 255.0f + 0.5f);
}

/* Bilinear, wrapping (the material's sampler repeats), linear radiance of an sRGB texture. */
static void sample_tex(const rn_texture *t, uint32_t n, float u, float v, float out[3]) {
    float x = u * (float)n - 0.5f, y = v * (float)n - 0.5f;
    float fx = floorf(x), fy = floorf(y), ax = x - fx, ay = y - fy;
    out[0] = out[1] = out[2] = 0.0f;
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++) {
            int xi = ((int)fx + i) % (int)n, yi = ((int)fy + j) % (int)n;
            if (xi < 0) xi += (int)n;
            if (yi < 0) yi += (int)n;
            float wgt = (i ? ax : 1.0f - ax) * (j ? ay : 1.0f - ay);
            const uint8_t *p = t->rgba + ((size_t)yi * n + (size_t)xi) * 4;
            for (int k = 0; k < 3; k++) out[k] += wgt * srgb_to_linear((float)p[k] / 255.0f);
        }
}

/* pass_after_dof.c's round glow profile (after_dof.frag glow()), with the core widened to a
 * texel or two of this layer so that it survives the resampling */
static float glow_profile(float r2) {
    if (r2 >= 1.0f) return 0.0f;
    float win = (1.0f - r2) * (1.0f - r2);
    return rn_minf(1.0f, win * (expf(-r2 * 120.0f) + 0.08f * expf(-r2 * 10.3f) + 0.012f));
}

/* Level 0 of one layer into px (linear premultiplied colour, alpha), 2x2 samples a texel. */
static void layer_level0(const rn_scene *s, const bb_src *src, float *px) {
    const rn_texture *tex = NULL;
    if (src->kind == SRC_TEXTURE) {
        int32_t l = 0;
        for (uint32_t i = 0; i < s->texture_count; i++)
            if (s->textures[i].srgb && l++ == src->tex) tex = &s->textures[i];
    }
    for (uint32_t y = 0; y < BB_N; y++)
        for (uint32_t x = 0; x < BB_N; x++) {
            float c[4] = {0, 0, 0, 0};
            for (int sj = 0; sj < 2; sj++)
                for (int si = 0; si < 2; si++) {
                    /* texel s right along u, t down against v (reflections.glsl bb_uv) */
                    float fs = ((float)x + 0.25f + 0.5f * (float)si) / (float)BB_N;
                    float ft = ((float)y + 0.25f + 0.5f * (float)sj) / (float)BB_N;
                    float a = fs, b = 1.0f - ft; /* 0..1 from corner -u -v */
                    float rgb[3] = {1, 1, 1}, alpha = 1.0f;
                    if (src->kind == SRC_GLOW) {
                        float pu = 2.0f * a - 1.0f, pv = 2.0f * b - 1.0f;
                        float g = glow_profile(pu * pu + pv * pv);
                        rgb[0] = rgb[1] = rgb[2] = g;
                        alpha = 0.0f;
                    } else if (tex && tex->rgba) {
                        sample_tex(tex, s->tex_size, src->uv0[0] + src->du[0] * a + src->dv[0] * b,
                                   src->uv0[1] + src->du[1] * a + src->dv[1] * b, rgb);
                    }
                    for (int k = 0; k < 3; k++) c[k] += 0.25f * rgb[k];
                    c[3] += 0.25f * alpha;
                }
            memcpy(px + ((size_t)y * BB_N + x) * 4, c, sizeof c);
        }
}

bool rn_scene_billboards_textures(rn_scene *s, const rn_bb_work *w) {
    uint64_t lb = rn_billboard_layer_bytes();
    uint8_t *out = rn_malloc((size_t)(lb * w->count));
    float *lvl = rn_malloc((size_t)BB_N * BB_N * 4 * sizeof(float));
    if (!out || !lvl) {
        free(out);
        free(lvl);
        return false;
    }
    for (uint32_t l = 0; l < w->count; l++) {
        layer_level0(s, &w->src[l], lvl);
        uint8_t *layer = out + lb * l;
        /* blur level m: the premultiplied linear values box-filtered down to BB_N >> m (in place),
         * then bilinearly up to BB_N x BB_N (texel centres, clamped at the edges) */
        for (uint32_t m = 0; m < RN_BILLBOARD_TEX_LEVELS; m++) {
            uint32_t n = BB_N >> m;
            if (m > 0)
                for (uint32_t y = 0; y < n; y++)
                    for (uint32_t x = 0; x < n; x++)
                        for (int k = 0; k < 4; k++) {
                            uint32_t pn = n * 2;
                            const float *q = lvl + ((size_t)(2 * y) * pn + 2 * x) * 4 + k;
                            lvl[((size_t)y * n + x) * 4 + k] =
                                0.25f * (q[0] + q[4] + q[pn * 4] + q[pn * 4 + 4]);
                        }
            uint8_t *dst = layer + BB_LEVEL_BYTES * m;
            float sc = (float)n / (float)BB_N;
            for (uint32_t y = 0; y < BB_N; y++)
                for (uint32_t x = 0; x < BB_N; x++) {
                    float fx = rn_clampf(((float)x + 0.5f) * sc - 0.5f, 0.0f, (float)(n - 1));
                    float fy = rn_clampf(((float)y + 0.5f) * sc - 0.5f, 0.0f, (float)(n - 1));
                    uint32_t x0 = (uint32_t)fx, y0 = (uint32_t)fy;
                    uint32_t x1 = x0 + 1 < n ? x0 + 1 : x0, y1 = y0 + 1 < n ? y0 + 1 : y0;
                    float ax = fx - (float)x0, ay = fy - (float)y0, c[4];
                    for (int k = 0; k < 4; k++) {
                        float a = rn_mixf(lvl[((size_t)y0 * n + x0) * 4 + k],
                                          lvl[((size_t)y0 * n + x1) * 4 + k], ax);
                        float b = rn_mixf(lvl[((size_t)y1 * n + x0) * 4 + k],
                                          lvl[((size_t)y1 * n + x1) * 4 + k], ax);
                        c[k] = rn_mixf(a, b, ay);
                    }
                    uint8_t *o = dst + ((size_t)y * BB_N + x) * 4;
                    for (int k = 0; k < 3; k++) o[k] = linear_to_srgb8(c[k]);
                    o[3] = (uint8_t)(rn_clampf(c[3], 0, 1) * 255.0f + 0.5f);
                }
        }
    }
    free(lvl);
    s->billboard_pixels = out;
    s->billboard_layers = w->count;
    return true;
}

/* ---- occluders ---- */

static float box_sdf(const float p[3], const float lo[3], const float hi[3]) {
    float q[3], out = 0.0f, in = -1e30f;
    for (int k = 0; k < 3; k++) {
        float c = 0.5f * (lo[k] + hi[k]), h = 0.5f * (hi[k] - lo[k]);
        q[k] = fabsf(p[k] - c) - h;
        float o = rn_maxf(q[k], 0.0f);
        out += o * o;
        in = rn_maxf(in, q[k]);
    }
    return sqrtf(out) + rn_minf(in, 0.0f);
}

static float capsule_sdf(const float p[3], const float a[3], const float b[3], float r) {
    float pa[3], ba[3];
    for (int k = 0; k < 3; k++) {
        pa[k] = p[k] - a[k];
        ba[k] = b[k] - a[k];
    }
    float bb = rn_dot3(ba, ba);
    float h = bb > 0.0f ? rn_clampf(rn_dot3(pa, ba) / bb, 0.0f, 1.0f) : 0.0f;
    for (int k = 0; k < 3; k++) pa[k] -= ba[k] * h;
    return rn_len3(pa) - r;
}

static float occluder_sdf(const rn_occluder *o, const float p[3]) {
    return o->kind == RN_OCCLUDER_BOX ? box_sdf(p, o->a, o->b)
                                      : capsule_sdf(p, o->a, o->b, o->radius);
}

float rn_occluders_distance(const rn_scene *s, const float p[3]) {
    float d = 1e9f;
    for (uint32_t i = 0; i < s->occluder_count; i++)
        d = rn_minf(d, occluder_sdf(&s->occluders[i], p));
    return d;
}

void rn_occluders_bounds(const rn_scene *s, float pad_m, float lo[3], float hi[3]) {
    for (int k = 0; k < 3; k++) {
        lo[k] = s->occluder_count ? 1e30f : -1.0f;
        hi[k] = s->occluder_count ? -1e30f : 1.0f;
    }
    for (uint32_t i = 0; i < s->occluder_count; i++) {
        const rn_occluder *o = &s->occluders[i];
        float r = o->kind == RN_OCCLUDER_CAPSULE ? o->radius : 0.0f;
        for (int k = 0; k < 3; k++) {
            lo[k] = rn_minf(lo[k], rn_minf(o->a[k], o->b[k]) - r);
            hi[k] = rn_maxf(hi[k], rn_maxf(o->a[k], o->b[k]) + r);
        }
    }
    for (int k = 0; k < 3; k++) {
        lo[k] -= pad_m;
        hi[k] += pad_m;
    }
}

void rn_occluders_volume(const rn_scene *s, const float lo[3], const float hi[3], uint32_t nx,
                         uint32_t ny, uint32_t nz, float clamp_m, float *out) {
    const uint32_t dims[3] = {nx, ny, nz};
    float cell[3];
    for (int k = 0; k < 3; k++) cell[k] = (hi[k] - lo[k]) / (float)dims[k];
    /* Per occluder a lower bound of its distance for a whole z-row is not needed: the street has
     * a few dozen primitives, so 262k samples x ~60 exact SDFs is some 10 ms. */
    for (uint32_t z = 0; z < nz; z++)
        for (uint32_t y = 0; y < ny; y++)
            for (uint32_t x = 0; x < nx; x++) {
                float p[3] = {lo[0] + ((float)x + 0.5f) * cell[0],
                              lo[1] + ((float)y + 0.5f) * cell[1],
                              lo[2] + ((float)z + 0.5f) * cell[2]};
                float d = rn_occluders_distance(s, p);
                out[((size_t)z * ny + y) * nx + x] = rn_clampf(d, -clamp_m, clamp_m);
            }
}
