/* srv_router.c — maps (method, path) to the endpoints of ../shared/API.md, checks the bearer
 * token and answers the small JSON endpoints. Frames go to srv_frame.c, streams to srv_stream.c,
 * sessions to srv_sessions.c; every handler here runs on an MHD thread. */
#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "srv.h"

extern const unsigned char nc_web_index_html[];
extern const unsigned int nc_web_index_html_len;

/* Constant-time comparison: the loop runs over the secret's length whatever the input. */
static bool token_equal(const char *given, size_t glen, const char *secret) {
    size_t slen = strlen(secret);
    unsigned char diff = (unsigned char)(glen != slen);
    for (size_t i = 0; i < slen; i++) {
        unsigned char g = i < glen ? (unsigned char)given[i] : 0;
        diff |= (unsigned char)(g ^ (unsigned char)secret[i]);
    }
    return diff == 0;
}

/* Bearer header, or the viewer's cookie (set by `/?token=`), since <img> cannot send headers. */
static bool authorized(srv_req *rq) {
    const char *secret = rq->ctx->cfg.token;
    if (!secret || !*secret) return true;
    const char *h = srv_header(rq, MHD_HTTP_HEADER_AUTHORIZATION);
    if (h && !strncasecmp(h, "Bearer ", 7)) {
        const char *t = h + 7;
        while (*t == ' ') t++;
        size_t n = strlen(t);
        while (n && t[n - 1] == ' ') n--;
        if (token_equal(t, n, secret)) return true;
    }
    const char *c = MHD_lookup_connection_value(rq->conn, MHD_COOKIE_KIND, "nocturne_token");
    if (c && token_equal(c, strlen(c), secret)) return true;
    if (!strcmp(rq->path, "/")) {
        const char *q = MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, "token");
        if (q && token_equal(q, strlen(q), secret)) return true;
    }
    return false;
}

static MHD_RESULT_ answer_json(srv_req *rq, int status, cJSON *doc) {
    char *s = doc ? cJSON_PrintUnformatted(doc) : NULL;
    cJSON_Delete(doc);
    if (!s) return srv_answer_error(rq, 500, "Internal error", NULL, "out of memory");
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(s), s, MHD_RESPMEM_MUST_FREE);
    if (!resp) {
        free(s);
        return MHD_NO;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, "application/json");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    return srv_answer(rq, status, resp);
}

static MHD_RESULT_ method_not_allowed(srv_req *rq, const char *allow) {
    api_errors e;
    api_errors_clear(&e);
    e.status = 405;
    snprintf(e.title, sizeof e.title, "Method not allowed");
    snprintf(e.detail, sizeof e.detail, "%s is not allowed on %s; allowed: %s", rq->method,
             rq->path, allow);
    snprintf(e.params[0].name, sizeof e.params[0].name, "method");
    snprintf(e.params[0].reason, sizeof e.params[0].reason, "%s not in %s", rq->method, allow);
    e.count = 1;
    return srv_answer_problem(rq, &e, allow, 0);
}

/* Does the JSON body name output.format? (Then Accept must admit it, else Accept chooses.) */
static bool json_names_format(const char *body, size_t len) {
    cJSON *doc = cJSON_ParseWithLength(body, len);
    bool r = false;
    if (doc) {
        cJSON *out = cJSON_GetObjectItemCaseSensitive(doc, "output");
        r = cJSON_IsObject(out) && cJSON_GetObjectItemCaseSensitive(out, "format");
    }
    cJSON_Delete(doc);
    return r;
}

/* A malformed body names no parameter in api/'s answer; name the body itself. */
static MHD_RESULT_ body_problem(srv_req *rq, api_errors *e) {
    if (e->count == 0 && e->count < API_MAX_INVALID) {
        snprintf(e->params[0].name, sizeof e->params[0].name, "body");
        snprintf(e->params[0].reason, sizeof e->params[0].reason, "%.150s", e->detail);
        e->count = 1;
    }
    return srv_answer_problem(rq, e, NULL, 0);
}

static bool query_names(srv_req *rq, const char *name) {
    return MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, name) != NULL;
}

static MHD_RESULT_ frame_get(srv_req *rq) {
    nc_frame_params p;
    api_errors e;
    api_params_defaults(&p);
    api_errors_clear(&e);
    if (!api_params_parse_query(rq->query, rq->query_len, &p, &e))
        return srv_answer_problem(rq, &e, NULL, 0);
    return srv_frame_request(rq, &p, query_names(rq, "format"), "public, max-age=300", NULL);
}

