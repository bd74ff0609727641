/* srv_queue.c — bounded render queue (two cost classes, srv_queue.h), the one render thread that
 * owns the backend, cancellation, and the encode worker pool. Lock order: q->mu only; callbacks
 * run with no lock held. */
#include "srv_queue.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>
#include <time.h>

/* How long the queue stays empty before the backend trims its memory: longer than the gap
 * between the frames of the slowest stream (1 fps), so a busy stream never pays for it. */
#define SRV_TRIM_IDLE_MS 2000

struct srv_queue {
    srv_queue_desc desc;
    srv_backend backend;
    bool backend_open;
    rn_status open_status;
    bool opened_flag; /* render thread finished opening (success or not) */
    bool ready;
    char device_name[128];
    char build_id[128];
    uint32_t effects;

    pthread_mutex_t mu;
    pthread_cond_t cv_render; /* render thread waits for jobs */
    pthread_cond_t cv_encode; /* encode workers wait for rendered jobs */
    pthread_cond_t cv_opened;
    pthread_cond_t cv_idle;       /* a job left the queue for good (srv_queue_wait_idle) */
    srv_job *rhead[2], *rtail[2]; /* waiting to render: [0] small, [1] large */
    int rcount;
    int small_streak;       /* small jobs started in a row while a large one waited */
    srv_job *running;       /* the job the render thread renders now */
    atomic_bool cancel;     /* the backend's cancel flag: set to stop `running` */
    srv_job *ehead, *etail; /* rendered, waiting to encode */
    int encoding;           /* jobs in their done callbacks now */
    bool closed;            /* no new submissions */
    bool stop_render, stop_encode;
    uint64_t rendered;
    uint64_t trimmed_at; /* q->rendered when the backend last trimmed */

    pthread_t render_thread;
    pthread_t *encoders;
    int encoder_count;
};

double srv_now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

srv_job *srv_job_new(void) { return calloc(1, sizeof(srv_job)); }

uint64_t srv_job_cost(const nc_frame_params *p) {
    uint64_t w = p->width > 0 ? (uint64_t)p->width : 0, h = p->height > 0 ? (uint64_t)p->height : 0;
    return w * h * (p->accumulate > 1 ? (uint64_t)p->accumulate : 1u);
}

void srv_job_free(srv_job *job) {
    if (!job) return;
    if (job->queue && job->status == RN_OK && job->queue->backend.frame_release)
        job->queue->backend.frame_release(job->queue->backend.impl, &job->frame);
    free(job);
}

/* q->mu held. */
static void push_encode_locked(srv_queue *q, srv_job *job) {
    job->next = NULL;
    if (q->etail) q->etail->next = job;
    else q->ehead = job;
    q->etail = job;
    pthread_cond_signal(&q->cv_encode);
}

/* q->mu held: the next job to render, by class (srv_queue.h), or NULL. */
static srv_job *pop_next_locked(srv_queue *q) {
    int c;
    if (!q->rhead[0] && !q->rhead[1]) return NULL;
    if (!q->rhead[1]) c = 0;
    else if (!q->rhead[0]) c = 1;
    else c = q->small_streak >= q->desc.small_burst ? 1 : 0;
    /* the streak counts only small jobs that overtook a waiting large one */
    q->small_streak = c == 0 && q->rhead[1] ? q->small_streak + 1 : 0;
    srv_job *job = q->rhead[c];
    q->rhead[c] = job->next;
    if (!q->rhead[c]) q->rtail[c] = NULL;
    q->rcount--;
    job->next = NULL;
    return job;
}

/* q->mu held: take job out of the waiting lists; false when it is not waiting. */
static bool unlink_waiting_locked(srv_queue *q, srv_job *job) {
    int c = job->large ? 1 : 0;
    srv_job *prev = NULL;
    for (srv_job *j = q->rhead[c]; j; prev = j, j = j->next) {
        if (j != job) continue;
        if (prev) prev->next = j->next;
        else q->rhead[c] = j->next;
        if (q->rtail[c] == j) q->rtail[c] = prev;
        q->rcount--;
        j->next = NULL;
        return true;
    }
    return false;
}

static bool idle_locked(const srv_queue *q) {
    return !q->rcount && !q->running && !q->ehead && !q->encoding;
}

