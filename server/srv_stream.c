/* srv_stream.c — the MJPEG streams of sessions (multipart/x-mixed-replace). Streams of one session
 * whose queries are equal but for width, height and quality, and whose frames have one shape
 * (width / height within ASPECT_TOL, so none is distorted), form a group that shares every
 * rendered frame: one render at the largest member's size, then one resample and one encode per
 * distinct (width, height, quality) among the members, each part handed to the members that
 * asked for it. A member whose shape changes (a PATCH of the session's size) moves to the group
 * of its new shape; a new group starts at the scale the session's latest group reached. One
 * scheduler thread decides when a group needs a part:
 *   - while its parameters change (or `animate` is on, at fps), an interactive part at the scale
 *     the group's srv_scale controller picks from the measured render times so that it keeps
 *     `fps`, upscaled to the requested size for the JPEG (srv_upscale_rgba8, Catmull-Rom);
 *   - once they have been still for STILL_MS (counted from when the stream first showed them),
 *     the full-scale frame refined: part k shows the mean of k jittered sub-frames of accumulate
 *     = `refine`, one progressive step of the renderer's own accumulation per part
 *     (rn_render_progressive), the last equal to GET .../frame?accumulate=refine;
 *   - then nothing new until something changes, but a repeat of the last part right after the
 *     refinement ends (Chrome shows a part once the next part's header block has arrived) and
 *     every KEEPALIVE_MS, so proxies keep the connection.
 * A group renders only while one of its streams has taken its latest part (so a reader that stops
 * reading costs at most one more render, and a stalled socket never blocks the render thread);
 * a refinement step whose session changed while it rendered is dropped, not sent.
 * Each part carries X-Nocturne-Scale, X-Nocturne-Samples, X-Nocturne-Version (the session version
 * it shows) and Server-Timing, so its header block goes out with its data; the next delimiter
 * follows the data at once, so readers that find a part's end by the next delimiter (RFC 2046)
 * have it without waiting for the next part.
 * A reader that takes nothing for --stream-write-timeout is dropped, so non-readers cannot hold
 * the --max-streams slots: while parked, by the scheduler watching the socket's send queue not
 * shrink (MHD does not time out a suspended connection); while MHD itself waits to write, by the
 * connection's own MHD timeout, set to the same value.
 * Test knob: NOCTURNE_STREAM_SLOWDOWN=F multiplies the render times the controller sees by F, so
 * a test on a fast device still sees the scale drop (tests only, like NOCTURNE_SHUTDOWN_GRACE_MS).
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
#include "srv_scale.h"

#define BOUNDARY "nocturneframe"
#define UNSENT_MAX                                                                                 \
    1024 /* bytes still in the kernel send queue: the reader has not taken its last part */
#define DELIM "--" BOUNDARY "\r\n"
#define STILL_MS 250.0      /* parameters still this long (since shown): refine */
#define KEEPALIVE_MS 5000.0 /* a repeat of the last part this often when nothing changes */
#define ASPECT_TOL 0.01     /* members further off the group's width / height get their own */
static const char preamble[] = DELIM;

typedef enum { JOB_INTERACTIVE = 0, JOB_REFINE } job_kind;

/* One encoded part (header block, JPEG, next delimiter), shared by the streams of a group;
 * refs under st->mu. */
typedef struct srv_part {
    int refs;
    int w, h, q; /* the size and JPEG quality it was encoded at */
    size_t len;
    char data[];
} srv_part;

typedef struct srv_group srv_group;
typedef struct srv_stream srv_stream;

struct srv_stream {
    srv_streams *st;
    srv_group *g;
    struct MHD_Connection *conn;
    char rid[24];
    int refs; /* connection (the group's render holds the group, not the stream) */
    bool closed, parked, failed, preamble_sent;
    bool gone;    /* the peer closed its end while the connection was parked */
    bool stalled; /* the reader took nothing for the write timeout: the connection is dropped */
    double stall_since_ms; /* since when the send queue has not shrunk (0 = it is draining) */
    int stall_unsent;      /* its size then */
    int fd;
    srv_part *cur; /* part being written */
    size_t cur_off;
    uint64_t sent_seq; /* the group part this stream started last */
    uint64_t parts;
    char *query;    /* its own query (all of it), applied over the session on each render */
    int vw, vh, vq; /* the size and quality of its parts, as of the group's last look */
    srv_stream *next;
};

/* What a part's header says of the frame it shows. */
typedef struct part_meta {
    double scale; /* of the group's render, against base_w */
    int base_w;   /* the width the render's scale is of (the largest member's) */
    int samples;
    uint64_t version;
} part_meta;

