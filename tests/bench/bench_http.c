/* bench_http.c — load generator for the nocturne server (built, not run by CTest).
 *   bench_http --server PATH/nocturne [--seconds S]   starts `nocturne serve --port 0` itself
 *   bench_http --url http://127.0.0.1:PORT [--seconds S]
 * For 320x180 and 1280x720 PNG frames at 1, 8 and 32 keep-alive connections it reports
 * requests/s and p50/p99 latency, and the ratio of that throughput to render-only throughput
 * (frames / summed rn_render wall time, from the server's /metrics over the same run: what the
 * render thread alone could sustain). Then the MJPEG stream rate at 640x360 on the closeup
 * preset with animate on. Compare figures only within one run (DESIGN.md).
 *   bench_http ... --stream [W H]   (instead) the interactive stream: a closeup session of W x H
 * (640x360), its stream read and parsed part by part, focus PATCHed every 150 ms for S seconds:
 * parts/s delivered while patching, PATCH-to-visible latency p50/p95 (sending a PATCH to the first
 * part whose X-Nocturne-Version is at least the version it answered), the X-Nocturne-Scale
 * histogram; then, idle, the time until parts show `refine` samples at scale 1, and whether parts
 * stop (keep-alives, a repeat of the previous part's bytes, apart). Headers a server does not
 * send read n/a or unknown. */
#include <curl/curl.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static char g_url[256];
static double g_seconds = 10;

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

typedef struct sink {
    char *d;
    size_t n, cap;
} sink;

static size_t on_data(char *p, size_t sz, size_t nm, void *user) {
    sink *s = user;
    size_t n = sz * nm;
    if (s->n + n + 1 > s->cap) {
        size_t cap = s->cap ? s->cap * 2 : 65536;
        while (cap < s->n + n + 1) cap *= 2;
        char *d = realloc(s->d, cap);
        if (!d) return 0;
        s->d = d;
        s->cap = cap;
    }
    memcpy(s->d + s->n, p, n);
    s->n += n;
    s->d[s->n] = 0;
    return n;
}

static long get(CURL *c, const char *path, sink *s) {
    char url[512];
    snprintf(url, sizeof url, "%s%s", g_url, path);
    s->n = 0;
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, s);
    curl_easy_setopt(c, CURLOPT_TIMEOUT, 600L);
    if (curl_easy_perform(c) != CURLE_OK) return 0;
    long st = 0;
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &st);
    return st;
}

static double metric(const char *name) {
    CURL *c = curl_easy_init();
    sink s = {0};
    double v = -1;
    if (get(c, "/metrics", &s) == 200) {
        char key[128];
        snprintf(key, sizeof key, "\n%s ", name);
        const char *p = strstr(s.d, key);
        if (p) v = atof(p + strlen(key));
    }
    free(s.d);
    curl_easy_cleanup(c);
    return v;
}

typedef struct load {
    int w, h;
    double t_end;
    atomic_int next_seed;
    pthread_mutex_t mu;
    double *lat;
    size_t nlat, cap;
    int errors;
} load;

