/* srv_queue.h — the bounded render queue, its single render thread (which owns the backend, and
 * so the rn_renderer) and the encode workers. Submitters never block: a full queue answers
 * SRV_QUEUE_FULL at once (the HTTP layer turns it into 429 + Retry-After). A rendered frame is
 * handed to an encode worker, so encoding frame N overlaps rendering frame N+1.
 *
 * Order: two cost classes (cost = width x height x accumulate). Small jobs (cost <= small_cost)
 * go first, so a thumbnail never waits behind a queue of huge frames; but after small_burst small
 * jobs in a row started while a large one waited, the oldest large one goes next, so large ones
 * are never starved either. FIFO within a class.
 *
 * Cancellation: a job nobody waits for any more (srv_queue_cancel), or every job at shutdown
 * (srv_queue_cancel_all), leaves the queue at once, or stops at its running render's next
 * sub-frame; either way its done callback still runs, once, with RN_ERR_CANCELLED. */
#ifndef SRV_QUEUE_H
#define SRV_QUEUE_H

#include <stdbool.h>
#include <stdint.h>

#include "srv_backend.h"

typedef struct srv_queue srv_queue;
typedef struct srv_job srv_job;

/* Called on an encode worker once the job was rendered (or failed: job->status != RN_OK, then
 * job->frame is zeroed). The callee owns the job from then on and frees it with srv_job_free
 * (which also releases the frame). */
typedef void (*srv_job_done_fn)(srv_job *job);

struct srv_job {
    nc_frame_params params;
    char rid[24]; /* request id, for logs */
    srv_job_done_fn done;
    void *user;
    /* A progressive step (srv_backend.render_progressive) when sub_last > 0: sub-frames
     * [sub_first, sub_last) of params' accumulate sequence. 0 = an ordinary render. */
    uint32_t sub_first, sub_last;

    /* filled by the queue */
    srv_queue *queue;
    rn_status status;
    rn_frame frame;
    double t_submit, t_render_start, t_render_end, t_done; /* srv_now_ms() clock */
    uint64_t cost;                                         /* srv_job_cost(&params) */
    bool large;                                            /* cost class: cost > small_cost */
    srv_job *next;
};

typedef struct srv_queue_desc {
    srv_backend_open_fn open; /* srv_backend_rn_open in production */
    srv_backend_desc backend;
    int capacity;        /* jobs waiting to render; 0 = 16 */
    int encode_threads;  /* 0 = 2 */
    uint64_t small_cost; /* the small cost class's bound; 0 = SRV_QUEUE_SMALL_COST */
    int small_burst;     /* small jobs started in a row before a waiting large one; 0 = 4 */
    /* Run once on the render thread right after the backend opened (e.g. test render, scene
     * JSON cache). Its return value becomes srv_queue_ready(). NULL = ready when opened. */
    bool (*on_open)(srv_queue *q, srv_backend *b, void *user);
    /* Called on the render thread after every render (metrics). May be NULL. */
    void (*on_rendered)(srv_job *job, void *user);
    void *user;
} srv_queue_desc;

enum { SRV_QUEUE_OK = 0, SRV_QUEUE_FULL = 1, SRV_QUEUE_CLOSED = 2 };

/* One 1080p frame: the default frame (1280x720) and anything up to a 1080p single frame are
 * small; accumulated or larger frames are large. */
#define SRV_QUEUE_SMALL_COST (1920ull * 1080ull)

/* What a frame costs the render thread: pixels x sub-frames (render time is about linear in it). */
uint64_t srv_job_cost(const nc_frame_params *p);

/* Starts the render thread and the encode workers, and waits until the backend is open (or
 * failed). Returns NULL only when threads or memory cannot be had; a backend that failed to open
 * gives a queue whose srv_queue_open_status() says why and which refuses nothing but renders
 * nothing (jobs complete with that status). */
srv_queue *srv_queue_create(const srv_queue_desc *desc);
/* Finishes every job already accepted, then stops the threads and destroys the backend. */
void srv_queue_destroy(srv_queue *q);

/* Any thread. Takes ownership of job on SRV_QUEUE_OK only. */
int srv_queue_submit(srv_queue *q, srv_job *job);
/* Refuse new work from now on (shutdown); accepted jobs still finish. */
void srv_queue_close(srv_queue *q);
/* Any thread: nobody waits for job any more. A waiting job leaves the queue (its done callback
 * runs on an encode worker with RN_ERR_CANCELLED); the running one stops at its next sub-frame
 * (RN_ERR_CANCELLED unless it had finished). False when job is neither waiting nor rendering
 * (already rendered: its done callback runs as usual). job must not have been handed to its done
 * callback yet (the caller knows: the callback is what ends its interest). */
bool srv_queue_cancel(srv_queue *q, srv_job *job);
/* Shutdown: close, and cancel every waiting job and the running render as above. Returns how
 * many jobs were cancelled. */
int srv_queue_cancel_all(srv_queue *q);
/* Wait up to timeout_ms until no job waits, renders or waits to be encoded. True when idle. */
bool srv_queue_wait_idle(srv_queue *q, double timeout_ms);

srv_job *srv_job_new(void);
void srv_job_free(srv_job *job);

rn_status srv_queue_open_status(const srv_queue *q);
bool srv_queue_ready(const srv_queue *q); /* opened, on_open succeeded, device not lost */
int srv_queue_depth(srv_queue *q);        /* jobs waiting to render */
int srv_queue_capacity(const srv_queue *q);
const char *srv_queue_device_name(const srv_queue *q); /* "" until open */
const char *srv_queue_build_id(const srv_queue *q);
uint32_t srv_queue_effects_implemented(const srv_queue *q);
uint64_t srv_queue_rendered(srv_queue *q); /* frames rendered so far */
/* Any thread (encode workers): the backend's encoder. RN_ERR_UNSUPPORTED without one. */
rn_status srv_queue_encode(const srv_queue *q, const nc_frame_params *p, const rn_frame *f,
                           uint8_t **out, size_t *len);

double srv_now_ms(void); /* CLOCK_MONOTONIC in milliseconds */

#endif
