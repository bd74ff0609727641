/* test_render_goldens.c — goldens that see a 5% change. Per camera preset of the street scene:
 *  - HDR golden: the frame's linear scene-referred colour at 320x180, encoded as the server sends
 *    it (format=exr) and read back with OpenEXRCore, matches golden/<preset>_hdr_320x180.exr on
 *    R, G and B, both ways, within what each pixel's 3x3 neighbourhood in the other frame allows
 *    (half way to its darkest and brightest neighbour, widened by 1% + an absolute floor), on
 *    all but 0.025% of the pixels (14);
 *  - mean luminance: the final 8-bit frame's mean linear luminance (exposure and tonemap
 *    included, which the scene-referred EXR is not) and the HDR frame's mean luminance are each
 *    within 1% of golden/means_320x180.txt;
 *  - debug views: view=albedo, normal and depth (the 1x resolve of the 4x G-buffer) of the
 *    close-up and street at 160x90 match PNG goldens within 2/255 on all but 0.2% of pixels.
 * NC_UPDATE_GOLDENS=1 rewrites all of them. On a mismatch the actual EXR and a diff heat map
 * (red: beyond tolerance), or the golden check's .actual/.diff PNGs, go to RT_OUT_DIR.
 *
 * Noise behind the tolerances (llvmpipe, Mesa 22.3.6, LLVM 15): two renders in one process, two
 * processes, LP_NUM_THREADS=1, a process that rendered other sizes, views and accumulate=4 first,
 * GALLIVM_PERF=nopt and LP_NATIVE_VECTOR_WIDTH=128 (where that runs: it aborts with heap
 * corruption inside lavapipe for most street frames) all give bit-identical frames. As a proxy for
 * another CPU's rounding the camera is moved by NC_GOLDEN_CAM_NUDGE metres (1e-7 is one float ulp
 * of the close-up's position). Pixels beyond the HDR check, worst preset (closeup, street, puddle,
 * overview), against 14 allowed: 1e-7: 3 (0, 0, 3, 0); 1e-6: 5 (0, 0, 4, 5); 1e-5 (100 ulps,
 * fails): 54 (54, 1, 28, 9); pixel by pixel, 1% would give 14, 56 and 399. Changes it must see, the
 * same four: the rim lamp behind the bust casting no shadow (mutation shadow-rim-lamp-unshadowed,
 * the weakest): 81, 40, 47, 53; the first lamp in the shadow list unshadowed: 459, 71, 375, 67;
 * the neon sign 5% dimmer: 1587, 126, 292, 43. So 14 sits about 3x above the 1e-6 proxy and 3x
 * under the weakest preset of the weakest change. The two far lamps (x = 17, 30 m) shadow at
 * most 11 pixels at this size and are not claimed.
 * With the reflections (#16) the same proxy gives, for closeup, street, puddle and overview: 1e-7:
 * 0, 3, 0, 0; 2e-7: 0, 4, 2, 16; 4e-7: 0, 3, 4, 48; 1e-6: 0, 4, 10, 213. The overview's pixels are
 * its wet window ledges and sills (a pixel or two tall here: MSAA edge or not, mirroring the
 * reflection probes; 1 with ibl off), so it alone is allowed 0.5% (288); the changes above are
 * still seen by the other three. */
#include <errno.h>

#include "nc_exr_image.h"
#include "rt_common.h"

#ifndef RT_GOLDEN_DIR
#error "RT_GOLDEN_DIR must point at tests/render/golden"
#endif
/* rt_begin() creates RT_OUT_DIR (one level, under the build's tests/), so the artefacts of a
 * mismatch are kept also when this test runs alone on a fresh build */
#ifndef RT_OUT_DIR
#define RT_OUT_DIR NULL
#endif

#define HG_W 320
#define HG_H 180
/* Per channel, each pixel of either frame must lie within the bounds that the other frame's 3x3
 * neighbourhood gives it (see hg_excess), widened by HG_REL * |bound| + HG_ABS / exposure, the
 * exposure being the frame's 1 / (1.2 * 2^EV100), so HG_ABS is in what the tonemapper sees:
 * 0.002 there is below the filmic curve's black point (about 0.0037), invisible. HG_REL: the
 * measured noise is zero and half rounding is 0.05%; 1% keeps a 5% change of one light or
 * surface 5x beyond it (the neighbourhood already takes up what the camera nudge moves). */
