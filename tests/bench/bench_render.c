/* bench_render.c — the renderer's cost at 1280x720 for the `closeup` and `street` presets:
 * per-pass GPU time, frame time (submit to fence, wall), readback conversion, PNG / JPEG / EXR
 * encode (exactly what the server sends: rn_frame_encode), and peak RSS. Each number is the
 * median of N runs (default 5) with the minimum beside it, since the host shares its two cores.
 * Usage: bench_render [N] [WIDTH HEIGHT [QUERY...]]: each QUERY (API query parameters, e.g.
 * "preset=puddle&effects=-billboard_reflections") is one configuration measured in place of the
 * three presets. Not a CTest test. NC_BENCH_VARY=time advances the scene time by a frame each run
 * (what a moving camera costs the passes that cache across frames: the planar reflection renders
 * every frame), NC_BENCH_VARY=focus changes only the lens (they keep their caches); unset, every
 * run renders the same frame. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "renderer/rn.h"
#include "renderer/rn_heap.h"

#define MAXRUNS 64

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static double minimum(const double *v, int n) {
    double m = v[0];
    for (int i = 1; i < n; i++) m = v[i] < m ? v[i] : m;
    return m;
}

static void row(const char *name, double *v, int n) {
    double mn = minimum(v, n);
    printf("  %-22s %9.2f %9.2f\n", name, median(v, n), mn);
}

static long peak_rss_mb(void) {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024; /* Linux: kilobytes */
}

static void quiet_log(void *user, rn_log_level level, const char *msg) {
    (void)user;
    if (level >= RN_LOG_WARN) fprintf(stderr, "%s\n", msg);
}

