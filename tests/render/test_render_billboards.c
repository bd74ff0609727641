/* test_render_billboards.c — billboard reflections and their static shadows (pass_billboards.c,
 * reflections.glsl), on the street: test billboards placed along the reflected eye ray of a wet
 * ground point of the puddle view (rn_renderer_set_billboards), measured in the linear HDR of EXR
 * frames as the difference to the same frame without them; the distance-field slice view
 * against the exact distance of the scene's occluders; toggling the effect on the street. */
#include "rt_common.h"
#include "renderer/scene/rn_scene.h"

#define W 320
#define H 180
/* Billboard reflections measured where they apply: the planar reflection, on by default, takes
 * the ground plane over (reflections.glsl), so every frame here runs without it. */
#define NOPLANAR "&effects=-planar_reflections"

/* The world point under pixel (px, py) of an EXR frame: its camera depth and the projection
 * (three of clip space's equations, solved for the point). */
static bool pixel_world(const rn_frame *f, int px, int py, double out[3]) {
    double w = f->depth[(size_t)py * f->width + px];
    if (!(w > 0 && w < 1e6)) return false;
    double nx = (px + 0.5) / f->width * 2 - 1, ny = (py + 0.5) / f->height * 2 - 1;
    const float *m = f->world_to_ndc;
    double a[3][3], b[3];
    const int cols[3] = {0, 1, 3};
    const double tgt[3] = {nx * w, ny * w, w};
    for (int r = 0; r < 3; r++) {
        for (int i = 0; i < 3; i++) a[r][i] = m[i * 4 + cols[r]];
        b[r] = tgt[r] - m[3 * 4 + cols[r]];
    }
    double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                 a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                 a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if (fabs(det) < 1e-12) return false;
    for (int k = 0; k < 3; k++) {
        double c[3][3];
        memcpy(c, a, sizeof c);
        for (int r = 0; r < 3; r++) c[r][k] = b[r];
        out[k] = (c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) -
                  c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
                  c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0])) /
                 det;
    }
    return true;
}

/* A square billboard of half-size h centred t metres along the ray (o, r), facing back along
 * it, white layer, radiance rgb and opacity a. */
static rn_billboard along_ray(const double o[3], const double r[3], double t, float h,
                              const float rgb[3], float a) {
    rn_billboard b = {.opacity = a, .layer = 0};
    double up[3] = {0, 1, 0}, u[3], v[3];
    /* u = up x (-r) normalised, v = (-r) x u: u x v = -r, the emitting side toward o */
    double n[3] = {-r[0], -r[1], -r[2]};
    u[0] = up[1] * n[2] - up[2] * n[1];
    u[1] = up[2] * n[0] - up[0] * n[2];
    u[2] = up[0] * n[1] - up[1] * n[0];
    double lu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; k++) u[k] /= lu;
    v[0] = n[1] * u[2] - n[2] * u[1];
    v[1] = n[2] * u[0] - n[0] * u[2];
    v[2] = n[0] * u[1] - n[1] * u[0];
    for (int k = 0; k < 3; k++) {
        b.center[k] = (float)(o[k] + r[k] * t);
        b.half_u[k] = (float)(u[k] * h);
        b.half_v[k] = (float)(v[k] * h);
        b.radiance[k] = rgb[k];
    }
    return b;
}

/* The probe of the puddle view: a wet ground pixel near the bottom centre, its world point and
 * the reflection of its view ray about the ground's up normal. */
typedef struct probe {
    int px, py;
    double p[3], r[3];
} probe;

static bool find_probe(probe *pr) {
    rn_frame f;
    bool ok = rt_render_q(&f, NULL, "preset=puddle&width=%d&height=%d&format=exr", W, H);
    if (!ok) return false;
    pr->px = W / 2;
    pr->py = H - 12;
    ok = pixel_world(&f, pr->px, pr->py, pr->p);
    NC_CHECKF(ok && fabs(pr->p[1]) < 0.05, "probe pixel is not on the ground (y %.3f)",
              ok ? pr->p[1] : -1.0);
    double d[3], l = 0;
    for (int k = 0; k < 3; k++) {
        d[k] = pr->p[k] - f.cam_pos[k];
        l += d[k] * d[k];
    }
    l = sqrt(l);
    for (int k = 0; k < 3; k++) pr->r[k] = d[k] / l;
    pr->r[1] = -pr->r[1]; /* reflect about +y */
    rn_frame_release(&f);
    return ok;
}

