/* test_render_msaa.c — deferred shading with 4x MSAA (issue 4): the edge-optimised lighting
 * (pass 1 per pixel where the heuristic finds one surface, marking the stencil; pass 2 per sample
 * where the stencil stayed clear) against the reference that shades every sample; edge pixels
 * are few and include every silhouette pixel found independently from the per-sample depth (a
 * 1x frame at 4x the size samples exactly the 4x sample locations) and the pixels whose samples
 * see two materials at one depth (the surface id's case, from the same frame's albedo); the
 * pipeline-statistics queries equal the compute invocations the edge pixels of view=edges need
 * (pass 2) and one per pixel plus lavapipe's few extra rows (pass 1 and the reference);
 * anti-aliasing produces intermediate values on a high-contrast silhouette, and msaa off
 * produces none. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "nc_image.h"
#include "nc_test.h"
#include "rt_common.h"

/* Count edge pixels of view=edges (pure white there, a dim albedo elsewhere). */
static long count_edges(const rn_frame *f, uint8_t **mask) {
    long n = 0;
    size_t np = (size_t)f->width * f->height;
    if (mask) *mask = calloc(np, 1);
    for (size_t k = 0; k < np; k++) {
        const uint8_t *p = &f->rgba8[k * 4];
        bool e = p[0] == 255 && p[1] == 255 && p[2] == 255;
        n += e;
        if (mask && *mask) (*mask)[k] = e;
    }
    return n;
}

static void test_reference_equal(void) {
    const char *presets[] = {"closeup", "street"};
    for (int i = 0; i < 2; i++) {
        char q[256];
        /* dof off: it would blur both images alike and hide differences */
        snprintf(q, sizeof q, "preset=%s&width=320&height=180&effects=-dof", presets[i]);
        rn_frame opt, ref;
        rn_renderer_set_msaa_reference(rt_r, false);
        NC_REQUIRE(rt_render_q(&opt, NULL, "%s", q));
        rn_renderer_set_msaa_reference(rt_r, true);
        bool ok = rt_render_q(&ref, NULL, "%s", q);
        rn_renderer_set_msaa_reference(rt_r, false);
        if (!ok) {
            rn_frame_release(&opt);
            return;
        }
        nc_img_diff d = nc_image_compare(opt.rgba8, ref.rgba8, opt.width, opt.height, 1);
        printf("  %s: edge-optimised vs all-samples: max diff %d/255, %.3f%% of pixels beyond "
               "1/255, PSNR %.1f dB\n",
               presets[i], d.max_diff, 100 * d.fail_fraction, d.psnr);
        /* per-pixel shading of a pixel whose samples lie on one surface is the shading of their
         * mean, not the mean of their shadings: the two agree to first order; where light
         * changes within a pixel (sharp highlights, shadow and spot-cone borders, grazing wet
         * road just under the heuristic's depth allowance) a few pixels stay apart, 0.23% on
         * closeup at 320x180. The street's reflections add more: a sharp reflection changes
         * within a pixel with no edge in the G-buffer (a lamp's or a window's mirror image in a
         * puddle, the kerb's in the wet road), and pass 1 shades it once. Street measured: 0.40%
         * without reflections, 0.43% with the planar one, 0.78% with every reflection (planar,
         * billboards on the kerbs and glass, the probes), PSNR 58 dB; 1% is the bound. */
        NC_CHECKF(d.fail_fraction <= (i == 0 ? 0.004 : 0.01),
                  "%s: %.3f%% of pixels differ by more than 1/255", presets[i],
                  100 * d.fail_fraction);
        NC_CHECKF(d.psnr >= 55.0, "%s: PSNR %.1f dB", presets[i], d.psnr);
        NC_CHECK(opt.lighting_invocations[0] > 0 && opt.lighting_invocations[1] > 0);
        /* the reference shades every sample in one full-screen pass; lavapipe counts its
         * sample-rate invocations once per pixel, plus the extra rows of the pass 1 note: the
         * count equals pass 1's full-screen triangle exactly (measured at the 8 sizes there,
         * closeup and street), at most 7.5 rows over one per pixel */
        long np = (long)opt.width * opt.height;
        unsigned long long r1 = ref.lighting_invocations[1];
        NC_CHECKF(ref.lighting_invocations[0] == 0 && r1 == opt.lighting_invocations[0] &&
                      r1 >= (unsigned long long)np &&
                      2 * r1 <= 2ull * (unsigned long long)np + 15ull * (unsigned)opt.width,
                  "%s reference: pipeline statistics %llu / %llu for %ld pixels (pass 1: %llu)",
                  presets[i], (unsigned long long)ref.lighting_invocations[0], r1, np,
                  (unsigned long long)opt.lighting_invocations[0]);
        rn_frame_release(&opt);
        rn_frame_release(&ref);
    }
}

