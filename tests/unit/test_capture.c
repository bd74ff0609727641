/* test_capture.c — the capture encoders: PNG and JPEG round trips through our own decoders,
 * decoders on hostile bytes, and EXR files read back with the OpenEXRCore reader (channel list,
 * every pixel of every layer, every header attribute, every compression, thread counts, layer
 * subsets), plus OpenEXR's own exrheader tool on a written file when it is installed. */
#include <math.h>
#include <openexr.h>

#include "nc_exr_mem.h"
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <turbojpeg.h>
#include <unistd.h>

#include "nc_test.h"
#include "rn_capture.h"

static uint32_t rng(uint32_t *s) {
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return *s = x;
}

/* ---------------------------------------------------------------- PNG */

static uint8_t *make_rgba(int w, int h, int opaque, uint32_t seed) {
    uint8_t *p = malloc((size_t)w * h * 4);
    for (int i = 0; i < w * h; i++) {
        p[i * 4 + 0] = (uint8_t)(i * 7);
        p[i * 4 + 1] = (uint8_t)(rng(&seed) >> 7);
        p[i * 4 + 2] = (uint8_t)((i / w) * 29 + (i % w));
        p[i * 4 + 3] = opaque ? 255 : (uint8_t)(rng(&seed) >> 3);
    }
    return p;
}

static uint32_t be32(const uint8_t *p) {
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static void put_be32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8),
    p[3] = (uint8_t)v;
}

static uint32_t crc32_bytes(const uint8_t *p, size_t n) {
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1)));
    }
    return c ^ 0xffffffffu;
}

static void png_roundtrip(int opaque) {
    const int w = 17, h = 9;
    uint8_t *src = make_rgba(w, h, opaque, 12345);
    uint8_t *png = NULL, *back = NULL;
    size_t size = 0;
    int bw = 0, bh = 0;
    NC_REQUIRE(rn_png_encode(src, w, h, 1, &png, &size) == RN_OK);
    NC_REQUIRE(size > 33 && memcmp(png, "\x89PNG\r\n\x1a\n", 8) == 0);
    NC_CHECK(memcmp(png + 12, "IHDR", 4) == 0);
    NC_CHECK(be32(png + 16) == (uint32_t)w && be32(png + 20) == (uint32_t)h);
    NC_CHECKF(png[24] == 8 && png[25] == (opaque ? 2 : 6), "bit depth %d colour type %d", png[24],
              png[25]);
    NC_CHECK(rn_png_decode(png, size, &back, &bw, &bh) == RN_OK);
    NC_CHECK(bw == w && bh == h);
    NC_CHECK(back && memcmp(back, src, (size_t)w * h * 4) == 0);
    free(back), free(png), free(src);
}

static void test_png_roundtrip_rgb(void) { png_roundtrip(1); }
static void test_png_roundtrip_rgba(void) { png_roundtrip(0); }

static void test_png_levels_and_options(void) {
    const int w = 31, h = 20;
    uint8_t *src = make_rgba(w, h, 0, 99);
    for (int level = 0; level <= 9; level++)
        for (int filter = RN_PNG_FILTER_SUB; filter <= RN_PNG_FILTER_ADAPTIVE; filter++)
            for (int strat = RN_PNG_STRATEGY_AUTO; strat <= RN_PNG_STRATEGY_HUFFMAN; strat++) {
                rn_png_opts o = {.level = level, .filter = filter, .strategy = strat};
                uint8_t *png = NULL, *back = NULL;
                size_t size = 0;
                int bw, bh;
                NC_CHECKF(rn_png_encode_ex(src, w, h, &o, &png, &size) == RN_OK,
                          "level %d filter %d strategy %d", level, filter, strat);
                NC_CHECKF(png && rn_png_decode(png, size, &back, &bw, &bh) == RN_OK && bw == w &&
                              bh == h && memcmp(back, src, (size_t)w * h * 4) == 0,
                          "round trip level %d filter %d strategy %d", level, filter, strat);
                free(png), free(back);
            }
    /* level 0 stores: must be larger than level 9 on this compressible-ish image */
    uint8_t *p0 = NULL, *p9 = NULL;
    size_t s0 = 0, s9 = 0;
    NC_CHECK(rn_png_encode(src, w, h, 0, &p0, &s0) == RN_OK);
    NC_CHECK(rn_png_encode(src, w, h, 9, &p9, &s9) == RN_OK);
    NC_CHECKF(s0 > (size_t)w * h * 4 && s9 < s0, "level 0 %zu bytes, level 9 %zu", s0, s9);
    free(p0), free(p9), free(src);
}

static void test_png_invalid_args(void) {
    uint8_t px[16] = {0};
    uint8_t *out = (uint8_t *)1;
    size_t size = 7;
    NC_CHECK(rn_png_encode(px, 0, 2, 1, &out, &size) == RN_ERR_INVALID);
    NC_CHECK(out == NULL && size == 0);
    NC_CHECK(rn_png_encode(px, 2, 2, 10, &out, &size) == RN_ERR_INVALID);
    NC_CHECK(rn_png_encode(px, 2, 2, -1, &out, &size) == RN_ERR_INVALID);
    NC_CHECK(rn_png_encode(NULL, 2, 2, 1, &out, &size) == RN_ERR_INVALID);
    NC_CHECK(rn_png_encode(px, RN_IMAGE_MAX_SIDE + 1, 1, 1, &out, &size) == RN_ERR_INVALID);
    rn_png_opts bad = {.level = 1, .filter = 9};
    NC_CHECK(rn_png_encode_ex(px, 2, 2, &bad, &out, &size) == RN_ERR_INVALID);
    int w, h;
    NC_CHECK(rn_png_decode(NULL, 10, &out, &w, &h) == RN_ERR_INVALID);
}