struct srv_group {
    srv_streams *st;
    srv_session *sess;  /* the group's session reference */
    char *key;          /* the members' query less width, height and quality (sorted) */
    double aspect;      /* the members' width / height (within ASPECT_TOL) */
    int base_w, base_h; /* the largest member's size (by pixels) at the last render */
    bool force;         /* a member has no part of its size: render (or redo) for it */
    int refs;           /* streams + in-flight render */
    bool inflight, failed;
    srv_scale scale;
    double min_scale;  /* what scale was told */
    srv_part **latest; /* one per distinct size and quality of the members; seq numbers them */
    int nlatest;
    uint64_t seq;
    bool have_rendered;
    uint64_t rendered_version; /* the version of the last render submitted */
    double last_render_ms;
    uint64_t seen_version;  /* the session version last seen by the scheduler */
    double still_since_ms;  /* when it was first seen */
    uint64_t shown_version; /* what the latest part shows */
    double shown_since_ms;  /* when the first part of shown_version was delivered */
    double shown_scale;
    int shown_samples;
    uint32_t refine_done; /* sub-frames of shown_version's refinement in the latest part */
    bool shown_refine;    /* the latest part is a refinement step (the mean of shown_samples) */
    /* the latest parts' frame (8-bit image only), so a member that joins with a size or quality
     * of its own gets its part of it without a render; kept.rgba8 NULL = none */
    rn_frame kept;
    nc_frame_params kept_params;
    part_meta kept_meta;
    char kept_timing[1024];
    bool encode_only; /* the scheduler makes the missing parts from kept, off its lock */
    bool repeated;    /* the latest part was sent again since it came */
    bool tuning;      /* its session changed since the first part: refine between changes */
    double last_part_ms;
    srv_group *next;
};

struct srv_streams {
    srv_ctx *ctx;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    srv_stream *head;
    srv_group *groups;
    int count;
    bool stop;
    double slowdown; /* NOCTURNE_STREAM_SLOWDOWN */
    pthread_t thread;
    bool thread_started;
};

/* What a group's render was for, handed through srv_job.user. */
typedef struct stream_job {
    srv_group *g;
    job_kind kind;
    int width, height; /* the requested size (the render may be smaller) */
    uint64_t version;
    double scale;
    int samples;
    uint32_t sub_last;
    int fps;   /* the stream's target rate then */
    bool redo; /* the shown frame again, for a member without a part of its size */
} stream_job;

/* Caller holds st->mu. */
static void part_unref(srv_part *p) {
    if (p && --p->refs == 0) free(p);
}

/* Caller holds st->mu; frees the group when its last reference goes. */
static void group_unref(srv_group *g) {
    if (--g->refs > 0) return;
    srv_streams *st = g->st;
    for (srv_group **pp = &st->groups; *pp; pp = &(*pp)->next)
        if (*pp == g) {
            *pp = g->next;
            break;
        }
    srv_session_unref(st->ctx->sessions, g->sess);
    for (int i = 0; i < g->nlatest; i++) part_unref(g->latest[i]);
    free(g->latest);
    free(g->kept.rgba8);
    free(g->key);
    free(g);
}

/* Caller holds st->mu. */
static void stream_free(srv_stream *s) {
    part_unref(s->cur);
    group_unref(s->g);
    free(s->query);
    free(s);
}

/* Caller holds st->mu: g's latest part for s's size and quality, or NULL (s needs a render). */
static srv_part *group_part_for(const srv_group *g, const srv_stream *s) {
    for (int i = 0; i < g->nlatest; i++) {
        srv_part *p = g->latest[i];
        if (p->w == s->vw && p->h == s->vh && p->q == s->vq) return p;
    }
    return NULL;
}

/* Caller holds st->mu. */
static bool stream_ending(srv_stream *s) {
    return s->st->stop || s->failed || s->g->failed || s->gone ||
           srv_session_deleted(s->st->ctx->sessions, s->g->sess);
}

