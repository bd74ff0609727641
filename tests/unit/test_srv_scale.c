/* test_srv_scale.c — the stream's adaptive resolution controller (server/srv_scale.c) on
 * synthetic render times t(s) = fixed + per_px * s^2 with ±20% noise: it converges to the largest
 * scale that meets the budget, holds it under the noise (no oscillation), climbs back when frames
 * get cheaper, steps down again when they get dearer, and never goes under min_scale. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "nc_test.h"
#include "server/srv_scale.h"

static uint32_t rng = 12345;
static double noise(void) { /* uniform in [0.8, 1.2] */
    rng = rng * 1664525u + 1013904223u;
    return 0.8 + 0.4 * (double)(rng >> 8) / (double)(1u << 24);
}

typedef struct cost {
    double fixed, per_px;
} cost;
static double t_at(cost k, double s) { return k.fixed + k.per_px * s * s; }

/* Feed n parts; returns how many times the scale changed. */
static int run(srv_scale *c, cost k, double budget, int n) {
    int moves = 0;
    for (int i = 0; i < n; i++)
        moves += srv_scale_update(c, t_at(k, srv_scale_get(c)) * noise(), budget);
    return moves;
}

/* The largest level whose noiseless time meets the budget (the answer the test expects). */
static double best(cost k, double budget, double min_scale) {
    for (int l = 0; l < SRV_SCALE_LEVELS; l++)
        if (t_at(k, srv_scale_levels[l]) <= budget || srv_scale_levels[l] <= min_scale + 1e-9)
            return srv_scale_levels[l];
    return srv_scale_levels[SRV_SCALE_LEVELS - 1];
}

static void test_converges_and_holds(void) {
    const double budget = 100; /* fps 10 */
    /* costs whose answer lies clearly between levels (the next larger scale at least 1.3x the
     * budget, the answer at most 0.85x), so the hysteresis band never decides the answer */
    const cost ks[] = {{20, 200}, {10, 500}, {40, 600}, {5, 80}, {60, 1000}, {30, 100}};
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; i++) {
        srv_scale c;
        srv_scale_init(&c, 0.25);
        double want = best(ks[i], budget, 0.25);
        run(&c, ks[i], budget, 40);
        NC_CHECKF(srv_scale_get(&c) == want, "cost %g+%g s^2: scale %g after 40 parts, want %g",
                  ks[i].fixed, ks[i].per_px, srv_scale_get(&c), want);
        int moves = run(&c, ks[i], budget, 400);
        NC_CHECKF(moves == 0 && srv_scale_get(&c) == want,
                  "cost %g+%g s^2: %d moves under ±20%% noise (now %g)", ks[i].fixed, ks[i].per_px,
                  moves, srv_scale_get(&c));
    }
}

static void test_climbs_back(void) {
    srv_scale c;
    srv_scale_init(&c, 0.25);
    cost dear = {20, 200}, cheap = {10, 50};
    run(&c, dear, 100, 40);
    NC_CHECK(srv_scale_get(&c) == 0.5);
    run(&c, cheap, 100, 60); /* t(1) = 60: the full scale meets the budget again */
    NC_CHECKF(srv_scale_get(&c) == 1.0, "cheaper frames: scale %g, want 1", srv_scale_get(&c));
    NC_CHECK(run(&c, cheap, 100, 300) == 0);
    run(&c, dear, 100, 40); /* dearer again: back down */
    NC_CHECKF(srv_scale_get(&c) == 0.5, "dearer frames: scale %g, want 0.5", srv_scale_get(&c));
}

static void test_min_scale(void) {
    srv_scale c;
    srv_scale_init(&c, 0.5);
    cost k = {50, 2000}; /* nothing meets the budget */
    run(&c, k, 100, 60);
    NC_CHECKF(srv_scale_get(&c) == 0.5, "min_scale 0.5: scale %g", srv_scale_get(&c));
    srv_scale_set_min(&c, 0.75);
    NC_CHECK(srv_scale_get(&c) == 0.75);
    run(&c, k, 100, 60);
    NC_CHECK(srv_scale_get(&c) == 0.75);
    srv_scale_set_min(&c, 0.25);
    run(&c, k, 100, 60);
    NC_CHECK(srv_scale_get(&c) == 0.25);
    srv_scale_init(&c, 1.0);
    run(&c, k, 100, 60);
    NC_CHECK(srv_scale_get(&c) == 1.0);
}

static void test_no_oscillation_on_the_edge(void) {
    /* a level that only just meets the budget (0.97x): the noise takes single parts and even
     * the smoothed time over it now and then, which must not move the scale back and forth */
    srv_scale c;
    srv_scale_init(&c, 0.25);
    cost k = {45, (97 - 45) / (0.75 * 0.75)};
    int early = run(&c, k, 100, 100), late = run(&c, k, 100, 1000);
    NC_CHECKF(early <= 2 && late == 0 && srv_scale_get(&c) == 0.75,
              "edge: %d moves early, %d late, at %g", early, late, srv_scale_get(&c));
}

static void test_size(void) {
    int w, h;
    srv_scale_size(0.35, 640, 360, 16, 16, &w, &h);
    NC_CHECK(w == 224 && h == 126);
    srv_scale_size(0.25, 40, 30, 16, 16, &w, &h);
    NC_CHECK(w == 16 && h == 16);
    srv_scale_size(1.0, 16, 16, 16, 16, &w, &h);
    NC_CHECK(w == 16 && h == 16);
}

/* The upscaler: a flat image stays flat, a linear ramp stays linear away from the clamped edges
 * (Catmull-Rom reproduces linear functions), and it is not nearest (no repeated columns). */
static void test_upscale(void) {
    enum { SW = 40, SH = 24, DW = 160, DH = 90 };
    static unsigned char src[SW * SH * 4], dst[DW * DH * 4];
    for (int i = 0; i < SW * SH * 4; i++) src[i] = 77;
    srv_upscale_rgba8(src, SW, SH, dst, DW, DH);
    int off = 0;
    for (int i = 0; i < DW * DH * 4; i++) off += dst[i] != 77;
    NC_CHECKF(off == 0, "flat: %d values changed", off);
    for (int y = 0; y < SH; y++)
        for (int x = 0; x < SW; x++)
            for (int c = 0; c < 4; c++) src[(y * SW + x) * 4 + c] = (unsigned char)(x * 6);
    srv_upscale_rgba8(src, SW, SH, dst, DW, DH);
    double worst = 0;
    int repeats = 0;
    for (int x = 8; x < DW - 8; x++) {
        double want = ((x + 0.5) * SW / DW - 0.5) * 6; /* the ramp at this output's centre */
        double d = fabs(dst[(45 * DW + x) * 4] - want);
        if (d > worst) worst = d;
        repeats += dst[(45 * DW + x) * 4] == dst[(45 * DW + x - 1) * 4];
    }
    NC_CHECKF(worst <= 0.51, "ramp: off by %.2f", worst);
    NC_CHECKF(repeats < 8, "ramp: %d repeated neighbours (nearest?)", repeats);
}

int main(void) {
    NC_RUN(test_converges_and_holds);
    NC_RUN(test_climbs_back);
    NC_RUN(test_min_scale);
    NC_RUN(test_no_oscillation_on_the_edge);
    NC_RUN(test_size);
    NC_RUN(test_upscale);
    return nc_test_finish();
}
