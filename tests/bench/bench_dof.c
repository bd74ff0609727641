/* bench_dof.c — DoF cost at 1280x720 on `closeup` and `street` at f/1.4 and f/8: the talk's
 * half-resolution 1-or-4 scatter beside the naive reference (NOCTURNE_DOF_NAIVE=1: one
 * full-resolution quad per pixel). Prints the sum of the dof passes' GPU time (best of N, every
 * configuration measured in the same run, so compare ratios), the scatter alone, and the
 * ratio, then each heuristic case's passes. Usage: bench_dof [reps=3] [width height] [--no-naive]
 * [--only PRESET:FSTOP] (--only measures one case, heuristic only). Built, never run by CTest. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/nc_params.h"
#include "renderer/rn.h"
#include "renderer/rn_heap.h"

static void quiet(void *u, rn_log_level l, const char *m) {
    (void)u;
    if (l >= RN_LOG_WARN) fprintf(stderr, "%s\n", m);
}

typedef struct timing {
    double dof, scatter, prepare, classify, resolve;
} timing;

static timing measure(rn_renderer *r, const char *q, int reps) {
    timing best = {1e30, 1e30, 0, 0, 0};
    nc_frame_params p;
    api_params_defaults(&p);
    api_errors e;
    memset(&e, 0, sizeof e);
    if (!api_params_parse_query(q, strlen(q), &p, &e)) {
        fprintf(stderr, "bad query %s: %s\n", q, e.title);
        exit(2);
    }
    for (int i = 0; i < reps; i++) {
        rn_frame f;
        rn_status st = rn_render(r, &p, &f);
        if (st != RN_OK) {
            fprintf(stderr, "render %s: %s\n", q, rn_status_str(st));
            exit(1);
        }
        timing t = {0, 0, 0, 0, 0};
        for (int k = 0; k < f.pass_count; k++) {
            if (!strncmp(f.passes[k].name, "dof", 3)) t.dof += f.passes[k].gpu_ms;
            if (!strcmp(f.passes[k].name, "dof scatter")) t.scatter = f.passes[k].gpu_ms;
            if (!strcmp(f.passes[k].name, "dof prepare")) t.prepare = f.passes[k].gpu_ms;
            if (!strcmp(f.passes[k].name, "dof classify")) t.classify = f.passes[k].gpu_ms;
            if (!strcmp(f.passes[k].name, "dof resolve")) t.resolve = f.passes[k].gpu_ms;
        }
        if (t.dof < best.dof) best = t;
        rn_frame_release(&f);
    }
    return best;
}

int main(int argc, char **argv) {
    rn_heap_tune();
    int reps = 3, w = 1280, h = 720;
    bool naive = true;
    int pos = 0;
    const char *only = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--no-naive")) naive = false;
        else if (!strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i], naive = false;
        else if (pos == 0) reps = atoi(argv[i]), pos++;
        else if (pos == 1) w = atoi(argv[i]), pos++;
        else if (pos == 2) h = atoi(argv[i]), pos++;
    }
    static const char *const presets[2] = {"closeup", "street"};
    static const char *const fstops[2] = {"1.4", "8"};
    timing t[2][2][2];
    memset(t, 0, sizeof t);
    for (int mode = 0; mode < (naive ? 2 : 1); mode++) {
        if (mode) setenv("NOCTURNE_DOF_NAIVE", "1", 1);
        else unsetenv("NOCTURNE_DOF_NAIVE");
        rn_renderer_desc d = {.log = quiet};
        rn_renderer *r;
        rn_status st = rn_renderer_create(&d, &r);
        if (st != RN_OK) {
            fprintf(stderr, "rn_renderer_create: %s\n", rn_status_str(st));
            return st == RN_ERR_NO_DEVICE ? 77 : 1;
        }
        if (!mode) printf("device: %s\n", rn_renderer_device_name(r));
        for (int a = 0; a < 2; a++)
            for (int b = 0; b < 2; b++) {
                char q[256];
                snprintf(q, sizeof q, "%s:%s", presets[a], fstops[b]);
                if (only && strcmp(only, q)) continue;
                snprintf(q, sizeof q, "width=%d&height=%d&preset=%s&fstop=%s&ev100=auto", w, h,
                         presets[a], fstops[b]);
                /* naive f/1.4 costs seconds a frame: one repetition is plenty */
                t[mode][a][b] = measure(r, q, mode ? 1 : reps);
            }
        rn_renderer_destroy(r);
    }
    printf("%dx%d, dof passes (prepare+scatter+resolve), GPU ms, best of %d\n", w, h, reps);
    printf("%-8s %-6s %10s %10s %12s %12s %8s\n", "preset", "fstop", "dof", "scatter", "naive dof",
           "naive scat", "ratio");
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
            if (naive)
                printf("%-8s f/%-4s %10.1f %10.1f %12.1f %12.1f %8.3f\n", presets[a], fstops[b],
                       t[0][a][b].dof, t[0][a][b].scatter, t[1][a][b].dof, t[1][a][b].scatter,
                       t[0][a][b].dof / t[1][a][b].dof);
            else
                printf("%-8s f/%-4s %10.1f %10.1f\n", presets[a], fstops[b], t[0][a][b].dof,
                       t[0][a][b].scatter);
        }
    printf("heuristic passes, GPU ms (of the best repetition)\n");
    printf("%-8s %-6s %10s %10s %10s %10s\n", "preset", "fstop", "prepare", "classify", "scatter",
           "resolve");
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            printf("%-8s f/%-4s %10.1f %10.1f %10.1f %10.1f\n", presets[a], fstops[b],
                   t[0][a][b].prepare, t[0][a][b].classify, t[0][a][b].scatter, t[0][a][b].resolve);
    return 0;
}
