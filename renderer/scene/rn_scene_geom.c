/* rn_scene_geom.c — primitive meshes (quads, boxes, cylinders, spheres) appended to the open
 * mesh of a builder, each with unit normals and tangents consistent with its UVs. */
#include "rn_scene_int.h"

static rn_vertex mkv(const float p[3], const float n[3], const float t[4], float u, float v) {
    rn_vertex r = {{p[0], p[1], p[2]}, {n[0], n[1], n[2]}, {t[0], t[1], t[2], t[3]}, {u, v}};
    return r;
}

void rn_geom_quad_uv(rn_sb *b, const float o[3], const float eu[3], const float ev[3], float u0,
                     float v0, float u1, float v1) {
    float n[3], t[4];
    rn_cross3(eu, ev, n);
    rn_norm3(n);
    float bh[3] = {ev[0] * (v1 - v0), ev[1] * (v1 - v0), ev[2] * (v1 - v0)};
    float th[3] = {eu[0] * (u1 - u0), eu[1] * (u1 - u0), eu[2] * (u1 - u0)};
    rn_tangent_from(n, th, bh, t);
    if (!rn_sb_reserve(b, 4, 6)) return;
    float p[3];
    uint32_t i0, i1, i2, i3;
    i0 = rn_sb_vertex(b, &(rn_vertex){0});
    b->s->vertices[b->s->vertex_count - 1] = mkv(o, n, t, u0, v0);
    for (int k = 0; k < 3; k++) p[k] = o[k] + eu[k];
    i1 = rn_sb_vertex(b, &(rn_vertex){0});
    b->s->vertices[b->s->vertex_count - 1] = mkv(p, n, t, u1, v0);
    for (int k = 0; k < 3; k++) p[k] = o[k] + eu[k] + ev[k];
    i2 = rn_sb_vertex(b, &(rn_vertex){0});
    b->s->vertices[b->s->vertex_count - 1] = mkv(p, n, t, u1, v1);
    for (int k = 0; k < 3; k++) p[k] = o[k] + ev[k];
    i3 = rn_sb_vertex(b, &(rn_vertex){0});
    b->s->vertices[b->s->vertex_count - 1] = mkv(p, n, t, u0, v1);
    rn_sb_tri(b, i0, i1, i2);
    rn_sb_tri(b, i0, i2, i3);
}

void rn_geom_quad(rn_sb *b, const float o[3], const float eu[3], const float ev[3], int sx, int sy,
                  float uv_per_m, const float uv0[2]) {
    if (sx < 1) sx = 1;
    if (sy < 1) sy = 1;
    float lu = rn_len3(eu) * uv_per_m, lv = rn_len3(ev) * uv_per_m;
    float u0 = uv0 ? uv0[0] : 0.0f, v0 = uv0 ? uv0[1] : 0.0f;
    float n[3], t[4];
    rn_cross3(eu, ev, n);
    rn_norm3(n);
    rn_tangent_from(n, eu, ev, t);
    if (!rn_sb_reserve(b, (uint32_t)((sx + 1) * (sy + 1)), (uint32_t)(sx * sy * 6))) return;
    uint32_t base = UINT32_MAX;
    for (int j = 0; j <= sy; j++)
        for (int i = 0; i <= sx; i++) {
            float a = (float)i / (float)sx, c = (float)j / (float)sy, p[3];
            for (int k = 0; k < 3; k++) p[k] = o[k] + eu[k] * a + ev[k] * c;
            rn_vertex v = mkv(p, n, t, u0 + lu * a, v0 + lv * c);
            uint32_t id = rn_sb_vertex(b, &v);
            if (base == UINT32_MAX) base = id;
        }
    for (int j = 0; j < sy; j++)
        for (int i = 0; i < sx; i++) {
            uint32_t a = base + (uint32_t)(j * (sx + 1) + i), c = a + 1, d = a + (uint32_t)(sx + 1),
                     e = d + 1;
            rn_sb_tri(b, a, c, e);
            rn_sb_tri(b, a, e, d);
        }
}

