/* srv_metrics.c — counters and histograms behind /metrics (Prometheus text format 0.0.4):
 * render, encode and queue-wait histograms, per-pass GPU time, frames by status and format,
 * HTTP answers by route and status, render errors, and the live gauges (queue depth, sessions,
 * streams). One mutex; every update is a few additions. */
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "srv.h"

#define NBUCKETS 14
static const double bucket_s[NBUCKETS] = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
                                          0.25,  0.5,    1.0,   2.5,  5.0,   10.0, 30.0};

typedef struct hist {
    uint64_t counts[NBUCKETS + 1]; /* last = +Inf */
    double sum;
    uint64_t n;
} hist;

typedef struct pass_stat {
    char name[32];
    double sum_ms;
    uint64_t n;
} pass_stat;

typedef struct label_count {
    char route[24];
    int status;
    uint64_t n;
} label_count;

#define MAX_PASS_STATS 64
#define MAX_LABELS 128

struct srv_metrics {
    pthread_mutex_t mu;
    hist render, gpu, queue_wait, encode[NC_FORMAT_COUNT];
    pass_stat passes[MAX_PASS_STATS];
    int npasses;
    label_count http[MAX_LABELS];
    int nhttp;
    label_count frames[MAX_LABELS]; /* route = format name */
    int nframes;
    uint64_t stream_parts;
};

static void hist_add(hist *h, double seconds) {
    int i = 0;
    while (i < NBUCKETS && seconds > bucket_s[i]) i++;
    h->counts[i]++;
    h->sum += seconds;
    h->n++;
}

static void label_inc(label_count *arr, int *n, const char *route, int status) {
    for (int i = 0; i < *n; i++)
        if (arr[i].status == status && !strcmp(arr[i].route, route)) {
            arr[i].n++;
            return;
        }
    if (*n >= MAX_LABELS) return;
    snprintf(arr[*n].route, sizeof arr[*n].route, "%s", route);
    arr[*n].status = status;
    arr[*n].n = 1;
    (*n)++;
}

srv_metrics *srv_metrics_create(void) {
    srv_metrics *m = calloc(1, sizeof *m);
    if (m) pthread_mutex_init(&m->mu, NULL);
    return m;
}

void srv_metrics_destroy(srv_metrics *m) {
    if (!m) return;
    pthread_mutex_destroy(&m->mu);
    free(m);
}

void srv_metrics_http(srv_metrics *m, const char *route, int status) {
    pthread_mutex_lock(&m->mu);
    label_inc(m->http, &m->nhttp, route ? route : "unknown", status);
    pthread_mutex_unlock(&m->mu);
}

void srv_metrics_frame(srv_metrics *m, const srv_job *job, double encode_ms, nc_format fmt,
                       int status) {
    pthread_mutex_lock(&m->mu);
    hist_add(&m->queue_wait, (job->t_render_start - job->t_submit) / 1e3);
    hist_add(&m->render, (job->t_render_end - job->t_render_start) / 1e3);
    if (job->status == RN_OK) {
        hist_add(&m->gpu, job->frame.gpu_ms / 1e3);
        if (fmt < NC_FORMAT_COUNT) hist_add(&m->encode[fmt], encode_ms / 1e3);
        for (int i = 0; i < job->frame.pass_count && i < RN_MAX_PASSES; i++) {
            const char *name = job->frame.passes[i].name;
            int k = 0;
            while (k < m->npasses && strcmp(m->passes[k].name, name)) k++;
            if (k == m->npasses) {
                if (m->npasses >= MAX_PASS_STATS) continue;
                snprintf(m->passes[k].name, sizeof m->passes[k].name, "%s", name);
                m->npasses++;
            }
            m->passes[k].sum_ms += job->frame.passes[i].gpu_ms;
            m->passes[k].n++;
        }
    }
    label_inc(m->frames, &m->nframes, fmt < NC_FORMAT_COUNT ? nc_format_names[fmt] : "unknown",
              status);
    pthread_mutex_unlock(&m->mu);
}

void srv_metrics_stream_part(srv_metrics *m) {
    pthread_mutex_lock(&m->mu);
    m->stream_parts++;
    pthread_mutex_unlock(&m->mu);
}

typedef struct sbuf {
    char *s;
    size_t n, cap;
    bool oom;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf *b, const char *fmt, ...) {
    if (b->oom) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int w = vsnprintf(b->s + b->n, b->cap - b->n, fmt, ap);
        va_end(ap);
        if (w < 0) {
            b->oom = true;
            return;
        }
        if ((size_t)w < b->cap - b->n) {
            b->n += (size_t)w;
            return;
        }
        size_t cap = b->cap * 2 + (size_t)w;
        char *ns = realloc(b->s, cap);
        if (!ns) {
            b->oom = true;
            return;
        }
        b->s = ns;
        b->cap = cap;
    }
}

static void hist_print(sbuf *b, const char *name, const char *help, const char *labels,
                       const hist *h, bool header) {
    if (header) sb_printf(b, "# HELP %s %s\n# TYPE %s histogram\n", name, help, name);
    uint64_t cum = 0;
    for (int i = 0; i <= NBUCKETS; i++) {
        cum += h->counts[i];
        if (i < NBUCKETS)
            sb_printf(b, "%s_bucket{%s%sle=\"%g\"} %llu\n", name, labels, *labels ? "," : "",
                      bucket_s[i], (unsigned long long)cum);
        else
            sb_printf(b, "%s_bucket{%s%sle=\"+Inf\"} %llu\n", name, labels, *labels ? "," : "",
                      (unsigned long long)cum);
    }
    sb_printf(b, "%s_sum%s%s%s %.6f\n", name, *labels ? "{" : "", labels, *labels ? "}" : "",
              h->sum);
    sb_printf(b, "%s_count%s%s%s %llu\n", name, *labels ? "{" : "", labels, *labels ? "}" : "",
              (unsigned long long)h->n);
}