static MHD_RESULT_ frame_post(srv_req *rq) {
    if (!srv_content_type_is(rq, "application/json"))
        return srv_answer_error(rq, 415, "Unsupported media type", "Content-Type",
                                "the body must be application/json");
    nc_frame_params p;
    api_errors e;
    api_params_defaults(&p);
    api_errors_clear(&e);
    const char *body = rq->body ? rq->body : "";
    if (!api_params_parse_json(body, rq->body_len, &p, &e)) return body_problem(rq, &e);
    return srv_frame_request(rq, &p, json_names_format(body, rq->body_len), "public, max-age=300",
                             NULL);
}

/* Only `scene=` is accepted on /v1/scene. */
static MHD_RESULT_ scene_get(srv_req *rq) {
    nc_scene_id scene = NC_SCENE_STREET;
    const char *q = rq->query;
    while (*q) {
        const char *amp = strchr(q, '&');
        size_t n = amp ? (size_t)(amp - q) : strlen(q);
        const char *eq = memchr(q, '=', n);
        size_t kn = eq ? (size_t)(eq - q) : n;
        if (n == 0) {
            /* empty pair (a&&b): ignore */
        } else if (kn == 5 && !strncmp(q, "scene", 5)) {
            const char *v = eq ? eq + 1 : "";
            size_t vn = eq ? n - kn - 1 : 0;
            int found = -1;
            for (int i = 0; i < NC_SCENE_COUNT; i++)
                if (strlen(nc_scene_names[i]) == vn && !strncmp(nc_scene_names[i], v, vn))
                    found = i;
            if (found < 0)
                return srv_answer_error(rq, 400, "Invalid parameter", "scene",
                                        "unknown scene name");
            scene = (nc_scene_id)found;
        } else {
            char name[API_NAME_MAX + 1];
            snprintf(name, sizeof name, "%.*s", (int)(kn < API_NAME_MAX ? kn : API_NAME_MAX), q);
            return srv_answer_error(rq, 400, "Invalid parameter", name,
                                    "unknown parameter for /v1/scene");
        }
        if (!amp) break;
        q = amp + 1;
    }
    /* ready is published under the queue lock after the render thread cached the scenes */
    const char *js = srv_queue_ready(rq->ctx->queue) ? rq->ctx->scene_json[scene] : NULL;
    if (!js)
        return srv_answer_error(rq, 503, "Renderer not ready", NULL,
                                "the scene is not available yet");
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(js), (void *)js, MHD_RESPMEM_PERSISTENT);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, "application/json");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "public, max-age=300");
    return srv_answer(rq, 200, resp);
}

static MHD_RESULT_ effects_get(srv_req *rq) {
    nc_frame_params p;
    api_params_defaults(&p);
    uint32_t impl = srv_queue_effects_implemented(rq->ctx->queue);
    cJSON *doc = cJSON_CreateObject();
    cJSON *arr = cJSON_AddArrayToObject(doc, "effects");
    for (int i = 0; i < NC_FX_COUNT; i++) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", nc_effect_names[i]);
        cJSON_AddBoolToObject(o, "default", (p.effects & NC_FX_BIT(i)) != 0);
        cJSON_AddStringToObject(o, "description", nc_effect_descriptions[i]);
        cJSON_AddBoolToObject(o, "implemented", (impl & NC_FX_BIT(i)) != 0);
        cJSON_AddItemToArray(arr, o);
    }
    /* the debug views (API.md: "listed by /v1/effects"): which a pass draws, and the effects
     * each needs switched on */
    uint32_t views = rn_views_implemented();
    cJSON *va = cJSON_AddArrayToObject(doc, "views");
    for (int v = 0; v < NC_VIEW_COUNT; v++) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", nc_view_names[v]);
        cJSON_AddBoolToObject(o, "implemented", (views >> v & 1u) != 0);
        cJSON *needs = cJSON_AddArrayToObject(o, "needs");
        uint32_t fx = rn_view_effects_needed((nc_view)v);
        for (int i = 0; i < NC_FX_COUNT; i++)
            if (fx & NC_FX_BIT(i))
                cJSON_AddItemToArray(needs, cJSON_CreateString(nc_effect_names[i]));
        cJSON_AddItemToArray(va, o);
    }
    return answer_json(rq, 200, doc);
}

