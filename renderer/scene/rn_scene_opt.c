/* rn_scene_opt.c — the scene's meshes made cheaper to draw, once at build time, with Debian's
 * meshoptimizer: simplification of the planar street and facade meshes, culling clusters, and
 * index / vertex reordering for the post-transform cache and vertex fetch. Deterministic (the
 * library is), and the surface drawn stays the same: only how it is cut into triangles and in
 * which order they come. */
#include <meshoptimizer.h>
#include <stdlib.h>
#include <string.h>

#include "rn_scene_int.h"

/* Meshes of at least this many triangles get clusters; smaller ones are drawn whole, since a
 * draw call costs about what a few hundred culled triangles would. */
#define CLUSTER_MIN_TRIS 2048u
/* Triangles per cluster (meshopt_computeClusterBounds takes at most 512). */
#define CLUSTER_TRIS 512u
/* Simplification error, relative to the mesh's extent: only collapses that keep the surface
 * where it is (coplanar quads of a grid merge; corners, edges and openings stay). */
#define SIMPLIFY_ERROR 1e-5f

/* The street meshes made of coplanar grid quads and boxes, whose attributes are affine over
 * each plane (world-anchored uvs, one normal and tangent per plane), so merging their
 * triangles changes no interpolated value. Curved meshes (bust, lamps, eyes) have their own
 * levels of detail or too few triangles to matter. */
static bool planar_street_mesh(const rn_mesh *m) {
    static const char *const prefix[] = {"road_", "sidewalks", "kerbs", "facade_", "trim_"};
    for (size_t k = 0; k < sizeof prefix / sizeof prefix[0]; k++)
        if (!strncmp(m->name, prefix[k], strlen(prefix[k]))) return true;
    return false;
}

/* Vertices the mesh's (local) indices reach: its vertex range is vertex_offset .. + this. */
static uint32_t mesh_vertex_count(const rn_scene *s, const rn_mesh *m) {
    uint32_t n = 0;
    for (uint32_t i = 0; i < m->index_count; i++) {
        uint32_t v = s->indices[m->first_index + i];
        if (v + 1 > n) n = v + 1;
    }
    return n;
}

/* Whether mesh mi's vertex range [off, off + vcs[mi]) holds no other mesh's vertices, so
 * reordering them cannot move a vertex another mesh indexes. */
static bool owns_range(const rn_scene *s, uint32_t mi, const uint32_t *vcs) {
    const rn_mesh *m = &s->meshes[mi];
    int64_t lo = m->vertex_offset, hi = lo + vcs[mi];
    if (m->vertex_offset < 0 || (uint64_t)hi > s->vertex_count) return false;
    for (uint32_t j = 0; j < s->mesh_count; j++) {
        const rn_mesh *o = &s->meshes[j];
        if (j == mi || !o->index_count) continue;
        int64_t olo = o->vertex_offset, ohi = olo + vcs[j];
        if (olo < hi && lo < ohi) return false;
    }
    return true;
}

typedef struct tri_key {
    uint64_t key;
    uint32_t tri;
} tri_key;

static int cmp_key(const void *a, const void *b) {
    const tri_key *x = a, *y = b;
    if (x->key != y->key) return x->key < y->key ? -1 : 1;
    return x->tri < y->tri ? -1 : x->tri > y->tri;
}