char *srv_metrics_text(srv_ctx *ctx) {
    srv_metrics *m = ctx->metrics;
    sbuf b = {.s = malloc(8192), .cap = 8192};
    if (!b.s) return NULL;
    b.s[0] = 0;
    int depth = srv_queue_depth(ctx->queue);
    int sessions = srv_sessions_count(ctx->sessions);
    int streams = srv_streams_count(ctx->streams);
    bool ready = srv_queue_ready(ctx->queue);
    pthread_mutex_lock(&m->mu);
    hist_print(&b, "nocturne_render_seconds",
               "Wall time of rn_render per frame on the render thread.", "", &m->render, true);
    hist_print(&b, "nocturne_gpu_seconds", "Summed GPU time of all passes per frame.", "", &m->gpu,
               true);
    hist_print(&b, "nocturne_queue_wait_seconds", "Time a frame waited in the render queue.", "",
               &m->queue_wait, true);
    for (int f = 0; f < NC_FORMAT_COUNT; f++) {
        char lab[32];
        snprintf(lab, sizeof lab, "format=\"%s\"", nc_format_names[f]);
        hist_print(&b, "nocturne_encode_seconds", "Encode time per frame on the encode workers.",
                   lab, &m->encode[f], f == 0);
    }
    sb_printf(&b, "# HELP nocturne_pass_gpu_seconds GPU time per render pass.\n"
                  "# TYPE nocturne_pass_gpu_seconds summary\n");
    for (int i = 0; i < m->npasses; i++) {
        sb_printf(&b, "nocturne_pass_gpu_seconds_sum{pass=\"%s\"} %.6f\n", m->passes[i].name,
                  m->passes[i].sum_ms / 1e3);
        sb_printf(&b, "nocturne_pass_gpu_seconds_count{pass=\"%s\"} %llu\n", m->passes[i].name,
                  (unsigned long long)m->passes[i].n);
    }
    sb_printf(&b, "# HELP nocturne_frames_total Frames answered (requests and stream parts) by "
                  "format and status.\n"
                  "# TYPE nocturne_frames_total counter\n");
    for (int i = 0; i < m->nframes; i++)
        sb_printf(&b, "nocturne_frames_total{format=\"%s\",status=\"%d\"} %llu\n",
                  m->frames[i].route, m->frames[i].status, (unsigned long long)m->frames[i].n);
    sb_printf(&b, "# HELP nocturne_http_requests_total HTTP answers by route and status.\n"
                  "# TYPE nocturne_http_requests_total counter\n");
    for (int i = 0; i < m->nhttp; i++)
        sb_printf(&b, "nocturne_http_requests_total{route=\"%s\",status=\"%d\"} %llu\n",
                  m->http[i].route, m->http[i].status, (unsigned long long)m->http[i].n);
    uint64_t errors = 0;
    for (int i = 0; i < m->nhttp; i++)
        if (m->http[i].status >= 400) errors += m->http[i].n;
    sb_printf(&b,
              "# HELP nocturne_http_errors_total HTTP answers with status >= 400.\n"
              "# TYPE nocturne_http_errors_total counter\nnocturne_http_errors_total %llu\n",
              (unsigned long long)errors);
    sb_printf(&b,
              "# HELP nocturne_stream_parts_total MJPEG parts written to streams.\n"
              "# TYPE nocturne_stream_parts_total counter\nnocturne_stream_parts_total %llu\n",
              (unsigned long long)m->stream_parts);
    pthread_mutex_unlock(&m->mu);
    sb_printf(
        &b,
        "# HELP nocturne_queue_depth Frames waiting to render.\n# TYPE nocturne_queue_depth gauge\n"
        "nocturne_queue_depth %d\n",
        depth);
    sb_printf(
        &b,
        "# HELP nocturne_queue_capacity Render queue bound.\n# TYPE nocturne_queue_capacity gauge\n"
        "nocturne_queue_capacity %d\n",
        srv_queue_capacity(ctx->queue));
    sb_printf(&b,
              "# HELP nocturne_sessions Live sessions.\n# TYPE nocturne_sessions "
              "gauge\nnocturne_sessions %d\n",
              sessions);
    sb_printf(&b,
              "# HELP nocturne_streams Open MJPEG streams.\n# TYPE nocturne_streams "
              "gauge\nnocturne_streams %d\n",
              streams);
    sb_printf(&b,
              "# HELP nocturne_parked_requests Requests waiting for a frame.\n"
              "# TYPE nocturne_parked_requests gauge\nnocturne_parked_requests %d\n",
              atomic_load(&ctx->suspended));
    sb_printf(&b,
              "# HELP nocturne_ready 1 when the device is up and the test render succeeded.\n"
              "# TYPE nocturne_ready gauge\nnocturne_ready %d\n",
              ready ? 1 : 0);
    sb_printf(
        &b,
        "# HELP nocturne_frames_rendered_total Frames rendered by the render thread.\n"
        "# TYPE nocturne_frames_rendered_total counter\nnocturne_frames_rendered_total %llu\n",
        (unsigned long long)srv_queue_rendered(ctx->queue));
    if (b.oom) {
        free(b.s);
        return NULL;
    }
    return b.s;
}
