/* test_render_ibl.c — image-based lighting from the scene (ibl, pass_probes.c): the street's
 * reflection probes, read back from the device, measured here with this file's own cube
 * geometry (Vulkan's face table, exact texel solid angles):
 *   - the probes exist (4, 64-texel faces, 6 levels) and their build is timed;
 *   - every prefiltered level equals a brute-force convolution of the read-back level 0 with the
 *     level's normalised Phong lobe, over every texel of level 0, at sampled texels of each face
 *     (the brightest included) within 3% + a small absolute term;
 *   - the SH9 irradiance of a constant-colour environment is that colour at every normal, and the
 *     probes' uploaded SH agrees with a brute-force cosine integral of their captures;
 *   - a capture shows the lit scene: the neon sign, a lamp's glass and the upper windows are far
 *     brighter than the sky straight up (which also pins the faces' orientation);
 *   - toggling ibl changes lit surface pixels and leaves every sky pixel bit-identical;
 *   - the probes are device state: a cache drop and a device reset rebuild them, and the frame
 *     after is bit-identical to the one before;
 *   - a build failing at its Nth host allocation or Vulkan creation (a spread of N over all of
 *     them; render.faults leaves the build to this test) answers RN_ERR_NO_MEMORY, loses no
 *     device, leaks no device memory, and the next frame is the same as before any fault. */
#include "gpu_shared.h"
#include "renderer/core/rn_cubemap.h"
#include "renderer/rn_fault.h"
#include "rt_common.h"

static rn_probe_info info;

/* ---- this test's own cube geometry (Vulkan spec, "Cube Map Face Selection") ---- */

static void face_dir(int f, double s, double t, double d[3]) {
    /* the major axis and (sc, tc) of each face, inverted */
    static const double ax[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                    {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    static const double sc[6][3] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0},
                                    {1, 0, 0},  {1, 0, 0}, {-1, 0, 0}};
    static const double tc[6][3] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1},
                                    {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    double l = 0;
    for (int k = 0; k < 3; k++) {
        d[k] = ax[f][k] + s * sc[f][k] + t * tc[f][k];
        l += d[k] * d[k];
    }
    for (int k = 0; k < 3; k++) d[k] /= sqrt(l);
}

static void texel_dir(int f, int x, int y, int n, double d[3]) {
    face_dir(f, (2.0 * x + 1.0) / n - 1.0, (2.0 * y + 1.0) / n - 1.0, d);
}

/* solid angle: the integral of (1 + s^2 + t^2)^-3/2 over the texel, by 4x4 midpoint sums */
static double texel_omega(int x, int y, int n) {
    double h = 2.0 / n, sum = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = -1 + h * (x + (i + 0.5) / 4), t = -1 + h * (y + (j + 0.5) / 4);
            sum += pow(1 + s * s + t * t, -1.5);
        }
    return sum * h * h / 16;
}

static const float *texel(const float *lv, int n, int f, int x, int y) {
    return lv + (((size_t)f * n + y) * n + x) * 4;
}

/* The texel of an n-face level that direction d falls in. */
static void texel_at(const double d[3], int n, int *f, int *x, int *y) {
    double a[3] = {fabs(d[0]), fabs(d[1]), fabs(d[2])}, ma, s, t;
    if (a[0] >= a[1] && a[0] >= a[2]) {
        *f = d[0] > 0 ? 0 : 1, ma = a[0], s = d[0] > 0 ? -d[2] : d[2], t = -d[1];
    } else if (a[1] >= a[2]) {
        *f = d[1] > 0 ? 2 : 3, ma = a[1], s = d[0], t = d[1] > 0 ? d[2] : -d[2];
    } else {
        *f = d[2] > 0 ? 4 : 5, ma = a[2], s = d[2] > 0 ? d[0] : -d[0], t = -d[1];
    }
    *x = (int)((s / ma + 1) * 0.5 * n), *y = (int)((t / ma + 1) * 0.5 * n);
    if (*x >= n) *x = n - 1;
    if (*y >= n) *y = n - 1;
}

