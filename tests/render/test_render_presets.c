/* test_render_presets.c — every camera preset of the street scene and the calibration scene
 * renders; PNG and JPEG bytes decode to the asked size and to the frame's pixels; the mean
 * luminance of each preset is plausible for a night street (neither black nor blown out); the
 * calibration spheres appear exactly where the frame's camera projects them on a black
 * background; small golden images of each preset match within a per-channel tolerance
 * (NC_UPDATE_GOLDENS=1 rewrites them); and quality= changes the JPEG's size and error. The goldens
 * that see a 5% change (HDR, mean luminance) are test_render_goldens.c's. */
#include "rt_common.h"

#ifndef RT_GOLDEN_DIR
#error "RT_GOLDEN_DIR must point at tests/render/golden"
#endif
#ifndef RT_OUT_DIR
#define RT_OUT_DIR NULL
#endif

#define GOLD_W 160
#define GOLD_H 90
#define GOLD_TOL 8         /* per channel, of 255 */
#define GOLD_MAX_FAIL 0.01 /* fraction of pixels allowed beyond the tolerance */

/* Decode PNG and JPEG encodings of f (through rn_frame_encode, exactly what the server sends)
 * and compare them with the frame's pixels. */
static void check_encodings(const rn_frame *f, nc_frame_params p, const char *what) {
    size_t npx = (size_t)f->width * f->height;
    p.format = NC_FORMAT_PNG;
    uint8_t *bytes = NULL, *dec = NULL;
    size_t size = 0;
    int w = 0, h = 0;
    NC_REQUIRE(rn_frame_encode(rt_r, &p, f, &bytes, &size, NULL) == RN_OK);
    NC_CHECKF(size > 8 && memcmp(bytes, "\x89PNG\r\n\x1a\n", 8) == 0, "%s: PNG signature", what);
    NC_CHECKF(rn_png_decode(bytes, size, &dec, &w, &h) == RN_OK, "%s: PNG decodes", what);
    NC_CHECKF(w == f->width && h == f->height, "%s: PNG is %dx%d, asked %dx%d", what, w, h,
              f->width, f->height);
    if (dec && w == f->width && h == f->height)
        NC_CHECKF(memcmp(dec, f->rgba8, npx * 4) == 0,
                  "%s: PNG pixels differ from the frame (lossless)", what);
    free(bytes);
    free(dec);
    bytes = dec = NULL;

    p.format = NC_FORMAT_JPEG;
    NC_REQUIRE(rn_frame_encode(rt_r, &p, f, &bytes, &size, NULL) == RN_OK);
    NC_CHECKF(size > 3 && bytes[0] == 0xff && bytes[1] == 0xd8 && bytes[2] == 0xff, "%s: JPEG SOI",
              what);
    NC_CHECKF(rn_jpeg_decode(bytes, size, &dec, &w, &h) == RN_OK, "%s: JPEG decodes", what);
    NC_CHECKF(w == f->width && h == f->height, "%s: JPEG is %dx%d, asked %dx%d", what, w, h,
              f->width, f->height);
    if (dec && w == f->width && h == f->height) {
        nc_img_diff d = nc_image_compare(dec, f->rgba8, w, h, 255);
        /* q85 4:2:0 of a noisy night frame: well above 28 dB, far below "identical" */
        NC_CHECKF(d.psnr > 28.0, "%s: JPEG PSNR %.1f dB", what, d.psnr);
    }
    free(bytes);
    free(dec);
}