static void *load_main(void *arg) {
    load *L = arg;
    CURL *c = curl_easy_init();
    sink s = {0};
    while (now_s() < L->t_end) {
        char path[128];
        snprintf(path, sizeof path, "/v1/frame?width=%d&height=%d&format=png&seed=%d", L->w, L->h,
                 atomic_fetch_add(&L->next_seed, 1) % 100000);
        double t0 = now_s();
        long st = get(c, path, &s);
        double dt = now_s() - t0;
        pthread_mutex_lock(&L->mu);
        if (st == 200) {
            if (L->nlat == L->cap) {
                L->cap = L->cap ? L->cap * 2 : 1024;
                L->lat = realloc(L->lat, L->cap * sizeof *L->lat);
            }
            L->lat[L->nlat++] = dt;
        } else {
            L->errors++;
        }
        pthread_mutex_unlock(&L->mu);
        if (st != 200) usleep(100 * 1000);
    }
    free(s.d);
    curl_easy_cleanup(c);
    return NULL;
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void run_load(int w, int h, int conns) {
    load L = {.w = w, .h = h};
    pthread_mutex_init(&L.mu, NULL);
    { /* warm the size up (first use allocates its targets) */
        CURL *c = curl_easy_init();
        sink s = {0};
        char path[96];
        snprintf(path, sizeof path, "/v1/frame?width=%d&height=%d&seed=999999", w, h);
        get(c, path, &s);
        free(s.d);
        curl_easy_cleanup(c);
    }
    double r_sum0 = metric("nocturne_render_seconds_sum"),
           r_n0 = metric("nocturne_render_seconds_count");
    double t0 = now_s();
    L.t_end = t0 + g_seconds;
    pthread_t th[64];
    for (int i = 0; i < conns; i++) pthread_create(&th[i], NULL, load_main, &L);
    for (int i = 0; i < conns; i++) pthread_join(th[i], NULL);
    double wall = now_s() - t0;
    double r_sum = metric("nocturne_render_seconds_sum") - r_sum0,
           r_n = metric("nocturne_render_seconds_count") - r_n0;
    qsort(L.lat, L.nlat, sizeof *L.lat, cmp_d);
    double rps = (double)L.nlat / wall;
    double p50 = L.nlat ? L.lat[L.nlat / 2] * 1e3 : 0;
    double p99 = L.nlat ? L.lat[(size_t)((double)(L.nlat - 1) * 0.99)] * 1e3 : 0;
    double render_only = r_sum > 0 ? r_n / r_sum : 0;
    printf("%4dx%-4d png  conns %2d: %6.2f req/s  p50 %8.1f ms  p99 %8.1f ms  errors %d  "
           "render-only %6.2f frames/s  ratio %.2f\n",
           w, h, conns, rps, p50, p99, L.errors, render_only,
           render_only > 0 ? rps / render_only : 0);
    fflush(stdout);
    free(L.lat);
    pthread_mutex_destroy(&L.mu);
}

typedef struct stream_count {
    int delims;
    double t_first, t_end;
    int parts_after_first;
} stream_count;

static size_t on_stream(char *p, size_t sz, size_t nm, void *user) {
    stream_count *s = user;
    size_t n = sz * nm;
    for (size_t i = 0; i + 15 <= n; i++)
        if (p[i] == '-' && !memcmp(p + i, "--nocturneframe", 15)) {
            s->delims++;
            if (s->delims == 2) s->t_first = now_s(); /* first part complete */
            else if (s->delims > 2) s->parts_after_first++;
        }
    return now_s() < s->t_end ? n : 0;
}

static void run_stream(void) {
    CURL *c = curl_easy_init();
    sink s = {0};
    char url[512];
    snprintf(url, sizeof url, "%s/v1/sessions", g_url);
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_POSTFIELDS,
                     "{\"width\":640,\"height\":360,\"camera\":{\"preset\":\"closeup\"},"
                     "\"animate\":true,\"fps\":60}");
    struct curl_slist *hl = curl_slist_append(NULL, "Content-Type: application/json");
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, hl);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
    curl_easy_perform(c);
    curl_slist_free_all(hl);
    const char *k = s.d ? strstr(s.d, "\"id\":\"") : NULL;
    if (!k) {
        printf("stream: cannot create a session\n");
        return;
    }
    char id[40];
    snprintf(id, sizeof id, "%.32s", k + 6);
    curl_easy_reset(c);
    snprintf(url, sizeof url, "%s/v1/sessions/%s/stream", g_url, id);
    double r_sum0 = metric("nocturne_render_seconds_sum"),
           r_n0 = metric("nocturne_render_seconds_count");
    stream_count sc = {.t_end = now_s() + g_seconds + 5};
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_stream);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &sc);
    curl_easy_perform(c);
    double dt = now_s() - sc.t_first;
    double r_sum = metric("nocturne_render_seconds_sum") - r_sum0,
           r_n = metric("nocturne_render_seconds_count") - r_n0;
    double fps = dt > 0 ? sc.parts_after_first / dt : 0, render_only = r_sum > 0 ? r_n / r_sum : 0;
    printf("stream 640x360 closeup animate: %d parts in %.1f s after the first: %.2f fps  "
           "render-only %.2f "
           "frames/s  ratio %.2f\n",
           sc.parts_after_first, dt, fps, render_only, render_only > 0 ? fps / render_only : 0);
    curl_easy_reset(c);
    snprintf(url, sizeof url, "%s/v1/sessions/%s", g_url, id);
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_CUSTOMREQUEST, "DELETE");
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
    curl_easy_perform(c);
    free(s.d);
    curl_easy_cleanup(c);
}