/* Brightest luminance within +-r texels of direction d (on its face). */
static double lum_near(const float *lv, int n, const double d[3], int r) {
    int f, x, y;
    texel_at(d, n, &f, &x, &y);
    double best = 0;
    for (int j = -r; j <= r; j++)
        for (int i = -r; i <= r; i++) {
            int xx = x + i, yy = y + j;
            if (xx < 0 || yy < 0 || xx >= n || yy >= n) continue;
            const float *c = texel(lv, n, f, xx, yy);
            best = fmax(best, 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
        }
    return best;
}

static void save_faces(const float *lv, int n, const char *name) {
#ifdef RT_OUT_DIR
    /* the six faces side by side, each enlarged to 128 texels, exposed like the street presets
     * (EV100 2) and Reinhard-tonemapped */
    const int z = 128 / n, w = 6 * n * z, h = n * z;
    uint8_t *px = malloc((size_t)w * h * 4);
    if (!px) return;
    double k = 1.0 / (1.2 * 4.0);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int f = x / (n * z);
            const float *c = texel(lv, n, f, x / z % n, y / z);
            uint8_t *o = px + ((size_t)y * w + x) * 4;
            for (int j = 0; j < 3; j++) {
                double v = c[j] * k;
                o[j] = (uint8_t)(255.0 * pow(v / (1 + v), 1 / 2.2) + 0.5);
            }
            o[3] = 255;
        }
    char path[512];
    snprintf(path, sizeof path, "%s/%s", RT_OUT_DIR, name);
    nc_png_save(path, px, w, h);
    free(px);
#else
    (void)lv, (void)n, (void)name;
#endif
}

static void test_build(void) {
    double t0 = rt_now_ms();
    NC_REQUIRE(rn_renderer_probes(rt_r, NC_SCENE_STREET, &info) == RN_OK);
    printf("  probes built in %.0f ms (captures %.0f ms, prefilter + SH %.0f ms; call %.0f ms)\n",
           info.build_ms, info.capture_ms, info.prefilter_ms, rt_now_ms() - t0);
    NC_CHECKF(info.count == 4 && info.face == 64 && info.levels == 6, "%u probes, %u px, %u levels",
              info.count, info.face, info.levels);
    NC_CHECKF(info.builds == 1, "%u builds", info.builds);
    rn_probe_info calib;
    NC_REQUIRE(rn_renderer_probes(rt_r, NC_SCENE_CALIBRATION, &calib) == RN_OK);
    NC_CHECKF(calib.count == 0, "the calibration scene has no probes, yet %u", calib.count);
}

static void test_prefilter_matches_bruteforce(void) {
    const int n = (int)info.face;
    double worst = 0;
    for (uint32_t p = 0; p < info.count; p += 2) {
        float *base = NULL;
        NC_REQUIRE(rn_renderer_probe_level(rt_r, p, 0, &base) == RN_OK);
        if (p == 0) save_faces(base, n, "ibl_probe0_level0.png");
        /* level 0's directions and solid angles, for the brute force */
        size_t texels = (size_t)6 * n * n;
        double *dw = malloc(texels * 4 * sizeof(double));
        NC_REQUIRE(dw);
        for (int f = 0, i = 0; f < 6; f++)
            for (int y = 0; y < n; y++)
                for (int x = 0; x < n; x++, i++) {
                    texel_dir(f, x, y, n, &dw[i * 4]);
                    dw[i * 4 + 3] = texel_omega(x, y, n);
                }
        for (uint32_t l = 1; l < info.levels; l++) {
            float *lv = NULL;
            NC_REQUIRE(rn_renderer_probe_level(rt_r, p, l, &lv) == RN_OK);
            if (p == 0 && l == 3) save_faces(lv, n >> l, "ibl_probe0_level3.png");
            const int m = n >> l;
            const double power = 2048.0 / pow(4.0, l); /* gpu_shared.h NC_GPU_PROBE_POWER0 / 4^l */
            double mean = 0;
            int bf = 0, bx = 0, by = 0;
            double bl = -1;
            for (int f = 0; f < 6; f++)
                for (int y = 0; y < m; y++)
                    for (int x = 0; x < m; x++) {
                        const float *c = texel(lv, m, f, x, y);
                        double L = (c[0] + c[1] + c[2]) / 3;
                        mean += L / (6.0 * m * m);
                        if (L > bl) bl = L, bf = f, bx = x, by = y;
                    }
            /* per face: the brightest texel of the level and 3 spread ones */
            for (int k = 0; k < 19; k++) {
                int f = k < 18 ? k / 3 : bf;
                int x = k < 18 ? (int)((k * 7 + 3) % m) : bx;
                int y = k < 18 ? (int)((k * 5 + 1) % m) : by;
                double r[3], acc[3] = {0, 0, 0}, wsum = 0;
                texel_dir(f, x, y, m, r);
                for (size_t i = 0; i < texels; i++) {
                    const double *w = &dw[i * 4];
                    double d = r[0] * w[0] + r[1] * w[1] + r[2] * w[2];
                    if (d <= 0) continue;
                    double wt = pow(d, power) * w[3];
                    for (int j = 0; j < 3; j++) acc[j] += wt * base[i * 4 + j];
                    wsum += wt;
                }
                const float *got = texel(lv, m, f, x, y);
                for (int j = 0; j < 3; j++) {
                    double ref = acc[j] / wsum, err = fabs(got[j] - ref);
                    double tol = 0.03 * ref + 0.002 * mean + 1e-4;
                    worst = fmax(worst, err / tol);
                    NC_CHECKF(err <= tol,
                              "probe %u level %u (power %.0f) face %d texel %d,%d channel %d: "
                              "uploaded %.5f, brute force %.5f",
                              p, l, power, f, x, y, j, got[j], ref);
                }
            }
            free(lv);
        }
        free(dw);
        free(base);
    }
    printf("  worst error / tolerance over the sampled texels: %.2f\n", worst);
}

