/* test_srv_queue.c — unit test of the render queue (server/srv_queue.c) with a deterministic
 * fake backend whose render time is controlled by the test: FIFO order, one render at a time on
 * one thread, the bound (SRV_QUEUE_FULL), encode overlapping the next render, failure statuses
 * passed through, close refusing new work while accepted work finishes; cost classes (small jobs
 * overtake large ones, but never more than small_burst in a row), cancellation of a waiting and
 * of the running job, and shutdown's cancel_all. No GPU, no HTTP. */
#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "nc_test.h"
#include "srv_queue.h"

typedef struct fake {
    atomic_int delay_ms;  /* tests change it while the render thread reads it */
    atomic_int in_render; /* renders running now: must never exceed 1 */
    atomic_int max_in_render;
    pthread_t render_thread;
    atomic_int thread_mismatch;
    atomic_int renders;
    atomic_int fail_next;
    const atomic_bool *cancel; /* the queue's flag (set_cancel), checked every "sub-frame" */
    atomic_int cancelled;      /* renders that stopped on it */
} fake;

static fake g_fake; /* the fake backend's state; only this test's backend uses it */

static void sleep_ms(int ms) {
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static rn_status f_render(void *impl, const nc_frame_params *p, rn_frame *out) {
    fake *f = impl;
    if (!pthread_equal(pthread_self(), f->render_thread)) atomic_fetch_add(&f->thread_mismatch, 1);
    int now = atomic_fetch_add(&f->in_render, 1) + 1;
    if (now > atomic_load(&f->max_in_render)) atomic_store(&f->max_in_render, now);
    /* sub-frames of 5 ms (or one of delay_ms when shorter), with the cancel flag between */
    bool stop = false;
    int delay = f->delay_ms; /* as it was when the render began: tests change it meanwhile */
    for (int t = 0; t < delay && !stop; t += 5) {
        if (f->cancel && atomic_load(f->cancel)) stop = true;
        else sleep_ms(delay - t < 5 ? delay - t : 5);
    }
    atomic_fetch_sub(&f->in_render, 1);
    if (stop) {
        atomic_fetch_add(&f->cancelled, 1);
        memset(out, 0, sizeof *out);
        return RN_ERR_CANCELLED;
    }
    atomic_fetch_add(&f->renders, 1);
    if (atomic_exchange(&f->fail_next, 0)) return RN_ERR_VULKAN;
    memset(out, 0, sizeof *out);
    out->width = p->width;
    out->height = p->height;
    out->rgba8 = calloc((size_t)p->width * (size_t)p->height, 4);
    out->pass_count = 1;
    snprintf(out->passes[0].name, sizeof out->passes[0].name, "fake");
    out->passes[0].gpu_ms = f->delay_ms;
    out->rgba8[0] = (uint8_t)p->seed; /* lets the test check which params were rendered */
    return out->rgba8 ? RN_OK : RN_ERR_NO_MEMORY;
}
static void f_release(void *impl, rn_frame *fr) {
    (void)impl;
    free(fr->rgba8);
    memset(fr, 0, sizeof *fr);
}
static const char *f_name(void *impl) {
    (void)impl;
    return "fake device";
}
static const char *f_build(void *impl) {
    (void)impl;
    return "fake-build";
}
static char *f_scene(void *impl, nc_scene_id s) {
    (void)impl;
    (void)s;
    return NULL;
}
static uint32_t f_fx(void *impl) {
    (void)impl;
    return 0x3;
}
static bool f_lost(void *impl) {
    (void)impl;
    return false;
}
static void f_destroy(void *impl) { (void)impl; }
static void f_set_cancel(void *impl, const atomic_bool *flag) { ((fake *)impl)->cancel = flag; }

static rn_status f_open(const srv_backend_desc *d, srv_backend *out) {
    (void)d;
    g_fake.render_thread = pthread_self();
    *out = (srv_backend){.impl = &g_fake,
                         .render = f_render,
                         .frame_release = f_release,
                         .device_name = f_name,
                         .build_id = f_build,
                         .scene_json = f_scene,
                         .effects_implemented = f_fx,
                         .device_lost = f_lost,
                         .destroy = f_destroy,
                         .set_cancel = f_set_cancel};
    return RN_OK;
}
static rn_status f_open_fail(const srv_backend_desc *d, srv_backend *out) {
    (void)d;
    (void)out;
    return RN_ERR_NO_DEVICE;
}

typedef struct done_log {
    pthread_mutex_t mu;
    int n;
    int seeds[256];
    rn_status status[256];
    double t_done[256], t_render_end[256];
    int encode_ms;
} done_log;
static done_log g_log = {.mu = PTHREAD_MUTEX_INITIALIZER};

static void on_done(srv_job *job) {
    if (g_log.encode_ms) sleep_ms(g_log.encode_ms); /* an "encode" */
    pthread_mutex_lock(&g_log.mu);
    int i = g_log.n++;
    g_log.seeds[i] = job->status == RN_OK ? job->frame.rgba8[0] : -1;
    g_log.status[i] = job->status;
    g_log.t_render_end[i] = job->t_render_end;
    g_log.t_done[i] = srv_now_ms();
    pthread_mutex_unlock(&g_log.mu);
    srv_job_free(job);
}

static srv_job *mk_job(int seed) {
    srv_job *j = srv_job_new();
    api_params_defaults(&j->params);
    j->params.width = 16;
    j->params.height = 16;
    j->params.seed = (uint32_t)seed;
    j->done = on_done;
    return j;
}

/* A job of cost w x h x accumulate (the queue's class bound is set per test). */
static srv_job *mk_cost_job(int seed, int w, int h, int accumulate) {
    srv_job *j = mk_job(seed);
    j->params.width = w;
    j->params.height = h;
    j->params.accumulate = accumulate;
    return j;
}

static void wait_done(int n) {
    for (int i = 0; i < 2000; i++) {
        pthread_mutex_lock(&g_log.mu);
        int k = g_log.n;
        pthread_mutex_unlock(&g_log.mu);
        if (k >= n) return;
        sleep_ms(5);
    }
}

static void reset(int delay, int encode_ms) {
    memset(&g_fake, 0, sizeof g_fake);
    g_fake.delay_ms = delay;
    pthread_mutex_lock(&g_log.mu);
    g_log.n = 0;
    g_log.encode_ms = encode_ms;
    pthread_mutex_unlock(&g_log.mu);
}

static bool wait_ready(srv_queue *q) {
    for (int i = 0; i < 200 && !srv_queue_ready(q); i++) sleep_ms(5);
    return srv_queue_ready(q);
}

static atomic_int g_hook_release;
static bool slow_hook(srv_queue *q, srv_backend *b, void *user) {
    (void)q, (void)b, (void)user;
    while (!atomic_load(&g_hook_release)) sleep_ms(2);
    return true;
}

/* The creator does not wait for the first-render hook; readiness follows it. */
static void test_ready_after_hook(void) {
    reset(1, 0);
    atomic_store(&g_hook_release, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){.open = f_open, .on_open = slow_hook});
    NC_REQUIRE(q);
    NC_CHECK(srv_queue_open_status(q) == RN_OK);
    NC_CHECK(!srv_queue_ready(q));
    NC_CHECK(srv_queue_submit(q, mk_job(3)) == SRV_QUEUE_OK); /* waits in the queue meanwhile */
    atomic_store(&g_hook_release, 1);
    NC_CHECK(wait_ready(q));
    wait_done(1);
    NC_CHECK(g_log.n == 1 && g_log.seeds[0] == 3);
    srv_queue_destroy(q);
}

