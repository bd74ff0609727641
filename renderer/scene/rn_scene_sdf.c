/* rn_scene_sdf.c — polygonises a signed distance function by surface nets on a regular grid.
 * A coarse pass of 4x4x4-cell blocks skips space far from the surface (the SDFs used here are
 * close to 1-Lipschitz), so only the shell around the surface is sampled finely. One vertex per
 * sign-changing cell, projected onto the surface with a Newton step; normals from the SDF
 * gradient; quads split along the shorter diagonal, wound to face along the normal. */
#include <stdlib.h>
#include <string.h>

#include "rn_scene_int.h"

#define BLK 4

typedef struct sdf_grid {
    int nx, ny, nz; /* points */
    float *val;     /* point values */
    uint32_t *vid;  /* per cell: local vertex index or UINT32_MAX */
} sdf_grid;

static void gradient(const rn_sdf_desc *d, const float p[3], float e, float g[3]) {
    /* tetrahedral difference: 4 evaluations */
    const float k[4][3] = {{1, -1, -1}, {-1, -1, 1}, {-1, 1, -1}, {1, 1, 1}};
    g[0] = g[1] = g[2] = 0.0f;
    for (int i = 0; i < 4; i++) {
        float q[3] = {p[0] + k[i][0] * e, p[1] + k[i][1] * e, p[2] + k[i][2] * e};
        float v = d->sdf(q, d->user);
        for (int c = 0; c < 3; c++) g[c] += k[i][c] * v;
    }
}

static uint32_t emit_vertex(rn_sb *b, const rn_sdf_desc *d, const float p[3]) {
    float n[3];
    gradient(d, p, d->cell * 0.35f, n);
    rn_norm3(n);
    rn_vertex v = {{p[0], p[1], p[2]}, {n[0], n[1], n[2]}, {1, 0, 0, 1}, {0, 0}};
    d->uv(p, n, v.uv, v.tangent, d->user);
    return rn_sb_vertex(b, &v);
}

/* Copy of vertex li with u shifted by `du` (texture seam), local index returned. */
static uint32_t seam_copy(rn_sb *b, uint32_t li, float du) {
    rn_vertex v = b->s->vertices[b->cur_vertex_offset + li];
    v.uv[0] += du;
    return rn_sb_vertex(b, &v);
}

static void emit_tri(rn_sb *b, const rn_sdf_desc *d, uint32_t i0, uint32_t i1, uint32_t i2) {
    if (i0 == i1 || i1 == i2 || i0 == i2) return;
    if (d->u_wrap > 0.0f) {
        const rn_vertex *V = b->s->vertices + b->cur_vertex_offset;
        float u0 = V[i0].uv[0], u1 = V[i1].uv[0], u2 = V[i2].uv[0];
        float umax = fmaxf(u0, fmaxf(u1, u2)), umin = fminf(u0, fminf(u1, u2));
        if (umax - umin > 0.5f * d->u_wrap) {
            /* move the low side up by one period */
            float mid = 0.5f * d->u_wrap;
            if (u0 < mid) i0 = seam_copy(b, i0, d->u_wrap);
            if (u1 < mid) i1 = seam_copy(b, i1, d->u_wrap);
            if (u2 < mid) i2 = seam_copy(b, i2, d->u_wrap);
            if (b->oom) return;
        }
    }
    rn_sb_tri(b, i0, i1, i2);
}

static void emit_quad(rn_sb *b, const rn_sdf_desc *d, uint32_t q[4]) {
    const rn_vertex *V = b->s->vertices + b->cur_vertex_offset;
    const float *p0 = V[q[0]].pos, *p1 = V[q[1]].pos, *p2 = V[q[2]].pos, *p3 = V[q[3]].pos;
    float e1[3], e2[3], fn[3], ns[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = p2[k] - p0[k];
        e2[k] = p3[k] - p1[k];
        ns[k] = V[q[0]].normal[k] + V[q[1]].normal[k] + V[q[2]].normal[k] + V[q[3]].normal[k];
    }
    rn_cross3(e1, e2, fn);
    if (rn_dot3(fn, ns) < 0.0f) { /* reverse ring order */
        uint32_t t = q[1];
        q[1] = q[3];
        q[3] = t;
    }
    p1 = V[q[1]].pos;
    p3 = V[q[3]].pos;
    float d02 = 0, d13 = 0;
    for (int k = 0; k < 3; k++) {
        d02 += (p2[k] - p0[k]) * (p2[k] - p0[k]);
        d13 += (p3[k] - p1[k]) * (p3[k] - p1[k]);
    }
    if (d02 <= d13) {
        emit_tri(b, d, q[0], q[1], q[2]);
        emit_tri(b, d, q[0], q[2], q[3]);
    } else {
        emit_tri(b, d, q[0], q[1], q[3]);
        emit_tri(b, d, q[1], q[2], q[3]);
    }
}

