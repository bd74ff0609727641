/* rn_scene_bust.c — the character of the demo scene: a sculpted head (signed distance field of
 * smoothly blended ellipsoids and capsules, with carved eye sockets, nostrils and mouth line),
 * separate eyeballs, and a standing figure in a long coat with a stand-up collar and hands in
 * its pockets. Surfaces come from rn_sdf_mesh; the head is the densest mesh of the scene.
 * Head frame: origin at eye level on the head's axis, world (0, 1.63, 0); it faces +z. */
#include <stdio.h>
#include <string.h>

#include "rn_scene_int.h"

#define HEAD_Y 1.63f
#define EYE_X 0.032f
#define EYE_Z 0.072f
#define EYE_R 0.012f

/* ---- SDF toolkit ---- */
static inline float smin(float a, float b, float k) {
    float h = rn_maxf(k - fabsf(a - b), 0.0f) / k;
    return rn_minf(a, b) - h * h * k * 0.25f;
}
static inline float smax(float a, float b, float k) { return -smin(-a, -b, k); }

static float ellipsoid(const float p[3], float cx, float cy, float cz, float rx, float ry,
                       float rz) {
    float x = p[0] - cx, y = p[1] - cy, z = p[2] - cz;
    float k0 = sqrtf(x * x / (rx * rx) + y * y / (ry * ry) + z * z / (rz * rz));
    float k1 = sqrtf(x * x / (rx * rx * rx * rx) + y * y / (ry * ry * ry * ry) +
                     z * z / (rz * rz * rz * rz));
    return k1 > 1e-12f ? k0 * (k0 - 1.0f) / k1 : -rn_minf(rx, rn_minf(ry, rz));
}
static float capsule(const float p[3], const float a[3], const float b[3], float r) {
    float pa[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]},
          ba[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    float t = rn_clampf(rn_dot3(pa, ba) / rn_dot3(ba, ba), 0.0f, 1.0f);
    float d[3] = {pa[0] - ba[0] * t, pa[1] - ba[1] * t, pa[2] - ba[2] * t};
    return rn_len3(d) - r;
}
/* lower bound of a feature's distance from its bounding sphere: lets far features be skipped */
static inline float sphere_lb(const float p[3], float cx, float cy, float cz, float r) {
    float x = p[0] - cx, y = p[1] - cy, z = p[2] - cz;
    return sqrtf(x * x + y * y + z * z) - r;
}

/* Blend a feature in only where it can matter (smin changes nothing when the gap exceeds k). */
#define ADD_ELL(d, k, cx, cy, cz, rx, ry, rz)                                                      \
    do {                                                                                           \
        float r_ = rn_maxf(rx, rn_maxf(ry, rz));                                                   \
        if (sphere_lb(q, cx, cy, cz, r_) < (d) + (k))                                              \
            (d) = smin((d), ellipsoid(q, cx, cy, cz, rx, ry, rz), k);                              \
    } while (0)
#define SUB_ELL(d, k, cx, cy, cz, rx, ry, rz)                                                      \
    do {                                                                                           \
        float r_ = rn_maxf(rx, rn_maxf(ry, rz));                                                   \
        if (sphere_lb(q, cx, cy, cz, r_) < -(d) + (k))                                             \
            (d) = smax((d), -ellipsoid(q, cx, cy, cz, rx, ry, rz), k);                             \
    } while (0)

