/* srv_stream.c — the MJPEG stream of a session (multipart/x-mixed-replace). One scheduler thread
 * decides when a stream needs a part: its session changed, or `animate` is on and 1/fps passed,
 * and the stream has no rendered part waiting (so a reader that stops reading costs at most one
 * more render, and a stalled socket never blocks the render thread). Parts are JPEG-encoded on
 * the encode workers; each stream keeps only its latest part. The content reader runs on MHD
 * threads and parks the connection when it has nothing to send. Each part is followed at once by
 * the next boundary, so browsers (Chrome) show it without waiting for the next frame.
 * A reader that takes nothing for --stream-write-timeout is dropped, so non-readers cannot hold
 * the --max-streams slots: while parked, by the scheduler watching the socket's send queue not
 * shrink (MHD does not time out a suspended connection); while MHD itself waits to write, by the
 * connection's own MHD timeout, set to the same value.
 * Lock order: st->mu, then the sessions lock. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <linux/sockios.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include "srv.h"

#define BOUNDARY "nocturneframe"
#define UNSENT_MAX                                                                                 \
    1024 /* bytes still in the kernel send queue: the reader has not taken its last part */
/* Each part's headers (complete, so without a length) go out right after the previous part's
 * data ("advance headers"): Chrome shows a part only once the next part's header block has
 * arrived. Readers therefore find a part's end by the next delimiter, as RFC 2046 intends. */
#define PART_HEAD "--" BOUNDARY "\r\nContent-Type: image/jpeg\r\n\r\n"
static const char preamble[] = PART_HEAD;

typedef struct srv_stream srv_stream;
struct srv_stream {
    srv_streams *st;
    srv_session *sess;
    struct MHD_Connection *conn;
    char rid[24];
    char *overrides; /* the stream's query (e.g. width/height), applied on each render */
    int refs;        /* connection + in-flight render */
    bool closed, parked, inflight, failed, preamble_sent;
    bool gone;    /* the peer closed its end while the connection was parked */
    bool stalled; /* the reader took nothing for the write timeout: the connection is dropped */
    double stall_since_ms; /* since when the send queue has not shrunk (0 = it is draining) */
    int stall_unsent;      /* its size then */
    int fd;
    bool have_rendered;
    uint64_t rendered_version;
    double last_render_ms;
    char *latest; /* complete part (JPEG + next delimiter and headers) not yet started */
    size_t latest_len;
    char *cur; /* part being written */
    size_t cur_len, cur_off;
    uint64_t seq;
    srv_stream *next;
};

struct srv_streams {
    srv_ctx *ctx;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    srv_stream *head;
    int count;
    bool stop;
    pthread_t thread;
    bool thread_started;
};

static void stream_free(srv_stream *s) {
    srv_session_unref(s->st->ctx->sessions, s->sess);
    free(s->latest);
    free(s->cur);
    free(s->overrides);
    free(s);
}

/* Caller holds st->mu. */
static bool stream_ending(srv_stream *s) {
    return s->st->stop || s->failed || s->gone ||
           srv_session_deleted(s->st->ctx->sessions, s->sess);
}

static ssize_t stream_read(void *cls, uint64_t pos, char *buf, size_t max) {
    (void)pos;
    srv_stream *s = cls;
    srv_streams *st = s->st;
    size_t n = 0;
    bool finished_part = false;
    pthread_mutex_lock(&st->mu);
    if (s->stalled) { /* an error end: MHD closes at once rather than write the last chunk */
        pthread_mutex_unlock(&st->mu);
        return MHD_CONTENT_READER_END_WITH_ERROR;
    }
    if (!s->preamble_sent && max >= sizeof preamble) {
        memcpy(buf, preamble, sizeof preamble - 1);
        n = sizeof preamble - 1;
        s->preamble_sent = true;
    }
    while (n < max) {
        if (!s->cur && s->latest) {
            s->cur = s->latest;
            s->cur_len = s->latest_len;
            s->cur_off = 0;
            s->latest = NULL;
            finished_part = true; /* latest slot is free: the scheduler may render the next */
        }
        if (!s->cur) break;
        size_t k = s->cur_len - s->cur_off;
        if (k > max - n) k = max - n;
        memcpy(buf + n, s->cur + s->cur_off, k);
        n += k;
        s->cur_off += k;
        if (s->cur_off == s->cur_len) {
            free(s->cur);
            s->cur = NULL;
            srv_metrics_stream_part(st->ctx->metrics);
        }
    }
    if (n > 0) {
        pthread_mutex_unlock(&st->mu);
        if (finished_part) pthread_cond_signal(&st->cv);
        return (ssize_t)n;
    }
    if (stream_ending(s)) {
        pthread_mutex_unlock(&st->mu);
        return MHD_CONTENT_READER_END_OF_STREAM;
    }
    s->parked = true;
    MHD_suspend_connection(s->conn);
    pthread_mutex_unlock(&st->mu);
    pthread_cond_signal(&st->cv);
    return 0;
}

