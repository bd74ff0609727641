/* test_render_planar.c — the planar reflection of the ground plane (planar_reflections,
 * pass_planar.c, reflections.glsl refl_planar), on scene=mirror (a mirror-flat ground at y = 0,
 * emissive quads standing on it, a wall hiding the left one) and on the street:
 *   - a quad's reflection lies where its mirror image about y = 0 projects, with the quad's
 *     radiance (F0 = 1, the highest power: a mirror), and nowhere else; the quad the wall hides
 *     stays hidden in the mirror; with the effect off the same place is black
 *   - toggling the effect changes only ground pixels (the EXR's depth and normals say which)
 *   - the image is cached: a change of the lens, the exposure or effects after lighting renders
 *     none (rn_frame.planar_renders), a change of the camera, time, size or ibl renders one,
 *     a cached frame equals the same frame rendered afresh, a sub-frame sequence renders one, a
 *     debug view that culls the lighting leaves the cache as it was
 *   - the mirrored draw's culling draws fewer triangles and changes nothing it should not
 *   - dynamic reflection shadows (pass_dyn_refl_shadow.c): the character's mirror image darkens
 *     the ground's reflection only there (planar off); with the planar reflection on they leave
 *     it (the character is in its image) and darken only the lights' reflections; cached alike;
 *     none without dynamic objects.
 * EXR frames (linear radiance, depth, normals) with dof off, so nothing spreads a change. */
#include "rt_common.h"
#include "renderer/scene/rn_scene.h"

#define W 320
#define H 180

/* ---- world positions of pixels from the EXR depth ---- */

/* Gauss-Jordan inverse of a 4x4 (row-major, the frame's row-vector convention); false if
 * singular. */
static bool inv4(const float m[16], double out[16]) {
    double a[4][8];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 8; j++) a[i][j] = j < 4 ? m[i * 4 + j] : (j - 4 == i);
    for (int c = 0; c < 4; c++) {
        int piv = c;
        for (int i = c + 1; i < 4; i++)
            if (fabs(a[i][c]) > fabs(a[piv][c])) piv = i;
        if (fabs(a[piv][c]) < 1e-12) return false;
        for (int j = 0; j < 8; j++) {
            double t = a[c][j];
            a[c][j] = a[piv][j];
            a[piv][j] = t;
        }
        double d = a[c][c];
        for (int j = 0; j < 8; j++) a[c][j] /= d;
        for (int i = 0; i < 4; i++) {
            if (i == c) continue;
            double k = a[i][c];
            for (int j = 0; j < 8; j++) a[i][j] -= k * a[c][j];
        }
    }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) out[i * 4 + j] = a[i][4 + j];
    return true;
}

/* The world point of NDC (nx, ny, z) through the inverse of world_to_ndc. */
static void unproject(const double inv[16], double nx, double ny, double z, double out[3]) {
    const double c[4] = {nx, ny, z, 1.0};
    double p[4];
    for (int j = 0; j < 4; j++)
        p[j] =
            c[0] * inv[0 * 4 + j] + c[1] * inv[1 * 4 + j] + c[2] * inv[2 * 4 + j] + inv[3 * 4 + j];
    for (int k = 0; k < 3; k++) out[k] = p[k] / p[3];
}

/* The world position pixel (x, y) of an EXR frame shows: on its ray, at the depth layer's
 * camera-space depth (view distance is affine along the ray). False for the sky. */
static bool pixel_world(const rn_frame *f, const double inv[16], int x, int y, double out[3]) {
    double d = f->depth[(size_t)y * f->width + x];
    if (!isfinite(d)) return false;
    double nx = (x + 0.5) / f->width * 2.0 - 1.0, ny = (y + 0.5) / f->height * 2.0 - 1.0;
    double a[3], b[3], wa, wb, px, py;
    /* two points some metres out (reverse Z: NDC depth = near / distance), not at the near
     * plane, from which float rounding would be extrapolated tenfold to the far road */
    unproject(inv, nx, ny, 1e-2, a);
    unproject(inv, nx, ny, 2e-3, b);
    if (!rt_project(f, a, &px, &py, &wa) || !rt_project(f, b, &px, &py, &wb) || wa == wb)
        return false;
    double t = (d - wa) / (wb - wa);
    for (int k = 0; k < 3; k++) out[k] = a[k] + (b[k] - a[k]) * t;
    return true;
}

