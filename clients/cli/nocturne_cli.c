/* nocturne_cli.c — command-line client of the nocturne HTTP API (libcurl, nothing else).
 *   nocturne-cli [--url URL] [--token T] frame   [name=value ...] -o FILE
 *   nocturne-cli ... capture [name=value ...] -o FILE.exr
 *   nocturne-cli ... session create [JSON] | get ID | patch ID JSON | delete ID | frame ID -o FILE
 *   nocturne-cli ... stream ID N -o DIR [name=value ...]   (saves N JPEG parts)
 *   nocturne-cli ... sweep focus|fstop START STOP N -o DIR [name=value ...]
 * URL defaults to $NOCTURNE_URL or http://127.0.0.1:8080, the token to $NOCTURNE_TOKEN.
 * Parameters are passed through as the query of API.md; the server validates them and its
 * problem+json answer is printed on failure (exit 1). */
#include <curl/curl.h>
#include <errno.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

typedef struct buf {
    char *data;
    size_t len, cap;
} buf;

static bool buf_add(buf *b, const void *p, size_t n) {
    if (b->len + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 4096;
        while (cap < b->len + n + 1) cap *= 2;
        char *d = realloc(b->data, cap);
        if (!d) return false;
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->len, p, n);
    b->len += n;
    b->data[b->len] = 0;
    return true;
}

typedef struct cli {
    const char *url;
    const char *token;
    CURL *curl;
} cli;

static size_t on_body(char *p, size_t sz, size_t n, void *user) {
    return buf_add(user, p, sz * n) ? sz * n : 0;
}

typedef struct hdrs {
    char etag[128], ctype[128], timing[2048];
} hdrs;

static void copy_header(const char *line, size_t n, const char *name, char *out, size_t cap) {
    size_t k = strlen(name);
    if (n <= k || strncasecmp(line, name, k)) return;
    const char *v = line + k;
    size_t vn = n - k;
    while (vn && (*v == ' ')) v++, vn--;
    while (vn && (v[vn - 1] == '\r' || v[vn - 1] == '\n')) vn--;
    if (vn >= cap) vn = cap - 1;
    memcpy(out, v, vn);
    out[vn] = 0;
}

static size_t on_header(char *p, size_t sz, size_t n, void *user) {
    hdrs *h = user;
    copy_header(p, sz * n, "ETag:", h->etag, sizeof h->etag);
    copy_header(p, sz * n, "Content-Type:", h->ctype, sizeof h->ctype);
    copy_header(p, sz * n, "Server-Timing:", h->timing, sizeof h->timing);
    return sz * n;
}

/* One request. Returns the HTTP status (0 on transport failure); body in *out. */
static long request(cli *c, const char *method, const char *path, const char *body,
                    const char *ctype, buf *out, hdrs *h) {
    char url[8192];
    snprintf(url, sizeof url, "%s%s", c->url, path);
    curl_easy_reset(c->curl);
    curl_easy_setopt(c->curl, CURLOPT_URL, url);
    curl_easy_setopt(c->curl, CURLOPT_CUSTOMREQUEST, method);
    curl_easy_setopt(c->curl, CURLOPT_WRITEFUNCTION, on_body);
    curl_easy_setopt(c->curl, CURLOPT_WRITEDATA, out);
    hdrs dummy;
    curl_easy_setopt(c->curl, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(c->curl, CURLOPT_HEADERDATA, h ? h : &dummy);
    memset(h ? h : &dummy, 0, sizeof dummy);
    struct curl_slist *hl = NULL;
    char auth[1024];
    if (c->token) {
        snprintf(auth, sizeof auth, "Authorization: Bearer %s", c->token);
        hl = curl_slist_append(hl, auth);
    }
    if (body) {
        char ct[160];
        snprintf(ct, sizeof ct, "Content-Type: %s", ctype ? ctype : "application/json");
        hl = curl_slist_append(hl, ct);
        curl_easy_setopt(c->curl, CURLOPT_POSTFIELDS, body);
        curl_easy_setopt(c->curl, CURLOPT_POSTFIELDSIZE, (long)strlen(body));
    }
    curl_easy_setopt(c->curl, CURLOPT_HTTPHEADER, hl);
    CURLcode rc = curl_easy_perform(c->curl);
    curl_slist_free_all(hl);
    long status = 0;
    if (rc == CURLE_OK) curl_easy_getinfo(c->curl, CURLINFO_RESPONSE_CODE, &status);
    else fprintf(stderr, "nocturne-cli: %s: %s\n", url, curl_easy_strerror(rc));
    return status;
}

static int fail_with(long status, const buf *b) {
    if (status) fprintf(stderr, "nocturne-cli: HTTP %ld\n%s\n", status, b->data ? b->data : "");
    return 1;
}

static int write_file(const char *path, const void *data, size_t n) {
    FILE *f = (!path || !strcmp(path, "-")) ? stdout : fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "nocturne-cli: %s: %s\n", path, strerror(errno));
        return 1;
    }
    size_t w = fwrite(data, 1, n, f);
    if (f != stdout) fclose(f);
    return w == n ? 0 : 1;
}