/* Re-encode a valid PNG's IHDR with other dimensions and a correct CRC, so only the size check
 * can reject it. */
static void patch_png_dims(uint8_t *png, uint32_t w, uint32_t h) {
    put_be32(png + 16, w);
    put_be32(png + 20, h);
    put_be32(png + 29, crc32_bytes(png + 12, 17));
}

static void test_png_decode_rejects(void) {
    const int w = 17, h = 9;
    uint8_t *src = make_rgba(w, h, 0, 7);
    uint8_t *png = NULL, *out = NULL;
    size_t size = 0;
    int bw = -1, bh = -1;
    NC_REQUIRE(rn_png_encode(src, w, h, 6, &png, &size) == RN_OK);

    /* garbage, with and without a valid signature */
    uint32_t seed = 1;
    uint8_t junk[4096];
    for (int t = 0; t < 200; t++) {
        size_t n = 1 + rng(&seed) % sizeof junk;
        for (size_t i = 0; i < n; i++) junk[i] = (uint8_t)rng(&seed);
        if (t % 2) memcpy(junk, png, n < 8 ? n : 8);
        if (t % 4 == 3 && n > 33) memcpy(junk, png, 33); /* valid IHDR, garbage after */
        NC_CHECK(rn_png_decode(junk, n, &out, &bw, &bh) != RN_OK);
        NC_CHECK(out == NULL);
    }
    /* every truncation before IEND fails; the rest, if accepted, must be the full image */
    for (size_t n = 0; n < size; n++) {
        rn_status st = rn_png_decode(png, n, &out, &bw, &bh);
        if (n < size - 12) NC_CHECKF(st != RN_OK, "prefix of %zu/%zu bytes accepted", n, size);
        else if (st == RN_OK) NC_CHECK(memcmp(out, src, (size_t)w * h * 4) == 0);
        free(out);
        out = NULL;
    }
    /* one flipped bit in the pixel data is caught by the CRC or zlib's Adler-32 */
    uint8_t *bad = malloc(size);
    memcpy(bad, png, size);
    bad[size - 20] ^= 0x10;
    NC_CHECK(rn_png_decode(bad, size, &out, &bw, &bh) != RN_OK);
    /* huge claimed dimensions: one side over the limit, and both inside but too many pixels */
    const uint32_t dims[][2] = {
        {20000, 9}, {17, 16385}, {10000, 10000}, {0, 9}, {0x7fffffff, 0x7fffffff}};
    for (size_t i = 0; i < sizeof dims / sizeof dims[0]; i++) {
        memcpy(bad, png, size);
        patch_png_dims(bad, dims[i][0], dims[i][1]);
        NC_CHECKF(rn_png_decode(bad, size, &out, &bw, &bh) == RN_ERR_ENCODE, "%ux%u", dims[i][0],
                  dims[i][1]);
        NC_CHECK(out == NULL && bw == 0 && bh == 0);
    }
    /* sanity: the patcher itself keeps a valid file valid */
    memcpy(bad, png, size);
    patch_png_dims(bad, (uint32_t)w, (uint32_t)h);
    NC_CHECK(rn_png_decode(bad, size, &out, &bw, &bh) == RN_OK);
    free(out), free(bad), free(png), free(src);
}

/* ---------------------------------------------------------------- JPEG */

/* Smooth content: JPEG's error on it is small and bounded, unlike on noise. */
static uint8_t *make_smooth(int w, int h) {
    uint8_t *p = malloc((size_t)w * h * 4);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t *q = p + ((size_t)y * w + x) * 4;
            q[0] = (uint8_t)(40 + 150 * x / (w > 1 ? w - 1 : 1));
            q[1] = (uint8_t)(60 + 120 * y / (h > 1 ? h - 1 : 1));
            q[2] = (uint8_t)(128 + 60 * sin(x * 0.1) * cos(y * 0.13));
            q[3] = 255;
        }
    return p;
}

static void jpeg_errors(const uint8_t *a, const uint8_t *b, int w, int h, double *mean, int *max) {
    double sum = 0;
    *max = 0;
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++) {
            int d = abs((int)a[i * 4 + c] - (int)b[i * 4 + c]);
            sum += d;
            if (d > *max) *max = d;
        }
    *mean = sum / (w * h * 3.0);
}

