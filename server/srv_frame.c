/* srv_frame.c — one frame from request to bytes: content negotiation, the cost bound
 * (--max-cost), ETag / If-None-Match, parking the connection on the render queue, and (on an
 * encode worker) PNG/JPEG/EXR encoding (the renderer's rn_frame_encode) with the Server-Timing,
 * ETag and device headers. The parked requests are kept in a registry (srv_frames): a watcher
 * cancels the job of a client that has hung up, and shutdown answers them all. Also the render
 * thread's startup hook. */
#include <ctype.h>
#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>

#include "../renderer/rn_fault.h"
#include "srv.h"

static const char *const format_mime[NC_FORMAT_COUNT] = {"image/png", "image/jpeg", "image/x-exr"};
static const char *const format_ext[NC_FORMAT_COUNT] = {"png", "jpg", "exr"};

void srv_etag(srv_ctx *ctx, const nc_frame_params *p, char out[24]) {
    char canon[4096];
    int n = api_params_canonical(p, canon, sizeof canon);
    if (n < 0) n = 0, canon[0] = 0;
    uint64_t h = api_hash64(canon, (size_t)n, 0xcbf29ce484222325ull);
    const char *b = srv_queue_build_id(ctx->queue), *d = srv_queue_device_name(ctx->queue);
    h = api_hash64("\n", 1, h);
    h = api_hash64(b, strlen(b), h);
    h = api_hash64("\n", 1, h);
    h = api_hash64(d, strlen(d), h);
    snprintf(out, 24, "\"%016llx\"", (unsigned long long)h);
}

/* q-value the Accept header gives mime (most specific matching range wins); -1 = no match. */
static double accept_q(const char *accept, const char *mime) {
    const char *slash = strchr(mime, '/');
    size_t typelen = (size_t)(slash - mime);
    double best_q = -1;
    int best_spec = -1;
    const char *p = accept;
    while (*p) {
        while (*p == ' ' || *p == ',') p++;
        if (!*p) break;
        const char *end = strchr(p, ',');
        if (!end) end = p + strlen(p);
        const char *semi = memchr(p, ';', (size_t)(end - p));
        const char *rend = semi ? semi : end;
        while (rend > p && rend[-1] == ' ') rend--;
        size_t rn = (size_t)(rend - p);
        int spec = -1;
        if (rn == 3 && !strncmp(p, "*/*", 3)) spec = 0;
        else if (rn == typelen + 2 && !strncasecmp(p, mime, typelen) &&
                 !strncmp(p + typelen, "/*", 2))
            spec = 1;
        else if (rn == strlen(mime) && !strncasecmp(p, mime, rn)) spec = 2;
        if (spec >= 0) {
            double q = 1.0;
            for (const char *s = semi; s && s < end;
                 s = memchr(s + 1, ';', (size_t)(end - s - 1))) {
                const char *t = s + 1;
                while (*t == ' ') t++;
                if ((t[0] == 'q' || t[0] == 'Q') && t[1] == '=') q = strtod(t + 2, NULL);
            }
            if (spec > best_spec) best_spec = spec, best_q = q;
        }
        p = end;
    }
    return best_q;
}

bool srv_negotiate(const char *accept, bool explicit_format, nc_format *fmt) {
    if (!accept || !*accept) return true;
    if (explicit_format) return accept_q(accept, format_mime[*fmt]) > 0;
    double best = 0;
    int pick = -1;
    for (int f = 0; f < NC_FORMAT_COUNT; f++) {
        double q = accept_q(accept, format_mime[f]);
        /* on ties keep the earlier format: png, then jpeg, then exr */
        if (q > best) best = q, pick = f;
    }
    if (pick < 0) return false;
    *fmt = (nc_format)pick;
    return true;
}

static bool etag_matches(const char *inm, const char *etag) {
    size_t en = strlen(etag);
    const char *p = inm;
    while (*p) {
        while (*p == ' ' || *p == ',') p++;
        if (!*p) break;
        if (*p == '*') return true;
        if (!strncmp(p, "W/", 2)) p += 2; /* If-None-Match uses the weak comparison */
        if (!strncmp(p, etag, en) && (p[en] == 0 || p[en] == ',' || p[en] == ' ')) return true;
        while (*p && *p != ',') p++;
    }
    return false;
}

