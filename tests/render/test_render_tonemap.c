/* test_render_tonemap.c — exposure and the filmic tonemap, measured on the pixels:
 *   - an EV100 sweep (lower EV100 = brighter exposure) never darkens the frame, neither in mean
 *     luminance nor per pixel beyond the 8-bit quantisation (the ±1/255 dither is a fixed
 *     function of pixel and seed, so it cannot reorder exposures);
 *   - with the tonemap off highlights clip to white, with it on they are compressed: still
 *     ordered by their HDR radiance and mostly below white;
 *   - ev100=auto meters the frame as exposure.comp documents (mean log2 luminance of a 64x36
 *     grid + log2(100/12.5)), checked against the frame's own HDR radiance, and the result is
 *     a sensible exposure;
 *   - one stop is a factor of two: with the tonemap off, the 8-bit output decoded with the
 *     exact sRGB formula is linear radiance times the exposure, so over the pixels far from
 *     black and from clipping the summed radiance of EV100 e-k is 2^k times that of e (within
 *     1%, k = -3..3 around two base EVs), and its absolute level is the frame's EXR radiance
 *     times the saturation-based exposure 1 / (1.2 * 2^EV100) (ISO 12232: 78 / (S q) with
 *     S = 100, q = 0.65), also within 1%. */
#include "rt_common.h"

#define Q "preset=street&width=160&height=90"

static void test_ev_sweep(void) {
    const double evs[] = {8, 6, 4, 3, 2, 1, 0, -2};
    const int n = sizeof evs / sizeof *evs;
    rn_frame prev;
    memset(&prev, 0, sizeof prev);
    double prev_mean = -1;
    for (int i = 0; i < n; i++) {
        rn_frame f;
        if (!rt_render_q(&f, NULL, Q "&ev100=%g", evs[i])) break;
        NC_CHECKF(fabsf(f.ev100 - (float)evs[i]) < 1e-5f, "frame reports ev100 %g, asked %g",
                  f.ev100, evs[i]);
        double mean = rt_mean_lum(&f);
        long darker = 0;
        double worst = 0;
        if (prev.rgba8) {
            for (size_t k = 0; k < (size_t)f.width * f.height; k++) {
                double drop =
                    rt_pixel_lum_code(prev.rgba8 + k * 4) - rt_pixel_lum_code(f.rgba8 + k * 4);
                if (drop > worst) worst = drop;
                /* one 8-bit code of rounding per channel */
                if (drop > 1.0) darker++;
            }
            NC_CHECKF(mean > prev_mean, "ev100 %g -> %g: mean luminance %.5f -> %.5f", evs[i - 1],
                      evs[i], prev_mean, mean);
            NC_CHECKF(darker == 0, "ev100 %g -> %g: %ld pixels darker (worst by %.2f codes)",
                      evs[i - 1], evs[i], darker, worst);
        }
        printf("  ev100 %5.1f: mean luminance %.5f, largest per-pixel drop from the previous %.2f "
               "codes\n",
               evs[i], mean, worst);
        rn_frame_release(&prev);
        prev = f;
        prev_mean = mean;
    }
    /* the sweep spans from a dark frame to a bright one */
    NC_CHECK(prev_mean > 0.2);
    rn_frame_release(&prev);
}

/* A bright exposure of the close-up (lamp-lit face and window glow well above 1 after
 * exposure): tonemap off clips, tonemap on compresses. HDR radiance from an EXR render of the
 * same view tells which pixels are highlights and how they are ordered. */
typedef struct yc {
    double y, code;
} yc; /* a highlight: HDR luminance, tonemapped code */

static int cmp_yc(const void *a, const void *b) {
    double x = ((const yc *)a)->y, y = ((const yc *)b)->y;
    return x < y ? -1 : x > y;
}