static void jpeg_roundtrip(int w, int h) {
    uint8_t *src = make_smooth(w, h), *jpg = NULL, *back = NULL;
    size_t size = 0;
    int bw = 0, bh = 0;
    NC_REQUIRE(rn_jpeg_encode(src, w, h, 85, &jpg, &size) == RN_OK);
    NC_REQUIRE(size > 4 && jpg[0] == 0xff && jpg[1] == 0xd8 && jpg[size - 2] == 0xff &&
               jpg[size - 1] == 0xd9);
    int sof0 = 0;
    for (size_t i = 2; i + 1 < size; i++)
        if (jpg[i] == 0xff && jpg[i + 1] == 0xc0) sof0 = 1;
    NC_CHECKF(sof0, "no baseline SOF0 marker");
    tjhandle tj = tjInitDecompress();
    int hw, hh, sub, cs;
    NC_CHECK(tjDecompressHeader3(tj, jpg, (unsigned long)size, &hw, &hh, &sub, &cs) == 0);
    NC_CHECK(hw == w && hh == h && sub == TJSAMP_420);
    tjDestroy(tj);
    NC_REQUIRE(rn_jpeg_decode(jpg, size, &back, &bw, &bh) == RN_OK);
    NC_CHECK(bw == w && bh == h);
    double mean;
    int max;
    jpeg_errors(src, back, w, h, &mean, &max);
    NC_CHECKF(mean < 2.5 && max <= 40, "%dx%d: mean error %.2f, max %d", w, h, mean, max);
    int alpha_ok = 1;
    for (int i = 0; i < w * h; i++) alpha_ok &= back[i * 4 + 3] == 255;
    NC_CHECK(alpha_ok);
    free(src), free(jpg), free(back);
}

static void test_jpeg_roundtrip(void) {
    jpeg_roundtrip(64, 48);
    jpeg_roundtrip(17, 9);
    jpeg_roundtrip(1, 1);
}

static void test_jpeg_quality(void) {
    const int w = 96, h = 64;
    uint8_t *src = make_rgba(w, h, 1, 3); /* noisy: quality shows in both size and error */
    uint8_t *lo = NULL, *hi = NULL, *dlo = NULL, *dhi = NULL;
    size_t slo, shi;
    int bw, bh, mlo, mhi;
    double elo, ehi;
    NC_REQUIRE(rn_jpeg_encode(src, w, h, 20, &lo, &slo) == RN_OK);
    NC_REQUIRE(rn_jpeg_encode(src, w, h, 95, &hi, &shi) == RN_OK);
    NC_REQUIRE(rn_jpeg_decode(lo, slo, &dlo, &bw, &bh) == RN_OK);
    NC_REQUIRE(rn_jpeg_decode(hi, shi, &dhi, &bw, &bh) == RN_OK);
    jpeg_errors(src, dlo, w, h, &elo, &mlo);
    jpeg_errors(src, dhi, w, h, &ehi, &mhi);
    NC_CHECKF(shi > slo && ehi < elo, "q20: %zu bytes err %.2f; q95: %zu bytes err %.2f", slo, elo,
              shi, ehi);
    uint8_t *out = (uint8_t *)1;
    size_t size = 3;
    NC_CHECK(rn_jpeg_encode(src, w, h, 0, &out, &size) == RN_ERR_INVALID && out == NULL &&
             size == 0);
    NC_CHECK(rn_jpeg_encode(src, w, h, 101, &out, &size) == RN_ERR_INVALID);
    NC_CHECK(rn_jpeg_encode(src, 0, h, 85, &out, &size) == RN_ERR_INVALID);
    free(src), free(lo), free(hi), free(dlo), free(dhi);
}

static void test_jpeg_decode_rejects(void) {
    const int w = 40, h = 24;
    uint8_t *src = make_smooth(w, h), *jpg = NULL, *out = NULL, *full = NULL;
    size_t size = 0;
    int bw, bh;
    NC_REQUIRE(rn_jpeg_encode(src, w, h, 85, &jpg, &size) == RN_OK);
    NC_REQUIRE(rn_jpeg_decode(jpg, size, &full, &bw, &bh) == RN_OK);
    uint32_t seed = 5;
    uint8_t junk[4096];
    for (int t = 0; t < 200; t++) {
        size_t n = 1 + rng(&seed) % sizeof junk;
        for (size_t i = 0; i < n; i++) junk[i] = (uint8_t)rng(&seed);
        if (t % 2) memcpy(junk, jpg, n < 2 ? n : 2);       /* SOI, then garbage */
        if (t % 4 == 3 && n > 200) memcpy(junk, jpg, 200); /* tables and SOF, garbage scan */
        NC_CHECK(rn_jpeg_decode(junk, n, &out, &bw, &bh) != RN_OK);
        NC_CHECK(out == NULL);
        free(out);
        out = NULL;
    }
    for (size_t n = 0; n < size; n++) {
        rn_status st = rn_jpeg_decode(jpg, n, &out, &bw, &bh);
        if (n < size - 2) NC_CHECKF(st != RN_OK, "prefix of %zu/%zu bytes accepted", n, size);
        else if (st == RN_OK) NC_CHECK(memcmp(out, full, (size_t)w * h * 4) == 0);
        free(out);
        out = NULL;
    }
    size_t sof = 0;
    for (size_t i = 2; i + 8 < size && !sof; i++)
        if (jpg[i] == 0xff && jpg[i + 1] == 0xc0) sof = i;
    NC_REQUIRE(sof);
    uint8_t *bad = malloc(size);
    const uint16_t dims[][2] = {{20000, 24}, {40, 16385}, {10000, 10000}, {65535, 65535}};
    for (size_t i = 0; i < sizeof dims / sizeof dims[0]; i++) {
        memcpy(bad, jpg, size);
        bad[sof + 5] = (uint8_t)(dims[i][1] >> 8), bad[sof + 6] = (uint8_t)dims[i][1]; /* height */
        bad[sof + 7] = (uint8_t)(dims[i][0] >> 8), bad[sof + 8] = (uint8_t)dims[i][0]; /* width */
        bw = bh = -1;
        NC_CHECKF(rn_jpeg_decode(bad, size, &out, &bw, &bh) == RN_ERR_ENCODE, "%ux%u", dims[i][0],
                  dims[i][1]);
        NC_CHECK(out == NULL && bw == 0 && bh == 0);
    }
    free(bad), free(src), free(jpg), free(full);
}

