/* test_concurrency.c — 32 concurrent clients (libcurl, one thread each) against a real server
 * (started by harness.py, which passes NOCTURNE_URL and NOCTURNE_PID): PNG, JPEG and POSTed
 * frames, EXR captures, sessions (create, patch, frame, delete), streams of a session patched
 * while its stream is open, and animated streams, all at small sizes.
 *
 * Every answer is checked against what its own request asked. Each request picks one of
 * NSIZES x NV parameter sets (size, fov, focus, f-stop, time, seed all vary); before the
 * concurrent rounds the test fetches each set alone, one request at a time, as the reference.
 * Under concurrency a PNG, JPEG or POSTed frame must decode to exactly the reference's pixels
 * (the renderer is deterministic on one device) with the reference's ETag; an EXR must equal
 * the reference byte for byte apart from capDate, and its nocturne:params must be the canonical
 * form of the parameters asked; a session's frame after a PATCH must be the reference of the
 * patched set, and the session's `canonical` must say so; a stream's first part must be the
 * reference of the session's set and the part after a PATCH sent while the stream is open that
 * of the patched set. The test checks that its sets give pairwise different frames at every
 * size, so a job rendered with another request's parameters cannot pass unseen.
 *
 * A lost answer fails within seconds: every attempt has an ATTEMPT_TIMEOUT_MS limit (the
 * slowest answer seen is printed for comparison) instead of curl's default. The test renders
 * about 1000 frames and asserts at least 200 (a job lost at any count up to there, e.g. the
 * 100th, falls among them). 429 is retried after a pause as a client should. After a
 * warm-up round the server's RSS must come back to within a bound after several more rounds
 * (no leak), and no session, stream or parked request may be left behind. */
#include <curl/curl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

#include "nc_test.h"
#include "renderer/capture/rn_capture.h"

#define CLIENTS 32
#define KINDS 7
#define NSIZES 4
#define NV 4
/* Per attempt. Answers take well under a second here (32 clients, 80x48 at most, queue 32);
 * the slowest one seen is printed at the end. A lost frame fails after this, not after 300 s. */
#define ATTEMPT_TIMEOUT_MS 8000L

enum { K_PNG, K_JPEG, K_EXR, K_SESSION, K_STREAM, K_POST, K_ANIM };
static const char *const kind_names[KINDS] = {"png",    "jpeg", "exr", "session",
                                              "stream", "post", "anim"};

/* A few sizes only: the reference pass meets each, so the renderer's per-size resources exist
 * before RSS is measured and growth after it means a leak. */
static const int sizes[NSIZES][2] = {{32, 24}, {48, 32}, {64, 36}, {80, 48}};
/* The parameter sets, none at its default so each appears in the canonical form. Written with
 * values whose shortest decimal form is what %g prints, so the test can spell the canonical
 * form itself (fields in API order: width, height, fov, focus, fstop, time, seed). */
static const double v_fov[NV] = {30, 36, 42, 48};
static const double v_focus[NV] = {0.8, 1.6, 3.2, 6.4};
static const double v_fstop[NV] = {1.4, 2, 5.6, 11};
static const double v_time[NV] = {0.5, 1.5, 3, 4.5};
static const unsigned v_seed[NV] = {1, 8, 15, 22};

static const char *g_url;
static atomic_int g_ok, g_bad, g_retries;
static pthread_mutex_t g_lat_mu = PTHREAD_MUTEX_INITIALIZER;
static double g_max_attempt_ms;

typedef struct buf {
    char *d;
    size_t n, cap;
    int stop_after_parts; /* streams: abort once this many parts are in */
    char etag[40];
    /* streams: once part 1 is in, PATCH this body onto patch_path (with patch_curl) */
    CURL *patch_curl;
    const char *patch_path, *patch_body;
    bool patched;
    long patch_status;
} buf;

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

static long req(CURL *c, const char *method, const char *path, const char *body, const char *ctype,
                buf *out, int stop_after_parts);