/* Sum of the HDR difference (frame with `q` billboards - frame without any) over a patch of
 * pixels around the probe, per channel. */
static bool patch_diff_fill(const probe *pr, const rn_billboard *b, uint32_t n, const char *extra,
                            double out[3], double fill[3]) {
    rn_frame a, z;
    bool ok = rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, b, n) == RN_OK;
    ok = ok && rt_render_q(&a, NULL, "preset=puddle&width=%d&height=%d&format=exr" NOPLANAR "%s", W,
                           H, extra);
    ok = ok && rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, NULL, 0) == RN_OK;
    ok = ok && rt_render_q(&z, NULL, "preset=puddle&width=%d&height=%d&format=exr" NOPLANAR "%s", W,
                           H, extra);
    NC_CHECK(ok);
    out[0] = out[1] = out[2] = 0;
    if (fill) fill[0] = fill[1] = fill[2] = 0;
    if (ok)
        for (int y = pr->py - 3; y <= pr->py + 3; y++)
            for (int x = pr->px - 6; x <= pr->px + 6; x++)
                for (int k = 0; k < 3; k++) {
                    size_t o = ((size_t)y * W + x) * 4 + k;
                    out[k] += a.hdr[o] - z.hdr[o];
                    if (fill) fill[k] += z.hdr[o];
                }
    rn_frame_release(&a);
    rn_frame_release(&z);
    return ok;
}

static bool patch_diff(const probe *pr, const rn_billboard *b, uint32_t n, const char *extra,
                       double out[3]) {
    return patch_diff_fill(pr, b, n, extra, out, NULL);
}

/* Five half-transparent billboards stacked along the probe's reflected ray, listed farthest
 * first: red, green, blue at 2, 3, 4 m, then white ones at 5 and 6 m. Front to back with
 * opacity 1/2 the three nearest give red + green/2 + blue/4 and let the fill (the probes' or
 * the sky's) through 1/8; a fourth would add white/8
 * to every channel; any other order other weights. Measured in view=reflections (the reflected
 * radiance alone, times Fresnel): the billboards' own colour is the difference plus the fill
 * they cover, the frame without billboards (7/8 of it; all of it when opaque). */
static void five_quads_three_nearest(void) {
    probe pr;
    if (!find_probe(&pr)) return;
    const float R[3] = {400, 0, 0}, G[3] = {0, 400, 0}, B[3] = {0, 0, 400}, Wt[3] = {400, 400, 400};
    rn_billboard q[5] = {
        along_ray(pr.p, pr.r, 6.0, 3.0f, Wt, 0.5f), along_ray(pr.p, pr.r, 5.0, 3.0f, Wt, 0.5f),
        along_ray(pr.p, pr.r, 4.0, 3.0f, B, 0.5f),  along_ray(pr.p, pr.r, 3.0, 3.0f, G, 0.5f),
        along_ray(pr.p, pr.r, 2.0, 3.0f, R, 0.5f),
    };
    double d[3], fill[3], c[3];
    if (!patch_diff_fill(&pr, q, 5, ",-reflection_shadows&view=reflections", d, fill)) return;
    for (int k = 0; k < 3; k++) c[k] = d[k] + 0.875 * fill[k];
    fprintf(stderr,
            "  five quads: patch difference %.4g %.4g %.4g over a fill of %.4g %.4g %.4g (G/R "
            "%.3f, B/R %.3f)\n",
            d[0], d[1], d[2], fill[0], fill[1], fill[2], c[1] / c[0], c[2] / c[0]);
    NC_CHECKF(d[0] > 1.0 && d[0] > 4.0 * fill[0], "the billboards reflect (red %.4g, fill %.4g)",
              d[0], fill[0]);
    NC_CHECKF(fabs(c[1] / c[0] - 0.5) < 0.03, "green / red %.3f, want 1/2", c[1] / c[0]);
    NC_CHECKF(fabs(c[2] / c[0] - 0.25) < 0.03, "blue / red %.3f, want 1/4 (a 4th hit: 1/3)",
              c[2] / c[0]);
    /* the same five opaque: only the nearest (red) shows, and none of the fill */
    for (int i = 0; i < 5; i++) q[i].opacity = 1.0f;
    if (!patch_diff_fill(&pr, q, 5, ",-reflection_shadows&view=reflections", d, fill)) return;
    for (int k = 0; k < 3; k++) c[k] = d[k] + fill[k];
    NC_CHECKF(fabs(c[1]) < 1e-3 * c[0] && fabs(c[2]) < 1e-3 * c[0],
              "opaque: only red (%.4g %.4g %.4g)", c[0], c[1], c[2]);
}