/* ---- --stream: an interactive session as a person tuning focus drives it ---------------- */

/* One part of the stream as it arrived. Absent headers (a server from before adaptive
 * streaming) read -1. */
typedef struct part_rec {
    double t;       /* arrival (its closing delimiter), now_s() */
    double scale;   /* X-Nocturne-Scale */
    long samples;   /* X-Nocturne-Samples */
    long version;   /* X-Nocturne-Version */
    bool keepalive; /* the same bytes as the previous part, or no image */
} part_rec;

typedef struct stream_rx {
    pthread_mutex_t mu;
    atomic_bool stop;
    atomic_bool closed; /* the transfer ended, a close delimiter came, or the parser gave up */
    const char *url;
    char delim[96]; /* "\r\n--" boundary */
    size_t delim_len;
    char *buf; /* bytes not yet consumed */
    size_t n, cap, scan;
    int phase;    /* 0 before the first delimiter, 1 its line, 2 headers, 3 body */
    part_rec cur; /* headers of the part being read */
    bool cur_image;
    uint64_t prev_hash;
    size_t prev_len;
    part_rec *parts;
    size_t nparts, partcap;
    long status;
} stream_rx;

static uint64_t fnv1a(const char *p, size_t n) {
    uint64_t h = 1469598103934665603ULL;
    for (size_t i = 0; i < n; i++) h = (h ^ (unsigned char)p[i]) * 1099511628211ULL;
    return h;
}

/* A header value as a number; -1 when absent or not a number. */
static double head_num(const char *block, size_t n, const char *name) {
    size_t nl = strlen(name);
    for (size_t i = 0; i + nl < n; i++) {
        if ((i == 0 || block[i - 1] == '\n') && !strncasecmp(block + i, name, nl) &&
            block[i + nl] == ':') {
            char tmp[32];
            size_t k = 0, j = i + nl + 1;
            while (j < n && block[j] == ' ') j++;
            while (j < n && block[j] != '\r' && k + 1 < sizeof tmp) tmp[k++] = block[j++];
            tmp[k] = 0;
            char *end = NULL;
            double v = strtod(tmp, &end);
            return k && end && *end == 0 && v >= 0 ? v : -1;
        }
    }
    return -1;
}

static bool head_has(const char *block, size_t n, const char *name, const char *value_prefix) {
    size_t nl = strlen(name), vl = strlen(value_prefix);
    for (size_t i = 0; i + nl < n; i++)
        if ((i == 0 || block[i - 1] == '\n') && !strncasecmp(block + i, name, nl) &&
            block[i + nl] == ':') {
            size_t j = i + nl + 1;
            while (j < n && block[j] == ' ') j++;
            return j + vl <= n && !strncasecmp(block + j, value_prefix, vl);
        }
    return false;
}

/* Consume what is complete in rx->buf (caller holds rx->mu): the same reading as the web
 * viewer's parser, a part ending at the next delimiter (advance headers). */