/* ---------------------------------------------------------------- EXR */

typedef struct frame {
    int w, h;
    float *rgba, *depth, *normal, *albedo, *coc;
} frame;

/* Values differ per layer, per channel and per pixel, so a swapped channel, a shifted row or a
 * wrong chunk shows; they span HDR (1000), tiny (6e-5) and negative values. */
static frame frame_make(int w, int h) {
    frame f = {w,
               h,
               malloc(sizeof(float) * w * h * 4),
               malloc(sizeof(float) * w * h),
               malloc(sizeof(float) * w * h * 3),
               malloc(sizeof(float) * w * h * 3),
               malloc(sizeof(float) * w * h)};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * w + x;
            f.rgba[i * 4 + 0] = 0.001f + x * 0.37f + y * 0.011f;
            f.rgba[i * 4 + 1] = -(x + 1) * 0.05f;
            f.rgba[i * 4 + 2] = 100.0f + y;
            f.rgba[i * 4 + 3] = (float)((x * y) % 7) / 6.0f;
            f.depth[i] = 0.1f + x * 1.0001f + y * 100.5f;
            float nx = x - w / 2.0f, ny = y - h / 2.0f, nz = 10,
                  l = sqrtf(nx * nx + ny * ny + nz * nz);
            f.normal[i * 3 + 0] = nx / l, f.normal[i * 3 + 1] = ny / l,
                             f.normal[i * 3 + 2] = nz / l;
            f.albedo[i * 3 + 0] = (float)x / w, f.albedo[i * 3 + 1] = (float)y / h,
                             f.albedo[i * 3 + 2] = 0.5f;
            f.coc[i] = (x - w / 2.0f) * 1.25f + y * 0.001f;
        }
    f.rgba[0] = 1000.0f;
    f.rgba[1] = 6e-5f;
    return f;
}

static void frame_free(frame *f) {
    free(f->rgba), free(f->depth), free(f->normal), free(f->albedo), free(f->coc);
}

static rn_exr_desc desc_for(const frame *f, int compression, unsigned layers) {
    rn_exr_desc d = {
        .width = f->w,
        .height = f->h,
        .compression = compression,
        .layers = layers,
        .rgba = f->rgba,
        .depth = f->depth,
        .normal = f->normal,
        .albedo = f->albedo,
        .coc = f->coc,
        .focus_m = 3.25f,
        .aperture_fstop = 1.4f,
        .focal_length_mm = 85.0f,
        .cap_date = "2024:02:29 13:14:15",
        .params = "width=37&height=70&focus=3.25&fstop=1.4",
        .build = "nocturne 0.1.0 test",
    };
    for (int i = 0; i < 16; i++) {
        d.world_to_camera[i] = (float)(i + 1) * 0.5f;
        d.world_to_ndc[i] = -(float)i * 0.25f + 0.125f;
    }
    return d;
}

/* Our own half decoder, so the test does not trust the library's conversion both ways. */
static float half_to_float(uint16_t h) {
    int s = h >> 15, e = (h >> 10) & 31, m = h & 1023;
    float v;
    if (e == 0) v = ldexpf((float)m, -24);
    else if (e == 31) v = m ? NAN : INFINITY;
    else v = ldexpf((float)(m | 1024), e - 25);
    return s ? -v : v;
}

typedef struct expect_chan {
    const char *name;
    exr_pixel_type_t type;
    const float *src;
    int ncomp, comp;
} expect_chan;

static int expected_channels(const frame *f, unsigned layers, expect_chan *e) {
    /* already in the byte order of names that EXR requires */
    const expect_chan all[] = {
        {"A", EXR_PIXEL_HALF, f->rgba, 4, 3},
        {"B", EXR_PIXEL_HALF, f->rgba, 4, 2},
        {"G", EXR_PIXEL_HALF, f->rgba, 4, 1},
        {"N.X", EXR_PIXEL_HALF, f->normal, 3, 0},
        {"N.Y", EXR_PIXEL_HALF, f->normal, 3, 1},
        {"N.Z", EXR_PIXEL_HALF, f->normal, 3, 2},
        {"R", EXR_PIXEL_HALF, f->rgba, 4, 0},
        {"Z", EXR_PIXEL_FLOAT, f->depth, 1, 0},
        {"albedo.B", EXR_PIXEL_HALF, f->albedo, 3, 2},
        {"albedo.G", EXR_PIXEL_HALF, f->albedo, 3, 1},
        {"albedo.R", EXR_PIXEL_HALF, f->albedo, 3, 0},
        {"coc.Y", EXR_PIXEL_FLOAT, f->coc, 1, 0},
    };
    const unsigned layer_of[] = {RN_EXR_RGBA,   RN_EXR_RGBA,   RN_EXR_RGBA,   RN_EXR_N,
                                 RN_EXR_N,      RN_EXR_N,      RN_EXR_RGBA,   RN_EXR_Z,
                                 RN_EXR_ALBEDO, RN_EXR_ALBEDO, RN_EXR_ALBEDO, RN_EXR_COC};
    int n = 0;
    for (int i = 0; i < 12; i++)
        if ((layers & layer_of[i]) && all[i].src) e[n++] = all[i];
    return n;
}