#define HG_REL 0.01
#define HG_ABS 0.002
#define HG_REACH 0.5        /* how far towards a neighbour's value a pixel may go (hg_excess) */
#define HG_MAX_FAIL 0.00025 /* fraction of pixels (14 of 320x180) allowed beyond it (header) */
/* The overview's allowance (header): its wet window ledges and sills, a pixel or two tall at
 * 320x180, flip between MSAA edge and non-edge pixels and mirror the reflection probes with
 * 2e-7 m of camera */
#define HG_MAX_FAIL_OVERVIEW 0.005
/* Relative, on both means. Measured: 0 run to run; <= 0.06% (HDR) and 0.011% (final) with the
 * camera 1e-5 m off; 0.59% with llvmpipe's other texture filter (GALLIVM_PERF=no_aos_sampling,
 * a different sampler implementation, which changes 3-15% of pixels beyond the HDR tolerance).
 * Smallest effect to catch: exposure x1.05 moves the final mean +2.05% (closeup) to +3.4%. */
#define HG_MEAN_TOL 0.01

static bool updating(void) {
    const char *u = getenv("NC_UPDATE_GOLDENS");
    return u && !strcmp(u, "1");
}

typedef struct hg_stats {
    long failing;   /* pixels outside the neighbourhood bounds (the check) */
    long failing1;  /* pixels beyond the tolerance of the same pixel alone (printed: what the
                     * neighbourhood forgives) */
    double worst;   /* largest excess over the neighbourhood bounds / tolerance */
    double max_rel; /* largest |a - g| / |g| over pixels with |g| above the absolute tolerance */
    long differ;    /* pixels with any channel not equal */
} hg_stats;

/* How far v lies outside the bounds that plane p gives pixel (x, y), in tolerances (HG_REL of
 * the bound it passes, plus abs_tol); 0 inside. The bounds run from the pixel's own value c
 * HG_REACH of the way to the smallest and the largest value of its 3x3 neighbourhood (clipped
 * at the border): up to half way to a neighbour's value is what an edge shifted by half a pixel
 * gives, which this forgives; a changed area (a shadow gone, a light dimmed) leaves its inner
 * pixels outside and still counts, and so does a textured surface dimmed 5%, whose half-way
 * bounds are narrower than the full neighbourhood's. */
static double hg_excess(double v, const float *p, int x, int y, int w, int h, double abs_tol) {
    double c = p[(size_t)y * w + x], lo = c, hi = c;
    for (int j = y - 1; j <= y + 1; j++)
        for (int i = x - 1; i <= x + 1; i++) {
            if (i < 0 || j < 0 || i >= w || j >= h) continue;
            double q = p[(size_t)j * w + i];
            if (!isfinite(q)) return v == q ? 0 : INFINITY;
            lo = fmin(lo, q);
            hi = fmax(hi, q);
        }
    if (!isfinite(v)) return INFINITY;
    lo = c + HG_REACH * (lo - c);
    hi = c + HG_REACH * (hi - c);
    if (v < lo) return (lo - v) / (HG_REL * fabs(lo) + abs_tol);
    if (v > hi) return (v - hi) / (HG_REL * fabs(hi) + abs_tol);
    return 0;
}

/* Compare actual RGB planes (w x h) with the golden's, both ways: each actual pixel against
 * the golden's 3x3 neighbourhood, and each golden pixel against the actual's (so a feature one
 * pixel wide that vanishes, or appears, fails too). Fills stats; err (if not NULL, w*h) gets
 * each pixel's worst excess in tolerances. */
static hg_stats hg_compare(const float *const a[3], const float *const g[3], int w, int h,
                           double abs_tol, float *err) {
    hg_stats s = {0};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t k = (size_t)y * w + x;
            double e = 0, e1 = 0;
            bool same = true;
            for (int c = 0; c < 3; c++) {
                double av = a[c][k], gv = g[c][k], d = fabs(av - gv);
                same = same && av == gv;
                if (!isfinite(av) || !isfinite(gv)) d = av == gv ? 0 : INFINITY;
                e1 = fmax(e1, d / (HG_REL * fabs(gv) + abs_tol));
                if (fabs(gv) > abs_tol && d / fabs(gv) > s.max_rel) s.max_rel = d / fabs(gv);
                e = fmax(e, hg_excess(av, g[c], x, y, w, h, abs_tol));
                e = fmax(e, hg_excess(gv, a[c], x, y, w, h, abs_tol));
            }
            s.differ += !same;
            s.failing += e > 1.0;
            s.failing1 += e1 > 1.0;
            if (e > s.worst) s.worst = e;
            if (err) err[k] = (float)e;
        }
    return s;
}