bool rn_sdf_mesh(rn_sb *b, const rn_sdf_desc *d) {
    if (b->oom) return false;
    const float h = d->cell;
    int cx = (int)ceilf((d->hi[0] - d->lo[0]) / h), cy = (int)ceilf((d->hi[1] - d->lo[1]) / h),
        cz = (int)ceilf((d->hi[2] - d->lo[2]) / h);
    int bx = (cx + BLK - 1) / BLK, by = (cy + BLK - 1) / BLK, bz = (cz + BLK - 1) / BLK;
    cx = bx * BLK;
    cy = by * BLK;
    cz = bz * BLK;
    sdf_grid g = {cx + 1, cy + 1, cz + 1, NULL, NULL};
    size_t npts = (size_t)g.nx * g.ny * g.nz, ncells = (size_t)cx * cy * cz;
    g.val = rn_malloc(npts * sizeof(float));
    g.vid = rn_malloc(ncells * sizeof(uint32_t));
    uint8_t *active = rn_calloc((size_t)bx * by * bz, 1);
    if (!g.val || !g.vid || !active) {
        free(g.val);
        free(g.vid);
        free(active);
        b->oom = true;
        return false;
    }
    for (size_t i = 0; i < npts; i++) g.val[i] = NAN;
    memset(g.vid, 0xff, ncells * sizeof(uint32_t));
#define PT(i, j, k) ((size_t)(i) + (size_t)g.nx * ((size_t)(j) + (size_t)g.ny * (size_t)(k)))
#define CELL(i, j, k) ((size_t)(i) + (size_t)cx * ((size_t)(j) + (size_t)cy * (size_t)(k)))
    /* coarse pass: a block is active when the surface may pass within its bounding sphere */
    const float half_diag = 0.8660254f * (float)BLK * h, margin = 1.25f * half_diag + h;
    float *bcentre = rn_malloc((size_t)bx * by * bz * sizeof(float));
    if (!bcentre) {
        free(g.val);
        free(g.vid);
        free(active);
        b->oom = true;
        return false;
    }
    for (int k = 0; k < bz; k++)
        for (int j = 0; j < by; j++)
            for (int i = 0; i < bx; i++) {
                float p[3] = {d->lo[0] + ((float)i + 0.5f) * BLK * h,
                              d->lo[1] + ((float)j + 0.5f) * BLK * h,
                              d->lo[2] + ((float)k + 0.5f) * BLK * h};
                float v = d->sdf(p, d->user);
                size_t bi = (size_t)i + (size_t)bx * ((size_t)j + (size_t)by * k);
                bcentre[bi] = v;
                active[bi] = fabsf(v) < margin;
            }
    /* exact samples at the points of active blocks; the rest take their block's sign */
    for (int pass = 0; pass < 2; pass++)
        for (int k = 0; k < bz; k++)
            for (int j = 0; j < by; j++)
                for (int i = 0; i < bx; i++) {
                    size_t bi = (size_t)i + (size_t)bx * ((size_t)j + (size_t)by * k);
                    if (active[bi] != (pass == 0)) continue;
                    for (int kk = 0; kk <= BLK; kk++)
                        for (int jj = 0; jj <= BLK; jj++)
                            for (int ii = 0; ii <= BLK; ii++) {
                                int pi = i * BLK + ii, pj = j * BLK + jj, pk = k * BLK + kk;
                                float *slot = &g.val[PT(pi, pj, pk)];
                                if (!isnan(*slot)) continue;
                                if (pass == 0) {
                                    float p[3] = {d->lo[0] + (float)pi * h,
                                                  d->lo[1] + (float)pj * h,
                                                  d->lo[2] + (float)pk * h};
                                    *slot = d->sdf(p, d->user);
                                } else {
                                    *slot = bcentre[bi];
                                }
                            }
                }
    free(bcentre);
    /* one vertex per sign-changing cell */
    static const int cedge[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                     {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    for (int k = 0; k < cz && !b->oom; k++)
        for (int j = 0; j < cy; j++)
            for (int i = 0; i < cx; i++) {
                if (!active[(size_t)(i / BLK) +
                            (size_t)bx * ((size_t)(j / BLK) + (size_t)by * (k / BLK))])
                    continue;
                float c[8];
                int inside = 0;
                for (int q = 0; q < 8; q++) {
                    c[q] = g.val[PT(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1))];
                    inside += c[q] < 0.0f;
                }
                if (inside == 0 || inside == 8) continue;
                float acc[3] = {0, 0, 0};
                int ne = 0;
                for (int e = 0; e < 12; e++) {
                    int a = cedge[e][0], z = cedge[e][1];
                    if ((c[a] < 0.0f) == (c[z] < 0.0f)) continue;
                    float t = c[a] / (c[a] - c[z]);
                    acc[0] += (float)(a & 1) + ((float)(z & 1) - (float)(a & 1)) * t;
                    acc[1] +=
                        (float)((a >> 1) & 1) + ((float)((z >> 1) & 1) - (float)((a >> 1) & 1)) * t;
                    acc[2] +=
                        (float)((a >> 2) & 1) + ((float)((z >> 2) & 1) - (float)((a >> 2) & 1)) * t;
                    ne++;
                }
                float l[3] = {acc[0] / (float)ne, acc[1] / (float)ne, acc[2] / (float)ne};
                float p[3] = {d->lo[0] + ((float)i + l[0]) * h, d->lo[1] + ((float)j + l[1]) * h,
                              d->lo[2] + ((float)k + l[2]) * h};
                /* one Newton step onto the surface, kept inside the cell's neighbourhood. The
                 * gradient is the trilinear interpolant's (free: the corner values are at hand);
                 * only the value at p is evaluated exactly. */
                float gr[3];
                {
                    float x0 = 1.0f - l[0], y0 = 1.0f - l[1], z0 = 1.0f - l[2];
                    gr[0] = ((c[1] - c[0]) * y0 * z0 + (c[3] - c[2]) * l[1] * z0 +
                             (c[5] - c[4]) * y0 * l[2] + (c[7] - c[6]) * l[1] * l[2]) /
                            h;
                    gr[1] = ((c[2] - c[0]) * x0 * z0 + (c[3] - c[1]) * l[0] * z0 +
                             (c[6] - c[4]) * x0 * l[2] + (c[7] - c[5]) * l[0] * l[2]) /
                            h;
                    gr[2] = ((c[4] - c[0]) * x0 * y0 + (c[5] - c[1]) * l[0] * y0 +
                             (c[6] - c[2]) * x0 * l[1] + (c[7] - c[3]) * l[0] * l[1]) /
                            h;
                }
                float gl2 = rn_dot3(gr, gr);
                if (gl2 >
                    0.04f) { /* |grad| > 0.2: a usable direction (the SDFs are ~1-Lipschitz) */
                    float v = d->sdf(p, d->user), s = v / gl2;
                    if (fabsf(s) * sqrtf(gl2) < 0.5f * h) {
                        for (int q = 0; q < 3; q++) p[q] -= gr[q] * s;
                    }
                }
                g.vid[CELL(i, j, k)] = emit_vertex(b, d, p);
            }
    /* one quad per sign-changing grid edge, joining the four cells around it */
    for (int k = 1; k < cz && !b->oom; k++)
        for (int j = 1; j < cy; j++)
            for (int i = 1; i < cx; i++) {
                if (g.vid[CELL(i, j, k)] == UINT32_MAX) continue;
                float v0 = g.val[PT(i, j, k)];
                for (int ax = 0; ax < 3; ax++) {
                    float v1 = g.val[PT(i + (ax == 0), j + (ax == 1), k + (ax == 2))];
                    if ((v0 < 0.0f) == (v1 < 0.0f)) continue;
                    uint32_t q[4];
                    if (ax == 0) {
                        q[0] = g.vid[CELL(i, j, k)];
                        q[1] = g.vid[CELL(i, j - 1, k)];
                        q[2] = g.vid[CELL(i, j - 1, k - 1)];
                        q[3] = g.vid[CELL(i, j, k - 1)];
                    } else if (ax == 1) {
                        q[0] = g.vid[CELL(i, j, k)];
                        q[1] = g.vid[CELL(i, j, k - 1)];
                        q[2] = g.vid[CELL(i - 1, j, k - 1)];
                        q[3] = g.vid[CELL(i - 1, j, k)];
                    } else {
                        q[0] = g.vid[CELL(i, j, k)];
                        q[1] = g.vid[CELL(i - 1, j, k)];
                        q[2] = g.vid[CELL(i - 1, j - 1, k)];
                        q[3] = g.vid[CELL(i, j - 1, k)];
                    }
                    if (q[1] == UINT32_MAX || q[2] == UINT32_MAX || q[3] == UINT32_MAX) continue;
                    emit_quad(b, d, q);
                }
            }
#undef PT
#undef CELL
    free(g.val);
    free(g.vid);
    free(active);
    return !b->oom;
}