static void test_highlights(void) {
    const char *q = "preset=closeup&width=160&height=90&ev100=-1";
    rn_frame on, off, hdr;
    nc_frame_params p;
    NC_REQUIRE(rt_render_q(&hdr, &p, "%s&format=exr&layers=rgba", q));
    NC_REQUIRE(hdr.hdr);
    if (!rt_render_q(&on, NULL, "%s", q)) goto out_hdr;
    if (!rt_render_q(&off, NULL, "%s&effects=-tonemap", q)) goto out_on;
    double exposure = 1.0 / (1.2 * pow(2.0, -1.0));
    size_t npx = (size_t)on.width * on.height;
    long hi = 0, off_white = 0, on_white = 0;
    double sum_lo = 0, sum_hi = 0, y_lo = 0, y_hi = 0;
    long n_lo = 0, n_hi = 0;
    yc *hl = calloc(npx, sizeof *hl);
    NC_REQUIRE(hl);
    /* highlights: every channel above 1 after exposure, so they clip without the tonemap. The
     * filmic curve itself saturates far up (about 10x over), so compression is asked of the
     * moderate highlights: brightest channel at most 3x over white. */
    for (size_t k = 0; k < npx; k++) {
        const float *c = hdr.hdr + k * 4;
        double mn = fmin(c[0], fmin(c[1], c[2])) * exposure,
               mx = fmax(c[0], fmax(c[1], c[2])) * exposure;
        if (mn <= 1.0 || mx > 3.0) continue;
        hi++;
        const uint8_t *a = off.rgba8 + k * 4, *b = on.rgba8 + k * 4;
        off_white += a[0] >= 254 && a[1] >= 254 && a[2] >= 254;
        on_white += b[0] >= 254 && b[1] >= 254 && b[2] >= 254;
        double y = nc_luminance(c[0], c[1], c[2]) * exposure, code = rt_pixel_lum_code(b);
        hl[hi - 1] = (yc){y, code};
    }
    /* ordering: the brighter highlights stay brighter after compression — the dimmest and the
     * brightest third of them (by luminance, not fixed bands: how many fall in a band moves
     * with the scene) */
    qsort(hl, (size_t)hi, sizeof *hl, cmp_yc);
    for (long k = 0; k < hi / 3; k++) {
        sum_lo += hl[k].code, y_lo += hl[k].y, n_lo++;
        sum_hi += hl[hi - 1 - k].code, y_hi += hl[hi - 1 - k].y, n_hi++;
    }
    free(hl);
    printf("  %ld highlight pixels: %ld white without tonemap, %ld with; tonemapped mean code %.1f "
           "(dimmest third, luminance %.2f) vs %.1f (brightest third, %.2f)\n",
           hi, off_white, on_white, n_lo ? sum_lo / n_lo : 0, n_lo ? y_lo / n_lo : 0,
           n_hi ? sum_hi / n_hi : 0, n_hi ? y_hi / n_hi : 0);
    NC_CHECKF(hi >= 30, "only %ld highlight pixels at this exposure", hi);
    NC_CHECKF(off_white >= hi * 95 / 100, "tonemap off: %ld of %ld highlights clipped", off_white,
              hi);
    NC_CHECKF(on_white <= hi / 100, "tonemap on: %ld of %ld highlights still white", on_white, hi);
    NC_CHECKF(n_lo >= 10 && y_hi > 1.2 * y_lo,
              "highlight thirds: %ld pixels, luminance %.2f vs %.2f", n_lo, n_lo ? y_lo / n_lo : 0,
              n_hi ? y_hi / n_hi : 0);
    if (n_lo >= 10) NC_CHECK(sum_hi / n_hi > sum_lo / n_lo + 2.0);
    /* the tonemap also lifts nothing into clipping that was not a highlight */
    long extra = 0;
    for (size_t k = 0; k < npx; k++) {
        const float *c = hdr.hdr + k * 4;
        const uint8_t *b = on.rgba8 + k * 4;
        if (fmax(c[0], fmax(c[1], c[2])) * exposure < 0.8 && b[0] >= 254 && b[1] >= 254 &&
            b[2] >= 254)
            extra++;
    }
    NC_CHECKF(extra == 0, "%ld mid-tone pixels white after the tonemap", extra);
    rn_frame_release(&off);
out_on:
    rn_frame_release(&on);
out_hdr:
    rn_frame_release(&hdr);
}