static void stream_closed(void *cls) {
    srv_stream *s = cls;
    srv_streams *st = s->st;
    pthread_mutex_lock(&st->mu);
    s->closed = true;
    for (srv_stream **pp = &st->head; *pp; pp = &(*pp)->next) {
        if (*pp == s) {
            *pp = s->next;
            st->count--;
            break;
        }
    }
    bool last = --s->refs == 0;
    pthread_mutex_unlock(&st->mu);
    srv_log(st->ctx, RN_LOG_INFO, s->rid, "stream of session %s closed after %llu parts",
            s->sess->id, (unsigned long long)s->seq);
    if (last) stream_free(s);
}

/* Encode worker: a stream part was rendered. */
static void stream_done(srv_job *job) {
    srv_stream *s = job->user;
    srv_streams *st = s->st;
    srv_ctx *ctx = st->ctx;
    char *part = NULL;
    size_t part_len = 0;
    int status = 200;
    double t0 = srv_now_ms();
    if (job->status == RN_OK) {
        uint8_t *jpg = NULL;
        size_t len = 0;
        rn_status es =
            srv_encode(ctx, &job->params, &job->frame, &jpg, &len); /* params.format is JPEG */
        double enc_ms = srv_now_ms() - t0;
        if (es == RN_OK) {
            static const char trailer[] = "\r\n" PART_HEAD;
            part_len = len + sizeof trailer - 1;
            part = malloc(part_len);
            if (part) {
                memcpy(part, jpg, len);
                memcpy(part + len, trailer, sizeof trailer - 1);
            }
            char timing[1024];
            srv_server_timing(job, enc_ms, timing, sizeof timing);
            srv_session_set_timing(ctx->sessions, s->sess, timing);
        } else {
            status = 500;
            srv_log(ctx, RN_LOG_ERROR, s->rid, "stream part: JPEG encode failed: %s",
                    rn_status_str(es));
        }
        free(jpg);
        srv_metrics_frame(ctx->metrics, job, enc_ms, NC_FORMAT_JPEG, status);
    } else {
        /* a part cancelled at shutdown, or on a lost device, is unavailability, not our bug */
        bool unavailable = job->status == RN_ERR_DEVICE_LOST || job->status == RN_ERR_CANCELLED;
        status = unavailable ? 503 : 500;
        srv_log(ctx, unavailable ? RN_LOG_WARN : RN_LOG_ERROR, s->rid,
                "stream part: render failed: %s", rn_status_str(job->status));
        srv_metrics_frame(ctx->metrics, job, 0, NC_FORMAT_JPEG, status);
    }
    pthread_mutex_lock(&st->mu);
    s->inflight = false;
    if (!part) s->failed = true;
    if (!s->closed && part) {
        free(s->latest);
        s->latest = part;
        s->latest_len = part_len;
        s->seq++;
        part = NULL;
    }
    if (s->parked && !s->closed) {
        s->parked = false;
        MHD_resume_connection(s->conn);
    }
    bool last = --s->refs == 0;
    pthread_mutex_unlock(&st->mu);
    pthread_cond_signal(&st->cv);
    free(part);
    if (last) stream_free(s);
    srv_job_free(job);
}

/* Caller holds st->mu; s is parked and its reader has not taken `unsent` bytes. Returns true
 * when the reader has taken nothing for the write timeout: the stream is then marked stalled, to
 * be ended with an error on resume, and its socket set to reset on close (so the kernel does not
 * keep the unsent bytes of an orphaned socket either). */
