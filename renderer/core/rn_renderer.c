/* rn_renderer.c — the renderer object: the device, samplers, frame uniforms and scene layout, the
 * pass list created in rn_pass_order with each pass's per-frame scratch placed, the effects the
 * passes implement, and the accessors and switches of rn.h. One frame is rn_frame.c's; what a
 * technique keeps across frames (shadow maps, accumulation, exposure, counters, the readback)
 * is its pass's. Single-threaded: the server's render thread owns it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rn_internal.h"
#include "nc_shaders_all.h"

static rn_status make_sampler(rn_ctx *ctx, VkFilter filter, VkSamplerAddressMode mode, bool compare,
                              bool aniso, const char *name, VkSampler *out) {

    VkSamplerCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO,
        .magFilter = filter,
        .minFilter = filter,
        .mipmapMode = filter == VK_FILTER_LINEAR ? VK_SAMPLER_MIPMAP_MODE_LINEAR
                                                 : VK_SAMPLER_MIPMAP_MODE_NEAREST,
        .addressModeU = mode,
        .addressModeV = mode,
        .addressModeW = mode,
        .anisotropyEnable = aniso,
        .maxAnisotropy = aniso ? 8.f : 1.f,
        .compareEnable = compare,
        .compareOp = VK_COMPARE_OP_LESS_OR_EQUAL,
        .maxLod = compare ? 0.f : VK_LOD_CLAMP_NONE,
        .borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE,
    };
    RN_VK(ctx, vkCreateSampler(ctx->device, &ci, NULL, out));
    RN_NAME(ctx, VK_OBJECT_TYPE_SAMPLER, *out, "%s", name);
    return RN_OK;
}

static rn_status create_scene_layout(rn_renderer *r) {
    VkDescriptorSetLayoutBinding b[3] = {
        {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_ALL, NULL},
        {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_ALL, NULL},
        {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_ALL, NULL},
    };
    VkDescriptorSetLayoutCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
        .bindingCount = 3,
        .pBindings = b,
    };
    VkDescriptorSetLayout l;
    RN_VK(&r->ctx, vkCreateDescriptorSetLayout(r->ctx.device, &ci, NULL, &l));
    RN_NAME(&r->ctx, VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, l, "scene set layout");
    for (int i = 0; i < NC_SCENE_COUNT; i++) r->scenes[i].set_layout = l;
    return RN_OK;
}

/* The pass list in dependency order (rn_pass_order), each created, its per-frame scratch placed,
 * and the effects the available ones implement. */
static rn_status create_passes(rn_renderer *r) {
    uint32_t n = 0;
    while (rn_pass_list[n]) n++;
    if (n > RN_MAX_PASSES) {
        rn_logf(&r->ctx.log, RN_LOG_ERROR, "pass list: %u passes (max %d)", n, RN_MAX_PASSES);
        return RN_ERR_INTERNAL;
    }
    uint32_t order[RN_MAX_PASSES];
    char err[160];
    if (!rn_pass_order(rn_pass_list, n, order, err, sizeof err)) {
        rn_logf(&r->ctx.log, RN_LOG_ERROR, "pass list: %s", err);
        return RN_ERR_INTERNAL;
    }
    size_t scratch = 0;
    for (uint32_t k = 0; k < n; k++) {
        const rn_pass_desc *d = rn_pass_list[order[k]];
        rn_pass_entry *e = &r->passes[k];
        e->desc = d;
        rn_status st = d->create(r, &e->state);
        if (st != RN_OK) {
            rn_logf(&r->ctx.log, RN_LOG_ERROR, "pass %s: create failed: %s", d->name,
                    rn_status_str(st));
            return st;
        }
        r->pass_count = k + 1;
        r->implemented |=
            d->device_effects ? d->device_effects(r, e->state) & d->effects : d->effects;
        e->frame_offset = scratch;
        scratch += (d->frame_size + 15) & ~(size_t)15;
    }
    r->frame_scratch_size = scratch;
    if (scratch && !(r->frame_scratch = rn_calloc(1, scratch))) return RN_ERR_NO_MEMORY;
    return RN_OK;
}

/* Everything on the device, made in r (zeroed but for what the caller keeps). On failure what
 * was made stays for teardown. */