static void check_float_attr(exr_context_t ctx, const char *name, float want) {
    const exr_attribute_t *a = NULL;
    NC_CHECKF(exr_get_attribute_by_name(ctx, 0, name, &a) == EXR_ERR_SUCCESS && a,
              "attribute %s missing", name);
    if (!a) return;
    NC_CHECKF(a->type == EXR_ATTR_FLOAT && strcmp(a->type_name, "float") == 0, "%s type %s", name,
              a->type_name);
    if (a->type == EXR_ATTR_FLOAT) NC_CHECKF(a->f == want, "%s = %g, want %g", name, a->f, want);
}

static void check_m44f_attr(exr_context_t ctx, const char *name, const float *want) {
    const exr_attribute_t *a = NULL;
    NC_CHECKF(exr_get_attribute_by_name(ctx, 0, name, &a) == EXR_ERR_SUCCESS && a,
              "attribute %s missing", name);
    if (!a) return;
    NC_CHECKF(a->type == EXR_ATTR_M44F && strcmp(a->type_name, "m44f") == 0, "%s type %s", name,
              a->type_name);
    if (a->type == EXR_ATTR_M44F)
        NC_CHECKF(memcmp(a->m44f->m, want, 16 * sizeof(float)) == 0, "%s values", name);
}

static void check_string_attr(exr_context_t ctx, const char *name, const char *want) {
    const exr_attribute_t *a = NULL;
    NC_CHECKF(exr_get_attribute_by_name(ctx, 0, name, &a) == EXR_ERR_SUCCESS && a,
              "attribute %s missing", name);
    if (!a) return;
    NC_CHECKF(a->type == EXR_ATTR_STRING && strcmp(a->type_name, "string") == 0, "%s type %s", name,
              a->type_name);
    if (a->type == EXR_ATTR_STRING && want)
        NC_CHECKF(a->string->length == (int32_t)strlen(want) &&
                      memcmp(a->string->str, want, strlen(want)) == 0,
                  "%s = '%.*s', want '%s'", name, a->string->length, a->string->str, want);
}

/* Read the file back and check everything the encoder promised. Returns the number of failures
 * it recorded (0 = the file is exactly what desc asked for). */
