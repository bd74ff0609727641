/* srv_http.c — the libmicrohttpd adapter: daemon setup (thread pool, suspend/resume, connection
 * limit and timeout), the three-phase access handler (set up, swallow the body under a 64 KiB
 * cap, answer), parking requests that wait for the render queue, and the headers every answer
 * carries (request id, CORS). Routing and the endpoints live in srv_router.c. */
#include <arpa/inet.h>
#include <ctype.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "srv.h"

void srv_log(srv_ctx *ctx, rn_log_level lvl, const char *rid, const char *fmt, ...) {
    static const char *const names[] = {"debug", "info", "warn", "error"};
    char raw[1024], msg[4 * sizeof raw];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(raw, sizeof raw, fmt, ap);
    va_end(ap);
    /* Every byte outside printable ASCII is written as \xNN: a request target or header carrying
     * CR, LF, ESC or backspace must not forge a log line or drive a terminal (one line per
     * call). */
    size_t o = 0;
    for (const unsigned char *c = (const unsigned char *)raw; *c; c++) {
        if (*c < 0x20 || *c >= 0x7f) o += (size_t)snprintf(msg + o, sizeof msg - o, "\\x%02x", *c);
        else msg[o++] = (char)*c;
    }
    msg[o] = 0;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    char when[32];
    strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S", &tm);
    pthread_mutex_lock(&ctx->log_mu);
    fprintf(stderr, "%s.%03ldZ %-5s [%s] %s\n", when, ts.tv_nsec / 1000000L,
            names[lvl < 4 ? lvl : 3], rid ? rid : "-", msg);
    fflush(stderr);
    pthread_mutex_unlock(&ctx->log_mu);
}

const char *srv_header(srv_req *rq, const char *name) {
    return MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, name);
}

bool srv_content_type_is(srv_req *rq, const char *mime) {
    const char *ct = srv_header(rq, MHD_HTTP_HEADER_CONTENT_TYPE);
    if (!ct) return false;
    while (*ct == ' ') ct++;
    size_t n = strlen(mime);
    if (strncasecmp(ct, mime, n)) return false;
    char c = ct[n];
    return c == 0 || c == ';' || c == ' ';
}

/* Origin check against the --allow-origin list (comma separated, "*" = any). */
static bool origin_allowed(const srv_ctx *ctx, const char *origin) {
    const char *list = ctx->cfg.allow_origin;
    if (!list || !origin) return false;
    size_t on = strlen(origin);
    const char *p = list;
    while (*p) {
        const char *e = strchr(p, ',');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        while (n && *p == ' ') p++, n--;
        while (n && p[n - 1] == ' ') n--;
        if ((n == 1 && *p == '*') || (n == on && !strncmp(p, origin, n))) return true;
        if (!e) break;
        p = e + 1;
    }
    return false;
}

static void add_common_headers(srv_req *rq, struct MHD_Response *resp) {
    MHD_add_response_header(resp, "X-Request-Id", rq->rid);
    const char *origin = srv_header(rq, "Origin");
    if (origin_allowed(rq->ctx, origin)) {
        MHD_add_response_header(resp, "Access-Control-Allow-Origin", origin);
        MHD_add_response_header(resp, "Vary", "Origin");
        MHD_add_response_header(
            resp, "Access-Control-Expose-Headers",
            "ETag, Server-Timing, X-Nocturne-Device, X-Nocturne-Effects-Missing, X-Request-Id, "
            "Location, Retry-After");
        if (!strcmp(rq->method, "OPTIONS")) {
            MHD_add_response_header(resp, "Access-Control-Allow-Methods",
                                    "GET, POST, PATCH, DELETE, OPTIONS");
            MHD_add_response_header(resp, "Access-Control-Allow-Headers",
                                    "Authorization, Content-Type, If-None-Match, Accept");
            MHD_add_response_header(resp, "Access-Control-Max-Age", "600");
        }
    }
}

