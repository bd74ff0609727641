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
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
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
    (void)conn;
    srv_ctx *ctx = cls;
    srv_req *rq = *con_cls;
    if (!rq) return;
    double ms = srv_now_ms() - rq->t_start;
    if (rq->status) {
        srv_log(ctx, RN_LOG_INFO, rq->rid, "%s %s -> %d %.1f ms%s", rq->method ? rq->method : "?",
                rq->uri, rq->status, ms,
                toe == MHD_REQUEST_TERMINATED_COMPLETED_OK ? "" : " (aborted)");
        srv_metrics_http(ctx->metrics, rq->route, rq->status);
    } else if (toe != MHD_REQUEST_TERMINATED_COMPLETED_OK) {
        srv_log(ctx, RN_LOG_INFO, rq->rid, "%s %s aborted before an answer (%d)",
                rq->method ? rq->method : "?", rq->uri, (int)toe);
    }
    if (rq->pending) MHD_destroy_response(rq->pending);
    pthread_mutex_destroy(&rq->mu);
    free(rq->body);
    free(rq->uri);
    free(rq);
    *con_cls = NULL;
}

static MHD_RESULT_ access_cb(void *cls, struct MHD_Connection *conn, const char *url,
                             const char *method, const char *version, const char *upload_data,
                             size_t *upload_data_size, void **con_cls) {
    (void)cls;
    (void)version;
    srv_req *rq = *con_cls;
    if (!rq) return MHD_NO; /* allocation failed in the URI callback: drop the connection */
    if (rq->phase == 0) {
        rq->method = method;
        rq->path = url;
        rq->phase = 1;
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
    ctx->daemon = MHD_start_daemon(
        flags, (uint16_t)ctx->cfg.port, NULL, NULL, access_cb, ctx, MHD_OPTION_EXTERNAL_LOGGER,
        mhd_log, ctx, MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&ss, MHD_OPTION_THREAD_POOL_SIZE,
        (unsigned)ctx->cfg.http_threads, MHD_OPTION_CONNECTION_LIMIT,
        (unsigned)ctx->cfg.max_connections, MHD_OPTION_CONNECTION_TIMEOUT,
        (unsigned)ctx->cfg.timeout_s, MHD_OPTION_URI_LOG_CALLBACK, uri_log_cb, ctx,
        MHD_OPTION_NOTIFY_COMPLETED, completed_cb, ctx, MHD_OPTION_LISTEN_BACKLOG_SIZE, 128u,
        MHD_OPTION_END);
    if (!ctx->daemon) {
        srv_log(ctx, RN_LOG_ERROR, NULL, "cannot listen on %s port %d", addr, ctx->cfg.port);
        return -1;
    }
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
    if (ctx->daemon) MHD_stop_daemon(ctx->daemon);
    ctx->daemon = NULL;
}