static ssize_t stream_read(void *cls, uint64_t pos, char *buf, size_t max) {
    (void)pos;
    srv_stream *s = cls;
    srv_streams *st = s->st;
    size_t n = 0;
    bool took_part = false;
    pthread_mutex_lock(&st->mu);
    srv_group *g = s->g; /* under the lock: the scheduler may move s to another group */
    if (s->stalled) {    /* an error end: MHD closes at once rather than write the last chunk */
        pthread_mutex_unlock(&st->mu);
        return MHD_CONTENT_READER_END_WITH_ERROR;
    }
    if (!s->preamble_sent && max >= sizeof preamble) {
        memcpy(buf, preamble, sizeof preamble - 1);
        n = sizeof preamble - 1;
        s->preamble_sent = true;
    }
    while (n < max) {
        srv_part *lp = s->cur || s->sent_seq >= g->seq ? NULL : group_part_for(g, s);
        if (lp) {
            s->cur = lp;
            s->cur->refs++;
            s->cur_off = 0;
            s->sent_seq = g->seq;
            took_part = true; /* the group may render the next */
        }
        if (!s->cur) break;
        size_t k = s->cur->len - s->cur_off;
        if (k > max - n) k = max - n;
        memcpy(buf + n, s->cur->data + s->cur_off, k);
        n += k;
        s->cur_off += k;
        if (s->cur_off == s->cur->len) {
            part_unref(s->cur);
            s->cur = NULL;
            s->parts++;
            srv_metrics_stream_part(st->ctx->metrics);
        }
    }
    if (n > 0) {
        pthread_mutex_unlock(&st->mu);
        if (took_part) pthread_cond_signal(&st->cv);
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
    char sid[33];
    pthread_mutex_lock(&st->mu);
    snprintf(sid, sizeof sid, "%s", s->g->sess->id);
    s->closed = true;
    for (srv_stream **pp = &st->head; *pp; pp = &(*pp)->next) {
        if (*pp == s) {
            *pp = s->next;
            st->count--;
            break;
        }
    }
    unsigned long long parts = (unsigned long long)s->parts;
    char rid[24];
    snprintf(rid, sizeof rid, "%s", s->rid);
    if (--s->refs == 0) stream_free(s);
    pthread_mutex_unlock(&st->mu);
    srv_log(st->ctx, RN_LOG_INFO, rid, "stream of session %s closed after %llu parts", sid, parts);
}

/* Caller holds st->mu: resume the parked streams of g (a part came, or the group failed). */
static void group_wake(srv_group *g) {
    for (srv_stream *s = g->st->head; s; s = s->next)
        if (s->g == g && s->parked && !s->closed) {
            s->parked = false;
            MHD_resume_connection(s->conn);
        }
}

typedef struct variant {
    int w, h, q;
} variant;

/* Caller holds st->mu: the distinct sizes and qualities of g's members, malloc'd (*n of them). */
static variant *group_variants(const srv_group *g, int *n) {
    int cap = 0;
    for (const srv_stream *s = g->st->head; s; s = s->next) cap++;
    variant *v = malloc(sizeof *v * (size_t)(cap ? cap : 1));
    *n = 0;
    if (!v) return NULL;
    for (const srv_stream *s = g->st->head; s; s = s->next) {
        if (s->g != g || s->closed) continue;
        int i = 0;
        while (i < *n && !(v[i].w == s->vw && v[i].h == s->vh && v[i].q == s->vq)) i++;
        if (i == *n) v[(*n)++] = (variant){s->vw, s->vh, s->vq};
    }
    return v;
}

/* The part of size and quality v from a group's rendered frame src (resampled when the render's
 * size is another), with its header block; NULL when that fails (logged). Server-Timing: of job,
 * or as given in timing when job is NULL (a part made later from the kept frame). */
static srv_part *make_part(srv_ctx *ctx, const char *rid, const rn_frame *src,
                           const nc_frame_params *params, const srv_job *job, part_meta m,
                           variant v, char *timing, size_t timing_cap, double *enc_ms) {
    double t0 = srv_now_ms();
    rn_frame f = *src;
    nc_frame_params ep = *params; /* params.format is JPEG */
    ep.quality = v.q;
    uint8_t *rs = NULL;
    rn_status es = RN_OK;
    if (f.rgba8 && (f.width != v.w || f.height != v.h)) {
        rs = malloc((size_t)v.w * (size_t)v.h * 4);
        if (rs) {
            srv_resample_rgba8(f.rgba8, f.width, f.height, rs, v.w, v.h);
            f.rgba8 = rs;
            f.width = ep.width = v.w;
            f.height = ep.height = v.h;
        } else es = RN_ERR_NO_MEMORY;
    }
    uint8_t *jpg = NULL;
    size_t len = 0;
    if (es == RN_OK) es = srv_encode(ctx, &ep, &f, &jpg, &len);
    free(rs);
    *enc_ms = srv_now_ms() - t0;
    srv_part *part = NULL;
    /* the scale this member's part was rendered at: a member smaller than the group's largest
     * one has more of its pixels than the group's scale says */
    double scale = m.scale;
    if (v.w != m.base_w && m.base_w > 0) {
        scale = m.scale * m.base_w / v.w;
        if (scale > 1) scale = 1;
    }
    if (es == RN_OK) {
        char head[1400];
        if (job) srv_server_timing(job, *enc_ms, timing, timing_cap);
        int hl = snprintf(head, sizeof head,
                          "Content-Type: image/jpeg\r\nX-Nocturne-Scale: %g\r\n"
                          "X-Nocturne-Samples: %d\r\nX-Nocturne-Version: %llu\r\n"
                          "Server-Timing: %s\r\n\r\n",
                          scale, m.samples, (unsigned long long)m.version, timing);
        static const char trailer[] = "\r\n" DELIM;
        size_t plen = (size_t)hl + len + sizeof trailer - 1;
        part = hl > 0 && (size_t)hl < sizeof head ? malloc(sizeof *part + plen) : NULL;
        if (part) {
            part->refs = 1;
            part->w = v.w;
            part->h = v.h;
            part->q = v.q;
            part->len = plen;
            memcpy(part->data, head, (size_t)hl);
            memcpy(part->data + hl, jpg, len);
            memcpy(part->data + hl + len, trailer, sizeof trailer - 1);
        }
    } else {
        srv_log(ctx, RN_LOG_ERROR, rid, "stream part: JPEG encode failed: %s", rn_status_str(es));
    }
    free(jpg);
    return part;
}

/* Encode worker: a group's frame was rendered: one part per distinct size and quality among
 * the group's members now (a stream that joined while it rendered gets its part too). */
static void stream_done(srv_job *job) {
    stream_job *sj = job->user;
    srv_group *g = sj->g;
    srv_streams *st = g->st;
    srv_ctx *ctx = st->ctx;
    srv_part **parts = NULL;
    int nparts = 0;
    bool ok = false;
    uint8_t *kept = NULL;
    char timing[1024] = "";
    if (job->status == RN_OK) {
        pthread_mutex_lock(&st->mu);
        int nv = 0;
        variant *v = group_variants(g, &nv);
        pthread_mutex_unlock(&st->mu);
        parts = v ? calloc((size_t)(nv ? nv : 1), sizeof *parts) : NULL;
        ok = parts != NULL;
        double enc_total = 0;
        part_meta meta = {sj->scale, sj->width, sj->samples, sj->version};
        for (int i = 0; ok && i < nv; i++) {
            double enc_ms = 0;
            parts[i] = make_part(ctx, job->rid, &job->frame, &job->params, job, meta, v[i], timing,
                                 sizeof timing, &enc_ms);
            enc_total += enc_ms;
            if (parts[i]) nparts++;
            else ok = false;
        }
        free(v);
        if (ok && nparts) srv_session_set_timing(ctx->sessions, g->sess, timing);
        /* kept, so a member that joins later gets its part of this frame without a render */
        if (ok && job->frame.rgba8) {
            size_t sz = (size_t)job->frame.width * (size_t)job->frame.height * 4;
            kept = malloc(sz);
            if (kept) memcpy(kept, job->frame.rgba8, sz);
        }
        srv_metrics_frame(ctx->metrics, job, enc_total, NC_FORMAT_JPEG, ok ? 200 : 500);
    } else {
        /* a part cancelled at shutdown, or on a lost device, is unavailability, not our bug */
        bool unavailable = job->status == RN_ERR_DEVICE_LOST || job->status == RN_ERR_CANCELLED;
        srv_log(ctx, unavailable ? RN_LOG_WARN : RN_LOG_ERROR, job->rid,
                "stream part: render failed: %s", rn_status_str(job->status));
        srv_metrics_frame(ctx->metrics, job, 0, NC_FORMAT_JPEG, unavailable ? 503 : 500);
    }
    double render_ms = job->t_render_end - job->t_render_start;
    pthread_mutex_lock(&st->mu);
    g->inflight = false;
    bool publish = ok;
    if (!ok) g->failed = true;
    else {
        nc_frame_params now_p;
        uint64_t now_v;
        srv_session_snapshot(ctx->sessions, g->sess, &now_p, &now_v, false);
        (void)now_p;
        /* a full-scale refinement made stale by a change is dropped; a step at the interactive
         * scale still goes out (the stream keeps its rate, the change comes next) */
        if (sj->kind == JOB_REFINE && sj->scale == 1.0 && now_v != sj->version) publish = false;
    }
    if (publish) {
        double now = srv_now_ms();
        if (sj->version != g->shown_version || !g->nlatest) g->shown_since_ms = now;
        for (int i = 0; i < g->nlatest; i++) part_unref(g->latest[i]);
        free(g->latest);
        g->latest = parts;
        g->nlatest = nparts;
        parts = NULL;
        nparts = 0;
        g->seq++;
        g->shown_version = sj->version;
        g->shown_scale = sj->scale;
        g->shown_samples = sj->samples;
        g->refine_done = sj->kind == JOB_REFINE ? sj->sub_last : 0;
        g->shown_refine = sj->kind == JOB_REFINE;
        g->last_part_ms = now;
        g->repeated = false;
        free(g->kept.rgba8);
        g->kept = (rn_frame){0};
        if (kept) {
            g->kept = job->frame;
            g->kept.rgba8 = kept;
            g->kept.hdr = g->kept.depth = g->kept.normal = g->kept.albedo = g->kept.coc = NULL;
            g->kept_params = job->params;
            g->kept_meta = (part_meta){sj->scale, sj->width, sj->samples, sj->version};
            snprintf(g->kept_timing, sizeof g->kept_timing, "%s", timing);
            kept = NULL;
        }
        /* the interactive cost (a redo of the shown frame for a new member is not one) */
        if (!sj->redo && (sj->kind == JOB_INTERACTIVE || sj->scale < 1.0)) {
            srv_scale_update(&g->scale, render_ms * st->slowdown, 1000.0 / sj->fps);
            g->sess->stream_level = g->scale.level; /* where the session's next group starts */
        }
    }
    for (int i = 0; i < nparts; i++) part_unref(parts[i]);
    free(parts);
    free(kept);
    group_wake(g);
    group_unref(g);
    pthread_mutex_unlock(&st->mu);
    pthread_cond_signal(&st->cv);
    free(sj);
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
            s->g->sess->id, (now - s->stall_since_ms) / 1000.0, unsent);
    return true;
}