static bool write_bytes(const char *path, const uint8_t *data, size_t size) {
    FILE *fp = fopen(path, "wb");
    bool ok = fp && fwrite(data, 1, size, fp) == size;
    if (fp && fclose(fp) != 0) ok = false;
    if (!ok) fprintf(stderr, "cannot write %s: %s\n", path, strerror(errno));
    return ok;
}

/* Heat map of err: grey up to the tolerance, red beyond it (brighter the further). */
static void write_diff_png(const char *path, const float *err, int w, int h) {
    uint8_t *px = malloc((size_t)w * h * 4);
    if (!px) return;
    for (size_t k = 0; k < (size_t)w * h; k++) {
        float e = err[k];
        uint8_t *p = px + k * 4;
        if (e <= 1.0f) {
            p[0] = p[1] = p[2] = (uint8_t)(e * 96.0f);
        } else {
            p[0] = (uint8_t)fminf(255.0f, 128.0f + 16.0f * e);
            p[1] = p[2] = 0;
        }
        p[3] = 255;
    }
    nc_png_save(path, px, w, h);
    free(px);
}

/* The golden as this build writes it: the project's encoder, RGBA half (A is constant and costs
 * nothing under ZIP), a fixed capture date so that an update changes only what changed. */
static bool write_golden(const char *path, const rn_frame *f, const nc_frame_params *p) {
    char canon[4096];
    if (api_params_canonical(p, canon, sizeof canon) < 0) canon[0] = '\0';
    rn_exr_desc d = {
        .width = f->width,
        .height = f->height,
        .compression = RN_EXR_ZIP,
        .layers = RN_EXR_RGBA,
        .rgba = f->hdr,
        .focus_m = f->focus_m,
        .aperture_fstop = f->fstop,
        .focal_length_mm = f->focal_length_mm,
        .cap_date = "2026:01:01 00:00:00",
        .params = canon,
        .build = "golden",
    };
    memcpy(d.world_to_camera, f->world_to_camera, 64);
    memcpy(d.world_to_ndc, f->world_to_ndc, 64);
    uint8_t *bytes = NULL;
    size_t size = 0;
    bool ok = rn_exr_encode(&d, &bytes, &size) == RN_OK && write_bytes(path, bytes, size);
    free(bytes);
    fprintf(stderr, "golden: %s %s (%zu bytes)\n", ok ? "updated" : "FAILED to update", path, size);
    return ok;
}

/* Mean Rec.709 luminance of the RGB planes. */
static double planes_mean_lum(const float *const c[3], size_t n) {
    double s = 0;
    for (size_t k = 0; k < n; k++) s += nc_luminance(c[0][k], c[1][k], c[2][k]);
    return s / (double)n;
}

typedef struct hg_means {
    double final_lum, hdr_lum;
} hg_means;

static void means_path(char *path, size_t cap) {
    snprintf(path, cap, "%s/means_%dx%d.txt", RT_GOLDEN_DIR, HG_W, HG_H);
}

/* Read the recorded means; false when the file or a preset is missing. */
static bool read_means(hg_means m[NC_PRESET_COUNT]) {
    char path[1024], line[256], name[64];
    means_path(path, sizeof path);
    FILE *fp = fopen(path, "r");
    if (!fp) return false;
    int got = 0;
    while (fgets(line, sizeof line, fp)) {
        double a, b;
        if (line[0] == '#' || sscanf(line, "%63s %lf %lf", name, &a, &b) != 3) continue;
        for (int i = 0; i < NC_PRESET_COUNT; i++)
            if (!strcmp(name, nc_preset_names[i])) {
                m[i] = (hg_means){a, b};
                got |= 1 << i;
            }
    }
    fclose(fp);
    return got == (1 << NC_PRESET_COUNT) - 1;
}

