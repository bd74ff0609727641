/* test_render_after_dof.c — frame step 11, translucency composed after depth of field: materials
 * flagged RN_MAT_AFTER_DOF (the street lamps' lens glows) skip the G-buffer and are added onto
 * the HDR colour after DoF, so the dof toggle leaves them as they are while the scene around
 * them blurs; they are depth-tested against the scene, so the bust hides a lamp behind it.
 *
 * What a glow adds is measured exactly: a second renderer created with NOCTURNE_AFTER_DOF=0
 * draws the same frames without the after-DoF materials, and the EXR radiance of the two
 * differs by the glow alone (up to the half-float rounding of the sum). Sprite centres come from
 * the CPU scene (meshes with the flag) and are projected with the frame's own world_to_ndc.
 * The DoF frame's coc.Y layer is the thin lens of API.md computed here from its Z layer and the
 * request's lens (the street preset's 55 degree fov given explicitly, f/1.4, focus 1 m). */
#include "rt_common.h"
#include "renderer/scene/rn_scene.h"

#define W 320
#define H 180

static rn_renderer *ref_r; /* the same renderer without after-DoF materials */

/* Centres of the after-DoF sprites of the street scene (all corners of a sprite share it). */
static int flare_centres(double (*c)[3], int max) {
    rn_scene sc;
    if (rn_scene_build(NC_SCENE_STREET, &sc) != RN_OK) return 0;
    int n = 0;
    for (uint32_t m = 0; m < sc.mesh_count; m++) {
        const rn_mesh *me = &sc.meshes[m];
        if (!(sc.materials[me->material].flags & RN_MAT_AFTER_DOF)) continue;
        for (uint32_t i = 0; i < me->index_count && n < max; i++) {
            const rn_vertex *v =
                &sc.vertices[sc.indices[me->first_index + i] + (uint32_t)me->vertex_offset];
            bool seen = false;
            for (int k = 0; k < n && !seen; k++)
                seen = fabs(c[k][0] - v->pos[0]) + fabs(c[k][1] - v->pos[1]) +
                           fabs(c[k][2] - v->pos[2]) <
                       1e-4;
            if (!seen) {
                for (int k = 0; k < 3; k++) c[n][k] = v->pos[k];
                n++;
            }
        }
    }
    rn_scene_free(&sc);
    return n;
}

/* Render q with the renderer r (rt_r or ref_r). */
static bool render_with(rn_renderer *r, rn_frame *f, const char *q) {
    rn_renderer *keep = rt_r;
    rt_r = r;
    bool ok = rt_render_q(f, NULL, "%s", q);
    rt_r = keep;
    return ok;
}

