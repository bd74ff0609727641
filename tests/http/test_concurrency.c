/* test_concurrency.c — 32 concurrent clients (libcurl, one thread each) against a real server
 * (started by harness.py, which passes NOCTURNE_URL and NOCTURNE_PID): PNG, JPEG and POSTed
 * frames, EXR captures, session create/patch/frame/delete and streams, all at small sizes. Every
 * answer must decode (rn_capture's decoders; the EXR header parsed here) and have the asked size;
 * 429 is retried after Retry-After as a client should. After a warm-up round the server's RSS
 * must come back to within a bound after several more rounds (no leak), and no session, stream
 * or parked request may be left behind. */
#include <curl/curl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "nc_test.h"
#include "renderer/capture/rn_capture.h"

#define CLIENTS 32
#define KINDS 6

static const char *g_url;
static atomic_int g_ok, g_bad, g_retries;
static const char *const kind_names[KINDS] = {"png", "jpeg", "exr", "session", "stream", "post"};

typedef struct buf {
    char *d;
    size_t n, cap;
    int stop_after_parts; /* streams: abort once this many parts are in */
} buf;

static size_t on_data(char *p, size_t sz, size_t nm, void *user) {
    buf *b = user;
    size_t n = sz * nm;
    if (b->n + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 65536;
        while (cap < b->n + n + 1) cap *= 2;
        char *d = realloc(b->d, cap);
        if (!d) return 0;
        b->d = d;
        b->cap = cap;
    }
    memcpy(b->d + b->n, p, n);
    b->n += n;
    b->d[b->n] = 0;
    if (b->stop_after_parts) {
        int delims = 0;
        for (char *s = b->d; (s = memmem(s, b->n - (size_t)(s - b->d), "--nocturneframe\r\n", 17)); s += 17) delims++;
        if (delims > b->stop_after_parts) return 0; /* the delimiter after part N arrived */
    }
    return n;
}

/* One request with retries on 429/503. Returns the final status; body in *out (caller frees). */
static long req(CURL *c, const char *method, const char *path, const char *body, const char *ctype, buf *out,
                int stop_after_parts) {
    char url[2048];
    snprintf(url, sizeof url, "%s%s", g_url, path);
    for (int attempt = 0; attempt < 60; attempt++) {
        free(out->d);
        memset(out, 0, sizeof *out);
        out->stop_after_parts = stop_after_parts;
        curl_easy_reset(c);
        curl_easy_setopt(c, CURLOPT_URL, url);
        curl_easy_setopt(c, CURLOPT_CUSTOMREQUEST, method);
        curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
        curl_easy_setopt(c, CURLOPT_WRITEDATA, out);
        curl_easy_setopt(c, CURLOPT_TIMEOUT, 300L);
        struct curl_slist *hl = NULL;
        if (body) {
            char ct[128];
            snprintf(ct, sizeof ct, "Content-Type: %s", ctype);
            hl = curl_slist_append(hl, ct);
            curl_easy_setopt(c, CURLOPT_POSTFIELDS, body);
        }
        curl_easy_setopt(c, CURLOPT_HTTPHEADER, hl);
        CURLcode rc = curl_easy_perform(c);
        curl_slist_free_all(hl);
        long st = 0;
        curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &st);
        if (rc != CURLE_OK && !(stop_after_parts && rc == CURLE_WRITE_ERROR)) {
            fprintf(stderr, "%s %s: %s\n", method, path, curl_easy_strerror(rc));
            return 0;
        }
        if (st == 429 || st == 503) {
            atomic_fetch_add(&g_retries, 1);
            usleep(200 * 1000);
            continue;
        }
        return st;
    }
    return 429;
}

static bool check_png(const buf *b, int w, int h) {
    uint8_t *px = NULL;
    int dw = 0, dh = 0;
    rn_status st = rn_png_decode((const uint8_t *)b->d, b->n, &px, &dw, &dh);
    free(px);
    return st == RN_OK && dw == w && dh == h;
}

static bool check_jpeg_bytes(const char *d, size_t n, int w, int h) {
    uint8_t *px = NULL;
    int dw = 0, dh = 0;
    rn_status st = rn_jpeg_decode((const uint8_t *)d, n, &px, &dw, &dh);
    free(px);
    return st == RN_OK && dw == w && dh == h;
}