/* A header value must be visible ASCII; device names come from drivers. */
static void header_safe(const char *in, char *out, size_t cap) {
    size_t j = 0;
    for (size_t i = 0; in[i] && j + 1 < cap; i++) {
        unsigned char c = (unsigned char)in[i];
        out[j++] = (c >= 0x20 && c < 0x7f) ? (char)c : '_';
    }
    out[j] = 0;
}

void srv_server_timing(const srv_job *job, double encode_ms, char *out, size_t cap) {
    size_t n = 0;
    out[0] = 0;
    for (int i = 0; i < job->frame.pass_count && i < RN_MAX_PASSES; i++) {
        char name[40];
        size_t k = 0;
        for (const char *c = job->frame.passes[i].name; *c && k + 1 < sizeof name; c++)
            name[k++] =
                (isalnum((unsigned char)*c) || *c == '_' || *c == '-' || *c == '.') ? *c : '_';
        name[k] = 0;
        if (!k) continue;
        int w = snprintf(out + n, cap - n, "%s%s;dur=%.3f", n ? ", " : "", name,
                         job->frame.passes[i].gpu_ms);
        if (w < 0 || (size_t)w >= cap - n) return;
        n += (size_t)w;
    }
    snprintf(out + n, cap - n, "%squeue;dur=%.3f, gpu;dur=%.3f, render;dur=%.3f, encode;dur=%.3f",
             n ? ", " : "", job->t_render_start - job->t_submit, job->frame.gpu_ms,
             job->t_render_end - job->t_render_start, encode_ms);
}

rn_status srv_encode(srv_ctx *ctx, const nc_frame_params *p, const rn_frame *f, uint8_t **out,
                     size_t *len) {
    /* a rendered frame without its 8-bit image is the renderer's bug, not the request's */
    if ((p->format == NC_FORMAT_PNG || p->format == NC_FORMAT_JPEG) && !f->rgba8)
        return RN_ERR_INTERNAL;
    return srv_queue_encode(ctx->queue, p, f, out, len);
}

typedef struct frame_req frame_req;
struct frame_req {
    srv_req *rq;
    srv_ctx *ctx;
    char etag[24];
    char rid[24];
    char path[64];
    const char *cache_control;
    /* in the registry (fs->mu) from parking until frame_done */
    srv_job *job;
    int fd;         /* the client's socket, watched for a hang-up; -1 = unknown */
    bool answered;  /* shutdown answered rq already: frame_done must not touch it */
    bool cancelled; /* the client hung up and the job was cancelled */
    frame_req *prev, *next;
};

/* Lock order: fs->mu, then the queue's lock (srv_queue_cancel). */
struct srv_frames {
    srv_ctx *ctx;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    frame_req *head;
    bool stop;
    bool watching;
    pthread_t watcher;
};

#define WATCH_MS 100 /* how often parked clients are checked for a hang-up */

static void registry_add(srv_frames *fs, frame_req *fr) {
    pthread_mutex_lock(&fs->mu);
    fr->prev = NULL;
    fr->next = fs->head;
    if (fs->head) fs->head->prev = fr;
    fs->head = fr;
    pthread_mutex_unlock(&fs->mu);
}

/* Returns whether shutdown answered fr's request already. */
static bool registry_remove(srv_frames *fs, frame_req *fr) {
    pthread_mutex_lock(&fs->mu);
    if (fr->prev) fr->prev->next = fr->next;
    else if (fs->head == fr) fs->head = fr->next;
    if (fr->next) fr->next->prev = fr->prev;
    fr->prev = fr->next = NULL;
    bool answered = fr->answered;
    pthread_mutex_unlock(&fs->mu);
    return answered;
}

/* Whether the peer of a parked connection has gone. libmicrohttpd does not poll a suspended
 * connection, so it cannot tell us; we peek: EOF or an error means the client hung up, while
 * pending bytes (a pipelined request) or nothing mean it may still wait. A client that only
 * half-closes its sending side reads as gone too: HTTP clients wait with the socket open. */