static bool write_means(const hg_means m[NC_PRESET_COUNT]) {
    char path[1024];
    means_path(path, sizeof path);
    FILE *fp = fopen(path, "w");
    if (!fp) return false;
    fprintf(fp,
            "# written by test_render_goldens.c with NC_UPDATE_GOLDENS=1: per preset at %dx%d,"
            " the final\n# frame's mean linear luminance (8-bit sRGB decoded) and the HDR"
            " frame's mean luminance\n",
            HG_W, HG_H);
    for (int i = 0; i < NC_PRESET_COUNT; i++)
        fprintf(fp, "%s %.6f %.6f\n", nc_preset_names[i], m[i].final_lum, m[i].hdr_lum);
    bool ok = fclose(fp) == 0;
    fprintf(stderr, "golden: %s %s\n", ok ? "updated" : "FAILED to update", path);
    return ok;
}

/* NC_GOLDEN_CAM_NUDGE=<metres> moves the camera of every render here by that much (+x, +y, -z
 * from the preset's position): the proxy for another CPU's rounding used to set the tolerances
 * (1e-7 m is one float ulp of the close-up camera's coordinates). Empty when unset. */
static void nudge_query(int preset, char *q, size_t cap) {
    q[0] = '\0';
    const char *e = getenv("NC_GOLDEN_CAM_NUDGE");
    if (!e || !*e) return;
    rn_frame f;
    if (!rt_render_q(&f, NULL, "preset=%s&width=16&height=16", nc_preset_names[preset])) return;
    double j = atof(e);
    snprintf(q, cap, "&cam_pos=%.8f,%.8f,%.8f", f.cam_pos[0] + j, f.cam_pos[1] + j,
             f.cam_pos[2] - j);
    rn_frame_release(&f);
}

/* Render preset i as EXR (HDR only), encode it as the server would, decode it; on success the
 * caller frees *im and releases *f. */
static bool render_hdr(int i, const char *nudge, rn_frame *f, nc_frame_params *p, nc_exr_image *im,
                       uint8_t **bytes, size_t *size) {
    memset(im, 0, sizeof *im);
    *bytes = NULL;
    if (!rt_render_q(f, p, "preset=%s&width=%d&height=%d&format=exr&layers=rgba%s",
                     nc_preset_names[i], HG_W, HG_H, nudge))
        return false;
    NC_CHECKF(f->hdr != NULL, "%s: no HDR colour in an EXR frame", nc_preset_names[i]);
    rn_status st = f->hdr ? rn_frame_encode(rt_r, p, f, bytes, size, NULL) : RN_ERR_INVALID;
    NC_CHECKF(st == RN_OK, "%s: EXR encode: %s", nc_preset_names[i], rn_status_str(st));
    bool ok = st == RN_OK && nc_exr_decode(*bytes, *size, im, "actual.exr");
    NC_CHECKF(ok || st != RN_OK, "%s: the EXR capture does not decode", nc_preset_names[i]);
    if (ok) {
        ok = im->w == HG_W && im->h == HG_H && nc_exr_plane(im, "R") && nc_exr_plane(im, "G") &&
             nc_exr_plane(im, "B");
        NC_CHECKF(ok, "%s: EXR capture is %dx%d with %d channels, no R/G/B", nc_preset_names[i],
                  im->w, im->h, im->nch);
    }
    if (!ok) {
        nc_exr_image_free(im);
        free(*bytes);
        *bytes = NULL;
        rn_frame_release(f);
    }
    return ok;
}

