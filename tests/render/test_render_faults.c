/* test_render_faults.c — render.faults: the renderer's error paths, by fault injection
 * (renderer/rn_fault.h). For each of three small requests (a 96x64 street PNG, the same as an
 * EXR with every layer, and accumulate=2) and each fault kind (the Nth host allocation, the Nth
 * Vulkan object creation or memory allocation), with every cache dropped first so the frame
 * allocates all a first frame does, for N = 1, 2, ... until a frame no longer reaches an Nth call:
 * the faulted frame answers a clean status (RN_ERR_NO_MEMORY, or RN_OK with textures reported
 * missing when the fault hit the scene's texture upload; never a crash, a lost device or an
 * internal error), device memory in use is back to its baseline once the caches are dropped (no
 * leak on the failure path), and the next, unfaulted frame is RN_OK and bit-identical to a
 * reference rendered before any fault. The first request also rebuilds the scene each time, so
 * the scene's generation and upload are faulted too. Then: renderer creation failing at its Nth
 * host allocation (every one) and Nth Vulkan creation (a spread of them) returns a clean error
 * and frees everything (ASan's leak check in the sanitizer build); a fence wait that times out
 * marks the device lost for good (RN_ERR_DEVICE_LOST now and later, nothing stuck); a graph that
 * does not compile is RN_ERR_INTERNAL. Runs in the ASan/UBSan configuration too (label unit). */
#include <dlfcn.h>

#include "../../renderer/rn_fault.h"
#include "rt_common.h"

typedef struct req {
    const char *name, *query;
    bool cold_scene; /* drop the uploaded scene too: its build and upload are faulted as well */
    nc_frame_params p;
    rn_frame ref;
} req;

/* Without ibl: a frame with it after a cache drop first builds the reflection probes, 24 small
 * frames of their own, whose thousands of allocation points each cost a probe build here;
 * render.ibl faults that build on its own, at a spread of its points. */
static req reqs[] = {
    {"street png", "scene=street&width=96&height=64&effects=all,-ibl", true, {0}, {0}},
    {"street exr", "scene=street&width=96&height=64&format=exr&effects=all,-ibl", false, {0}, {0}},
    {"accumulate",
     "scene=street&width=96&height=64&accumulate=2&effects=all,-ibl",
     false,
     {0},
     {0}},
};
#define NREQ (sizeof reqs / sizeof reqs[0])

static uint64_t points[RN_FAULT_KIND_COUNT]; /* allocation points hit, summed over requests */
static unsigned tried[RN_FAULT_KIND_COUNT];  /* of which faulted */

/* Quick mode (the ASan/UBSan build, or RT_FAULT_QUICK=1): few enough points for the sanitizer
 * run to stay near 30 s, where one cold frame (scene rebuilt) takes 2.5 s. */
#if defined(__SANITIZE_ADDRESS__)
static const bool quick_build = true;
#else
static const bool quick_build = false;
#endif
static bool quick(void) { return quick_build || getenv("RT_FAULT_QUICK"); }

/* Which N to fault next. RT_FAULT_STRIDE=1: every one (minutes: each cold frame rebuilds the
 * scene, ~0.7 s). Default: the first four, then every 7th on a cold scene and every 3rd on a
 * warm one. Quick: 1, 61, 121... on a cold scene; 1, 2, 10, 18... on a warm one. */
static uint64_t next_n(uint64_t n, bool cold) {
    const char *e = getenv("RT_FAULT_STRIDE");
    if (e && atoi(e) > 0) {
        if (atoi(e) == 1) alarm(3600); /* exhaustive: past the per-test watchdog */
        return n + (uint64_t)atoi(e);
    }
    if (quick()) return cold ? n + 60 : n < 2 ? n + 1 : n + 8;
    return n < 4 ? n + 1 : n + (cold ? 7 : 3);
}

static bool same_buf(const void *a, const void *b, size_t n) {
    if (!a || !b) return a == b;
    return !memcmp(a, b, n);
}