MHD_RESULT_ srv_answer(srv_req *rq, int status, struct MHD_Response *resp) {
    if (!resp) return MHD_NO;
    add_common_headers(rq, resp);
    rq->status = status;
    rq->phase = 3;
    MHD_RESULT_ r = MHD_queue_response(rq->conn, (unsigned)status, resp);
    MHD_destroy_response(resp);
    return r;
}

MHD_RESULT_ srv_answer_bytes(srv_req *rq, int status, const char *ctype, const void *data,
                             size_t len) {
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(len, (void *)data, MHD_RESPMEM_MUST_COPY);
    if (!resp) return MHD_NO;
    if (ctype) MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, ctype);
    return srv_answer(rq, status, resp);
}

struct MHD_Response *srv_problem_response(const api_errors *e, const char *instance,
                                          const char *rid) {
    char *body = api_problem_json(e, instance, rid);
    if (!body) return NULL;
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(body), body, MHD_RESPMEM_MUST_FREE);
    if (!resp) {
        free(body);
        return NULL;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, "application/problem+json");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    return resp;
}

MHD_RESULT_ srv_answer_problem(srv_req *rq, const api_errors *e, const char *allow,
                               int retry_after) {
    struct MHD_Response *resp = srv_problem_response(e, rq->path, rq->rid);
    if (!resp) return MHD_NO;
    if (allow) MHD_add_response_header(resp, MHD_HTTP_HEADER_ALLOW, allow);
    if (retry_after > 0) {
        char ra[16];
        snprintf(ra, sizeof ra, "%d", retry_after);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_RETRY_AFTER, ra);
    }
    if (e->status == 401) MHD_add_response_header(resp, MHD_HTTP_HEADER_WWW_AUTHENTICATE, "Bearer");
    if (e->status >= 500 || e->status == 429)
        srv_log(rq->ctx, e->status == 500 ? RN_LOG_ERROR : RN_LOG_WARN, rq->rid, "%d %s: %s",
                e->status, e->title, e->detail);
    return srv_answer(rq, e->status, resp);
}

MHD_RESULT_ srv_answer_error(srv_req *rq, int status, const char *title, const char *param,
                             const char *reason) {
    api_errors e;
    api_errors_clear(&e);
    e.status = status;
    snprintf(e.title, sizeof e.title, "%s", title);
    snprintf(e.detail, sizeof e.detail, "%s%s%s", param ? param : "", param ? ": " : "",
             reason ? reason : title);
    if (param) {
        snprintf(e.params[0].name, sizeof e.params[0].name, "%s", param);
        snprintf(e.params[0].reason, sizeof e.params[0].reason, "%s", reason ? reason : title);
        e.count = 1;
    }
    return srv_answer_problem(rq, &e, NULL, status == 429 || status == 503 ? 1 : 0);
}

void srv_req_park(srv_req *rq) {
    rq->phase = 2;
    atomic_fetch_add(&rq->ctx->suspended, 1);
    MHD_suspend_connection(rq->conn);
}

void srv_req_finish(srv_req *rq, int status, struct MHD_Response *resp) {
    struct MHD_Connection *conn = rq->conn;
    srv_ctx *ctx = rq->ctx;
    pthread_mutex_lock(&rq->mu);
    rq->pending = resp;
    rq->pending_status = status;
    pthread_mutex_unlock(&rq->mu);
    /* After this call the connection may complete and free rq at once. */
    MHD_resume_connection(conn);
    atomic_fetch_sub(&ctx->suspended, 1);
}

static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* A control byte in the target, raw or percent-encoded (%00-%1F, %7F). MHD decodes the path into
 * a C string, so an encoded NUL would silently cut "/livez%00xyz" to "/livez": refuse them all. */
static bool target_has_control(const char *t) {
    for (const char *c = t; *c; c++) {
        unsigned char b = (unsigned char)*c;
        if (b <= 0x20 || b == 0x7f) return true;
        if (b == '%' && hexval(c[1]) >= 0 && hexval(c[2]) >= 0) {
            int v = hexval(c[1]) * 16 + hexval(c[2]);
            if (v < 0x20 || v == 0x7f) return true;
        }
    }
    return false;
}