static rn_status renderer_init(rn_renderer *r, const rn_renderer_desc *desc) {
    rn_status st = rn_ctx_create(&r->ctx, desc);
    if (st != RN_OK) return st;
    rn_ctx *ctx = &r->ctx;
    if ((st = make_sampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT, false,
                           /* llvmpipe's software anisotropic filter costs minutes per frame */
                           ctx->props.deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU, "linear repeat",
                           &r->samp_linear_repeat)) != RN_OK)
        goto fail;
    if ((st = make_sampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false,
                           false, "linear clamp", &r->samp_linear_clamp)) != RN_OK)
        goto fail;
    if ((st = make_sampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false,
                           false, "nearest clamp", &r->samp_nearest_clamp)) != RN_OK)
        goto fail;
    if ((st = make_sampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, true,
                           false, "shadow compare", &r->samp_shadow)) != RN_OK)
        goto fail;
    if ((st = rn_buffer_create(ctx, sizeof(rn_gpu_frame), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                   VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                               "frame uniforms", &r->frame_ubo)) != RN_OK)
        goto fail;
    if ((st = create_scene_layout(r)) != RN_OK) goto fail;
    double tl = rn_now_ms();
    if ((st = rn_gpu_scene_load(r, NC_SCENE_STREET)) != RN_OK) goto fail;
    rn_logf(&ctx->log, RN_LOG_DEBUG, "street scene: %.1f ms", rn_now_ms() - tl);
    tl = rn_now_ms();
    if ((st = create_passes(r)) != RN_OK) goto fail;
    rn_logf(&ctx->log, RN_LOG_DEBUG, "pipelines: %.1f ms", rn_now_ms() - tl);
    VkCommandBufferAllocateInfo ai = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
        .commandPool = ctx->cmd_pool,
        .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
        .commandBufferCount = 1,
    };
    RN_VK_GOTO(ctx, vkAllocateCommandBuffers(ctx->device, &ai, &r->cmd), st);
    RN_NAME(ctx, VK_OBJECT_TYPE_COMMAND_BUFFER, r->cmd, "frame commands");
    /* build id: version + a hash of every embedded shader, so ETags change when pixels can */
    uint64_t h = api_hash64(NC_VERSION, strlen(NC_VERSION), 0);
    for (size_t i = 0; i < nc_shader_count; i++)
        h = api_hash64(nc_shader_table[i].code, nc_shader_table[i].size, h);
    snprintf(r->build_id, sizeof r->build_id, "nocturne-%s-%016llx", NC_VERSION,
             (unsigned long long)h);
    return RN_OK;
fail:
    return st;
}

/* Everything renderer_init made, in reverse; r itself stays. */
static void renderer_teardown(rn_renderer *r) {
    rn_ctx *ctx = &r->ctx;
    if (ctx->device) {
        rn_device_idle(ctx);
        for (uint32_t i = r->pass_count; i-- > 0;)
            r->passes[i].desc->destroy(r, r->passes[i].state);
        rn_graph_vk_destroy(r);
        for (int i = 0; i < NC_SCENE_COUNT; i++) rn_gpu_scene_destroy(r, &r->scenes[i]);
        if (r->scenes[0].set_layout)
            vkDestroyDescriptorSetLayout(ctx->device, r->scenes[0].set_layout, NULL);
        VkSampler samps[4] = {r->samp_linear_repeat, r->samp_linear_clamp, r->samp_nearest_clamp,
                              r->samp_shadow};
        for (int i = 0; i < 4; i++)
            if (samps[i]) vkDestroySampler(ctx->device, samps[i], NULL);
        rn_buffer_destroy(ctx, &r->frame_ubo);
        if (r->cmd) vkFreeCommandBuffers(ctx->device, ctx->cmd_pool, 1, &r->cmd);
    }
    rn_ctx_destroy(ctx);
    free(r->frame_scratch);
    r->frame_scratch = NULL;
}

/* The desc with its strings copied into r, so a reset can create the same device again. */
static void keep_desc(rn_renderer *r, const rn_renderer_desc *desc) {
    r->desc = *desc;
    r->desc.head_gltf = NULL;
    if (desc->device) {
        snprintf(r->desc_device, sizeof r->desc_device, "%s", desc->device);
        r->desc.device = r->desc_device;
    }
}

rn_status rn_renderer_create(const rn_renderer_desc *desc, rn_renderer **out) {
    *out = NULL;
    rn_renderer_desc dd = {0};
    if (!desc) desc = &dd;
    if (desc->head_gltf && *desc->head_gltf) {
        /* DESIGN.md's glTF head import (assimp) has not landed: refuse rather than ignore */
        rn_logf(&(rn_log){desc->log, desc->log_user}, RN_LOG_ERROR,
                "--head %s: importing a glTF head is not implemented yet", desc->head_gltf);
        return RN_ERR_UNSUPPORTED;
    }
    rn_renderer *r = rn_calloc(1, sizeof *r);
    if (!r) return RN_ERR_NO_MEMORY;
    keep_desc(r, desc);
    rn_status st = renderer_init(r, &r->desc);
    if (st != RN_OK) {
        rn_renderer_destroy(r);
        return st;
    }
    *out = r;
    return RN_OK;
}

void rn_renderer_destroy(rn_renderer *r) {
    if (!r) return;
    renderer_teardown(r);
    free(r);
}

