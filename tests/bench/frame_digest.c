/* frame_digest.c — one line per frame of a fixed request set: the request and a 64-bit hash of
 * every buffer the renderer returned (8-bit view, HDR, depth, normal, albedo, CoC), plus the
 * reported EV100 and lighting counters. Diff the output of two trees to prove a refactor leaves
 * every preset, view and EXR layer bit-identical. All four presets x every view, every EXR layer
 * set, msaa off, accumulate, auto exposure, each effect off, the calibration scene; small frames
 * so the whole set takes about a minute on lavapipe. Usage: frame_digest [WIDTH HEIGHT
 * [--validate]]. Not a CTest test (it compares two builds). */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "renderer/rn.h"
#include "renderer/rn_heap.h"

static void quiet_log(void *user, rn_log_level level, const char *msg) {
    (void)user;
    if (level >= RN_LOG_WARN) fprintf(stderr, "%s\n", msg);
}

static unsigned long long h64(const void *p, size_t n) {
    return p ? (unsigned long long)api_hash64(p, n, 0) : 0ull;
}

static void one(rn_renderer *r, const char *query, int w, int h) {
    char q[512];
    snprintf(q, sizeof q, "width=%d&height=%d&%s", w, h, query);
    nc_frame_params p;
    api_params_defaults(&p);
    api_errors e;
    api_errors_clear(&e);
    if (!api_params_parse_query(q, strlen(q), &p, &e)) {
        printf("%-60s parse error\n", query);
        return;
    }
    rn_frame f;
    rn_status st = rn_render(r, &p, &f);
    if (st != RN_OK) {
        printf("%-60s %s\n", query, rn_status_str(st));
        return;
    }
    size_t n = (size_t)f.width * (size_t)f.height;
    printf("%-60s rgba8 %016llx hdr %016llx z %016llx n %016llx alb %016llx coc %016llx "
           "ev %.6f shaded %llu %llu\n",
           query, h64(f.rgba8, n * 4), h64(f.hdr, n * 16), h64(f.depth, n * 4),
           h64(f.normal, n * 12), h64(f.albedo, n * 12), h64(f.coc, n * 4), (double)f.ev100,
           (unsigned long long)f.lighting_shaded[0], (unsigned long long)f.lighting_shaded[1]);
    rn_frame_release(&f);
}

int main(int argc, char **argv) {
    rn_heap_tune();
    int w = argc > 2 ? atoi(argv[1]) : 160, h = argc > 2 ? atoi(argv[2]) : 90;
    bool validate = argc > 3 && !strcmp(argv[3], "--validate");
    rn_renderer *r;
    rn_renderer_desc d = {.log = quiet_log, .validate = validate};
    if (rn_renderer_create(&d, &r) != RN_OK) {
        fprintf(stderr, "frame_digest: no renderer\n");
        return 77;
    }
    static const char *const presets[] = {"closeup", "street", "puddle", "overview"};
    static const char *const views[] = {"final", "albedo", "normal", "depth",      "edges",
                                        "sss",   "coc",    "shadow", "reflections"};
    char q[256];
    for (int i = 0; i < 4; i++) {
        for (int v = 0; v < 9; v++) {
            snprintf(q, sizeof q, "preset=%s&view=%s", presets[i], views[v]);
            one(r, q, w, h);
        }
        snprintf(q, sizeof q, "preset=%s&format=exr&layers=rgba,z,n,albedo,coc", presets[i]);
        one(r, q, w, h);
        snprintf(q, sizeof q, "preset=%s&effects=-msaa", presets[i]);
        one(r, q, w, h);
        snprintf(q, sizeof q, "preset=%s&accumulate=3&format=exr&layers=rgba,z", presets[i]);
        one(r, q, w, h);
        snprintf(q, sizeof q, "preset=%s&ev100=auto", presets[i]);
        one(r, q, w, h);
    }
    static const char *const more[] = {
        "preset=street&effects=-shadows",
        "preset=street&effects=-dof",
        "preset=street&effects=-wet",
        "preset=street&effects=-ibl",
        "preset=street&effects=-tonemap",
        "preset=closeup&effects=-msaa&view=normal",
        "preset=closeup&effects=-msaa&format=exr&layers=rgba,n,albedo",
        "preset=street&accumulate=2&ev100=auto",
        "preset=street&view=coc&accumulate=2",
        "preset=puddle&focus=2.5&fstop=1.4",
        "preset=street&format=exr&layers=z",
        "preset=street&format=exr&layers=coc",
        "scene=calibration",
        "scene=calibration&view=edges",
        "scene=calibration&format=exr&layers=rgba,z,n,albedo",
        "preset=street&time=3.5&seed=7",
    };
    for (size_t i = 0; i < sizeof more / sizeof more[0]; i++) one(r, more[i], w, h);
    printf("validation errors %u\n", rn_renderer_validation_errors(r));
    rn_renderer_destroy(r);
    return 0;
}