/* Does the raw query key k[0..n) decode to "token"? (MHD decodes keys, so %74oken is token.) */
static bool key_is_token(const char *k, size_t n) {
    static const char want[] = "token";
    size_t j = 0;
    for (size_t i = 0; i < n; j++) {
        int c = (unsigned char)k[i];
        if (c == '%' && i + 2 < n && hexval(k[i + 1]) >= 0 && hexval(k[i + 2]) >= 0) {
            c = hexval(k[i + 1]) * 16 + hexval(k[i + 2]);
            i += 3;
        } else {
            i++;
        }
        if (j >= sizeof want - 1 || c != want[j]) return false;
    }
    return j == sizeof want - 1;
}

/* The target for the log: the value of every `token` query parameter replaced by REDACTED, so
 * the viewer's `/?token=` link does not write the secret to the log. NULL on allocation failure
 * (the log then shows the path only). */
static char *redact_token(const char *uri, const char *q) {
    size_t len = strlen(uri);
    char *out = malloc(len + 16 * (len / 6 + 1) + 1);
    if (!out) return NULL;
    size_t o = q ? (size_t)(q - uri) + 1 : len;
    memcpy(out, uri, o);
    if (q) {
        const char *p = q + 1;
        while (1) {
            const char *amp = strchr(p, '&');
            size_t n = amp ? (size_t)(amp - p) : strlen(p);
            const char *eq = memchr(p, '=', n);
            size_t kn = eq ? (size_t)(eq - p) : n;
            memcpy(out + o, p, kn);
            o += kn;
            if (key_is_token(p, kn)) {
                memcpy(out + o, "=REDACTED", 9);
                o += 9;
            } else {
                memcpy(out + o, p + kn, n - kn);
                o += n - kn;
            }
            if (!amp) break;
            out[o++] = '&';
            p = amp + 1;
        }
    }
    out[o] = 0;
    return out;
}

/* ---- the connection budget ----
 * MHD's idle timeout is reset by every byte, so a client trickling one header byte every few
 * seconds holds a connection forever; 256 of them lock everyone out. The registry below (one
 * entry per connection, from MHD's connection notifications) gives each request head a deadline
 * (--head-timeout, from the connection's start or the previous answer's end: an idle keep-alive
 * connection waits for its next head under the same deadline), caps the connections one address
 * holds (--max-connections-per-ip) and, when the pool is full, makes room for a newcomer by
 * closing the oldest connection still waiting for its head: so /livez, /readyz and small frames
 * get in while the pool is full of slow heads. MHD's own limit is set above --max-connections
 * (the headroom) because at its limit MHD stops accepting and this policy never runs. A
 * connection is closed with shutdown(): MHD then sees end of file on its own thread and cleans
 * up; the entry leaves the list (under the lock) before MHD closes the descriptor, so the
 * descriptor shut down is always the connection's own. */
typedef struct srv_conn {
    int fd;
    struct sockaddr_storage addr;
    double t_head; /* when the wait for the current head began */
    bool in_head;  /* waiting for (or receiving) a request head */
    bool evicted;  /* shut down, not yet closed by MHD */
    struct srv_conn *prev, *next;
} srv_conn;

struct srv_conns {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    srv_conn *list;
    bool stop;
    bool reaper_started;
    pthread_t reaper;
};

static bool same_addr(const struct sockaddr_storage *a, const struct sockaddr *b) {
    if (a->ss_family != b->sa_family) return false;
    if (b->sa_family == AF_INET)
        return ((const struct sockaddr_in *)a)->sin_addr.s_addr ==
               ((const struct sockaddr_in *)b)->sin_addr.s_addr;
    if (b->sa_family == AF_INET6)
        return !memcmp(&((const struct sockaddr_in6 *)a)->sin6_addr,
                       &((const struct sockaddr_in6 *)b)->sin6_addr, sizeof(struct in6_addr));
    return false;
}