static MHD_RESULT_ readyz(srv_req *rq) {
    srv_ctx *ctx = rq->ctx;
    if (!atomic_load(&ctx->stopping) && srv_queue_ready(ctx->queue)) {
        cJSON *doc = cJSON_CreateObject();
        cJSON_AddStringToObject(doc, "status", "ready");
        /* /readyz is open (health probes hold no secret); the device and build identify the
         * host's hardware and software, so only a caller with the token learns them */
        if (authorized(rq)) {
            cJSON_AddStringToObject(doc, "device", srv_queue_device_name(ctx->queue));
            cJSON_AddStringToObject(doc, "build", srv_queue_build_id(ctx->queue));
        }
        return answer_json(rq, 200, doc);
    }
    api_errors e;
    api_errors_clear(&e);
    e.status = 503;
    snprintf(e.title, sizeof e.title, "Not ready");
    rn_status os = srv_queue_open_status(ctx->queue);
    if (atomic_load(&ctx->stopping)) snprintf(e.detail, sizeof e.detail, "shutting down");
    else if (os == RN_ERR_NO_DEVICE) snprintf(e.detail, sizeof e.detail, "no Vulkan device");
    else if (os != RN_OK)
        snprintf(e.detail, sizeof e.detail, "renderer failed to start: %s", rn_status_str(os));
    else snprintf(e.detail, sizeof e.detail, "the device is lost or the test render failed");
    return srv_answer_problem(rq, &e, NULL, 5);
}

static MHD_RESULT_ metrics_get(srv_req *rq) {
    char *text = srv_metrics_text(rq->ctx);
    if (!text) return srv_answer_error(rq, 500, "Internal error", NULL, "out of memory");
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(text), text, MHD_RESPMEM_MUST_FREE);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            "text/plain; version=0.0.4; charset=utf-8");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    return srv_answer(rq, 200, resp);
}

static MHD_RESULT_ viewer_get(srv_req *rq) {
    struct MHD_Response *resp = MHD_create_response_from_buffer(
        nc_web_index_html_len, (void *)nc_web_index_html, MHD_RESPMEM_PERSISTENT);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, "text/html; charset=utf-8");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-cache");
    MHD_add_response_header(
        resp, "Content-Security-Policy",
        "default-src 'self'; img-src 'self' blob: data:; style-src 'self' 'unsafe-inline'; "
        "script-src 'self' 'unsafe-inline'");
    const char *tok = MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, "token");
    if (tok && rq->ctx->cfg.token && token_equal(tok, strlen(tok), rq->ctx->cfg.token)) {
        char cookie[512];
        snprintf(cookie, sizeof cookie, "nocturne_token=%s; Path=/; HttpOnly; SameSite=Strict",
                 tok);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_SET_COOKIE, cookie);
    }
    return srv_answer(rq, 200, resp);
}

/* ---- sessions ---- */

static cJSON *session_doc(srv_ctx *ctx, srv_session *s) {
    nc_frame_params p;
    uint64_t version;
    srv_session_snapshot(ctx->sessions, s, &p, &version, false);
    cJSON *doc = cJSON_CreateObject();
    cJSON_AddStringToObject(doc, "id", s->id);
    cJSON_AddNumberToObject(doc, "version", (double)version);
    char *pj = api_params_to_json(&p);
    cJSON *params = pj ? cJSON_Parse(pj) : NULL;
    free(pj);
    cJSON_AddItemToObject(doc, "params", params ? params : cJSON_CreateObject());
    char canon[4096];
    if (api_params_canonical(&p, canon, sizeof canon) >= 0)
        cJSON_AddStringToObject(doc, "canonical", canon);
    char url[96];
    snprintf(url, sizeof url, "/v1/sessions/%s/stream", s->id);
    cJSON_AddStringToObject(doc, "stream", url);
    snprintf(url, sizeof url, "/v1/sessions/%s/frame", s->id);
    cJSON_AddStringToObject(doc, "frame", url);
    /* --session-ttl: the idle lifetime, and what is left of it once this answer is sent (null
     * when sessions never expire) */
    double ttl = srv_sessions_ttl_s(ctx->sessions);
    double left = srv_session_expires_in_s(ctx->sessions, s);
    if (ttl > 0) cJSON_AddNumberToObject(doc, "ttl_s", ttl);
    else cJSON_AddNullToObject(doc, "ttl_s");
    if (left >= 0) cJSON_AddNumberToObject(doc, "expires_in_s", (double)(long long)left);
    else cJSON_AddNullToObject(doc, "expires_in_s");
    return doc;
}