/* Per pixel: 1 where it shows the ground plane (facing up, within 2 cm of y = 0 plus 5 mm per
 * metre away: at 4x the depth layer is a pixel's nearest sample, and on the far road at a
 * grazing angle one pixel spans metres of depth, which puts its nearest sample ~0.1 m above the
 * plane at 50 m), dilated by one pixel (an MSAA edge pixel mixes the ground's samples with
 * another surface's). */
static uint8_t *ground_mask(const rn_frame *f) {
    double inv[16];
    size_t n = (size_t)f->width * f->height;
    uint8_t *g = calloc(n, 1), *d = calloc(n, 1);
    if (!g || !d || !inv4(f->world_to_ndc, inv)) {
        free(g);
        free(d);
        return NULL;
    }
    for (int y = 0; y < f->height; y++)
        for (int x = 0; x < f->width; x++) {
            double p[3];
            size_t i = (size_t)y * f->width + x;
            if (!pixel_world(f, inv, x, y, p) || !(f->normal[i * 3 + 1] > 0.7f)) continue;
            double dist = sqrt((p[0] - f->cam_pos[0]) * (p[0] - f->cam_pos[0]) +
                               (p[1] - f->cam_pos[1]) * (p[1] - f->cam_pos[1]) +
                               (p[2] - f->cam_pos[2]) * (p[2] - f->cam_pos[2]));
            g[i] = fabs(p[1]) < 0.02 + 0.005 * dist;
        }
    for (int y = 0; y < f->height; y++)
        for (int x = 0; x < f->width; x++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < f->width && yy < f->height &&
                        g[(size_t)yy * f->width + xx])
                        d[(size_t)y * f->width + x] = 1;
                }
    free(g);
    return d;
}

/* ---- the mirror scene's quads ---- */

/* The pixel rectangle the quad i's image covers (mirrored: its reflection about y = 0), shrunk
 * by `inset` pixels. */
static void quad_rect(const rn_frame *f, const rn_mirror_geom *g, int i, bool mirrored, int inset,
                      int r[4]) {
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (int c = 0; c < 4; c++) {
        double p[3] = {(c & 1) ? g->quad_hi[i][0] : g->quad_lo[i][0],
                       (c & 2) ? g->quad_hi[i][1] : g->quad_lo[i][1], g->quad_lo[i][2]};
        if (mirrored) p[1] = -p[1];
        double px, py;
        if (!rt_project(f, p, &px, &py, NULL)) continue;
        x0 = fmin(x0, px), y0 = fmin(y0, py), x1 = fmax(x1, px), y1 = fmax(y1, py);
    }
    r[0] = (int)ceil(x0) + inset, r[1] = (int)ceil(y0) + inset;
    r[2] = (int)floor(x1) - inset, r[3] = (int)floor(y1) - inset;
}

/* Mean radiance over rect r (x0, y0, x1, y1 exclusive); false if empty or off the image. */
static bool rect_mean(const rn_frame *f, const int r[4], double out[3]) {
    if (r[0] < 0 || r[1] < 0 || r[2] > f->width || r[3] > f->height || r[2] <= r[0] || r[3] <= r[1])
        return false;
    double s[3] = {0, 0, 0};
    for (int y = r[1]; y < r[3]; y++)
        for (int x = r[0]; x < r[2]; x++)
            for (int c = 0; c < 3; c++) s[c] += f->hdr[((size_t)y * f->width + x) * 4 + c];
    double n = (double)(r[2] - r[0]) * (r[3] - r[1]);
    for (int c = 0; c < 3; c++) out[c] = s[c] / n;
    return true;
}