/* Every preset at the golden size: renders, encodes, plausible luminance, golden match. */
static void test_presets_and_goldens(void) {
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        rn_frame f;
        nc_frame_params p;
        if (!rt_render_q(&f, &p, "preset=%s&width=%d&height=%d", nc_preset_names[i], GOLD_W,
                         GOLD_H))
            continue;
        double mean = rt_mean_lum(&f);
        long black = 0, white = 0;
        for (size_t k = 0; k < (size_t)GOLD_W * GOLD_H; k++) {
            const uint8_t *px = f.rgba8 + k * 4;
            black += px[0] <= 2 && px[1] <= 2 && px[2] <= 2;
            white += px[0] >= 253 && px[1] >= 253 && px[2] >= 253;
            NC_CHECKF(px[3] == 255, "%s: alpha %d at pixel %zu", nc_preset_names[i], px[3], k);
            if (px[3] != 255) break;
        }
        printf("preset %-9s mean linear luminance %.4f, black %.1f%%, white %.1f%%, %.0f ms GPU\n",
               nc_preset_names[i], mean, 100.0 * black / (GOLD_W * GOLD_H),
               100.0 * white / (GOLD_W * GOLD_H), f.gpu_ms);
        /* a night street: dark overall but with lit content; never black, never blown out */
        NC_CHECKF(mean > 0.005 && mean < 0.35, "%s: mean luminance %.4f", nc_preset_names[i], mean);
        NC_CHECKF(black < GOLD_W * GOLD_H / 2, "%s: %ld black pixels", nc_preset_names[i], black);
        NC_CHECKF(white < GOLD_W * GOLD_H / 20, "%s: %ld white pixels", nc_preset_names[i], white);
        check_encodings(&f, p, nc_preset_names[i]);
        char path[1024];
        snprintf(path, sizeof path, "%s/%s_%dx%d.png", RT_GOLDEN_DIR, nc_preset_names[i], GOLD_W,
                 GOLD_H);
        NC_CHECKF(
            nc_golden_check(path, f.rgba8, f.width, f.height, GOLD_TOL, GOLD_MAX_FAIL, RT_OUT_DIR),
            "golden %s", path);
        rn_frame_release(&f);
    }
}

/* An odd size (stride and 4:2:0 edge cases) through format=jpeg and format=png: the asked size,
 * and the 8-bit frame does not depend on the output format. */
static void test_odd_size_formats(void) {
    rn_frame a, b;
    nc_frame_params pa, pb;
    if (!rt_render_q(&a, &pa, "preset=street&width=203&height=117&format=png")) return;
    if (rt_render_q(&b, &pb, "preset=street&width=203&height=117&format=jpeg")) {
        NC_CHECK(rt_same_rgba(&a, &b));
        NC_CHECK(b.hdr == NULL && b.depth == NULL); /* readback only of what the request needs */
        check_encodings(&b, pb, "street 203x117 jpeg");
        uint8_t *bytes = NULL;
        size_t size = 0;
        NC_CHECK(rn_frame_encode(rt_r, &pb, &b, &bytes, &size, NULL) == RN_OK && size > 0 &&
                 bytes[0] == 0xff);
        free(bytes);
    }
    check_encodings(&a, pa, "street 203x117 png");
    rn_frame_release(&a);
    rn_frame_release(&b);
}

/* quality= reaches the JPEG encoder through rn_frame_encode (what the server calls): the street
 * at 203x117 encoded at quality 20 and 95 differs in size and error the way quality should. */
static void test_jpeg_quality_honoured(void) {
    rn_frame f;
    nc_frame_params p;
    if (!rt_render_q(&f, &p, "preset=street&width=203&height=117&format=jpeg")) return;
    size_t size[2] = {0, 0};
    double psnr[2] = {0, 0};
    static const int q[2] = {20, 95};
    for (int i = 0; i < 2; i++) {
        p.quality = q[i];
        uint8_t *bytes = NULL, *dec = NULL;
        int w = 0, h = 0;
        NC_CHECK(rn_frame_encode(rt_r, &p, &f, &bytes, &size[i], NULL) == RN_OK);
        if (bytes && rn_jpeg_decode(bytes, size[i], &dec, &w, &h) == RN_OK && w == f.width &&
            h == f.height)
            psnr[i] = nc_image_compare(dec, f.rgba8, w, h, 255).psnr;
        free(bytes);
        free(dec);
    }
    printf("  street 203x117 JPEG: quality 20 %zu bytes %.1f dB, quality 95 %zu bytes %.1f dB\n",
           size[0], psnr[0], size[1], psnr[1]);
    /* measured: 2230 bytes 28.8 dB vs 10714 bytes 36.7 dB; one fixed quality gives equal sizes */
    NC_CHECKF(size[1] > 2 * size[0] && psnr[1] > psnr[0] + 4.0,
              "quality 20: %zu bytes %.1f dB; quality 95: %zu bytes %.1f dB", size[0], psnr[0],
              size[1], psnr[1]);
    rn_frame_release(&f);
}

/* Calibration scene: black background, no lights; the five emissive spheres (radiance 1000)
 * sit where API.md places them. Projected with the frame's own camera, the near ones (over a
 * pixel wide here) must be bright, and almost every other pixel black. */