/* A billboard on the probe's reflected ray beyond the north facade (inside the building) leaks
 * through it without reflection_shadows and is shadowed with them; the same billboard moved in
 * front of the facade is not. */
static void shadow_behind_wall(void) {
    probe pr;
    if (!find_probe(&pr)) return;
    /* where the ray meets the facade plane z = -7 */
    double tw = (-7.0 - pr.p[2]) / pr.r[2];
    double hy = pr.p[1] + pr.r[1] * tw;
    fprintf(stderr, "  ray meets the facade at t %.2f m, height %.2f m\n", tw, hy);
    NC_CHECKF(tw > 2 && hy > 0.3 && hy < 9, "the ray must enter the facade (t %.2f, y %.2f)", tw,
              hy);
    const float L[3] = {200, 200, 200};
    rn_billboard behind = along_ray(pr.p, pr.r, tw + 3.0, 1.0f, L, 1.0f);
    rn_billboard front = along_ray(pr.p, pr.r, tw - 2.5, 1.0f, L, 1.0f);
    double leak[3], shadowed[3], open_on[3], open_off[3];
    if (!patch_diff(&pr, &behind, 1, ",-reflection_shadows", leak)) return;
    if (!patch_diff(&pr, &behind, 1, "", shadowed)) return;
    if (!patch_diff(&pr, &front, 1, ",-reflection_shadows", open_off)) return;
    if (!patch_diff(&pr, &front, 1, "", open_on)) return;
    fprintf(stderr, "  behind the wall: %.4g unshadowed, %.4g shadowed; in front: %.4g, %.4g\n",
            leak[1], shadowed[1], open_off[1], open_on[1]);
    NC_CHECKF(leak[1] > 1.0, "without shadows the billboard behind the wall shows (%.4g)", leak[1]);
    NC_CHECKF(shadowed[1] < 0.05 * leak[1], "shadowed: %.4g of %.4g left", shadowed[1], leak[1]);
    NC_CHECKF(open_off[1] > 1.0, "the billboard in front shows (%.4g)", open_off[1]);
    NC_CHECKF(fabs(open_on[1] - open_off[1]) < 0.05 * open_off[1],
              "in front of the wall the shadows change it: %.4g vs %.4g", open_on[1], open_off[1]);
}

/* view=distance_field: the slice at the camera's height, x across, z down over the volume's
 * extent; grey = distance / 16 m, red = depth inside. Within one voxel of the exact distance. */