static const char *const mirror_q =
    "scene=mirror&preset=street&width=320&height=180&format=exr&effects=-dof,-billboard_"
    "reflections";

static void test_quad_reflected_at_mirror_image(void) {
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    rn_frame on, off;
    if (!rt_render_q(&on, NULL, "%s", mirror_q)) return;
    if (!rt_render_q(&off, NULL, "%s,-planar_reflections", mirror_q)) {
        rn_frame_release(&on);
        return;
    }
    for (int i = 1; i < RN_MIRROR_QUADS; i++) { /* 0 is behind the wall */
        int direct[4], refl[4];
        quad_rect(&on, &g, i, false, 2, direct);
        quad_rect(&on, &g, i, true, 2, refl);
        double md[3], mr[3], mo[3];
        NC_CHECKF(rect_mean(&on, direct, md) && rect_mean(&on, refl, mr) &&
                      rect_mean(&off, refl, mo),
                  "quad %d: rects (%d,%d)-(%d,%d), reflected (%d,%d)-(%d,%d) not in the image", i,
                  direct[0], direct[1], direct[2], direct[3], refl[0], refl[1], refl[2], refl[3]);
        for (int c = 0; c < 3; c++) {
            double L = g.quad_radiance[i][c];
            /* the quad itself, then its reflection: a mirror (F0 1) shows the same radiance */
            NC_CHECKF(fabs(md[c] - L) <= 0.02 * L + 0.05, "quad %d ch %d: direct %.3f, expect %.3f",
                      i, c, md[c], L);
            NC_CHECKF(fabs(mr[c] - L) <= 0.05 * L + 0.1,
                      "quad %d ch %d: reflection %.3f, expect the quad's %.3f", i, c, mr[c], L);
            NC_CHECKF(mo[c] <= 0.02 * RN_MIRROR_RADIANCE,
                      "quad %d ch %d: %.3f with planar reflections off (expect ~0)", i, c, mo[c]);
        }
        fprintf(stderr,
                "  quad %d: radiance %.2f %.2f %.2f, direct %.2f %.2f %.2f, reflected "
                "%.2f %.2f %.2f (off: %.3f)\n",
                i, g.quad_radiance[i][0], g.quad_radiance[i][1], g.quad_radiance[i][2], md[0],
                md[1], md[2], mr[0], mr[1], mr[2], mo[1]);
    }
    /* the ground between the two reflections, and below each (as far again as it is tall),
     * past a 3-pixel edge, shows none of them */
    int r1[4], r2[4];
    quad_rect(&on, &g, 1, true, 0, r1);
    quad_rect(&on, &g, 2, true, 0, r2);
    const int beside[3][4] = {{r1[2] + 3, r1[1], r2[0] - 3, r1[3]},
                              {r1[0], r1[3] + 3, r1[2], 2 * r1[3] - r1[1]},
                              {r2[0], r2[3] + 3, r2[2], 2 * r2[3] - r2[1]}};
    for (int k = 0; k < 3; k++) {
        double mb[3];
        NC_CHECKF(rect_mean(&on, beside[k], mb), "rect %d (%d,%d)-(%d,%d) not in the image", k,
                  beside[k][0], beside[k][1], beside[k][2], beside[k][3]);
        double peak = fmax(mb[0], fmax(mb[1], mb[2]));
        NC_CHECKF(peak <= 0.02 * RN_MIRROR_RADIANCE, "%.3f on the ground %s", peak,
                  k ? "below a reflection" : "between the reflections");
    }
    /* the left quad: the wall stands before it, in the mirror too */
    int refl0[4];
    quad_rect(&on, &g, 0, true, 2, refl0);
    double m0[3];
    NC_CHECK(rect_mean(&on, refl0, m0));
    NC_CHECKF(m0[0] <= 0.05 * g.quad_radiance[0][0],
              "the hidden quad's reflection: red %.3f (quad %.3f)", m0[0], g.quad_radiance[0][0]);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* The equality of the two techniques: on the mirror scene's roughness-0, F0-1 ground the
 * billboard reflection of a quad (planar off) and its planar reflection (billboards off) are the
 * same image within 2/255 over the quad's reflection (a fixed exposure: both frames tonemapped
 * alike). The quad behind the wall is in neither: the wall hides it from the mirrored camera and
 * the distance field shadows its billboard. */
