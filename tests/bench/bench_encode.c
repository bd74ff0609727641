/* bench_encode.c — encode cost of a render-like 1280x720 frame in every capture format, to keep
 * DESIGN.md's encode budget honest (JPEG <= 3 ms and PNG <= 25 ms for live frames). Not a test:
 * timings on the shared 2-core hosts vary; compare rows of one run with each other.
 * Usage: bench_encode [runs]   (default 9; prints median and minimum per format) */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rn_capture.h"

enum { W = 1280, H = 720, MAX_RUNS = 101 };

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static uint32_t rng_next(uint32_t *s) {
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x;
}

/* A night-street-like frame in linear HDR: a dark vertical gradient sky, a facade with a grid of
 * lit windows (hard edges), a glowing disc (a lamp, values far above 1), a smooth shaded sphere,
 * and per-pixel grain like the stochastic passes leave. Also the G-buffer layers an EXR holds. */
static void synth(float *rgba, float *depth, float *normal, float *albedo, float *coc,
                  uint8_t *srgb8) {
    uint32_t seed = 0x9e3779b9u;
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++) {
            size_t i = (size_t)y * W + x;
            float u = (float)x / W, v = (float)y / H;
            float r = 0.02f + 0.05f * (1 - v), g = 0.025f + 0.06f * (1 - v),
                  b = 0.06f + 0.12f * (1 - v);
            float z = 60.0f, nx = 0, ny = 0, nz = 1, ar = 0.1f, ag = 0.1f, ab = 0.12f;
            if (u > 0.55f && v > 0.1f && v < 0.8f) { /* facade */
                r = 0.08f + 0.02f * u, g = 0.06f, b = 0.05f;
                ar = 0.4f, ag = 0.3f, ab = 0.25f, z = 20.0f - 8 * u, nx = -0.7f, nz = 0.7f;
                int wx = (int)((u - 0.55f) * 40), wy = (int)((v - 0.1f) * 30);
                float fx = (u - 0.55f) * 40 - wx, fy = (v - 0.1f) * 30 - wy;
                if (fx > 0.2f && fx < 0.8f && fy > 0.25f && fy < 0.75f &&
                    ((wx * 7 + wy * 3) % 5) != 0) {
                    float warm = 0.6f + 0.4f * (float)((wx * 13 + wy * 5) % 7) / 6;
                    r = 2.2f * warm, g = 1.5f * warm, b = 0.6f * warm; /* lit window */
                }
            }
            if (v > 0.8f) { /* wet street */
                float t = (v - 0.8f) / 0.2f;
                r = 0.03f + 0.1f * t * t, g = 0.03f + 0.08f * t * t, b = 0.04f + 0.07f * t * t;
                z = 3.0f + 30.0f * (1 - t), nx = 0, ny = 1, nz = 0, ar = ag = ab = 0.15f;
            }
            float dx = u - 0.3f, dy = (v - 0.45f) * H / W;
            float d2 = dx * dx + dy * dy;
            if (d2 < 0.12f * 0.12f) { /* shaded sphere (the head, roughly) */
                float sx = dx / 0.12f, sy = dy / 0.12f, sz = sqrtf(fmaxf(0, 1 - sx * sx - sy * sy));
                float l = fmaxf(0, -0.5f * sx - 0.4f * sy + 0.77f * sz);
                r = 0.02f + 0.8f * l, g = 0.015f + 0.55f * l, b = 0.01f + 0.45f * l;
                z = 1.2f - 0.1f * sz, nx = sx, ny = -sy, nz = sz, ar = 0.8f, ag = 0.55f, ab = 0.45f;
            }
            float lx = u - 0.45f, ly = (v - 0.2f) * H / W, ld = sqrtf(lx * lx + ly * ly);
            float glow = 0.0008f / (ld * ld + 0.0004f); /* street lamp: up to ~2 */
            r += glow * 1.0f, g += glow * 0.8f, b += glow * 0.5f;
            if (ld < 0.006f) r = 80, g = 60, b = 30;
            float n = ((float)(rng_next(&seed) & 1023) / 1023.0f - 0.5f) * 0.04f;
            r = fmaxf(0, r * (1 + n)), g = fmaxf(0, g * (1 + n)), b = fmaxf(0, b * (1 + n));
            rgba[i * 4 + 0] = r, rgba[i * 4 + 1] = g, rgba[i * 4 + 2] = b, rgba[i * 4 + 3] = 1;
            depth[i] = z;
            normal[i * 3 + 0] = nx, normal[i * 3 + 1] = ny, normal[i * 3 + 2] = nz;
            albedo[i * 3 + 0] = ar, albedo[i * 3 + 1] = ag, albedo[i * 3 + 2] = ab;
            coc[i] = 40.0f * (z - 1.2f) / z;
            /* A crude tonemap to 8-bit sRGB for the PNG/JPEG rows. */
            float c[3] = {r, g, b};
            for (int k = 0; k < 3; k++) {
                float t = c[k] / (1 + c[k]);
                t = t <= 0.0031308f ? 12.92f * t : 1.055f * powf(t, 1 / 2.4f) - 0.055f;
                srgb8[i * 4 + k] = (uint8_t)(t * 255 + 0.5f);
            }
            srgb8[i * 4 + 3] = 255;
        }
    }
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef rn_status (*encode_fn)(const void *arg, uint8_t **out, size_t *size);