static float head_sdf(const float pw[3], const void *user) {
    (void)user;
    float q[3] = {pw[0], pw[1] - HEAD_Y, pw[2]};
    float ax = fabsf(q[0]);
    /* cranium and facial mass */
    float d = ellipsoid(q, 0.0f, 0.026f, -0.002f, 0.074f, 0.092f, 0.094f);
    d = smin(d, ellipsoid(q, 0.0f, -0.036f, 0.028f, 0.061f, 0.078f, 0.071f), 0.03f);
    /* neck */
    if (q[1] < 0.0f) {
        float a[3] = {0.0f, -0.075f, -0.022f}, b[3] = {0.0f, -0.32f, -0.03f};
        d = smin(d, capsule(q, a, b, 0.051f), 0.035f);
    }
    /* mirror symmetry: paired features are evaluated at |x| */
    q[0] = ax;
    ADD_ELL(d, 0.02f, 0.0f, -0.079f, 0.028f, 0.054f, 0.036f, 0.062f);   /* jaw */
    ADD_ELL(d, 0.025f, 0.034f, -0.084f, 0.02f, 0.02f, 0.02f, 0.04f);    /* jaw angle */
    ADD_ELL(d, 0.018f, 0.0f, -0.104f, 0.076f, 0.024f, 0.019f, 0.021f);  /* chin */
    ADD_ELL(d, 0.016f, 0.043f, -0.013f, 0.063f, 0.02f, 0.013f, 0.021f); /* cheekbone */
    ADD_ELL(d, 0.02f, 0.0f, -0.062f, 0.074f, 0.034f, 0.028f, 0.028f);   /* muzzle */
    /* brow ridge */
    if (sphere_lb(q, 0.02f, 0.024f, 0.085f, 0.05f) < d + 0.012f) {
        float a[3] = {0.0f, 0.025f, 0.084f}, b[3] = {0.037f, 0.024f, 0.08f};
        d = smin(d, capsule(q, a, b, 0.011f), 0.012f);
    }
    /* eye sockets, then lids around the eyeball */
    SUB_ELL(d, 0.008f, EYE_X, 0.002f, 0.089f, 0.019f, 0.0125f, 0.02f);
    if (sphere_lb(q, EYE_X, 0.0f, EYE_Z, 0.014f) < d + 0.004f) {
        float ex = q[0] - EYE_X, ey = q[1] - 0.0006f - 0.0015f * (ex / 0.012f);
        float lid = sphere_lb(q, EYE_X, 0.0f, EYE_Z, EYE_R + 0.0013f);
        /* almond-shaped opening, cut as an extrusion along z */
        float ox = ex / 0.0125f,
              oy = ey / (0.0052f * (1.0f - 0.35f * ox * ox > 0.2f ? 1.0f - 0.35f * ox * ox : 0.2f));
        float almond = (sqrtf(ox * ox + oy * oy) - 1.0f) * 0.005f;
        lid = smax(lid, -almond, 0.0015f);
        d = smin(d, lid, 0.004f);
    }
    /* nose: bridge, tip, wings, nostrils */
    if (sphere_lb(q, 0.0f, -0.015f, 0.1f, 0.045f) < d + 0.012f) {
        float a[3] = {0.0f, 0.012f, 0.091f}, b[3] = {0.0f, -0.029f, 0.112f};
        d = smin(d, capsule(q, a, b, 0.0072f), 0.011f);
        d = smin(d, sphere_lb(q, 0.0f, -0.0335f, 0.1105f, 0.0105f), 0.007f);
        d = smin(d, ellipsoid(q, 0.0135f, -0.0395f, 0.0975f, 0.0085f, 0.0075f, 0.0085f), 0.006f);
        d = smax(d, -ellipsoid(q, 0.0075f, -0.0445f, 0.1035f, 0.0036f, 0.0024f, 0.0062f), 0.0025f);
        /* philtrum groove */
        d = smax(d, -ellipsoid(q, 0.0f, -0.053f, 0.1035f, 0.0035f, 0.006f, 0.003f), 0.003f);
    }
    /* lips and the line between them */
    if (sphere_lb(q, 0.0f, -0.069f, 0.092f, 0.032f) < d + 0.006f) {
        d = smin(d, ellipsoid(q, 0.0f, -0.0625f, 0.0945f, 0.0235f, 0.0072f, 0.011f), 0.0045f);
        d = smin(d, ellipsoid(q, 0.0f, -0.0757f, 0.092f, 0.0205f, 0.008f, 0.0115f), 0.0045f);
        float line = ellipsoid(q, 0.0f, -0.0688f, 0.1f, 0.0245f, 0.0014f, 0.0155f);
        d = smax(d, -line, 0.0018f);
    }
    /* ears: a flattened disc with a concha carved out and a rim (helix) left standing */
    if (sphere_lb(q, 0.077f, -0.008f, -0.008f, 0.04f) < d + 0.008f) {
        float e[3] = {q[0], q[1], q[2]};
        /* tilt the ear back ~15 degrees about x */
        float c = 0.966f, s = 0.259f, y0 = e[1] + 0.008f, z0 = e[2] + 0.008f;
        e[1] = c * y0 - s * z0 - 0.008f;
        e[2] = s * y0 + c * z0 - 0.008f;
        float ear = ellipsoid(e, 0.077f, -0.008f, -0.012f, 0.011f, 0.031f, 0.019f);
        ear = smax(ear, -ellipsoid(e, 0.087f, -0.006f, -0.010f, 0.007f, 0.022f, 0.013f), 0.002f);
        ear = smax(ear, -ellipsoid(e, 0.0855f, -0.016f, -0.006f, 0.0055f, 0.009f, 0.0065f), 0.002f);
        d = smin(d, ear, 0.005f);
    }
    return d;
}