static int count_delims(const buf *b) {
    int delims = 0;
    for (char *s = b->d; (s = memmem(s, b->n - (size_t)(s - b->d), "--nocturneframe\r\n", 17));
         s += 17)
        delims++;
    return delims;
}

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
        int delims = count_delims(b);
        /* delimiter 1 opens part 1, delimiter 2 ends it: the session is patched only now, so
         * part 1 shows the set it was created with and every later part the patched one */
        if (delims >= 2 && b->patch_curl && !b->patched) {
            buf pb = {0};
            b->patched = true;
            b->patch_status = req(b->patch_curl, "PATCH", b->patch_path, b->patch_body,
                                  "application/merge-patch+json", &pb, 0);
            free(pb.d);
        }
        if (delims > b->stop_after_parts) return 0; /* the delimiter after part N arrived */
    }
    return n;
}

static size_t on_header(char *p, size_t sz, size_t nm, void *user) {
    buf *b = user;
    size_t n = sz * nm;
    if (n > 6 && !strncasecmp(p, "ETag:", 5)) {
        const char *v = p + 5;
        while (*v == ' ') v++;
        size_t k = n - (size_t)(v - p);
        while (k && (v[k - 1] == '\r' || v[k - 1] == '\n' || v[k - 1] == ' ')) k--;
        if (k >= sizeof b->etag) k = sizeof b->etag - 1;
        memcpy(b->etag, v, k);
        b->etag[k] = 0;
    }
    return n;
}

/* One request with retries on 429/503. Returns the final status (0: no answer in time); body
 * in *out (caller frees out->d). */
static long req(CURL *c, const char *method, const char *path, const char *body, const char *ctype,
                buf *out, int stop_after_parts) {
    char url[2048];
    snprintf(url, sizeof url, "%s%s", g_url, path);
    buf keep = *out; /* the stream's patch settings survive the resets below */
    for (int attempt = 0; attempt < 60; attempt++) {
        free(out->d);
        memset(out, 0, sizeof *out);
        out->stop_after_parts = stop_after_parts;
        out->patch_curl = keep.patch_curl, out->patch_path = keep.patch_path,
        out->patch_body = keep.patch_body;
        curl_easy_reset(c);
        curl_easy_setopt(c, CURLOPT_URL, url);
        curl_easy_setopt(c, CURLOPT_CUSTOMREQUEST, method);
        curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
        curl_easy_setopt(c, CURLOPT_WRITEDATA, out);
        curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, on_header);
        curl_easy_setopt(c, CURLOPT_HEADERDATA, out);
        curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, ATTEMPT_TIMEOUT_MS);
        curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
        struct curl_slist *hl = NULL;
        if (body) {
            char ct[128];
            snprintf(ct, sizeof ct, "Content-Type: %s", ctype);
            hl = curl_slist_append(hl, ct);
            curl_easy_setopt(c, CURLOPT_POSTFIELDS, body);
        }
        curl_easy_setopt(c, CURLOPT_HTTPHEADER, hl);
        double t0 = now_ms();
        CURLcode rc = curl_easy_perform(c);
        double dt = now_ms() - t0;
        curl_slist_free_all(hl);
        long st = 0;
        curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &st);
        if (rc != CURLE_OK && !(stop_after_parts && rc == CURLE_WRITE_ERROR)) {
            fprintf(stderr, "%s %s: %s after %.0f ms%s\n", method, path, curl_easy_strerror(rc), dt,
                    rc == CURLE_OPERATION_TIMEDOUT ? " (an answer was lost or is far too slow)"
                                                   : "");
            return 0;
        }
        pthread_mutex_lock(&g_lat_mu);
        if (dt > g_max_attempt_ms) g_max_attempt_ms = dt;
        pthread_mutex_unlock(&g_lat_mu);
        if (st == 429 || st == 503) {
            atomic_fetch_add(&g_retries, 1);
            usleep(200 * 1000);
            continue;
        }
        return st;
    }
    return 429;
}

/* ---- the parameter sets and their references ---- */