static void rx_step(stream_rx *rx) {
    size_t off = 0;
    for (;;) {
        char *b = rx->buf + off;
        size_t n = rx->n - off;
        if (rx->phase == 0) {
            const char *d =
                n >= rx->delim_len - 2 && !memcmp(b, rx->delim + 2, rx->delim_len - 2) ? b : NULL;
            if (!d) {
                const char *m = memmem(b, n, rx->delim, rx->delim_len);
                if (!m) break;
                d = m + 2;
            }
            off = (size_t)(d - rx->buf) + rx->delim_len - 2;
            rx->phase = 1;
        } else if (rx->phase == 1) {
            if (n < 2) break;
            if (b[0] == '-' && b[1] == '-') {
                rx->closed = true;
                off = rx->n;
                break;
            }
            const char *nl = memmem(b, n, "\r\n", 2);
            if (!nl) break;
            off += (size_t)(nl - b) + 2;
            rx->phase = 2;
        } else if (rx->phase == 2) {
            size_t hl = 0, skip = 0;
            if (n >= 2 && b[0] == '\r' && b[1] == '\n') {
                skip = 2;
            } else {
                const char *e = memmem(b, n, "\r\n\r\n", 4);
                if (!e) {
                    if (n > 16384) rx->closed = true;
                    break;
                }
                hl = (size_t)(e - b);
                skip = hl + 4;
            }
            rx->cur = (part_rec){
                .scale = head_num(b, hl, "X-Nocturne-Scale"),
                .samples = (long)head_num(b, hl, "X-Nocturne-Samples"),
                .version = (long)head_num(b, hl, "X-Nocturne-Version"),
            };
            rx->cur_image = hl == 0 || head_has(b, hl, "Content-Type", "image/");
            off += skip;
            rx->phase = 3;
            rx->scan = 0;
        } else {
            size_t from = rx->scan;
            const char *e = from < n ? memmem(b + from, n - from, rx->delim, rx->delim_len) : NULL;
            if (!e) {
                rx->scan = n >= rx->delim_len ? n - rx->delim_len + 1 : 0;
                break;
            }
            size_t len = (size_t)(e - b);
            uint64_t h = fnv1a(b, len);
            part_rec p = rx->cur;
            p.t = now_s();
            p.keepalive = !rx->cur_image || len == 0 || (len == rx->prev_len && h == rx->prev_hash);
            if (!p.keepalive) {
                rx->prev_len = len;
                rx->prev_hash = h;
            }
            if (rx->nparts == rx->partcap) {
                size_t cap = rx->partcap ? rx->partcap * 2 : 256;
                part_rec *np = realloc(rx->parts, cap * sizeof *np);
                if (!np) {
                    rx->closed = true;
                    break;
                }
                rx->parts = np;
                rx->partcap = cap;
            }
            rx->parts[rx->nparts++] = p;
            off += len + rx->delim_len;
            rx->phase = 1;
        }
    }
    memmove(rx->buf, rx->buf + off, rx->n - off);
    rx->n -= off;
}

static size_t rx_data(char *p, size_t sz, size_t nm, void *user) {
    stream_rx *rx = user;
    size_t n = sz * nm;
    pthread_mutex_lock(&rx->mu);
    if (rx->n + n > rx->cap) {
        size_t cap = rx->cap ? rx->cap : 1 << 20;
        while (cap < rx->n + n) cap *= 2;
        char *b = realloc(rx->buf, cap);
        if (!b) {
            pthread_mutex_unlock(&rx->mu);
            return 0;
        }
        rx->buf = b;
        rx->cap = cap;
    }
    memcpy(rx->buf + rx->n, p, n);
    rx->n += n;
    if (!rx->delim_len) rx->closed = true; /* not multipart */
    if (!rx->closed) rx_step(rx);
    pthread_mutex_unlock(&rx->mu);
    return atomic_load(&rx->stop) ? 0 : n;
}