/* The render thread's wait for a job (q->mu held). Once frames were rendered and the queue then
 * stayed empty for SRV_TRIM_IDLE_MS, the backend gives back what it holds beyond its budget; a
 * job arriving meanwhile wakes the thread first. */
static void wait_for_job(srv_queue *q) {
    if (!q->backend_open || !q->backend.trim || q->trimmed_at == q->rendered) {
        pthread_cond_wait(&q->cv_render, &q->mu);
        return;
    }
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts); /* the condition variable's clock */
    ts.tv_sec += SRV_TRIM_IDLE_MS / 1000;
    ts.tv_nsec += (long)(SRV_TRIM_IDLE_MS % 1000) * 1000000L;
    if (ts.tv_nsec >= 1000000000L) ts.tv_sec++, ts.tv_nsec -= 1000000000L;
    if (pthread_cond_timedwait(&q->cv_render, &q->mu, &ts) != ETIMEDOUT || q->rcount ||
        q->stop_render)
        return;
    q->trimmed_at = q->rendered;
    pthread_mutex_unlock(&q->mu);
    q->backend.trim(q->backend.impl);
    pthread_mutex_lock(&q->mu);
}

static void *render_main(void *arg) {
    srv_queue *q = arg;
    srv_backend b = {0};
    rn_status st = q->desc.open ? q->desc.open(&q->desc.backend, &b) : RN_ERR_INVALID;
    if (st == RN_OK) {
        q->backend = b;
        const char *dn = b.device_name ? b.device_name(b.impl) : NULL;
        const char *bi = b.build_id ? b.build_id(b.impl) : NULL;
        snprintf(q->device_name, sizeof q->device_name, "%s", dn ? dn : "");
        snprintf(q->build_id, sizeof q->build_id, "%s", bi ? bi : "");
        q->effects = b.effects_implemented ? b.effects_implemented(b.impl) : 0;
        if (b.set_cancel) b.set_cancel(b.impl, &q->cancel);
    }
    /* Creators stop waiting once the backend is open; the (possibly slow) first-render hook
     * runs after, and readiness follows it. Jobs submitted meanwhile wait in the queue. */
    pthread_mutex_lock(&q->mu);
    q->open_status = st;
    q->backend_open = st == RN_OK;
    q->opened_flag = true;
    pthread_cond_broadcast(&q->cv_opened);
    pthread_mutex_unlock(&q->mu);
    if (st == RN_OK) {
        bool ready = q->desc.on_open ? q->desc.on_open(q, &q->backend, q->desc.user) : true;
        pthread_mutex_lock(&q->mu);
        q->ready = ready;
        pthread_mutex_unlock(&q->mu);
    }

    for (;;) {
        pthread_mutex_lock(&q->mu);
        while (!q->rcount && !q->stop_render) wait_for_job(q);
        srv_job *job = pop_next_locked(q);
        if (!job) { /* stop requested and the queue is drained */
            pthread_mutex_unlock(&q->mu);
            break;
        }
        q->running = job;
        atomic_store(&q->cancel, false); /* a late cancel of the previous job must not stop this */
        pthread_mutex_unlock(&q->mu);

        job->t_render_start = srv_now_ms();
        if (q->backend_open) {
            if (job->sub_last && q->backend.render_progressive)
                job->status = q->backend.render_progressive(
                    q->backend.impl, &job->params, job->sub_first, job->sub_last, &job->frame);
            else if (job->sub_last) {
                nc_frame_params whole = job->params;
                whole.accumulate = (int32_t)job->sub_last;
                job->status = q->backend.render(q->backend.impl, &whole, &job->frame);
            } else job->status = q->backend.render(q->backend.impl, &job->params, &job->frame);
            if (job->status != RN_OK) memset(&job->frame, 0, sizeof job->frame);
            if (q->backend.device_lost && q->backend.device_lost(q->backend.impl)) {
                pthread_mutex_lock(&q->mu);
                q->ready = false;
                pthread_mutex_unlock(&q->mu);
            }
        } else {
            job->status = q->open_status;
        }
        job->t_render_end = srv_now_ms();
        if (q->desc.on_rendered) q->desc.on_rendered(job, q->desc.user);
        pthread_mutex_lock(&q->mu);
        if (job->status != RN_ERR_CANCELLED) q->rendered++;
        q->running = NULL;
        push_encode_locked(q, job);
        pthread_mutex_unlock(&q->mu);
    }
    if (q->backend_open && q->backend.destroy) q->backend.destroy(q->backend.impl);
    return NULL;
}