static void set_query(int si, int v, char *out, size_t cap) {
    snprintf(out, cap, "width=%d&height=%d&fov=%g&focus=%g&fstop=%g&time=%g&seed=%u", sizes[si][0],
             sizes[si][1], v_fov[v], v_focus[v], v_fstop[v], v_time[v], v_seed[v]);
}

/* The same set as JSON members (no braces), for POST /v1/frame, sessions and patches. */
static void set_json(int si, int v, char *out, size_t cap) {
    snprintf(out, cap,
             "\"width\":%d,\"height\":%d,\"camera\":{\"fov\":%g},\"lens\":{\"focus_distance\":%g,"
             "\"f_stop\":%g},"
             "\"time\":%g,\"seed\":%u",
             sizes[si][0], sizes[si][1], v_fov[v], v_focus[v], v_fstop[v], v_time[v], v_seed[v]);
}

typedef struct image {
    uint8_t *px;
    int w, h;
    char etag[40];
} image;

typedef struct exr_ref {
    char *d;
    size_t n;
    char etag[40];
} exr_ref;

static image g_png[NSIZES][NV], g_jpeg[NSIZES][NV];
static exr_ref g_exr[NSIZES][NV];

static bool decode(int fmt, const char *d, size_t n, image *out) {
    memset(out, 0, sizeof *out);
    rn_status st = fmt == K_PNG ? rn_png_decode((const uint8_t *)d, n, &out->px, &out->w, &out->h)
                                : rn_jpeg_decode((const uint8_t *)d, n, &out->px, &out->w, &out->h);
    return st == RN_OK;
}

static bool same_pixels(const image *a, const image *b) {
    return a->px && b->px && a->w == b->w && a->h == b->h &&
           !memcmp(a->px, b->px, (size_t)a->w * a->h * 4);
}

/* Which set's reference (of size si) the image is, for the failure message; -1 none. */
static int which_set(image refs[NSIZES][NV], int si, const image *got) {
    for (int v = 0; v < NV; v++)
        if (same_pixels(&refs[si][v], got)) return v;
    return -1;
}

/* An encoded PNG or JPEG answer against the reference of set (si, v). */
static bool check_image(int fmt, const char *d, size_t n, const char *etag, int si, int v,
                        const char *what) {
    image(*refs)[NV] = fmt == K_PNG ? g_png : g_jpeg;
    image got;
    bool ok = decode(fmt, d, n, &got);
    if (!ok) {
        fprintf(stderr, "%s (size %d, set %d): does not decode\n", what, si, v);
    } else if (!same_pixels(&refs[si][v], &got)) {
        int other = which_set(refs, si, &got);
        char whose[48] = "and from every other set's";
        if (other >= 0) snprintf(whose, sizeof whose, "they are set %d's", other);
        fprintf(stderr, "%s (%dx%d, set %d): %dx%d pixels differ from the set's solo render (%s)\n",
                what, sizes[si][0], sizes[si][1], v, got.w, got.h, whose);
        ok = false;
    } else if (etag && strcmp(etag, refs[si][v].etag)) {
        fprintf(stderr, "%s (set %d): ETag %s, the solo render's %s\n", what, v, etag,
                refs[si][v].etag);
        ok = false;
    }
    free(got.px);
    return ok;
}

/* Header attribute `name` of an EXR: offset and size of its value; false if absent. */
static bool exr_attr(const char *d, size_t n, const char *want, size_t *off, int32_t *size) {
    if (n < 8 || memcmp(d, "\x76\x2f\x31\x01", 4)) return false;
    size_t pos = 8;
    while (pos < n) {
        const char *name = d + pos;
        size_t nl = strnlen(name, n - pos);
        if (nl == 0 || pos + nl + 1 >= n) return false;
        const char *type = name + nl + 1;
        size_t tl = strnlen(type, n - (size_t)(type - d));
        const char *sp = type + tl + 1;
        if ((size_t)(sp - d) + 4 > n) return false;
        int32_t sz;
        memcpy(&sz, sp, 4);
        if (sz < 0 || (size_t)(sp + 4 - d) + (size_t)sz > n) return false;
        if (!strcmp(name, want)) {
            *off = (size_t)(sp + 4 - d);
            *size = sz;
            return true;
        }
        pos = (size_t)(sp + 4 - d) + (size_t)sz;
    }
    return false;
}

