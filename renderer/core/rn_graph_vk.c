/* rn_graph_vk.c — realises a compiled rn_graph on the device: binds each physical slot to a
 * cached transient image/buffer (reused across frames of the same size, evicted when unused or
 * over budget, all released after a frame that needed more than the budget), records every kept
 * pass with its barriers, a debug label and GPU timestamps. */
#include <stdio.h>
#include <string.h>

#include "rn_internal.h"

static bool desc_equal(const rn_image_desc *a, const rn_image_desc *b) {
    return a->format == b->format && a->width == b->width && a->height == b->height &&
           (a->layers ? a->layers : 1) == (b->layers ? b->layers : 1) &&
           (a->mips ? a->mips : 1) == (b->mips ? b->mips : 1) &&
           (a->samples ? a->samples : 1) == (b->samples ? b->samples : 1);
}

static void transient_free(rn_renderer *r, rn_transient *t) {
    if (t->kind == RN_RES_IMAGE) rn_image_destroy(&r->ctx, &t->image);
    else rn_buffer_destroy(&r->ctx, &t->buffer);
    r->transient_bytes -= t->bytes;
    memset(t, 0, sizeof *t);
}

static rn_status bind_slots(rn_renderer *r) {
    rn_graph *g = &r->graph;
    r->frame_index++;
    for (uint32_t i = 0; i < RN_MAX_TRANSIENTS; i++) r->transients[i].claimed = false;
    for (uint32_t s = 0; s < g->physical_count && s < RN_GRAPH_MAX_RESOURCES; s++)
        r->slot_to_transient[s] = UINT32_MAX;

    for (uint32_t i = 0; i < g->resource_count; i++) {
        const rn_graph_resource *res = &g->resources[i];
        if (res->imported || !res->used) continue;
        uint32_t slot = res->physical;
        if (slot >= RN_GRAPH_MAX_RESOURCES || r->slot_to_transient[slot] != UINT32_MAX) continue;
        /* the compiler already unioned the usage of every alias sharing the slot */
        VkImageUsageFlags usage = res->kind == RN_RES_IMAGE ? g->physical_usage[slot] : 0;
        VkBufferUsageFlags busage = res->kind == RN_RES_BUFFER ? g->physical_buffer_usage[slot] : 0;
        uint32_t found = UINT32_MAX, free_idx = UINT32_MAX;
        for (uint32_t t = 0; t < RN_MAX_TRANSIENTS; t++) {
            rn_transient *tr = &r->transients[t];
            if (!tr->in_use) {
                if (free_idx == UINT32_MAX) free_idx = t;
                continue;
            }
            if (tr->claimed || tr->kind != res->kind) continue;
            if (res->kind == RN_RES_IMAGE && desc_equal(&tr->desc, &res->image) &&
                tr->usage == usage) {
                found = t;
                break;
            }
            if (res->kind == RN_RES_BUFFER && tr->buffer_size == res->buffer_size &&
                tr->buffer_usage == busage) {
                found = t;
                break;
            }
        }
        if (found == UINT32_MAX) {
            /* evict stale entries first when over budget */
            for (uint32_t t = 0; t < RN_MAX_TRANSIENTS && r->transient_bytes > RN_TRANSIENT_BUDGET;
                 t++) {
                rn_transient *tr = &r->transients[t];
                if (tr->in_use && !tr->claimed && tr->last_frame != r->frame_index)
                    transient_free(r, tr);
            }
            if (free_idx == UINT32_MAX)
                for (uint32_t t = 0; t < RN_MAX_TRANSIENTS; t++)
                    if (r->transients[t].in_use && !r->transients[t].claimed) {
                        transient_free(r, &r->transients[t]);
                        free_idx = t;
                        break;
                    }
            if (free_idx == UINT32_MAX) {
                rn_logf(&r->ctx.log, RN_LOG_ERROR, "frame graph: transient table full");
                return RN_ERR_NO_MEMORY;
            }
            rn_transient *tr = &r->transients[free_idx];
            memset(tr, 0, sizeof *tr);
            tr->kind = res->kind;
            char name[64];
            snprintf(name, sizeof name, "transient %s", res->name);
            if (res->kind == RN_RES_IMAGE) {
                tr->desc = res->image;
                tr->usage = usage;
                RN_TRY(rn_image_create(&r->ctx, &res->image, usage, name, &tr->image));
                tr->bytes = tr->image.mem.size;
            } else {
                tr->buffer_size = res->buffer_size;
                tr->buffer_usage = busage;
                RN_TRY(rn_buffer_create(&r->ctx, res->buffer_size, busage,
                                        VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, name, &tr->buffer));
                tr->bytes = tr->buffer.mem.size;
            }
            tr->in_use = true;
            r->transient_bytes += tr->bytes;
            r->transients_created++;
            found = free_idx;
        }
        r->transients[found].claimed = true;
        r->transients[found].last_frame = r->frame_index;
        r->slot_to_transient[slot] = found;
    }
    return RN_OK;
}

