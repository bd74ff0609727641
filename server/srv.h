/* srv.h — the server's private header (one per module): configuration, the server context, the
 * per-request context and the interfaces between srv_* files. The server is a thin adapter
 * (DESIGN.md): it parses with api/, renders through srv_queue, and never draws a pixel. */
#ifndef SRV_H
#define SRV_H

#include <microhttpd.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "../api/nc_params.h"
#include "srv_queue.h"

#if MHD_VERSION < 0x00097002
typedef int MHD_RESULT_;
#else
typedef enum MHD_Result MHD_RESULT_;
#endif

/* ---- configuration (fixed after startup) ---- */

typedef struct srv_config {
    const char *listen;       /* address, default 127.0.0.1 */
    int port;                 /* 0 = pick a free one (logged) */
    const char *token;        /* bearer token, NULL = none */
    const char *allow_origin; /* comma-separated CORS origins, NULL = CORS off */
    const char *device;
    const char *head_gltf;
    bool validate;
    int max_connections; /* MHD connection limit */
    int max_per_ip;      /* connections one client address may hold, 0 = no limit */
    int head_timeout_s;  /* deadline for a whole request head (not reset per byte) */
    int timeout_s;       /* per-connection idle timeout */
    int http_threads;    /* MHD thread pool */
    int queue_capacity;
    int encode_threads;
    int max_sessions;
    int max_streams;
    uint64_t max_cost; /* --max-cost: pixels x sub-frames a request may ask for (422 above) */
    int session_ttl_s; /* idle sessions expire after this (0 = never) */
    int stream_write_timeout_s; /* a stream reader that takes nothing this long is dropped */
} srv_config;

/* --max-cost's default: 1920x1080 with 16 sub-frames, about 10-15 s on lavapipe with 2 cores. */
#define SRV_MAX_COST_DEFAULT (1920ull * 1080ull * 16ull)

typedef struct srv_ctx srv_ctx;
typedef struct srv_req srv_req;
typedef struct srv_session srv_session;
typedef struct srv_sessions srv_sessions;
typedef struct srv_streams srv_streams;
typedef struct srv_metrics srv_metrics;
typedef struct srv_frames srv_frames;
typedef struct srv_conns srv_conns;

/* ---- logging: every line carries a request id ("-" when none) ---- */