static void test_billboard_equals_planar(void) {
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    const char *q = "scene=mirror&preset=street&width=320&height=180&ev100=5&effects=-dof";
    rn_frame pl, bb;
    if (!rt_render_q(&pl, NULL, "%s,-billboard_reflections", q)) return;
    if (!rt_render_q(&bb, NULL, "%s,-planar_reflections", q)) {
        rn_frame_release(&pl);
        return;
    }
    for (int i = 0; i < RN_MIRROR_QUADS; i++) {
        int r[4];
        quad_rect(&pl, &g, i, true, 2, r);
        bool in = r[0] >= 0 && r[1] >= 0 && r[2] <= pl.width && r[3] <= pl.height &&
                  r[2] - r[0] >= 8 && r[3] - r[1] >= 4;
        NC_CHECKF(in, "quad %d: reflected rect (%d,%d)-(%d,%d) not in the image", i, r[0], r[1],
                  r[2], r[3]);
        if (!in) continue;
        int worst = 0;
        long n = 0;
        double sum_pl = 0, sum_bb = 0;
        for (int y = r[1]; y < r[3]; y++)
            for (int x = r[0]; x < r[2]; x++) {
                size_t o = ((size_t)y * pl.width + x) * 4;
                for (int c = 0; c < 3; c++) {
                    int dd = abs((int)pl.rgba8[o + c] - (int)bb.rgba8[o + c]);
                    worst = dd > worst ? dd : worst;
                    sum_pl += pl.rgba8[o + c], sum_bb += bb.rgba8[o + c];
                }
                n++;
            }
        fprintf(stderr,
                "  quad %d reflected: %ld px, mean code planar %.1f, billboard %.1f, worst "
                "difference %d/255\n",
                i, n, sum_pl / (3.0 * n), sum_bb / (3.0 * n), worst);
        NC_CHECKF(worst <= 2, "quad %d: billboard and planar reflections differ by %d/255", i,
                  worst);
        /* the open quads are bright in both (not two black images) */
        if (i > 0) NC_CHECKF(sum_pl / (3.0 * n) > 40.0, "quad %d: reflection too dark", i);
    }
    rn_frame_release(&pl);
    rn_frame_release(&bb);
}

/* Pixels that differ between the effect on and off must be ground pixels; at least min_changed
 * must differ. At 1x that is exact. At 4x an edge pixel can hold a sample or two of the ground
 * behind a thin gap (between the character's arm and body) while its depth layer, the nearest
 * sample, and all its neighbours' show the nearer surface: there at most one changed pixel in
 * 500 may lie off the ground. */
