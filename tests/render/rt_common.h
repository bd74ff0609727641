/* rt_common.h — shared helpers of the render tests (label `render`): one validating renderer per
 * executable, parameters from query strings through the real api/ parser, frame and image
 * measurements, and the camera projection of the frame the renderer reports. Every executable
 * calls rt_begin() first (exit 77 only when no Vulkan device exists) and rt_end() last, which
 * fails the run if the validation layers reported anything. Header-only: each test is one .c. */
#ifndef RT_COMMON_H
#define RT_COMMON_H

#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "nc_image.h"
#include "nc_test.h"
#include "renderer/capture/rn_capture.h"
#include "renderer/rn.h"
#include "renderer/rn_heap.h"

static rn_renderer *rt_r;

/* A hung frame (a corrupted command stream loops on the device; a fence that never signals)
 * fails the run within a minute instead of at CTest's timeout: each RT_RUN test gets
 * RT_WATCHDOG_S seconds, ten times the slowest one's time here. */
#define RT_WATCHDOG_S 45
static const char *volatile rt_cur_test = "rt_begin";

static inline void rt_watchdog(int sig) {
    (void)sig;
    const char *a = "FAIL watchdog: ", *b = " did not finish (hung render?)\n";
    ssize_t w = write(2, a, strlen(a));
    w += write(2, rt_cur_test, strlen(rt_cur_test));
    w += write(2, b, strlen(b));
    (void)w;
    _exit(1);
}

static inline void rt_log(void *user, rn_log_level level, const char *msg) {
    (void)user;
    /* debug/info chatter would drown the test output; warnings and errors (validation messages
     * included) are what a failing run needs to show */
    if (level >= RN_LOG_WARN)
        fprintf(stderr, "[renderer %s] %s\n", level == RN_LOG_WARN ? "warn" : "error", msg);
}

static inline double rt_now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* Create the validating renderer. Exits 77 only for RN_ERR_NO_DEVICE; any other failure is a
 * test failure (exit 1). */
static inline void rt_begin(void) {
    rn_heap_tune(); /* as the nocturne command does: the same heap behaviour, timings, growth */
    signal(SIGALRM, rt_watchdog);
    alarm(RT_WATCHDOG_S);
    rn_renderer_desc d = {.validate = true, .log = rt_log};
    double t0 = rt_now_ms();
    rn_status st = rn_renderer_create(&d, &rt_r);
    if (st == RN_ERR_NO_DEVICE) {
        fprintf(stderr, "no Vulkan device: skipping\n");
        exit(NC_SKIP);
    }
    if (st != RN_OK) {
        fprintf(stderr, "rn_renderer_create: %s\n", rn_status_str(st));
        exit(1);
    }
#ifdef RT_OUT_DIR
    mkdir(RT_OUT_DIR, 0777); /* failure artefacts (golden .actual/.diff, debug frames) go here */
#endif
    fprintf(stderr, "device: %s, renderer created in %.0f ms\n", rn_renderer_device_name(rt_r),
            rt_now_ms() - t0);
}

/* Validation errors fail the run whatever the individual tests said. */
static inline int rt_end(void) {
    uint32_t ve = rn_renderer_validation_errors(rt_r);
    if (ve) {
        fprintf(stderr, "%u Vulkan validation errors in this run\n", ve);
        if (!nc_test_failed_) nc_test_failed_++;
    }
    rt_cur_test = "rt_end";
    alarm(RT_WATCHDOG_S);
    rn_renderer_destroy(rt_r);
    rt_r = NULL;
    return nc_test_finish();
}

/* NC_RUN plus a per-test validation check, so a validation error is pinned on the test whose
 * renders caused it (rt_end still fails the run on the total), under the watchdog. */