static void evict(srv_conn *c) {
    c->evicted = true;
    shutdown(c->fd, SHUT_RDWR);
}

/* Accept policy: room for the newcomer or MHD_NO. Runs on an MHD thread before the accept. */
static MHD_RESULT_ accept_cb(void *cls, const struct sockaddr *addr, socklen_t addrlen) {
    (void)addrlen;
    srv_ctx *ctx = cls;
    srv_conns *cs = ctx->conns;
    pthread_mutex_lock(&cs->mu);
    int total = 0, mine = 0;
    srv_conn *oldest = NULL, *oldest_mine = NULL;
    for (srv_conn *c = cs->list; c; c = c->next) {
        if (c->evicted) continue;
        bool m = same_addr(&c->addr, addr);
        total++;
        mine += m;
        if (!c->in_head) continue;
        if (!oldest || c->t_head < oldest->t_head) oldest = c;
        if (m && (!oldest_mine || c->t_head < oldest_mine->t_head)) oldest_mine = c;
    }
    bool ok = true;
    if (ctx->cfg.max_per_ip > 0 && mine >= ctx->cfg.max_per_ip) {
        if (oldest_mine) {
            if (oldest == oldest_mine) oldest = NULL;
            evict(oldest_mine);
            total--;
        } else {
            ok = false;
        }
    }
    if (ok && total >= ctx->cfg.max_connections) {
        if (oldest) evict(oldest);
        else ok = false;
    }
    pthread_mutex_unlock(&cs->mu);
    if (!ok) srv_log(ctx, RN_LOG_WARN, NULL, "connection refused: the connection budget is spent");
    return ok ? MHD_YES : MHD_NO;
}

static void notify_conn_cb(void *cls, struct MHD_Connection *conn, void **socket_context,
                           enum MHD_ConnectionNotificationCode toe) {
    srv_ctx *ctx = cls;
    srv_conns *cs = ctx->conns;
    if (toe == MHD_CONNECTION_NOTIFY_STARTED) {
        srv_conn *c = calloc(1, sizeof *c);
        if (!c) return; /* not tracked: only its deadline is lost */
        const union MHD_ConnectionInfo *fd =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CONNECTION_FD);
        const union MHD_ConnectionInfo *ad =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
        c->fd = fd ? fd->connect_fd : -1;
        if (ad && ad->client_addr) {
            socklen_t n = ad->client_addr->sa_family == AF_INET6 ? sizeof(struct sockaddr_in6)
                                                                 : sizeof(struct sockaddr_in);
            memcpy(&c->addr, ad->client_addr, n);
        }
        c->t_head = srv_now_ms();
        c->in_head = c->fd >= 0;
        pthread_mutex_lock(&cs->mu);
        c->next = cs->list;
        if (cs->list) cs->list->prev = c;
        cs->list = c;
        pthread_mutex_unlock(&cs->mu);
        *socket_context = c;
    } else if (toe == MHD_CONNECTION_NOTIFY_CLOSED && *socket_context) {
        srv_conn *c = *socket_context;
        pthread_mutex_lock(&cs->mu);
        if (c->prev) c->prev->next = c->next;
        else cs->list = c->next;
        if (c->next) c->next->prev = c->prev;
        pthread_mutex_unlock(&cs->mu);
        free(c);
        *socket_context = NULL;
    }
}

/* in_head for conn: false once its head is complete, true again once its answer is sent. */
static void conn_set_head(srv_ctx *ctx, struct MHD_Connection *conn, bool in_head) {
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    srv_conn *c = ci ? ci->socket_context : NULL;
    if (!c) return;
    pthread_mutex_lock(&ctx->conns->mu);
    c->in_head = in_head;
    c->t_head = srv_now_ms();
    pthread_mutex_unlock(&ctx->conns->mu);
}