static double lum3(const float *p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

/* The glow's radiance at pixel i: with minus without. */
static double glow_at(const rn_frame *with, const rn_frame *without, size_t i, int ch) {
    return (double)with->hdr[i * 4 + ch] - (double)without->hdr[i * 4 + ch];
}

/* the street preset focused at 1 m, wide open: the lamps 10-30 m away are far out of focus; its
 * 55 degree fov given, so the thin lens below needs nothing from the renderer */
#define FLARE_Q "preset=street&fov=55&width=320&height=180&fstop=1.4&focus=1&format=exr"

/* The DoF frame's coc.Y layer is API.md's thin lens (rt_common.h) from its Z layer and the
 * query's lens, to float rounding (1e-3 px + 0.1%) at every pixel, sky included. */
static void test_coc_layer_is_thin_lens(void) {
    rn_frame f;
    NC_REQUIRE(rt_render_q(&f, NULL, FLARE_Q "&layers=z,coc"));
    NC_CHECKF(f.depth && f.coc, "the DoF frame lacks its Z or coc.Y layer");
    double lf = rt_focal_mm_from_fov(55.0);
    long coc_bad = 0;
    double coc_worst = 0;
    for (size_t i = 0; f.depth && f.coc && i < (size_t)W * H; i++) {
        double want = rt_thin_lens_coc_px(lf, 1.4, 1.0, f.depth[i], H);
        double err = fabs(f.coc[i] - want);
        if (err > coc_worst) coc_worst = err;
        coc_bad += !(err <= 1e-3 * fabs(want) + 1e-3);
    }
    fprintf(stderr, "  coc.Y vs the thin lens from Z: worst %.2g px\n", coc_worst);
    NC_CHECKF(coc_bad == 0, "%ld coc.Y values off the thin lens (worst %.3g px)", coc_bad,
              coc_worst);
    rn_frame_release(&f);
}

static void test_flare_unchanged_by_dof(void) {
    double c[16][3];
    int nc = flare_centres(c, 16);
    NC_REQUIRE(nc >= 2);
    const char *q = FLARE_Q "&layers=rgba";
    char qoff[256];
    snprintf(qoff, sizeof qoff, "%s&effects=-dof", q);
    rn_frame a_on, a_off, b_on, b_off;
    bool ok = render_with(rt_r, &a_on, q) & render_with(rt_r, &a_off, qoff) &
              render_with(ref_r, &b_on, q) & render_with(ref_r, &b_off, qoff);
    NC_REQUIRE(ok && a_on.hdr && a_off.hdr && b_on.hdr && b_off.hdr);
    /* the glow's pixels: where it adds more than 0.5 cd/m^2 with dof off */
    size_t n = (size_t)W * H, glow_px = 0, bad = 0, blurred = 0, changed_elsewhere = 0,
           elsewhere = 0;
    double worst = 0, under_change = 0, glow_sum = 0;
    for (size_t i = 0; i < n; i++) {
        double g_off[3], g_on[3];
        for (int ch = 0; ch < 3; ch++) {
            g_off[ch] = glow_at(&a_off, &b_off, i, ch);
            g_on[ch] = glow_at(&a_on, &b_on, i, ch);
        }
        double scene_d = fabs(lum3(&b_on.hdr[i * 4]) - lum3(&b_off.hdr[i * 4]));
        double scene_l = lum3(&b_off.hdr[i * 4]);
        if (lum3((float[3]){(float)g_off[0], (float)g_off[1], (float)g_off[2]}) > 0.5) {
            glow_px++;
            glow_sum += lum3((float[3]){(float)g_off[0], (float)g_off[1], (float)g_off[2]});
            for (int ch = 0; ch < 3; ch++) {
                /* each lamp's glow is two sprites (halo and streak) blended one after the
                 * other, so each frame's sum is rounded to half up to twice: at most two ulps
                 * (2^-10 relative) each, as a blend unit need not round to nearest */
                double tol =
                    (fabs(a_on.hdr[i * 4 + ch]) + fabs(a_off.hdr[i * 4 + ch])) * (2.0 / 1024.0) +
                    1e-6;
                double d = fabs(g_on[ch] - g_off[ch]);
                if (d > tol) bad++;
                if (d / tol > worst) worst = d / tol;
            }
            under_change += scene_d;
            if (scene_d > 0.05 * scene_l + 0.05) blurred++;
        } else {
            elsewhere++;
            if (scene_d > 0.02 * scene_l + 0.01) changed_elsewhere++;
        }
    }
    fprintf(
        stderr,
        "  %zu glow pixels (mean %.1f cd/m^2 added), worst |on-off| %.2f of the rounding bound; "
        "under the glow %zu pixels blurred (mean change %.2f cd/m^2); %zu of %zu elsewhere\n",
        glow_px, glow_px ? glow_sum / (double)glow_px : 0.0, worst, blurred,
        glow_px ? under_change / (double)glow_px : 0.0, changed_elsewhere, elsewhere);
    NC_CHECKF(glow_px > 500, "only %zu glow pixels", glow_px);
    NC_CHECKF(bad == 0,
              "%zu glow channels change with the dof toggle (worst %.1fx the rounding bound)", bad,
              worst);
    /* not vacuous: DoF really changed what lies under the glows, and the rest of the frame */
    NC_CHECKF(blurred > glow_px / 4, "only %zu of %zu glow pixels have a blurred scene under them",
              blurred, glow_px);
    NC_CHECKF(changed_elsewhere > elsewhere / 10, "only %zu of %zu other pixels blurred",
              changed_elsewhere, elsewhere);
    /* the glows sit on the lamps: the brightest added pixel near each visible centre */
    int visible = 0;
    for (int k = 0; k < nc; k++) {
        double px, py, dist;
        if (!rt_project(&a_off, c[k], &px, &py, &dist) || px < 4 || py < 4 || px >= W - 4 ||
            py >= H - 4)
            continue;
        double best = -1;
        int bx = 0, by = 0;
        for (int y = (int)py - 6; y <= (int)py + 6; y++)
            for (int x = (int)px - 6; x <= (int)px + 6; x++) {
                if (x < 0 || y < 0 || x >= W || y >= H) continue;
                size_t i = (size_t)y * W + x;
                double g = glow_at(&a_off, &b_off, i, 1);
                if (g > best) best = g, bx = x, by = y;
            }
        visible++;
        NC_CHECKF(fabs(bx + 0.5 - px) <= 1.5 && fabs(by + 0.5 - py) <= 1.5 && best > 5.0,
                  "sprite %d at (%.1f, %.1f), %.1f m: peak %.1f at (%d, %d)", k, px, py, dist, best,
                  bx, by);
    }
    NC_CHECKF(visible >= 2, "%d sprites in view", visible);
    if (getenv("NC_RT_WRITE")) {
        rn_frame p_on, p_off;
        if (render_with(rt_r, &p_on, "preset=street&width=320&height=180&fstop=1.4&focus=1") &&
            render_with(rt_r, &p_off,
                        "preset=street&width=320&height=180&fstop=1.4&focus=1&effects=-dof")) {
            nc_png_save(RT_OUT_DIR "/after_dof_on.png", p_on.rgba8, W, H);
            nc_png_save(RT_OUT_DIR "/after_dof_off.png", p_off.rgba8, W, H);
        }
        rn_frame_release(&p_on);
        rn_frame_release(&p_off);
    }
    rn_frame_release(&a_on);
    rn_frame_release(&a_off);
    rn_frame_release(&b_on);
    rn_frame_release(&b_off);
}

/* Look at sprite c from eye; report the glow's radiance summed over the 3x3 centre pixels and
 * the scene depth there. */
static bool glow_from(const double eye[3], const double c[3], double *glow, double *depth) {
    char q[512];
    snprintf(
        q, sizeof q,
        "preset=closeup&width=%d&height=%d&cam_pos=%.4f,%.4f,%.4f&cam_target=%.4f,%.4f,%.4f&fov=40"
        "&effects=-dof&format=exr&layers=rgba,z",
        W, H, eye[0], eye[1], eye[2], c[0], c[1], c[2]);
    rn_frame a, b;
    bool ok = render_with(rt_r, &a, q) & render_with(ref_r, &b, q);
    ok = ok && a.hdr && b.hdr && a.depth;
    if (ok) {
        double px = -1, py = -1;
        ok = rt_project(&a, c, &px, &py, NULL) && px >= 2 && py >= 2 && px < W - 2 && py < H - 2;
    }
    if (ok) {
        double px = -1, py = -1;
        rt_project(&a, c, &px, &py, NULL);
        int cx = (int)px, cy = (int)py;
        *glow = 0;
        for (int y = cy - 1; y <= cy + 1; y++)
            for (int x = cx - 1; x <= cx + 1; x++)
                *glow += fabs(glow_at(&a, &b, (size_t)y * W + x, 1));
        *depth = a.depth[(size_t)cy * W + cx];
    }
    rn_frame_release(&a);
    rn_frame_release(&b);
    return ok;
}

static void test_flare_occluded_by_bust(void) {
    double c[16][3];
    int nc = flare_centres(c, 16);
    NC_REQUIRE(nc >= 1);
    /* the bust's head: the close-up preset's target */
    rn_scene sc;
    NC_REQUIRE(rn_scene_build(NC_SCENE_STREET, &sc) == RN_OK);
    double head[3];
    for (int k = 0; k < 3; k++) head[k] = sc.presets[NC_PRESET_CLOSEUP].target[k];
    rn_scene_free(&sc);
    /* the sprite nearest the head (the rim lamp behind the bust) */
    int best = 0;
    double bd = 1e9;
    for (int k = 0; k < nc; k++) {
        double d = 0;
        for (int j = 0; j < 3; j++) d += (c[k][j] - head[j]) * (c[k][j] - head[j]);
        if (d < bd) bd = d, best = k;
    }
    const double *l = c[best];
    /* an eye 1.2 m beyond the head on the line from the lamp: the head hides the lamp */
    double dir[3], len = sqrt(bd), eye[3], side[3];
    for (int j = 0; j < 3; j++) dir[j] = (head[j] - l[j]) / len;
    for (int j = 0; j < 3; j++) eye[j] = head[j] + 1.2 * dir[j];
    double g_hidden, z_hidden, g_open, z_open;
    NC_REQUIRE(glow_from(eye, l, &g_hidden, &z_hidden));
    /* the same eye moved 0.8 m sideways (horizontal, perpendicular to the line): lamp in view */
    double hx = -dir[2], hz = dir[0], hl = sqrt(hx * hx + hz * hz);
    side[0] = eye[0] + 0.8 * hx / hl, side[1] = eye[1], side[2] = eye[2] + 0.8 * hz / hl;
    NC_REQUIRE(glow_from(side, l, &g_open, &z_open));
    double lamp_dist = len + 1.2;
    fprintf(stderr,
            "  behind the bust: glow %.3f, depth %.2f m (lamp %.2f m); in view: glow %.1f, depth "
            "%.2f m\n",
            g_hidden, z_hidden, lamp_dist, g_open, z_open);
    NC_CHECKF(z_hidden < 2.0, "the bust is not in front of the lamp (depth %.2f m)", z_hidden);
    NC_CHECKF(g_hidden == 0.0, "glow %.4f shows through the bust", g_hidden);
    NC_CHECKF(z_open > lamp_dist - 1.0, "something stands in front of the lamp (depth %.2f m)",
              z_open);
    NC_CHECKF(g_open > 50.0, "the lamp's glow is missing in the open view (%.2f)", g_open);
}

/* Both dof settings, MSAA on and off, and accumulation with DoF off (the glow then blends onto
 * a copy of the RGBA32F accumulation): validation-clean, glows present. */
static void test_toggles_clean(void) {
    const char *variants[] = {"effects=-dof",
                              "effects=%2Bdof",
                              "effects=-dof,-msaa",
                              "effects=%2Bdof,-msaa",
                              "effects=-dof&accumulate=2",
                              "effects=%2Bdof&accumulate=2"};
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        char q[256];
        snprintf(q, sizeof q, "preset=street&width=%d&height=%d&fstop=1.4&focus=1&%s", W, H,
                 variants[v]);
        rn_frame a, b;
        bool ok = render_with(rt_r, &a, q) & render_with(ref_r, &b, q);
        if (ok) {
            /* the glows brighten the frame in every variant */
            double la = rt_mean_lum(&a), lb = rt_mean_lum(&b);
            NC_CHECKF(la > lb * 1.01, "%s: mean luminance %.4f with glows, %.4f without",
                      variants[v], la, lb);
        }
        rn_frame_release(&a);
        rn_frame_release(&b);
    }
}

int main(void) {
    rt_begin();
    setenv("NOCTURNE_AFTER_DOF", "0", 1);
    rn_renderer_desc d = {.validate = true, .log = rt_log};
    rn_status st = rn_renderer_create(&d, &ref_r);
    unsetenv("NOCTURNE_AFTER_DOF");
    if (st != RN_OK) {
        fprintf(stderr, "reference renderer: %s\n", rn_status_str(st));
        return 1;
    }
    RT_RUN(test_coc_layer_is_thin_lens);
    RT_RUN(test_flare_unchanged_by_dof);
    RT_RUN(test_flare_occluded_by_bust);
    RT_RUN(test_toggles_clean);
    uint32_t ve = rn_renderer_validation_errors(ref_r);
    NC_CHECKF(ve == 0, "%u validation errors in the reference renderer", ve);
    rn_renderer_destroy(ref_r);
    return rt_end();
}
