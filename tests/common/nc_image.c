/* nc_image.c — see nc_image.h. Test-only code: failures are printed to stderr with the path
 * involved, because the reader is a person looking at a failed CTest log. */
#include "nc_image.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "rn_capture.h"

static bool read_file(const char *path, uint8_t **data, size_t *size) {
    *data = NULL;
    *size = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return false;
    uint8_t *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n == cap) {
            size_t ncap = cap ? cap * 2 : 65536;
            uint8_t *p = realloc(buf, ncap);
            if (!p) {
                free(buf);
                fclose(f);
                return false;
            }
            buf = p;
            cap = ncap;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    bool ok = !ferror(f);
    fclose(f);
    if (!ok) {
        free(buf);
        return false;
    }
    *data = buf;
    *size = n;
    return true;
}

bool nc_png_load(const char *path, uint8_t **rgba, int *w, int *h) {
    uint8_t *data;
    size_t size;
    *rgba = NULL;
    if (!read_file(path, &data, &size)) return false;
    rn_status st = rn_png_decode(data, size, rgba, w, h);
    free(data);
    return st == RN_OK;
}

bool nc_png_save(const char *path, const uint8_t *rgba, int w, int h) {
    uint8_t *png = NULL;
    size_t size = 0;
    rn_png_opts o = {
        .level = 6, .filter = RN_PNG_FILTER_ADAPTIVE, .strategy = RN_PNG_STRATEGY_DEFAULT};
    if (rn_png_encode_ex(rgba, w, h, &o, &png, &size) != RN_OK) return false;
    FILE *f = fopen(path, "wb");
    bool ok = f && fwrite(png, 1, size, f) == size;
    if (f && fclose(f) != 0) ok = false;
    free(png);
    if (!ok) fprintf(stderr, "nc_png_save: cannot write %s: %s\n", path, strerror(errno));
    return ok;
}

nc_img_diff nc_image_compare(const uint8_t *a, const uint8_t *b, int w, int h, int tol) {
    nc_img_diff d = {0};
    size_t npix = (size_t)w * (size_t)h;
    double sq = 0;
    for (size_t i = 0; i < npix; i++) {
        int worst = 0;
        for (int c = 0; c < 4; c++) {
            int diff = abs((int)a[i * 4 + c] - (int)b[i * 4 + c]);
            if (diff > worst) worst = diff;
            sq += (double)diff * diff;
        }
        if (worst > d.max_diff) d.max_diff = worst;
        if (worst > tol) d.failing++;
    }
    d.fail_fraction = npix ? (double)d.failing / (double)npix : 0.0;
    double mse = npix ? sq / (double)(npix * 4) : 0.0;
    d.psnr = mse > 0 ? 10.0 * log10(255.0 * 255.0 / mse) : INFINITY;
    return d;
}