static void *encode_main(void *arg) {
    srv_queue *q = arg;
    for (;;) {
        pthread_mutex_lock(&q->mu);
        while (!q->ehead && !q->stop_encode) pthread_cond_wait(&q->cv_encode, &q->mu);
        srv_job *job = q->ehead;
        if (!job) {
            pthread_mutex_unlock(&q->mu);
            break;
        }
        q->ehead = job->next;
        if (!q->ehead) q->etail = NULL;
        q->encoding++;
        pthread_mutex_unlock(&q->mu);
        job->next = NULL;
        job->t_done = srv_now_ms();
        if (job->done) job->done(job);
        else srv_job_free(job);
        pthread_mutex_lock(&q->mu);
        q->encoding--;
        if (idle_locked(q)) pthread_cond_broadcast(&q->cv_idle);
        pthread_mutex_unlock(&q->mu);
    }
    return NULL;
}

srv_queue *srv_queue_create(const srv_queue_desc *desc) {
    srv_queue *q = calloc(1, sizeof *q);
    if (!q) return NULL;
    q->desc = *desc;
    if (q->desc.capacity <= 0) q->desc.capacity = 16;
    if (q->desc.encode_threads <= 0) q->desc.encode_threads = 2;
    if (!q->desc.small_cost) q->desc.small_cost = SRV_QUEUE_SMALL_COST;
    if (q->desc.small_burst <= 0) q->desc.small_burst = 4;
    atomic_init(&q->cancel, false);
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->cv_idle, NULL);
    pthread_cond_init(&q->cv_render, NULL);
    pthread_cond_init(&q->cv_encode, NULL);
    pthread_cond_init(&q->cv_opened, NULL);
    q->encoders = calloc((size_t)q->desc.encode_threads, sizeof(pthread_t));
    if (!q->encoders) goto fail;
    for (int i = 0; i < q->desc.encode_threads; i++) {
        if (pthread_create(&q->encoders[i], NULL, encode_main, q)) goto fail_threads;
        q->encoder_count++;
    }
    if (pthread_create(&q->render_thread, NULL, render_main, q)) goto fail_threads;
    pthread_mutex_lock(&q->mu);
    while (!q->opened_flag) pthread_cond_wait(&q->cv_opened, &q->mu);
    pthread_mutex_unlock(&q->mu);
    return q;

fail_threads:
    pthread_mutex_lock(&q->mu);
    q->stop_encode = true;
    pthread_cond_broadcast(&q->cv_encode);
    pthread_mutex_unlock(&q->mu);
    for (int i = 0; i < q->encoder_count; i++) pthread_join(q->encoders[i], NULL);
fail:
    free(q->encoders);
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->cv_render);
    pthread_cond_destroy(&q->cv_encode);
    pthread_cond_destroy(&q->cv_opened);
    pthread_cond_destroy(&q->cv_idle);
    free(q);
    return NULL;
}

void srv_queue_close(srv_queue *q) {
    pthread_mutex_lock(&q->mu);
    q->closed = true;
    pthread_mutex_unlock(&q->mu);
}

static void cancel_locked(srv_queue *q, srv_job *job) {
    job->status = RN_ERR_CANCELLED;
    job->t_render_start = job->t_render_end = srv_now_ms();
    memset(&job->frame, 0, sizeof job->frame);
    push_encode_locked(q, job);
}

bool srv_queue_cancel(srv_queue *q, srv_job *job) {
    pthread_mutex_lock(&q->mu);
    bool found = true;
    if (unlink_waiting_locked(q, job)) cancel_locked(q, job);
    else if (q->running == job) atomic_store(&q->cancel, true);
    else found = false;
    pthread_mutex_unlock(&q->mu);
    return found;
}

int srv_queue_cancel_all(srv_queue *q) {
    pthread_mutex_lock(&q->mu);
    q->closed = true;
    int n = 0;
    for (srv_job *job; (job = pop_next_locked(q)); n++) cancel_locked(q, job);
    if (q->running) {
        atomic_store(&q->cancel, true);
        n++;
    }
    pthread_mutex_unlock(&q->mu);
    return n;
}