static uint32_t spread10(uint32_t v) { /* 10 bits to every third of 30 */
    v &= 1023u;
    v = (v | (v << 16)) & 0x030000FFu;
    v = (v | (v << 8)) & 0x0300F00Fu;
    v = (v | (v << 4)) & 0x030C30C3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

static bool add_cluster(rn_scene *s, uint32_t *cap, const rn_cluster *c) {
    if (s->cluster_count == *cap) {
        uint32_t nc = *cap ? *cap * 2 : 256;
        rn_cluster *q = rn_realloc(s->clusters, (size_t)nc * sizeof *q);
        if (!q) return false;
        s->clusters = q;
        *cap = nc;
    }
    s->clusters[s->cluster_count++] = *c;
    return true;
}

/* Mesh m's triangles (local indices in idx, already in `tmp`-sized scratch) sorted by facing
 * (the dominant axis of the face normal, so a cluster's normal cone is narrow enough to cull
 * back-facing ones) and then along a Morton curve of their centroids (so a cluster is compact
 * for frustum culling), cut into clusters, each reordered for the vertex cache. */
static bool cluster_mesh(rn_scene *s, uint32_t mi, uint32_t vc, uint32_t *cap, uint32_t *tmp) {
    rn_mesh *m = &s->meshes[mi];
    uint32_t *idx = &s->indices[m->first_index];
    const rn_vertex *v = &s->vertices[m->vertex_offset];
    uint32_t nt = m->index_count / 3;
    tri_key *keys = rn_malloc((size_t)nt * sizeof *keys);
    if (!keys) return false;
    float ext[3];
    for (int k = 0; k < 3; k++) ext[k] = fmaxf(m->bounds_max[k] - m->bounds_min[k], 1e-6f);
    for (uint32_t t = 0; t < nt; t++) {
        const float *p0 = v[idx[3 * t]].pos, *p1 = v[idx[3 * t + 1]].pos,
                    *p2 = v[idx[3 * t + 2]].pos;
        float e1[3], e2[3], n[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = p1[k] - p0[k];
            e2[k] = p2[k] - p0[k];
        }
        rn_cross3(e1, e2, n);
        int ax = fabsf(n[0]) >= fabsf(n[1]) && fabsf(n[0]) >= fabsf(n[2]) ? 0
                 : fabsf(n[1]) >= fabsf(n[2])                             ? 1
                                                                          : 2;
        uint32_t bin = (uint32_t)ax * 2u + (n[ax] < 0.f);
        uint32_t q[3];
        for (int k = 0; k < 3; k++) {
            float c = (p0[k] + p1[k] + p2[k]) / 3.f;
            float u = (c - m->bounds_min[k]) / ext[k];
            q[k] = (uint32_t)fminf(fmaxf(u * 1023.f, 0.f), 1023.f);
        }
        uint32_t morton = spread10(q[0]) | spread10(q[1]) << 1 | spread10(q[2]) << 2;
        keys[t] = (tri_key){(uint64_t)bin << 32 | morton, t};
    }
    qsort(keys, nt, sizeof *keys, cmp_key);
    for (uint32_t t = 0; t < nt; t++)
        for (int k = 0; k < 3; k++) tmp[3 * t + k] = idx[3 * keys[t].tri + k];
    m->cluster_first = s->cluster_count;
    m->cluster_count = 0;
    bool ok = true;
    for (uint32_t t0 = 0; t0 < nt && ok;) {
        uint32_t t1 = t0 + 1;
        while (t1 < nt && t1 - t0 < CLUSTER_TRIS && keys[t1].key >> 32 == keys[t0].key >> 32) t1++;
        uint32_t *dst = idx + 3 * t0;
        meshopt_optimizeVertexCache(dst, tmp + 3 * t0, 3 * (size_t)(t1 - t0), vc);
        struct meshopt_Bounds b = meshopt_computeClusterBounds(dst, 3 * (size_t)(t1 - t0), v[0].pos,
                                                               vc, sizeof(rn_vertex));
        rn_cluster c = {.first_index = m->first_index + 3 * t0, .index_count = 3 * (t1 - t0)};
        for (int k = 0; k < 3; k++) {
            c.bounds_min[k] = INFINITY;
            c.bounds_max[k] = -INFINITY;
            c.cone_apex[k] = b.cone_apex[k];
            c.cone_axis[k] = b.cone_axis[k];
        }
        c.cone_cutoff = b.cone_cutoff;
        for (uint32_t i = 0; i < c.index_count; i++)
            for (int k = 0; k < 3; k++) {
                float x = v[dst[i]].pos[k];
                c.bounds_min[k] = fminf(c.bounds_min[k], x);
                c.bounds_max[k] = fmaxf(c.bounds_max[k], x);
            }
        ok = add_cluster(s, cap, &c);
        m->cluster_count += ok;
        t0 = t1;
    }
    free(keys);
    return ok;
}

rn_status rn_scene_optimize(rn_scene *s) {
    uint32_t max_idx = 0, max_v = 0, cap = 0;
    /* clusters made afresh (a second call must not append past the first call's array) */
    free(s->clusters);
    s->clusters = NULL;
    s->cluster_count = 0;
    for (uint32_t i = 0; i < s->mesh_count; i++) s->meshes[i].cluster_first = 0;
    for (uint32_t i = 0; i < s->mesh_count; i++) s->meshes[i].cluster_count = 0;
    uint32_t *vcs = rn_malloc((size_t)(s->mesh_count ? s->mesh_count : 1) * sizeof *vcs);
    if (!vcs) return RN_ERR_NO_MEMORY;
    for (uint32_t i = 0; i < s->mesh_count; i++) {
        if (s->meshes[i].index_count > max_idx) max_idx = s->meshes[i].index_count;
        vcs[i] = mesh_vertex_count(s, &s->meshes[i]);
        if (vcs[i] > max_v) max_v = vcs[i];
    }
    uint32_t *tmp = rn_malloc((size_t)(max_idx ? max_idx : 1) * sizeof *tmp);
    rn_vertex *vtmp = rn_malloc((size_t)(max_v ? max_v : 1) * sizeof *vtmp);
    rn_status st = tmp && vtmp ? RN_OK : RN_ERR_NO_MEMORY;
    for (uint32_t i = 0; i < s->mesh_count && st == RN_OK; i++) {
        rn_mesh *m = &s->meshes[i];
        if (!m->index_count) continue;
        /* flare sprites: four corners at one point, told apart by their uvs; keep them as built */
        if (s->materials[m->material].flags & RN_MAT_AFTER_DOF) continue;
        uint32_t vc = vcs[i];
        if (!owns_range(s, i, vcs)) continue;
        uint32_t *idx = &s->indices[m->first_index];
        const float *pos = s->vertices[m->vertex_offset].pos;
        if (planar_street_mesh(m)) {
            size_t n = meshopt_simplify(tmp, idx, m->index_count, pos, vc, sizeof(rn_vertex), 0,
                                        SIMPLIFY_ERROR, 0, NULL);
            if (n > 0 && n < m->index_count) {
                memcpy(idx, tmp, n * sizeof *idx);
                m->index_count = (uint32_t)n;
            }
        }
        if (m->index_count / 3 >= CLUSTER_MIN_TRIS) {
            if (!cluster_mesh(s, i, vc, &cap, tmp)) st = RN_ERR_NO_MEMORY;
        } else {
            memcpy(tmp, idx, m->index_count * sizeof *idx);
            meshopt_optimizeVertexCache(idx, tmp, m->index_count, vc);
        }
        if (st != RN_OK) break;
        size_t used = meshopt_optimizeVertexFetch(
            vtmp, idx, m->index_count, &s->vertices[m->vertex_offset], vc, sizeof(rn_vertex));
        memcpy(&s->vertices[m->vertex_offset], vtmp, used * sizeof *vtmp);
    }
    free(tmp);
    free(vtmp);
    free(vcs);
    return st;
}