/* Every buffer of the frame the same as the reference's. */
static bool same_frame(const rn_frame *a, const rn_frame *b) {
    if (a->width != b->width || a->height != b->height) return false;
    size_t px = (size_t)a->width * a->height;
    return same_buf(a->rgba8, b->rgba8, px * 4) && same_buf(a->hdr, b->hdr, px * 16) &&
           same_buf(a->depth, b->depth, px * 4) && same_buf(a->normal, b->normal, px * 12) &&
           same_buf(a->albedo, b->albedo, px * 12) && same_buf(a->coc, b->coc, px * 4);
}

static uint64_t live_bytes(void) {
    rn_memory_stats m;
    rn_renderer_memory_stats(rt_r, &m);
    return m.bytes_live;
}

static const char *const kind_names[RN_FAULT_KIND_COUNT] = {"host", "vulkan", "fence", "graph",
                                                            "textures"};

static void fault_frames(rn_fault_kind kind) {
    rn_renderer_drop_caches(rt_r, true);
    uint64_t base = live_bytes();
    for (size_t q = 0; q < NREQ; q++) {
        req *R = &reqs[q];
        uint64_t n = 1, calls = 0;
        for (;; n = next_n(n, R->cold_scene)) {
            rn_renderer_drop_caches(rt_r, R->cold_scene);
            if (!R->cold_scene && n == 1) { /* the scene stays: load it unfaulted first */
                rn_frame w;
                NC_REQUIRE(rn_render(rt_r, &R->p, &w) == RN_OK);
                rn_frame_release(&w);
                rn_renderer_drop_caches(rt_r, false);
            }
            rn_frame f;
            rn_fault_arm(kind, n);
            rn_status st = rn_render(rt_r, &R->p, &f);
            bool fired = rn_fault_fired(kind);
            calls = rn_fault_calls(kind);
            rn_fault_disarm_all();
            if (!fired) { /* no Nth call: this frame is whole */
                NC_CHECKF(st == RN_OK && same_frame(&f, &R->ref) && !f.textures_missing,
                          "%s, %s N=%llu unfired: %s", R->name, kind_names[kind],
                          (unsigned long long)n, rn_status_str(st));
                rn_frame_release(&f);
                break;
            }
            /* RN_OK: the failure was absorbed (the texture thread's scratch: the other thread
             * does its jobs) and the frame is whole, or textures are stand-ins and it says so */
            tried[kind]++;
            bool degraded = st == RN_OK && f.textures_missing;
            NC_CHECKF(st == RN_ERR_NO_MEMORY || degraded ||
                          (st == RN_OK && same_frame(&f, &R->ref)),
                      "%s, %s fault %llu: %s%s", R->name, kind_names[kind], (unsigned long long)n,
                      rn_status_str(st), st == RN_OK ? ", a different frame" : "");
            if (degraded)
                NC_CHECKF((f.effects_missing & NC_FX_BIT(NC_FX_WET)) != 0,
                          "%s: textures missing but wet not reported", R->name);
            rn_frame_release(&f);
            NC_CHECKF(!rn_renderer_device_lost(rt_r), "%s, %s fault %llu lost the device", R->name,
                      kind_names[kind], (unsigned long long)n);
            if (R->cold_scene) {
                /* nothing of the failed frame may stay allocated */
                rn_renderer_drop_caches(rt_r, true);
                NC_CHECKF(live_bytes() == base,
                          "%s, %s fault %llu: %llu bytes of device memory "
                          "left after dropping the caches (baseline %llu)",
                          R->name, kind_names[kind], (unsigned long long)n,
                          (unsigned long long)live_bytes(), (unsigned long long)base);
            }
            /* the next frame renders, exactly as before any fault */
            st = rn_render(rt_r, &R->p, &f);
            NC_CHECKF(st == RN_OK && same_frame(&f, &R->ref) && !f.textures_missing &&
                          !f.effects_missing,
                      "%s, frame after %s fault %llu: %s, %s", R->name, kind_names[kind],
                      (unsigned long long)n, rn_status_str(st),
                      st == RN_OK ? "differs from the reference" : "failed");
            rn_frame_release(&f);
            if (nc_test_cur_fail_ > 8) return; /* enough to go on */
        }
        fprintf(stderr, "  %s: %llu %s allocation points\n", R->name, (unsigned long long)calls,
                kind_names[kind]);
        points[kind] += calls;
        NC_CHECKF(n > 1, "%s: no %s allocation was counted (hook not reached?)", R->name,
                  kind_names[kind]);
    }
    rn_renderer_drop_caches(rt_r, true);
    NC_CHECKF(live_bytes() == base, "device memory in use %llu after the %s faults, was %llu",
              (unsigned long long)live_bytes(), kind_names[kind], (unsigned long long)base);
}