/* Pass 2 shades each sample of an edge pixel with the reference's code, so in linear HDR (EXR)
 * every edge pixel must match the reference to float rounding: a stricter check of pass 2, the
 * edge list and the emissive pass on edges than the 8-bit comparison above. */
static void test_edge_pixels_match_reference_hdr(void) {
    const char *presets[] = {"closeup", "street"};
    for (int i = 0; i < 2; i++) {
        char q[256];
        snprintf(q, sizeof q, "preset=%s&width=320&height=180&effects=-dof", presets[i]);
        rn_frame e, opt, ref;
        NC_REQUIRE(rt_render_q(&opt, NULL, "%s&format=exr&layers=rgba", q));
        NC_REQUIRE(rt_render_q(&e, NULL, "%s&view=edges", q));
        rn_renderer_set_msaa_reference(rt_r, true);
        bool ok = rt_render_q(&ref, NULL, "%s&format=exr&layers=rgba", q);
        rn_renderer_set_msaa_reference(rt_r, false);
        NC_REQUIRE(ok);
        uint8_t *mask = NULL;
        long edges = count_edges(&e, &mask), bad = 0;
        double worst = 0;
        for (size_t k = 0; mask && k < (size_t)e.width * e.height; k++) {
            if (!mask[k]) continue;
            double m = 0;
            for (int c = 0; c < 3; c++) {
                double a = opt.hdr[k * 4 + c], b = ref.hdr[k * 4 + c];
                double rel = fabs(a - b) / (fabs(b) + 1e-3);
                if (!(rel <= m)) m = rel; /* NaN counts as worst */
            }
            if (!(m <= worst)) worst = m;
            bad += !(m <= 2e-3);
        }
        printf("  %s: %ld edge pixels, %ld differ from the reference by more than 0.2%% (worst "
               "%.2g)\n",
               presets[i], edges, bad, worst);
        NC_CHECKF(edges > 0 && bad == 0,
                  "%s: %ld of %ld edge pixels differ from the reference (worst %.3g)", presets[i],
                  bad, edges, worst);
        free(mask);
        rn_frame_release(&e);
        rn_frame_release(&opt);
        rn_frame_release(&ref);
    }
}

/* accumulate=N runs both lighting passes once per sub-frame, and the frame reports the sum: pass 1
 * shades nearly every pixel in each (the jitter moves only the edges), so three sub-frames count
 * close to three times one frame's pass 1 (measured 3.01x on street at 160x90, pass 2 2.97x), and
 * more than 2.5x whatever the jitter does to the few edge pixels; likewise the statistics queries.
 */