static bool exr_size_is(const char *d, size_t n, int w, int h) {
    size_t off;
    int32_t sz, box[4];
    if (!exr_attr(d, n, "dataWindow", &off, &sz) || sz != 16) return false;
    memcpy(box, d + off, 16);
    return box[2] - box[0] + 1 == w && box[3] - box[1] + 1 == h;
}

/* An EXR answer against the reference of set (si, v): the same bytes but for capDate (the
 * time of the render), and nocturne:params the canonical form of what was asked. */
static bool check_exr(const char *d, size_t n, const char *etag, int si, int v) {
    const exr_ref *r = &g_exr[si][v];
    char want[512], q[400];
    set_query(si, v, q, sizeof q);
    snprintf(want, sizeof want, "%s&format=exr&exr_compression=none", q);
    size_t off, roff;
    int32_t sz, rsz;
    if (!exr_size_is(d, n, sizes[si][0], sizes[si][1])) {
        fprintf(stderr, "exr (set %d): not an EXR of %dx%d\n", v, sizes[si][0], sizes[si][1]);
        return false;
    }
    bool have = exr_attr(d, n, "nocturne:params", &off, &sz);
    if (!have || (size_t)sz != strlen(want) || memcmp(d + off, want, strlen(want))) {
        fprintf(stderr, "exr (set %d): nocturne:params '%.*s', asked '%s'\n", v, have ? (int)sz : 0,
                have ? d + off : "", want);
        return false;
    }
    if (!exr_attr(d, n, "capDate", &off, &sz) || !exr_attr(r->d, r->n, "capDate", &roff, &rsz) ||
        n != r->n || off != roff || sz != rsz || memcmp(d, r->d, off) ||
        memcmp(d + off + sz, r->d + off + sz, n - off - (size_t)sz)) {
        fprintf(
            stderr,
            "exr (%dx%d, set %d): %zu bytes differ from the solo render's %zu (beyond capDate)\n",
            sizes[si][0], sizes[si][1], v, n, r->n);
        return false;
    }
    if (strcmp(etag, r->etag)) {
        fprintf(stderr, "exr (set %d): ETag %s, the solo render's %s\n", v, etag, r->etag);
        return false;
    }
    return true;
}