static bool peer_gone(int fd) {
    if (fd < 0) return false;
    struct pollfd pfd = {.fd = fd, .events = POLLIN};
    if (poll(&pfd, 1, 0) <= 0) return false;
    if (pfd.revents & POLLNVAL) return false;
    if (pfd.revents & (POLLERR | POLLHUP)) return true;
    char c;
    ssize_t n = recv(fd, &c, 1, MSG_PEEK | MSG_DONTWAIT);
    return n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
}

static void *watch_main(void *arg) {
    srv_frames *fs = arg;
    pthread_mutex_lock(&fs->mu);
    while (!fs->stop) {
        for (frame_req *fr = fs->head; fr; fr = fr->next) {
            if (fr->answered || fr->cancelled || !peer_gone(fr->fd)) continue;
            fr->cancelled = true;
            /* one job per request: its client was its only waiter */
            bool found = srv_queue_cancel(fs->ctx->queue, fr->job);
            srv_log(fs->ctx, RN_LOG_INFO, fr->rid, "client hung up: %s",
                    found ? "frame cancelled" : "frame already rendered");
        }
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += WATCH_MS * 1000000L;
        if (ts.tv_nsec >= 1000000000L) ts.tv_sec++, ts.tv_nsec -= 1000000000L;
        pthread_cond_timedwait(&fs->cv, &fs->mu, &ts);
    }
    pthread_mutex_unlock(&fs->mu);
    return NULL;
}

srv_frames *srv_frames_create(srv_ctx *ctx) {
    srv_frames *fs = calloc(1, sizeof *fs);
    if (!fs) return NULL;
    fs->ctx = ctx;
    pthread_mutex_init(&fs->mu, NULL);
    pthread_cond_init(&fs->cv, NULL);
    if (pthread_create(&fs->watcher, NULL, watch_main, fs)) {
        pthread_mutex_destroy(&fs->mu);
        pthread_cond_destroy(&fs->cv);
        free(fs);
        return NULL;
    }
    fs->watching = true;
    return fs;
}

static struct MHD_Response *shutdown_problem(const char *instance, const char *rid) {
    api_errors e;
    api_errors_clear(&e);
    e.status = 503;
    snprintf(e.title, sizeof e.title, "Shutting down");
    snprintf(e.detail, sizeof e.detail, "the server is shutting down; the frame was not rendered");
    struct MHD_Response *r = srv_problem_response(&e, instance, rid);
    if (r) MHD_add_response_header(r, MHD_HTTP_HEADER_RETRY_AFTER, "5");
    return r;
}

void srv_frames_shutdown(srv_frames *fs) {
    if (!fs) return;
    pthread_mutex_lock(&fs->mu);
    fs->stop = true;
    pthread_cond_broadcast(&fs->cv);
    int n = 0;
    for (frame_req *fr = fs->head; fr; fr = fr->next) {
        if (fr->answered) continue;
        struct MHD_Response *resp = shutdown_problem(fr->path, fr->rid);
        if (!resp) resp = MHD_create_response_from_buffer(0, (void *)"", MHD_RESPMEM_PERSISTENT);
        fr->answered = true;
        srv_req_finish(fr->rq, 503, resp);
        fr->rq = NULL;
        n++;
    }
    pthread_mutex_unlock(&fs->mu);
    if (n) srv_log(fs->ctx, RN_LOG_WARN, NULL, "%d frame requests answered 503 at shutdown", n);
    if (fs->watching) pthread_join(fs->watcher, NULL);
    fs->watching = false;
}

void srv_frames_destroy(srv_frames *fs) {
    if (!fs) return;
    srv_frames_shutdown(fs);
    pthread_mutex_destroy(&fs->mu);
    pthread_cond_destroy(&fs->cv);
    free(fs);
}