int main(int argc, char **argv) {
    rn_heap_tune();
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    int W = argc > 3 ? atoi(argv[2]) : 1280, H = argc > 3 ? atoi(argv[3]) : 720;
    if (runs < 1 || runs > MAXRUNS || W < 16 || H < 16) {
        fprintf(stderr, "usage: bench_render [runs 1..%d] [width height]\n", MAXRUNS);
        return 2;
    }
    double t0 = now_ms();
    rn_renderer_desc desc = {.log = quiet_log};
    rn_renderer *r;
    rn_status st = rn_renderer_create(&desc, &r);
    if (st != RN_OK) {
        fprintf(stderr, "rn_renderer_create: %s\n", rn_status_str(st));
        return st == RN_ERR_NO_DEVICE ? 77 : 1;
    }
    printf("device: %s; renderer created in %.0f ms; %dx%d, %d runs (median, min) in ms\n",
           rn_renderer_device_name(r), now_ms() - t0, W, H, runs);
    const nc_preset presets[3] = {NC_PRESET_CLOSEUP, NC_PRESET_STREET, NC_PRESET_PUDDLE};
    const char *vary = getenv("NC_BENCH_VARY");
    bool vary_time = vary && !strcmp(vary, "time"), vary_focus = vary && !strcmp(vary, "focus");
    if (vary)
        printf("varying each run: %s\n", vary_time ? "time" : vary_focus ? "focus" : "nothing");
    int rc = 0, nconf = argc > 4 ? argc - 4 : 3;
    for (int pi = 0; pi < nconf; pi++) {
        nc_frame_params p;
        api_params_defaults(&p);
        const char *label = argc > 4 ? argv[4 + pi] : nc_preset_names[presets[pi]];
        if (argc > 4) {
            api_errors e;
            memset(&e, 0, sizeof e);
            if (!api_params_parse_query(label, strlen(label), &p, &e)) {
                fprintf(stderr, "query '%s': %s\n", label, e.title);
                rn_renderer_destroy(r);
                return 2;
            }
        } else {
            p.preset = presets[pi];
        }
        p.width = W;
        p.height = H;
        static double pass_ms[RN_MAX_PASSES][MAXRUNS];
        static char pass_names[RN_MAX_PASSES][32]; /* rn_pass_time.name is 32 bytes */
        double gpu[MAXRUNS], frame[MAXRUNS], wall[MAXRUNS], cpu[MAXRUNS], rb[MAXRUNS], png[MAXRUNS],
            jpg[MAXRUNS], exr_rb[MAXRUNS], exr[MAXRUNS], exr_frame[MAXRUNS];
        size_t png_size = 0, jpg_size = 0, exr_size = 0;
        int npass = 0;
        /* one warm-up frame of each kind: pipelines, transient images and readback buffers */
        for (int k = 0; k < 2; k++) {
            rn_frame f;
            p.format = k ? NC_FORMAT_EXR : NC_FORMAT_PNG;
            if ((st = rn_render(r, &p, &f)) != RN_OK) {
                fprintf(stderr, "render: %s\n", rn_status_str(st));
                rn_renderer_destroy(r);
                return 1;
            }
            rn_frame_release(&f);
        }
        for (int i = 0; i < runs; i++) {
            rn_frame f;
            p.format = NC_FORMAT_PNG;
            if (vary_time) p.time_s = 0.04 * (i + 1);
            if (vary_focus) p.has_focus = true, p.focus_m = 3.0 + 0.25 * i;
            double w0 = now_ms();
            if ((st = rn_render(r, &p, &f)) != RN_OK) {
                fprintf(stderr, "render: %s\n", rn_status_str(st));
                rc = 1;
                break;
            }
            wall[i] = now_ms() - w0;
            gpu[i] = f.gpu_ms;
            frame[i] = f.frame_ms;
            cpu[i] = f.cpu_ms;
            rb[i] = f.readback_ms;
            if (i == 0) npass = f.pass_count;
            for (int k = 0; k < npass && k < f.pass_count; k++) {
                snprintf(pass_names[k], sizeof pass_names[k], "%s", f.passes[k].name);
                pass_ms[k][i] = f.passes[k].gpu_ms;
            }
            uint8_t *out = NULL;
            size_t size = 0;
            rn_frame_encode(r, &p, &f, &out, &size, &png[i]);
            png_size = size;
            free(out);
            p.format = NC_FORMAT_JPEG;
            rn_frame_encode(r, &p, &f, &out, &size, &jpg[i]);
            jpg_size = size;
            free(out);
            rn_frame_release(&f);
            /* the EXR capture: its own frame (HDR, depth, normals, albedo readback) */
            p.format = NC_FORMAT_EXR;
            if ((st = rn_render(r, &p, &f)) != RN_OK) {
                fprintf(stderr, "render exr: %s\n", rn_status_str(st));
                rc = 1;
                break;
            }
            exr_frame[i] = f.frame_ms;
            exr_rb[i] = f.readback_ms;
            rn_frame_encode(r, &p, &f, &out, &size, &exr[i]);
            exr_size = size;
            free(out);
            rn_frame_release(&f);
        }
        if (rc) break;
        printf("\n%s %dx%d                   median       min\n", label, W, H);
        for (int k = 0; k < npass; k++) {
            char name[64];
            snprintf(name, sizeof name, "gpu %.31s", pass_names[k]);
            row(name, pass_ms[k], runs);
        }
        row("gpu sum", gpu, runs);
        row("frame (submit..fence)", frame, runs);
        row("record + compile", cpu, runs);
        row("rn_render wall", wall, runs);
        row("readback (8-bit)", rb, runs);
        row("encode png", png, runs);
        row("encode jpeg q85", jpg, runs);
        row("exr frame", exr_frame, runs);
        row("readback (exr layers)", exr_rb, runs);
        row("encode exr zip", exr, runs);
        printf("  sizes: png %zu B, jpeg %zu B, exr %zu B\n", png_size, jpg_size, exr_size);
    }
    printf("\npeak RSS %ld MB; validation errors: n/a (validation off for timing)\n",
           peak_rss_mb());
    rn_renderer_destroy(r);
    return rc;
}