void rn_geom_box(rn_sb *b, const float lo[3], const float hi[3], float uv_per_m, unsigned skip) {
    float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    /* each face: origin, u edge, v edge, chosen so u x v points outward */
    const float f[6][9] = {
        {lo[0], lo[1], lo[2], 0, 0, dz, 0, dy, 0},  /* -x */
        {hi[0], lo[1], hi[2], 0, 0, -dz, 0, dy, 0}, /* +x */
        {lo[0], lo[1], lo[2], dx, 0, 0, 0, 0, dz},  /* -y */
        {lo[0], hi[1], hi[2], dx, 0, 0, 0, 0, -dz}, /* +y */
        {hi[0], lo[1], lo[2], -dx, 0, 0, 0, dy, 0}, /* -z */
        {lo[0], lo[1], hi[2], dx, 0, 0, 0, dy, 0},  /* +z */
    };
    for (int i = 0; i < 6; i++) {
        if (skip & (1u << i)) continue;
        /* world-anchored UVs so neighbouring boxes line up */
        float uv0[2] = {(f[i][0] + f[i][2]) * uv_per_m, f[i][1] * uv_per_m};
        if (i == 2 || i == 3) uv0[1] = f[i][2] * uv_per_m;
        rn_geom_quad(b, f[i], f[i] + 3, f[i] + 6, 1, 1, uv_per_m, uv0);
    }
}

static void basis(const float axis[3], float u[3], float v[3]) {
    float a[3] = {0, 1, 0};
    if (fabsf(axis[1]) > 0.9f) rn_v3set(a, 1, 0, 0);
    rn_cross3(a, axis, u);
    rn_norm3(u);
    rn_cross3(axis, u, v);
}