double nc_srgb_to_linear(double c) {
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

double nc_luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

double nc_mean_luminance(const uint8_t *rgba, int w, int h, int x, int y, int rw, int rh) {
    int x0 = x < 0 ? 0 : x, y0 = y < 0 ? 0 : y;
    int x1 = x + rw > w ? w : x + rw, y1 = y + rh > h ? h : y + rh;
    if (x1 <= x0 || y1 <= y0) return -1.0;
    double lut[256];
    for (int i = 0; i < 256; i++) lut[i] = nc_srgb_to_linear(i / 255.0);
    double sum = 0;
    for (int yy = y0; yy < y1; yy++)
        for (int xx = x0; xx < x1; xx++) {
            const uint8_t *p = rgba + ((size_t)yy * (size_t)w + (size_t)xx) * 4;
            sum += nc_luminance(lut[p[0]], lut[p[1]], lut[p[2]]);
        }
    return sum / ((double)(x1 - x0) * (double)(y1 - y0));
}

static bool make_dirs(const char *dir) {
    char tmp[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof tmp) return false;
    memcpy(tmp, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (tmp[i] == '/' || tmp[i] == '\0') {
            char save = tmp[i];
            tmp[i] = '\0';
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return false;
            tmp[i] = save;
        }
    }
    return true;
}

/* <out_dir>/<basename of golden without .png><suffix> */
static void artefact_path(char *dst, size_t cap, const char *out_dir, const char *golden,
                          const char *suffix) {
    const char *base = strrchr(golden, '/');
    base = base ? base + 1 : golden;
    size_t len = strlen(base);
    if (len > 4 && strcmp(base + len - 4, ".png") == 0) len -= 4;
    snprintf(dst, cap, "%s/%.*s%s", out_dir, (int)len, base, suffix);
}

static void write_actual(const char *golden_path, const uint8_t *rgba, int w, int h,
                         const char *out_dir) {
    if (!out_dir) return;
    char path[4096];
    if (!make_dirs(out_dir)) {
        fprintf(stderr, "golden: cannot create %s\n", out_dir);
        return;
    }
    artefact_path(path, sizeof path, out_dir, golden_path, ".actual.png");
    if (nc_png_save(path, rgba, w, h)) fprintf(stderr, "golden: wrote %s\n", path);
}

/* Diff image: the actual frame dimmed to a quarter in grey where within tolerance, red scaled by
 * the worst channel difference where not, so failing regions stand out at a glance. */
static void write_diff(const char *golden_path, const uint8_t *golden, const uint8_t *rgba, int w,
                       int h, int tol, const char *out_dir) {
    if (!out_dir) return;
    size_t npix = (size_t)w * (size_t)h;
    uint8_t *img = malloc(npix * 4);
    if (!img) return;
    for (size_t i = 0; i < npix; i++) {
        const uint8_t *a = golden + i * 4, *b = rgba + i * 4;
        int worst = 0;
        for (int c = 0; c < 4; c++) {
            int diff = abs((int)a[c] - (int)b[c]);
            if (diff > worst) worst = diff;
        }
        uint8_t *o = img + i * 4;
        if (worst > tol) {
            o[0] = (uint8_t)(worst * 2 > 127 ? 255 : 128 + worst * 2);
            o[1] = o[2] = 0;
        } else {
            o[0] = o[1] = o[2] = (uint8_t)((b[0] * 54 + b[1] * 183 + b[2] * 19) / 256 / 4);
        }
        o[3] = 255;
    }
    char path[4096];
    artefact_path(path, sizeof path, out_dir, golden_path, ".diff.png");
    if (nc_png_save(path, img, w, h)) fprintf(stderr, "golden: wrote %s\n", path);
    free(img);
}

bool nc_golden_check(const char *golden_path, const uint8_t *rgba, int w, int h, int tol,
                     double max_fail_fraction, const char *out_dir) {
    const char *upd = getenv("NC_UPDATE_GOLDENS");
    if (upd && strcmp(upd, "1") == 0) {
        bool ok = nc_png_save(golden_path, rgba, w, h);
        fprintf(stderr, "golden: %s %s\n", ok ? "updated" : "FAILED to update", golden_path);
        return ok;
    }
    uint8_t *golden = NULL;
    int gw = 0, gh = 0;
    if (!nc_png_load(golden_path, &golden, &gw, &gh)) {
        fprintf(stderr, "golden: cannot load %s (run with NC_UPDATE_GOLDENS=1 to create it)\n",
                golden_path);
        write_actual(golden_path, rgba, w, h, out_dir);
        return false;
    }
    if (gw != w || gh != h) {
        fprintf(stderr, "golden: %s is %dx%d, actual is %dx%d\n", golden_path, gw, gh, w, h);
        write_actual(golden_path, rgba, w, h, out_dir);
        free(golden);
        return false;
    }
    nc_img_diff d = nc_image_compare(golden, rgba, w, h, tol);
    bool ok = d.fail_fraction <= max_fail_fraction;
    if (!ok) {
        fprintf(stderr,
                "golden: %s mismatch: %ld pixels (%.4f%%) beyond tolerance %d (allowed %.4f%%), "
                "max diff %d, PSNR %.2f dB\n",
                golden_path, d.failing, d.fail_fraction * 100.0, tol, max_fail_fraction * 100.0,
                d.max_diff, d.psnr);
        write_actual(golden_path, rgba, w, h, out_dir);
        write_diff(golden_path, golden, rgba, w, h, tol, out_dir);
    }
    free(golden);
    return ok;
}