static void set_wake(double *wake, double t) {
    if (t < *wake) *wake = t;
}

/* Caller holds st->mu: q (the session's parameters) with s's own query over them. */
static void member_params(const srv_stream *s, nc_frame_params *q) {
    if (s->query && *s->query) {
        api_errors e;
        api_errors_clear(&e);
        nc_frame_params t = *q;
        if (api_params_parse_query(s->query, strlen(s->query), &t, &e)) *q = t;
    }
    q->format = NC_FORMAT_JPEG;
}

static bool aspect_fits(double a, double group_aspect) {
    return fabs(a / group_aspect - 1.0) <= ASPECT_TOL;
}

static srv_group *group_get(srv_streams *st, srv_session *sess, const char *key, double aspect);

/* Caller holds st->mu: s's size no longer has g's shape (a PATCH of the session's size): s goes
 * to the group of its new shape, so no member is ever distorted. */
static void stream_move(srv_stream *s, double aspect) {
    srv_group *g = s->g, *ng = group_get(s->st, g->sess, g->key, aspect);
    if (!ng) return; /* no memory: it stays (and its parts are off by the aspect) */
    s->g = ng;
    s->sent_seq = 0;
    group_unref(g);
    if (s->parked) { /* ng may have a part for it already */
        s->parked = false;
        MHD_resume_connection(s->conn);
    }
}