bool srv_queue_wait_idle(srv_queue *q, double timeout_ms) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    long long ns = ts.tv_nsec + (long long)(timeout_ms * 1e6);
    ts.tv_sec += (time_t)(ns / 1000000000LL);
    ts.tv_nsec = (long)(ns % 1000000000LL);
    pthread_mutex_lock(&q->mu);
    while (!idle_locked(q))
        if (pthread_cond_timedwait(&q->cv_idle, &q->mu, &ts)) break;
    bool idle = idle_locked(q);
    pthread_mutex_unlock(&q->mu);
    return idle;
}

void srv_queue_destroy(srv_queue *q) {
    if (!q) return;
    pthread_mutex_lock(&q->mu);
    q->closed = true;
    q->stop_render = true;
    pthread_cond_broadcast(&q->cv_render);
    pthread_mutex_unlock(&q->mu);
    pthread_join(q->render_thread, NULL); /* drains accepted jobs first */
    pthread_mutex_lock(&q->mu);
    q->stop_encode = true;
    pthread_cond_broadcast(&q->cv_encode);
    pthread_mutex_unlock(&q->mu);
    for (int i = 0; i < q->encoder_count; i++) pthread_join(q->encoders[i], NULL);
    free(q->encoders);
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->cv_render);
    pthread_cond_destroy(&q->cv_encode);
    pthread_cond_destroy(&q->cv_opened);
    pthread_cond_destroy(&q->cv_idle);
    free(q);
}

int srv_queue_submit(srv_queue *q, srv_job *job) {
    pthread_mutex_lock(&q->mu);
    if (q->closed) {
        pthread_mutex_unlock(&q->mu);
        return SRV_QUEUE_CLOSED;
    }
    if (q->rcount >= q->desc.capacity) {
        pthread_mutex_unlock(&q->mu);
        return SRV_QUEUE_FULL;
    }
    job->queue = q;
    job->status = RN_OK;
    job->t_submit = srv_now_ms();
    job->next = NULL;
    job->cost = srv_job_cost(&job->params);
    if (job->sub_last > job->sub_first) /* a progressive step costs only its own sub-frames */
        job->cost = job->cost / (uint64_t)job->params.accumulate * (job->sub_last - job->sub_first);
    job->large = job->cost > q->desc.small_cost;
    int c = job->large ? 1 : 0;
    if (q->rtail[c]) q->rtail[c]->next = job;
    else q->rhead[c] = job;
    q->rtail[c] = job;
    q->rcount++;
    pthread_cond_signal(&q->cv_render);
    pthread_mutex_unlock(&q->mu);
    return SRV_QUEUE_OK;
}

rn_status srv_queue_open_status(const srv_queue *q) { return q->open_status; }

bool srv_queue_ready(const srv_queue *q) {
    pthread_mutex_lock((pthread_mutex_t *)&q->mu);
    bool r = q->ready && !q->closed;
    pthread_mutex_unlock((pthread_mutex_t *)&q->mu);
    return r;
}

int srv_queue_depth(srv_queue *q) {
    pthread_mutex_lock(&q->mu);
    int n = q->rcount;
    pthread_mutex_unlock(&q->mu);
    return n;
}

int srv_queue_capacity(const srv_queue *q) { return q->desc.capacity; }
const char *srv_queue_device_name(const srv_queue *q) { return q->device_name; }
const char *srv_queue_build_id(const srv_queue *q) { return q->build_id; }
uint32_t srv_queue_effects_implemented(const srv_queue *q) { return q->effects; }

uint64_t srv_queue_rendered(srv_queue *q) {
    pthread_mutex_lock(&q->mu);
    uint64_t n = q->rendered;
    pthread_mutex_unlock(&q->mu);
    return n;
}

rn_status srv_queue_encode(const srv_queue *q, const nc_frame_params *p, const rn_frame *f,
                           uint8_t **out, size_t *len) {
    *out = NULL;
    *len = 0;
    if (!q->backend_open || !q->backend.encode) return RN_ERR_UNSUPPORTED;
    return q->backend.encode(q->backend.impl, p, f, out, len);
}