static void test_fifo_single_thread(void) {
    reset(5, 0);
    srv_queue *q =
        srv_queue_create(&(srv_queue_desc){.open = f_open, .capacity = 64, .encode_threads = 1});
    NC_REQUIRE(q);
    NC_CHECK(wait_ready(q));
    NC_CHECK(!strcmp(srv_queue_device_name(q), "fake device"));
    NC_CHECK(srv_queue_effects_implemented(q) == 0x3);
    for (int i = 0; i < 20; i++) NC_CHECK(srv_queue_submit(q, mk_job(i)) == SRV_QUEUE_OK);
    wait_done(20);
    NC_CHECK(g_log.n == 20);
    for (int i = 0; i < g_log.n; i++)
        NC_CHECKF(g_log.seeds[i] == i, "job %d got seed %d", i, g_log.seeds[i]);
    NC_CHECK(atomic_load(&g_fake.max_in_render) == 1);
    NC_CHECK(atomic_load(&g_fake.thread_mismatch) == 0);
    NC_CHECK(srv_queue_rendered(q) == 20);
    srv_queue_destroy(q);
}

static void test_bound(void) {
    reset(50, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){.open = f_open, .capacity = 3});
    NC_REQUIRE(q);
    int ok = 0, full = 0;
    for (int i = 0; i < 10; i++) {
        srv_job *j = mk_job(i);
        int rc = srv_queue_submit(q, j);
        if (rc == SRV_QUEUE_OK) ok++;
        else if (rc == SRV_QUEUE_FULL) full++, srv_job_free(j);
    }
    /* one job may already be rendering (not counted), three wait: 3 or 4 accepted */
    NC_CHECKF(ok >= 3 && ok <= 4, "accepted %d", ok);
    NC_CHECK(full == 10 - ok);
    NC_CHECK(srv_queue_depth(q) <= 3);
    wait_done(ok);
    NC_CHECK(g_log.n == ok);
    NC_CHECK(srv_queue_depth(q) == 0);
    NC_CHECK(srv_queue_submit(q, mk_job(99)) == SRV_QUEUE_OK); /* room again */
    wait_done(ok + 1);
    srv_queue_destroy(q);
}