/* name=value args -> an escaped query string (extra appended as given). */
static void build_query(cli *c, int argc, char **argv, const char *extra, char *out, size_t cap) {
    size_t n = 0;
    out[0] = 0;
    for (int i = 0; i < argc; i++) {
        const char *eq = strchr(argv[i], '=');
        if (!eq) continue;
        char *k = curl_easy_escape(c->curl, argv[i], (int)(eq - argv[i]));
        char *v = curl_easy_escape(c->curl, eq + 1, 0);
        int w = snprintf(out + n, cap - n, "%s%s=%s", n ? "&" : "", k ? k : "", v ? v : "");
        curl_free(k);
        curl_free(v);
        if (w < 0 || (size_t)w >= cap - n) break;
        n += (size_t)w;
    }
    if (extra && *extra) snprintf(out + n, cap - n, "%s%s", n ? "&" : "", extra);
}

static bool has_param(int argc, char **argv, const char *name) {
    size_t k = strlen(name);
    for (int i = 0; i < argc; i++)
        if (!strncmp(argv[i], name, k) && argv[i][k] == '=') return true;
    return false;
}

static const char *suffix_format(const char *path) {
    const char *dot = path ? strrchr(path, '.') : NULL;
    if (!dot) return NULL;
    if (!strcasecmp(dot, ".png")) return "format=png";
    if (!strcasecmp(dot, ".jpg") || !strcasecmp(dot, ".jpeg")) return "format=jpeg";
    if (!strcasecmp(dot, ".exr")) return "format=exr";
    return NULL;
}

static int cmd_frame(cli *c, int argc, char **argv, const char *out, bool capture) {
    char q[8192];
    const char *extra = capture && !has_param(argc, argv, "format") ? "format=exr"
                        : !has_param(argc, argv, "format")          ? suffix_format(out)
                                                                    : NULL;
    build_query(c, argc, argv, extra, q, sizeof q);
    char path[8300];
    snprintf(path, sizeof path, "/v1/frame%s%s", *q ? "?" : "", q);
    buf b = {0};
    hdrs h;
    long st = request(c, "GET", path, NULL, NULL, &b, &h);
    int rc = st == 200 ? write_file(out, b.data, b.len) : fail_with(st, &b);
    if (st == 200)
        fprintf(stderr, "%s: %zu bytes %s; %s\n", out ? out : "-", b.len, h.ctype, h.timing);
    free(b.data);
    return rc;
}

static int cmd_session(cli *c, int argc, char **argv, const char *out) {
    if (argc < 1) return 2;
    buf b = {0};
    long st = 0, want = 200;
    char path[512];
    const char *sub = argv[0];
    if (!strcmp(sub, "create")) {
        st = request(c, "POST", "/v1/sessions", argc > 1 ? argv[1] : "{}", "application/json", &b,
                     NULL);
        want = 201;
    } else if (argc >= 2 && !strcmp(sub, "get")) {
        snprintf(path, sizeof path, "/v1/sessions/%s", argv[1]);
        st = request(c, "GET", path, NULL, NULL, &b, NULL);
    } else if (argc >= 3 && !strcmp(sub, "patch")) {
        snprintf(path, sizeof path, "/v1/sessions/%s", argv[1]);
        st = request(c, "PATCH", path, argv[2], "application/merge-patch+json", &b, NULL);
    } else if (argc >= 2 && !strcmp(sub, "delete")) {
        snprintf(path, sizeof path, "/v1/sessions/%s", argv[1]);
        st = request(c, "DELETE", path, NULL, NULL, &b, NULL);
        want = 204;
    } else if (argc >= 2 && !strcmp(sub, "frame")) {
        char q[4096];
        build_query(c, argc - 2, argv + 2,
                    !has_param(argc - 2, argv + 2, "format") ? suffix_format(out) : NULL, q,
                    sizeof q);
        snprintf(path, sizeof path, "/v1/sessions/%s/frame%s%.400s", argv[1], *q ? "?" : "", q);
        st = request(c, "GET", path, NULL, NULL, &b, NULL);
        int rc = st == 200 ? write_file(out, b.data, b.len) : fail_with(st, &b);
        free(b.data);
        return rc;
    } else {
        return 2;
    }
    int rc = 0;
    if (st != want) rc = fail_with(st, &b);
    else if (b.len) printf("%s\n", b.data);
    free(b.data);
    return rc;
}