static void test_counters_sum_sub_frames(void) {
    rn_frame one, three;
    const char *q = "preset=street&width=160&height=90&effects=-dof";
    NC_REQUIRE(rt_render_q(&one, NULL, "%s", q));
    NC_REQUIRE(rt_render_q(&three, NULL, "%s&accumulate=3", q));
    double r0 = (double)three.lighting_shaded[0] / (double)one.lighting_shaded[0];
    double r1 = (double)three.lighting_shaded[1] / (double)(one.lighting_shaded[1] + 1);
    printf("  accumulate=3 / 1: pass 1 shaded x%.3f, pass 2 x%.3f, pass 1 statistics x%.3f\n", r0,
           r1, (double)three.lighting_invocations[0] / (double)(one.lighting_invocations[0] + 1));
    NC_CHECKF(r0 > 2.5 && r0 < 3.1, "pass 1 shaded %llu over 3 sub-frames, %llu in one",
              (unsigned long long)three.lighting_shaded[0],
              (unsigned long long)one.lighting_shaded[0]);
    NC_CHECKF(r1 > 1.5, "pass 2 shaded %llu over 3 sub-frames, %llu in one",
              (unsigned long long)three.lighting_shaded[1],
              (unsigned long long)one.lighting_shaded[1]);
    NC_CHECKF(three.lighting_invocations[0] > 2 * one.lighting_invocations[0],
              "pass 1 statistics %llu over 3 sub-frames, %llu in one",
              (unsigned long long)three.lighting_invocations[0],
              (unsigned long long)one.lighting_invocations[0]);
    rn_frame_release(&one);
    rn_frame_release(&three);
}

static void test_edges_and_statistics(void) {
    const char *presets[] = {"closeup", "street", "puddle", "overview"};
    for (int i = 0; i < 4; i++) {
        rn_frame e, f;
        char q[256];
        snprintf(q, sizeof q, "preset=%s&width=320&height=180", presets[i]);
        NC_REQUIRE(rt_render_q(&e, NULL, "%s&view=edges", q));
        long edges = count_edges(&e, NULL);
        long px = (long)e.width * e.height;
        double share = (double)edges / px;
        NC_REQUIRE(rt_render_q(&f, NULL, "%s&effects=-dof", q));
        printf("  %-8s edges %5.2f%% of pixels; lighting pass 1 shaded %llu (%ld non-edge pixels), "
               "pass 2 %llu (4 x %ld edge pixels = %ld); pipeline statistics %llu / %llu\n",
               presets[i], 100 * share, (unsigned long long)f.lighting_shaded[0], px - edges,
               (unsigned long long)f.lighting_shaded[1], edges, 4 * edges,
               (unsigned long long)f.lighting_invocations[0],
               (unsigned long long)f.lighting_invocations[1]);
        if (i == 0) NC_CHECKF(share < 0.10, "closeup: %.2f%% edge pixels", 100 * share);
        NC_CHECKF(share < 0.25, "%s: %.2f%% edge pixels", presets[i], 100 * share);
        double p1 = (double)f.lighting_shaded[0], p2 = (double)f.lighting_shaded[1];
        NC_CHECKF(fabs(p1 - (double)(px - edges)) <= 0.02 * px,
                  "%s: pass 1 ran %.0f times for %ld non-edge pixels", presets[i], p1, px - edges);
        NC_CHECKF(fabs(p2 - 4.0 * edges) <= 0.05 * 4.0 * edges + 64,
                  "%s: pass 2 ran %.0f times for %ld edge pixels", presets[i], p2, edges);
        /* The pipeline-statistics queries, against the edge pixels of view=edges (not the
         * shaders' own counters). Pass 2 is a compute dispatch of groups of
         * NC_EDGE_GROUP_PIXELS = 16 edge pixels x 4 samples, one window of the list at this
         * size, so it invokes exactly 64 * ceil(edges / 16) (compute invocations count whole
         * groups; measured equal at 160x90 .. 1280x720). Pass 1 is one full-screen triangle
         * over every pixel (it discards edges inside the shader, so they count): at least one
         * invocation per pixel; lavapipe counts a few rows more: the width times 5.5 rows at
         * 64x36, 320x180 (+1760), 640x360 and 1280x720, 6.47 at 240x135 and 7.5 at 96x54,
         * 160x90 and 480x270 (closeup and street alike), so up to 7.5 rows. */
        unsigned long long inv0 = f.lighting_invocations[0], inv1 = f.lighting_invocations[1];
        unsigned long long want1 = 64ull * (unsigned long long)((edges + 15) / 16);
        NC_CHECKF(inv1 == want1,
                  "%s: pass 2 pipeline statistics %llu compute invocations, "
                  "%ld edge pixels need %llu",
                  presets[i], inv1, edges, want1);
        NC_CHECKF(inv0 >= (unsigned long long)px &&
                      2 * inv0 <= 2ull * (unsigned long long)px + 15ull * (unsigned)e.width,
                  "%s: pass 1 pipeline statistics %llu fragment invocations for %ld pixels "
                  "(%ld non-edge)",
                  presets[i], inv0, px, px - edges);
        rn_frame_release(&e);
        rn_frame_release(&f);
    }
}