static int exr_verify(const uint8_t *data, size_t size, const frame *f, const rn_exr_desc *d,
                      exr_compression_t want_comp, const char *want_date) {
    int before = nc_test_failures_;
    nc_exr_mem src = {data, size};
    exr_context_t ctx = NULL;
    exr_result_t rv = nc_exr_mem_open(
        &ctx, &src, EXR_CONTEXT_FLAG_STRICT_HEADER | EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION,
        "memory.exr");
    NC_CHECKF(rv == EXR_ERR_SUCCESS, "exr_start_read: %s", exr_get_default_error_message(rv));
    if (rv != EXR_ERR_SUCCESS) return nc_test_failures_ - before;

    int parts = 0;
    exr_storage_t storage;
    exr_compression_t comp;
    exr_attr_box2i_t dw;
    NC_CHECK(exr_get_count(ctx, &parts) == EXR_ERR_SUCCESS && parts == 1);
    NC_CHECK(exr_get_storage(ctx, 0, &storage) == EXR_ERR_SUCCESS &&
             storage == EXR_STORAGE_SCANLINE);
    NC_CHECK(exr_get_compression(ctx, 0, &comp) == EXR_ERR_SUCCESS && comp == want_comp);
    NC_CHECK(exr_get_data_window(ctx, 0, &dw) == EXR_ERR_SUCCESS);
    NC_CHECK(dw.min.x == 0 && dw.min.y == 0 && dw.max.x == f->w - 1 && dw.max.y == f->h - 1);

    check_float_attr(ctx, "focus", d->focus_m);
    check_float_attr(ctx, "aperture", d->aperture_fstop);
    check_float_attr(ctx, "pinholeFocalLength", d->focal_length_mm);
    check_float_attr(ctx, "nominalFocalLength", d->focal_length_mm);
    check_m44f_attr(ctx, "worldToCamera", d->world_to_camera);
    check_m44f_attr(ctx, "worldToNDC", d->world_to_ndc);
    check_string_attr(ctx, "capDate", want_date);
    check_string_attr(ctx, "nocturne:params", d->params);
    check_string_attr(ctx, "nocturne:build", d->build);

    expect_chan ex[12];
    int nex = expected_channels(f, d->layers, ex);
    const exr_attr_chlist_t *cl = NULL;
    NC_CHECK(exr_get_channels(ctx, 0, &cl) == EXR_ERR_SUCCESS && cl);
    NC_CHECKF(cl && cl->num_channels == nex, "%d channels, want %d", cl ? cl->num_channels : -1,
              nex);
    if (!cl || cl->num_channels != nex) goto out;
    for (int c = 0; c < nex; c++) {
        const exr_attr_chlist_entry_t *e = &cl->entries[c];
        NC_CHECKF(strcmp(e->name.str, ex[c].name) == 0, "channel %d is %s, want %s", c, e->name.str,
                  ex[c].name);
        NC_CHECKF(e->pixel_type == ex[c].type, "%s type %d", ex[c].name, (int)e->pixel_type);
        NC_CHECK(e->x_sampling == 1 && e->y_sampling == 1);
    }

    /* Decode every chunk into raw per-channel planes (half stays 16-bit, converted below). */
    size_t npix = (size_t)f->w * f->h;
    uint8_t *planes[12] = {0};
    for (int c = 0; c < nex; c++) planes[c] = calloc(npix, 4);
    int32_t lines = 0;
    NC_CHECK(exr_get_scanlines_per_chunk(ctx, 0, &lines) == EXR_ERR_SUCCESS && lines > 0);
    exr_decode_pipeline_t dec;
    memset(&dec, 0, sizeof dec);
    int have = 0, decode_ok = lines > 0;
    for (int y = 0; decode_ok && y < f->h; y += lines) {
        exr_chunk_info_t ci;
        decode_ok = exr_read_scanline_chunk_info(ctx, 0, y, &ci) == EXR_ERR_SUCCESS;
        if (!decode_ok) break;
        decode_ok = (have ? exr_decoding_update(ctx, 0, &ci, &dec)
                          : exr_decoding_initialize(ctx, 0, &ci, &dec)) == EXR_ERR_SUCCESS;
        if (!decode_ok) break;
        for (int c = 0; c < dec.channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            int k = -1;
            for (int j = 0; j < nex; j++)
                if (strcmp(ex[j].name, ch->channel_name) == 0) k = j;
            if (k < 0) {
                decode_ok = 0;
                break;
            }
            int bpe = ex[k].type == EXR_PIXEL_HALF ? 2 : 4;
            ch->decode_to_ptr = planes[k] + (size_t)ci.start_y * f->w * bpe;
            ch->user_pixel_stride = bpe;
            ch->user_line_stride = f->w * bpe;
            ch->user_bytes_per_element = (int16_t)bpe;
            ch->user_data_type = (uint16_t)ex[k].type;
        }
        if (decode_ok && !have)
            decode_ok = exr_decoding_choose_default_routines(ctx, 0, &dec) == EXR_ERR_SUCCESS;
        have = 1;
        if (decode_ok) {
            rv = exr_decoding_run(ctx, 0, &dec);
            decode_ok = rv == EXR_ERR_SUCCESS;
            NC_CHECKF(decode_ok, "decoding chunk at y=%d: %s", y,
                      exr_get_default_error_message(rv));
        }
    }
    if (have) exr_decoding_destroy(ctx, &dec);
    NC_CHECK(decode_ok);

    for (int c = 0; decode_ok && c < nex; c++) {
        long bad = 0;
        double worst = 0;
        for (size_t i = 0; i < npix; i++) {
            float want = ex[c].src[i * ex[c].ncomp + ex[c].comp], got;
            if (ex[c].type == EXR_PIXEL_HALF) {
                uint16_t hv;
                memcpy(&hv, planes[c] + i * 2, 2);
                got = half_to_float(hv);
                /* round to nearest half: error at most half an ulp, 2^-11 relative */
                double tol = fabs(want) / 2048.0 * 1.0001 + 3.0e-8;
                if (fabs(got - want) > tol) bad++;
            } else {
                memcpy(&got, planes[c] + i * 4, 4);
                if (got != want) bad++;
            }
            if (fabs(got - want) > worst) worst = fabs(got - want);
        }
        NC_CHECKF(bad == 0, "channel %s: %ld of %zu pixels wrong (worst error %g)", ex[c].name, bad,
                  npix, worst);
    }
    for (int c = 0; c < nex; c++) free(planes[c]);
out:
    exr_finish(&ctx);
    return nc_test_failures_ - before;
}

static exr_compression_t exr_comp_of(int rn) {
    switch (rn) {
    case RN_EXR_NONE: return EXR_COMPRESSION_NONE;
    case RN_EXR_PIZ: return EXR_COMPRESSION_PIZ;
    case RN_EXR_RLE: return EXR_COMPRESSION_RLE;
    case RN_EXR_ZIPS: return EXR_COMPRESSION_ZIPS;
    default: return EXR_COMPRESSION_ZIP;
    }
}

/* capDate of a file, copied into dst ("" when missing). */
static void read_cap_date(const uint8_t *data, size_t size, char *dst, size_t cap) {
    nc_exr_mem src = {data, size};
    exr_context_t ctx = NULL;
    dst[0] = '\0';
    if (nc_exr_mem_open(&ctx, &src, 0, "memory.exr") != EXR_ERR_SUCCESS) return;
    int32_t len = 0;
    const char *str = NULL;
    if (exr_attr_get_string(ctx, 0, "capDate", &len, &str) == EXR_ERR_SUCCESS && str && len >= 0 &&
        (size_t)len < cap) {
        memcpy(dst, str, (size_t)len);
        dst[len] = '\0';
    }
    exr_finish(&ctx);
}