#define RT_RUN(fn)                                                                                 \
    do {                                                                                           \
        uint32_t ve0_ = rn_renderer_validation_errors(rt_r);                                       \
        double t0_ = rt_now_ms();                                                                  \
        nc_test_cur_fail_ = 0;                                                                     \
        rt_cur_test = #fn;                                                                         \
        alarm(RT_WATCHDOG_S);                                                                      \
        fn();                                                                                      \
        alarm(0);                                                                                  \
        uint32_t ve1_ = rn_renderer_validation_errors(rt_r);                                       \
        NC_CHECKF(ve1_ == ve0_, "%u validation errors during %s", ve1_ - ve0_, #fn);               \
        if (nc_test_cur_fail_) {                                                                   \
            nc_test_failed_++;                                                                     \
            fprintf(stderr, "FAIL %s (%.0f ms)\n", #fn, rt_now_ms() - t0_);                        \
        } else {                                                                                   \
            nc_test_passed_++;                                                                     \
            fprintf(stderr, "ok   %s (%.0f ms)\n", #fn, rt_now_ms() - t0_);                        \
        }                                                                                          \
    } while (0)

/* Parameters: API defaults, then the query string (the same parser the server uses). A query
 * the parser rejects is a bug in the test: it fails loudly. */
static inline bool rt_params(nc_frame_params *p, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static inline bool rt_params(nc_frame_params *p, const char *fmt, ...) {
    char q[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(q, sizeof q, fmt, ap);
    va_end(ap);
    api_params_defaults(p);
    api_errors e;
    memset(&e, 0, sizeof e);
    bool ok = api_params_parse_query(q, strlen(q), p, &e);
    if (!ok) {
        fprintf(stderr, "query '%s' rejected: %s\n", q, e.title);
        for (int i = 0; i < e.count; i++)
            fprintf(stderr, "  %s: %s\n", e.params[i].name, e.params[i].reason);
    }
    NC_CHECKF(ok, "parse '%s'", q);
    return ok;
}

/* Render p into *f; on failure records a check failure (with the status) and returns false. */
static inline bool rt_render_p(const nc_frame_params *p, rn_frame *f) {
    rn_status st = rn_render(rt_r, p, f);
    NC_CHECKF(st == RN_OK, "rn_render: %s", rn_status_str(st));
    if (st != RN_OK) return false;
    bool need_rgba = p->format != NC_FORMAT_EXR;
    NC_CHECKF(f->width == p->width && f->height == p->height, "frame %dx%d, asked %dx%d", f->width,
              f->height, p->width, p->height);
    NC_CHECKF(!need_rgba || f->rgba8, "no rgba8 for a %s frame", nc_format_names[p->format]);
    return f->width == p->width && f->height == p->height && (!need_rgba || f->rgba8);
}

/* Render from a query string; p may be NULL. */
static inline bool rt_render_q(rn_frame *f, nc_frame_params *pout, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static inline bool rt_render_q(rn_frame *f, nc_frame_params *pout, const char *fmt, ...) {
    char q[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(q, sizeof q, fmt, ap);
    va_end(ap);
    nc_frame_params p;
    memset(f, 0, sizeof *f);
    if (!rt_params(&p, "%s", q)) return false;
    if (pout) *pout = p;
    bool ok = rt_render_p(&p, f);
    if (!ok) fprintf(stderr, "  (query: %s)\n", q);
    return ok;
}

/* ---- measurements on RGBA8 frames ---- */

static inline double rt_mean_lum(const rn_frame *f) {
    return nc_mean_luminance(f->rgba8, f->width, f->height, 0, 0, f->width, f->height);
}

/* Mean linear luminance of a (2r+1)^2 patch centred on pixel (x, y); -1 if it leaves the image. */
static inline double rt_patch_lum(const rn_frame *f, int x, int y, int r) {
    if (x - r < 0 || y - r < 0 || x + r >= f->width || y + r >= f->height) return -1;
    return nc_mean_luminance(f->rgba8, f->width, f->height, x - r, y - r, 2 * r + 1, 2 * r + 1);
}

static inline long rt_count_diff_pixels(const uint8_t *a, const uint8_t *b, int w, int h, int tol) {
    return nc_image_compare(a, b, w, h, tol).failing;
}

static inline bool rt_same_rgba(const rn_frame *a, const rn_frame *b) {
    return a->rgba8 && b->rgba8 && a->width == b->width && a->height == b->height &&
           memcmp(a->rgba8, b->rgba8, (size_t)a->width * a->height * 4) == 0;
}

/* Luminance of one pixel, as an sRGB-encoded value 0..255 (so tolerances read in 8-bit codes). */
static inline double rt_pixel_lum_code(const uint8_t *px) {
    double y = nc_luminance(nc_srgb_to_linear(px[0] / 255.0), nc_srgb_to_linear(px[1] / 255.0),
                            nc_srgb_to_linear(px[2] / 255.0));
    double s = y <= 0.0031308 ? 12.92 * y : 1.055 * pow(y, 1 / 2.4) - 0.055;
    return s * 255.0;
}

/* ---- the thin lens of API.md, computed without the renderer ----
 * c = f^2 / (N (S - f)) * |d - S| / d on a 36x24 mm sensor, scaled by image height / 24 mm;
 * signed as the EXR coc.Y layer is: + behind the focus, - in front. Sky (d = +inf) has the
 * limit f^2 / (N (S - f)). The one place the sensor appears: a sensor change is one edit here. */
#define RT_SENSOR_H_MM 24.0

/* The focal length a vertical fov gives on the sensor (API.md: focal_length "from fov"). */
static inline double rt_focal_mm_from_fov(double fov_deg) {
    return 0.5 * RT_SENSOR_H_MM / tan(fov_deg * M_PI / 360.0);
}

static inline double rt_thin_lens_coc_px(double focal_mm, double fstop, double focus_m,
                                         double depth_m, int height_px) {
    double f = focal_mm, S = focus_m * 1000.0, d = depth_m * 1000.0;
    double k = f * f / (fstop * (S - f));
    double c_mm = isinf(d) ? k : k * fabs(d - S) / d;
    double px = c_mm * height_px / RT_SENSOR_H_MM;
    return d >= S ? px : -px;
}

/* ---- the frame's camera ----
 * rn_frame.world_to_ndc / world_to_camera are row-major in OpenEXR's row-vector convention
 * (p' = p * M), i.e. element [row i][col j] multiplies component i into output j. Clip space is
 * Vulkan's: x right, y down, reverse Z with an infinite far plane (w = view distance). */
static inline void rt_xform(const float m[16], const double p[3], double out[4]) {
    for (int j = 0; j < 4; j++)
        out[j] = p[0] * m[0 * 4 + j] + p[1] * m[1 * 4 + j] + p[2] * m[2 * 4 + j] + m[3 * 4 + j];
}

/* Project world point p into pixel coordinates (continuous, pixel centres at +0.5). Returns
 * false behind the camera. *view_dist gets the camera-space depth (may be NULL). */
static inline bool rt_project(const rn_frame *f, const double p[3], double *px, double *py,
                              double *view_dist) {
    double c[4];
    rt_xform(f->world_to_ndc, p, c);
    if (c[3] <= 1e-6) return false;
    *px = (c[0] / c[3] * 0.5 + 0.5) * f->width;
    *py = (c[1] / c[3] * 0.5 + 0.5) * f->height;
    if (view_dist) *view_dist = c[3];
    return true;
}

/* ---- files and subprocesses ---- */

static inline bool rt_read_file(const char *path, uint8_t **data, size_t *size) {
    FILE *fp = fopen(path, "rb");
    if (!fp) return false;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    *data = malloc(n > 0 ? (size_t)n : 1);
    bool ok = *data && n >= 0 && fread(*data, 1, (size_t)n, fp) == (size_t)n;
    fclose(fp);
    if (!ok) {
        free(*data);
        *data = NULL;
        return false;
    }
    *size = (size_t)n;
    return true;
}

#endif