/* Every pixel whose 4x samples lie on surfaces at clearly different depths (or some on sky)
 * must be in the edge set of view=edges. The samples' depths are found without the renderer's
 * MSAA: Vulkan's standard 4x locations are (3/8, 1/8), (7/8, 3/8), (1/8, 5/8), (5/8, 7/8) of the
 * pixel, which are exactly the centres of pixels (1, 0), (3, 1), (0, 2), (2, 3) of the pixel's 4x4
 * block in a 1x frame at four times the size, so the EXR Z of that frame (msaa off) is each
 * sample's depth. Levels of detail are off for both frames (the LOD a mesh gets depends on the
 * frame size). A spread over 10% is a silhouette whatever the surface's slope: the heuristic's
 * depth allowance is at most 0.1% + 3.4% of the depth at 320x180 (slope capped at 8, msaa.glsl),
 * so no sample rule can excuse it; a pixel whose samples are all sky or all on one surface
 * within that spread is not counted. */
typedef struct sil_count {
    long sil, missed, missed_depth, sky_mix;
} sil_count;

static sil_count silhouettes_missed(const rn_frame *hi, const uint8_t *mask, int w, int h,
                                    double rel) {
    static const int sx[4] = {1, 3, 0, 2}, sy[4] = {0, 1, 2, 3};
    sil_count c = {0, 0, 0, 0};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int finite = 0;
            float zmin = INFINITY, zmax = 0;
            for (int i = 0; i < 4; i++) {
                float z = hi->depth[(size_t)(4 * y + sy[i]) * hi->width + 4 * x + sx[i]];
                if (!isfinite(z)) continue;
                finite++;
                zmin = fminf(zmin, z), zmax = fmaxf(zmax, z);
            }
            bool mix = finite > 0 && finite < 4;
            bool sil = mix || (finite == 4 && zmax > (float)(1.0 + rel) * zmin);
            if (!sil) continue;
            c.sil++;
            c.sky_mix += mix;
            if (!mask[(size_t)y * w + x]) {
                c.missed++;
                c.missed_depth += !mix;
                if (c.missed <= 5)
                    fprintf(stderr,
                            "    missed silhouette pixel (%d, %d): %d samples on geometry, "
                            "depth %.3f..%.3f m\n",
                            x, y, finite, zmin, zmax);
            }
        }
    return c;
}

/* Surface identity where depth cannot tell (the heuristic's surface id exists for it: meshes that
 * meet at one depth, such as eyelids on eyeballs or a sign on its wall). From the same 4x-size
 * 1x frame, per sample: a pixel whose samples all see geometry within 10% in depth and fall
 * into two groups, each of one albedo (equal within 1/2048: the albedo of one untextured
 * material, stored as 8-bit codes), the groups' albedos more than 1/16 apart in some channel,
 * lies on two materials, hence two meshes, and must be an edge. Not every such pixel is two
 * meshes: a texture with hard steps inside one mesh (the closeup's brick wall) and samples that
 * the two rasterisations put on different sides of a boundary (a box corner seen edge-on in the
 * overview) look the same. Measured: 3 of 168 (closeup, 1.8%), 0 of 309, 0 of 289, 2 of 425
 * (street, puddle, overview) are not edges; with the surface id ignored (mutation
 * msaa-heuristic-ignores-surface-id) street 86 of 309 and overview 104 of 425 are not. So at
 * most 3% of them may be missed (closeup 5, street 9, overview 12). */
static double albedo_diff(const float *a, const float *b) {
    double m = 0;
    for (int c = 0; c < 3; c++) m = fmax(m, fabs((double)a[c] - b[c]));
    return m;
}

/* How far apart the two albedo groups of 4 samples are (0 when no split into two groups of
 * equal albedo exists). Sample 3 is in group 0; bit k of m puts sample k in group 1. */