static size_t rx_header(char *p, size_t sz, size_t nm, void *user) {
    stream_rx *rx = user;
    size_t n = sz * nm;
    static const char key[] = "content-type:";
    if (n > sizeof key && !strncasecmp(p, key, sizeof key - 1)) {
        const char *b = memmem(p, n, "boundary=", 9);
        if (b) {
            b += 9;
            size_t k = 0;
            pthread_mutex_lock(&rx->mu);
            rx->delim_len = 0;
            memcpy(rx->delim, "\r\n--", 4);
            while (b + k < p + n && b[k] != '\r' && b[k] != '\n' && b[k] != ';' && b[k] != '"' &&
                   k + 5 < sizeof rx->delim)
                k++;
            memcpy(rx->delim + 4, b, k);
            rx->delim_len = 4 + k;
            pthread_mutex_unlock(&rx->mu);
        }
    }
    return n;
}

/* Called by curl about once a second even when nothing arrives: the way to end a quiet stream. */
static int rx_progress(void *user, curl_off_t a, curl_off_t b, curl_off_t c, curl_off_t d) {
    (void)a, (void)b, (void)c, (void)d;
    return atomic_load(&((stream_rx *)user)->stop) ? 1 : 0;
}

static void *rx_main(void *arg) {
    stream_rx *rx = arg;
    CURL *c = curl_easy_init();
    curl_easy_setopt(c, CURLOPT_URL, rx->url);
    curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, rx_header);
    curl_easy_setopt(c, CURLOPT_HEADERDATA, rx);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, rx_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, rx);
    curl_easy_setopt(c, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(c, CURLOPT_XFERINFOFUNCTION, rx_progress);
    curl_easy_setopt(c, CURLOPT_XFERINFODATA, rx);
    curl_easy_perform(c);
    long st = 0;
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &st);
    pthread_mutex_lock(&rx->mu);
    rx->status = st;
    rx->closed = true;
    pthread_mutex_unlock(&rx->mu);
    curl_easy_cleanup(c);
    return NULL;
}

/* A request with a JSON body; returns the status, the answer in *s. */
static long send_json(CURL *c, const char *method, const char *path, const char *ctype,
                      const char *body, sink *s) {
    char url[512];
    snprintf(url, sizeof url, "%s%s", g_url, path);
    s->n = 0;
    curl_easy_reset(c);
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_CUSTOMREQUEST, method);
    if (body) curl_easy_setopt(c, CURLOPT_POSTFIELDS, body);
    char h[96];
    snprintf(h, sizeof h, "Content-Type: %s", ctype);
    struct curl_slist *hl = curl_slist_append(NULL, h);
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, hl);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, s);
    curl_easy_setopt(c, CURLOPT_TIMEOUT, 60L);
    long st = 0;
    if (curl_easy_perform(c) == CURLE_OK) curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &st);
    curl_slist_free_all(hl);
    return st;
}

/* Where the value of "key" starts in a JSON text (the keys asked are unique in it), or NULL. */
static const char *json_at(const char *doc, const char *key) {
    char k[64];
    snprintf(k, sizeof k, "\"%s\"", key);
    for (const char *p = doc ? strstr(doc, k) : NULL; p; p = strstr(p + 1, k)) {
        const char *v = p + strlen(k);
        while (*v == ' ' || *v == '\t' || *v == '\r' || *v == '\n') v++;
        if (*v != ':') continue;
        v++;
        while (*v == ' ' || *v == '\t' || *v == '\r' || *v == '\n') v++;
        return v;
    }
    return NULL;
}

static double json_num(const char *doc, const char *key, double dflt) {
    const char *v = json_at(doc, key);
    char *end = NULL;
    double d = v ? strtod(v, &end) : 0;
    return v && end != v ? d : dflt;
}

typedef struct patch_rec {
    double t_send;
    long version; /* the PATCH's answer; -1 if it failed */
} patch_rec;

/* Parts (not keep-alives) so far, and a copy of the newest one. */
static size_t rx_count(stream_rx *rx, part_rec *last) {
    pthread_mutex_lock(&rx->mu);
    size_t k = 0;
    for (size_t i = 0; i < rx->nparts; i++)
        if (!rx->parts[i].keepalive) {
            k++;
            if (last) *last = rx->parts[i];
        }
    pthread_mutex_unlock(&rx->mu);
    return k;
}

