/* bench_ibl.c — what image-based lighting from the scene costs: the reflection probes' build
 * (captures, prefilter and SH, upload; the first one pays the capture frames' shader compiles,
 * so a second build after a cache drop is timed too), and the deferred lighting's GPU time
 * (pass 1 + pass 2 at 4x MSAA) at 1280x720 on `street` and `puddle` with ibl on and off,
 * alternating, N runs each (default 5), median and minimum. Built with -DBENCH_NO_PROBES it runs
 * against a renderer without probes (the old sky fill) for the before/after comparison.
 * Usage: bench_ibl [N]. Not a CTest test. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "renderer/rn.h"
#include "renderer/rn_heap.h"

#define MAXRUNS 64

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void quiet_log(void *user, rn_log_level level, const char *msg) {
    (void)user;
    if (level >= RN_LOG_WARN) fprintf(stderr, "%s\n", msg);
}

/* The lighting passes' GPU time of one frame: "lighting" (pass 1 or 1x) and "lighting edges". */
static double lighting_ms(const rn_frame *f) {
    double ms = 0;
    for (int i = 0; i < f->pass_count; i++)
        if (!strcmp(f->passes[i].name, "lighting") || !strcmp(f->passes[i].name, "lighting edges"))
            ms += f->passes[i].gpu_ms;
    return ms;
}

int main(int argc, char **argv) {
    rn_heap_tune();
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    if (runs < 1 || runs > MAXRUNS) {
        fprintf(stderr, "usage: bench_ibl [N<=%d]\n", MAXRUNS);
        return 2;
    }
    rn_renderer_desc d = {.log = quiet_log};
    rn_renderer *r;
    if (rn_renderer_create(&d, &r) != RN_OK) return 1;
    printf("device: %s\n", rn_renderer_device_name(r));
#ifndef BENCH_NO_PROBES
    for (int k = 0; k < 2; k++) {
        if (k) rn_renderer_drop_caches(r, false);
        rn_probe_info info;
        if (rn_renderer_probes(r, NC_SCENE_STREET, &info) != RN_OK) return 1;
        printf("probe build %s: %u probes x 6 faces of %u px: captures %.0f ms, prefilter + SH "
               "%.0f ms, %.0f ms in all\n",
               k ? "again (after a cache drop)" : "first", info.count, info.face, info.capture_ms,
               info.prefilter_ms, info.build_ms);
    }
#endif
    const char *presets[2] = {"street", "puddle"};
    printf("lighting passes at 1280x720, ms (median / min of %d):\n", runs);
    for (int pi = 0; pi < 2; pi++) {
        double v[2][MAXRUNS], tot[2][MAXRUNS];
        for (int run = -1; run < runs; run++) /* run -1: warm-up */
            for (int ibl = 1; ibl >= 0; ibl--) {
                nc_frame_params p;
                api_params_defaults(&p);
                p.preset = pi == 0 ? NC_PRESET_STREET : NC_PRESET_PUDDLE;
                if (!ibl) p.effects &= ~NC_FX_BIT(NC_FX_IBL);
                rn_frame f;
                if (rn_render(r, &p, &f) != RN_OK) return 1;
                if (run >= 0) v[ibl][run] = lighting_ms(&f), tot[ibl][run] = f.gpu_ms;
                rn_frame_release(&f);
            }
        for (int ibl = 1; ibl >= 0; ibl--) {
            qsort(v[ibl], (size_t)runs, sizeof(double), cmp_d);
            qsort(tot[ibl], (size_t)runs, sizeof(double), cmp_d);
            printf("  %-7s ibl %-3s  lighting %7.1f / %7.1f   frame gpu %7.1f / %7.1f\n",
                   presets[pi], ibl ? "on" : "off", v[ibl][runs / 2], v[ibl][0], tot[ibl][runs / 2],
                   tot[ibl][0]);
        }
    }
    rn_renderer_destroy(r);
    return 0;
}