/* ---- stream: split multipart/x-mixed-replace by its delimiter ---- */

typedef struct stream_state {
    buf b;
    const char *dir;
    int want, got;
    bool started;
    int error;
} stream_state;

static const char DELIM[] = "\r\n--nocturneframe";

static char *mem_find(char *hay, size_t n, const char *needle, size_t k) {
    if (n < k) return NULL;
    for (size_t i = 0; i + k <= n; i++)
        if (hay[i] == needle[0] && !memcmp(hay + i, needle, k)) return hay + i;
    return NULL;
}

static size_t on_stream(char *p, size_t sz, size_t n, void *user) {
    stream_state *s = user;
    if (!buf_add(&s->b, p, sz * n)) return 0;
    for (;;) {
        if (!s->started) { /* the body opens with a delimiter line without the leading CRLF */
            char *d = mem_find(s->b.data, s->b.len, DELIM + 2, sizeof DELIM - 3);
            if (!d) break;
            buf nb = {0};
            if (!buf_add(&nb, "\r\n", 2) || !buf_add(&nb, d, s->b.len - (size_t)(d - s->b.data))) {
                free(nb.data);
                return 0;
            }
            free(s->b.data);
            s->b = nb; /* now every part starts with DELIM */
            s->started = true;
        }
        /* s->b starts with DELIM; headers end at CRLFCRLF; data ends at the next DELIM */
        char *hend = mem_find(s->b.data, s->b.len, "\r\n\r\n", 4);
        if (!hend) break;
        char *data = hend + 4;
        size_t rest = s->b.len - (size_t)(data - s->b.data);
        char *next = mem_find(data, rest, DELIM, sizeof DELIM - 1);
        if (!next) break;
        char name[1024];
        snprintf(name, sizeof name, "%s/part_%04d.jpg", s->dir, s->got + 1);
        if (write_file(name, data, (size_t)(next - data))) {
            s->error = 1;
            return 0;
        }
        s->got++;
        size_t off = (size_t)(next - s->b.data);
        memmove(s->b.data, next, s->b.len - off);
        s->b.len -= off;
        if (s->got >= s->want) return 0; /* enough: abort the transfer */
    }
    return sz * n;
}

static int cmd_stream(cli *c, int argc, char **argv, const char *dir) {
    if (argc < 2 || !dir) return 2;
    int want = atoi(argv[1]);
    if (want < 1) return 2;
    mkdir(dir, 0777);
    char q[4096], url[8192];
    build_query(c, argc - 2, argv + 2, NULL, q, sizeof q);
    snprintf(url, sizeof url, "%s/v1/sessions/%s/stream%s%s", c->url, argv[0], *q ? "?" : "", q);
    stream_state s = {.dir = dir, .want = want};
    curl_easy_reset(c->curl);
    curl_easy_setopt(c->curl, CURLOPT_URL, url);
    curl_easy_setopt(c->curl, CURLOPT_WRITEFUNCTION, on_stream);
    curl_easy_setopt(c->curl, CURLOPT_WRITEDATA, &s);
    curl_easy_setopt(c->curl, CURLOPT_FAILONERROR, 1L);
    struct curl_slist *hl = NULL;
    char auth[1024];
    if (c->token) {
        snprintf(auth, sizeof auth, "Authorization: Bearer %s", c->token);
        hl = curl_slist_append(hl, auth);
    }
    curl_easy_setopt(c->curl, CURLOPT_HTTPHEADER, hl);
    CURLcode rc = curl_easy_perform(c->curl);
    curl_slist_free_all(hl);
    free(s.b.data);
    if (s.got >= want && !s.error) {
        fprintf(stderr, "%d parts saved in %s\n", s.got, dir);
        return 0;
    }
    fprintf(stderr, "nocturne-cli: stream: %d of %d parts (%s)\n", s.got, want,
            curl_easy_strerror(rc));
    return 1;
}