/* The references, one request at a time (a queue holding one job cannot mix jobs up). */
static void fetch_references(void) {
    CURL *c = curl_easy_init();
    char path[600], q[400];
    for (int si = 0; si < NSIZES; si++) {
        for (int v = 0; v < NV; v++) {
            buf b = {0};
            set_query(si, v, q, sizeof q);
            snprintf(path, sizeof path, "/v1/frame?%s", q);
            NC_CHECK(req(c, "GET", path, NULL, NULL, &b, 0) == 200 &&
                     decode(K_PNG, b.d, b.n, &g_png[si][v]));
            snprintf(g_png[si][v].etag, sizeof g_png[si][v].etag, "%s", b.etag);
            snprintf(path, sizeof path, "/v1/frame?%s&format=jpeg", q);
            NC_CHECK(req(c, "GET", path, NULL, NULL, &b, 0) == 200 &&
                     decode(K_JPEG, b.d, b.n, &g_jpeg[si][v]));
            snprintf(g_jpeg[si][v].etag, sizeof g_jpeg[si][v].etag, "%s", b.etag);
            snprintf(path, sizeof path, "/v1/frame?%s&format=exr&exr_compression=none", q);
            NC_CHECK(req(c, "GET", path, NULL, NULL, &b, 0) == 200 &&
                     exr_size_is(b.d, b.n, sizes[si][0], sizes[si][1]));
            g_exr[si][v] = (exr_ref){b.d, b.n, ""};
            snprintf(g_exr[si][v].etag, sizeof g_exr[si][v].etag, "%s", b.etag);
            NC_CHECKF(g_png[si][v].w == sizes[si][0] && g_png[si][v].h == sizes[si][1] &&
                          g_jpeg[si][v].w == sizes[si][0] && g_jpeg[si][v].h == sizes[si][1],
                      "reference %d/%d has the asked size", si, v);
        }
        /* the test's power: a job given another set's parameters must change its pixels */
        for (int a = 0; a < NV; a++)
            for (int b = a + 1; b < NV; b++) {
                NC_CHECKF(!same_pixels(&g_png[si][a], &g_png[si][b]),
                          "PNG sets %d and %d differ at %dx%d", a, b, sizes[si][0], sizes[si][1]);
                NC_CHECKF(!same_pixels(&g_jpeg[si][a], &g_jpeg[si][b]),
                          "JPEG sets %d and %d differ at %dx%d", a, b, sizes[si][0], sizes[si][1]);
                NC_CHECKF(strcmp(g_png[si][a].etag, g_png[si][b].etag),
                          "ETags of sets %d and %d differ", a, b);
            }
        /* the format is part of what a frame is: one set's PNG, JPEG and EXR have their own ETags
         * (else an If-None-Match from one would answer 304 for another) */
        for (int v = 0; v < NV; v++)
            NC_CHECKF(strcmp(g_png[si][v].etag, g_jpeg[si][v].etag) &&
                          strcmp(g_png[si][v].etag, g_exr[si][v].etag) &&
                          strcmp(g_jpeg[si][v].etag, g_exr[si][v].etag),
                      "set %d: PNG, JPEG and EXR ETags differ (%s %s %s)", v, g_png[si][v].etag,
                      g_jpeg[si][v].etag, g_exr[si][v].etag);
    }
    curl_easy_cleanup(c);
}

/* ---- the clients ---- */

static bool stream_part(const buf *b, int part, const char **data, size_t *len) {
    const char *p = b->d;
    const char *end = b->d + b->n;
    for (int seen = 1; p; seen++) {
        const char *hdr = memmem(p, (size_t)(end - p), "\r\n\r\n", 4);
        if (!hdr) return false;
        const char *d = hdr + 4;
        const char *next = memmem(d, (size_t)(end - d), "\r\n--nocturneframe", 17);
        if (!next) return false;
        if (seen == part) {
            *data = d;
            *len = (size_t)(next - d);
            return true;
        }
        p = next + 2;
    }
    return false;
}

static char *json_id(const buf *b) {
    const char *k = b->d ? strstr(b->d, "\"id\":\"") : NULL;
    if (!k) return NULL;
    k += 6;
    const char *e = strchr(k, '"');
    return e ? strndup(k, (size_t)(e - k)) : NULL;
}

