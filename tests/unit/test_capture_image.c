/* test_capture_image.c — nc_testimg, the image helpers render tests rely on: comparison
 * statistics, luminance, PNG files, and the golden check's update / pass / fail paths. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "nc_image.h"
#include "nc_test.h"

static uint8_t *gradient(int w, int h) {
    uint8_t *p = malloc((size_t)w * h * 4);
    for (int i = 0; i < w * h; i++) {
        p[i * 4 + 0] = (uint8_t)(i % w * 255 / (w - 1));
        p[i * 4 + 1] = (uint8_t)(i / w * 255 / (h - 1));
        p[i * 4 + 2] = (uint8_t)(i * 3);
        p[i * 4 + 3] = (uint8_t)(200 + i % 50);
    }
    return p;
}

static void test_compare(void) {
    const int w = 20, h = 10;
    uint8_t *a = gradient(w, h), *b = gradient(w, h);
    nc_img_diff d = nc_image_compare(a, b, w, h, 0);
    NC_CHECK(d.max_diff == 0 && d.failing == 0 && d.fail_fraction == 0 && isinf(d.psnr));
    b[(3 * w + 4) * 4 + 1] = (uint8_t)(a[(3 * w + 4) * 4 + 1] + 10);
    b[(7 * w + 9) * 4 + 3] = (uint8_t)(a[(7 * w + 9) * 4 + 3] - 3);
    d = nc_image_compare(a, b, w, h, 5);
    NC_CHECKF(d.max_diff == 10 && d.failing == 1, "max %d failing %ld", d.max_diff, d.failing);
    NC_CHECK(fabs(d.fail_fraction - 1.0 / (w * h)) < 1e-12);
    double mse = (100.0 + 9.0) / (w * h * 4.0);
    NC_CHECKF(fabs(d.psnr - 10 * log10(255.0 * 255.0 / mse)) < 1e-9, "psnr %f", d.psnr);
    d = nc_image_compare(a, b, w, h, 2);
    NC_CHECK(d.failing == 2);
    free(a), free(b);
}

static void test_luminance(void) {
    NC_CHECK(nc_srgb_to_linear(0) == 0 && fabs(nc_srgb_to_linear(1) - 1) < 1e-12);
    NC_CHECKF(fabs(nc_srgb_to_linear(0.5) - 0.214041) < 1e-5, "%f", nc_srgb_to_linear(0.5));
    NC_CHECK(fabs(nc_srgb_to_linear(0.02) - 0.02 / 12.92) < 1e-12);
    NC_CHECK(fabs(nc_luminance(1, 1, 1) - 1) < 1e-12 &&
             fabs(nc_luminance(0, 1, 0) - 0.7152) < 1e-12);
    const int w = 8, h = 6;
    uint8_t *p = calloc((size_t)w * h * 4, 1);
    for (int y = 2; y < 4; y++)
        for (int x = 2; x < 6; x++)
            p[(y * w + x) * 4 + 0] = p[(y * w + x) * 4 + 1] = p[(y * w + x) * 4 + 2] = 255;
    NC_CHECK(fabs(nc_mean_luminance(p, w, h, 2, 2, 4, 2) - 1) < 1e-12);
    NC_CHECK(fabs(nc_mean_luminance(p, w, h, 0, 0, w, h) - 8.0 / 48.0) < 1e-12);
    NC_CHECK(fabs(nc_mean_luminance(p, w, h, 4, 3, 100, 100) - 2.0 / 12.0) <
             1e-12); /* clipped to 4x3 */
    NC_CHECK(nc_mean_luminance(p, w, h, 20, 20, 4, 4) == -1.0);
    free(p);
}

static int exists(const char *path) {
    struct stat st;
    return stat(path, &st) == 0;
}

static void test_png_files_and_golden(void) {
    char dir[512], golden[600], out_dir[600], actual[700], diffp[700];
    const char *tmp = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/nc_golden_XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    NC_REQUIRE(mkdtemp(dir) != NULL);
    snprintf(golden, sizeof golden, "%s/frame.png", dir);
    snprintf(out_dir, sizeof out_dir, "%s/out/nested", dir);
    snprintf(actual, sizeof actual, "%s/frame.actual.png", out_dir);
    snprintf(diffp, sizeof diffp, "%s/frame.diff.png", out_dir);
    const int w = 23, h = 11;
    uint8_t *img = gradient(w, h), *back = NULL;
    int bw, bh;

    NC_CHECK(nc_png_save(golden, img, w, h));
    NC_CHECK(nc_png_load(golden, &back, &bw, &bh) && bw == w && bh == h &&
             memcmp(back, img, (size_t)w * h * 4) == 0);
    free(back);
    back = NULL;
    NC_CHECK(!nc_png_load("/nonexistent/nope.png", &back, &bw, &bh) && back == NULL);
    unlink(golden);

    unsetenv("NC_UPDATE_GOLDENS");
    NC_CHECK(!nc_golden_check(golden, img, w, h, 2, 0.0, out_dir)); /* missing golden */
    NC_CHECK(exists(actual) && !exists(golden));
    unlink(actual);

    setenv("NC_UPDATE_GOLDENS", "1", 1);
    NC_CHECK(nc_golden_check(golden, img, w, h, 2, 0.0, out_dir));
    NC_CHECK(exists(golden));
    unsetenv("NC_UPDATE_GOLDENS");
    NC_CHECK(nc_golden_check(golden, img, w, h, 0, 0.0, out_dir));

    uint8_t *changed = malloc((size_t)w * h * 4);
    memcpy(changed, img, (size_t)w * h * 4);
    changed[(5 * w + 7) * 4 + 2] ^= 0x40; /* one pixel far off */
    changed[(1 * w + 1) * 4 + 0] =
        (uint8_t)(img[(1 * w + 1) * 4 + 0] ^ 1); /* one within tolerance */
    NC_CHECK(
        nc_golden_check(golden, changed, w, h, 2, 1.0 / (w * h), out_dir)); /* one pixel allowed */
    NC_CHECK(!exists(actual));
    NC_CHECK(!nc_golden_check(golden, changed, w, h, 2, 0.0, out_dir));
    NC_CHECK(exists(actual) && exists(diffp));
    uint8_t *dimg = NULL;
    NC_CHECK(nc_png_load(diffp, &dimg, &bw, &bh) && bw == w && bh == h);
    if (dimg) {
        const uint8_t *bad = dimg + (5 * w + 7) * 4, *near = dimg + (1 * w + 1) * 4;
        NC_CHECKF(bad[0] >= 128 && bad[1] == 0 && bad[2] == 0, "failing pixel %d,%d,%d", bad[0],
                  bad[1], bad[2]);
        NC_CHECK(near[0] == near[1] && near[1] == near[2] && near[0] < 64); /* grey, dimmed */
    }
    free(dimg);
    NC_CHECK(nc_png_load(actual, &back, &bw, &bh) && memcmp(back, changed, (size_t)w * h * 4) == 0);
    free(back);
    NC_CHECK(!nc_golden_check(golden, img, w - 1, h, 255, 1.0, NULL)); /* size mismatch */
    free(changed), free(img);
    unlink(actual), unlink(diffp), unlink(golden);
    char sub[600];
    snprintf(sub, sizeof sub, "%s/out/nested", dir);
    rmdir(sub);
    snprintf(sub, sizeof sub, "%s/out", dir);
    rmdir(sub);
    rmdir(dir);
}

int main(void) {
    NC_RUN(test_compare);
    NC_RUN(test_luminance);
    NC_RUN(test_png_files_and_golden);
    return nc_test_finish();
}