static void head_uv(const float p[3], const float n[3], float uv[2], float t[4], const void *user) {
    (void)user;
    float x = p[0], z = p[2];
    uv[0] = atan2f(x, z) * 0.15915494f + 0.5f;
    uv[1] = (p[1] - 1.35f) / 0.45f;
    float td[3] = {z, 0.0f, -x}, up[3] = {0, 1, 0};
    if (fabsf(x) + fabsf(z) < 1e-6f) rn_v3set(td, 1, 0, 0);
    rn_tangent_from(n, td, up, t);
}

/* ---- the figure in the coat (world coordinates) ---- */
static float ellipse_cyl(const float p[3], float cx, float cz, float rx, float rz) {
    float x = (p[0] - cx) / rx, z = (p[2] - cz) / rz;
    return (sqrtf(x * x + z * z) - 1.0f) * rn_minf(rx, rz);
}

static float coat_sdf(const float p[3], const void *user) {
    (void)user;
    float q[3] = {fabsf(p[0]), p[1], p[2]};
    /* chest and back */
    float d = ellipsoid(q, 0.0f, 1.17f, -0.03f, 0.185f, 0.30f, 0.125f);
    /* shoulders */
    {
        float a[3] = {0.0f, 1.385f, -0.035f}, b[3] = {0.175f, 1.37f, -0.035f};
        d = smin(d, capsule(q, a, b, 0.066f), 0.07f);
    }
    /* skirt of the coat: elliptic section flaring toward the hem at y = 0.42 */
    {
        float t = rn_clampf((1.05f - q[1]) / 0.63f, 0.0f, 1.0f);
        float skirt = ellipse_cyl(q, 0.0f, -0.03f, 0.19f + 0.035f * t, 0.13f + 0.02f * t);
        skirt = smax(skirt, q[1] - 1.1f, 0.04f);
        skirt = smax(skirt, 0.42f - q[1], 0.01f);
        d = smin(d, skirt, 0.05f);
    }
    /* arms, hands in the pockets */
    {
        float a[3] = {0.205f, 1.36f, -0.035f}, b[3] = {0.235f, 1.08f, -0.045f},
              c[3] = {0.205f, 0.84f, 0.035f};
        float arm = rn_minf(capsule(q, a, b, 0.056f), capsule(q, b, c, 0.05f));
        d = smin(d, arm, 0.02f);
    }
    /* opening for the neck (the stand-up collar around it is its own finer mesh: collar_sdf) */
    {
        float rx = q[0], rz = q[2] + 0.03f, rho = sqrtf(rx * rx + rz * rz);
        float rr = 0.068f + 0.22f * rn_maxf(q[1] - 1.40f, 0.0f);
        d = smax(d, -(rho - (rr - 0.007f)) - 10.0f * rn_maxf(1.36f - q[1], 0.0f), 0.004f);
    }
    /* trousers and shoes below the hem */
    {
        float a[3] = {0.09f, 0.07f, -0.03f}, b[3] = {0.095f, 0.5f, -0.03f};
        d = rn_minf(d, capsule(q, a, b, 0.058f));
        d = smin(d, ellipsoid(q, 0.09f, 0.04f, 0.02f, 0.052f, 0.042f, 0.12f), 0.02f);
        d = smax(d, -q[1] + 0.001f, 0.002f); /* flat soles on the ground */
    }
    return d;
}

/* The stand-up collar: a flared ring around the neck, open at the front, 14 mm thick. At the
 * coat's 12.5 mm cells a wall that thin polygonises into a ragged, leaky surface (both sides fall
 * into one cell), so it is meshed on its own at the head's cell size and intersects the coat. */