typedef struct {
    const uint8_t *rgba;
    rn_png_opts opts;
} png_arg;
static rn_status enc_png(const void *a, uint8_t **out, size_t *size) {
    const png_arg *p = a;
    return rn_png_encode_ex(p->rgba, W, H, &p->opts, out, size);
}
typedef struct {
    const uint8_t *rgba;
    int q;
} jpeg_arg;
static rn_status enc_jpeg(const void *a, uint8_t **out, size_t *size) {
    const jpeg_arg *p = a;
    return rn_jpeg_encode(p->rgba, W, H, p->q, out, size);
}
static rn_status enc_exr(const void *a, uint8_t **out, size_t *size) {
    return rn_exr_encode(a, out, size);
}

static int bench(const char *name, encode_fn fn, const void *arg, int runs) {
    double t[MAX_RUNS];
    size_t bytes = 0;
    for (int r = 0; r < runs; r++) {
        uint8_t *out = NULL;
        size_t size = 0;
        double t0 = now_ms();
        rn_status st = fn(arg, &out, &size);
        t[r] = now_ms() - t0;
        free(out);
        if (st != RN_OK) {
            fprintf(stderr, "%s: %s\n", name, rn_status_str(st));
            return 1;
        }
        bytes = size;
    }
    qsort(t, (size_t)runs, sizeof t[0], cmp_double);
    printf("| %-30s | %9.2f | %9.2f | %10zu |\n", name, t[runs / 2], t[0], bytes);
    return 0;
}