static MHD_RESULT_ sessions_post(srv_req *rq) {
    srv_ctx *ctx = rq->ctx;
    nc_frame_params p;
    api_errors e;
    api_params_defaults(&p);
    api_errors_clear(&e);
    if (rq->body_len) {
        if (!srv_content_type_is(rq, "application/json"))
            return srv_answer_error(rq, 415, "Unsupported media type", "Content-Type",
                                    "the body must be application/json");
        if (!api_params_parse_json(rq->body, rq->body_len, &p, &e)) return body_problem(rq, &e);
    }
    if (!srv_frame_cost_ok(ctx, &p, &e)) return srv_answer_problem(rq, &e, NULL, 0);
    srv_session *s = srv_sessions_add(ctx->sessions, &p);
    if (!s)
        return srv_answer_error(rq, 429, "Too many sessions", "sessions",
                                "the session table is full");
    cJSON *doc = session_doc(ctx, s);
    char loc[64];
    snprintf(loc, sizeof loc, "/v1/sessions/%s", s->id);
    srv_session_unref(ctx->sessions, s);
    char *str = cJSON_PrintUnformatted(doc);
    cJSON_Delete(doc);
    if (!str) return srv_answer_error(rq, 500, "Internal error", NULL, "out of memory");
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(str), str, MHD_RESPMEM_MUST_FREE);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, "application/json");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_LOCATION, loc);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    srv_log(ctx, RN_LOG_INFO, rq->rid, "session %s created", loc + 13);
    return srv_answer(rq, 201, resp);
}

static MHD_RESULT_ session_timings(srv_req *rq, srv_session *s) {
    char timing[1024];
    uint64_t parts;
    srv_session_get_timing(rq->ctx->sessions, s, timing, sizeof timing, &parts);
    nc_frame_params p;
    uint64_t version;
    srv_session_snapshot(rq->ctx->sessions, s, &p, &version, false);
    cJSON *doc = cJSON_CreateObject();
    cJSON_AddNumberToObject(doc, "version", (double)version);
    cJSON_AddNumberToObject(doc, "parts", (double)parts);
    cJSON_AddStringToObject(doc, "server_timing", timing);
    cJSON *arr = cJSON_AddArrayToObject(doc, "passes");
    /* "name;dur=1.234, ..." -> [{name, ms}] */
    char *save = NULL;
    for (char *tok = strtok_r(timing, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ') tok++;
        char *semi = strchr(tok, ';');
        if (!semi) continue;
        *semi = 0;
        const char *d = strstr(semi + 1, "dur=");
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "name", tok);
        cJSON_AddNumberToObject(o, "ms", d ? atof(d + 4) : 0.0);
        cJSON_AddItemToArray(arr, o);
    }
    return answer_json(rq, 200, doc);
}

static MHD_RESULT_ session_route(srv_req *rq, const char *rest) {
    srv_ctx *ctx = rq->ctx;
    char id[40];
    const char *slash = strchr(rest, '/');
    size_t n = slash ? (size_t)(slash - rest) : strlen(rest);
    const char *sub = slash ? slash + 1 : NULL;
    if (sub && strcmp(sub, "frame") && strcmp(sub, "stream") && strcmp(sub, "timings")) {
        rq->route = "unknown";
        return srv_answer_error(rq, 404, "Not found", "path", "no such endpoint");
    }
    rq->route = !sub                     ? "session"
                : !strcmp(sub, "frame")  ? "session_frame"
                : !strcmp(sub, "stream") ? "session_stream"
                                         : "session_timings";
    const char *allow = sub ? "GET, HEAD" : "GET, HEAD, PATCH, DELETE";
    bool is_get = !strcmp(rq->method, "GET") || !strcmp(rq->method, "HEAD");
    if (!(is_get || (!sub && (!strcmp(rq->method, "PATCH") || !strcmp(rq->method, "DELETE")))))
        return method_not_allowed(rq, allow);
    if (n == 0 || n >= sizeof id)
        return srv_answer_error(rq, 404, "Unknown session", "id", "no such session");
    memcpy(id, rest, n);
    id[n] = 0;
    if (!sub && !strcmp(rq->method, "DELETE")) {
        if (!srv_sessions_remove(ctx->sessions, id))
            return srv_answer_error(rq, 404, "Unknown session", "id", "no such session");
        srv_streams_kick(ctx->streams);
        srv_log(ctx, RN_LOG_INFO, rq->rid, "session %s deleted", id);
        return srv_answer_bytes(rq, 204, NULL, "", 0);
    }
    srv_session *s = srv_sessions_get(ctx->sessions, id);
    if (!s) return srv_answer_error(rq, 404, "Unknown session", "id", "no such session");
    MHD_RESULT_ r;
    if (!sub && !strcmp(rq->method, "PATCH")) {
        if (!srv_content_type_is(rq, "application/merge-patch+json") &&
            !srv_content_type_is(rq, "application/json")) {
            r = srv_answer_error(
                rq, 415, "Unsupported media type", "Content-Type",
                "the body must be application/merge-patch+json or application/json");
        } else {
            api_errors e;
            api_errors_clear(&e);
            uint64_t version;
            if (!srv_session_patch(ctx->sessions, s, rq->body ? rq->body : "", rq->body_len, &e,
                                   &version)) {
                r = body_problem(rq, &e);
            } else {
                srv_streams_kick(ctx->streams);
                r = answer_json(rq, 200, session_doc(ctx, s));
            }
        }
    } else if (!sub) {
        r = answer_json(rq, 200, session_doc(ctx, s));
    } else if (!strcmp(sub, "frame")) {
        nc_frame_params p;
        uint64_t version;
        srv_session_snapshot(ctx->sessions, s, &p, &version, false);
        api_errors e;
        api_errors_clear(&e);
        if (!api_params_parse_query(rq->query, rq->query_len, &p, &e))
            r = srv_answer_problem(rq, &e, NULL, 0);
        else r = srv_frame_request(rq, &p, query_names(rq, "format"), "no-cache", s);
    } else if (!strcmp(sub, "stream")) {
        r = srv_stream_start(rq, s);
    } else {
        r = session_timings(rq, s);
    }
    srv_session_unref(ctx->sessions, s);
    return r;
}