static void group_plan_members(srv_group *g, double now, double *wake, const char *rid) {
    srv_streams *st = g->st;
    srv_ctx *ctx = st->ctx;
    nc_frame_params p0, p;
    uint64_t version;
    srv_session_snapshot(ctx->sessions, g->sess, &p0, &version, true);
    /* the members' parameters differ only in size and quality (the group's key): render at the
     * largest member's size, each part resampled from it */
    double best_px = -1;
    bool moved = false;
    for (srv_stream *s = st->head; s; s = s->next) {
        if (s->g != g || s->closed) continue;
        nc_frame_params q = p0;
        member_params(s, &q);
        s->vw = q.width;
        s->vh = q.height;
        s->vq = q.quality;
        if (!aspect_fits((double)q.width / q.height, g->aspect)) {
            stream_move(s, (double)q.width / q.height);
            moved = true;
            continue;
        }
        if ((double)q.width * q.height > best_px) {
            best_px = (double)q.width * q.height;
            p = q;
        }
    }
    if (moved) set_wake(wake, now); /* the new groups plan on the next pass */
    if (best_px < 0) return;        /* every member moved away */
    if (version != g->seen_version) {
        g->seen_version = version;
        g->still_since_ms = now;
    }
    if (p.min_scale != g->min_scale) {
        g->min_scale = p.min_scale;
        srv_scale_set_min(&g->scale, p.min_scale);
    }
    bool resized = g->have_rendered && (p.width != g->base_w || p.height != g->base_h);
    bool grown = resized && (p.width > g->base_w || p.height > g->base_h);
    if (resized) {
        /* members joined or left: the controller relearns the cost at this size, and a
         * refinement cannot continue a chain of the old size (it starts over at this one) */
        srv_scale_resized(&g->scale);
        g->refine_done = 0;
        g->base_w = p.width;
        g->base_h = p.height;
    }
    /* a larger member renders at once (its parts would be upscaled otherwise); after a larger
     * one left, the parts downscaled from its size serve until the next change or step */
    bool changed = !g->have_rendered || version != g->rendered_version || grown;
    bool redo = false;
    if (g->force && !changed) {
        /* a member has no part of its size: its part of the shown frame, made from the kept one
         * (no render); without that, the frame shown rendered again (a refinement's mean of k
         * sub-frames is the same image), or the next interactive one */
        if (g->kept.rgba8 && g->kept_meta.version == version) {
            g->encode_only = true;
            g->force = false;
            set_wake(wake, now);
            return;
        }
        if (!p.animate && g->shown_version == version && g->shown_refine && g->shown_samples > 0)
            redo = true;
        else changed = true;
    }
    g->force = false;
    if (version != g->rendered_version && g->have_rendered) g->tuning = true;
    job_kind kind = JOB_INTERACTIVE;
    double sj_scale = 1.0;
    uint32_t first = 0, last = 0;
    if (redo) {
        kind = JOB_REFINE;
        sj_scale = g->shown_scale;
        last = (uint32_t)g->shown_samples;
        p.accumulate = p.refine;
    } else if (p.animate) {
        double due = g->last_render_ms + 1000.0 / (p.fps > 0 ? p.fps : API_FPS_DEFAULT);
        if (!changed && now < due) {
            set_wake(wake, due);
            return;
        }
    } else if (!changed) {
        uint32_t n = (uint32_t)p.refine;
        bool refined =
            g->shown_version == version && g->shown_scale == 1.0 && (uint32_t)g->shown_samples >= n;
        if (refined || g->shown_version != version) { /* done, or the last render was dropped */
            if (g->shown_version != version) return;  /* the next change renders */
            /* the first repeat at once: Chrome shows a part when the next one's header block
             * arrives, and nothing else is coming */
            double due = g->repeated ? g->last_part_ms + KEEPALIVE_MS : now;
            if (now < due) {
                set_wake(wake, due);
                return;
            }
            g->repeated = true;
            g->seq++; /* the same part again */
            g->last_part_ms = now;
            group_wake(g);
            return;
        }
        double still_at =
            (g->still_since_ms > g->shown_since_ms ? g->still_since_ms : g->shown_since_ms) +
            STILL_MS;
        double scale = 1.0;
        if (now < still_at) {
            /* between the changes of a session being tuned, refine at the interactive scale at
             * fps, so the stream keeps its rate; a stream that only opened waits for still */
            scale = srv_scale_get(&g->scale);
            double due = g->last_render_ms + 1000.0 / (p.fps > 0 ? p.fps : API_FPS_DEFAULT);
            if (!g->tuning || (g->shown_scale == scale && (uint32_t)g->shown_samples >= n)) {
                set_wake(wake, still_at);
                return;
            }
            if (now < due) {
                set_wake(wake, due < still_at ? due : still_at);
                return;
            }
        }
        kind = JOB_REFINE;
        bool same_chain = g->shown_scale == scale && g->refine_done > 0;
        first = same_chain ? g->refine_done : 0;
        /* at full scale the mean grows by half of itself a step (1, 2, 3, 4, 6, 9, 13, 16):
         * the noise falls as 1/sqrt(k), and each step saves the post passes, readback and
         * encode of a part; between changes one sub-frame a part, so the part keeps the
         * interactive cost the controller measures */
        last = first + (scale == 1.0 && first / 2 > 1 ? first / 2 : 1);
        /* after a frame of s samples at this scale, fewer would show nothing better */
        if (!same_chain && g->shown_scale == scale && g->shown_samples >= 1)
            last = (uint32_t)g->shown_samples + 1;
        if (last > n) last = n;
        sj_scale = scale;
        p.accumulate = (int32_t)n;
    }
    stream_job *sj = calloc(1, sizeof *sj);
    srv_job *job = sj ? srv_job_new() : NULL;
    if (!job) {
        free(sj);
        set_wake(wake, now + 20);
        return;
    }
    sj->g = g;
    sj->kind = kind;
    sj->width = p.width;
    sj->height = p.height;
    sj->version = version;
    sj->fps = p.fps > 0 ? p.fps : API_FPS_DEFAULT;
    sj->redo = redo;
    if (kind == JOB_INTERACTIVE) {
        sj->scale = srv_scale_get(&g->scale);
        sj->samples = p.accumulate;
        int rw, rh;
        srv_scale_size(sj->scale, p.width, p.height, API_WIDTH_MIN, API_HEIGHT_MIN, &rw, &rh);
        p.width = rw;
        p.height = rh;
    } else {
        sj->scale = sj_scale;
        sj->samples = (int)last;
        int rw, rh;
        srv_scale_size(sj_scale, p.width, p.height, API_WIDTH_MIN, API_HEIGHT_MIN, &rw, &rh);
        p.width = rw;
        p.height = rh;
        sj->sub_last = last;
        job->sub_first = first;
        job->sub_last = last;
    }
    job->params = p;
    job->done = stream_done;
    job->user = sj;
    snprintf(job->rid, sizeof job->rid, "%s", rid);
    if (srv_queue_submit(ctx->queue, job) == SRV_QUEUE_OK) {
        g->inflight = true;
        g->refs++;
        g->have_rendered = true;
        g->rendered_version = version;
        g->base_w = sj->width;
        g->base_h = sj->height;
        g->last_render_ms = now;
    } else {
        free(sj);
        free(job);
        set_wake(wake, now + 20); /* queue full: try again soon */
    }
}