static float collar_sdf(const float p[3], const void *user) {
    (void)user;
    float q[3] = {fabsf(p[0]), p[1], p[2]};
    float rx = q[0], rz = q[2] + 0.03f, rho = sqrtf(rx * rx + rz * rz);
    float rr = 0.068f + 0.22f * rn_maxf(q[1] - 1.40f, 0.0f);
    float ring = rn_maxf(fabsf(rho - rr) - 0.007f, fabsf(q[1] - 1.455f) - 0.055f);
    float slot = rn_maxf(q[0] - 0.012f - 0.5f * rn_maxf(q[1] - 1.40f, 0.0f), 0.02f - q[2]);
    return rn_maxf(ring, -slot);
}

/* Shadow stand-ins sit a little inside the real surfaces: a coarser surface that bulged
 * outside its detailed mesh would shadow that mesh's own skin (acne); a few millimetres inside,
 * the outline still matches to within a shadow-map texel. */
static float head_shadow_sdf(const float p[3], const void *user) {
    return head_sdf(p, user) + 0.005f;
}
static float coat_shadow_sdf(const float p[3], const void *user) {
    return coat_sdf(p, user) + 0.012f;
}

static void coat_uv(const float p[3], const float n[3], float uv[2], float t[4], const void *user) {
    (void)user;
    float x = p[0], z = p[2] + 0.03f;
    uv[0] = (atan2f(x, z) * 0.15915494f + 0.5f) * 1.2f;
    uv[1] = -p[1];
    float td[3] = {z, 0.0f, -x}, down[3] = {0, -1, 0};
    if (fabsf(x) + fabsf(z) < 1e-6f) rn_v3set(td, 1, 0, 0);
    rn_tangent_from(n, td, down, t);
}

/* One mesh polygonised from d. */
static uint32_t sdf_mesh(rn_sb *b, const rn_sdf_desc *d, const char *name, uint32_t material,
                         bool cast_shadow) {
    rn_sb_mesh_begin(b);
    rn_sdf_mesh(b, d);
    return rn_sb_mesh_end(b, name, material, cast_shadow);
}

/* Levels of detail of an SDF surface: polygonised again at twice the cell, `levels` times (no
 * coarser than its thinnest part: the 14 mm collar ring at 17 mm cells fell apart and showed
 * the lit neck through it).
 * A surface net's triangle edge is about its cell, and so is the smallest relief it keeps; a
 * level's detail is its cell times `relief`: 1 for smooth surfaces, more for one whose small
 * features shade the pixels they fall in (the face: nostrils, lips and eye sockets dropped at
 * half a pixel still changed its few pixels by up to 200/255 at the street preset's 17 m,
 * where the head spans 12 pixels and all its 31k triangles only cost rasterisation). */
static uint32_t sdf_mesh_lod(rn_sb *b, const rn_sdf_desc *d, const char *name, uint32_t material,
                             bool cast_shadow, int levels, float relief) {
    uint32_t i = sdf_mesh(b, d, name, material, cast_shadow);
    rn_sdf_desc c = *d;
    for (int l = 1; l <= levels && i != UINT32_MAX; l++) {
        c.cell = d->cell * (float)(1 << l);
        char lod_name[32];
        snprintf(lod_name, sizeof lod_name, "%.24s_lod%d", name, l);
        uint32_t j = sdf_mesh(b, &c, lod_name, material, false);
        if (j == UINT32_MAX || !rn_sb_mesh_lod(b, i, d->cell * relief, j, c.cell * relief)) break;
    }
    return i;
}

/* A coarse shadow-only stand-in of d's surface: `sdf` (a little inside it) at `cell`. */
static void shadow_stand_in(rn_sb *b, const rn_sdf_desc *d, rn_sdf_fn sdf, float cell,
                            const char *name, uint32_t material) {
    rn_sdf_desc s = *d;
    s.sdf = sdf;
    s.cell = cell;
    uint32_t i = sdf_mesh(b, &s, name, material, true);
    if (i != UINT32_MAX) b->s->meshes[i].shadow_only = true;
}