/* exposure.comp's meter, recomputed on the HDR frame: at 320x180 the 64x36 grid's bilinear
 * taps land exactly on texel centres (x = 5i + 2, y = 5j + 2). */
static double metered_ev(const rn_frame *f) {
    double sum = 0;
    for (int j = 0; j < 36; j++)
        for (int i = 0; i < 64; i++) {
            const float *c = f->hdr + ((size_t)(5 * j + 2) * f->width + (5 * i + 2)) * 4;
            sum += log2(fmax(nc_luminance(c[0], c[1], c[2]), 1e-4));
        }
    return fmin(20.0, fmax(-10.0, sum / (64 * 36) + log2(100.0 / 12.5)));
}

static void test_auto_exposure(void) {
    const char *presets[] = {"street", "closeup"};
    for (int i = 0; i < 2; i++) {
        rn_frame png, exr;
        /* the EXR first: its EV must not be left over from an earlier frame */
        NC_REQUIRE(rt_render_q(&exr, NULL,
                               "preset=%s&width=320&height=180&ev100=auto&format=exr&layers=rgba",
                               presets[i]));
        if (!rt_render_q(&png, NULL, "preset=%s&width=320&height=180&ev100=auto", presets[i])) {
            rn_frame_release(&exr);
            return;
        }
        double want = exr.hdr ? metered_ev(&exr) : NAN;
        double mean = rt_mean_lum(&png);
        printf("  %s: ev100=auto metered %.3f (recomputed %.3f, EXR frame says %.3f), mean "
               "luminance %.4f\n",
               presets[i], png.ev100, want, exr.ev100, mean);
        NC_CHECKF(fabs(png.ev100 - want) < 0.05, "%s: auto EV100 %.3f, the frame's HDR meters %.3f",
                  presets[i], png.ev100, want);
        NC_CHECKF(fabs(exr.ev100 - want) < 0.05,
                  "%s: EXR frame reports EV100 %.3f, its HDR meters %.3f", presets[i], exr.ev100,
                  want);
        /* sensible: a night street meters between EV100 -4 and 8, and the picture is neither
         * crushed nor blown out */
        NC_CHECKF(png.ev100 > -4 && png.ev100 < 8, "%s: EV100 %.2f", presets[i], png.ev100);
        NC_CHECKF(mean > 0.02 && mean < 0.5, "%s: auto-exposed mean luminance %.4f", presets[i],
                  mean);
        rn_frame_release(&png);
        rn_frame_release(&exr);
    }
}

/* ---- one stop doubles linear radiance ---- */

/* IEC 61966-2-1, written out here rather than taken from the renderer or the test library. */
/* Sums, over the channels whose exposed radiance lies well inside the 8-bit range at every EV of
 * the set, of the decoded output and of the exposed EXR radiance. The selection is made on the
 * EXR radiance, not on the noisy codes, so the +-1/255 dither and rounding average out instead
 * of biasing the sums at the cut. */
#define EV_N 7
static void ev_sums(const rn_frame *hdr, rn_frame *png, const double *ev, int n, double *out_sum,
                    double *hdr_sum, long *count) {
    /* codes 24..230: above where one code is a large step, below the clip with the dither */
    const double lo = nc_srgb_to_linear(24 / 255.0), hi = nc_srgb_to_linear(230 / 255.0);
    for (int i = 0; i < n; i++) out_sum[i] = hdr_sum[i] = 0;
    *count = 0;
    size_t npx = (size_t)hdr->width * hdr->height;
    for (size_t k = 0; k < npx; k++)
        for (int c = 0; c < 3; c++) {
            double l = hdr->hdr[k * 4 + c];
            bool in = true;
            for (int i = 0; i < n && in; i++) {
                double e = l / (1.2 * pow(2.0, ev[i]));
                in = e >= lo && e <= hi;
            }
            if (!in) continue;
            (*count)++;
            for (int i = 0; i < n; i++) {
                out_sum[i] += nc_srgb_to_linear(png[i].rgba8[k * 4 + c] / 255.0);
                hdr_sum[i] += l / (1.2 * pow(2.0, ev[i]));
            }
        }
}