static bool one(CURL *c, CURL *c2, int kind, unsigned *seed) {
    int si = (int)(rand_r(seed) % NSIZES);
    int v = (int)(rand_r(seed) % NV),
        v2 = (v + 1 + (int)(rand_r(seed) % (NV - 1))) % NV; /* v2 != v */
    int w = sizes[si][0], h = sizes[si][1];
    char path[700], body[700], q[400], js[400];
    set_query(si, v, q, sizeof q);
    set_json(si, v, js, sizeof js);
    buf b = {0};
    bool ok = false;
    long st = 0;
    switch (kind) {
    case K_PNG:
        snprintf(path, sizeof path, "/v1/frame?%s", q);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = st == 200 && check_image(K_PNG, b.d, b.n, b.etag, si, v, "png");
        break;
    case K_JPEG:
        snprintf(path, sizeof path, "/v1/frame?%s&format=jpeg", q);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = st == 200 && check_image(K_JPEG, b.d, b.n, b.etag, si, v, "jpeg");
        break;
    case K_EXR:
        snprintf(path, sizeof path, "/v1/frame?%s&format=exr&exr_compression=none", q);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = st == 200 && check_exr(b.d, b.n, b.etag, si, v);
        break;
    case K_SESSION: {
        snprintf(body, sizeof body, "{%s}", js);
        st = req(c, "POST", "/v1/sessions", body, "application/json", &b, 0);
        char *id = st == 201 ? json_id(&b) : NULL;
        if (!id) break;
        set_json(si, v2, js, sizeof js);
        set_query(si, v2, q, sizeof q);
        snprintf(body, sizeof body, "{%s}", js);
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        st = req(c, "PATCH", path, body, "application/merge-patch+json", &b, 0);
        char canon[500];
        snprintf(canon, sizeof canon, "\"canonical\":\"%s\"", q);
        ok = st == 200 && strstr(b.d, "\"version\":2") && strstr(b.d, canon);
        if (!ok)
            fprintf(stderr, "session PATCH %ld: %.300s (want %s)\n", st, b.d ? b.d : "", canon);
        snprintf(path, sizeof path, "/v1/sessions/%s/frame?format=jpeg", id);
        st = req(c, "GET", path, NULL, NULL, &b, 0);
        ok = ok && st == 200 &&
             check_image(K_JPEG, b.d, b.n, b.etag, si, v2, "session frame after PATCH");
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        ok = req(c, "DELETE", path, NULL, NULL, &b, 0) == 204 && ok; /* also after a failure */
        free(id);
        break;
    }
    case K_STREAM: {
        snprintf(body, sizeof body, "{%s}", js);
        st = req(c, "POST", "/v1/sessions", body, "application/json", &b, 0);
        char *id = st == 201 ? json_id(&b) : NULL;
        if (!id) break;
        char sess_path[128], patch[500];
        snprintf(sess_path, sizeof sess_path, "/v1/sessions/%s", id);
        set_json(si, v2, js, sizeof js);
        snprintf(patch, sizeof patch, "{%s}", js);
        snprintf(path, sizeof path, "/v1/sessions/%s/stream", id);
        buf sb = {.patch_curl = c2, .patch_path = sess_path, .patch_body = patch};
        st = req(c, "GET", path, NULL, NULL, &sb, 2);
        const char *d1 = NULL, *d2 = NULL;
        size_t n1 = 0, n2 = 0;
        ok = st == 200 && stream_part(&sb, 1, &d1, &n1) && stream_part(&sb, 2, &d2, &n2);
        if (!ok) fprintf(stderr, "stream %ld: %zu bytes without two parts\n", st, sb.n);
        ok = ok && sb.patched && sb.patch_status == 200;
        ok = ok && check_image(K_JPEG, d1, n1, NULL, si, v, "stream part 1");
        ok = ok && check_image(K_JPEG, d2, n2, NULL, si, v2, "stream part after PATCH");
        free(sb.d);
        ok = req(c, "DELETE", sess_path, NULL, NULL, &b, 0) == 204 && ok;
        free(id);
        break;
    }
    case K_POST:
        snprintf(body, sizeof body, "{%s,\"output\":{\"format\":\"png\"}}", js);
        st = req(c, "POST", "/v1/frame", body, "application/json", &b, 0);
        ok = st == 200 && check_image(K_PNG, b.d, b.n, b.etag, si, v, "POST frame");
        break;
    case K_ANIM: {
        /* time runs with the wall clock here, so no reference: parts decode at the asked size */
        snprintf(body, sizeof body, "{\"width\":%d,\"height\":%d,\"animate\":true,\"fps\":15}", w,
                 h);
        st = req(c, "POST", "/v1/sessions", body, "application/json", &b, 0);
        char *id = st == 201 ? json_id(&b) : NULL;
        if (!id) break;
        snprintf(path, sizeof path, "/v1/sessions/%s/stream", id);
        st = req(c, "GET", path, NULL, NULL, &b, 2);
        ok = st == 200;
        for (int part = 1; ok && part <= 2; part++) {
            const char *d = NULL;
            size_t n = 0;
            image im = {0};
            ok = stream_part(&b, part, &d, &n) && decode(K_JPEG, d, n, &im) && im.w == w &&
                 im.h == h;
            free(im.px);
        }
        snprintf(path, sizeof path, "/v1/sessions/%s", id);
        ok = req(c, "DELETE", path, NULL, NULL, &b, 0) == 204 && ok;
        free(id);
        break;
    }
    }
    if (!ok)
        fprintf(stderr, "client kind %s (%dx%d, set %d/%d) failed (last status %ld: %.160s)\n",
                kind_names[kind], w, h, v, v2, st, st != 200 && b.d ? b.d : "");
    free(b.d);
    return ok;
}