/* With encode as slow as render, N frames take about N*render, not N*(render+encode). */
static void test_encode_overlaps_render(void) {
    reset(40, 40);
    srv_queue *q =
        srv_queue_create(&(srv_queue_desc){.open = f_open, .capacity = 16, .encode_threads = 2});
    NC_REQUIRE(q);
    double t0 = srv_now_ms();
    for (int i = 0; i < 8; i++) NC_CHECK(srv_queue_submit(q, mk_job(i)) == SRV_QUEUE_OK);
    wait_done(8);
    double dt = srv_now_ms() - t0;
    NC_CHECK(g_log.n == 8);
    /* serial would be 8*80 = 640 ms; overlapped about 8*40+40 = 360 ms */
    NC_CHECKF(dt < 560, "8 frames took %.0f ms: encoding did not overlap rendering", dt);
    srv_queue_destroy(q);
}

static void test_failure_passes_through(void) {
    reset(1, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){.open = f_open});
    NC_REQUIRE(q);
    atomic_store(&g_fake.fail_next, 1);
    NC_CHECK(srv_queue_submit(q, mk_job(1)) == SRV_QUEUE_OK);
    NC_CHECK(srv_queue_submit(q, mk_job(2)) == SRV_QUEUE_OK);
    wait_done(2);
    NC_CHECK(g_log.n == 2);
    NC_CHECK(g_log.status[0] == RN_ERR_VULKAN && g_log.seeds[0] == -1);
    NC_CHECK(g_log.status[1] == RN_OK && g_log.seeds[1] == 2);
    srv_queue_destroy(q);
}

static void test_close_drains(void) {
    reset(20, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){.open = f_open});
    NC_REQUIRE(q);
    for (int i = 0; i < 5; i++) NC_CHECK(srv_queue_submit(q, mk_job(i)) == SRV_QUEUE_OK);
    srv_queue_close(q);
    NC_CHECK(!srv_queue_ready(q));
    srv_job *j = mk_job(7);
    NC_CHECK(srv_queue_submit(q, j) == SRV_QUEUE_CLOSED);
    srv_job_free(j);
    srv_queue_destroy(q); /* returns after the five accepted jobs were rendered and handed on */
    NC_CHECK(g_log.n == 5);
}

static void test_open_failure(void) {
    reset(1, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){.open = f_open_fail});
    NC_REQUIRE(q);
    NC_CHECK(srv_queue_open_status(q) == RN_ERR_NO_DEVICE);
    NC_CHECK(!srv_queue_ready(q));
    NC_CHECK(srv_queue_submit(q, mk_job(1)) == SRV_QUEUE_OK);
    wait_done(1);
    NC_CHECK(g_log.n == 1 && g_log.status[0] == RN_ERR_NO_DEVICE);
    srv_queue_destroy(q);
}

/* Small jobs overtake waiting large ones, at most small_burst in a row; FIFO within a class; every
 * large one still renders. A blocker job holds the render thread while the queue fills. */
static void test_cost_classes(void) {
    reset(30, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){
        .open = f_open, .capacity = 64, .encode_threads = 1, .small_cost = 1000, .small_burst = 2});
    NC_REQUIRE(q);
    NC_CHECK(wait_ready(q));
    NC_CHECK(srv_queue_submit(q, mk_cost_job(0, 16, 16, 1)) == SRV_QUEUE_OK); /* the blocker */
    sleep_ms(10);
    g_fake.delay_ms = 1;
    /* large 100..102 first, then small 1..6 */
    for (int i = 0; i < 3; i++)
        NC_CHECK(srv_queue_submit(q, mk_cost_job(100 + i, 32, 32, 2)) == SRV_QUEUE_OK);
    for (int i = 1; i <= 6; i++)
        NC_CHECK(srv_queue_submit(q, mk_cost_job(i, 16, 16, 1)) == SRV_QUEUE_OK);
    wait_done(10);
    NC_CHECK(g_log.n == 10);
    /* two small, one large, two small, one large, two small, the last large */
    static const int want[10] = {0, 1, 2, 100, 3, 4, 101, 5, 6, 102};
    for (int i = 0; i < g_log.n; i++)
        NC_CHECKF(g_log.seeds[i] == want[i], "position %d: seed %d, want %d", i, g_log.seeds[i],
                  want[i]);
    NC_CHECK(srv_job_cost(&(nc_frame_params){.width = 10, .height = 20, .accumulate = 3}) == 600);
    NC_CHECK(srv_job_cost(&(nc_frame_params){.width = 10, .height = 20, .accumulate = 0}) == 200);
    srv_queue_destroy(q);
}

