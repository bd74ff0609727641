/* srv_sessions.c — the session table: id -> parameter set + version, JSON merge patch through
 * api_params_merge_patch, deletion and idle expiry. One lock guards the table and every session
 * in it; sessions are reference counted because streams and in-flight frames outlive a DELETE.
 * Expiry: a session that only the table holds (no request, stream or render has it) and that
 * nobody has taken or released for the TTL is removed, exactly as a DELETE would; the table is
 * swept on every add, lookup, removal and count, and by the stream scheduler about once a second,
 * so an expired id answers 404 at once and its slot is free for the next POST. */
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <unistd.h>

#include "srv.h"

struct srv_sessions {
    pthread_mutex_t mu;
    srv_session **slots;
    int cap, count;
    double ttl_ms; /* 0 = sessions never expire */
    srv_ctx *ctx;  /* for the expiry log line; may be NULL */
};

void srv_session_id_new(char out[33]) {
    unsigned char b[16];
    size_t got = 0;
    while (got < sizeof b) {
        ssize_t n = getrandom(b + got, sizeof b - got, 0);
        if (n <= 0) break;
        got += (size_t)n;
    }
    if (got < sizeof b) { /* never expected on Linux; fall back to the clock, still unique-ish */
        double t = srv_now_ms();
        memcpy(b, &t, sizeof t);
    }
    for (int i = 0; i < 16; i++) snprintf(out + 2 * i, 3, "%02x", b[i]);
}

srv_sessions *srv_sessions_create(srv_ctx *ctx, int max_sessions, int ttl_s) {
    srv_sessions *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->ctx = ctx;
    s->ttl_ms = ttl_s > 0 ? ttl_s * 1000.0 : 0;
    s->cap = max_sessions > 0 ? max_sessions : 256;
    s->slots = calloc((size_t)s->cap, sizeof *s->slots);
    if (!s->slots) {
        free(s);
        return NULL;
    }
    pthread_mutex_init(&s->mu, NULL);
    return s;
}

void srv_sessions_destroy(srv_sessions *s) {
    if (!s) return;
    for (int i = 0; i < s->cap; i++) free(s->slots[i]);
    free(s->slots);
    pthread_mutex_destroy(&s->mu);
    free(s);
}

/* Caller holds s->mu. Drops the table's reference of slot i, as DELETE does. */
static void remove_slot_locked(srv_sessions *s, int i) {
    srv_session *ss = s->slots[i];
    s->slots[i] = NULL;
    s->count--;
    ss->deleted = true;
    if (--ss->refs == 0) free(ss);
}

/* Caller holds s->mu. refs == 1: only the table holds it, so no request, stream or render is
 * using it (an open stream keeps its session however long it runs). */
static bool expired_locked(const srv_sessions *s, const srv_session *ss, double now) {
    return s->ttl_ms > 0 && ss->refs == 1 && now - ss->last_used_ms >= s->ttl_ms;
}

/* Caller holds s->mu. srv_log takes only the log lock, a leaf, so it may be called here. */
static void sweep_locked(srv_sessions *s) {
    if (s->ttl_ms <= 0) return;
    double now = srv_now_ms();
    for (int i = 0; i < s->cap; i++) {
        srv_session *ss = s->slots[i];
        if (!ss || !expired_locked(s, ss, now)) continue;
        if (s->ctx)
            srv_log(s->ctx, RN_LOG_INFO, NULL, "session %s expired after %.0f s idle", ss->id,
                    (now - ss->last_used_ms) / 1000.0);
        remove_slot_locked(s, i);
    }
}

void srv_sessions_sweep(srv_sessions *s) {
    pthread_mutex_lock(&s->mu);
    sweep_locked(s);
    pthread_mutex_unlock(&s->mu);
}

double srv_sessions_ttl_s(const srv_sessions *s) { return s->ttl_ms / 1000.0; }

double srv_session_expires_in_s(srv_sessions *s, srv_session *ss) {
    if (s->ttl_ms <= 0) return -1;
    pthread_mutex_lock(&s->mu);
    double left = ss->refs > 1 ? s->ttl_ms : s->ttl_ms - (srv_now_ms() - ss->last_used_ms);
    pthread_mutex_unlock(&s->mu);
    return left > 0 ? left / 1000.0 : 0;
}

static void anim_reset(srv_session *ss) {
    ss->anim_t0_ms = srv_now_ms();
    ss->anim_base_s = ss->params.time_s;
}

