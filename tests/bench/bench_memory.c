/* bench_memory.c — the renderer's resident memory through a big frame and back: RSS and the
 * heap's in-use bytes after create, a small frame, a big frame (4096x2048: over the transient
 * budget, so the idle trim re-creates the device), and a small frame again. Usage: bench_memory
 * [BIGW BIGH [ROUNDS]] | bench_memory resets. Not a CTest test. */
#include <malloc.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "renderer/rn.h"
#include "renderer/rn_heap.h"

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static double rss_mb(void) {
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = 0;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "VmRSS:", 6)) kb = atol(line + 6);
    if (f) fclose(f);
    return kb / 1024.0;
}

static void row(const char *what) {
    struct mallinfo2 mi = mallinfo2();
    printf("  %-34s RSS %7.1f MB   heap in use %7.1f MB   heap free %7.1f MB  mmapped %7.1f MB\n",
           what, rss_mb(), mi.uordblks / 1048576.0, mi.fordblks / 1048576.0, mi.hblkhd / 1048576.0);
}

static void quiet_log(void *user, rn_log_level level, const char *msg) {
    (void)user;
    if (level >= RN_LOG_WARN) fprintf(stderr, "%s\n", msg);
}

static int frame(rn_renderer *r, int w, int h) {
    nc_frame_params p;
    api_params_defaults(&p);
    p.width = w;
    p.height = h;
    p.preset = NC_PRESET_CLOSEUP;
    rn_frame f;
    rn_status st = rn_render(r, &p, &f);
    if (st != RN_OK) {
        fprintf(stderr, "render %dx%d: %s\n", w, h, rn_status_str(st));
        return 1;
    }
    rn_frame_release(&f);
    return 0;
}

int main(int argc, char **argv) {
    rn_heap_tune();
    int W = argc > 2 ? atoi(argv[1]) : 4096, H = argc > 2 ? atoi(argv[2]) : 2048;
    int rounds = argc > 3 ? atoi(argv[3]) : 1;
    rn_renderer_desc desc = {.log = quiet_log};
    rn_renderer *r;
    row("start");
    if (rn_renderer_create(&desc, &r) != RN_OK) return 77;
    row("renderer created");
    if (argc > 1 && !strcmp(argv[1], "resets")) {
        /* what a device re-create costs and keeps: small frames, each followed by a reset */
        for (int i = 0; i < 8; i++) {
            if (frame(r, 320, 180)) return 1;
            double t0 = now_ms();
            if (rn_renderer_reset_device(r) != RN_OK) return 1;
            rn_heap_trim();
            char what[64];
            snprintf(what, sizeof what, "reset %d (%.0f ms)", i + 1, now_ms() - t0);
            row(what);
        }
        rn_renderer_destroy(r);
        return 0;
    }
    if (frame(r, 1280, 720)) return 1;
    row("after 1280x720");
    rn_renderer_trim(r, RN_TRIM_KEEP_DEFAULT);
    rn_heap_trim();
    row("trim");
    for (int round = 0; round < rounds; round++) {
        if (frame(r, W, H)) return 1;
        char what[64];
        snprintf(what, sizeof what, "after %dx%d", W, H);
        row(what);
        double t0 = now_ms();
        rn_renderer_trim(r, RN_TRIM_KEEP_DEFAULT);
        rn_heap_trim();
        rn_memory_stats m;
        rn_renderer_memory_stats(r, &m);
        printf("  (idle trim in %.0f ms; device re-created %u times)\n", now_ms() - t0,
               m.device_resets);
        row("trim");
        if (frame(r, 1280, 720)) return 1;
        row("after 1280x720");
        rn_renderer_trim(r, RN_TRIM_KEEP_DEFAULT);
        rn_heap_trim();
        row("trim");
    }
    rn_renderer_destroy(r);
    return 0;
}