static const unsigned ALL_LAYERS = RN_EXR_RGBA | RN_EXR_Z | RN_EXR_N | RN_EXR_ALBEDO | RN_EXR_COC;

static void test_exr_each_compression(void) {
    frame f = frame_make(37, 70); /* several chunks for every mode, odd width */
    const struct {
        int rn;
        exr_compression_t exr;
    } modes[] = {{RN_EXR_ZIP, EXR_COMPRESSION_ZIP},
                 {RN_EXR_NONE, EXR_COMPRESSION_NONE},
                 {RN_EXR_PIZ, EXR_COMPRESSION_PIZ},
                 {RN_EXR_RLE, EXR_COMPRESSION_RLE},
                 {RN_EXR_ZIPS, EXR_COMPRESSION_ZIPS}};
    size_t none_size = 0;
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        rn_exr_desc d = desc_for(&f, modes[m].rn, ALL_LAYERS);
        uint8_t *out = NULL;
        size_t size = 0;
        NC_CHECKF(rn_exr_encode(&d, &out, &size) == RN_OK, "compression %d", modes[m].rn);
        if (!out) continue;
        NC_CHECK(size > 4 && be32(out) == 0x762f3101u); /* magic 20000630 little-endian */
        NC_CHECKF(exr_verify(out, size, &f, &d, modes[m].exr, d.cap_date) == 0, "compression %d",
                  modes[m].rn);
        if (modes[m].rn == RN_EXR_NONE) none_size = size;
        else if (none_size)
            NC_CHECKF(size < none_size, "compression %d: %zu bytes, none %zu", modes[m].rn, size,
                      none_size);
        free(out);
    }
    frame_free(&f);
}

static void test_exr_threads_same_bytes(void) {
    frame f = frame_make(64, 200);
    const int modes[] = {RN_EXR_ZIP, RN_EXR_PIZ, RN_EXR_ZIPS, RN_EXR_RLE, RN_EXR_NONE};
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        rn_exr_desc d = desc_for(&f, modes[m], ALL_LAYERS);
        uint8_t *one = NULL, *many = NULL;
        size_t s1 = 0, sn = 0;
        d.threads = 1;
        NC_REQUIRE(rn_exr_encode(&d, &one, &s1) == RN_OK);
        for (int t = 2; t <= 5; t += 3) {
            d.threads = t;
            NC_CHECK(rn_exr_encode(&d, &many, &sn) == RN_OK);
            NC_CHECKF(many && sn == s1 && memcmp(one, many, s1) == 0,
                      "compression %d, %d threads differ", modes[m], t);
            if (many && t == 2)
                NC_CHECK(exr_verify(many, sn, &f, &d, exr_comp_of(modes[m]), d.cap_date) == 0);
            free(many);
            many = NULL;
        }
        free(one);
    }
    frame_free(&f);
}

static void test_exr_layer_subsets(void) {
    frame f = frame_make(19, 33);
    const unsigned subsets[] = {RN_EXR_Z | RN_EXR_COC, RN_EXR_RGBA, RN_EXR_N | RN_EXR_ALBEDO,
                                RN_EXR_COC, ALL_LAYERS};
    for (size_t s = 0; s < sizeof subsets / sizeof subsets[0]; s++) {
        rn_exr_desc d = desc_for(&f, RN_EXR_ZIP, subsets[s]);
        uint8_t *out = NULL;
        size_t size = 0;
        NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_OK);
        if (out)
            NC_CHECKF(exr_verify(out, size, &f, &d, EXR_COMPRESSION_ZIP, d.cap_date) == 0,
                      "layers 0x%x", subsets[s]);
        free(out);
    }
    /* a requested layer without data is skipped, not an error */
    rn_exr_desc d = desc_for(&f, RN_EXR_PIZ, ALL_LAYERS);
    d.normal = NULL, d.albedo = NULL;
    frame g = f;
    g.normal = NULL, g.albedo = NULL; /* what the verifier should expect */
    uint8_t *out = NULL;
    size_t size = 0;
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_OK);
    if (out) NC_CHECK(exr_verify(out, size, &g, &d, EXR_COMPRESSION_PIZ, d.cap_date) == 0);
    free(out);
    frame_free(&f);
}

static void test_exr_default_date_and_strings(void) {
    frame f = frame_make(8, 5);
    rn_exr_desc d = desc_for(&f, RN_EXR_RLE, RN_EXR_RGBA);
    d.cap_date = NULL, d.params = NULL, d.build = NULL;
    char before[32], after[32];
    struct tm tm;
    time_t t = time(NULL);
    strftime(before, sizeof before, "%Y:%m:%d %H:%M:%S", localtime_r(&t, &tm));
    uint8_t *out = NULL;
    size_t size = 0;
    NC_REQUIRE(rn_exr_encode(&d, &out, &size) == RN_OK);
    t = time(NULL);
    strftime(after, sizeof after, "%Y:%m:%d %H:%M:%S", localtime_r(&t, &tm));
    rn_exr_desc want = d;
    want.params = "", want.build = "";
    NC_CHECK(exr_verify(out, size, &f, &want, EXR_COMPRESSION_RLE, NULL) == 0);
    char got[64];
    read_cap_date(out, size, got, sizeof got);
    /* the clock may tick between the two reads around the encode */
    NC_CHECKF(strcmp(got, before) == 0 || strcmp(got, after) == 0,
              "capDate '%s' is neither %s nor %s", got, before, after);
    free(out);
    frame_free(&f);
}