static void distance_field_within_a_voxel(void) {
    rn_scene s;
    NC_CHECK(rn_scene_build(NC_SCENE_STREET, &s) == RN_OK);
    float lo[3], hi[3];
    rn_occluders_bounds(&s, RN_SDF_PAD_M, lo, hi);
    const float dims[3] = {RN_SDF_NX, RN_SDF_NY, RN_SDF_NZ};
    double voxel = 0;
    for (int k = 0; k < 3; k++) voxel = fmax(voxel, (hi[k] - lo[k]) / dims[k]);
    rn_frame f;
    nc_frame_params p;
    if (!rt_render_q(&f, &p, "preset=street&width=%d&height=%d&view=distance_field", W, H)) {
        rn_scene_free(&s);
        return;
    }
    double worst = 0, sum = 0;
    long n = 0, boxes_inside = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const uint8_t *c = f.rgba8 + ((size_t)y * W + x) * 4;
            float q[3] = {lo[0] + (x + 0.5f) / W * (hi[0] - lo[0]), f.cam_pos[1],
                          lo[2] + (y + 0.5f) / H * (hi[2] - lo[2])};
            double exact = rn_occluders_distance(&s, q);
            if (fabs(exact) > 15.0) continue; /* the view saturates at 16 m */
            double shown = c[1] > 0 || c[0] == 0 ? c[1] / 255.0 * 16.0 : -c[0] / 255.0 * 16.0;
            double e = fabs(shown - exact);
            worst = fmax(worst, e);
            sum += e;
            n++;
            boxes_inside += exact < -0.5;
        }
    fprintf(stderr, "  distance field: voxel %.2f m, worst error %.3f m, mean %.3f m over %ld px\n",
            voxel, worst, n ? sum / n : 0.0, n);
    NC_CHECKF(n > W * H / 2 && boxes_inside > W * H / 10, "the slice crosses the buildings");
    NC_CHECKF(worst <= voxel + 16.0 / 255.0, "worst error %.3f m over one voxel (%.3f m)", worst,
              voxel);
    rn_frame_release(&f);
    rn_scene_free(&s);
}

/* Toggling billboard_reflections on the street changes the glossy ground and nothing of the sky
 * or of the rough walls (brick, plaster: bright, vertical), save a few pixels at their edges. */
static void toggle_changes_reflective_pixels(void) {
    NC_CHECK(rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, NULL, 0) == RN_OK);
    rn_scene s;
    NC_CHECK(rn_scene_build(NC_SCENE_STREET, &s) == RN_OK);
    NC_CHECK(rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, s.billboards, s.billboard_count) ==
             RN_OK);
    rn_scene_free(&s);
    rn_frame on, off;
    bool ok =
        rt_render_q(&on, NULL, "preset=street&width=%d&height=%d&format=exr" NOPLANAR, W, H) &&
        rt_render_q(
            &off, NULL,
            "preset=street&width=%d&height=%d&format=exr" NOPLANAR ",-billboard_reflections", W, H);
    if (!ok) return;
    long sky = 0, sky_changed = 0, wall = 0, wall_changed = 0, ground = 0, ground_changed = 0;
    for (size_t i = 0; i < (size_t)W * H; i++) {
        double d = 0, l = 0;
        for (int k = 0; k < 3; k++) {
            d += fabs(on.hdr[i * 4 + k] - off.hdr[i * 4 + k]);
            l += off.hdr[i * 4 + k];
        }
        bool changed = d > 1e-3 * l + 1e-4;
        const float *n = &on.normal[i * 3], *a = &on.albedo[i * 3];
        double alb = 0.2126 * a[0] + 0.7152 * a[1] + 0.0722 * a[2];
        if (!(on.depth[i] < 1e6)) {
            sky++;
            sky_changed += changed;
        } else if (fabs(n[1]) < 0.2 && alb > 0.15) {
            wall++;
            wall_changed += changed;
        } else if (n[1] > 0.9) {
            ground++;
            ground_changed += changed;
        }
    }
    fprintf(stderr, "  toggle: sky %ld/%ld, rough walls %ld/%ld, ground %ld/%ld pixels changed\n",
            sky_changed, sky, wall_changed, wall, ground_changed, ground);
    NC_CHECKF(sky > 100 && sky_changed == 0, "sky pixels changed: %ld", sky_changed);
    NC_CHECKF(wall > 1000 && wall_changed < wall / 50, "rough wall pixels changed: %ld of %ld",
              wall_changed, wall);
    NC_CHECKF(ground_changed > ground / 4, "wet ground changed: %ld of %ld", ground_changed,
              ground);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* The billboard passes read nothing they did not write this frame: the same frame again, after
 * its transients were given back and made afresh, is the same bytes (with and without each
 * effect, at 1x and 4x). */