static struct MHD_Response *render_problem(frame_req *fr, rn_status st, const nc_frame_params *p,
                                           int *status) {
    api_errors e;
    api_errors_clear(&e);
    const char *why = st == RN_ERR_UNSUPPORTED ? rn_view_unsupported(p) : NULL;
    if (why) api_errors_add(&e, 422, "view", "%s", why);
    switch (st) {
    case RN_ERR_CANCELLED: /* shutdown, or nobody waits any more */
    case RN_ERR_DEVICE_LOST:
    case RN_ERR_NO_DEVICE: e.status = 503; break;
    case RN_ERR_INVALID:
    case RN_ERR_UNSUPPORTED: e.status = 422; break;
    default: e.status = 500; break;
    }
    snprintf(e.title, sizeof e.title, "%s",
             st == RN_ERR_CANCELLED  ? "Render cancelled"
             : e.status == 503       ? "Renderer unavailable"
             : e.status == 422       ? "Frame cannot be rendered"
             : st == RN_ERR_INTERNAL ? "Internal error"
                                     : "Render failed");
    if (why) snprintf(e.detail, sizeof e.detail, "%s", why);
    else if (st == RN_ERR_CANCELLED)
        snprintf(e.detail, sizeof e.detail, "%s",
                 atomic_load(&fr->ctx->stopping) ? "the server is shutting down"
                                                 : "the render was cancelled");
    else if (st == RN_ERR_INTERNAL)
        snprintf(e.detail, sizeof e.detail,
                 "an internal renderer fault (ours, not the request's); request id %s", fr->rid);
    else snprintf(e.detail, sizeof e.detail, "the renderer answered %s", rn_status_str(st));
    *status = e.status;
    srv_log(fr->ctx,
            e.status == 500          ? RN_LOG_ERROR
            : st == RN_ERR_CANCELLED ? RN_LOG_INFO
                                     : RN_LOG_WARN,
            fr->rid, "render failed: %s", rn_status_str(st));
    struct MHD_Response *r = srv_problem_response(&e, fr->path, fr->rid);
    if (r && e.status == 503) MHD_add_response_header(r, MHD_HTTP_HEADER_RETRY_AFTER, "5");
    return r;
}

/* What of the full frame f lacks, as the X-Nocturne-Effects-Missing value: the names of effects
 * asked for but not rendered, and "textures" when the scene's were stand-ins. False when f is
 * the full frame. */
static bool frame_missing(const rn_frame *f, char *out, size_t cap) {
    size_t n = 0;
    out[0] = 0;
    for (int i = 0; i < NC_FX_COUNT; i++)
        if (f->effects_missing & NC_FX_BIT(i)) {
            int w = snprintf(out + n, cap - n, "%s%s", n ? ", " : "", nc_effect_names[i]);
            if (w > 0 && (size_t)w < cap - n) n += (size_t)w;
        }
    if (f->textures_missing) {
        int w = snprintf(out + n, cap - n, "%stextures", n ? ", " : "");
        if (w > 0 && (size_t)w < cap - n) n += (size_t)w;
    }
    return n > 0;
}

