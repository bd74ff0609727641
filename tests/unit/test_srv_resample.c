/* test_srv_resample.c — srv_resample_rgba8, the filter that makes a stream group's frame into the
 * parts of its members' sizes (issue 15): shrinking averages over the footprint (a 1-pixel
 * checkerboard halves to flat grey, where point sampling would keep black or white, and stripes
 * of period 3 do not alias into bands of 0 and 255), flat stays
 * flat and a ramp stays linear at integer and odd ratios and with one side growing, and where
 * nothing shrinks it is exactly srv_upscale_rgba8. CPU only, well under a second. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "nc_test.h"
#include "server/srv_scale.h"

static unsigned char *img(int w, int h) { return calloc((size_t)w * (size_t)h * 4, 1); }

/* Stripes of period 3 (one white column in three), shrunk by 2 and by 2.5: the widened kernel
 * gives 85 within a few dozen levels (58..99 and 83..88 here: Catmull-Rom is no ideal low-pass),
 * where point sampling or the kernel not widened alias into bands (0..143 and 0..221). */
static void check_stripes(int sw, int dw) {
    enum { H = 8 };
    unsigned char *src = img(sw, H), *dst = img(dw, H);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < sw; x++) memset(src + ((size_t)y * sw + x) * 4, x % 3 ? 0 : 255, 4);
    srv_resample_rgba8(src, sw, H, dst, dw, H);
    int lo = 255, hi = 0;
    for (int x = 4; x < dw - 4; x++) {
        int v = dst[((size_t)(H / 2) * dw + x) * 4];
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    NC_CHECKF(hi - lo <= 48 && lo >= 50 && hi <= 120, "stripes %d -> %d: %d..%d, want about 85", sw,
              dw, lo, hi);
    free(src);
    free(dst);
}

static void test_stripes_do_not_alias(void) {
    check_stripes(320, 160);
    check_stripes(400, 160);
}

static void test_checkerboard_halves_to_grey(void) {
    enum { SW = 320, SH = 180, DW = 160, DH = 90 };
    unsigned char *src = img(SW, SH), *dst = img(DW, DH);
    for (int y = 0; y < SH; y++)
        for (int x = 0; x < SW; x++)
            memset(src + ((size_t)y * SW + x) * 4, (x + y) & 1 ? 255 : 0, 4);
    srv_resample_rgba8(src, SW, SH, dst, DW, DH);
    int worst = 0;
    for (int y = 2; y < DH - 2; y++)
        for (int x = 2; x < DW - 2; x++) {
            int d = abs(dst[((size_t)y * DW + x) * 4] - 128);
            if (d > worst) worst = d;
        }
    NC_CHECKF(worst <= 2, "checkerboard halved: off grey by %d (point sampled?)", worst);
    free(src);
    free(dst);
}

/* Flat stays flat; a horizontal ramp stays the ramp at each output's centre. */
static void check_flat_and_ramp(int sw, int sh, int dw, int dh) {
    unsigned char *src = img(sw, sh), *dst = img(dw, dh);
    memset(src, 77, (size_t)sw * sh * 4);
    srv_resample_rgba8(src, sw, sh, dst, dw, dh);
    int off = 0;
    for (size_t i = 0; i < (size_t)dw * dh * 4; i++) off += dst[i] != 77;
    NC_CHECKF(off == 0, "%dx%d -> %dx%d flat: %d values changed", sw, sh, dw, dh, off);
    double k = 250.0 / sw;
    for (int y = 0; y < sh; y++)
        for (int x = 0; x < sw; x++) memset(src + ((size_t)y * sw + x) * 4, (int)lround(x * k), 4);
    srv_resample_rgba8(src, sw, sh, dst, dw, dh);
    double worst = 0;
    int margin = 3 * (sw > dw ? 1 : dw / sw + 1);
    for (int x = margin; x < dw - margin; x++) {
        double want = ((x + 0.5) * sw / dw - 0.5) * k;
        double d = fabs(dst[((size_t)(dh / 2) * dw + x) * 4] - want);
        if (d > worst) worst = d;
    }
    NC_CHECKF(worst <= 1.0, "%dx%d -> %dx%d ramp: off by %.2f", sw, sh, dw, dh, worst);
    free(src);
    free(dst);
}

static void test_flat_and_ramp(void) {
    check_flat_and_ramp(1280, 720, 640, 360);
    check_flat_and_ramp(300, 170, 160, 90);
    check_flat_and_ramp(640, 360, 160, 90);
    check_flat_and_ramp(100, 180, 160, 90); /* wider, lower */
}

static void test_growing_is_the_upscaler(void) {
    enum { SW = 56, SH = 32, DW = 160, DH = 90 };
    unsigned char *src = img(SW, SH), *a = img(DW, DH), *b = img(DW, DH);
    for (int i = 0; i < SW * SH * 4; i++) src[i] = (unsigned char)(i * 37 % 251);
    srv_resample_rgba8(src, SW, SH, a, DW, DH);
    srv_upscale_rgba8(src, SW, SH, b, DW, DH);
    NC_CHECK(!memcmp(a, b, (size_t)DW * DH * 4));
    free(src);
    free(a);
    free(b);
}

int main(void) {
    NC_RUN(test_checkerboard_halves_to_grey);
    NC_RUN(test_stripes_do_not_alias);
    NC_RUN(test_flat_and_ramp);
    NC_RUN(test_growing_is_the_upscaler);
    return nc_test_finish();
}