static void test_host_faults(void) { fault_frames(RN_FAULT_HOST); }
static void test_vulkan_faults(void) { fault_frames(RN_FAULT_VULKAN); }

static void create_faults(rn_fault_kind kind) {
    rn_renderer_desc d = {.validate = true, .log = NULL};
    /* count the points once, then fail a spread of them: every create is a full pipeline build
     * on lavapipe (~2 s), and so is every point tried */
    rn_renderer *r = NULL;
    rn_fault_arm(kind, UINT64_MAX);
    rn_status st = rn_renderer_create(&d, &r);
    uint64_t total = rn_fault_calls(kind);
    rn_fault_disarm_all();
    NC_REQUIRE(st == RN_OK);
    rn_renderer_destroy(r);
    const char *e = getenv("RT_FAULT_STRIDE");
    uint64_t step = e && atoi(e) > 0 ? (uint64_t)atoi(e) : total / 3 + 1;
    /* quick: only the first three, which fail before the pipelines are built (cheap) */
    uint64_t last = quick() ? 3 : total;
    unsigned made = 0;
    for (uint64_t n = 1; n <= last; n = n < 3 ? n + 1 : n + step) {
        if (step == 1) alarm(3600);
        r = NULL;
        rn_fault_arm(kind, n);
        st = rn_renderer_create(&d, &r);
        bool fired = rn_fault_fired(kind);
        rn_fault_disarm_all();
        made++;
        NC_CHECKF(fired, "create: %s point %llu of %llu not reached", kind_names[kind],
                  (unsigned long long)n, (unsigned long long)total);
        /* RN_OK where the failure is absorbed (a texture thread's scratch; the street scene's
         * textures, stand-ins until the first frame builds them): that frame must be whole */
        NC_CHECKF((st == RN_ERR_NO_MEMORY && !r) || (st == RN_OK && r),
                  "create with %s fault %llu: %s", kind_names[kind], (unsigned long long)n,
                  rn_status_str(st));
        if (st == RN_OK && r) {
            rn_frame f;
            st = rn_render(r, &reqs[0].p, &f);
            NC_CHECKF(st == RN_OK && same_frame(&f, &reqs[0].ref) && !f.textures_missing,
                      "first frame after create with %s fault %llu: %s", kind_names[kind],
                      (unsigned long long)n, rn_status_str(st));
            rn_frame_release(&f);
            NC_CHECK(rn_renderer_validation_errors(r) == 0);
        }
        rn_renderer_destroy(r);
    }
    fprintf(stderr, "  create: %llu %s allocation points, %u faulted\n", (unsigned long long)total,
            kind_names[kind], made);
}

static void test_create_host_faults(void) { create_faults(RN_FAULT_HOST); }
static void test_create_vulkan_faults(void) { create_faults(RN_FAULT_VULKAN); }

/* A graph that does not compile is our bug: RN_ERR_INTERNAL, and the next frame renders. */
static void test_graph_internal(void) {
    rn_frame f;
    rn_fault_arm(RN_FAULT_GRAPH, 1);
    rn_status st = rn_render(rt_r, &reqs[0].p, &f);
    rn_fault_disarm_all();
    NC_CHECKF(st == RN_ERR_INTERNAL, "graph compile failure answered %s", rn_status_str(st));
    st = rn_render(rt_r, &reqs[0].p, &f);
    NC_CHECK(st == RN_OK && same_frame(&f, &reqs[0].ref));
    rn_frame_release(&f);
}

/* A fence wait that times out is a hung device: lost now and for every later frame, at once.
 * Warm, the frame's own wait times out; cold, the depth of field's one-shot bokeh upload. */