typedef struct route {
    const char *path;
    const char *allow;
    const char *name;
    MHD_RESULT_ (*get)(srv_req *);
    MHD_RESULT_ (*post)(srv_req *);
} route;

static MHD_RESULT_ livez(srv_req *rq) { return srv_answer_bytes(rq, 200, "text/plain", "ok\n", 3); }
static MHD_RESULT_ openapi_get(srv_req *rq) {
    const char *doc = api_openapi_json();
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(doc), (void *)doc, MHD_RESPMEM_PERSISTENT);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, "application/json");
    return srv_answer(rq, 200, resp);
}

static const route routes[] = {
    {"/", "GET, HEAD", "viewer", viewer_get, NULL},
    {"/livez", "GET, HEAD", "livez", livez, NULL},
    {"/readyz", "GET, HEAD", "readyz", readyz, NULL},
    {"/metrics", "GET, HEAD", "metrics", metrics_get, NULL},
    {"/openapi.json", "GET, HEAD", "openapi", openapi_get, NULL},
    {"/v1/frame", "GET, HEAD, POST", "frame", frame_get, frame_post},
    {"/v1/scene", "GET, HEAD", "scene", scene_get, NULL},
    {"/v1/effects", "GET, HEAD", "effects", effects_get, NULL},
    {"/v1/sessions", "POST", "sessions", NULL, sessions_post},
};

MHD_RESULT_ srv_route(srv_req *rq) {
    const char *path = rq->path;
    bool preflight = !strcmp(rq->method, "OPTIONS") && srv_header(rq, "Origin") &&
                     srv_header(rq, "Access-Control-Request-Method") && rq->ctx->cfg.allow_origin;
    if (preflight) {
        rq->route = "preflight";
        return srv_answer_bytes(rq, 204, NULL, "", 0);
    }
    /* the health probes are open: a load balancer must not need the secret */
    if (strcmp(path, "/livez") && strcmp(path, "/readyz") && !authorized(rq)) {
        rq->route = "auth";
        return srv_answer_error(rq, 401, "Unauthorized", "Authorization",
                                "a valid bearer token is required");
    }
    bool is_get = !strcmp(rq->method, "GET") || !strcmp(rq->method, "HEAD");
    bool is_post = !strcmp(rq->method, "POST");
    for (size_t i = 0; i < sizeof routes / sizeof routes[0]; i++) {
        if (strcmp(path, routes[i].path)) continue;
        rq->route = routes[i].name;
        if (is_get && routes[i].get) return routes[i].get(rq);
        if (is_post && routes[i].post) return routes[i].post(rq);
        return method_not_allowed(rq, routes[i].allow);
    }
    if (!strncmp(path, "/v1/sessions/", 13)) return session_route(rq, path + 13);
    rq->route = "unknown";
    return srv_answer_error(rq, 404, "Not found", "path", "no such endpoint");
}