static void test_sh_irradiance(void) {
    /* a constant environment through the same projection the probes use */
    const uint32_t n = 16;
    float *env = malloc((size_t)6 * n * n * 4 * sizeof(float));
    NC_REQUIRE(env);
    const float c[3] = {0.3f, 0.5f, 2.0f};
    for (size_t i = 0; i < (size_t)6 * n * n; i++) {
        memcpy(env + i * 4, c, 12);
        env[i * 4 + 3] = 1;
    }
    float sh[9][3];
    rn_cube_sh9_irradiance(env, n, 0, sh);
    double worst = 0;
    for (int k = 0; k < 64; k++) {
        double d[3];
        face_dir(k % 6, sin(k * 1.7), cos(k * 2.3), d);
        float df[3] = {(float)d[0], (float)d[1], (float)d[2]}, e[3];
        rn_sh9_eval(sh, df, e);
        for (int j = 0; j < 3; j++) worst = fmax(worst, fabs(e[j] - c[j]) / c[j]);
    }
    printf("  constant environment: SH irradiance / pi off by at most %.2e of the colour\n", worst);
    NC_CHECKF(worst < 1e-3, "constant environment: SH irradiance off by %.2e of the colour", worst);
    free(env);

    /* the uploaded SH of a probe against a cosine-weighted brute force over its capture: SH9 keeps
     * the low frequencies only (a small bright lamp rings), so the band is wider */
    const int m = (int)info.face;
    float *base = NULL;
    NC_REQUIRE(rn_renderer_probe_level(rt_r, 1, 0, &base) == RN_OK);
    const double normals[6][3] = {{0, 1, 0}, {0, -1, 0}, {1, 0, 0},
                                  {0, 0, 1}, {0, 0, -1}, {-0.6, 0.8, 0}};
    for (int k = 0; k < 6; k++) {
        double ref = 0;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < m; y++)
                for (int x = 0; x < m; x++) {
                    double d[3];
                    texel_dir(f, x, y, m, d);
                    double cs = d[0] * normals[k][0] + d[1] * normals[k][1] + d[2] * normals[k][2];
                    if (cs <= 0) continue;
                    const float *t = texel(base, m, f, x, y);
                    double lum = 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
                    ref += fmin(lum, info.irradiance_max) * cs * texel_omega(x, y, m) / M_PI;
                }
        float nf[3] = {(float)normals[k][0], (float)normals[k][1], (float)normals[k][2]}, e[3];
        rn_sh9_eval((const float(*)[3])info.sh[1], nf, e);
        double got = 0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2];
        printf("  probe 1 normal (%.1f %.1f %.1f): SH9 irradiance/pi %.4f, brute force %.4f\n",
               normals[k][0], normals[k][1], normals[k][2], got, ref);
        NC_CHECKF(fabs(got - ref) <= 0.25 * ref + 0.01, "probe 1 normal %d: SH %.4f, exact %.4f", k,
                  got, ref);
    }
    free(base);
}

/* The irradiance cubes the lighting reads (cube count + i of the array) hold probe i's SH9
 * evaluated toward each texel's direction, clamped at 0, to half precision, at the level the
 * lighting reads (NC_GPU_PROBE_IRR_LOD) and at level 0; every other cube index is refused. */