typedef struct worker {
    int index, rounds;
} worker;

static void *client_main(void *arg) {
    worker *wk = arg;
    CURL *c = curl_easy_init(), *c2 = curl_easy_init();
    unsigned seed = (unsigned)wk->index * 7919u + (unsigned)wk->rounds;
    for (int r = 0; r < wk->rounds; r++) {
        if (one(c, c2, (wk->index + r) % KINDS, &seed)) atomic_fetch_add(&g_ok, 1);
        else atomic_fetch_add(&g_bad, 1);
    }
    curl_easy_cleanup(c2);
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
    double t0 = now_ms();
    fetch_references();
    NC_REQUIRE(nc_test_cur_fail_ == 0);
    double t1 = now_ms();
    run_round(KINDS); /* warm-up: every client does every kind once */
    NC_CHECKF(atomic_load(&g_bad) == 0, "%d failures in the warm-up round", atomic_load(&g_bad));
    long before = rss_kb(g_pid);
    int rounds = 1;
    if (atomic_load(&g_bad) == 0)
        run_round(KINDS * 2), rounds = 3; /* else the failure is reported at once */
    long after = rss_kb(g_pid);
    CURL *c = curl_easy_init();
    double rendered = metric(c, "nocturne_frames_rendered_total");
    fprintf(stderr,
            "references %.1f s, rounds %.1f s; answers ok %d, failed %d, retried after 429/503 %d; "
            "slowest "
            "attempt %.0f ms (limit %ld); %.0f frames rendered; RSS %ld -> %ld kB\n",
            (t1 - t0) / 1e3, (now_ms() - t1) / 1e3, atomic_load(&g_ok), atomic_load(&g_bad),
            atomic_load(&g_retries), g_max_attempt_ms, ATTEMPT_TIMEOUT_MS, rendered, before, after);
    /* a job lost at any count up to 200 (e.g. the 100th) is among these */
    NC_CHECKF(rendered >= 200, "only %.0f frames rendered", rendered);
    NC_CHECK(atomic_load(&g_bad) == 0);
    NC_CHECK(atomic_load(&g_ok) + atomic_load(&g_bad) == CLIENTS * KINDS * rounds);
    NC_CHECKF(before > 0 && after - before < 24 * 1024, "RSS grew by %ld kB over two rounds",
              after - before);
    /* streams close asynchronously after the client hangs up */
    double streams = -1;
    for (int i = 0; i < 50 && (streams = metric(c, "nocturne_streams")) != 0; i++)
        usleep(100 * 1000);
    NC_CHECKF(streams == 0, "streams left: %g", streams);
    NC_CHECKF(metric(c, "nocturne_sessions") == 0, "sessions left");
    NC_CHECKF(metric(c, "nocturne_parked_requests") == 0, "parked requests left");
    NC_CHECKF(metric(c, "nocturne_ready") == 1, "still ready");
    curl_easy_cleanup(c);
    for (int si = 0; si < NSIZES; si++)
        for (int v = 0; v < NV; v++)
            free(g_png[si][v].px), free(g_jpeg[si][v].px), free(g_exr[si][v].d);
}

int main(void) {
    g_url = getenv("NOCTURNE_URL");
    g_pid = getenv("NOCTURNE_PID");
    curl_global_init(CURL_GLOBAL_DEFAULT);
    NC_RUN(test_concurrent_mix);
    curl_global_cleanup();
    return nc_test_finish();
}