/* Caller holds st->mu (released while it encodes): the parts of g's kept frame that members lack
 * (they joined with a size or quality of their own after it was made). The group counts as in
 * flight meanwhile, so no render replaces the kept frame under it. */
static void group_encode_missing(srv_group *g) {
    srv_streams *st = g->st;
    g->encode_only = false;
    int nv = 0, nm = 0;
    variant *v = group_variants(g, &nv);
    for (int i = 0; v && i < nv; i++) {
        bool have = false;
        for (int k = 0; k < g->nlatest; k++)
            have |=
                g->latest[k]->w == v[i].w && g->latest[k]->h == v[i].h && g->latest[k]->q == v[i].q;
        if (!have) v[nm++] = v[i];
    }
    srv_part **np = nm ? realloc(g->latest, sizeof *np * (size_t)(g->nlatest + nm)) : NULL;
    if (!np) {
        free(v);
        return;
    }
    g->latest = np;
    g->inflight = true;
    g->refs++;
    char timing[1024];
    snprintf(timing, sizeof timing, "%s", g->kept_timing);
    pthread_mutex_unlock(&st->mu);
    srv_part **made = calloc((size_t)nm, sizeof *made);
    for (int i = 0; made && i < nm; i++) {
        double enc_ms;
        made[i] = make_part(st->ctx, "", &g->kept, &g->kept_params, NULL, g->kept_meta, v[i],
                            timing, sizeof timing, &enc_ms);
    }
    pthread_mutex_lock(&st->mu);
    /* the members that have taken the latest parts have them already; only those without one
     * (their sent_seq behind seq) take these */
    bool failed = !made;
    for (int i = 0; made && i < nm; i++) {
        if (made[i]) g->latest[g->nlatest++] = made[i];
        else failed = true;
    }
    if (failed) {
        /* out of memory or an encode error: without the kept frame the member's next pass
         * renders its part (whose failures the stream answers), rather than encoding again and
         * again on this thread */
        free(g->kept.rgba8);
        g->kept.rgba8 = NULL;
    }
    free(made);
    free(v);
    g->inflight = false;
    group_wake(g);
    group_unref(g);
}