static void test_exr_invalid(void) {
    frame f = frame_make(4, 4);
    uint8_t *out = (uint8_t *)1;
    size_t size = 9;
    rn_exr_desc d = desc_for(&f, 5, ALL_LAYERS);
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID && out == NULL && size == 0);
    d = desc_for(&f, -1, ALL_LAYERS);
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID);
    d = desc_for(&f, RN_EXR_ZIP, 32);
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID);
    d = desc_for(&f, RN_EXR_ZIP, 0);
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID);
    d = desc_for(&f, RN_EXR_ZIP, RN_EXR_Z);
    d.depth = NULL;
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID); /* nothing left to write */
    const char *dates[] = {"2024-02-29 13:14:15", "2024:02:29 13:14", "2024:02:29T13:14:15", "",
                           "2024:02:29 13:14:1x"};
    for (size_t i = 0; i < sizeof dates / sizeof dates[0]; i++) {
        d = desc_for(&f, RN_EXR_ZIP, ALL_LAYERS);
        d.cap_date = dates[i];
        NC_CHECKF(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID, "capDate '%s'", dates[i]);
    }
    d = desc_for(&f, RN_EXR_ZIP, ALL_LAYERS);
    d.width = 0;
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID);
    d.width = 4, d.threads = -1;
    NC_CHECK(rn_exr_encode(&d, &out, &size) == RN_ERR_INVALID);
    NC_CHECK(rn_exr_encode(NULL, &out, &size) == RN_ERR_INVALID);
    frame_free(&f);
}

/* OpenEXR's own tool must agree on what the file says. */
static void test_exrheader_tool(void) {
#ifdef NC_EXRHEADER
    const char *tool = NC_EXRHEADER;
#else
    const char *tool = "";
#endif
    /* a missing tool is a failure, not a skip: tools/setup.sh installs it (Debian's openexr) */
    NC_REQUIRE(tool[0] && access(tool, X_OK) == 0 &&
               "exrheader not found: install Debian's openexr (tools/setup.sh does)");
    frame f = frame_make(37, 70);
    rn_exr_desc d = desc_for(&f, RN_EXR_ZIP, ALL_LAYERS);
    d.threads = 2;
    uint8_t *out = NULL;
    size_t size = 0;
    NC_REQUIRE(rn_exr_encode(&d, &out, &size) == RN_OK);
    const char *tmp = getenv("TMPDIR");
    char path[512];
    snprintf(path, sizeof path, "%s/nc_capture_XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    int fd = mkstemp(path);
    NC_REQUIRE(fd >= 0);
    NC_CHECK(write(fd, out, size) == (ssize_t)size);
    close(fd);
    char cmd[1024], text[16384];
    snprintf(cmd, sizeof cmd, "'%s' '%s' 2>&1", tool, path);
    FILE *p = popen(cmd, "r");
    size_t n = p ? fread(text, 1, sizeof text - 1, p) : 0;
    text[n] = '\0';
    int rc = p ? pclose(p) : -1;
    NC_CHECKF(rc == 0, "exrheader exit %d: %s", rc, text);
    const char *want[] = {
        "compression (type compression): zip",
        "coc.Y, 32-bit floating-point, sampling 1 1",
        "N.X, 16-bit floating-point, sampling 1 1",
        "albedo.R, 16-bit floating-point, sampling 1 1",
        "Z, 32-bit floating-point, sampling 1 1",
        "focus (type float): 3.25",
        "aperture (type float): 1.4",
        "nominalFocalLength (type float): 85",
        "pinholeFocalLength (type float): 85",
        "worldToCamera (type m44f)",
        "worldToNDC (type m44f)",
        "capDate (type string): \"2024:02:29 13:14:15\"",
        "nocturne:params (type string): \"width=37&height=70&focus=3.25&fstop=1.4\"",
        "nocturne:build (type string): \"nocturne 0.1.0 test\"",
        "dataWindow (type box2i): (0 0) - (36 69)",
    };
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++)
        NC_CHECKF(strstr(text, want[i]) != NULL, "exrheader output lacks '%s'", want[i]);
    unlink(path);
    free(out);
    frame_free(&f);
}

int main(void) {
    NC_RUN(test_png_roundtrip_rgb);
    NC_RUN(test_png_roundtrip_rgba);
    NC_RUN(test_png_levels_and_options);
    NC_RUN(test_png_invalid_args);
    NC_RUN(test_png_decode_rejects);
    NC_RUN(test_jpeg_roundtrip);
    NC_RUN(test_jpeg_quality);
    NC_RUN(test_jpeg_decode_rejects);
    NC_RUN(test_exr_each_compression);
    NC_RUN(test_exr_threads_same_bytes);
    NC_RUN(test_exr_layer_subsets);
    NC_RUN(test_exr_default_date_and_strings);
    NC_RUN(test_exr_invalid);
    NC_RUN(test_exrheader_tool);
    return nc_test_finish();
}