static void *reaper_main(void *arg) {
    srv_ctx *ctx = arg;
    srv_conns *cs = ctx->conns;
    pthread_mutex_lock(&cs->mu);
    while (!cs->stop) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_sec += 1;
        pthread_cond_timedwait(&cs->cv, &cs->mu, &ts);
        double now = srv_now_ms(), limit = ctx->cfg.head_timeout_s * 1000.0;
        int n = 0;
        for (srv_conn *c = cs->list; c; c = c->next)
            if (c->in_head && !c->evicted && now - c->t_head > limit) evict(c), n++;
        if (n) {
            pthread_mutex_unlock(&cs->mu);
            srv_log(ctx, RN_LOG_INFO, NULL, "closed %d connection(s) past the %d s head deadline",
                    n, ctx->cfg.head_timeout_s);
            pthread_mutex_lock(&cs->mu);
        }
    }
    pthread_mutex_unlock(&cs->mu);
    return NULL;
}

/* URI log callback: the first thing MHD tells us about a request, and the only place the raw
 * query string (with duplicates and original encoding) is available. */
static void *uri_log_cb(void *cls, const char *uri, struct MHD_Connection *conn) {
    srv_ctx *ctx = cls;
    srv_req *rq = calloc(1, sizeof *rq);
    if (!rq) return NULL;
    rq->ctx = ctx;
    rq->conn = conn;
    rq->uri = strdup(uri ? uri : "/");
    if (!rq->uri) {
        free(rq);
        return NULL;
    }
    char *q = strchr(rq->uri, '?');
    rq->query = q ? q + 1 : "";
    rq->query_len = strlen(rq->query);
    rq->bad_target = target_has_control(rq->uri);
    rq->log_uri = redact_token(rq->uri, q);
    uint64_t n = atomic_fetch_add(&ctx->next_rid, 1);
    snprintf(rq->rid, sizeof rq->rid, "%04x-%06llx", ctx->rid_prefix & 0xffffu,
             (unsigned long long)n);
    rq->t_start = srv_now_ms();
    rq->route = "unknown";
    pthread_mutex_init(&rq->mu, NULL);
    return rq;
}

static void completed_cb(void *cls, struct MHD_Connection *conn, void **con_cls,
                         enum MHD_RequestTerminationCode toe) {
    srv_ctx *ctx = cls;
    srv_req *rq = *con_cls;
    if (!rq) return;
    conn_set_head(ctx, conn, true); /* an idle keep-alive waits for its next head on a deadline */
    double ms = srv_now_ms() - rq->t_start;
    if (rq->status) {
        srv_log(ctx, RN_LOG_INFO, rq->rid, "%s %.400s -> %d %.1f ms%s",
                rq->method ? rq->method : "?", rq->log_uri ? rq->log_uri : "(target)", rq->status,
                ms, toe == MHD_REQUEST_TERMINATED_COMPLETED_OK ? "" : " (aborted)");
        srv_metrics_http(ctx->metrics, rq->route, rq->status);
    } else if (toe != MHD_REQUEST_TERMINATED_COMPLETED_OK) {
        srv_log(ctx, RN_LOG_INFO, rq->rid, "%s %.400s aborted before an answer (%d)",
                rq->method ? rq->method : "?", rq->log_uri ? rq->log_uri : "(target)", (int)toe);
    }
    if (rq->pending) MHD_destroy_response(rq->pending);
    pthread_mutex_destroy(&rq->mu);
    free(rq->body);
    free(rq->uri);
    free(rq->log_uri);
    free(rq);
    *con_cls = NULL;
}

/* RFC 9110 tchar: what a header name may hold. MHD 0.9.75 keeps a space before the colon in the
 * name ("Host :") and its strict mode does not refuse that, so the check is here. */
static bool is_tchar(unsigned char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c && strchr("!#$%&'*+-.^_`|~", c));
}

