/* rn_caches.c — rn_renderer_drop_caches: give back everything the renderer keeps between frames
 * so the next frame builds it again (memory pressure; and the fault-injection test, which needs
 * every frame to allocate what a first frame does): the graph's transients, each pass's caches
 * (its drop_caches: shadow maps, accumulation, readback buffer) and optionally the scenes. */
#include <string.h>

#include "rn_internal.h"

void rn_renderer_drop_caches(rn_renderer *r, bool scenes) {
    if (!r || !r->ctx.device) return;
    rn_ctx *ctx = &r->ctx;
    rn_device_idle(ctx);
    for (uint32_t t = 0; t < RN_MAX_TRANSIENTS; t++) {
        rn_transient *tr = &r->transients[t];
        if (!tr->in_use) continue;
        if (tr->kind == RN_RES_IMAGE) rn_image_destroy(ctx, &tr->image);
        else rn_buffer_destroy(ctx, &tr->buffer);
        memset(tr, 0, sizeof *tr);
    }
    r->transient_bytes = 0;
    for (uint32_t i = 0; i < r->pass_count; i++)
        if (r->passes[i].desc->drop_caches) r->passes[i].desc->drop_caches(r, r->passes[i].state);
    if (scenes)
        for (int i = 0; i < NC_SCENE_COUNT; i++) rn_gpu_scene_destroy(r, &r->scenes[i]);
}
