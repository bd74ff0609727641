/* rn_caches.c — rn_renderer_drop_caches: give back everything the renderer keeps between frames
 * so the next frame builds it again (memory pressure; and the fault-injection test, which needs
 * every frame to allocate what a first frame does): the graph's transients, each pass's caches
 * (its drop_caches: shadow maps, accumulation, readback buffer) and optionally the scenes; and
 * rn_renderer_trim, which does that for an idle renderer over its memory budget and gives empty
 * device-memory blocks back to the driver. */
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

uint64_t rn_renderer_trim(rn_renderer *r, uint64_t keep_bytes) {
    /* a hung device may still be using what the caches hold: leave everything to destroy */
    if (!r || !r->ctx.device || r->ctx.device_hung) return 0;
    rn_ctx *ctx = &r->ctx;
    rn_device_idle(ctx);
    uint64_t before = ctx->alloc.bytes_reserved, transients = r->transient_bytes;
    if (r->reset_when_idle) {
        /* after a frame over the transient budget only a new device gives back the host memory
         * lavapipe grew for it; that also frees every block, and keep_bytes has nothing left to
         * keep that the next frame would not make again */
        if (rn_renderer_reset_device(r) != RN_OK) return before;
        uint64_t after = r->ctx.alloc.bytes_reserved;
        rn_logf(&r->ctx.log, RN_LOG_DEBUG,
                "trim: device re-created after a frame over the budget: %.1f -> %.1f MiB reserved",
                before / 1048576.0, after / 1048576.0);
        return before > after ? before - after : 0;
    }
    /* the transients go first, whatever their size: they are most of what a frame keeps, and
     * the next frame's binder makes them again in a few milliseconds per 100 MiB */
    for (uint32_t t = 0; t < RN_MAX_TRANSIENTS; t++) {
        rn_transient *tr = &r->transients[t];
        if (!tr->in_use) continue;
        if (tr->kind == RN_RES_IMAGE) rn_image_destroy(ctx, &tr->image);
        else rn_buffer_destroy(ctx, &tr->buffer);
        memset(tr, 0, sizeof *tr);
    }
    r->transient_bytes = 0;
    uint32_t blocks = rn_mem_release_empty(ctx);
    /* the passes' caches (readback buffer and accumulation, sized by the largest frame; shadow
     * maps) only when still over the budget: small frames keep their shadow maps */
    bool dropped = ctx->alloc.bytes_reserved > keep_bytes;
    if (dropped) {
        rn_renderer_drop_caches(r, false);
        blocks += rn_mem_release_empty(ctx);
    }
    uint64_t after = ctx->alloc.bytes_reserved;
    rn_logf(&ctx->log, RN_LOG_DEBUG,
            "trim: device memory %.1f -> %.1f MiB reserved (%.1f MiB of transients%s), %u blocks "
            "freed",
            before / 1048576.0, after / 1048576.0, transients / 1048576.0,
            dropped ? ", pass caches dropped" : "", blocks);
    return before - after;
}