static void test_ev_stop_doubles(void) {
    /* two base EVs, three stops each way: street at 320x180 (a night street's lit facades,
     * lamps and windows span enough range that thousands of channels stay inside 24..230 over
     * six stops) */
    static const double base[2] = {-1.0, 1.0};
    for (int b = 0; b < 2; b++) {
        double ev[EV_N];
        for (int i = 0; i < EV_N; i++) ev[i] = base[b] - 3 + i;
        rn_frame hdr, png[EV_N];
        memset(png, 0, sizeof png);
        NC_REQUIRE(rt_render_q(&hdr, NULL,
                               "preset=street&width=320&height=180&effects=-tonemap"
                               "&ev100=%g&format=exr&layers=rgba",
                               base[b]));
        NC_REQUIRE(hdr.hdr);
        bool ok = true;
        for (int i = 0; i < EV_N && ok; i++)
            ok = rt_render_q(&png[i], NULL,
                             "preset=street&width=320&height=180&effects=-tonemap"
                             "&ev100=%g",
                             ev[i]);
        if (ok) {
            double out[EV_N], lin[EV_N];
            long n = 0;
            ev_sums(&hdr, png, ev, EV_N, out, lin, &n);
            /* a window of 3 stops around the base (EVs base-1..base+1, both directions) keeps
             * many more channels in range for the per-stop checks */
            double out3[3], lin3[3];
            long n3 = 0;
            ev_sums(&hdr, png + 2, ev + 2, 3, out3, lin3, &n3);
            printf("  base EV100 %g: %ld channels in range over EV %g..%g, %ld over %g..%g\n",
                   base[b], n, ev[0], ev[EV_N - 1], n3, ev[2], ev[4]);
            NC_CHECKF(n >= 1000 && n3 >= 5000, "too few channels in range: %ld, %ld", n, n3);
            for (int i = 0; n > 0 && i < EV_N; i++) {
                int k = (int)lrint(base[b] - ev[i]); /* stops brighter than the base */
                double ratio = out[i] / out[3], want = pow(2.0, k);
                double absr = out[i] / lin[i];
                printf("    EV100 %5.1f: output %+d stops from base: x%.4f (want x%g, %+.3f%%); "
                       "decoded / (radiance / (1.2 * 2^EV)) %.4f\n",
                       ev[i], k, ratio, want, 100 * (ratio / want - 1), absr);
                NC_CHECKF(fabs(ratio / want - 1) <= 0.01,
                          "EV100 %g -> %g: linear output x%.4f, %d stops want x%g", ev[3], ev[i],
                          ratio, k, want);
                NC_CHECKF(fabs(absr - 1) <= 0.01,
                          "EV100 %g: output %.4f of radiance / (1.2 * 2^EV100)", ev[i], absr);
            }
            for (int i = 0; n3 > 0 && i < 2; i++) {
                /* one stop each way from the base: down (EV+1) halves, up (EV-1) doubles */
                double r = out3[i] / out3[i + 1];
                printf("    EV100 %g -> %g: x%.4f (%+.3f%% from x2)\n", ev[3 + i], ev[2 + i], r,
                       100 * (r / 2 - 1));
                NC_CHECKF(fabs(r / 2 - 1) <= 0.01, "EV100 %g -> %g: linear output x%.4f, want x2",
                          ev[3 + i], ev[2 + i], r);
            }
        }
        for (int i = 0; i < EV_N; i++) rn_frame_release(&png[i]);
        rn_frame_release(&hdr);
    }
}

int main(void) {
    rt_begin();
    RT_RUN(test_ev_sweep);
    RT_RUN(test_highlights);
    RT_RUN(test_auto_exposure);
    RT_RUN(test_ev_stop_doubles);
    return rt_end();
}