static double two_albedo_groups(const float *al[4]) {
    double best = 0;
    for (int m = 1; m < 8; m++) {
        bool ok = true;
        double apart = INFINITY;
        for (int a = 0; a < 4; a++)
            for (int b = a + 1; b < 4; b++) {
                bool same = (a < 3 ? (m >> a) & 1 : 0) == (b < 3 ? (m >> b) & 1 : 0);
                double d = albedo_diff(al[a], al[b]);
                if (same && d > 1.0 / 2048) ok = false;
                if (!same) apart = fmin(apart, d);
            }
        if (ok && apart > best) best = apart;
    }
    return best;
}

typedef struct id_count {
    long boundary, missed;
} id_count;

static id_count surface_boundaries_missed(const rn_frame *hi, const uint8_t *mask, int w, int h) {
    static const int sx[4] = {1, 3, 0, 2}, sy[4] = {0, 1, 2, 3};
    id_count c = {0, 0};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const float *al[4];
            float zmin = INFINITY, zmax = 0;
            for (int i = 0; i < 4; i++) {
                size_t s = (size_t)(4 * y + sy[i]) * hi->width + 4 * x + sx[i];
                float z = hi->depth[s];
                zmin = fminf(zmin, z), zmax = fmaxf(zmax, z);
                al[i] = &hi->albedo[s * 3];
            }
            /* sky or a depth silhouette: test_edges_contain_every_silhouette's */
            if (!isfinite(zmax) || zmax > 1.10f * zmin) continue;
            if (!(two_albedo_groups(al) > 1.0 / 16)) continue;
            c.boundary++;
            if (!mask[(size_t)y * w + x]) {
                c.missed++;
                if (c.missed <= 5)
                    fprintf(stderr, "    missed two-material pixel (%d, %d), depth %.3f..%.3f m\n",
                            x, y, zmin, zmax);
            }
        }
    return c;
}

static void test_edges_contain_every_silhouette(void) {
    const char *presets[] = {"closeup", "street", "puddle", "overview"};
    rn_renderer_set_lod(rt_r, false);
    for (int i = 0; i < 4; i++) {
        rn_frame e, hi;
        if (!rt_render_q(&e, NULL, "preset=%s&width=320&height=180&view=edges", presets[i])) break;
        if (!rt_render_q(&hi, NULL,
                         "preset=%s&width=1280&height=720&effects=-msaa,-dof"
                         "&format=exr&layers=z,albedo",
                         presets[i]) ||
            !hi.depth || !hi.albedo) {
            NC_CHECKF(false, "%s: no Z or albedo layer at 1280x720", presets[i]);
            rn_frame_release(&e);
            break;
        }
        uint8_t *mask = NULL;
        long edges = count_edges(&e, &mask);
        NC_REQUIRE(mask);
        sil_count c = silhouettes_missed(&hi, mask, e.width, e.height, 0.10);
        printf("  %-8s %ld silhouette pixels (%ld of them part sky) from the 4x-size depth, %ld "
               "not in the %ld edge pixels\n",
               presets[i], c.sil, c.sky_mix, c.missed, edges);
        NC_CHECKF(c.sil >= 100, "%s: only %ld silhouette pixels", presets[i], c.sil);
        /* A depth silhouette (every sample on geometry) is never missed. Where one sample
         * sees sky at one size and geometry at the other, the two rasterisations disagree: a
         * sample within the fixed-point snapping of an edge (1/256 px at 1280x720 vs at
         * 320x180) on a thin, distant shape (a cable or a roof edge 10-50 m away); measured 3
         * such pixels of 2536 silhouette pixels (street 2 of 682, overview 1 of 271), so 1%. */
        NC_CHECKF(c.missed_depth == 0, "%s: %ld depth silhouette pixels are not edges", presets[i],
                  c.missed_depth);
        NC_CHECKF(c.missed <= c.sil / 100, "%s: %ld of %ld silhouette pixels are not edges",
                  presets[i], c.missed, c.sil);
        id_count b = surface_boundaries_missed(&hi, mask, e.width, e.height);
        printf("  %-8s %ld two-material pixels at one depth, %ld not edges\n", presets[i],
               b.boundary, b.missed);
        NC_CHECKF(b.boundary >= 100, "%s: only %ld two-material pixels", presets[i], b.boundary);
        NC_CHECKF(b.missed <= 3 * b.boundary / 100,
                  "%s: %ld of %ld pixels on two materials at one depth are not edges", presets[i],
                  b.missed, b.boundary);
        free(mask);
        rn_frame_release(&e);
        rn_frame_release(&hi);
    }
    rn_renderer_set_lod(rt_r, true);
}