/* The EXR magic and the dataWindow attribute (box2i) of the header. */
static bool check_exr(const buf *b, int w, int h) {
    if (b->n < 8 || memcmp(b->d, "\x76\x2f\x31\x01", 4)) return false;
    size_t pos = 8;
    while (pos < b->n) {
        const char *name = b->d + pos;
        size_t nl = strnlen(name, b->n - pos);
        if (nl == 0) return false; /* end of header without dataWindow */
        const char *type = name + nl + 1;
        size_t tl = strnlen(type, b->n - (size_t)(type - b->d));
        const char *sp = type + tl + 1;
        if ((size_t)(sp - b->d) + 4 > b->n) return false;
        int32_t size;
        memcpy(&size, sp, 4);
        if (!strcmp(name, "dataWindow") && size == 16) {
            int32_t box[4];
            memcpy(box, sp + 4, 16);
            return box[2] - box[0] + 1 == w && box[3] - box[1] + 1 == h;
        }
        pos = (size_t)(sp + 4 - b->d) + (size_t)size;
    }
    return false;
}

/* The first JPEG part of a multipart answer (after the first header block). */
static bool check_stream(const buf *b, int parts, int w, int h) {
    const char *p = b->d;
    const char *end = b->d + b->n;
    int seen = 0;
    while (seen < parts) {
        const char *hdr = memmem(p, (size_t)(end - p), "\r\n\r\n", 4);
        if (!hdr) return false;
        const char *data = hdr + 4;
        const char *next = memmem(data, (size_t)(end - data), "\r\n--nocturneframe", 17);
        if (!next) return false;
        if (!check_jpeg_bytes(data, (size_t)(next - data), w, h)) return false;
        seen++;
        p = next + 2;
    }
    return true;
}

static char *json_id(const buf *b) {
    const char *k = b->d ? strstr(b->d, "\"id\":\"") : NULL;
    if (!k) return NULL;
    k += 6;
    const char *e = strchr(k, '"');
    return e ? strndup(k, (size_t)(e - k)) : NULL;
}

static bool one(CURL *c, int kind, unsigned *seed) {
    /* a few sizes only: the warm-up round meets each, so the renderer's per-size resources exist
     * before RSS is measured and growth after it means a leak */
    static const int sizes[4][2] = {{32, 24}, {48, 32}, {64, 36}, {80, 48}};
    int si = (int)(rand_r(seed) % 4);
    int w = sizes[si][0], h = sizes[si][1];
    char path[512], body[512];
    buf b = {0};
    bool ok = false;
    long st;
    switch (kind) {
    case 0:
        snprintf(path, sizeof path, "/v1/frame?width=%d&height=%d&seed=%u", w, h, rand_r(seed) % 4);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = st == 200 && check_png(&b, w, h);
        break;
    case 1:
        snprintf(path, sizeof path, "/v1/frame?width=%d&height=%d&format=jpeg&focus=%.2f", w, h, 0.5 + rand_r(seed) % 8);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = st == 200 && check_jpeg_bytes(b.d, b.n, w, h);
        break;
    case 2:
        snprintf(path, sizeof path, "/v1/frame?width=%d&height=%d&format=exr&exr_compression=none", w, h);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = st == 200 && check_exr(&b, w, h);
        break;
    case 3: {
        snprintf(body, sizeof body, "{\"width\":%d,\"height\":%d}", w, h);
        st = req(c, "POST", "/v1/sessions", body, "application/json", &b, 0);
        char *id = st == 201 ? json_id(&b) : NULL;
        if (!id) break;
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        st = req(c, "PATCH", path, "{\"lens\":{\"focus_distance\":3.5}}", "application/merge-patch+json", &b, 0);
        ok = st == 200 && strstr(b.d, "\"version\":2");
        snprintf(path, sizeof path, "/v1/sessions/%s/frame?format=jpeg", id);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = ok && st == 200 && check_jpeg_bytes(b.d, b.n, w, h);
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        ok = ok && req(c, "DELETE", path, NULL, NULL, &b, 0) == 204;
        free(id);
        break;
    }
    case 4: {
        snprintf(body, sizeof body, "{\"width\":%d,\"height\":%d,\"animate\":true,\"fps\":15}", w, h);
        st = req(c, "POST", "/v1/sessions", body, "application/json", &b, 0);
        char *id = st == 201 ? json_id(&b) : NULL;
        if (!id) break;
        snprintf(path, sizeof path, "/v1/sessions/%s/stream", id);
        st = req(c, "GET", path, NULL, NULL, &b, 2);
        ok = st == 200 && check_stream(&b, 2, w, h);
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        ok = req(c, "DELETE", path, NULL, NULL, &b, 0) == 204 && ok;
        free(id);
        break;
    }
    case 5:
        snprintf(body, sizeof body, "{\"width\":%d,\"height\":%d,\"lens\":{\"f_stop\":4},\"output\":{\"format\":\"png\"}}", w, h);
        st = req(c, "POST", "/v1/frame", body, "application/json", &b, 0);
        ok = st == 200 && check_png(&b, w, h);
        break;
    }
    if (!ok) fprintf(stderr, "client kind %s (%dx%d) failed\n", kind_names[kind], w, h);
    free(b.d);
    return ok;
}