static bool stall_check(srv_stream *s, int unsent, double now, double *wake) {
    double timeout_ms = s->st->ctx->cfg.stream_write_timeout_s * 1000.0;
    if (unsent <= UNSENT_MAX) {
        s->stall_since_ms = 0;
        return false;
    }
    if (s->stall_since_ms == 0 || unsent < s->stall_unsent) { /* new, or the reader took some */
        s->stall_since_ms = now;
        s->stall_unsent = unsent;
    }
    if (timeout_ms <= 0 || now - s->stall_since_ms < timeout_ms) {
        if (s->stall_since_ms + timeout_ms < *wake) *wake = s->stall_since_ms + timeout_ms;
        return false;
    }
    s->stalled = true;
    struct linger lg = {.l_onoff = 1, .l_linger = 0};
    setsockopt(s->fd, SOL_SOCKET, SO_LINGER, &lg, sizeof lg);
    srv_log(s->st->ctx, RN_LOG_WARN, s->rid,
            "stream of session %s dropped: its reader took nothing for %.1f s (%d bytes unsent)",
            s->sess->id, (now - s->stall_since_ms) / 1000.0, unsent);
    return true;
}

static void *scheduler_main(void *arg) {
    srv_streams *st = arg;
    srv_ctx *ctx = st->ctx;
    double next_sweep = 0;
    pthread_mutex_lock(&st->mu);
    while (!st->stop) {
        double now = srv_now_ms();
        double wake = now + 250;
        if (now >= next_sweep) { /* expired sessions go even when nobody asks for any */
            srv_sessions_sweep(ctx->sessions);
            next_sweep = now + 1000;
        }
        for (srv_stream *s = st->head; s; s = s->next) {
            if (s->closed) continue;
            /* Bytes the reader has not taken yet: a reader that stops reading gets no renders. */
            int unsent = 0;
            if (s->fd < 0 || ioctl(s->fd, SIOCOUTQ, &unsent) != 0) unsent = 0;
            /* MHD does not watch a parked socket, so notice a reader that went away here. */
            if (s->parked && s->fd >= 0) {
                char c;
                ssize_t r = recv(s->fd, &c, 1, MSG_PEEK | MSG_DONTWAIT);
                if (r == 0 || (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR))
                    s->gone = true;
                else if (!s->stalled) stall_check(s, unsent, now, &wake);
            }
            if (s->stalled || stream_ending(s)) {
                if (s->parked) {
                    s->parked = false;
                    MHD_resume_connection(s->conn);
                }
                continue;
            }
            if (s->inflight || s->latest) continue;
            if (unsent > UNSENT_MAX) {
                if (now + 50 < wake) wake = now + 50;
                continue;
            }
            nc_frame_params p;
            uint64_t version;
            srv_session_snapshot(ctx->sessions, s->sess, &p, &version, true);
            bool need = !s->have_rendered || version != s->rendered_version;
            if (!need && p.animate) {
                double due = s->last_render_ms + 1000.0 / (p.fps > 0 ? p.fps : API_FPS_DEFAULT);
                if (now >= due) need = true;
                else if (due < wake) wake = due;
            }
            if (!need) continue;
            if (s->overrides) {
                api_errors e;
                api_errors_clear(&e);
                nc_frame_params q = p;
                if (api_params_parse_query(s->overrides, strlen(s->overrides), &q, &e)) p = q;
            }
            p.format = NC_FORMAT_JPEG;
            srv_job *job = srv_job_new();
            if (!job) break;
            job->params = p;
            job->done = stream_done;
            job->user = s;
            snprintf(job->rid, sizeof job->rid, "%s", s->rid);
            if (srv_queue_submit(ctx->queue, job) == SRV_QUEUE_OK) {
                s->inflight = true;
                s->refs++;
                s->have_rendered = true;
                s->rendered_version = version;
                s->last_render_ms = now;
            } else {
                free(job);
                if (now + 20 < wake) wake = now + 20; /* queue full: try again soon */
            }
        }
        struct timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        double wait_ms = wake - srv_now_ms();
        if (wait_ms < 1) wait_ms = 1;
        long long ns = ts.tv_nsec + (long long)(wait_ms * 1e6);
        ts.tv_sec += (time_t)(ns / 1000000000LL);
        ts.tv_nsec = (long)(ns % 1000000000LL);
        pthread_cond_timedwait(&st->cv, &st->mu, &ts);
    }
    pthread_mutex_unlock(&st->mu);
    return NULL;
}

srv_streams *srv_streams_create(srv_ctx *ctx) {
    srv_streams *st = calloc(1, sizeof *st);
    if (!st) return NULL;
    st->ctx = ctx;
    pthread_mutex_init(&st->mu, NULL);
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_cond_init(&st->cv, &ca);
    pthread_condattr_destroy(&ca);
    if (pthread_create(&st->thread, NULL, scheduler_main, st)) {
        pthread_mutex_destroy(&st->mu);
        pthread_cond_destroy(&st->cv);
        free(st);
        return NULL;
    }
    st->thread_started = true;
    return st;
}