srv_session *srv_sessions_add(srv_sessions *s, const nc_frame_params *p) {
    srv_session *ss = calloc(1, sizeof *ss);
    if (!ss) return NULL;
    srv_session_id_new(ss->id);
    ss->params = *p;
    ss->version = 1;
    ss->refs = 2; /* the table and the caller */
    anim_reset(ss);
    ss->last_used_ms = srv_now_ms();
    pthread_mutex_lock(&s->mu);
    sweep_locked(s); /* an expired session's slot is free for this one */
    for (int i = 0; i < s->cap; i++) {
        if (!s->slots[i]) {
            s->slots[i] = ss;
            s->count++;
            pthread_mutex_unlock(&s->mu);
            return ss;
        }
    }
    pthread_mutex_unlock(&s->mu);
    free(ss);
    return NULL;
}

srv_session *srv_sessions_get(srv_sessions *s, const char *id) {
    pthread_mutex_lock(&s->mu);
    sweep_locked(s); /* an expired id is unknown from the moment it expires */
    for (int i = 0; i < s->cap; i++) {
        srv_session *ss = s->slots[i];
        if (ss && !strcmp(ss->id, id)) {
            ss->refs++;
            ss->last_used_ms = srv_now_ms();
            pthread_mutex_unlock(&s->mu);
            return ss;
        }
    }
    pthread_mutex_unlock(&s->mu);
    return NULL;
}

void srv_session_unref(srv_sessions *s, srv_session *ss) {
    if (!ss) return;
    pthread_mutex_lock(&s->mu);
    ss->last_used_ms = srv_now_ms(); /* the idle time runs from the end of the last use */
    bool last = --ss->refs == 0;
    pthread_mutex_unlock(&s->mu);
    if (last) free(ss);
}

bool srv_sessions_remove(srv_sessions *s, const char *id) {
    pthread_mutex_lock(&s->mu);
    sweep_locked(s); /* DELETE of an expired session answers 404, like any unknown id */
    for (int i = 0; i < s->cap; i++) {
        srv_session *ss = s->slots[i];
        if (ss && !strcmp(ss->id, id)) {
            remove_slot_locked(s, i);
            pthread_mutex_unlock(&s->mu);
            return true;
        }
    }
    pthread_mutex_unlock(&s->mu);
    return false;
}

void srv_session_snapshot(srv_sessions *s, srv_session *ss, nc_frame_params *p, uint64_t *version,
                          bool animated_time) {
    pthread_mutex_lock(&s->mu);
    *p = ss->params;
    if (version) *version = ss->version;
    if (animated_time && p->animate) {
        double t = ss->anim_base_s + (srv_now_ms() - ss->anim_t0_ms) / 1000.0;
        p->time_s = fmod(t, API_TIME_MAX);
    }
    pthread_mutex_unlock(&s->mu);
}

bool srv_session_patch(srv_sessions *s, srv_session *ss, const char *json, size_t len,
                       api_errors *e, uint64_t *version) {
    pthread_mutex_lock(&s->mu);
    nc_frame_params p = ss->params;
    bool ok = api_params_merge_patch(&p, json, len, e);
    /* the patched parameters are what its frames and stream parts will cost: the same bound as
     * a frame request's (--max-cost) */
    if (ok && s->ctx && !srv_frame_cost_ok(s->ctx, &p, e)) ok = false;
    if (ok) {
        bool restart = (p.animate && !ss->params.animate) || p.time_s != ss->params.time_s;
        ss->params = p;
        ss->version++;
        if (restart) anim_reset(ss);
        *version = ss->version;
    }
    pthread_mutex_unlock(&s->mu);
    return ok;
}

bool srv_session_deleted(srv_sessions *s, srv_session *ss) {
    pthread_mutex_lock(&s->mu);
    bool d = ss->deleted;
    pthread_mutex_unlock(&s->mu);
    return d;
}

void srv_session_set_timing(srv_sessions *s, srv_session *ss, const char *timing) {
    pthread_mutex_lock(&s->mu);
    snprintf(ss->timing, sizeof ss->timing, "%s", timing);
    ss->parts++;
    ss->last_part_ms = srv_now_ms();
    pthread_mutex_unlock(&s->mu);
}

void srv_session_get_timing(srv_sessions *s, srv_session *ss, char *out, size_t cap,
                            uint64_t *parts) {
    pthread_mutex_lock(&s->mu);
    snprintf(out, cap, "%s", ss->timing);
    *parts = ss->parts;
    pthread_mutex_unlock(&s->mu);
}

int srv_sessions_count(srv_sessions *s) {
    pthread_mutex_lock(&s->mu);
    sweep_locked(s);
    int n = s->count;
    pthread_mutex_unlock(&s->mu);
    return n;
}