/* The 4x resolve is the mean of a pixel's four samples. The calibration scene's nearest sphere
 * (radiance 1000 on black, no lights: every sample is 1000 or 0) seen from 10 cm, 40 px across
 * at 320x180: each pixel's EXR radiance must equal the mean of its four samples taken from a 1x
 * frame at four times the size (pixels (1, 0), (3, 1), (0, 2), (2, 3) of its 4x4 block, as in
 * the silhouette test), i.e. 250 x the covered samples, to half-float rounding. */
#define RESOLVE_Q                                                                                  \
    "scene=calibration&cam_pos=-0.1,0,-0.9&cam_target=-0.1,0,-1&fov=10&format=exr"                 \
    "&layers=rgba"

static void test_resolve_is_sample_mean(void) {
    static const int sx[4] = {1, 3, 0, 2}, sy[4] = {0, 1, 2, 3};
    rn_frame lo, hi;
    rn_renderer_set_lod(rt_r, false);
    bool ok = rt_render_q(&lo, NULL, RESOLVE_Q "&width=320&height=180&effects=-dof");
    ok = ok && rt_render_q(&hi, NULL, RESOLVE_Q "&width=1280&height=720&effects=-dof,-msaa");
    rn_renderer_set_lod(rt_r, true);
    NC_REQUIRE(ok && lo.hdr && hi.hdr);
    long partial = 0, full = 0, bad = 0;
    double worst = 0;
    for (int y = 0; y < lo.height; y++)
        for (int x = 0; x < lo.width; x++) {
            for (int c = 0; c < 3; c++) {
                double want = 0;
                for (int i = 0; i < 4; i++)
                    want +=
                        0.25 * hi.hdr[((size_t)(4 * y + sy[i]) * hi.width + 4 * x + sx[i]) * 4 + c];
                double got = lo.hdr[((size_t)y * lo.width + x) * 4 + c];
                double err = fabs(got - want);
                if (err > worst) worst = err;
                bad += !(err <= 1e-3 * want + 1e-3);
                if (c == 0) {
                    partial += want > 1 && want < 999;
                    full += want >= 999;
                }
            }
        }
    printf("  near sphere: %ld pixels fully covered, %ld partly; resolve vs the mean of the four "
           "samples: worst %.3g, %ld channels off\n",
           full, partial, worst, bad);
    NC_CHECKF(full > 500 && partial > 60, "sphere: %ld full, %ld partial pixels", full, partial);
    NC_CHECKF(bad == 0, "%ld channels differ from the mean of their samples (worst %.3g)", bad,
              worst);
    rn_frame_release(&lo);
    rn_frame_release(&hi);
}

/* Calibration spheres: emissive 1000 on black, 4 px across at 1 m. Through the tonemap a
 * covered pixel saturates and an empty one is black (plus the +-1/255 dither): intermediate
 * codes can only come from partial coverage, i.e. anti-aliasing. */