/* Caller holds st->mu; g has a stream that took its latest part and no render in flight: render
 * its next part, repeat the last one, or nothing yet (then *wake says when to look again). */
static void group_plan(srv_group *g, double now, double *wake, const char *rid) {
    g->refs++; /* its members may all move to other groups */
    group_plan_members(g, now, wake, rid);
    group_unref(g);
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
            srv_group *g = s->g;
            if (g->inflight || s->cur) continue;
            if (s->sent_seq < g->seq) {
                if (group_part_for(g, s)) continue; /* part not taken yet */
                g->force = true; /* nothing of its size or quality (it joined late): it needs one */
            }
            if (unsent > UNSENT_MAX) {
                set_wake(&wake, now + 50);
                continue;
            }
            group_plan(g, now, &wake, s->rid); /* at most once: it is in flight after */
        }
        /* one group's missing parts a pass (the lock is released meanwhile, so the lists may
         * change under it); the next pass follows at once for any other */
        for (srv_group *g = st->groups; g; g = g->next)
            if (g->encode_only && !g->inflight) {
                group_encode_missing(g);
                set_wake(&wake, srv_now_ms());
                break;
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
    st->slowdown = 1.0;
    const char *sd = getenv("NOCTURNE_STREAM_SLOWDOWN"); /* tests only */
    if (sd && *sd) {
        double v = strtod(sd, NULL);
        if (v >= 0.01 && v <= 1000) st->slowdown = v;
    }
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
    /* MHD is stopped by now, so every stream's connection is closed and freed; the queue is
     * drained, so no render holds a group either. */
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

static int cmp_str(const void *a, const void *b) {
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* The group key of a stream's query: its parameters less width, height and quality, sorted, so
 * that streams differing only in size or quality share one group. malloc'd; NULL: no memory. */
static char *group_key(const char *query, size_t len) {
    char *buf = malloc(len + 1), *out = malloc(len + 1);
    const char **tok = malloc(sizeof *tok * (len / 2 + 1));
    size_t nt = 0;
    if (!buf || !out || !tok) {
        free(buf);
        free(out);
        free(tok);
        return NULL;
    }
    memcpy(buf, query, len);
    buf[len] = 0;
    for (char *save = NULL, *t = strtok_r(buf, "&", &save); t; t = strtok_r(NULL, "&", &save)) {
        size_t n = strcspn(t, "=");
        static const char *const skip[] = {"width", "height", "quality"};
        bool keep = true;
        for (size_t i = 0; i < sizeof skip / sizeof *skip; i++)
            if (n == strlen(skip[i]) && !strncmp(t, skip[i], n)) keep = false;
        if (keep) tok[nt++] = t;
    }
    qsort(tok, nt, sizeof *tok, cmp_str);
    size_t o = 0;
    for (size_t i = 0; i < nt; i++) {
        size_t n = strlen(tok[i]);
        if (i) out[o++] = '&';
        memcpy(out + o, tok[i], n);
        o += n;
    }
    out[o] = 0;
    free(buf);
    free(tok);
    return out;
}

/* Caller holds st->mu: the group of sess with this key and shape (width / height within
 * ASPECT_TOL), made when there is none (+1 ref). A new one starts at the scale the session's
 * latest group had reached, not at 1: the session's frame costs what it cost there. */
static srv_group *group_get(srv_streams *st, srv_session *sess, const char *key, double aspect) {
    for (srv_group *g = st->groups; g; g = g->next)
        if (g->sess == sess && !g->failed && !strcmp(g->key, key) &&
            aspect_fits(aspect, g->aspect)) {
            g->refs++;
            return g;
        }
    srv_group *g = calloc(1, sizeof *g);
    if (!g) return NULL;
    if (!(g->key = strdup(key))) {
        free(g);
        return NULL;
    }
    g->sess = srv_sessions_get(st->ctx->sessions, sess->id); /* the group's own reference */
    if (!g->sess) {
        free(g->key);
        free(g);
        return NULL;
    }
    g->st = st;
    g->refs = 1;
    g->aspect = aspect;
    srv_scale_init(&g->scale, API_MIN_SCALE_DEFAULT);
    srv_scale_start_at(&g->scale, sess->stream_level);
    g->min_scale = API_MIN_SCALE_DEFAULT;
    g->next = st->groups;
    st->groups = g;
    return g;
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
    p.format = NC_FORMAT_JPEG;
    s->vw = p.width;
    s->vh = p.height;
    s->vq = p.quality;
    char *key = group_key(rq->query_len ? rq->query : "", rq->query_len);
    s->query = malloc(rq->query_len + 1);
    if (key && s->query) {
        if (rq->query_len) memcpy(s->query, rq->query, rq->query_len);
        s->query[rq->query_len] = 0;
        pthread_mutex_lock(&st->mu);
        s->g = group_get(st, sess, key, (double)p.width / p.height);
        pthread_mutex_unlock(&st->mu);
    }
    free(key);
    if (!s->g) {
        free(s->query);
        free(s);
        if (srv_session_deleted(ctx->sessions, sess))
            return srv_answer_error(rq, 404, "Unknown session", "id", "no such session");
        return srv_answer_error(rq, 500, "Internal error", NULL, "out of memory");
    }
    struct MHD_Response *resp = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 64 * 1024,
                                                                  stream_read, s, stream_closed);
    if (!resp) {
        pthread_mutex_lock(&st->mu);
        stream_free(s);
        pthread_mutex_unlock(&st->mu);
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