void srv_streams_shutdown(srv_streams *st) {
    if (!st) return;
    pthread_mutex_lock(&st->mu);
    st->stop = true;
    for (srv_stream *s = st->head; s; s = s->next) {
        if (s->parked && !s->closed) {
            s->parked = false;
            MHD_resume_connection(s->conn);
        }
    }
    pthread_cond_broadcast(&st->cv);
    pthread_mutex_unlock(&st->mu);
    if (st->thread_started) pthread_join(st->thread, NULL);
    st->thread_started = false;
}

void srv_streams_destroy(srv_streams *st) {
    if (!st) return;
    srv_streams_shutdown(st);
    /* MHD is stopped by now, so every stream's connection is closed and freed. */
    pthread_mutex_destroy(&st->mu);
    pthread_cond_destroy(&st->cv);
    free(st);
}

void srv_streams_kick(srv_streams *st) {
    pthread_mutex_lock(&st->mu);
    pthread_cond_broadcast(&st->cv);
    pthread_mutex_unlock(&st->mu);
}

int srv_streams_count(srv_streams *st) {
    pthread_mutex_lock(&st->mu);
    int n = st->count;
    pthread_mutex_unlock(&st->mu);
    return n;
}

MHD_RESULT_ srv_stream_start(srv_req *rq, srv_session *sess) {
    srv_ctx *ctx = rq->ctx;
    srv_streams *st = ctx->streams;
    nc_frame_params p;
    uint64_t version;
    srv_session_snapshot(ctx->sessions, sess, &p, &version, false);
    api_errors e;
    api_errors_clear(&e);
    if (rq->query_len && !api_params_parse_query(rq->query, rq->query_len, &p, &e))
        return srv_answer_problem(rq, &e, NULL, 0);
    if (atomic_load(&ctx->stopping) || !srv_queue_ready(ctx->queue))
        return srv_answer_error(rq, 503, "Renderer unavailable", NULL, "the device is not ready");
    if (srv_streams_count(st) >= ctx->cfg.max_streams)
        return srv_answer_error(rq, 503, "Too many streams", "stream",
                                "the stream limit is reached");
    srv_stream *s = calloc(1, sizeof *s);
    if (!s) return srv_answer_error(rq, 500, "Internal error", NULL, "out of memory");
    s->st = st;
    s->conn = rq->conn;
    s->refs = 1;
    s->fd = -1;
    snprintf(s->rid, sizeof s->rid, "%s", rq->rid);
    if (rq->query_len) s->overrides = strdup(rq->query);
    /* the stream holds its own session reference */
    s->sess = srv_sessions_get(ctx->sessions, sess->id);
    if (!s->sess) {
        free(s->overrides);
        free(s);
        return srv_answer_error(rq, 404, "Unknown session", "id", "no such session");
    }
    struct MHD_Response *resp = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 64 * 1024,
                                                                  stream_read, s, stream_closed);
    if (!resp) {
        stream_free(s);
        return srv_answer_error(rq, 500, "Internal error", NULL, "out of memory");
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            "multipart/x-mixed-replace;boundary=" BOUNDARY);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    MHD_add_response_header(resp, "X-Accel-Buffering", "no");
    pthread_mutex_lock(&st->mu);
    s->next = st->head;
    st->head = s;
    st->count++;
    pthread_mutex_unlock(&st->mu);
    /* A small send buffer, so a reader that stops reading stops the renders for it quickly. */
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(rq->conn, MHD_CONNECTION_INFO_CONNECTION_FD);
    s->fd = -1;
    if (ci) {
        s->fd = ci->connect_fd;
        int sz = 256 * 1024;
        setsockopt(ci->connect_fd, SOL_SOCKET, SO_SNDBUF, &sz, sizeof sz);
    }
    /* While MHD itself waits to write (not parked), its idle timeout is the write timeout. */
    MHD_set_connection_option(rq->conn, MHD_CONNECTION_OPTION_TIMEOUT,
                              (unsigned)ctx->cfg.stream_write_timeout_s);
    srv_log(ctx, RN_LOG_INFO, rq->rid, "stream of session %s started", sess->id);
    MHD_RESULT_ r = srv_answer(rq, 200, resp);
    srv_streams_kick(st);
    return r;
}