static void same_frame_after_trim(void) {
    const char *const fx[] = {"", "&effects=-reflection_shadows", "&effects=-billboard_reflections",
                              "&effects=-msaa", "&effects=-msaa,-reflection_shadows"};
    for (size_t i = 0; i < sizeof fx / sizeof fx[0]; i++) {
        rn_frame a, b;
        if (!rt_render_q(&a, NULL, "preset=street&width=200&height=120%s", fx[i])) return;
        rn_renderer_trim(rt_r, UINT64_MAX);
        if (!rt_render_q(&b, NULL, "preset=street&width=200&height=120%s", fx[i])) return;
        long n = rt_count_diff_pixels(a.rgba8, b.rgba8, 200, 120, 0);
        int first = -1;
        for (int k = 0; k < 200 * 120 && first < 0; k++)
            if (memcmp(a.rgba8 + k * 4, b.rgba8 + k * 4, 4)) first = k;
        NC_CHECKF(n == 0, "'%s': %ld pixels differ after a trim (first %d,%d)", fx[i], n,
                  first % 200, first / 200);
        rn_frame_release(&a);
        rn_frame_release(&b);
    }
}

/* scene=mirror, the wall test's camera (preset street): sum of the HDR over a patch at the
 * reflection of quad i's centre (mirrored in the ground, y -> -y). */
static double mirror_patch(const rn_frame *f, const rn_mirror_geom *g, int i) {
    double c[3] = {0.5 * (g->quad_lo[i][0] + g->quad_hi[i][0]),
                   -0.5 * (g->quad_lo[i][1] + g->quad_hi[i][1]), g->quad_lo[i][2]};
    double x, y;
    if (!rt_project(f, c, &x, &y, NULL)) return -1;
    double sum = 0;
    for (int py = (int)y - 3; py <= (int)y + 3; py++)
        for (int px = (int)x - 3; px <= (int)x + 3; px++)
            for (int k = 0; k < 3; k++) sum += f->hdr[((size_t)py * f->width + px) * 4 + k];
    return sum;
}

/* The mirror scene: the left quad stands behind the wall, whose distance field shadows its
 * reflection (without reflection_shadows it leaks through); the middle quad is in the open, its
 * reflection the same either way. */