/* Encode worker: the frame is rendered (or failed); answer the parked request. */
static void frame_done(srv_job *job) {
    frame_req *fr = job->user;
    srv_ctx *ctx = fr->ctx;
    if (registry_remove(ctx->frames, fr)) { /* answered 503 at shutdown; the client has that */
        srv_metrics_frame(ctx->metrics, job, 0, job->params.format, 503);
        free(fr);
        srv_job_free(job);
        return;
    }
    int status = 200;
    struct MHD_Response *resp = NULL;
    double t0 = srv_now_ms();
    if (job->status != RN_OK) {
        resp = render_problem(fr, job->status, &job->params, &status);
        srv_metrics_frame(ctx->metrics, job, 0, job->params.format, status);
    } else {
        uint8_t *bytes = NULL;
        size_t len = 0;
        rn_status st = srv_encode(ctx, &job->params, &job->frame, &bytes, &len);
        double enc_ms = srv_now_ms() - t0;
        if (st != RN_OK) {
            resp = render_problem(fr, st, &job->params, &status);
        } else {
            resp = MHD_create_response_from_buffer(len, bytes, MHD_RESPMEM_MUST_FREE);
            if (!resp) {
                free(bytes);
            } else {
                char timing[2048], dev[160], disp[64];
                srv_server_timing(job, enc_ms, timing, sizeof timing);
                header_safe(srv_queue_device_name(ctx->queue), dev, sizeof dev);
                snprintf(disp, sizeof disp, "inline; filename=\"frame.%s\"",
                         format_ext[job->params.format]);
                MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                                        format_mime[job->params.format]);
                char missing[256];
                if (frame_missing(&job->frame, missing, sizeof missing)) {
                    /* not the full frame: never under its ETag, never stored, and said so */
                    MHD_add_response_header(resp, "X-Nocturne-Effects-Missing", missing);
                    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
                    srv_log(ctx, RN_LOG_WARN, fr->rid, "frame rendered without: %s", missing);
                } else {
                    MHD_add_response_header(resp, MHD_HTTP_HEADER_ETAG, fr->etag);
                    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, fr->cache_control);
                }
                MHD_add_response_header(resp, "Server-Timing", timing);
                MHD_add_response_header(resp, "X-Nocturne-Device", dev);
                MHD_add_response_header(resp, "Content-Disposition", disp);
                MHD_add_response_header(resp, MHD_HTTP_HEADER_VARY, "Accept");
            }
        }
        srv_metrics_frame(ctx->metrics, job, enc_ms, job->params.format, status);
    }
    if (!resp) { /* out of memory building the answer: a bare 500 */
        status = 500;
        resp = MHD_create_response_from_buffer(0, (void *)"", MHD_RESPMEM_PERSISTENT);
    }
    srv_req_finish(fr->rq, status, resp);
    free(fr);
    srv_job_free(job);
}

bool srv_frame_cost_ok(const srv_ctx *ctx, const nc_frame_params *p, api_errors *e) {
    api_errors_clear(e);
    uint64_t cost = srv_job_cost(p);
    if (!ctx->cfg.max_cost || cost <= ctx->cfg.max_cost) return true;
    /* rejected before any work: one request must not hold the only render thread for minutes */
    e->status = 422;
    snprintf(e->title, sizeof e->title, "Frame too expensive");
    snprintf(e->detail, sizeof e->detail,
             "width x height x accumulate = %dx%dx%d = %llu exceeds this server's limit of %llu "
             "(--max-cost)",
             p->width, p->height, p->accumulate, (unsigned long long)cost,
             (unsigned long long)ctx->cfg.max_cost);
    const char *why = "width x height x accumulate over the server's --max-cost";
    api_errors_add(e, 422, "width", "%s", why);
    api_errors_add(e, 422, "height", "%s", why);
    if (p->accumulate > 1) api_errors_add(e, 422, "accumulate", "%s", why);
    return false;
}