int main(int argc, char **argv) {
    int runs = argc > 1 ? atoi(argv[1]) : 9;
    if (runs < 1 || runs > MAX_RUNS) {
        fprintf(stderr, "runs must be 1..%d\n", MAX_RUNS);
        return 2;
    }
    size_t n = (size_t)W * H;
    float *rgba = malloc(n * 4 * sizeof(float)), *depth = malloc(n * sizeof(float));
    float *normal = malloc(n * 3 * sizeof(float)), *albedo = malloc(n * 3 * sizeof(float));
    float *coc = malloc(n * sizeof(float));
    uint8_t *srgb8 = malloc(n * 4);
    if (!rgba || !depth || !normal || !albedo || !coc || !srgb8) return 1;
    synth(rgba, depth, normal, albedo, coc, srgb8);

    printf("%dx%d, %d runs each\n\n", W, H, runs);
    printf("| %-30s | %9s | %9s | %10s |\n", "format", "ms median", "ms min", "bytes");
    printf("|%.32s|%.11s|%.11s|%.12s|\n", "--------------------------------", "-----------",
           "-----------", "------------");
    int fail = 0;
    png_arg p1 = {srgb8, {.level = 1}};
    fail |= bench("PNG L1 SUB (rn_png_encode)", enc_png, &p1, runs);
    png_arg p1d = {srgb8,
                   {.level = 1, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_DEFAULT}};
    fail |= bench("PNG L1 SUB Z_DEFAULT_STRATEGY", enc_png, &p1d, runs);
    png_arg p1r = {srgb8,
                   {.level = 1, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_RLE}};
    fail |= bench("PNG L1 SUB Z_RLE", enc_png, &p1r, runs);
    png_arg p1h = {srgb8,
                   {.level = 1, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_HUFFMAN}};
    fail |= bench("PNG L1 SUB Z_HUFFMAN_ONLY", enc_png, &p1h, runs);
    /* A mostly black frame (the calibration scene: five small discs) is where LZ matching pays. */
    uint8_t *flat = calloc(n * 4, 1);
    if (!flat) return 1;
    for (size_t i = 0; i < n; i++) {
        int x = (int)(i % W), y = (int)(i / W);
        for (int k = 0; k < 5; k++) {
            int cx = 200 + k * 220, dx = x - cx, dy = y - H / 2, rad = 4 + k * 6;
            if (dx * dx + dy * dy < rad * rad)
                flat[i * 4] = flat[i * 4 + 1] = flat[i * 4 + 2] = 255;
        }
        flat[i * 4 + 3] = 255;
    }
    png_arg f1r = {flat,
                   {.level = 1, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_RLE}};
    fail |= bench("PNG L1 SUB Z_RLE, flat frame", enc_png, &f1r, runs);
    png_arg f1d = {flat,
                   {.level = 1, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_DEFAULT}};
    fail |= bench("PNG L1 SUB default, flat frame", enc_png, &f1d, runs);
    png_arg f1h = {flat,
                   {.level = 1, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_HUFFMAN}};
    fail |= bench("PNG L1 SUB Huffman, flat frame", enc_png, &f1h, runs);
    free(flat);
    png_arg p6 = {
        srgb8, {.level = 6, .filter = RN_PNG_FILTER_ADAPTIVE, .strategy = RN_PNG_STRATEGY_DEFAULT}};
    fail |= bench("PNG L6 adaptive filters", enc_png, &p6, runs);
    jpeg_arg j = {srgb8, 85};
    fail |= bench("JPEG q85 4:2:0 fast DCT", enc_jpeg, &j, runs);

    rn_exr_desc d = {
        .width = W,
        .height = H,
        .layers = RN_EXR_RGBA | RN_EXR_Z | RN_EXR_N | RN_EXR_ALBEDO | RN_EXR_COC,
        .rgba = rgba,
        .depth = depth,
        .normal = normal,
        .albedo = albedo,
        .coc = coc,
        .focus_m = 1.2f,
        .aperture_fstop = 2.8f,
        .focal_length_mm = 50.0f,
        .cap_date = "2024:01:01 00:00:00",
        .params = "bench",
        .build = "bench",
    };
    d.compression = RN_EXR_NONE;
    fail |= bench("EXR NONE all layers", enc_exr, &d, runs);
    d.compression = RN_EXR_ZIP, d.threads = 1;
    fail |= bench("EXR ZIP all layers 1 thread", enc_exr, &d, runs);
    d.threads = 2;
    fail |= bench("EXR ZIP all layers 2 threads", enc_exr, &d, runs);
    d.layers = RN_EXR_RGBA, d.threads = 1;
    fail |= bench("EXR ZIP RGBA 1 thread", enc_exr, &d, runs);
    d.threads = 2;
    fail |= bench("EXR ZIP RGBA 2 threads", enc_exr, &d, runs);

    free(rgba), free(depth), free(normal), free(albedo), free(coc), free(srgb8);
    return fail;
}