static void test_calibration(void) {
    const int W = 1280, H = 720; /* the 2 m sphere is 2 px wide only at 720 rows */
    rn_frame f;
    if (!rt_render_q(&f, NULL, "scene=calibration&width=%d&height=%d&effects=-dof", W, H)) return;
    NC_CHECKF(fabsf(f.fov_deg - 40.f) < 1e-3f, "calibration fov %g", f.fov_deg);
    NC_CHECK(fabsf(f.cam_pos[0]) < 1e-6f && fabsf(f.cam_pos[1]) < 1e-6f &&
             fabsf(f.cam_pos[2]) < 1e-6f);
    static const double dist[5] = {1, 2, 4, 8, 16}, kk[5] = {0.2, 0.1, 0, -0.1, -0.2};
    uint8_t *mask = calloc((size_t)W * H, 1);
    NC_REQUIRE(mask);
    int seen = 0;
    for (int i = 0; i < 5; i++) {
        double c[3] = {-0.5 * dist[i] * kk[i], 0, -dist[i]}, x = 0, y = 0, vd = 1;
        NC_CHECK(rt_project(&f, c, &x, &y, &vd));
        /* expected on-screen diameter of a 2 mm radius sphere */
        double px_per_m = H / (2.0 * tan(20.0 * M_PI / 180.0) * vd);
        double diam = 0.004 * px_per_m;
        int best = 0;
        for (int dy = -3; dy <= 3; dy++)
            for (int dx = -3; dx <= 3; dx++) {
                int xi = (int)floor(x) + dx, yi = (int)floor(y) + dy;
                if (xi < 0 || yi < 0 || xi >= W || yi >= H) continue;
                mask[(size_t)yi * W + xi] = 1;
                const uint8_t *p = f.rgba8 + ((size_t)yi * W + xi) * 4;
                int m = p[0] < p[1] ? p[0] : p[1];
                m = m < p[2] ? m : p[2];
                if (m > best) best = m;
            }
        printf("calibration sphere d=%2.0f m at pixel (%.1f, %.1f), %.2f px wide, brightest %d\n",
               dist[i], x, y, diam, best);
        if (diam >= 2.0)
            NC_CHECKF(best >= 200, "sphere at %g m: brightest %d near (%.1f, %.1f)", dist[i], best,
                      x, y);
        seen += best >= 200;
    }
    NC_CHECK(seen >= 2);
    long lit = 0;
    for (size_t k = 0; k < (size_t)W * H; k++) {
        const uint8_t *p = f.rgba8 + k * 4;
        if (!mask[k] && (p[0] > 2 || p[1] > 2 || p[2] > 2)) lit++;
    }
    /* nothing but the spheres: the dither may lift black by at most one code */
    NC_CHECKF(lit == 0, "%ld pixels lit away from the spheres", lit);
    free(mask);
    rn_frame_release(&f);
}

/* Levels of detail: where the character is far (street, overview) it is drawn coarser, which
 * changes some pixels (so the levels are in use) but leaves the frame as the full-detail one
 * within the golden tolerance on all but a few of its pixels; at closeup and puddle the levels
 * drawn resolve every triangle, and the frame changes by at most that as well. */
static void test_lod_matches_full_detail(void) {
    static const char *const presets[] = {"street", "overview", "closeup", "puddle"};
    for (int i = 0; i < 4; i++) {
        rn_frame a, b;
        NC_REQUIRE(rt_render_q(&a, NULL, "preset=%s&width=640&height=360", presets[i]));
        rn_renderer_set_lod(rt_r, false);
        bool ok = rt_render_q(&b, NULL, "preset=%s&width=640&height=360", presets[i]);
        rn_renderer_set_lod(rt_r, true);
        NC_REQUIRE(ok);
        long n = (long)a.width * a.height,
             beyond = rt_count_diff_pixels(a.rgba8, b.rgba8, a.width, a.height, GOLD_TOL),
             changed = rt_count_diff_pixels(a.rgba8, b.rgba8, a.width, a.height, 0);
        printf("  %-8s: levels of detail change %ld pixels, %ld beyond %d/255\n", presets[i],
               changed, beyond, GOLD_TOL);
        NC_CHECKF(beyond <= n / 2000, "%s: %ld pixels beyond %d/255 of the full-detail frame",
                  presets[i], beyond, GOLD_TOL);
        if (i < 2) NC_CHECKF(changed > 0, "%s: the character is drawn at full detail", presets[i]);
        rn_frame_release(&a);
        rn_frame_release(&b);
    }
}

int main(void) {
    rt_begin();
    RT_RUN(test_presets_and_goldens);
    RT_RUN(test_odd_size_formats);
    RT_RUN(test_jpeg_quality_honoured);
    RT_RUN(test_calibration);
    RT_RUN(test_lod_matches_full_detail);
    return rt_end();
}