static int cmd_sweep(cli *c, int argc, char **argv, const char *dir) {
    if (argc < 4 || !dir || (strcmp(argv[0], "focus") && strcmp(argv[0], "fstop"))) return 2;
    double a = atof(argv[1]), b = atof(argv[2]);
    int n = atoi(argv[3]);
    if (n < 1) return 2;
    mkdir(dir, 0777);
    const char *fmt = "png";
    for (int i = 4; i < argc; i++)
        if (!strncmp(argv[i], "format=", 7)) fmt = argv[i] + 7;
    for (int i = 0; i < n; i++) {
        double v = n == 1 ? a : a + (b - a) * i / (n - 1);
        char q[8192], extra[64], path[8400];
        snprintf(extra, sizeof extra, "%s=%.6g%s", argv[0], v,
                 has_param(argc - 4, argv + 4, "format") ? "" : "&format=png");
        build_query(c, argc - 4, argv + 4, extra, q, sizeof q);
        snprintf(path, sizeof path, "/v1/frame?%s", q);
        buf body = {0};
        long st = request(c, "GET", path, NULL, NULL, &body, NULL);
        if (st != 200) {
            int rc = fail_with(st, &body);
            free(body.data);
            return rc;
        }
        char name[1024];
        snprintf(name, sizeof name, "%s/%s_%03d_%.6g.%s", dir, argv[0], i, v,
                 !strcmp(fmt, "jpeg") ? "jpg" : fmt);
        int rc = write_file(name, body.data, body.len);
        free(body.data);
        if (rc) return rc;
        printf("%s\n", name);
    }
    return 0;
}

static void usage(FILE *f) {
    fprintf(f,
            "usage: nocturne-cli [--url URL] [--token T] VERB ...\n"
            "  frame   [name=value ...] -o FILE\n"
            "  capture [name=value ...] -o FILE.exr\n"
            "  session create [JSON] | get ID | patch ID JSON | delete ID | frame ID -o FILE "
            "[name=value ...]\n"
            "  stream  ID N -o DIR [name=value ...]\n"
            "  sweep   focus|fstop START STOP N -o DIR [name=value ...]\n"
            "URL defaults to $NOCTURNE_URL or http://127.0.0.1:8080; token to $NOCTURNE_TOKEN.\n");
}

int main(int argc, char **argv) {
    cli c = {.url = getenv("NOCTURNE_URL"), .token = getenv("NOCTURNE_TOKEN")};
    if (!c.url) c.url = "http://127.0.0.1:8080";
    if (c.token && !*c.token) c.token = NULL;
    char *args[256];
    int nargs = 0;
    const char *out = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--url") && i + 1 < argc) c.url = argv[++i];
        else if (!strcmp(argv[i], "--token") && i + 1 < argc) c.token = argv[++i];
        else if (!strcmp(argv[i], "-o") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            usage(stdout);
            return 0;
        } else if (nargs < 256) args[nargs++] = argv[i];
    }
    if (nargs < 1) {
        usage(stderr);
        return 2;
    }
    curl_global_init(CURL_GLOBAL_DEFAULT);
    c.curl = curl_easy_init();
    if (!c.curl) return 1;
    const char *verb = args[0];
    int rc;
    if (!strcmp(verb, "frame")) rc = cmd_frame(&c, nargs - 1, args + 1, out, false);
    else if (!strcmp(verb, "capture")) rc = cmd_frame(&c, nargs - 1, args + 1, out, true);
    else if (!strcmp(verb, "session")) rc = cmd_session(&c, nargs - 1, args + 1, out);
    else if (!strcmp(verb, "stream")) rc = cmd_stream(&c, nargs - 1, args + 1, out);
    else if (!strcmp(verb, "sweep")) rc = cmd_sweep(&c, nargs - 1, args + 1, out);
    else rc = 2;
    if (rc == 2) usage(stderr);
    curl_easy_cleanup(c.curl);
    curl_global_cleanup();
    return rc;
}