rn_status rn_renderer_reset_device(rn_renderer *r) {
    if (!r || !r->ctx.device || r->ctx.device_hung) return RN_ERR_DEVICE_LOST;
    double t0 = rn_now_ms();
    /* the part before RN_RENDERER_DEVICE_PART survives; the validation count lives in ctx */
    uint32_t validation_errors = r->ctx.validation_errors;
    renderer_teardown(r);
    memset((char *)r + RN_RENDERER_DEVICE_PART, 0, sizeof *r - RN_RENDERER_DEVICE_PART);
    r->device_resets++;
    rn_status st = renderer_init(r, &r->desc);
    r->ctx.validation_errors += validation_errors;
    if (st != RN_OK) {
        /* a renderer without its device answers every frame as lost, as a hung one does */
        rn_logf(&r->ctx.log, RN_LOG_ERROR, "device reset failed: %s", rn_status_str(st));
        renderer_teardown(r);
        r->ctx.device_lost = true;
        return st;
    }
    rn_logf(&r->ctx.log, RN_LOG_DEBUG, "device re-created in %.0f ms", rn_now_ms() - t0);
    return RN_OK;
}

const char *rn_renderer_device_name(const rn_renderer *r) { return r ? r->ctx.device_name : ""; }
const char *rn_renderer_build_id(const rn_renderer *r) { return r ? r->build_id : ""; }
uint32_t rn_renderer_validation_errors(const rn_renderer *r) {
    return r ? r->ctx.validation_errors : 0;
}
bool rn_renderer_device_lost(const rn_renderer *r) { return r && r->ctx.device_lost; }
uint32_t rn_renderer_effects_implemented(const rn_renderer *r) { return r ? r->implemented : 0; }
void rn_renderer_memory_stats(const rn_renderer *r, rn_memory_stats *out) {
    memset(out, 0, sizeof *out);
    if (!r) return;
    const rn_allocator *A = &r->ctx.alloc;
    for (uint32_t i = 0; i < A->block_count; i++)
        out->device_blocks += A->blocks[i].memory != VK_NULL_HANDLE;
    out->bytes_reserved = A->bytes_reserved;
    out->bytes_live = A->bytes_live;
    out->transients_created = r->transients_created;
    out->device_resets = r->device_resets;
}

void rn_renderer_set_msaa_reference(rn_renderer *r, bool on) {
    if (r) r->msaa_reference = on;
}

void rn_renderer_set_billboards_full_res(rn_renderer *r, bool on) {
    if (r) r->billboards_full_res = on;
}

void rn_renderer_set_light_cull(rn_renderer *r, bool on) {
    if (r) r->light_cull_off = !on;
}

void rn_renderer_set_lod(rn_renderer *r, bool on) {
    if (r) r->lod_off = !on;
}

void rn_renderer_set_mesh_cull(rn_renderer *r, bool on) {
    if (r) r->mesh_cull_off = !on;
}

rn_status rn_renderer_set_billboards(rn_renderer *r, nc_scene_id scene, const rn_billboard *b,
                                     uint32_t n) {
    if (!r || (unsigned)scene >= NC_SCENE_COUNT || n > NC_GPU_MAX_BILLBOARDS || (n && !b))
        return RN_ERR_INVALID;
    rn_status st = rn_gpu_scene_load(r, scene);
    if (st != RN_OK) return st;
    rn_scene *s = &r->scenes[scene].cpu;
    for (uint32_t i = 0; i < n; i++)
        if (b[i].layer >= s->billboard_layers) return RN_ERR_INVALID;
    rn_billboard *list = NULL;
    if (n) {
        if (!(list = rn_malloc(n * sizeof *list))) return RN_ERR_NO_MEMORY;
        memcpy(list, b, n * sizeof *list);
    }
    /* pass_billboards.c reads the list into the billboard buffer every frame */
    free(s->billboards);
    s->billboards = list;
    s->billboard_count = n;
    return RN_OK;
}

void rn_renderer_set_wet_stretch(rn_renderer *r, float stretch) {
    if (!r) return;
    r->wet_stretch = !(stretch > 0.f) ? 0.f : stretch < 1.f ? 1.f : stretch > 16.f ? 16.f : stretch;
}

char *rn_scene_json(rn_renderer *r, nc_scene_id scene) {
    if (!r || (unsigned)scene >= NC_SCENE_COUNT) return NULL;
    if (rn_gpu_scene_load(r, scene) != RN_OK) return NULL;
    return rn_scene_to_json(&r->scenes[scene].cpu);
}

void rn_renderer_dump_graph(const rn_renderer *r, FILE *out, bool dot) {
    rn_graph_dump(&r->graph, out, dot ? RN_GRAPH_DUMP_DOT : RN_GRAPH_DUMP_TEXT);
}