void srv_log(srv_ctx *ctx, rn_log_level lvl, const char *rid, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* ---- the server ---- */

struct srv_ctx {
    srv_config cfg;
    struct MHD_Daemon *daemon;
    int bound_port;
    srv_queue *queue;
    srv_sessions *sessions;
    srv_streams *streams;
    srv_metrics *metrics;
    srv_frames *frames;               /* parked frame requests (srv_frame.c) */
    char *scene_json[NC_SCENE_COUNT]; /* cached on the render thread at startup */
    bool test_render_ok;
    atomic_bool stopping;
    atomic_uint_fast64_t next_rid;
    unsigned rid_prefix;
    atomic_int suspended; /* frame requests parked on the queue */
    srv_conns *conns;     /* connection registry: head deadline, eviction (srv_http.c) */
    pthread_mutex_t log_mu;
};

/* ---- requests (srv_http.c) ---- */

struct srv_req {
    srv_ctx *ctx;
    struct MHD_Connection *conn;
    char rid[24];
    char *uri;        /* raw request target from the URI log callback, with query */
    char *log_uri;    /* uri with the token query value redacted, for the log */
    bool bad_target;  /* a control byte (raw or percent-encoded) in the target */
    bool no_host;     /* HTTP/1.1 without Host */
    int head_problem; /* 400/414/431 found in the head, answered once the body is swallowed */
    const char *method;
    const char *path;  /* decoded path, no query */
    const char *query; /* raw query (points into uri), "" when none */
    size_t query_len;
    int phase; /* 0 first call, 1 body, 2 parked, 3 answered */
    char *body;
    size_t body_len, body_cap;
    bool body_too_large;
    double t_start;
    int status;        /* what was answered, for the access log and metrics */
    const char *route; /* metric label */
    /* set by a worker before it resumes a parked connection */
    pthread_mutex_t mu;
    struct MHD_Response *pending;
    int pending_status;
};

/* Queue resp (taking ownership) with the headers every answer carries. Call from the access
 * handler only. Returns MHD_YES/NO. */
MHD_RESULT_ srv_answer(srv_req *rq, int status, struct MHD_Response *resp);
/* Build and queue a buffer answer (copied). */
MHD_RESULT_ srv_answer_bytes(srv_req *rq, int status, const char *ctype, const void *data,
                             size_t len);
/* Problem+json for e (e->status is the status). Extra headers: Allow, Retry-After (NULL = none). */
MHD_RESULT_ srv_answer_problem(srv_req *rq, const api_errors *e, const char *allow,
                               int retry_after);
/* One-line problem: status, title, optional parameter name and reason. */
MHD_RESULT_ srv_answer_error(srv_req *rq, int status, const char *title, const char *param,
                             const char *reason);
/* Park the connection until a worker calls srv_req_finish. */
void srv_req_park(srv_req *rq);
/* Any thread: hand the answer for a parked request and resume it. Do not touch rq afterwards. */
void srv_req_finish(srv_req *rq, int status, struct MHD_Response *resp);
struct MHD_Response *srv_problem_response(const api_errors *e, const char *instance,
                                          const char *rid);

const char *srv_header(srv_req *rq, const char *name);
bool srv_content_type_is(srv_req *rq, const char *mime); /* ignores parameters, case-insensitive */

int srv_http_start(srv_ctx *ctx);
void srv_http_quiesce(srv_ctx *ctx);
void srv_http_stop(srv_ctx *ctx);

/* ---- routing (srv_router.c) ---- */

MHD_RESULT_ srv_route(srv_req *rq);

/* ---- frames (srv_frame.c) ---- */

/* Handle a frame request for params p (already parsed). explicit_format: the client named a
 * format (query/JSON), else Accept decides. cache_control: header value. */
MHD_RESULT_ srv_frame_request(srv_req *rq, nc_frame_params *p, bool explicit_format,
                              const char *cache_control, srv_session *sess);
/* The --max-cost bound: false with e filled (422 naming width, height and accumulate when above
 * 1) when p costs more than the server renders. */
bool srv_frame_cost_ok(const srv_ctx *ctx, const nc_frame_params *p, api_errors *e);
/* Strong ETag (with quotes) of p on this server's renderer and device. */
void srv_etag(srv_ctx *ctx, const nc_frame_params *p, char out[24]);
/* Content negotiation: pick the format from Accept (when !explicit_format) or check that
 * Accept admits p->format. Returns false when nothing acceptable (406). */
bool srv_negotiate(const char *accept, bool explicit_format, nc_format *fmt);
/* Encode a rendered frame per p (worker thread). Returns malloc'd bytes. */
rn_status srv_encode(srv_ctx *ctx, const nc_frame_params *p, const rn_frame *f, uint8_t **out,
                     size_t *len);
/* Server-Timing value for a frame (one entry per pass + queue + encode). */
void srv_server_timing(const srv_job *job, double encode_ms, char *out, size_t cap);
bool srv_on_open(srv_queue *q, srv_backend *b, void *user);
/* The parked frame requests: a watcher cancels the job of a client that has gone; shutdown
 * answers every one still waiting with 503 at once, whatever the renderer is doing. */
srv_frames *srv_frames_create(srv_ctx *ctx);
void srv_frames_shutdown(srv_frames *fs); /* answer all with 503, stop the watcher */
void srv_frames_destroy(srv_frames *fs);
void srv_on_rendered(srv_job *job, void *user);

/* ---- sessions (srv_sessions.c) ---- */

struct srv_session {
    char id[33];
    nc_frame_params params;
    uint64_t version;
    double anim_t0_ms;  /* when animate turned on (or time was set while on) */
    double anim_base_s; /* params.time_s at anim_t0 */
    int refs;           /* table + streams + in-flight work; guarded by the table lock */
    bool deleted;
    char timing[1024]; /* Server-Timing of the latest stream part */
    double last_part_ms;
    uint64_t parts;
    double last_used_ms; /* last taken or released (the idle clock of --session-ttl) */
    int stream_level;    /* scale level its latest stream group reached (streams' lock) */
};

/* ttl_s: idle sessions expire (0 = never); ctx only for the expiry log line (may be NULL). */
srv_sessions *srv_sessions_create(srv_ctx *ctx, int max_sessions, int ttl_s);
void srv_sessions_destroy(srv_sessions *s);
/* Returns a new session (one reference for the caller) or NULL when the table is full. */
srv_session *srv_sessions_add(srv_sessions *s, const nc_frame_params *p);
srv_session *srv_sessions_get(srv_sessions *s, const char *id); /* +1 ref or NULL */
void srv_session_unref(srv_sessions *s, srv_session *sess);
bool srv_sessions_remove(srv_sessions *s, const char *id);
/* Copy params (animated time applied when animate) and version under the lock. */
void srv_session_snapshot(srv_sessions *s, srv_session *sess, nc_frame_params *p, uint64_t *version,
                          bool animated_time);
/* Merge patch; returns true and the new version, or false with e filled. */
bool srv_session_patch(srv_sessions *s, srv_session *sess, const char *json, size_t len,
                       api_errors *e, uint64_t *version);
bool srv_session_deleted(srv_sessions *s, srv_session *sess);
void srv_session_set_timing(srv_sessions *s, srv_session *sess, const char *timing);
void srv_session_get_timing(srv_sessions *s, srv_session *sess, char *out, size_t cap,
                            uint64_t *parts);
int srv_sessions_count(srv_sessions *s);
void srv_session_id_new(char out[33]);
void srv_sessions_sweep(srv_sessions *s);         /* remove the expired ones now */
double srv_sessions_ttl_s(const srv_sessions *s); /* 0 = never expire */
/* Seconds until sess expires if nobody uses it again (the full TTL while it is in use, as the
 * clock restarts when the last user lets go); negative when sessions never expire. */
double srv_session_expires_in_s(srv_sessions *s, srv_session *sess);

/* ---- streams (srv_stream.c) ---- */

srv_streams *srv_streams_create(srv_ctx *ctx);
void srv_streams_shutdown(srv_streams *st); /* end every stream (resumes parked ones) */
void srv_streams_destroy(srv_streams *st);
MHD_RESULT_ srv_stream_start(srv_req *rq, srv_session *sess);
void srv_streams_kick(srv_streams *st); /* parameters changed: wake the scheduler */
int srv_streams_count(srv_streams *st);

/* ---- metrics (srv_metrics.c) ---- */

srv_metrics *srv_metrics_create(void);
void srv_metrics_destroy(srv_metrics *m);
void srv_metrics_http(srv_metrics *m, const char *route, int status);
void srv_metrics_frame(srv_metrics *m, const srv_job *job, double encode_ms, nc_format fmt,
                       int status);
void srv_metrics_stream_part(srv_metrics *m);
char *srv_metrics_text(srv_ctx *ctx); /* malloc'd Prometheus text */

#endif