typedef struct worker {
    int index, rounds;
} worker;

static void *client_main(void *arg) {
    worker *wk = arg;
    CURL *c = curl_easy_init();
    unsigned seed = (unsigned)wk->index * 7919u + 1;
    for (int r = 0; r < wk->rounds; r++) {
        if (one(c, (wk->index + r) % KINDS, &seed)) atomic_fetch_add(&g_ok, 1);
        else atomic_fetch_add(&g_bad, 1);
    }
    curl_easy_cleanup(c);
    return NULL;
}

static void run_round(int rounds) {
    pthread_t th[CLIENTS];
    worker wk[CLIENTS];
    for (int i = 0; i < CLIENTS; i++) {
        wk[i] = (worker){i, rounds};
        pthread_create(&th[i], NULL, client_main, &wk[i]);
    }
    for (int i = 0; i < CLIENTS; i++) pthread_join(th[i], NULL);
}

static long rss_kb(const char *pid) {
    char path[64], line[256];
    snprintf(path, sizeof path, "/proc/%s/status", pid);
    FILE *f = fopen(path, "r");
    long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "VmRSS:", 6)) kb = atol(line + 6);
    if (f) fclose(f);
    return kb;
}

static double metric(CURL *c, const char *name) {
    buf b = {0};
    double v = -1;
    if (req(c, "GET", "/metrics", NULL, NULL, &b, 0) == 200) {
        char key[128];
        snprintf(key, sizeof key, "\n%s ", name);
        const char *p = strstr(b.d, key);
        if (p) v = atof(p + strlen(key));
    }
    free(b.d);
    return v;
}

static const char *g_pid;

static void test_concurrent_mix(void) {
    NC_REQUIRE(g_url && g_pid);
    run_round(KINDS); /* warm-up: every client does every kind once */
    NC_CHECKF(atomic_load(&g_bad) == 0, "%d failures in the warm-up round", atomic_load(&g_bad));
    long before = rss_kb(g_pid);
    run_round(KINDS * 2);
    long after = rss_kb(g_pid);
    fprintf(stderr, "answers ok %d, failed %d, retried after 429/503 %d; RSS %ld -> %ld kB\n", atomic_load(&g_ok),
            atomic_load(&g_bad), atomic_load(&g_retries), before, after);
    NC_CHECK(atomic_load(&g_bad) == 0);
    NC_CHECK(atomic_load(&g_ok) == CLIENTS * KINDS * 3);
    NC_CHECKF(before > 0 && after - before < 24 * 1024, "RSS grew by %ld kB over two rounds", after - before);
    CURL *c = curl_easy_init();
    /* streams close asynchronously after the client hangs up */
    double streams = -1;
    for (int i = 0; i < 50 && (streams = metric(c, "nocturne_streams")) != 0; i++) usleep(100 * 1000);
    NC_CHECKF(streams == 0, "streams left: %g", streams);
    NC_CHECKF(metric(c, "nocturne_sessions") == 0, "sessions left");
    NC_CHECKF(metric(c, "nocturne_parked_requests") == 0, "parked requests left");
    NC_CHECKF(metric(c, "nocturne_ready") == 1, "still ready");
    curl_easy_cleanup(c);
}

int main(void) {
    g_url = getenv("NOCTURNE_URL");
    g_pid = getenv("NOCTURNE_PID");
    curl_global_init(CURL_GLOBAL_DEFAULT);
    NC_RUN(test_concurrent_mix);
    curl_global_cleanup();
    return nc_test_finish();
}