/* A waiting job cancelled leaves the queue at once (done with RN_ERR_CANCELLED, never rendered);
 * the running one stops at its next sub-frame; a job already done is not found. */
static void test_cancel(void) {
    reset(2000, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){.open = f_open, .encode_threads = 1});
    NC_REQUIRE(q);
    NC_CHECK(wait_ready(q));
    srv_job *running = mk_job(1), *waiting = mk_job(2);
    NC_CHECK(srv_queue_submit(q, running) == SRV_QUEUE_OK);
    for (int i = 0; i < 200 && atomic_load(&g_fake.in_render) == 0; i++) sleep_ms(2);
    NC_CHECK(srv_queue_submit(q, waiting) == SRV_QUEUE_OK);
    NC_CHECK(srv_queue_submit(q, mk_job(3)) == SRV_QUEUE_OK);
    NC_CHECK(srv_queue_depth(q) == 2);
    double t0 = srv_now_ms();
    NC_CHECK(srv_queue_cancel(q, waiting));
    wait_done(1);
    NC_CHECK(g_log.n == 1 && g_log.seeds[0] == -1 && g_log.status[0] == RN_ERR_CANCELLED);
    NC_CHECK(srv_queue_depth(q) == 1);
    NC_CHECK(srv_queue_cancel(q, running));
    wait_done(2);
    double dt = srv_now_ms() - t0;
    NC_CHECK(g_log.n >= 2 && g_log.status[1] == RN_ERR_CANCELLED);
    NC_CHECKF(dt < 500, "the running 2 s job took %.0f ms to stop", dt);
    NC_CHECK(atomic_load(&g_fake.cancelled) == 1);
    g_fake.delay_ms = 1;
    wait_done(3); /* the next job is not cancelled by the flag left from the last */
    NC_CHECK(g_log.n == 3 && g_log.status[2] == RN_OK && g_log.seeds[2] == 3);
    NC_CHECK(srv_queue_rendered(q) == 1); /* cancelled ones are not rendered frames */
    NC_CHECK(srv_queue_wait_idle(q, 1000));
    srv_queue_destroy(q);
}

/* Shutdown: cancel_all closes, cancels the waiting jobs and the running render; every done
 * callback runs, and the queue is idle within a sub-frame, not after the renders. */
static void test_cancel_all(void) {
    reset(3000, 0);
    srv_queue *q = srv_queue_create(&(srv_queue_desc){.open = f_open});
    NC_REQUIRE(q);
    NC_CHECK(wait_ready(q));
    for (int i = 0; i < 4; i++) NC_CHECK(srv_queue_submit(q, mk_job(i)) == SRV_QUEUE_OK);
    for (int i = 0; i < 200 && atomic_load(&g_fake.in_render) == 0; i++) sleep_ms(2);
    NC_CHECK(!srv_queue_wait_idle(q, 20));
    double t0 = srv_now_ms();
    NC_CHECK(srv_queue_cancel_all(q) == 4);
    srv_job *j = mk_job(9);
    NC_CHECK(srv_queue_submit(q, j) == SRV_QUEUE_CLOSED);
    srv_job_free(j);
    NC_CHECK(srv_queue_wait_idle(q, 2000));
    double dt = srv_now_ms() - t0;
    NC_CHECKF(dt < 500, "idle %.0f ms after cancel_all", dt);
    NC_CHECK(g_log.n == 4);
    for (int i = 0; i < g_log.n; i++) NC_CHECK(g_log.status[i] == RN_ERR_CANCELLED);
    srv_queue_destroy(q);
}

int main(void) {
    NC_RUN(test_fifo_single_thread);
    NC_RUN(test_ready_after_hook);
    NC_RUN(test_bound);
    NC_RUN(test_encode_overlaps_render);
    NC_RUN(test_failure_passes_through);
    NC_RUN(test_close_drains);
    NC_RUN(test_open_failure);
    NC_RUN(test_cost_classes);
    NC_RUN(test_cancel);
    NC_RUN(test_cancel_all);
    return nc_test_finish();
}