static void fence_timeout(bool warm) {
    rn_renderer_desc d = {.validate = true, .log = rt_log};
    rn_renderer *r = NULL;
    NC_REQUIRE(rn_renderer_create(&d, &r) == RN_OK);
    rn_frame f;
    if (warm) {
        NC_REQUIRE(rn_render(r, &reqs[0].p, &f) == RN_OK);
        rn_frame_release(&f);
    }
    rn_fault_arm(RN_FAULT_FENCE, 1);
    double t0 = rt_now_ms();
    rn_status st = rn_render(r, &reqs[0].p, &f);
    bool fired = rn_fault_fired(RN_FAULT_FENCE);
    rn_fault_disarm_all();
    NC_CHECK(fired);
    NC_CHECKF(st == RN_ERR_DEVICE_LOST, "timed-out fence answered %s", rn_status_str(st));
    NC_CHECK(rn_renderer_device_lost(r));
    st = rn_render(r, &reqs[0].p, &f);
    NC_CHECKF(st == RN_ERR_DEVICE_LOST, "the frame after a hung one answered %s",
              rn_status_str(st));
    fprintf(stderr, "  %s: hung frame and the next answered in %.0f ms\n", warm ? "warm" : "cold",
            rt_now_ms() - t0);
    NC_CHECKF(rn_renderer_validation_errors(r) == 0, "%u validation errors",
              rn_renderer_validation_errors(r));
    rn_renderer_destroy(r);
}

static void test_fence_timeout(void) {
    if (quick()) { /* the test renderer, last: no renderer to create */
        rn_frame f;
        rn_fault_arm(RN_FAULT_FENCE, 1);
        rn_status st = rn_render(rt_r, &reqs[0].p, &f);
        rn_fault_disarm_all();
        NC_CHECKF(st == RN_ERR_DEVICE_LOST, "timed-out fence answered %s", rn_status_str(st));
        NC_CHECK(rn_render(rt_r, &reqs[0].p, &f) == RN_ERR_DEVICE_LOST);
        return;
    }
    fence_timeout(true);
    fence_timeout(false);
}

int main(void) {
    if (quick_build) {
        /* the Vulkan loader unloads the driver and the validation layer at vkDestroyInstance;
         * memory they still point to from their globals would then read as leaked (it does for
         * every render test under LSan, 17 bytes a renderer). Keeping them loaded keeps those
         * roots, so what LSan reports is ours. */
        dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);
        dlopen("libVkLayer_khronos_validation.so", RTLD_NOW | RTLD_NODELETE);
    }
    rt_begin();
    double t0 = rt_now_ms();
    for (size_t q = 0; q < NREQ; q++) {
        if (!rt_params(&reqs[q].p, "%s", reqs[q].query) || !rt_render_p(&reqs[q].p, &reqs[q].ref))
            return rt_end();
    }
    if (getenv("RT_FAULT_PROBE")) { /* how many points each frame has, and its time */
        for (size_t q = 0; q < NREQ; q++)
            for (int k = 0; k < 2; k++) {
                rn_renderer_drop_caches(rt_r, reqs[q].cold_scene);
                rn_frame f;
                rn_fault_arm((rn_fault_kind)k, UINT64_MAX);
                double t1 = rt_now_ms();
                rn_render(rt_r, &reqs[q].p, &f);
                fprintf(stderr, "%s %s: %llu calls, %.0f ms\n", reqs[q].name, kind_names[k],
                        (unsigned long long)rn_fault_calls((rn_fault_kind)k), rt_now_ms() - t1);
                rn_fault_disarm_all();
                rn_frame_release(&f);
            }
    }
    RT_RUN(test_graph_internal);
    RT_RUN(test_host_faults);
    RT_RUN(test_vulkan_faults);
    RT_RUN(test_create_host_faults);
    RT_RUN(test_create_vulkan_faults);
    RT_RUN(test_fence_timeout);
    fprintf(stderr,
            "allocation points in the frames: %llu host (%u faulted), %llu vulkan (%u faulted);"
            " %.1f s\n",
            (unsigned long long)points[RN_FAULT_HOST], tried[RN_FAULT_HOST],
            (unsigned long long)points[RN_FAULT_VULKAN], tried[RN_FAULT_VULKAN],
            (rt_now_ms() - t0) * 1e-3);
    for (size_t q = 0; q < NREQ; q++) rn_frame_release(&reqs[q].ref);
    return rt_end();
}
