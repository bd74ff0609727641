/* bench_msaa.c — deferred MSAA costs (issue 4) at 1280x720 on closeup and street, depth of field
 * off so only the anti-aliasing differs: lighting time for the edge-optimised 4x path (pass 1
 * with its edge heuristic, the edge list, pass 2), the all-samples 4x reference and 1x; the whole
 * frame at 4x and 1x; edge share. Then the default frame (every effect on, depth of field too)
 * at 4x and 1x.
 * Prints medians and minima of N warm runs (argv[1], default 5). Not a test: timings are noisy on
 * a shared machine; compare the ratios within one run. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "renderer/rn.h"
#include "renderer/rn_heap.h"

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Per-pass medians of a run, by pass name (the frame graph's names). */
#define MAX_PASSES 32
typedef struct pass_table {
    int n;
    char name[MAX_PASSES][32];
    double ms[MAX_PASSES];
} pass_table;

static double pass_ms(const rn_frame *f, const char *prefix) {
    double t = 0;
    for (int i = 0; i < f->pass_count; i++)
        if (!strncmp(f->passes[i].name, prefix, strlen(prefix))) t += f->passes[i].gpu_ms;
    return t;
}

static void run(rn_renderer *r, const char *query, bool reference, int n, double *light_med,
                double *light_min, double *frame_med, double *frame_min, pass_table *passes) {
    nc_frame_params p;
    api_params_defaults(&p);
    api_errors e;
    memset(&e, 0, sizeof e);
    if (!api_params_parse_query(query, strlen(query), &p, &e)) {
        fprintf(stderr, "bad query %s\n", query);
        exit(1);
    }
    rn_renderer_set_msaa_reference(r, reference);
    double *lt = calloc(n, sizeof *lt), *ft = calloc(n, sizeof *ft);
    double *pt = calloc((size_t)n * MAX_PASSES, sizeof *pt);
    if (!lt || !ft || !pt) exit(1);
    int np = 0;
    for (int i = -1; i < n; i++) { /* one warm-up: lavapipe compiles shader variants lazily */
        rn_frame f;
        double t0 = now_ms();
        if (rn_render(r, &p, &f) != RN_OK) exit(1);
        double t = now_ms() - t0;
        if (i >= 0) {
            lt[i] = pass_ms(&f, "lighting") +
                    pass_ms(&f, "edge list"); /* pass 1 (with the heuristic), list, pass 2 */
            ft[i] = t;
            if (passes && i == 0) {
                np = f.pass_count < MAX_PASSES ? f.pass_count : MAX_PASSES;
                for (int k = 0; k < np; k++)
                    snprintf(passes->name[k], sizeof passes->name[k], "%s", f.passes[k].name);
            }
            for (int k = 0; passes && k < np && k < f.pass_count; k++)
                pt[k * n + i] = f.passes[k].gpu_ms;
        }
        rn_frame_release(&f);
    }
    rn_renderer_set_msaa_reference(r, false);
    qsort(lt, n, sizeof *lt, cmp);
    qsort(ft, n, sizeof *ft, cmp);
    *light_med = lt[n / 2], *light_min = lt[0], *frame_med = ft[n / 2], *frame_min = ft[0];
    if (passes) {
        passes->n = np;
        for (int k = 0; k < np; k++) {
            qsort(pt + k * n, n, sizeof *pt, cmp);
            passes->ms[k] = pt[k * n + n / 2];
        }
    }
    free(lt);
    free(ft);
    free(pt);
}

static double edge_share(rn_renderer *r, const char *preset) {
    char q[128];
    snprintf(q, sizeof q, "preset=%s&view=edges", preset);
    nc_frame_params p;
    api_params_defaults(&p);
    api_errors e;
    memset(&e, 0, sizeof e);
    api_params_parse_query(q, strlen(q), &p, &e);
    rn_frame f;
    if (rn_render(r, &p, &f) != RN_OK) return -1;
    long n = 0;
    for (long k = 0; k < (long)f.width * f.height; k++)
        n += f.rgba8[k * 4] == 255 && f.rgba8[k * 4 + 1] == 255 && f.rgba8[k * 4 + 2] == 255;
    double s = (double)n / ((double)f.width * f.height);
    rn_frame_release(&f);
    return s;
}

int main(int argc, char **argv) {
    rn_heap_tune();
    int n = argc > 1 ? atoi(argv[1]) : 5;
    if (n < 1) n = 1;
    rn_renderer *r;
    rn_renderer_desc d = {0};
    if (rn_renderer_create(&d, &r) != RN_OK) return 1;
    printf("device: %s; 1280x720, dof off, %d warm runs (median / min, ms)\n\n",
           rn_renderer_device_name(r), n);
    const char *presets[] = {"closeup", "street"};
    for (int i = 0; i < 2; i++) {
        char q4[128], q1[128];
        snprintf(q4, sizeof q4, "preset=%s&effects=-dof", presets[i]);
        snprintf(q1, sizeof q1, "preset=%s&effects=-dof,-msaa", presets[i]);
        double lo, lon, fo, fon, lr, lrn, fr, frn, l1, l1n, f1, f1n;
        pass_table t4, t1;
        run(r, q4, false, n, &lo, &lon, &fo, &fon, &t4);
        run(r, q4, true, n, &lr, &lrn, &fr, &frn, NULL);
        run(r, q1, false, n, &l1, &l1n, &f1, &f1n, &t1);
        printf("%s: edge pixels %.2f%%\n", presets[i], 100 * edge_share(r, presets[i]));
        printf("  %-28s %9s %9s\n", "", "lighting", "frame");
        printf("  %-28s %4.0f/%4.0f %4.0f/%4.0f\n", "4x edge-optimised", lo, lon, fo, fon);
        printf("  %-28s %4.0f/%4.0f %4.0f/%4.0f\n", "4x all samples (reference)", lr, lrn, fr, frn);
        printf("  %-28s %4.0f/%4.0f %4.0f/%4.0f\n", "1x", l1, l1n, f1, f1n);
        printf("  ratios (medians): edge-optimised / all-samples lighting %.2f (target <= 0.40); "
               "4x / 1x frame %.2f (target <= 1.50)\n",
               lo / lr, fo / f1);
        /* where the 4x frame's extra time goes: each pass at 4x (edge-optimised) and at 1x */
        printf("  per pass (GPU medians)           4x      1x   4x-1x\n");
        double extra = 0;
        for (int k = 0; k < t4.n; k++) {
            double one = 0;
            for (int j = 0; j < t1.n; j++)
                if (!strcmp(t1.name[j], t4.name[k])) one = t1.ms[j];
            extra += t4.ms[k] - one;
            printf("    %-26s %7.1f %7.1f %+7.1f\n", t4.name[k], t4.ms[k], one, t4.ms[k] - one);
        }
        printf("    %-26s %23.1f (the 1.50 target allows %.1f)\n", "MSAA's extra GPU time", extra,
               0.5 * f1);
        char d4[128], d1[128];
        snprintf(d4, sizeof d4, "preset=%s", presets[i]);
        snprintf(d1, sizeof d1, "preset=%s&effects=-msaa", presets[i]);
        double x, xn, g4, g4n, g1, g1n;
        run(r, d4, false, n, &x, &xn, &g4, &g4n, NULL);
        run(r, d1, false, n, &x, &xn, &g1, &g1n, NULL);
        printf("  default frame (all effects, dof on): 4x %.0f/%.0f, 1x %.0f/%.0f, ratio %.2f\n\n",
               g4, g4n, g1, g1n, g4 / g1);
    }
    rn_renderer_destroy(r);
    return 0;
}