void rn_scene_bust(rn_sb *b, const rn_tex_ids *t) {
    rn_material skin;
    memset(&skin, 0, sizeof skin);
    snprintf(skin.name, sizeof skin.name, "skin");
    skin.flags = RN_MAT_SKIN;
    rn_v3set(skin.albedo, 1, 1, 1);
    rn_v3set(skin.spec_color, 0.028f, 0.028f, 0.028f);
    skin.spec_power = 40.0f;
    rn_v3set(skin.sss_color, 0.8f, 0.3f, 0.2f);
    skin.sss_radius_m = 0.012f;
    skin.uv_scale = 1.0f;
    skin.albedo_tex = t->skin_alb;
    skin.normal_tex = t->skin_nrm;
    skin.emissive_tex = RN_TEX_NONE;
    uint32_t m_skin = rn_sb_material(b, &skin);

    rn_material eye = skin;
    snprintf(eye.name, sizeof eye.name, "eye");
    eye.flags = RN_MAT_EYE;
    rn_v3set(eye.spec_color, 0.025f, 0.025f, 0.025f);
    eye.spec_power = 2048.0f;
    eye.wetness = 1.0f;
    rn_v3set(eye.sss_color, 0.9f, 0.4f, 0.35f);
    eye.sss_radius_m = 0.002f;
    eye.albedo_tex = t->iris_alb;
    eye.normal_tex = RN_TEX_NONE;
    uint32_t m_eye = rn_sb_material(b, &eye);

    rn_material coat = skin;
    snprintf(coat.name, sizeof coat.name, "coat_wool");
    coat.flags = 0;
    rn_v3set(coat.spec_color, 0.02f, 0.02f, 0.02f);
    coat.spec_power = 6.0f;
    rn_v3set(coat.sss_color, 0, 0, 0);
    coat.sss_radius_m = 0.0f;
    coat.uv_scale = 4.0f;
    coat.albedo_tex = t->coat_alb;
    coat.normal_tex = t->coat_nrm;
    uint32_t m_coat = rn_sb_material(b, &coat);

    rn_sdf_desc hd = {.sdf = head_sdf,
                      .uv = head_uv,
                      .user = NULL,
                      .lo = {-0.105f, 1.325f, -0.12f},
                      .hi = {0.105f, 1.765f, 0.14f},
                      .cell = 0.0042f,
                      .u_wrap = 1.0f};
    sdf_mesh_lod(b, &hd, "head", m_skin, false, 4, 2.0f);
    /* shadow stand-in of the head: the same surface at 2.5x the cell */
    shadow_stand_in(b, &hd, head_shadow_sdf, 0.0105f, "head_shadow", m_skin);

    for (int s = -1; s <= 1; s += 2) {
        float c[3] = {(float)s * EYE_X, HEAD_Y, EYE_Z};
        /* gaze: forward, converging on a point ~1 m ahead */
        float g[3] = {-c[0], 0.0f, 1.0f - EYE_Z};
        rn_norm3(g);
        const char *name = s < 0 ? "eye_r" : "eye_l";
        uint32_t eye_mesh = UINT32_MAX;
        for (int l = 0; l < 3; l++) { /* 40 x 28 segments, then coarser levels of detail */
            int seg = 40 >> l, rings = 28 >> l;
            char lod_name[32];
            snprintf(lod_name, sizeof lod_name, l ? "%s_lod%d" : "%s", name, l);
            rn_sb_mesh_begin(b);
            rn_geom_sphere(b, c, EYE_R, g, seg, rings);
            uint32_t m = rn_sb_mesh_end(b, lod_name, m_eye, l == 0);
            float detail = 2.0f * (float)M_PI * EYE_R / (float)seg;
            if (l == 0) eye_mesh = m;
            else if (m == UINT32_MAX ||
                     !rn_sb_mesh_lod(b, eye_mesh, 2.0f * (float)M_PI * EYE_R / 40.0f, m, detail))
                break;
        }
    }

    rn_sdf_desc cd = {.sdf = coat_sdf,
                      .uv = coat_uv,
                      .user = NULL,
                      .lo = {-0.33f, -0.01f, -0.23f},
                      .hi = {0.33f, 1.53f, 0.21f},
                      .cell = 0.0125f,
                      .u_wrap = 1.2f};
    sdf_mesh_lod(b, &cd, "coat", m_coat, false, 3, 1.0f);
    rn_sdf_desc cl = {.sdf = collar_sdf,
                      .uv = coat_uv,
                      .user = NULL,
                      .lo = {-0.11f, 1.39f, -0.14f},
                      .hi = {0.11f, 1.52f, 0.08f},
                      .cell = 0.0042f,
                      .u_wrap = 1.2f};
    sdf_mesh_lod(b, &cl, "collar", m_coat, true, 1, 1.0f);
    shadow_stand_in(b, &cd, coat_shadow_sdf, 0.03f, "coat_shadow", m_coat);
}