void rn_graph_vk_trim(rn_renderer *r) {
    /* Free what the last frames didn't use, so alternating sizes keep both sets but a one-off
     * large frame doesn't pin its memory. */
    for (uint32_t t = 0; t < RN_MAX_TRANSIENTS; t++) {
        rn_transient *tr = &r->transients[t];
        if (tr->in_use && tr->last_frame + 16 < r->frame_index) transient_free(r, tr);
    }
    /* A frame whose transients alone are over the budget (a very large one) gives them back at
     * once: kept, they would pin its memory until frames of other sizes evict them, and the
     * next such frame makes them again in a fraction of its own time. */
    if (r->transient_bytes <= RN_TRANSIENT_BUDGET) return;
    r->reset_when_idle = true; /* and lavapipe's rasteriser memory at the next idle trim */
    rn_logf(&r->ctx.log, RN_LOG_DEBUG, "transients: %.1f MiB over the %llu MiB budget, released",
            r->transient_bytes / 1048576.0, (unsigned long long)(RN_TRANSIENT_BUDGET >> 20));
    for (uint32_t t = 0; t < RN_MAX_TRANSIENTS; t++)
        if (r->transients[t].in_use) transient_free(r, &r->transients[t]);
    rn_mem_release_empty(&r->ctx);
}

void rn_graph_vk_destroy(rn_renderer *r) {
    for (uint32_t t = 0; t < RN_MAX_TRANSIENTS; t++)
        if (r->transients[t].in_use) transient_free(r, &r->transients[t]);
    if (r->timestamps) vkDestroyQueryPool(r->ctx.device, r->timestamps, NULL);
    r->timestamps = VK_NULL_HANDLE;
}

rn_image *rn_graph_vk_image(rn_renderer *r, rn_res res) {
    uint32_t i = rn_graph_resource_of(&r->graph, res);
    if (i == RN_GRAPH_NONE) return NULL;
    rn_graph_resource *gr = &r->graph.resources[i];
    if (gr->imported) return gr->external;
    /* a declared, used resource always has a slot the binder filled */
    if (NEVER(gr->physical >= RN_GRAPH_MAX_RESOURCES)) return NULL;
    uint32_t t = r->slot_to_transient[gr->physical];
    return NEVER(t == UINT32_MAX) ? NULL : &r->transients[t].image;
}

rn_buffer *rn_graph_vk_buffer(rn_renderer *r, rn_res res) {
    uint32_t i = rn_graph_resource_of(&r->graph, res);
    if (i == RN_GRAPH_NONE) return NULL;
    rn_graph_resource *gr = &r->graph.resources[i];
    if (gr->imported) return gr->external;
    if (NEVER(gr->physical >= RN_GRAPH_MAX_RESOURCES)) return NULL;
    uint32_t t = r->slot_to_transient[gr->physical];
    return NEVER(t == UINT32_MAX) ? NULL : &r->transients[t].buffer;
}

static void emit_barriers(rn_renderer *r, VkCommandBuffer cmd, const rn_barrier *bs, uint32_t n) {
    VkImageMemoryBarrier2 ib[RN_GRAPH_MAX_RESOURCES];
    VkMemoryBarrier2 mb = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    uint32_t ni = 0;
    bool any_mem = false;
    rn_graph *g = &r->graph;
    for (uint32_t i = 0; i < n; i++) {
        const rn_barrier *b = &bs[i];
        const rn_graph_resource *res = &g->resources[b->resource];
        if (res->kind == RN_RES_BUFFER) {
            mb.srcStageMask |= b->src_stage;
            mb.srcAccessMask |= b->src_access;
            mb.dstStageMask |= b->dst_stage;
            mb.dstAccessMask |= b->dst_access;
            any_mem = true;
            continue;
        }
        uint32_t t = res->imported ? 0 : r->slot_to_transient[res->physical];
        if (NEVER(!res->imported && t >= RN_MAX_TRANSIENTS)) continue; /* bind_slots filled it */
        rn_image *img = res->imported ? res->external : &r->transients[t].image;
        if (NEVER(!img)) continue;
        ib[ni++] = (VkImageMemoryBarrier2){
            .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2,
            .srcStageMask = b->src_stage ? b->src_stage : VK_PIPELINE_STAGE_2_NONE,
            .srcAccessMask = b->src_access,
            .dstStageMask = b->dst_stage,
            .dstAccessMask = b->dst_access,
            .oldLayout = b->old_layout,
            .newLayout = b->new_layout,
            .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .image = img->image,
            .subresourceRange = {img->aspect, 0, VK_REMAINING_MIP_LEVELS, 0,
                                 VK_REMAINING_ARRAY_LAYERS},
        };
    }
    if (!ni && !any_mem) return;
    VkDependencyInfo di = {
        .sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
        .memoryBarrierCount = any_mem ? 1 : 0,
        .pMemoryBarriers = &mb,
        .imageMemoryBarrierCount = ni,
        .pImageMemoryBarriers = ib,
    };
    vkCmdPipelineBarrier2(cmd, &di);
}