static MHD_RESULT_ header_check(void *cls, enum MHD_ValueKind kind, const char *key,
                                const char *value) {
    (void)kind;
    int *bad = cls;
    if (!key || !*key) *bad = 1;
    for (const char *k = key; k && *k; k++)
        if (!is_tchar((unsigned char)*k)) *bad = 1;
#if MHD_VERSION <= 0x00097500
    /* obs-fold: MHD 0.9.75 appends a folded line to the header's *name* ("X-A: b\r\n c" gives
     * name "X-Ac", value "b"), copying the name out of the read buffer to grow it. An unfolded
     * field's name and value stay where they arrived: name, NUL (the colon), optional spaces or
     * tabs, value. A name elsewhere is a folded field. */
    if (key && value && !*bad) {
        uintptr_t k = (uintptr_t)key, v = (uintptr_t)value, kend = k + strlen(key) + 1;
        bool adjacent = v >= kend && v - kend <= 256;
        for (uintptr_t a = kend; adjacent && a < v; a++)
            if (*(const char *)a != ' ' && *(const char *)a != '\t') adjacent = false;
        if (!adjacent) *bad = 1;
    }
#endif
    /* obs-fold and stray CR/LF: MHD joins a folded line into the value or name; a value with a
     * control byte other than HTAB is not one a strict parser keeps */
    for (const char *v = value; v && *v; v++)
        if (((unsigned char)*v < 0x20 && *v != '\t') || *v == 0x7f) *bad = 1;
    return *bad ? MHD_NO : MHD_YES;
}

/* Limits MHD would answer itself with an HTML page (its memory pool is raised above them in
 * srv_http_start so that these come here and answer problem+json instead). */
#define SRV_TARGET_MAX 8192
#define SRV_HEAD_MAX 16384

/* 0, or the status a request head earns before any routing: 400 control bytes in the target or
 * a malformed header field, 414 a target over SRV_TARGET_MAX, 431 a head over SRV_HEAD_MAX. */
static int head_problem(srv_req *rq, const char *version) {
    if (rq->bad_target) return 400;
    /* HTTP/1.1 needs Host (RFC 9112 3.2). Checked here, not by MHD's strict mode, whose error
     * answer for it MHD 0.9.75 sends twice. */
    if (version && !strcmp(version, "HTTP/1.1") && !srv_header(rq, MHD_HTTP_HEADER_HOST)) {
        rq->no_host = true;
        return 400;
    }
    if (strlen(rq->uri) > SRV_TARGET_MAX) return 414;
    const union MHD_ConnectionInfo *hs =
        MHD_get_connection_info(rq->conn, MHD_CONNECTION_INFO_REQUEST_HEADER_SIZE);
    if (hs && hs->header_size > SRV_HEAD_MAX) return 431;
    int bad = 0;
    MHD_get_connection_values(rq->conn, MHD_HEADER_KIND, header_check, &bad);
    return bad ? 400 : 0;
}

static MHD_RESULT_ answer_head_problem(srv_req *rq) {
    rq->route = "head";
    switch (rq->head_problem) {
    case 414:
        return srv_answer_error(rq, 414, "URI too long", "target",
                                "the request target exceeds 8192 bytes");
    case 431:
        return srv_answer_error(rq, 431, "Request header fields too large", "headers",
                                "the request head exceeds 16384 bytes");
    default:
        if (rq->bad_target)
            return srv_answer_error(rq, 400, "Invalid request target", "target",
                                    "control byte (raw or %00-%1F, %7F) or space in the target");
        if (rq->no_host)
            return srv_answer_error(rq, 400, "Missing Host header", "Host",
                                    "an HTTP/1.1 request must carry Host");
        return srv_answer_error(rq, 400, "Malformed header field", "headers",
                                "a header name that is not a token (space before the colon?), "
                                "or a control byte or folded line in a value");
    }
}