static void mirror_wall_shadows_hidden_quad(void) {
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    rn_frame on, off;
    const char *q = "scene=mirror&preset=street&width=%d&height=%d&format=exr" NOPLANAR "%s";
    if (!rt_render_q(&on, NULL, q, W, H, "") ||
        !rt_render_q(&off, NULL, q, W, H, ",-reflection_shadows"))
        return;
    double left_on = mirror_patch(&on, &g, 0), left_off = mirror_patch(&off, &g, 0);
    double mid_on = mirror_patch(&on, &g, 1), mid_off = mirror_patch(&off, &g, 1);
    fprintf(stderr, "  mirror: behind the wall %.4g shadowed, %.4g without; open %.4g, %.4g\n",
            left_on, left_off, mid_on, mid_off);
    NC_CHECKF(left_off > 10.0, "without shadows the hidden quad leaks through the wall (%.4g)",
              left_off);
    NC_CHECKF(left_on < 0.05 * left_off, "the hidden quad's reflection: %.4g of %.4g left", left_on,
              left_off);
    NC_CHECKF(mid_off > 10.0 && fabs(mid_on - mid_off) < 0.02 * mid_off,
              "the open quad's reflection changes with the shadows: %.4g vs %.4g", mid_on, mid_off);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* Render q and return how many times it traced the half-resolution billboard reflections; -1 on
 * failure. keep: the frame, if wanted. */
static int bb_renders(const char *q, rn_frame *keep) {
    rn_frame f;
    if (!rt_render_q(&f, NULL, "%s", q)) return -1;
    int n = (int)f.billboard_renders;
    if (keep) *keep = f;
    else rn_frame_release(&f);
    return n;
}

/* The billboard reflections are kept across frames like the planar reflection: a change of the
 * lens, the exposure or the effects after the lighting traces nothing again; the camera, the
 * time, the scene, a G-buffer effect or the billboards themselves trace them once; a frame with
 * the kept reflections equals the same frame traced afresh. */
#define BB_BASE "preset=street&width=160&height=90"
static void cache_lens_only(void) {
    bb_renders(BB_BASE, NULL);
    NC_CHECKF(bb_renders(BB_BASE, NULL) == 0, "the same frame again traced the billboards");
    static const char *const same[] = {
        BB_BASE "&focus=4",    BB_BASE "&fstop=8",
        BB_BASE "&ev100=3",    BB_BASE "&effects=-dof,-tonemap",
        BB_BASE "&format=exr",
    };
    for (size_t i = 0; i < sizeof same / sizeof same[0]; i++)
        NC_CHECKF(bb_renders(same[i], NULL) == 0, "%s traced the billboards", same[i]);
    static const char *const moved[] = {
        BB_BASE "&cam_pos=0.1,1.7,5",
        BB_BASE "&fov=40",
        BB_BASE "&time=1",
        BB_BASE "&effects=-wet",
        BB_BASE "&effects=-reflection_shadows",
        "preset=puddle&width=160&height=90",
        "preset=street&width=162&height=90",
    };
    /* each against the base frame just kept (not against the row before it) */
    for (size_t i = 0; i < sizeof moved / sizeof moved[0]; i++) {
        bb_renders(BB_BASE, NULL);
        NC_CHECKF(bb_renders(moved[i], NULL) == 1, "%s did not trace the billboards once",
                  moved[i]);
    }
    NC_CHECK(bb_renders(BB_BASE "&effects=-billboard_reflections", NULL) == 0);
    /* new billboards: traced again */
    NC_CHECK(bb_renders(BB_BASE, NULL) == 1);
    rn_scene sc;
    NC_REQUIRE(rn_scene_build(NC_SCENE_STREET, &sc) == RN_OK);
    NC_CHECK(sc.billboard_count > 1);
    NC_CHECK(rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, sc.billboards,
                                        sc.billboard_count - 1) == RN_OK);
    NC_CHECKF(bb_renders(BB_BASE, NULL) == 1, "a billboard less: not traced again");
    NC_CHECK(rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, sc.billboards, sc.billboard_count) ==
             RN_OK);
    rn_scene_free(&sc);
    /* cached equals fresh */
    rn_frame cached, fresh;
    NC_CHECK(bb_renders(BB_BASE "&cam_pos=0.5,1.7,5", NULL) == 1);
    if (bb_renders(BB_BASE "&cam_pos=0.5,1.7,5&focus=3", &cached) != 0) {
        NC_CHECKF(false, "the focus change traced the billboards");
        rn_frame_release(&cached);
        return;
    }
    rn_renderer_drop_caches(rt_r, false);
    if (bb_renders(BB_BASE "&cam_pos=0.5,1.7,5&focus=3", &fresh) == 1) {
        NC_CHECKF(rt_same_rgba(&cached, &fresh),
                  "the kept billboard reflections' frame differs from the one traced afresh");
        rn_frame_release(&fresh);
    } else NC_CHECKF(false, "after drop_caches the billboards were not traced");
    rn_frame_release(&cached);
}

/* The bilateral upsampling of the half-resolution reflections against the full-resolution
 * reference (every pixel traced): on the background just behind a silhouette (a pixel whose
 * neighbour is at least 30% nearer: the character against the wet ground and the facade, the
 * lamp post), a half-resolution texel of the foreground would lend the background its own
 * (no or another) reflection and darken it; weighed by depth and normal it lends nothing. The
 * billboards' reflected radiance alone (view=reflections without ibl: no cubemap fill), and
 * without the planar reflection (which takes the ground over). */
