/* srv_main.c — `nocturne serve`: options, startup (render queue first, so /readyz is truthful
 * from the first request), the signal wait, and a bounded shutdown: stop accepting, end the
 * streams, cancel the queued frames and the running render (it stops at its next sub-frame),
 * answer every waiting client (503), and only then stop MHD (never with a connection suspended)
 * and the render thread. */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "srv.h"

int nc_cmd_serve(int argc, char **argv);

static void serve_usage(FILE *f) {
    fprintf(f,
            "usage: nocturne serve [--listen ADDR] [--port N] [--token T] [--allow-origin LIST]\n"
            "                      [--device D] [--validate] [--head FILE] [--max-connections N]\n"
            "                      [--timeout S] [--threads N] [--queue N] [--encode-threads N]\n"
            "                      [--max-sessions N] [--max-streams N] [--max-cost N]\n"
            "                      [--session-ttl S] [--stream-write-timeout S]\n"
            "                      [--max-connections-per-ip N] [--head-timeout S]\n"
            "  --listen ADDR        address to bind (default 127.0.0.1)\n"
            "  --port N             port (default 8080; 0 picks a free one and logs it)\n"
            "  --token T            require `Authorization: Bearer T` (or NOCTURNE_TOKEN) on all "
            "but /livez\n"
            "                       and /readyz (which then tells only ready / not ready)\n"
            "  --allow-origin LIST  comma-separated origins allowed by CORS (off by default)\n"
            "  --max-cost N         most width x height x accumulate a frame may ask for (422 "
            "above;\n"
            "                       default 33177600 = 1920x1080x16; 0 = no limit)\n"
            "  --session-ttl S      idle sessions expire after S seconds (default 600; 0 never)\n"
            "  --stream-write-timeout S  drop a stream reader that takes nothing for S seconds "
            "(default 15)\n"
            "  --max-connections-per-ip N  connections one address may hold (default 128; 0 = "
            "no limit)\n"
            "  --head-timeout S     a request head must arrive whole within S seconds (default "
            "10)\n");
}

static void renderer_log(void *user, rn_log_level level, const char *msg) {
    srv_log(user, level, "render", "%s", msg);
}

static bool int_opt(const char *name, const char *v, int lo, int hi, int *out) {
    char *end = NULL;
    errno = 0;
    long x = v ? strtol(v, &end, 10) : 0;
    if (!v || errno || !end || *end || x < lo || x > hi) {
        fprintf(stderr, "nocturne serve: %s needs an integer in %d..%d\n", name, lo, hi);
        return false;
    }
    *out = (int)x;
    return true;
}

static bool u64_opt(const char *name, const char *v, uint64_t hi, uint64_t *out) {
    char *end = NULL;
    errno = 0;
    unsigned long long x = v && *v != '-' ? strtoull(v, &end, 10) : 0;
    if (!v || *v == '-' || errno || !end || end == v || *end || x > hi) {
        fprintf(stderr, "nocturne serve: %s needs an integer in 0..%llu\n", name,
                (unsigned long long)hi);
        return false;
    }
    *out = x;
    return true;
}

/* Shutdown's bounds: how long cancelled and finishing frames get to answer for themselves (the
 * running render stops at its next sub-frame) before the rest are answered 503 regardless
 * (NOCTURNE_SHUTDOWN_GRACE_MS, tests only, shortens it to reach that path with small frames),
 * and how long the render thread then gets to stop before the process exits without it. */
#define SHUTDOWN_ANSWER_MS 2000.0
#define SHUTDOWN_RENDER_MS 10000.0