void rn_geom_cylinder(rn_sb *b, const float a[3], const float c[3], float r, int seg, bool caps) {
    float ax[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, u[3], w[3];
    float len = rn_len3(ax);
    rn_norm3(ax);
    basis(ax, u, w);
    if (!rn_sb_reserve(b, (uint32_t)(seg + 1) * 2, (uint32_t)seg * 6)) return;
    uint32_t base = UINT32_MAX;
    for (int i = 0; i <= seg; i++) {
        float ang = 6.2831853f * (float)i / (float)seg, cs = cosf(ang), sn = sinf(ang);
        float n[3], t[4], p[3];
        for (int k = 0; k < 3; k++) n[k] = u[k] * cs + w[k] * sn;
        float td[3] = {-u[0] * sn + w[0] * cs, -u[1] * sn + w[1] * cs, -u[2] * sn + w[2] * cs};
        rn_tangent_from(n, td, ax, t);
        for (int e = 0; e < 2; e++) {
            const float *q = e ? c : a;
            for (int k = 0; k < 3; k++) p[k] = q[k] + n[k] * r;
            rn_vertex v = mkv(p, n, t, (float)i / (float)seg, e ? len : 0.0f);
            uint32_t id = rn_sb_vertex(b, &v);
            if (base == UINT32_MAX) base = id;
        }
    }
    for (int i = 0; i < seg; i++) {
        uint32_t p0 = base + (uint32_t)i * 2;
        rn_sb_tri(b, p0, p0 + 2, p0 + 3);
        rn_sb_tri(b, p0, p0 + 3, p0 + 1);
    }
    if (!caps) return;
    for (int e = 0; e < 2; e++) {
        const float *q = e ? c : a;
        float n[3] = {e ? ax[0] : -ax[0], e ? ax[1] : -ax[1], e ? ax[2] : -ax[2]}, t[4];
        rn_tangent_from(n, u, NULL, t);
        uint32_t cidx = rn_sb_vertex(
            b, &(rn_vertex){
                   {q[0], q[1], q[2]}, {n[0], n[1], n[2]}, {t[0], t[1], t[2], t[3]}, {0.5f, 0.5f}});
        uint32_t first = UINT32_MAX;
        for (int i = 0; i <= seg; i++) {
            float ang = 6.2831853f * (float)i / (float)seg, cs = cosf(ang), sn = sinf(ang), p[3];
            for (int k = 0; k < 3; k++) p[k] = q[k] + (u[k] * cs + w[k] * sn) * r;
            rn_vertex v = mkv(p, n, t, 0.5f + 0.5f * cs, 0.5f + 0.5f * sn);
            uint32_t id = rn_sb_vertex(b, &v);
            if (first == UINT32_MAX) first = id;
        }
        for (int i = 0; i < seg; i++) {
            if (e) rn_sb_tri(b, cidx, first + (uint32_t)i, first + (uint32_t)i + 1);
            else rn_sb_tri(b, cidx, first + (uint32_t)i + 1, first + (uint32_t)i);
        }
    }
}

void rn_geom_sphere(rn_sb *b, const float c[3], float r, const float axis[3], int seg, int rings) {
    float u[3], w[3];
    basis(axis, u, w);
    if (!rn_sb_reserve(b, (uint32_t)((seg + 1) * (rings + 1)), (uint32_t)(seg * rings * 6))) return;
    uint32_t base = UINT32_MAX;
    for (int j = 0; j <= rings; j++) {
        float th = 3.14159265f * (float)j / (float)rings, st = sinf(th), ct = cosf(th);
        for (int i = 0; i <= seg; i++) {
            float ph = 6.2831853f * (float)i / (float)seg, cp = cosf(ph), sp = sinf(ph);
            float n[3], p[3], t[4], td[3], bh[3];
            for (int k = 0; k < 3; k++) {
                n[k] = axis[k] * ct + (u[k] * cp + w[k] * sp) * st;
                td[k] = -u[k] * sp + w[k] * cp;                       /* d/dphi */
                bh[k] = -axis[k] * st + (u[k] * cp + w[k] * sp) * ct; /* d/dtheta */
                p[k] = c[k] + n[k] * r;
            }
            if (j == 0 || j == rings) rn_tangent_from(n, td, NULL, t);
            else rn_tangent_from(n, td, bh, t);
            rn_vertex v = mkv(p, n, t, (float)i / (float)seg, (float)j / (float)rings);
            uint32_t id = rn_sb_vertex(b, &v);
            if (base == UINT32_MAX) base = id;
        }
    }
    for (int j = 0; j < rings; j++)
        for (int i = 0; i < seg; i++) {
            uint32_t a = base + (uint32_t)(j * (seg + 1) + i), d = a + (uint32_t)(seg + 1);
            if (j != 0) rn_sb_tri(b, a, d, a + 1);
            if (j != rings - 1) rn_sb_tri(b, a + 1, d, d + 1);
        }
}

void rn_geom_icosphere(rn_sb *b, const float c[3], float r, int subdiv) {
    /* subdivided icosahedron, each face split into subdiv^2 triangles, projected to the sphere;
     * vertices are not shared between faces (tiny meshes, simpler). */
    const float g = 1.6180340f;
    const float iv[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                             {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                             {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    const int fi[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                           {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                           {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                           {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    int n = subdiv < 1 ? 1 : subdiv;
    for (int f = 0; f < 20; f++) {
        const float *A = iv[fi[f][0]], *B = iv[fi[f][1]], *C = iv[fi[f][2]];
        uint32_t row_start[65];
        if (n > 63) n = 63;
        if (!rn_sb_reserve(b, (uint32_t)((n + 1) * (n + 2) / 2), (uint32_t)(n * n * 3))) return;
        for (int i = 0; i <= n; i++) {
            for (int j = 0; j <= n - i; j++) {
                float a = (float)i / (float)n, e = (float)j / (float)n, p[3], nn[3], t[4];
                for (int k = 0; k < 3; k++) nn[k] = A[k] + (B[k] - A[k]) * a + (C[k] - A[k]) * e;
                rn_norm3(nn);
                for (int k = 0; k < 3; k++) p[k] = c[k] + nn[k] * r;
                float up[3] = {0, 1, 0}, td[3];
                rn_cross3(up, nn, td);
                rn_tangent_from(nn, td, up, t);
                float uu = 0.5f + atan2f(nn[0], nn[2]) * 0.15915494f,
                      vv = acosf(nn[1]) * 0.31830989f;
                rn_vertex v = mkv(p, nn, t, uu, vv);
                uint32_t id = rn_sb_vertex(b, &v);
                if (j == 0) row_start[i] = id;
            }
        }
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n - i; j++) {
                uint32_t a = row_start[i] + (uint32_t)j, d = row_start[i + 1] + (uint32_t)j;
                rn_sb_tri(b, a, d, a + 1);
                if (j < n - i - 1) rn_sb_tri(b, a + 1, d, d + 1);
            }
    }
}