static void test_hdr_goldens_and_means(void) {
    hg_means rec[NC_PRESET_COUNT], now[NC_PRESET_COUNT];
    memset(rec, 0, sizeof rec);
    memset(now, 0, sizeof now);
    bool have_means = read_means(rec);
    if (!updating())
        NC_CHECKF(have_means,
                  "golden means missing or incomplete (NC_UPDATE_GOLDENS=1 writes them)");
    const size_t n = (size_t)HG_W * HG_H;
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        const char *name = nc_preset_names[i];
        char nudge[128];
        nudge_query(i, nudge, sizeof nudge);
        rn_frame f;
        nc_frame_params p;
        nc_exr_image im;
        uint8_t *bytes = NULL;
        size_t size = 0;
        if (!render_hdr(i, nudge, &f, &p, &im, &bytes, &size)) continue;
        const float *a[3] = {nc_exr_plane(&im, "R"), nc_exr_plane(&im, "G"),
                             nc_exr_plane(&im, "B")};
        double exposure = 1.0 / (1.2 * exp2(f.ev100));
        double abs_tol = HG_ABS / exposure;
        now[i].hdr_lum = planes_mean_lum(a, n);

        char path[1024];
        snprintf(path, sizeof path, "%s/%s_hdr_%dx%d.exr", RT_GOLDEN_DIR, name, HG_W, HG_H);
        if (updating()) {
            NC_CHECK(write_golden(path, &f, &p));
        } else {
            uint8_t *gb = NULL;
            size_t gsize = 0;
            nc_exr_image g;
            memset(&g, 0, sizeof g);
            bool loaded = rt_read_file(path, &gb, &gsize) && nc_exr_decode(gb, gsize, &g, path);
            const float *gp[3] = {NULL, NULL, NULL};
            if (loaded) {
                gp[0] = nc_exr_plane(&g, "R"), gp[1] = nc_exr_plane(&g, "G");
                gp[2] = nc_exr_plane(&g, "B");
            }
            bool ok = loaded && g.w == HG_W && g.h == HG_H && gp[0] && gp[1] && gp[2];
            NC_CHECKF(ok,
                      "golden %s: cannot load it, or not %dx%d RGB (NC_UPDATE_GOLDENS=1 writes"
                      " it)",
                      path, HG_W, HG_H);
            float *err = calloc(n, sizeof(float));
            NC_REQUIRE(err);
            if (ok) {
                double max_fail = i == NC_PRESET_OVERVIEW ? HG_MAX_FAIL_OVERVIEW : HG_MAX_FAIL;
                hg_stats s = hg_compare(a, gp, HG_W, HG_H, abs_tol, err);
                printf("  %-8s HDR vs golden: %ld pixels differ, %ld (%.3f%%) beyond %.0f%% + %.4g "
                       "alone, %ld (%.3f%%) outside the 3x3 bounds (allowed %.3f%%), worst "
                       "%.2fx tolerance, largest relative difference %.3g\n",
                       name, s.differ, s.failing1, 100.0 * s.failing1 / n, HG_REL * 100, abs_tol,
                       s.failing, 100.0 * s.failing / n, max_fail * 100, s.worst, s.max_rel);
                ok = s.failing <= (long)(max_fail * n);
                NC_CHECKF(ok, "%s: %ld pixels beyond the HDR golden's tolerance (allowed %ld), %s",
                          name, s.failing, (long)(max_fail * n), rn_renderer_device_name(rt_r));
            }
            if (!ok && RT_OUT_DIR) {
                char out[1200];
                snprintf(out, sizeof out, "%s/%s_hdr_%dx%d.actual.exr", RT_OUT_DIR, name, HG_W,
                         HG_H);
                write_bytes(out, bytes, size);
                if (loaded) {
                    snprintf(out, sizeof out, "%s/%s_hdr_%dx%d.diff.png", RT_OUT_DIR, name, HG_W,
                             HG_H);
                    write_diff_png(out, err, HG_W, HG_H);
                }
                fprintf(stderr, "  artefacts: %s/%s_hdr_%dx%d.{actual.exr,diff.png}\n", RT_OUT_DIR,
                        name, HG_W, HG_H);
            }
            free(err);
            nc_exr_image_free(&g);
            free(gb);
        }
        nc_exr_image_free(&im);
        free(bytes);
        rn_frame_release(&f);

        /* the final view of the same request: exposure and the tonemapper included */
        rn_frame v;
        if (!rt_render_q(&v, NULL, "preset=%s&width=%d&height=%d%s", name, HG_W, HG_H, nudge))
            continue;
        now[i].final_lum = rt_mean_lum(&v);
        rn_frame_release(&v);
        if (updating() || !have_means) continue;
        double df = now[i].final_lum / rec[i].final_lum - 1,
               dh = now[i].hdr_lum / rec[i].hdr_lum - 1;
        printf("  %-8s mean luminance: final %.5f (golden %.5f, %+.3f%%), HDR %.5f (golden %.5f, "
               "%+.3f%%)\n",
               name, now[i].final_lum, rec[i].final_lum, 100 * df, now[i].hdr_lum, rec[i].hdr_lum,
               100 * dh);
        NC_CHECKF(fabs(df) <= HG_MEAN_TOL,
                  "%s: final mean luminance %.5f is %+.2f%% off the "
                  "golden %.5f (allowed %.0f%%)",
                  name, now[i].final_lum, 100 * df, rec[i].final_lum, 100 * HG_MEAN_TOL);
        NC_CHECKF(fabs(dh) <= HG_MEAN_TOL,
                  "%s: HDR mean luminance %.5f is %+.2f%% off the "
                  "golden %.5f (allowed %.0f%%)",
                  name, now[i].hdr_lum, 100 * dh, rec[i].hdr_lum, 100 * HG_MEAN_TOL);
    }
    if (updating()) NC_CHECK(write_means(now));
}