static void upsample_keeps_background(void) {
    const char *q = "preset=puddle&width=320&height=180&format=exr&view=reflections&effects=-"
                    "planar_reflections,-ibl,-dof";
    /* one large, bright, opaque billboard in front of the north facade behind the character (at
     * the origin): the wet ground around its legs and feet mirrors it, the coat does not */
    rn_billboard big = {.center = {1.5f, 1.8f, -6.9f},
                        .half_u = {4.0f, 0.0f, 0.0f},
                        .half_v = {0.0f, 1.8f, 0.0f},
                        .radiance = {100.0f, 100.0f, 100.0f},
                        .opacity = 1.0f,
                        .layer = 0};
    NC_REQUIRE(rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, &big, 1) == RN_OK);
    rn_frame half, full;
    bool ok = rt_render_q(&half, NULL, "%s", q);
    rn_renderer_set_billboards_full_res(rt_r, true);
    ok = ok && rt_render_q(&full, NULL, "%s", q);
    rn_renderer_set_billboards_full_res(rt_r, false);
    rn_scene sc; /* the scene's own billboards again */
    NC_REQUIRE(rn_scene_build(NC_SCENE_STREET, &sc) == RN_OK);
    NC_CHECK(rn_renderer_set_billboards(rt_r, NC_SCENE_STREET, sc.billboards, sc.billboard_count) ==
             RN_OK);
    rn_scene_free(&sc);
    if (!ok) return;
    long n = 0, dark = 0;
    double sh = 0, sf = 0;
    for (int y = 1; y < H - 1; y++)
        for (int x = 1; x < W - 1; x++) {
            size_t i = (size_t)y * W + x;
            float z = full.depth[i];
            if (!(z < 1e6f)) continue;
            bool behind = false;
            const int off[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
            for (int k = 0; k < 4; k++) {
                float zn = full.depth[(size_t)(y + off[k][1]) * W + x + off[k][0]];
                behind |= zn < 0.7f * z;
            }
            if (!behind) continue;
            double lf = 0, lh = 0;
            for (int c = 0; c < 3; c++) lf += full.hdr[i * 4 + c], lh += half.hdr[i * 4 + c];
            if (lf < 0.05) continue; /* no reflection there to keep */
            n++;
            sf += lf, sh += lh;
            dark += lh < 0.5 * lf;
        }
    fprintf(stderr,
            "  behind silhouettes: %ld reflecting background pixels, half / full resolution "
            "%.3f, %ld below half the reference\n",
            n, sf > 0 ? sh / sf : 0.0, dark);
    NC_CHECKF(n >= 20, "only %ld background pixels behind silhouettes reflect", n);
    NC_CHECKF(sh >= 0.9 * sf, "the background behind silhouettes darkened: %.3f of the reference",
              sf > 0 ? sh / sf : 0.0);
    NC_CHECKF(dark <= n / 20, "%ld of %ld background pixels below half the reference", dark, n);
    rn_frame_release(&half);
    rn_frame_release(&full);
}

/* The billboard cull is conservative: with every billboard kept in every tile (the light cull's
 * switch) the billboard reflections are the same floats, on the street and the puddle, with the
 * planar reflection (billboards off the road) and without (billboards on it too), at 4x and 1x. */
static void cull_keeps_every_hit(void) {
    static const char *const qs[] = {
        "preset=street&width=320&height=180&format=exr&view=reflections&effects=-dof",
        "preset=puddle&width=320&height=180&format=exr&view=reflections&effects=-dof,-planar_"
        "reflections",
        "preset=street&width=320&height=180&format=exr&view=reflections&effects=-dof,-planar_"
        "reflections,-msaa",
    };
    for (size_t k = 0; k < sizeof qs / sizeof qs[0]; k++) {
        rn_frame a, b;
        if (!rt_render_q(&a, NULL, "%s", qs[k])) return;
        rn_renderer_set_light_cull(rt_r, false);
        bool ok = rt_render_q(&b, NULL, "%s", qs[k]);
        rn_renderer_set_light_cull(rt_r, true);
        if (!ok) {
            rn_frame_release(&a);
            return;
        }
        long differ = 0;
        double sum = 0;
        for (size_t i = 0; i < (size_t)W * H * 4; i++) {
            differ += a.hdr[i] != b.hdr[i];
            sum += a.hdr[i];
        }
        fprintf(stderr, "  cull vs none: %s: %ld HDR values differ (reflected radiance sum %.4g)\n",
                qs[k], differ, sum);
        NC_CHECKF(differ == 0 && sum > 1.0, "%s: %ld values differ with the billboard cull off",
                  qs[k], differ);
        rn_frame_release(&a);
        rn_frame_release(&b);
    }
}

int main(void) {
    rt_begin();
    RT_RUN(cull_keeps_every_hit);
    RT_RUN(upsample_keeps_background);
    RT_RUN(cache_lens_only);
    RT_RUN(same_frame_after_trim);
    RT_RUN(five_quads_three_nearest);
    RT_RUN(shadow_behind_wall);
    RT_RUN(distance_field_within_a_voxel);
    RT_RUN(mirror_wall_shadows_hidden_quad);
    RT_RUN(toggle_changes_reflective_pixels);
    return rt_end();
}