static MHD_RESULT_ access_cb(void *cls, struct MHD_Connection *conn, const char *url,
                             const char *method, const char *version, const char *upload_data,
                             size_t *upload_data_size, void **con_cls) {
    (void)cls;
    srv_req *rq = *con_cls;
    if (!rq) return MHD_NO; /* allocation failed in the URI callback: drop the connection */
    if (rq->phase == 0) {
        rq->method = method;
        rq->path = url;
        rq->phase = 1;
        conn_set_head(rq->ctx, conn, false);
        /* What MHD 0.9.75 refuses before this call (an unsupported version, a malformed or
         * too large Content-Length, later a bad chunk) it answers itself in HTML, and this
         * handler is never called: no hook lets those answers be problem+json. For a bad
         * Content-Length it even serialises its answer twice (a doubled status line: its
         * HEADERS_RECEIVED step overwrites the state its error path set, so the answer is built
         * again); Host is checked here (head_problem) so that its strict mode's Host check,
         * which takes the same path, stays off. */
        rq->head_problem = head_problem(rq, version);
        const char *cl =
            MHD_lookup_connection_value(conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
        if (cl && strtoull(cl, NULL, 10) > API_BODY_MAX) rq->body_too_large = true;
        return MHD_YES;
    }
    if (rq->phase == 1 && *upload_data_size) {
        size_t n = *upload_data_size;
        if (!rq->body_too_large && rq->body_len + n > API_BODY_MAX) {
            rq->body_too_large = true;
            free(rq->body);
            rq->body = NULL;
            rq->body_len = rq->body_cap = 0;
        }
        if (!rq->body_too_large) {
            if (rq->body_len + n + 1 > rq->body_cap) {
                size_t cap = rq->body_cap ? rq->body_cap : 1024;
                while (cap < rq->body_len + n + 1) cap *= 2;
                char *nb = realloc(rq->body, cap);
                if (!nb) return MHD_NO;
                rq->body = nb;
                rq->body_cap = cap;
            }
            memcpy(rq->body + rq->body_len, upload_data, n);
            rq->body_len += n;
            rq->body[rq->body_len] = 0;
        }
        *upload_data_size = 0; /* swallowed, kept or not */
        return MHD_YES;
    }
    if (rq->phase == 1) {
        if (rq->head_problem) return answer_head_problem(rq);
        if (rq->body_too_large) {
            rq->route = "body";
            return srv_answer_error(rq, 413, "Request body too large", "body",
                                    "the request body exceeds 65536 bytes");
        }
        return srv_route(rq);
    }
    if (rq->phase == 2) { /* resumed by a worker */
        pthread_mutex_lock(&rq->mu);
        struct MHD_Response *resp = rq->pending;
        int status = rq->pending_status;
        rq->pending = NULL;
        pthread_mutex_unlock(&rq->mu);
        if (!resp)
            return srv_answer_error(rq, 500, "Internal error", NULL, "resumed without an answer");
        return srv_answer(rq, status, resp);
    }
    return MHD_YES; /* answered already; MHD is sending */
}

static void mhd_log(void *cls, const char *fmt, va_list ap) {
    srv_ctx *ctx = cls;
    char msg[512];
    vsnprintf(msg, sizeof msg, fmt, ap);
    size_t n = strlen(msg);
    while (n && (msg[n - 1] == '\n' || msg[n - 1] == '\r')) msg[--n] = 0;
    srv_log(ctx, RN_LOG_WARN, "mhd", "%s", msg);
}

int srv_http_start(srv_ctx *ctx) {
    struct sockaddr_storage ss;
    memset(&ss, 0, sizeof ss);
    unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_AUTO | MHD_ALLOW_SUSPEND_RESUME |
                     MHD_USE_ERROR_LOG;
    const char *addr = ctx->cfg.listen ? ctx->cfg.listen : "127.0.0.1";
    struct sockaddr_in *a4 = (struct sockaddr_in *)&ss;
    struct sockaddr_in6 *a6 = (struct sockaddr_in6 *)&ss;
    if (inet_pton(AF_INET, addr, &a4->sin_addr) == 1) {
        a4->sin_family = AF_INET;
        a4->sin_port = htons((uint16_t)ctx->cfg.port);
    } else if (inet_pton(AF_INET6, addr, &a6->sin6_addr) == 1) {
        a6->sin6_family = AF_INET6;
        a6->sin6_port = htons((uint16_t)ctx->cfg.port);
        flags |= MHD_USE_IPv6;
    } else {
        srv_log(ctx, RN_LOG_ERROR, NULL, "--listen %s: not a numeric IPv4 or IPv6 address", addr);
        return -1;
    }
    ctx->conns = calloc(1, sizeof *ctx->conns);
    if (!ctx->conns) return -1;
    pthread_mutex_init(&ctx->conns->mu, NULL);
    pthread_cond_init(&ctx->conns->cv, NULL);
    /* headroom above --max-connections: see the connection budget above */
    unsigned mhd_limit =
        (unsigned)ctx->cfg.max_connections +
        (unsigned)(ctx->cfg.max_connections / 8 > 8 ? ctx->cfg.max_connections / 8 : 8);
    ctx->daemon = MHD_start_daemon(
        flags, (uint16_t)ctx->cfg.port, accept_cb, ctx, access_cb, ctx, MHD_OPTION_EXTERNAL_LOGGER,
        mhd_log, ctx, MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&ss, MHD_OPTION_THREAD_POOL_SIZE,
        (unsigned)ctx->cfg.http_threads, MHD_OPTION_CONNECTION_LIMIT, mhd_limit,
        MHD_OPTION_NOTIFY_CONNECTION, notify_conn_cb, ctx,
        /* room for heads up to SRV_HEAD_MAX, so that we (not MHD, in HTML) answer 414/431 */
        MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)(128 * 1024),
        /* MHD 0.9.75's strict mode (1) would check Host and answer twice (see access_cb), and
         * its -1 checks the space before the colon only while tolerating more elsewhere: the
         * strict checks (Host, spaces and controls in the target, header names that are not
         * tokens, folded or control bytes in values) are head_problem's, on 0 */
        MHD_OPTION_STRICT_FOR_CLIENT, 0, MHD_OPTION_CONNECTION_TIMEOUT,
        (unsigned)ctx->cfg.timeout_s, MHD_OPTION_URI_LOG_CALLBACK, uri_log_cb, ctx,
        MHD_OPTION_NOTIFY_COMPLETED, completed_cb, ctx, MHD_OPTION_LISTEN_BACKLOG_SIZE, 128u,
        MHD_OPTION_END);
    if (!ctx->daemon) {
        srv_log(ctx, RN_LOG_ERROR, NULL, "cannot listen on %s port %d", addr, ctx->cfg.port);
        return -1;
    }
    if (pthread_create(&ctx->conns->reaper, NULL, reaper_main, ctx) == 0)
        ctx->conns->reaper_started = true;
    const union MHD_DaemonInfo *di = MHD_get_daemon_info(ctx->daemon, MHD_DAEMON_INFO_BIND_PORT);
    ctx->bound_port = di ? di->port : ctx->cfg.port;
    return 0;
}

void srv_http_quiesce(srv_ctx *ctx) {
    if (!ctx->daemon) return;
    MHD_socket s = MHD_quiesce_daemon(ctx->daemon);
    if (s != MHD_INVALID_SOCKET) close(s);
}

void srv_http_stop(srv_ctx *ctx) {
    srv_conns *cs = ctx->conns;
    if (cs && cs->reaper_started) {
        pthread_mutex_lock(&cs->mu);
        cs->stop = true;
        pthread_cond_signal(&cs->cv);
        pthread_mutex_unlock(&cs->mu);
        pthread_join(cs->reaper, NULL);
        cs->reaper_started = false;
    }
    if (ctx->daemon) MHD_stop_daemon(ctx->daemon);
    ctx->daemon = NULL;
    if (cs) { /* MHD's close notifications have emptied the list */
        pthread_mutex_destroy(&cs->mu);
        pthread_cond_destroy(&cs->cv);
        free(cs);
        ctx->conns = NULL;
    }
}