int nc_cmd_serve(int argc, char **argv) {
    srv_ctx *ctx = calloc(1, sizeof *ctx);
    if (!ctx) return 1;
    pthread_mutex_init(&ctx->log_mu, NULL);
    srv_config *c = &ctx->cfg;
    *c = (srv_config){
        .listen = "127.0.0.1",
        .port = 8080,
        .token = getenv("NOCTURNE_TOKEN"),
        .max_connections = 256,
        .max_per_ip = 128,
        .head_timeout_s = 10,
        .timeout_s = 30,
        .http_threads = 4,
        .queue_capacity = 32,
        .encode_threads = 2,
        .max_sessions = 256,
        .max_streams = 64,
        .max_cost = SRV_MAX_COST_DEFAULT,
        .session_ttl_s = 600,
        .stream_write_timeout_s = 15,
    };
    int rc = 1;
    double t_sig = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        bool ok = true;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            serve_usage(stdout);
            free(ctx);
            return 0;
        } else if (!strcmp(a, "--validate")) {
            c->validate = true;
            continue;
        } else if (!v) {
            fprintf(stderr, "nocturne serve: %s needs a value\n", a);
            ok = false;
        } else if (!strcmp(a, "--listen")) c->listen = v;
        else if (!strcmp(a, "--port")) ok = int_opt(a, v, 0, 65535, &c->port);
        else if (!strcmp(a, "--token")) c->token = v;
        else if (!strcmp(a, "--allow-origin")) c->allow_origin = v;
        else if (!strcmp(a, "--device")) c->device = v;
        else if (!strcmp(a, "--head")) c->head_gltf = v;
        else if (!strcmp(a, "--max-connections"))
            ok = int_opt(a, v, 4, 100000, &c->max_connections);
        else if (!strcmp(a, "--max-connections-per-ip"))
            ok = int_opt(a, v, 0, 100000, &c->max_per_ip);
        else if (!strcmp(a, "--head-timeout")) ok = int_opt(a, v, 1, 3600, &c->head_timeout_s);
        else if (!strcmp(a, "--timeout")) ok = int_opt(a, v, 1, 3600, &c->timeout_s);
        else if (!strcmp(a, "--threads")) ok = int_opt(a, v, 1, 64, &c->http_threads);
        else if (!strcmp(a, "--queue")) ok = int_opt(a, v, 1, 4096, &c->queue_capacity);
        else if (!strcmp(a, "--encode-threads")) ok = int_opt(a, v, 1, 64, &c->encode_threads);
        else if (!strcmp(a, "--max-sessions")) ok = int_opt(a, v, 1, 100000, &c->max_sessions);
        else if (!strcmp(a, "--max-streams")) ok = int_opt(a, v, 1, 10000, &c->max_streams);
        else if (!strcmp(a, "--max-cost"))
            ok = u64_opt(a, v, (uint64_t)API_PIXELS_MAX * API_ACCUM_MAX, &c->max_cost);
        else if (!strcmp(a, "--session-ttl")) ok = int_opt(a, v, 0, 2592000, &c->session_ttl_s);
        else if (!strcmp(a, "--stream-write-timeout"))
            ok = int_opt(a, v, 1, 3600, &c->stream_write_timeout_s);
        else {
            fprintf(stderr, "nocturne serve: unknown option '%s'\n", a);
            ok = false;
        }
        if (!ok) {
            serve_usage(stderr);
            free(ctx);
            return 2;
        }
        i++;
    }
    if (c->token && !*c->token) c->token = NULL;

    /* Signals are taken by sigwait below; every thread created from here on inherits the mask. */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, NULL);
    signal(SIGPIPE, SIG_IGN);

    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    ctx->rid_prefix = (unsigned)(ts.tv_nsec ^ (getpid() << 8));
    atomic_init(&ctx->next_rid, 1);
    atomic_init(&ctx->stopping, false);
    atomic_init(&ctx->suspended, 0);
    ctx->metrics = srv_metrics_create();
    ctx->sessions = srv_sessions_create(ctx, c->max_sessions, c->session_ttl_s);
    ctx->frames = srv_frames_create(ctx);
    if (!ctx->metrics || !ctx->sessions || !ctx->frames) goto fail;

    srv_log(ctx, RN_LOG_INFO, NULL, "nocturne %s starting the renderer", NC_VERSION);
    srv_queue_desc qd = {
        .open = srv_backend_rn_open,
        .backend = {.device = c->device,
                    .validate = c->validate,
                    .head_gltf = c->head_gltf,
                    .log = renderer_log,
                    .log_user = ctx},
        .capacity = c->queue_capacity,
        .encode_threads = c->encode_threads,
        .on_open = srv_on_open,
        .on_rendered = srv_on_rendered,
        .user = ctx,
    };
    ctx->queue = srv_queue_create(&qd);
    if (!ctx->queue) goto fail;
    if (srv_queue_open_status(ctx->queue) != RN_OK)
        srv_log(ctx, RN_LOG_ERROR, NULL,
                "renderer failed to start: %s (serving; /readyz answers 503)",
                rn_status_str(srv_queue_open_status(ctx->queue)));
    else
        srv_log(ctx, RN_LOG_INFO, NULL, "device: %s, build %s", srv_queue_device_name(ctx->queue),
                srv_queue_build_id(ctx->queue));
    ctx->streams = srv_streams_create(ctx);
    if (!ctx->streams) goto fail;
    if (srv_http_start(ctx)) goto fail;
    srv_log(ctx, RN_LOG_INFO, NULL, "listening on http://%s%s%s:%d/%s%s",
            strchr(c->listen, ':') ? "[" : "", c->listen, strchr(c->listen, ':') ? "]" : "",
            ctx->bound_port, c->token ? " (token required)" : "",
            c->allow_origin ? " (CORS on)" : "");

    int sig = 0;
    sigwait(&set, &sig);
    srv_log(ctx, RN_LOG_INFO, NULL, "%s: shutting down", sig == SIGINT ? "SIGINT" : "SIGTERM");
    atomic_store(&ctx->stopping, true);
    t_sig = srv_now_ms();
    srv_http_quiesce(ctx);
    srv_streams_shutdown(ctx->streams);
    int cancelled = srv_queue_cancel_all(ctx->queue);
    if (cancelled) srv_log(ctx, RN_LOG_INFO, NULL, "%d frames cancelled", cancelled);
    /* cancelled frames answer 503 themselves; a sub-frame can outlast this, so then whoever
     * still waits is answered 503 here, and no connection stays suspended for MHD_stop_daemon */
    const char *grace = getenv("NOCTURNE_SHUTDOWN_GRACE_MS");
    double grace_ms = grace && *grace ? strtod(grace, NULL) : SHUTDOWN_ANSWER_MS;
    srv_queue_wait_idle(
        ctx->queue, grace_ms >= 0 && grace_ms < SHUTDOWN_ANSWER_MS ? grace_ms : SHUTDOWN_ANSWER_MS);
    srv_frames_shutdown(ctx->frames);
    for (int i = 0; i < 40 && atomic_load(&ctx->suspended) > 0; i++) {
        struct timespec d = {0, 50 * 1000000L};
        nanosleep(&d, NULL);
    }
    if (atomic_load(&ctx->suspended) > 0)
        srv_log(ctx, RN_LOG_WARN, NULL, "%d requests still waiting at shutdown",
                atomic_load(&ctx->suspended));
    { /* let MHD write the answers just resumed */
        struct timespec d = {0, 100 * 1000000L};
        nanosleep(&d, NULL);
    }
    rc = 0;
fail:
    srv_http_stop(ctx);
    if (ctx->queue && !srv_queue_wait_idle(ctx->queue, SHUTDOWN_RENDER_MS)) {
        /* every client has its answer; a render that ignores its cancel flag (a single sub-frame
         * longer than this) must not hold the exit */
        srv_log(ctx, RN_LOG_WARN, NULL,
                "render still running %.0f ms after the signal: exiting "
                "without it",
                srv_now_ms() - t_sig);
        _exit(rc);
    }
    srv_queue_destroy(ctx->queue);
    srv_streams_destroy(ctx->streams);
    for (int s = 0; s < NC_SCENE_COUNT; s++) free(ctx->scene_json[s]);
    srv_sessions_destroy(ctx->sessions);
    srv_frames_destroy(ctx->frames);
    srv_metrics_destroy(ctx->metrics);
    srv_log(ctx, RN_LOG_INFO, NULL, "stopped");
    pthread_mutex_destroy(&ctx->log_mu);
    free(ctx);
    return rc;
}