static void run_stream_interactive(int w, int h) {
    CURL *c = curl_easy_init();
    sink s = {0};
    char body[256];
    snprintf(body, sizeof body, "{\"width\":%d,\"height\":%d,\"camera\":{\"preset\":\"closeup\"}}",
             w, h);
    long st = send_json(c, "POST", "/v1/sessions", "application/json", body, &s);
    const char *k = st == 201 ? json_at(s.d, "id") : NULL;
    if (!k || *k != '"' || strlen(k) < 34) {
        printf("stream: cannot create a session (%ld)\n", st);
        free(s.d);
        curl_easy_cleanup(c);
        return;
    }
    char id[40], path[128];
    snprintf(id, sizeof id, "%.32s", k + 1);
    long refine = (long)json_num(s.d, "refine", 16); /* params.stream.refine, where it exists */

    stream_rx rx = {.status = 0};
    pthread_mutex_init(&rx.mu, NULL);
    char url[512];
    snprintf(url, sizeof url, "%s/v1/sessions/%s/stream", g_url, id);
    rx.url = url;
    pthread_t th;
    pthread_create(&th, NULL, rx_main, &rx);
    double t_open = now_s();
    part_rec last = {0};
    while (rx_count(&rx, NULL) == 0 && now_s() - t_open < 120 && !rx.closed) usleep(10 * 1000);
    if (rx_count(&rx, &last) == 0) {
        printf("stream %dx%d: no part within %.0f s (status %ld)\n", w, h, now_s() - t_open,
               rx.status);
        goto done;
    }
    double t_first = now_s() - t_open;
    usleep(500 * 1000); /* let the opening frame settle a little (its refinement goes on) */

    /* Drag focus between 1.2 and 6 m and back, a PATCH every 150 ms. */
    size_t np = 0, pcap = (size_t)(g_seconds / 0.15) + 8;
    patch_rec *pr = calloc(pcap, sizeof *pr);
    double t0 = now_s(), t_end = t0 + g_seconds;
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    for (int i = 0; now_s() < t_end && np < pcap; i++) {
        double due = t0 + 0.15 * i;
        double wait = due - now_s();
        if (wait > 0) usleep((useconds_t)(wait * 1e6));
        else if (wait < -0.15) continue; /* a slow PATCH ate this slot: keep the cadence */
        double ph = fmod(0.05 * i, 2.0), f = 1.2 * pow(5.0, ph < 1 ? ph : 2 - ph);
        snprintf(body, sizeof body, "{\"lens\":{\"focus_distance\":%.4f}}", f);
        pr[np].t_send = now_s();
        long ps = send_json(c, "PATCH", path, "application/merge-patch+json", body, &s);
        pr[np].version = ps == 200 ? (long)json_num(s.d, "version", -1) : -1;
        np++;
    }
    double t_stop = now_s();

    /* Idle: until refine samples show the last version (or nothing new for 1 s where the parts
     * do not say their samples), then 3 s more to see whether parts stop. */
    long vlast = np ? pr[np - 1].version : -1;
    double t_refined = -1, t_quiet = t_stop;
    size_t seen = rx_count(&rx, NULL);
    while (now_s() - t_stop < 20 && !rx.closed) {
        usleep(20 * 1000);
        size_t k2 = rx_count(&rx, &last);
        if (k2 != seen) {
            seen = k2;
            t_quiet = now_s();
        }
        if (last.samples >= 0) {
            if (last.samples >= refine && last.version >= vlast &&
                (last.scale < 0 || last.scale >= 1)) {
                t_refined = last.t;
                break;
            }
        } else if (now_s() - t_quiet > 1.0) {
            break;
        }
    }
    double t_watch = now_s();
    size_t before = rx_count(&rx, NULL);
    size_t ka0 = 0, ka1 = 0;
    pthread_mutex_lock(&rx.mu);
    ka0 = rx.nparts;
    pthread_mutex_unlock(&rx.mu);
    ka0 -= before;
    while (now_s() - t_watch < 3.0 && !rx.closed) usleep(50 * 1000);
    size_t after = rx_count(&rx, NULL);
    pthread_mutex_lock(&rx.mu);
    ka1 = rx.nparts - after;
    pthread_mutex_unlock(&rx.mu);

    /* The table. */
    pthread_mutex_lock(&rx.mu);
    size_t parts_patching = 0, nscale = 0, nsamp = 0, nver = 0;
    int hist[6] = {0}; /* 1, 0.75, 0.5, 0.35, 0.25, other */
    static const double ladder[5] = {1, 0.75, 0.5, 0.35, 0.25};
    for (size_t i = 0; i < rx.nparts; i++) {
        part_rec *p = &rx.parts[i];
        if (p->keepalive) continue;
        if (p->scale >= 0) nscale++;
        if (p->samples >= 0) nsamp++;
        if (p->version >= 0) nver++;
        if (p->t < t0 || p->t > t_stop) continue;
        parts_patching++;
        if (p->scale < 0) continue;
        int b = 5;
        for (int j = 0; j < 5; j++)
            if (fabs(p->scale - ladder[j]) < 0.005) b = j;
        hist[b]++;
    }
    double *lat = calloc(np ? np : 1, sizeof *lat);
    size_t nlat = 0, nfail = 0;
    for (size_t i = 0; i < np; i++) {
        if (pr[i].version < 0) {
            nfail++;
            continue;
        }
        for (size_t j = 0; j < rx.nparts; j++) {
            part_rec *p = &rx.parts[j];
            if (!p->keepalive && p->t >= pr[i].t_send && p->version >= pr[i].version) {
                lat[nlat++] = p->t - pr[i].t_send;
                break;
            }
        }
    }
    pthread_mutex_unlock(&rx.mu);
    qsort(lat, nlat, sizeof *lat, cmp_d);
    double span = t_stop - t0;
    printf("stream %dx%d closeup: first part %.2f s after opening; PATCH focus every 150 ms for "
           "%.1f s: %zu PATCHes (%zu failed)\n",
           w, h, t_first, span, np, nfail);
    printf("  %-28s %.2f parts/s (%zu parts)\n", "delivered while patching",
           span > 0 ? (double)parts_patching / span : 0, parts_patching);
    if (!nver)
        printf("  %-28s unknown (parts carry no X-Nocturne-Version)\n", "PATCH-to-visible latency");
    else if (!nlat)
        printf("  %-28s none of %zu PATCHes became visible\n", "PATCH-to-visible latency", np);
    else
        printf("  %-28s p50 %.0f ms  p95 %.0f ms  max %.0f ms  (%zu of %zu PATCHes seen)\n",
               "PATCH-to-visible latency", lat[nlat / 2] * 1e3,
               lat[(size_t)((double)(nlat - 1) * 0.95 + 0.5)] * 1e3, lat[nlat - 1] * 1e3, nlat,
               np - nfail);
    if (!nscale) {
        printf("  %-28s n/a (parts carry no X-Nocturne-Scale)\n", "scale while patching");
    } else {
        printf("  %-28s", "scale while patching");
        for (int j = 0; j < 5; j++) printf(" %.2f: %d ", ladder[j], hist[j]);
        if (hist[5]) printf(" other: %d", hist[5]);
        printf("\n");
    }
    if (!nsamp) printf("  %-28s n/a (parts carry no X-Nocturne-Samples)\n", "idle: refine samples");
    else if (t_refined < 0)
        printf("  %-28s not reached in %.0f s (last part: scale %.2f, %ld samples, version %ld "
               "of %ld)\n",
               "idle: refine samples", now_s() - t_stop - 3, last.scale, last.samples, last.version,
               vlast);
    else
        printf("  %-28s %ld samples at scale 1 %.2f s after the last PATCH's answer\n",
               "idle: refine samples", refine, t_refined - t_stop);
    printf("  %-28s %s: %zu new parts in the 3 s after %s (keep-alives: %zu)\n", "idle: parts stop",
           after == before ? "yes" : "no", after - before,
           t_refined >= 0 ? "refining ended" : "the stream went quiet", ka1 - ka0);
    fflush(stdout);
    free(lat);
    free(pr);
done:
    atomic_store(&rx.stop, true);
    pthread_join(th, NULL);
    free(rx.buf);
    free(rx.parts);
    pthread_mutex_destroy(&rx.mu);
    snprintf(path, sizeof path, "/v1/sessions/%s", id);
    send_json(c, "DELETE", path, "application/json", NULL, &s);
    free(s.d);
    curl_easy_cleanup(c);
}