rn_status rn_graph_vk_execute(rn_renderer *r, const rn_frame_ctx *fc, VkCommandBuffer cmd) {
    rn_graph *g = &r->graph;
    /* a pass may have lost the device while declaring (its one-shot uploads wait on the fence,
     * and declare cannot fail yet): record nothing, so the frame fails instead of rendering */
    if (r->ctx.device_lost) return RN_ERR_DEVICE_LOST;
    RN_TRY(bind_slots(r));
    if (!r->timestamps) {
        r->ts_capacity = 2 * RN_GRAPH_MAX_PASSES;
        VkQueryPoolCreateInfo qi = {
            .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
            .queryType = VK_QUERY_TYPE_TIMESTAMP,
            .queryCount = r->ts_capacity,
        };
        RN_VK(&r->ctx, RN_FAULT_VK(vkCreateQueryPool(r->ctx.device, &qi, NULL, &r->timestamps)));
        RN_NAME(&r->ctx, VK_OBJECT_TYPE_QUERY_POOL, r->timestamps, "pass timestamps");
    }
    vkCmdResetQueryPool(cmd, r->timestamps, 0, r->ts_capacity);
    rn_record_ctx rc = {.r = r, .fc = fc, .cmd = cmd};
    r->record_errors = 0;
    for (uint32_t k = 0; k < g->order_count; k++) {
        rn_graph_pass *p = &g->passes[g->order[k]];
        emit_barriers(r, cmd, p->barriers, p->barrier_count);
        if (r->ctx.debug_utils && vkCmdBeginDebugUtilsLabelEXT) {
            VkDebugUtilsLabelEXT label = {.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT,
                                          .pLabelName = p->name};
            vkCmdBeginDebugUtilsLabelEXT(cmd, &label);
        }
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, r->timestamps, 2 * k);
        rc.pass = g->order[k];
        if (p->record) p->record(&rc, p->user, p->data);
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, r->timestamps, 2 * k + 1);
        if (r->ctx.debug_utils && vkCmdEndDebugUtilsLabelEXT) vkCmdEndDebugUtilsLabelEXT(cmd);
    }
    emit_barriers(r, cmd, g->final_barriers, g->final_barrier_count);
    return r->record_errors ? RN_ERR_INTERNAL : RN_OK;
}

rn_status rn_graph_vk_collect_times(rn_renderer *r) {
    rn_graph *g = &r->graph;
    uint64_t ts[2 * RN_GRAPH_MAX_PASSES];
    uint32_t n = g->order_count;
    if (!n) return RN_OK;
    RN_VK(&r->ctx, vkGetQueryPoolResults(r->ctx.device, r->timestamps, 0, 2 * n, sizeof ts, ts,
                                         sizeof(uint64_t),
                                         VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    double period_ms = r->ctx.props.limits.timestampPeriod * 1e-6;
    for (uint32_t k = 0; k < n; k++) {
        const rn_graph_pass *p = &g->passes[g->order[k]];
        double ms =
            ts[2 * k + 1] > ts[2 * k] ? (double)(ts[2 * k + 1] - ts[2 * k]) * period_ms : 0.0;
        /* sum over sub-frames by name */
        uint32_t j = 0;
        while (j < r->last_time_count && strcmp(r->last_times[j].name, p->name)) j++;
        if (j == r->last_time_count) {
            if (j >= RN_MAX_PASSES) continue;
            snprintf(r->last_times[j].name, sizeof r->last_times[j].name, "%s", p->name);
            r->last_times[j].gpu_ms = 0;
            r->last_time_count++;
        }
        r->last_times[j].gpu_ms += ms;
    }
    return RN_OK;
}