static void test_irradiance_cube(void) {
    const uint32_t levels[2] = {NC_GPU_PROBE_IRR_LOD, 0};
    for (uint32_t i = 0; i < info.count; i++)
        for (int li = 0; li < 2; li++) {
            float *lv = NULL;
            NC_REQUIRE(rn_renderer_probe_level(rt_r, info.count + i, levels[li], &lv) == RN_OK);
            const int m = (int)(info.face >> levels[li]);
            double worst = 0;
            for (int f = 0; f < 6; f++)
                for (int y = 0; y < m; y++)
                    for (int x = 0; x < m; x++) {
                        double d[3];
                        texel_dir(f, x, y, m, d);
                        float df[3] = {(float)d[0], (float)d[1], (float)d[2]}, e[3];
                        rn_sh9_eval((const float(*)[3])info.sh[i], df, e);
                        const float *t = texel(lv, m, f, x, y);
                        for (int j = 0; j < 3; j++) {
                            double want = e[j] > 0 ? e[j] : 0;
                            worst = fmax(worst, fabs(t[j] - want) / (want + 1e-3));
                        }
                    }
            printf("  probe %u irradiance cube level %u: worst relative error %.2e\n", i,
                   levels[li], worst);
            NC_CHECKF(worst < 2e-3, "probe %u irradiance level %u off by %.2e", i, levels[li],
                      worst);
            free(lv);
        }
    float *none = NULL;
    NC_CHECK(rn_renderer_probe_level(rt_r, 2 * info.count, 0, &none) == RN_ERR_INVALID && !none);
}
static void test_capture_emissive(void) {
    const int n = (int)info.face;
    float *base = NULL;
    NC_REQUIRE(rn_renderer_probe_level(rt_r, 1, 0, &base) == RN_OK);
    const float *pp = info.pos[1]; /* (-7, 1.5, 0) */
    /* the neon sign's centre and the glass of the lamp at x = -3 (rn_scene_street.c) */
    double to_neon[3] = {-4.2 - pp[0], 3.05 - pp[1], -6.84 - pp[2]};
    double to_lamp[3] = {-3.0 - pp[0], 4.695 - pp[1], -4.6 - pp[2]};
    double up[3] = {0, 1, 0};
    double sky = lum_near(base, n, up, 0);
    double neon = lum_near(base, n, to_neon, 1), lamp = lum_near(base, n, to_lamp, 1);
    /* the upper windows: the brightest texel toward either facade 8.5 to 14 m up */
    double windows = 0;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                double d[3];
                texel_dir(f, x, y, n, d);
                if (fabs(d[2]) < 0.05) continue;
                double h = pp[1] + d[1] * 7.0 / fabs(d[2]);
                if (h < 8.5 || h > 14.0) continue; /* floors 2 and 3: above lamps and flares */
                const float *c = texel(base, n, f, x, y);
                windows = fmax(windows, 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
            }
    printf("  probe 1 capture, cd/m^2: sky straight up %.4f, neon %.1f, lamp glass %.0f, upper "
           "windows %.1f\n",
           sky, neon, lamp, windows);
    NC_CHECKF(sky > 0 && sky < 1, "sky straight up %.4f cd/m^2", sky);
    NC_CHECKF(neon > 100 * sky, "neon %.3f vs sky %.4f", neon, sky);
    NC_CHECKF(lamp > 1000 * sky, "lamp %.3f vs sky %.4f", lamp, sky);
    NC_CHECKF(windows > 100 * sky, "windows %.3f vs sky %.4f", windows, sky);
    free(base);
}