/* Start `nocturne serve --port 0` and read its port from the log. */
static pid_t start_server(const char *bin) {
    int fds[2];
    if (pipe(fds)) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 2);
        close(fds[0]);
        execl(bin, bin, "serve", "--listen", "127.0.0.1", "--port", "0", "--queue", "64",
              (char *)NULL);
        _exit(127);
    }
    close(fds[1]);
    FILE *f = fdopen(fds[0], "r");
    char line[1024];
    while (fgets(line, sizeof line, f)) {
        const char *m = strstr(line, "listening on http://127.0.0.1:");
        if (m) {
            int port = atoi(m + strlen("listening on http://127.0.0.1:"));
            snprintf(g_url, sizeof g_url, "http://127.0.0.1:%d", port);
            break;
        }
    }
    /* keep draining the log so the server never blocks on a full pipe */
    if (fork() == 0) {
        while (fgets(line, sizeof line, f)) {
        }
        _exit(0);
    }
    fclose(f);
    return g_url[0] ? pid : -1;
}

int main(int argc, char **argv) {
    const char *server = NULL, *only = NULL;
    int sw = 0, sh = 0; /* --stream W H */
    bool bad = false;
    for (int i = 1; i < argc; i++) {
        bool more = i + 1 < argc;
        if (!strcmp(argv[i], "--stream")) {
            sw = 640, sh = 360;
            if (i + 2 < argc && atoi(argv[i + 1]) > 0 && atoi(argv[i + 2]) > 0) {
                sw = atoi(argv[i + 1]);
                sh = atoi(argv[i + 2]);
                i += 2;
            }
        } else if (more && !strcmp(argv[i], "--server")) server = argv[++i];
        else if (more && !strcmp(argv[i], "--url")) snprintf(g_url, sizeof g_url, "%s", argv[++i]);
        else if (more && !strcmp(argv[i], "--seconds")) g_seconds = atof(argv[++i]);
        else if (more && !strcmp(argv[i], "--only")) only = argv[++i];
        else bad = true;
    }
    if (bad || (!server && !g_url[0])) {
        fprintf(stderr, "usage: bench_http --server PATH/nocturne | --url URL [--seconds S] "
                        "[--only load|stream | --stream [W H]]\n");
        return 2;
    }
    curl_global_init(CURL_GLOBAL_DEFAULT);
    pid_t pid = server ? start_server(server) : 0;
    if (pid < 0) {
        fprintf(stderr, "bench_http: server did not start\n");
        return 1;
    }
    for (int i = 0; i < 600 && metric("nocturne_ready") != 1; i++) usleep(200 * 1000);
    static const int sizes[2][2] = {{320, 180}, {1280, 720}};
    static const int conns[3] = {1, 8, 32};
    if (sw) {
        run_stream_interactive(sw, sh);
    } else {
        if (!only || !strcmp(only, "load"))
            for (int s = 0; s < 2; s++)
                for (int c = 0; c < 3; c++) run_load(sizes[s][0], sizes[s][1], conns[c]);
        if (!only || !strcmp(only, "stream")) run_stream();
    }
    if (pid > 0) {
        kill(pid, SIGTERM);
        int st = 0;
        waitpid(pid, &st, 0);
    }
    curl_global_cleanup();
    return 0;
}
