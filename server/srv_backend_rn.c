/* srv_backend_rn.c — the production backend: the real rn_renderer behind srv_backend. Opened
 * on the render thread by srv_queue, which is then the only thread that calls into it. */
#include "srv_backend.h"

#include <stdlib.h>

#include "../renderer/rn_fault.h"
#include "../renderer/rn_heap.h"

static rn_status b_render(void *impl, const nc_frame_params *p, rn_frame *out) {
    return rn_render(impl, p, out);
}
static void b_frame_release(void *impl, rn_frame *f) {
    (void)impl;
    rn_frame_release(f);
}
static const char *b_device_name(void *impl) { return rn_renderer_device_name(impl); }
static const char *b_build_id(void *impl) { return rn_renderer_build_id(impl); }
static char *b_scene_json(void *impl, nc_scene_id s) { return rn_scene_json(impl, s); }
static uint32_t b_effects(void *impl) { return rn_renderer_effects_implemented(impl); }
static bool b_device_lost(void *impl) { return rn_renderer_device_lost(impl); }
static void b_destroy(void *impl) { rn_renderer_destroy(impl); }
static void b_trim(void *impl) {
    /* lavapipe's device memory and its per-draw bins are host heap: both go back, so an idle
     * server's RSS returns to what a frame within the budget needs */
    rn_renderer_trim(impl, RN_TRIM_KEEP_DEFAULT);
    rn_heap_trim();
}
static rn_status b_encode(void *impl, const nc_frame_params *p, const rn_frame *f, uint8_t **out,
                          size_t *len) {
    return rn_frame_encode(impl, p, f, out, len, NULL);
}

static rn_status b_render_progressive(void *impl, const nc_frame_params *p, uint32_t first,
                                      uint32_t last, rn_frame *out) {
    return rn_render_progressive(impl, p, first, last, out);
}

static void b_set_cancel(void *impl, const atomic_bool *flag) {
    rn_renderer_set_cancel(impl, flag);
}

rn_status srv_backend_rn_open(const srv_backend_desc *desc, srv_backend *out) {
    rn_renderer_desc rd = {
        .device = desc->device,
        .validate = desc->validate,
        .log = desc->log,
        .log_user = desc->log_user,
        .head_gltf = desc->head_gltf,
    };
    /* tests only: faults to inject from the renderer's creation on (rn_fault.h) */
    const char *fault = getenv("NOCTURNE_FAULT_OPEN");
    if (fault && *fault && !rn_fault_arm_spec(fault) && desc->log)
        desc->log(desc->log_user, RN_LOG_ERROR, "NOCTURNE_FAULT_OPEN: spec not understood");
    rn_renderer *r = NULL;
    rn_status st = rn_renderer_create(&rd, &r);
    if (st != RN_OK) return st;
    *out = (srv_backend){
        .impl = r,
        .render = b_render,
        .frame_release = b_frame_release,
        .device_name = b_device_name,
        .build_id = b_build_id,
        .scene_json = b_scene_json,
        .effects_implemented = b_effects,
        .device_lost = b_device_lost,
        .destroy = b_destroy,
        .trim = b_trim,
        .encode = b_encode,
        .set_cancel = b_set_cancel,
        .render_progressive = b_render_progressive,
    };
    return RN_OK;
}