static void test_silhouette_antialiasing(void) {
    rn_frame on, off;
    const char *q = "scene=calibration&width=1280&height=720&ev100=9";
    NC_REQUIRE(rt_render_q(&on, NULL, "%s&effects=-dof", q));
    NC_REQUIRE(rt_render_q(&off, NULL, "%s&effects=-msaa,-dof", q));
    long mid_on = 0, mid_off = 0, lit_on = 0, lit_off = 0;
    for (size_t k = 0; k < (size_t)on.width * on.height; k++) {
        uint8_t a = on.rgba8[k * 4], b = off.rgba8[k * 4];
        mid_on += a > 16 && a < 220;
        mid_off += b > 16 && b < 220;
        lit_on += a > 16;
        lit_off += b > 16;
    }
    printf("  spheres: msaa on %ld lit, %ld intermediate; off %ld lit, %ld intermediate\n", lit_on,
           mid_on, lit_off, mid_off);
    NC_CHECK(lit_off > 0 && lit_on > 0);
    NC_CHECKF(mid_on >= 8, "msaa on: only %ld intermediate pixels", mid_on);
    NC_CHECKF(mid_off == 0, "msaa off: %ld intermediate pixels", mid_off);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* The 4x G-buffer's colour targets are not cleared (pass_gbuffer.c): where no surface is, what
 * a previous frame left there must never show. Each output of the street (final frame, albedo
 * and edges views, EXR albedo and normal layers) rendered right after a frame whose surfaces
 * cover every pixel must equal the same output rendered after a frame with sky; the albedo and
 * edges views must be black in the sky. The frames reuse one set of transient images (checked:
 * none is created while the measured frames render), so the covering frame's G-buffer is what
 * the street's sky pixels find. */
#define COVER_Q "preset=closeup&width=160&height=90&fov=8&effects=-dof"
#define STREET_Q "preset=street&width=160&height=90&effects=-dof"

static bool after_cover(rn_frame *f, bool cover, const char *q) {
    rn_frame c;
    bool ok = rt_render_q(&c, NULL, "%s", cover ? COVER_Q : STREET_Q);
    rn_frame_release(&c);
    return ok && rt_render_q(f, NULL, STREET_Q "%s", q);
}

static void test_sky_shows_no_earlier_frame(void) {
    const char *qs[4] = {"", "&view=albedo", "&view=edges", "&format=exr&layers=z,n,albedo"};
    rn_frame ref[4], f[4], c;
    memset(ref, 0, sizeof ref);
    memset(f, 0, sizeof f);
    /* the covering frame has no sky */
    bool ok = rt_render_q(&c, NULL, COVER_Q "&format=exr&layers=z");
    long cover_sky = 0;
    for (size_t k = 0; ok && c.depth && k < (size_t)c.width * c.height; k++)
        cover_sky += !isfinite(c.depth[k]);
    NC_CHECKF(ok && c.depth && cover_sky == 0, "the covering frame has %ld sky pixels", cover_sky);
    rn_frame_release(&c);
    for (int i = 0; i < 4; i++) ok = ok && after_cover(&ref[i], false, qs[i]);
    rn_memory_stats m0, m1;
    rn_renderer_memory_stats(rt_r, &m0);
    for (int i = 0; i < 4; i++) ok = ok && after_cover(&f[i], true, qs[i]);
    rn_renderer_memory_stats(rt_r, &m1);
    NC_CHECKF(ok, "a frame failed to render");
    bool layers = f[3].depth && f[3].albedo && f[3].normal && ref[3].albedo && ref[3].normal;
    NC_CHECKF(!ok || layers, "the EXR frame lacks its z, n or albedo layer");
    if (ok && layers) {
        size_t np = (size_t)f[0].width * f[0].height;
        long sky = 0, lit_sky = 0, differ = 0;
        for (size_t k = 0; k < np; k++) {
            bool is_sky = !isfinite(f[3].depth[k]);
            sky += is_sky;
            for (int i = 0; i < 3; i++) {
                for (int ch = 0; ch < 4; ch++)
                    differ += f[i].rgba8[k * 4 + ch] != ref[i].rgba8[k * 4 + ch];
                const uint8_t *px = &f[i].rgba8[k * 4];
                if (i > 0 && is_sky) lit_sky += px[0] || px[1] || px[2];
            }
            for (int ch = 0; ch < 3; ch++)
                differ += f[3].albedo[k * 3 + ch] != ref[3].albedo[k * 3 + ch] ||
                          f[3].normal[k * 3 + ch] != ref[3].normal[k * 3 + ch];
        }
        printf("  street after a frame covering every pixel: %ld sky pixels, %ld values differ "
               "from the street after a frame with sky, %ld sky pixels not black in the debug "
               "views\n",
               sky, differ, lit_sky);
        NC_CHECKF(sky > 0, "no sky in the street preset");
        NC_CHECKF(differ == 0, "%ld values show the earlier frame", differ);
        NC_CHECKF(lit_sky == 0, "%ld sky pixels of the albedo and edges views are not black",
                  lit_sky);
        NC_CHECKF(m1.transients_created == m0.transients_created,
                  "%llu transient images created while the measured frames rendered: the street "
                  "may not have seen the covering frame's memory",
                  (unsigned long long)(m1.transients_created - m0.transients_created));
    }
    for (int i = 0; i < 4; i++) {
        rn_frame_release(&f[i]);
        rn_frame_release(&ref[i]);
    }
}

static long rss_kb(void) {
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "VmRSS:", 6)) kb = atol(line + 6);
    if (f) fclose(f);
    return kb;
}