MHD_RESULT_ srv_frame_request(srv_req *rq, nc_frame_params *p, bool explicit_format,
                              const char *cache_control, srv_session *sess) {
    (void)sess;
    srv_ctx *ctx = rq->ctx;
    if (!srv_negotiate(srv_header(rq, MHD_HTTP_HEADER_ACCEPT), explicit_format, &p->format))
        return srv_answer_error(rq, 406, "Not acceptable", "Accept",
                                explicit_format
                                    ? "Accept does not admit the requested format"
                                    : "Accept admits none of image/png, image/jpeg, image/x-exr");
    api_errors ce;
    if (!srv_frame_cost_ok(ctx, p, &ce)) return srv_answer_problem(rq, &ce, NULL, 0);
    if (atomic_load(&ctx->stopping))
        return srv_answer_error(rq, 503, "Shutting down", NULL, "the server is shutting down");
    if (!srv_queue_ready(ctx->queue))
        return srv_answer_error(rq, 503, "Renderer unavailable", NULL, "the device is not ready");
    frame_req *fr = calloc(1, sizeof *fr);
    srv_job *job = srv_job_new();
    if (!fr || !job) {
        free(fr);
        free(job);
        return srv_answer_error(rq, 500, "Internal error", NULL, "out of memory");
    }
    fr->rq = rq;
    fr->ctx = ctx;
    fr->cache_control = cache_control;
    snprintf(fr->rid, sizeof fr->rid, "%s", rq->rid);
    snprintf(fr->path, sizeof fr->path, "%s", rq->path);
    srv_etag(ctx, p, fr->etag);
    const char *inm = srv_header(rq, MHD_HTTP_HEADER_IF_NONE_MATCH);
    if (inm && etag_matches(inm, fr->etag)) {
        struct MHD_Response *resp =
            MHD_create_response_from_buffer(0, (void *)"", MHD_RESPMEM_PERSISTENT);
        char dev[160];
        header_safe(srv_queue_device_name(ctx->queue), dev, sizeof dev);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_ETAG, fr->etag);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, cache_control);
        MHD_add_response_header(resp, "X-Nocturne-Device", dev);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_VARY, "Accept");
        free(fr);
        free(job);
        return srv_answer(rq, 304, resp);
    }
    job->params = *p;
    job->done = frame_done;
    job->user = fr;
    snprintf(job->rid, sizeof job->rid, "%s", rq->rid);
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(rq->conn, MHD_CONNECTION_INFO_CONNECTION_FD);
    fr->fd = ci ? ci->connect_fd : -1;
    fr->job = job;
    /* Park before submitting so a fast worker can never resume a connection not yet suspended;
     * registered before too, so shutdown answers it whichever side of the close it falls on. */
    srv_req_park(rq);
    registry_add(ctx->frames, fr);
    int rc = srv_queue_submit(ctx->queue, job);
    if (rc != SRV_QUEUE_OK && registry_remove(ctx->frames, fr)) { /* shutdown answered it */
        free(fr);
        free(job);
    } else if (rc != SRV_QUEUE_OK) {
        api_errors e;
        api_errors_clear(&e);
        e.status = rc == SRV_QUEUE_FULL ? 429 : 503;
        snprintf(e.title, sizeof e.title, "%s",
                 rc == SRV_QUEUE_FULL ? "Render queue full" : "Shutting down");
        snprintf(e.detail, sizeof e.detail, "%s",
                 rc == SRV_QUEUE_FULL ? "the render queue is full; retry later"
                                      : "the server is shutting down");
        struct MHD_Response *resp = srv_problem_response(&e, rq->path, rq->rid);
        if (resp) MHD_add_response_header(resp, MHD_HTTP_HEADER_RETRY_AFTER, "1");
        srv_log(ctx, RN_LOG_WARN, rq->rid, "%d %s", e.status, e.title);
        srv_metrics_http(ctx->metrics, "queue_full", e.status);
        free(fr);
        free(job);
        srv_req_finish(rq, e.status, resp);
    }
    return MHD_YES;
}

/* Render thread, once: cache /v1/scene and prove the device with a tiny frame (/readyz). */
bool srv_on_open(srv_queue *q, srv_backend *b, void *user) {
    (void)q;
    srv_ctx *ctx = user;
    for (int s = 0; s < NC_SCENE_COUNT; s++)
        ctx->scene_json[s] = b->scene_json ? b->scene_json(b->impl, (nc_scene_id)s) : NULL;
    nc_frame_params p;
    api_params_defaults(&p);
    p.width = API_WIDTH_MIN;
    p.height = API_HEIGHT_MIN;
    rn_frame f;
    memset(&f, 0, sizeof f);
    double t0 = srv_now_ms();
    rn_status st = b->render(b->impl, &p, &f);
    bool ok = st == RN_OK && f.rgba8 && f.width == p.width && f.height == p.height;
    if (st == RN_OK) b->frame_release(b->impl, &f);
    srv_log(ctx, ok ? RN_LOG_INFO : RN_LOG_ERROR, "render", "test render %dx%d: %s (%.1f ms)",
            p.width, p.height, ok ? "ok" : rn_status_str(st), srv_now_ms() - t0);
    ctx->test_render_ok = ok;
    /* tests only: faults to inject into the renderer from the first request on (rn_fault.h) */
    const char *fault = getenv("NOCTURNE_FAULT");
    if (fault && *fault)
        srv_log(ctx, RN_LOG_WARN, "render", "fault injection %s: %s",
                rn_fault_arm_spec(fault) ? "armed" : "spec not understood", fault);
    return ok;
}

void srv_on_rendered(srv_job *job, void *user) {
    (void)job;
    (void)user;
}