/* The G-buffer debug views (the 1x resolve of the 4x G-buffer, then debug_view.frag) of two
 * presets at 160x90 against PNG goldens: no lighting, so nothing but geometry and materials. */
#define DV_W 160
#define DV_H 90
/* Measured with NC_GOLDEN_CAM_NUDGE, pixels (of 14400) beyond 2/255 in the worst of the six
 * views, and the largest difference: 1e-7 m: 0 (max diff 2), 1e-6: 1 (closeup albedo, 20),
 * 1e-5: 12 (closeup normal, 135). Changes caught here, the weakest view each: albedo written
 * linear 13024, depth scaled 13024, normal octahedron sign 1811, the G-buffer resolve taking
 * the farthest sample 1197 (2110 at most; the HDR frame does not see it), the last row dropped
 * 160. 0.2% (28 pixels) sits 2.3x above the 1e-5 proxy and 5.7x under that last row. */
#define DV_TOL 2          /* per channel, of 255 */
#define DV_MAX_FAIL 0.002 /* fraction of pixels beyond it */
static void test_debug_view_goldens(void) {
    static const char *const views[] = {"albedo", "normal", "depth"};
    static const int presets[] = {NC_PRESET_CLOSEUP, NC_PRESET_STREET};
    for (int pi = 0; pi < 2; pi++)
        for (int vi = 0; vi < 3; vi++) {
            const char *name = nc_preset_names[presets[pi]];
            char nudge[128];
            nudge_query(presets[pi], nudge, sizeof nudge);
            rn_frame f;
            if (!rt_render_q(&f, NULL, "preset=%s&width=%d&height=%d&view=%s%s", name, DV_W, DV_H,
                             views[vi], nudge))
                continue;
            char path[1024];
            snprintf(path, sizeof path, "%s/%s_%s_%dx%d.png", RT_GOLDEN_DIR, name, views[vi], DV_W,
                     DV_H);
            /* one compare, printed whether it passes or not (the margins); nc_golden_check
             * only to update the golden, to report a missing one, or after a mismatch to write
             * the .actual/.diff PNGs */
            uint8_t *g = NULL;
            int gw = 0, gh = 0;
            bool loaded =
                !updating() && nc_png_load(path, &g, &gw, &gh) && gw == DV_W && gh == DV_H;
            if (loaded) {
                nc_img_diff d = nc_image_compare(g, f.rgba8, DV_W, DV_H, DV_TOL);
                printf("  %-8s view=%-6s vs golden: %ld (%.3f%%) beyond %d/255 (allowed %.2f%%), "
                       "max diff %d\n",
                       name, views[vi], d.failing, 100 * d.fail_fraction, DV_TOL, 100 * DV_MAX_FAIL,
                       d.max_diff);
                bool ok = d.fail_fraction <= DV_MAX_FAIL;
                NC_CHECKF(ok, "golden %s: %ld pixels beyond %d/255 (allowed %.2f%%), %s", path,
                          d.failing, DV_TOL, 100 * DV_MAX_FAIL, rn_renderer_device_name(rt_r));
                if (!ok)
                    nc_golden_check(path, f.rgba8, DV_W, DV_H, DV_TOL, DV_MAX_FAIL, RT_OUT_DIR);
            } else {
                NC_CHECKF(nc_golden_check(path, f.rgba8, f.width, f.height, DV_TOL, DV_MAX_FAIL,
                                          RT_OUT_DIR),
                          "golden %s", path);
            }
            free(g);
            rn_frame_release(&f);
        }
}

int main(void) {
    rt_begin();
    RT_RUN(test_hdr_goldens_and_means);
    RT_RUN(test_debug_view_goldens);
    return rt_end();
}