static void check_only_ground(const char *q, long min_changed) {
    rn_frame on, off;
    if (!rt_render_q(&on, NULL, "%s", q)) return;
    if (!rt_render_q(&off, NULL, "%s,-planar_reflections", q)) {
        rn_frame_release(&on);
        return;
    }
    bool ms = off.samples > 1;
    uint8_t *ground = ground_mask(&off);
    NC_REQUIRE(ground);
    long changed = 0, outside = 0, grounds = 0;
    size_t n = (size_t)W * H;
    for (size_t i = 0; i < n; i++) {
        grounds += ground[i];
        bool diff = false;
        for (int c = 0; c < 3; c++) {
            float a = on.hdr[i * 4 + c], b = off.hdr[i * 4 + c];
            diff |= fabsf(a - b) > 1e-4f + 1e-3f * fabsf(b);
        }
        if (!diff) continue;
        changed++;
        if (ground[i]) continue;
        if (outside < 5) {
            double inv[16], wp[3] = {0, 0, 0};
            bool hit = inv4(off.world_to_ndc, inv) &&
                       pixel_world(&off, inv, (int)(i % W), (int)(i / W), wp);
            fprintf(stderr,
                    "  changed off the ground: pixel %zu,%zu (%s %.3f %.3f %.3f, n.y %.2f)\n",
                    i % W, i / W, hit ? "at" : "sky", wp[0], wp[1], wp[2], off.normal[i * 3 + 1]);
        }
        outside++;
    }
    fprintf(stderr, "  %s: %ld ground pixels, %ld changed, %ld of them off the ground\n", q,
            grounds, changed, outside);
    NC_CHECKF(outside <= (ms ? changed / 500 : 0), "%ld pixels off the ground changed (%s)",
              outside, ms ? "4x" : "1x");
    NC_CHECKF(changed >= min_changed, "only %ld of %ld ground pixels changed (expect %ld)", changed,
              grounds, min_changed);
    free(ground);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

static void test_toggle_changes_only_ground(void) {
    /* the mirror: where the quads are reflected (the sky is black); the street: most of it; at
     * 1x every pixel is one surface's, so there the check is exact */
    static const char *const qs[] = {
        "scene=mirror&preset=street", "scene=street&preset=puddle", "scene=street&preset=street",
        "scene=street&preset=puddle&effects=-msaa", "scene=street&preset=street&effects=-msaa"};
    static const long min_changed[] = {500, 10000, 5000, 10000, 5000};
    for (int k = 0; k < 5; k++) {
        char q[256];
        snprintf(q, sizeof q, "width=%d&height=%d&format=exr&%s%s-dof", W, H, qs[k],
                 strstr(qs[k], "effects=") ? "," : "&effects=");
        /* billboard reflections off: with the planar reflection off they would show the quads
         * and windows on the ground in its place (render.billboards measures them) */
        strncat(q, ",-billboard_reflections", sizeof q - strlen(q) - 1);
        check_only_ground(q, min_changed[k]);
    }
}

/* Render q (8-bit) and return how many planar images it rendered; -1 on failure. */
static int renders(const char *q, rn_frame *keep) {
    rn_frame f;
    if (keep) memset(keep, 0, sizeof *keep);
    if (!rt_render_q(&f, NULL, "%s", q)) return -1;
    int n = (int)f.planar_renders;
    if (keep) *keep = f;
    else rn_frame_release(&f);
    return n;
}

#define BASE "scene=mirror&preset=street&width=160&height=90"

static void test_cache_lens_only(void) {
    renders(BASE, NULL);
    NC_CHECKF(renders(BASE, NULL) == 0, "the same frame again rendered the planar image");
    /* the lens, the exposure, the effects after lighting: nothing to re-render */
    static const char *const same[] = {
        BASE "&focus=4",    BASE "&fstop=8",    BASE "&bokeh=circle",
        BASE "&ev100=3",    BASE "&ev100=auto", BASE "&effects=-dof,-tonemap",
        BASE "&format=exr",
    };
    for (size_t i = 0; i < sizeof same / sizeof same[0]; i++)
        NC_CHECKF(renders(same[i], NULL) == 0, "%s rendered the planar image", same[i]);
    /* what the reflected image depends on: one render each */
    static const char *const moved[] = {
        BASE "&cam_pos=0.1,2,2",
        BASE "&cam_pos=0.1,2,2&cam_target=0,0.4,-8",
        BASE "&fov=40",
        BASE "&time=1",
        BASE "&effects=-ibl",
        "scene=mirror&preset=street&width=162&height=90",
        "scene=mirror&preset=puddle&width=160&height=90",
    };
    for (size_t i = 0; i < sizeof moved / sizeof moved[0]; i++)
        NC_CHECKF(renders(moved[i], NULL) == 1, "%s did not render the planar image once",
                  moved[i]);
    /* off: none */
    NC_CHECK(renders(BASE "&cam_pos=0.2,2,2&effects=-planar_reflections", NULL) == 0);
    /* a sequence of sub-frames renders it once */
    NC_CHECK(renders(BASE "&cam_pos=0.3,2,2&accumulate=3", NULL) == 1);
    /* a view that culls the lighting renders nothing and keeps nothing: the final frame with
     * that camera renders it */
    NC_CHECK(renders(BASE "&cam_pos=0.4,2,2&view=albedo", NULL) == 0);
    NC_CHECK(renders(BASE "&cam_pos=0.4,2,2", NULL) == 1);
    /* a frame with the cached image equals the same frame rendered afresh */
    rn_frame cached, fresh;
    NC_CHECK(renders(BASE "&cam_pos=0.5,2,2", NULL) == 1);
    if (renders(BASE "&cam_pos=0.5,2,2&focus=3", &cached) != 0) {
        NC_CHECKF(false, "the focus change rendered the planar image");
        rn_frame_release(&cached);
        return;
    }
    rn_renderer_drop_caches(rt_r, false);
    if (renders(BASE "&cam_pos=0.5,2,2&focus=3", &fresh) == 1) {
        NC_CHECKF(rt_same_rgba(&cached, &fresh),
                  "the cached reflection's frame differs from the one rendered afresh");
        rn_frame_release(&fresh);
    } else NC_CHECKF(false, "after drop_caches the planar image was not rendered");
    rn_frame_release(&cached);
}

/* The mirrored draw's CPU culling (meshes and clusters outside the mirrored frustum, below the
 * plane, facing away from the mirrored eye) draws fewer triangles and drops nothing the
 * reflection shows: the street frames with culling on and off agree within render.cull's
 * tolerance (8 of 255 in at most 1% of the pixels, which G-buffer culling also spends). */
static void test_cull_keeps_reflection(void) {
    static const char *const qs[] = {"scene=street&preset=street&width=320&height=180",
                                     "scene=street&preset=puddle&width=320&height=180"};
    for (int k = 0; k < 2; k++) {
        rn_frame on, off;
        rn_renderer_drop_caches(rt_r, false);
        rn_renderer_set_mesh_cull(rt_r, true);
        bool ok = rt_render_q(&on, NULL, "%s", qs[k]);
        rn_renderer_drop_caches(rt_r, false);
        rn_renderer_set_mesh_cull(rt_r, false);
        ok = ok && rt_render_q(&off, NULL, "%s", qs[k]);
        rn_renderer_set_mesh_cull(rt_r, true);
        rn_renderer_drop_caches(rt_r, false);
        if (!ok) return;
        nc_img_diff d = nc_image_compare(on.rgba8, off.rgba8, W, H, 8);
        fprintf(stderr, "  %s: planar triangles %llu culled / %llu unculled; %.3f%% beyond 8\n",
                qs[k], (unsigned long long)on.planar_triangles,
                (unsigned long long)off.planar_triangles, 100.0 * d.fail_fraction);
        NC_CHECKF(on.planar_renders == 1 && off.planar_renders == 1, "renders %u, %u",
                  on.planar_renders, off.planar_renders);
        NC_CHECKF(off.planar_triangles > 0 && on.planar_triangles < off.planar_triangles * 8 / 10,
                  "culling drew %llu of %llu mirrored triangles",
                  (unsigned long long)on.planar_triangles,
                  (unsigned long long)off.planar_triangles);
        NC_CHECKF(d.fail_fraction <= 0.01, "%.3f%% of pixels differ by more than 8",
                  100.0 * d.fail_fraction);
        rn_frame_release(&on);
        rn_frame_release(&off);
    }
}

/* ---- dynamic reflection shadows (pass_dyn_refl_shadow.c) ---- */

/* The pixel box the dynamic meshes' mirror image (about y = 0) covers in frame f. */
static bool dynamic_mirror_box(const rn_frame *f, double box[4]) {
    rn_scene sc;
    if (rn_scene_build(NC_SCENE_STREET, &sc) != RN_OK) return false;
    box[0] = box[1] = 1e9, box[2] = box[3] = -1e9;
    bool any = false;
    for (uint32_t i = 0; i < sc.mesh_count; i++) {
        const rn_mesh *m = &sc.meshes[i];
        if (!m->dynamic) continue;
        for (int c = 0; c < 8; c++) {
            double p[3] = {(c & 1) ? m->bounds_max[0] : m->bounds_min[0],
                           -((c & 2) ? m->bounds_max[1] : m->bounds_min[1]),
                           (c & 4) ? m->bounds_max[2] : m->bounds_min[2]};
            double x, y;
            if (!rt_project(f, p, &x, &y, NULL)) continue;
            any = true;
            box[0] = fmin(box[0], x), box[1] = fmin(box[1], y);
            box[2] = fmax(box[2], x), box[3] = fmax(box[3], y);
        }
    }
    rn_scene_free(&sc);
    return any;
}

/* With the planar reflection off, the ground's fill is the sky: the character's mirror image
 * must darken it (its reflection shadow), only there, only on the ground, never brighten. At
 * 1x, so every pixel is one surface's. */
static void test_dynamic_shadow_darkens_under_character(void) {
    const char *q =
        "scene=street&preset=puddle&width=320&height=180&format=exr&effects=-dof,-msaa,-"
        "planar_reflections,-billboard_reflections";
    rn_frame on, off;
    if (!rt_render_q(&on, NULL, "%s", q)) return;
    if (!rt_render_q(&off, NULL, "%s,-reflection_shadows", q)) {
        rn_frame_release(&on);
        return;
    }
    NC_CHECKF(on.dyn_refl_shadow_renders == 1 && off.dyn_refl_shadow_renders == 0,
              "mask renders %u on, %u off", on.dyn_refl_shadow_renders,
              off.dyn_refl_shadow_renders);
    double box[4];
    NC_REQUIRE(dynamic_mirror_box(&off, box));
    /* the blur reaches past the mirror image's box by a share of its size */
    double mx = 0.25 * (box[2] - box[0]) + 2, my = 0.25 * (box[3] - box[1]) + 2;
    uint8_t *ground = ground_mask(&off);
    NC_REQUIRE(ground);
    long changed = 0, off_ground = 0, brighter = 0, outside_box = 0;
    double dark = 0, before = 0, max_drop = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            size_t i = (size_t)y * W + x;
            bool diff = false, up = false;
            for (int c = 0; c < 3; c++) {
                float a = on.hdr[i * 4 + c], b = off.hdr[i * 4 + c];
                diff |= fabsf(a - b) > 1e-5f + 1e-3f * fabsf(b);
                up |= a > b + 1e-5f + 1e-3f * fabsf(b);
            }
            if (!diff) continue;
            changed++;
            off_ground += !ground[i];
            brighter += up;
            outside_box += x < box[0] - mx || x > box[2] + mx || y < box[1] - my || y > box[3] + my;
            dark += on.hdr[i * 4 + 1], before += off.hdr[i * 4 + 1];
            if (off.hdr[i * 4 + 1] > 1e-4f)
                max_drop = fmax(max_drop, 1.0 - on.hdr[i * 4 + 1] / off.hdr[i * 4 + 1]);
        }
    fprintf(stderr,
            "  mirror box (%.0f,%.0f)-(%.0f,%.0f): %ld pixels changed (green %.3f -> %.3f), %ld "
            "off the ground, %ld brighter, %ld outside the box; the darkest lost %.0f%%\n",
            box[0], box[1], box[2], box[3], changed, before, dark, off_ground, brighter,
            outside_box, 100.0 * max_drop);
    NC_CHECKF(changed >= 200, "only %ld pixels darkened", changed);
    NC_CHECK(off_ground == 0 && brighter == 0 && outside_box == 0);
    NC_CHECKF(dark < before, "the shadowed pixels' sum %.3f, %.3f without", dark, before);
    NC_CHECKF(max_drop > 0.3, "the most shadowed pixel lost only %.0f%%", 100.0 * max_drop);
    free(ground);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* With the planar reflection on, the ground's reflection already shows the character: the mask
 * must not darken it again, only the lights' specular reflections there (lighting_body.glsl).
 * Per pixel, what the toggle takes away with the planar reflection on (the lights' share) is
 * then at most what it takes with it off (the lights' and the sky fill's); darkening the planar
 * image, brighter than the sky, would take more. */
static void test_dynamic_shadow_not_on_planar(void) {
    const char *q = "scene=street&preset=puddle&width=320&height=180&format=exr&effects=-dof,-msaa,"
                    "-billboard_reflections";
    rn_frame f[4]; /* planar off: shadows on, off; planar on: shadows on, off */
    static const char *const fx[4] = {",-planar_reflections",
                                      ",-planar_reflections,-reflection_shadows", "",
                                      ",-reflection_shadows"};
    int n = 0;
    while (n < 4 && rt_render_q(&f[n], NULL, "%s%s", q, fx[n])) n++;
    if (n == 4) {
        long more = 0, darker = 0;
        for (size_t i = 0; i < (size_t)W * H; i++)
            for (int c = 0; c < 3; c++) {
                size_t k = i * 4 + c;
                double drop_off = f[1].hdr[k] - f[0].hdr[k], drop_on = f[3].hdr[k] - f[2].hdr[k];
                more += drop_on > drop_off + 1e-4 + 2e-3 * f[3].hdr[k];
                darker += drop_on > 1e-4 + 1e-3 * f[3].hdr[k];
            }
        fprintf(stderr,
                "  planar on: %ld values darkened by the mask, %ld by more than with planar "
                "off\n",
                darker, more);
        NC_CHECKF(more == 0, "%ld values lost more to the mask with the planar reflection on",
                  more);
    }
    for (int k = 0; k < n; k++) rn_frame_release(&f[k]);
}

/* Cached like the planar image; nothing to do where no dynamic object is in the mirror. */
static void test_dynamic_shadow_cache(void) {
#define DYN "scene=street&preset=puddle&width=160&height=90"
    renders(DYN, NULL);
    rn_frame f;
    NC_REQUIRE(rt_render_q(&f, NULL, DYN "&focus=2&ev100=4"));
    NC_CHECKF(f.dyn_refl_shadow_renders == 0, "a lens change rendered the mask");
    rn_frame_release(&f);
    NC_REQUIRE(rt_render_q(&f, NULL, DYN "&cam_pos=-1,0.35,3.4"));
    NC_CHECKF(f.dyn_refl_shadow_renders == 1, "a camera move rendered %u masks",
              f.dyn_refl_shadow_renders);
    rn_frame_release(&f);
    NC_REQUIRE(rt_render_q(&f, NULL, BASE));
    NC_CHECKF(f.dyn_refl_shadow_renders == 0, "scene=mirror (nothing dynamic) rendered a mask");
    rn_frame_release(&f);
#undef DYN
}

int main(void) {
    rt_begin();
    RT_RUN(test_quad_reflected_at_mirror_image);
    RT_RUN(test_billboard_equals_planar);
    RT_RUN(test_toggle_changes_only_ground);
    RT_RUN(test_cache_lens_only);
    RT_RUN(test_cull_keeps_reflection);
    RT_RUN(test_dynamic_shadow_darkens_under_character);
    RT_RUN(test_dynamic_shadow_not_on_planar);
    RT_RUN(test_dynamic_shadow_cache);
    return rt_end();
}