/* Rendering frames must not grow the process. lavapipe specialises a shader on values of its
 * uniform buffer that feed its branches (inlined uniforms); the MSAA heuristic once read the view
 * matrix that way, and the driver compiled pass 1 again on every frame: 2 MB of memory and
 * ~10 ms each (the server grew 2.4 GB in the HTTP concurrency test). A renderer of its own: in
 * the shared one, after the frames of the tests above, that growth did not show. Checked with
 * the edge-optimised path, the reference and msaa off (resident set size, Linux). */
static void test_no_growth_per_frame(void) {
    rn_renderer *saved = rt_r, *own = NULL;
    rn_renderer_desc d = {.validate = true, .log = rt_log};
    NC_REQUIRE(rn_renderer_create(&d, &own) == RN_OK);
    rt_r = own;
    const char *q[3] = {"preset=street&width=64&height=36",
                        "preset=closeup&width=64&height=36&format=exr",
                        "preset=street&width=64&height=36&effects=-msaa"};
    for (int i = 0; i < 4; i++) {
        rn_renderer_set_msaa_reference(rt_r, i == 3);
        const char *query = q[i % 3];
        long before = 0;
        for (int k = 0; k < 16; k++) {
            if (k == 4) before = rss_kb(); /* after warm-up: caches filled */
            rn_frame f;
            /* every frame a new camera and focus, as a server sees them: a driver that specialised
             * shaders on uniform values would compile again for each */
            NC_REQUIRE(rt_render_q(&f, NULL, "%s&cam_pos=%.3f,1.6,%.3f&focus=%.2f", query,
                                   0.1 + 0.01 * k, 2.0 - 0.01 * k, 1.0 + 0.1 * k));
            rn_frame_release(&f);
        }
        long grew = rss_kb() - before;
        rn_renderer_set_msaa_reference(rt_r, false);
        if (before <= 0) continue; /* no /proc */
        printf("  %s%s: resident set %+ld kB over 12 frames\n", query, i == 3 ? " (reference)" : "",
               grew);
        NC_CHECKF(grew < 4096, "%s: the process grew by %ld kB over 12 frames", query, grew);
    }
    uint32_t ve = rn_renderer_validation_errors(own);
    NC_CHECKF(ve == 0, "%u validation errors in the test's own renderer", ve);
    rn_renderer_destroy(own);
    rt_r = saved;
}

int main(void) {
    rt_begin();
    /* lavapipe has everything msaa needs (4x targets, 4x S8 stencil, multisampled storage
     * images, subgroup ballots); a device without them renders 1x with a warning */
    NC_CHECKF(rn_renderer_effects_implemented(rt_r) & NC_FX_BIT(NC_FX_MSAA),
              "renderer without msaa");
    RT_RUN(test_reference_equal);
    RT_RUN(test_edge_pixels_match_reference_hdr);
    RT_RUN(test_edges_and_statistics);
    RT_RUN(test_counters_sum_sub_frames);
    RT_RUN(test_edges_contain_every_silhouette);
    RT_RUN(test_silhouette_antialiasing);
    RT_RUN(test_resolve_is_sample_mean);
    RT_RUN(test_sky_shows_no_earlier_frame);
    RT_RUN(test_no_growth_per_frame);
    return rt_end();
}