static void test_toggle_changes_surfaces_only(void) {
    const char *q = "preset=street&width=320&height=180&format=exr&layers=rgba,z&effects=all,-dof";
    rn_frame on, off;
    NC_REQUIRE(rt_render_q(&on, NULL, "%s", q));
    NC_REQUIRE(rt_render_q(&off, NULL, "%s,-ibl", q));
    NC_REQUIRE(on.hdr && on.depth && off.hdr);
    long sky = 0, sky_changed = 0, surf = 0, surf_changed = 0;
    for (long i = 0; i < (long)on.width * on.height; i++) {
        bool is_sky = !isfinite(on.depth[i]);
        bool changed = memcmp(on.hdr + i * 4, off.hdr + i * 4, 12) != 0;
        sky += is_sky, surf += !is_sky;
        sky_changed += is_sky && changed, surf_changed += !is_sky && changed;
    }
    printf("  ibl on/off: %ld of %ld sky pixels differ, %ld of %ld surface pixels\n", sky_changed,
           sky, surf_changed, surf);
    NC_CHECKF(sky > 1000, "only %ld sky pixels in the street preset", sky);
    NC_CHECKF(sky_changed == 0, "%ld sky pixels changed with ibl", sky_changed);
    NC_CHECKF(surf_changed > surf * 9 / 10, "only %ld of %ld surface pixels changed with ibl",
              surf_changed, surf);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

static void test_rebuilt_after_drop_and_reset(void) {
    const char *q = "preset=puddle&width=256&height=144";
    rn_frame a, b, c;
    NC_REQUIRE(rt_render_q(&a, NULL, "%s", q));
    rn_renderer_drop_caches(rt_r, false);
    NC_REQUIRE(rt_render_q(&b, NULL, "%s", q));
    rn_probe_info i1;
    NC_REQUIRE(rn_renderer_probes(rt_r, NC_SCENE_STREET, &i1) == RN_OK);
    NC_CHECKF(i1.builds == info.builds + 1, "builds %u after a cache drop (before %u)", i1.builds,
              info.builds);
    NC_CHECKF(rt_same_rgba(&a, &b), "the frame after the probes were rebuilt differs");
    NC_REQUIRE(rn_renderer_reset_device(rt_r) == RN_OK);
    NC_REQUIRE(rt_render_q(&c, NULL, "%s", q));
    rn_probe_info i2;
    NC_REQUIRE(rn_renderer_probes(rt_r, NC_SCENE_STREET, &i2) == RN_OK);
    NC_CHECKF(i2.builds == 1 && i2.count == 4, "after a device reset: %u builds, %u probes",
              i2.builds, i2.count);
    NC_CHECKF(rt_same_rgba(&a, &c), "the frame after a device reset differs");
    rn_frame_release(&a);
    rn_frame_release(&b);
    rn_frame_release(&c);
}

static uint64_t live_bytes(void) {
    rn_memory_stats m;
    rn_renderer_memory_stats(rt_r, &m);
    return m.bytes_live;
}

static void test_build_faults(void) {
    const char *q = "preset=puddle&width=128&height=72";
    rn_frame ref, f;
    NC_REQUIRE(rt_render_q(&ref, NULL, "%s", q));
    static const rn_fault_kind kinds[2] = {RN_FAULT_HOST, RN_FAULT_VULKAN};
    rn_probe_info pi;
    for (int k = 0; k < 2; k++) {
        rn_renderer_drop_caches(rt_r, false);
        uint64_t base = live_bytes();
        rn_fault_arm(kinds[k], UINT64_MAX);
        NC_REQUIRE(rn_renderer_probes(rt_r, NC_SCENE_STREET, &pi) == RN_OK);
        uint64_t total = rn_fault_calls(kinds[k]);
        rn_fault_disarm_all();
        NC_CHECKF(total > 24, "%llu allocation points in a build of 24 frames",
                  (unsigned long long)total);
        for (uint64_t i = 0; i < 6 && total > 1; i++) {
            uint64_t n = 1 + i * (total - 1) / 5;
            rn_renderer_drop_caches(rt_r, false);
            rn_fault_arm(kinds[k], n);
            rn_status st = rn_renderer_probes(rt_r, NC_SCENE_STREET, &pi);
            bool fired = rn_fault_fired(kinds[k]);
            rn_fault_disarm_all();
            NC_CHECKF(fired, "kind %d point %llu of %llu not reached", k, (unsigned long long)n,
                      (unsigned long long)total);
            NC_CHECKF(st == RN_ERR_NO_MEMORY && pi.count == 0,
                      "build with kind %d fault %llu of %llu: %s, %u probes", k,
                      (unsigned long long)n, (unsigned long long)total, rn_status_str(st),
                      pi.count);
            NC_CHECKF(!rn_renderer_device_lost(rt_r), "kind %d fault %llu lost the device", k,
                      (unsigned long long)n);
            rn_renderer_drop_caches(rt_r, false);
            NC_CHECKF(live_bytes() == base, "kind %d fault %llu: %llu bytes live, baseline %llu", k,
                      (unsigned long long)n, (unsigned long long)live_bytes(),
                      (unsigned long long)base);
        }
        printf("  %s faults: %llu points in a build, 6 faulted\n", k ? "vulkan" : "host",
               (unsigned long long)total);
    }
    NC_REQUIRE(rt_render_q(&f, NULL, "%s", q));
    NC_CHECKF(rt_same_rgba(&ref, &f), "the frame after the faulted builds differs");
    rn_frame_release(&ref);
    rn_frame_release(&f);
}

int main(void) {
    rt_begin();
    RT_RUN(test_build);
    if (info.count) {
        RT_RUN(test_prefilter_matches_bruteforce);
        RT_RUN(test_sh_irradiance);
        RT_RUN(test_irradiance_cube);
        RT_RUN(test_capture_emissive);
    }
    RT_RUN(test_toggle_changes_surfaces_only);
    RT_RUN(test_rebuilt_after_drop_and_reset);
    RT_RUN(test_build_faults);
    return rt_end();
}
