/* rn_renderer.c — the renderer object and one frame: camera and lights into the frame uniform
 * block, the pass list declared into the frame graph (once per sub-frame for accumulate=N),
 * compile, record, submit, wait, per-pass GPU times, and conversion of the readback into the
 * rn_frame the caller asked for. Single-threaded: the server's render thread owns it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rn_internal.h"
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

#define RN_SHADOW_SIZE 1024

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

static float half_to_float(uint16_t h) {
    uint32_t s = (h >> 15) & 1, e = (h >> 10) & 31, m = h & 1023;
    float v;
    if (e == 0) v = ldexpf((float)m, -24);
    else if (e == 31) v = m ? NAN : INFINITY;
    else v = ldexpf((float)(m | 1024), (int)e - 25);
    return s ? -v : v;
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
    rn_status st = rn_ctx_create(&r->ctx, desc);
    if (st != RN_OK) {
        free(r);
        return st;
    }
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
    if ((st = rn_buffer_create(
             ctx, 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
             VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, "exposure",
             &r->exposure_buf)) != RN_OK)
        goto fail;
    memset(r->exposure_buf.mem.mapped, 0, 256);
    if ((st = rn_buffer_create(ctx, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                   VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                               "lighting counters", &r->counters)) != RN_OK)
        goto fail;
    if ((st = create_scene_layout(r)) != RN_OK) goto fail;
    r->half_lut = rn_malloc(65536 * sizeof(float));
    if (!r->half_lut) {
        st = RN_ERR_NO_MEMORY;
        goto fail;
    }
    for (uint32_t i = 0; i < 65536; i++) r->half_lut[i] = half_to_float((uint16_t)i);
    for (int i = 0; i < 256; i++)
        r->albedo_lut[i] = (float)(i * i) / (255.f * 255.f); /* albedo_decode */
    double tl = rn_now_ms();
    if ((st = rn_gpu_scene_load(r, NC_SCENE_STREET)) != RN_OK) goto fail;
    rn_logf(&ctx->log, RN_LOG_DEBUG, "street scene: %.1f ms", rn_now_ms() - tl);
    tl = rn_now_ms();
    for (uint32_t i = 0; rn_pass_list[i]; i++) {
        r->passes[i].desc = rn_pass_list[i];
        if ((st = rn_pass_list[i]->create(r, &r->passes[i].state)) != RN_OK) {
            rn_logf(&ctx->log, RN_LOG_ERROR, "pass %s: create failed: %s", rn_pass_list[i]->name,
                    rn_status_str(st));
            goto fail;
        }
        r->pass_count = i + 1;
    }
    rn_logf(&ctx->log, RN_LOG_DEBUG, "pipelines: %.1f ms", rn_now_ms() - tl);
    VkCommandBufferAllocateInfo ai = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
        .commandPool = ctx->cmd_pool,
        .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
        .commandBufferCount = 1,
    };
    RN_VK_GOTO(ctx, vkAllocateCommandBuffers(ctx->device, &ai, &r->cmd), st);
    RN_NAME(ctx, VK_OBJECT_TYPE_COMMAND_BUFFER, r->cmd, "frame commands");
    if (ctx->color_samples & VK_SAMPLE_COUNT_4_BIT) {
        VkPhysicalDeviceFeatures feats;
        vkGetPhysicalDeviceFeatures(ctx->phys, &feats);
        if (feats.pipelineStatisticsQuery) {
            VkQueryPoolCreateInfo qi = {
                .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                .queryType = VK_QUERY_TYPE_PIPELINE_STATISTICS,
                .queryCount = 2,
                /* pass 1 is a fragment pass, pass 2 a compute dispatch */
                .pipelineStatistics = VK_QUERY_PIPELINE_STATISTIC_FRAGMENT_SHADER_INVOCATIONS_BIT |
                                      VK_QUERY_PIPELINE_STATISTIC_COMPUTE_SHADER_INVOCATIONS_BIT,
            };
            RN_VK_GOTO(ctx, vkCreateQueryPool(ctx->device, &qi, NULL, &r->stats), st);
            RN_NAME(ctx, VK_OBJECT_TYPE_QUERY_POOL, r->stats, "msaa lighting statistics");
        }
        r->implemented |= NC_FX_BIT(NC_FX_MSAA);
    }
    r->implemented |= NC_FX_BIT(NC_FX_SHADOWS) | NC_FX_BIT(NC_FX_IBL) | NC_FX_BIT(NC_FX_WET) |
                      NC_FX_BIT(NC_FX_TONEMAP);
    r->implemented |= NC_FX_BIT(NC_FX_DOF);
    /* build id: version + a hash of every embedded shader, so ETags change when pixels can */
    uint64_t h = api_hash64(NC_VERSION, strlen(NC_VERSION), 0);
    for (size_t i = 0; i < nc_shader_count; i++)
        h = api_hash64(nc_shader_table[i].code, nc_shader_table[i].size, h);
    snprintf(r->build_id, sizeof r->build_id, "nocturne-%s-%016llx", NC_VERSION,
             (unsigned long long)h);
    *out = r;
    return RN_OK;
fail:
    rn_renderer_destroy(r);
    return st;
}

void rn_renderer_destroy(rn_renderer *r) {
    if (!r) return;
    rn_ctx *ctx = &r->ctx;
    if (ctx->device) {
        rn_device_idle(ctx);
        for (uint32_t i = 0; i < r->pass_count; i++)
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
        rn_buffer_destroy(ctx, &r->exposure_buf);
        rn_buffer_destroy(ctx, &r->counters);
        rn_buffer_destroy(ctx, &r->readback);
        rn_image_destroy(ctx, &r->accum);
        rn_image_destroy(ctx, &r->shadow_cache);
        if (r->cmd) vkFreeCommandBuffers(ctx->device, ctx->cmd_pool, 1, &r->cmd);
    }
    rn_ctx_destroy(ctx);
    free(r->half_lut);
    free(r);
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
}

const char *rn_view_unsupported(const nc_frame_params *p) {
    switch (p->view) {
    case NC_VIEW_FINAL:
    case NC_VIEW_ALBEDO:
    case NC_VIEW_NORMAL:
    case NC_VIEW_DEPTH:
    case NC_VIEW_SHADOW:
    case NC_VIEW_COC: return NULL;
    case NC_VIEW_EDGES:
        /* every Vulkan device has 4x MSAA, so only the request can switch it off */
        return (p->effects & NC_FX_BIT(NC_FX_MSAA))
                   ? NULL
                   : "view 'edges' shows the MSAA edge mask: it needs the msaa effect";
    case NC_VIEW_SSS: return "view 'sss' is not implemented yet (no subsurface scattering pass)";
    case NC_VIEW_REFLECTIONS:
        return "view 'reflections' is not implemented yet (no reflection passes)";
    default: return "unknown view";
    }
}

void rn_renderer_set_msaa_reference(rn_renderer *r, bool on) {
    if (r) r->msaa_reference = on;
}

void rn_renderer_set_light_cull(rn_renderer *r, bool on) {
    if (r) r->light_cull_off = !on;
}

void rn_renderer_set_lod(rn_renderer *r, bool on) {
    if (r) r->lod_off = !on;
}

char *rn_scene_json(rn_renderer *r, nc_scene_id scene) {
    if (!r || (unsigned)scene >= NC_SCENE_COUNT) return NULL;
    if (rn_gpu_scene_load(r, scene) != RN_OK) return NULL;
    return rn_scene_to_json(&r->scenes[scene].cpu);
}

/* Spot-light shadow frustum: a perspective wide enough for the outer cone. */
static rn_mat4 spot_shadow_matrix(const rn_light *L) {
    rn_vec3 pos = rn_v3(L->pos[0], L->pos[1], L->pos[2]);
    rn_vec3 dir = rn_v3_norm(rn_v3(L->dir[0], L->dir[1], L->dir[2]));
    rn_vec3 up = fabsf(dir.y) > 0.9f ? rn_v3(0, 0, 1) : rn_v3(0, 1, 0);
    rn_mat4 view = rn_m4_look_at(pos, rn_v3_add(pos, dir), up);
    float fov = fminf(2.f * L->outer_deg + 4.f, 170.f) * (float)M_PI / 180.f;
    float range = L->range_m > 0 ? L->range_m : 30.f;
    rn_mat4 proj = rn_m4_perspective(fov, 1.f, 0.1f, range);
    return rn_m4_mul(proj, view);
}

static void fill_frame_ubo(rn_renderer *r, rn_frame_ctx *fc, uint32_t sub) {
    const rn_scene *s = &r->scenes[fc->params->scene].cpu;
    const nc_frame_params *p = fc->params;
    rn_gpu_frame *u = r->frame_ubo.mem.mapped;
    memset(u, 0, sizeof *u);
    rn_camera *c = &fc->cam;
    memcpy(u->view, c->view.m, 64);
    memcpy(u->proj, c->proj.m, 64);
    memcpy(u->view_proj, c->view_proj.m, 64);
    memcpy(u->inv_view_proj, c->inv_view_proj.m, 64);
    u->cam_pos[0] = c->pos.x, u->cam_pos[1] = c->pos.y, u->cam_pos[2] = c->pos.z;
    u->cam_pos[3] = (float)p->time_s;
    u->resolution[0] = (float)fc->width, u->resolution[1] = (float)fc->height;
    u->resolution[2] = 1.f / fc->width, u->resolution[3] = 1.f / fc->height;
    if (fc->sub_frames > 1) {
        /* Halton(2,3) sub-pixel jitter, offset by the seed so different seeds differ */
        uint32_t idx = sub + 1 + (p->seed % 64);
        float hx = 0, hy = 0, f = 0.5f;
        for (uint32_t i = idx; i; i /= 2, f *= 0.5f) hx += f * (i % 2);
        f = 1.f / 3.f;
        for (uint32_t i = idx; i; i /= 3, f /= 3.f) hy += f * (i % 3);
        u->jitter[0] = hx - 0.5f, u->jitter[1] = hy - 0.5f;
    }
    u->jitter[2] = (float)sub;
    u->jitter[3] = (float)fc->sub_frames;
    u->exposure[0] = 1.f / (1.2f * exp2f(c->ev100));
    u->exposure[1] = c->ev100;
    u->exposure[2] = c->ev100_auto ? 1.f : 0.f;
    u->exposure[3] = (fc->effects & NC_FX_BIT(NC_FX_TONEMAP)) ? 1.f : 0.f;
    for (int i = 0; i < 3; i++) {
        u->sky_zenith[i] = s->has_sky ? s->sky_zenith[i] : 0.f;
        u->sky_horizon[i] = s->has_sky ? s->sky_horizon[i] : 0.f;
        u->ambient[i] = s->ambient[i];
    }
    u->lens[0] = c->focus_m, u->lens[1] = c->fstop, u->lens[2] = c->focal_mm;
    u->lens[3] = (float)(fc->height / API_SENSOR_H_MM);
    u->flags[0] = fc->effects;
    u->flags[1] = (uint32_t)p->view;
    u->flags[3] = p->seed;
    u->near_far[0] = c->near;
    u->near_far[1] = 0.0005f;
    for (int k = 0; k < 3; k++)
        u->cam_axis[k] = -c->view.m[k * 4 + 2]; /* -(third row of the view rotation) */
    uint32_t n = 0;
    for (uint32_t li = 0; li < fc->light_count; li++, n++) {
        uint32_t i = fc->light_list[li];
        const rn_light *L = &s->lights[i];
        rn_gpu_light *g = &u->lights[n];
        memcpy(g->pos_radius, L->pos, 12);
        g->pos_radius[3] = L->radius_m;
        rn_vec3 d = rn_v3_norm(rn_v3(L->dir[0], L->dir[1], L->dir[2]));
        g->dir_type[0] = d.x, g->dir_type[1] = d.y, g->dir_type[2] = d.z;
        g->dir_type[3] = L->type == RN_LIGHT_SPOT ? 0.f : 1.f;
        for (int k = 0; k < 3; k++) g->color[k] = L->color[k] * L->intensity_cd;
        g->color[3] = L->range_m > 0 ? L->range_m : 30.f;
        g->cone[0] = cosf(L->outer_deg * (float)M_PI / 180.f);
        g->cone[1] = cosf(L->inner_deg * (float)M_PI / 180.f);
        g->cone[2] = -1.f;
        for (uint32_t k = 0; k < fc->shadow_count; k++)
            if (fc->shadow_light[k] == i) {
                g->cone[2] = (float)k;
                memcpy(g->shadow_mat, fc->shadow_mats[k].m, 64);
            }
    }
    u->flags[2] = n;
    fc->frame_ubo = r->frame_ubo.buffer;
    fc->frame_ubo_offset = 0;
}

static rn_status ensure_readback(rn_renderer *r, VkDeviceSize size) {
    if (r->readback.buffer && r->readback.size >= size) return RN_OK;
    rn_buffer_destroy(&r->ctx, &r->readback);
    VkDeviceSize cap = size;
    return rn_buffer_create(&r->ctx, cap, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                            VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                VK_MEMORY_PROPERTY_HOST_COHERENT_BIT |
                                VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
                            "readback", &r->readback);
}

static rn_status ensure_accum(rn_renderer *r, uint32_t w, uint32_t h) {
    if (r->accum.image && r->accum.desc.width == w && r->accum.desc.height == h) return RN_OK;
    rn_image_destroy(&r->ctx, &r->accum);
    rn_image_desc d = {.format = VK_FORMAT_R32G32B32A32_SFLOAT, .width = w, .height = h};
    r->accum_layout = VK_IMAGE_LAYOUT_UNDEFINED;
    return rn_image_create(&r->ctx, &d,
                           VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                               VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                           "accumulation", &r->accum);
}

/* The persistent shadow array for `layers` shadowed lights (recreated, and invalid, when the
 * count changes). */
static rn_status ensure_shadow_cache(rn_renderer *r, uint32_t layers) {
    if (r->shadow_cache.image && r->shadow_cache.desc.layers == layers) return RN_OK;
    rn_image_destroy(&r->ctx, &r->shadow_cache);
    r->shadow_valid = false;
    r->shadow_layout = VK_IMAGE_LAYOUT_UNDEFINED;
    rn_image_desc d = {.format = RN_SHADOW_FORMAT,
                       .width = RN_SHADOW_SIZE,
                       .height = RN_SHADOW_SIZE,
                       .layers = layers};
    return rn_image_create(&r->ctx, &d,
                           VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                           "shadow maps (cached)", &r->shadow_cache);
}

static bool shadow_key_matches(const rn_renderer *r, const rn_frame_ctx *fc) {
    if (!r->shadow_valid || r->shadow_scene != (uint32_t)fc->params->scene ||
        r->shadow_key_count != fc->shadow_count)
        return false;
    return !memcmp(r->shadow_key, fc->shadow_light, fc->shadow_count * sizeof fc->shadow_light[0]);
}

static void oct_decode(float x, float y, float n[3]) {
    float z = 1.f - fabsf(x) - fabsf(y);
    if (z < 0) {
        float ox = (1.f - fabsf(y)) * (x >= 0 ? 1.f : -1.f);
        float oy = (1.f - fabsf(x)) * (y >= 0 ? 1.f : -1.f);
        x = ox, y = oy;
    }
    float l = sqrtf(x * x + y * y + z * z);
    if (l <= 0) l = 1;
    n[0] = x / l, n[1] = y / l, n[2] = z / l;
}

/* Convert the mapped readback into the frame's host buffers. */
static rn_status convert_readback(rn_renderer *r, const rn_frame_ctx *fc, rn_frame *f) {
    const uint8_t *base = r->readback.mem.mapped;
    size_t npx = (size_t)fc->width * fc->height;
    rn_graph *g = &r->graph;
    for (uint32_t i = 0; i < fc->readback_count; i++) {
        const uint8_t *src = base + fc->readback_offset[i];
        VkFormat fmt = fc->readback_format[i];
        rn_res res = fc->readback_res[i];
        uint32_t ri = rn_graph_resource_of(g, res);
        if (res == fc->bb.ldr || (fc->params->format != NC_FORMAT_EXR && i == 0)) {
            f->rgba8 = rn_malloc(npx * 4);
            if (!f->rgba8) return RN_ERR_NO_MEMORY;
            memcpy(f->rgba8, src, npx * 4);
        } else if (ri == rn_graph_resource_of(g, fc->bb.hdr)) {
            f->hdr = rn_malloc(npx * 4 * sizeof(float));
            if (!f->hdr) return RN_ERR_NO_MEMORY;
            if (fmt == VK_FORMAT_R32G32B32A32_SFLOAT) {
                memcpy(f->hdr, src, npx * 16);
            } else {
                const uint16_t *h = (const uint16_t *)src;
                for (size_t k = 0; k < npx * 4; k++) f->hdr[k] = r->half_lut[h[k]];
            }
            for (size_t k = 0; k < npx; k++) f->hdr[k * 4 + 3] = 1.f;
        } else if (ri == rn_graph_resource_of(g, fc->bb.depth_resolved)) {
            /* D32 at 1x (the G-buffer's), R32F at 4x (the light cull's) */
            const float *d = (const float *)src;
            f->depth = rn_malloc(npx * sizeof(float));
            if (!f->depth) return RN_ERR_NO_MEMORY;
            for (size_t k = 0; k < npx; k++)
                f->depth[k] = d[k] > 0.f ? fc->cam.near / d[k] : INFINITY;
            if (fc->params->exr_layers & NC_LAYER_COC) {
                f->coc = rn_malloc(npx * sizeof(float));
                if (!f->coc) return RN_ERR_NO_MEMORY;
                for (size_t k = 0; k < npx; k++)
                    f->coc[k] = rn_camera_coc_px(&fc->cam, f->depth[k], fc->height);
            }
            if (!(fc->params->exr_layers & NC_LAYER_Z)) {
                free(f->depth);
                f->depth = NULL;
            }
        } else if (ri == rn_graph_resource_of(g, fc->bb.normal_resolved)) {
            f->normal = rn_malloc(npx * 3 * sizeof(float));
            if (!f->normal) return RN_ERR_NO_MEMORY;
            if (fmt == VK_FORMAT_R16G16B16A16_SNORM) {
                const int16_t *h = (const int16_t *)src; /* max(c / 32767, -1) */
                for (size_t k = 0; k < npx; k++)
                    oct_decode(fmaxf(h[k * 4] / 32767.f, -1.f), fmaxf(h[k * 4 + 1] / 32767.f, -1.f),
                               &f->normal[k * 3]);
            } else {
                const uint16_t *h = (const uint16_t *)src; /* RGBA16F */
                for (size_t k = 0; k < npx; k++)
                    oct_decode(r->half_lut[h[k * 4]], r->half_lut[h[k * 4 + 1]], &f->normal[k * 3]);
            }
        } else if (ri == rn_graph_resource_of(g, fc->bb.albedo_resolved)) {
            f->albedo = rn_malloc(npx * 3 * sizeof(float));
            if (!f->albedo) return RN_ERR_NO_MEMORY;
            for (size_t k = 0; k < npx; k++)
                for (int c = 0; c < 3; c++) f->albedo[k * 3 + c] = r->albedo_lut[src[k * 4 + c]];
        }
    }
    /* sky pixels carry the zero codes (cleared at 1x, written by the 4x resolve): albedo 0, and
     * the normal the zero octahedral code decodes to */
    return RN_OK;
}

/* Sphere against the frustum's side and near planes (Gribb-Hartmann planes of view_proj; the
 * far plane is at infinity). */
static bool sphere_visible(const rn_mat4 *vp, const float c[3], float radius) {
    const float *m = vp->m;
    for (int k = 0; k < 5; k++) {
        float pl[4];
        for (int j = 0; j < 4; j++) {
            float row3 = m[j * 4 + 3];
            float rowk = k < 4 ? m[j * 4 + (k / 2)] : m[j * 4 + 2];
            pl[j] = k < 4 ? (k % 2 ? row3 - rowk : row3 + rowk) : row3 - rowk;
        }
        float len = sqrtf(pl[0] * pl[0] + pl[1] * pl[1] + pl[2] * pl[2]);
        if (len <= 0) continue;
        float d = (pl[0] * c[0] + pl[1] * c[1] + pl[2] * c[2] + pl[3]) / len;
        if (d < -radius) return false;
    }
    return true;
}

/* Lights whose range can reach anything in view; the rest cost nothing (no shadow map, not in
 * the per-pixel loop). */
static void select_lights(rn_renderer *r, rn_frame_ctx *fc) {
    const rn_scene *s = &r->scenes[fc->params->scene].cpu;
    fc->light_count = 0;
    for (uint32_t i = 0; i < s->light_count && fc->light_count < RN_MAX_LIGHTS; i++) {
        const rn_light *L = &s->lights[i];
        float range = L->range_m > 0 ? L->range_m : 30.f;
        if (!sphere_visible(&fc->cam.view_proj, L->pos, range)) continue;
        fc->light_list[fc->light_count++] = i;
    }
}

static void select_shadows(rn_renderer *r, rn_frame_ctx *fc) {
    const rn_scene *s = &r->scenes[fc->params->scene].cpu;
    fc->shadow_count = 0;
    for (uint32_t li = 0; li < fc->light_count && fc->shadow_count < RN_MAX_SHADOWS; li++) {
        uint32_t i = fc->light_list[li];
        const rn_light *L = &s->lights[i];
        if (!L->cast_shadow || L->type != RN_LIGHT_SPOT) continue;
        fc->shadow_light[fc->shadow_count] = i;
        fc->shadow_mats[fc->shadow_count] = spot_shadow_matrix(L);
        fc->shadow_count++;
    }
}

rn_status rn_render(rn_renderer *r, const nc_frame_params *p, rn_frame *out) {
    memset(out, 0, sizeof *out);
    if (!r || !p) return RN_ERR_INVALID;
    if (r->ctx.device_lost) return RN_ERR_DEVICE_LOST;
    /* the API's own validation, so a caller that builds params by hand gets the same limits
     * (every range, every enum, finite numbers) as a request */
    api_errors e;
    api_errors_clear(&e);
    if (!api_params_validate(p, &e)) {
        rn_logf(&r->ctx.log, RN_LOG_WARN, "invalid parameters: %s (%s)",
                e.count ? e.params[0].name : "?", e.count ? e.params[0].reason : e.detail);
        return RN_ERR_INVALID;
    }
    bool msaa = (p->effects & r->implemented & NC_FX_BIT(NC_FX_MSAA)) != 0;
    const char *why = rn_view_unsupported(p);
    if (why) {
        rn_logf(&r->ctx.log, RN_LOG_WARN, "%s", why);
        return RN_ERR_UNSUPPORTED;
    }
    rn_status st = rn_gpu_scene_load(r, p->scene);
    if (st != RN_OK) return st;
    rn_ctx *ctx = &r->ctx;
    rn_frame_ctx fc = {
        .r = r,
        .params = p,
        .width = (uint32_t)p->width,
        .height = (uint32_t)p->height,
        .samples = msaa ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT,
        .effects = p->effects & r->implemented,
        .sub_frames = (uint32_t)p->accumulate,
        .graph = &r->graph,
        .shadow_pass = UINT32_MAX,
    };
    rn_camera_setup(&fc.cam, &r->scenes[p->scene].cpu, p, fc.width, fc.height);
    select_lights(r, &fc);
    select_shadows(r, &fc);
    if ((fc.effects & NC_FX_BIT(NC_FX_SHADOWS)) && fc.shadow_count > 0) {
        if ((st = ensure_shadow_cache(r, fc.shadow_count)) != RN_OK) return st;
        fc.shadow_cached = shadow_key_matches(r, &fc);
    }
    if (fc.sub_frames > 1 && (st = ensure_accum(r, fc.width, fc.height)) != RN_OK) return st;
    r->last_time_count = 0;
    double cpu_ms = 0, gpu_wall = 0;
    uint64_t invocations[2] = {0, 0}, shaded[2] = {0, 0};
    for (uint32_t sub = 0; sub < fc.sub_frames; sub++) {
        double c0 = rn_now_ms();
        fc.sub_frame = sub;
        memset(&fc.bb, 0xff, sizeof fc.bb);
        rn_graph *g = &r->graph;
        rn_graph_reset(g);
        fc.bb.exposure =
            rn_graph_import_buffer(g, "exposure", r->exposure_buf.size, &r->exposure_buf);
        if (fc.sub_frames > 1) {
            rn_image_desc ad = r->accum.desc;
            fc.bb.accum = rn_graph_import_image(g, "accumulation", &ad, &r->accum, r->accum_layout,
                                                VK_IMAGE_LAYOUT_GENERAL);
        }
        /* the readback buffer's size is only known after the readback pass declares; size it for
         * the largest case (RGBA32F + 3 more images) up front */
        VkDeviceSize px = (VkDeviceSize)fc.width * fc.height;
        VkDeviceSize need = p->format != NC_FORMAT_EXR
                                ? px * 4 + 256
                                : px * ((fc.sub_frames > 1 ? 16 : 8) + 4 + 8 + 4) + 1024;
        if ((st = ensure_readback(r, need)) != RN_OK) return st;
        fc.bb.readback = rn_graph_import_buffer(g, "readback", r->readback.size, &r->readback);
        fill_frame_ubo(r, &fc, sub);
        for (uint32_t i = 0; i < r->pass_count; i++) {
            r->passes[i].desc->declare(r->passes[i].state, &fc);
        }
        if (!rn_graph_compile(g)) {
            rn_logf(&ctx->log, RN_LOG_ERROR, "frame graph: %s", g->error);
            return RN_ERR_INTERNAL;
        }
        RN_VK(ctx, vkResetCommandBuffer(r->cmd, 0));
        VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                       .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
        RN_VK(ctx, vkBeginCommandBuffer(r->cmd, &bi));
        memset(r->counters.mem.mapped, 0, 16);
        if ((st = rn_graph_vk_execute(r, r->cmd)) != RN_OK) {
            vkEndCommandBuffer(r->cmd);
            return st;
        }
        /* shader writes outside the graph (counters) become visible to the host after the fence */
        VkMemoryBarrier2 hb = {
            .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2,
            .srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
            .srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT,
            .dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT,
            .dstAccessMask = VK_ACCESS_2_HOST_READ_BIT,
        };
        VkDependencyInfo hdi = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                                .memoryBarrierCount = 1,
                                .pMemoryBarriers = &hb};
        vkCmdPipelineBarrier2(r->cmd, &hdi);
        RN_VK(ctx, vkEndCommandBuffer(r->cmd));
        cpu_ms += rn_now_ms() - c0;
        double s0 = rn_now_ms();
        VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO,
                           .commandBufferCount = 1,
                           .pCommandBuffers = &r->cmd};
        RN_VK(ctx, vkResetFences(ctx->device, 1, &ctx->fence));
        /* maps being rendered over are no longer the old lights' (valid again after the fence) */
        bool shadows_rendered = fc.shadow_pass != UINT32_MAX && !g->passes[fc.shadow_pass].culled;
        if (shadows_rendered) r->shadow_valid = false;
        RN_VK(ctx, vkQueueSubmit(ctx->queue, 1, &si, ctx->fence));
        RN_TRY(rn_wait_fence(ctx));
        gpu_wall += rn_now_ms() - s0;
        rn_logf(&ctx->log, RN_LOG_DEBUG, "sub-frame %u: record %.1f ms, execute %.1f ms", sub,
                rn_now_ms() - c0 - (rn_now_ms() - s0), rn_now_ms() - s0);
        if (fc.sub_frames > 1) r->accum_layout = VK_IMAGE_LAYOUT_GENERAL;
        if (shadows_rendered) {
            /* rendered (and left sampleable) this sub-frame: the next frames with these lights
             * reuse them */
            r->shadow_layout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
            r->shadow_valid = true;
            r->shadow_scene = (uint32_t)fc.params->scene;
            r->shadow_key_count = fc.shadow_count;
            memcpy(r->shadow_key, fc.shadow_light, fc.shadow_count * sizeof fc.shadow_light[0]);
            fc.shadow_cached = true;
        }
        RN_TRY(rn_graph_vk_collect_times(r));
        for (uint32_t q = 0; q < 2; q++) shaded[q] += ((const uint32_t *)r->counters.mem.mapped)[q];
        for (uint32_t q = 0; q < 2; q++) {
            if (!r->stats || !r->stats_used[q]) continue;
            uint64_t v[2] = {0, 0}; /* fragment, compute invocations (bit order) */
            RN_VK(ctx, vkGetQueryPoolResults(ctx->device, r->stats, q, 1, sizeof v, v, sizeof v,
                                             VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
            invocations[q] += v[0] + v[1];
        }
    }
    double rb0 = rn_now_ms();
    out->width = p->width;
    out->height = p->height;
    st = convert_readback(r, &fc, out);
    if (st != RN_OK) {
        rn_frame_release(out);
        return st;
    }
    out->readback_ms = rn_now_ms() - rb0;
    rn_graph_vk_trim(r);
    out->pass_count = (int)r->last_time_count;
    for (uint32_t i = 0; i < r->last_time_count; i++) {
        out->passes[i] = r->last_times[i];
        out->gpu_ms += r->last_times[i].gpu_ms;
    }
    out->frame_ms = gpu_wall;
    out->lighting_invocations[0] = invocations[0];
    out->lighting_invocations[1] = invocations[1];
    out->lighting_shaded[0] = fc.samples == VK_SAMPLE_COUNT_1_BIT ? 0 : shaded[0];
    out->lighting_shaded[1] = fc.samples == VK_SAMPLE_COUNT_1_BIT ? 0 : shaded[1];
    out->samples = (int)fc.samples;
    out->cpu_ms = cpu_ms;
    /* camera for EXR attributes: OpenEXR's matrices are row-vector (p * M), i.e. the transpose
     * of our column-major column-vector matrices, which is the same memory layout read
     * row-major. */
    memcpy(out->world_to_camera, fc.cam.view.m, 64);
    memcpy(out->world_to_ndc, fc.cam.view_proj.m, 64);
    out->cam_pos[0] = fc.cam.pos.x, out->cam_pos[1] = fc.cam.pos.y, out->cam_pos[2] = fc.cam.pos.z;
    out->fov_deg = fc.cam.fov_deg;
    out->focus_m = fc.cam.focus_m;
    out->fstop = fc.cam.fstop;
    out->focal_length_mm = fc.cam.focal_mm;
    out->ev100 = fc.cam.ev100_auto ? ((float *)r->exposure_buf.mem.mapped)[1] : fc.cam.ev100;
    rn_gpu_scene_report(&r->scenes[p->scene], fc.effects, out);
    return RN_OK;
}

void rn_renderer_dump_graph(const rn_renderer *r, FILE *out, bool dot) {
    rn_graph_dump(&r->graph, out, dot ? RN_GRAPH_DUMP_DOT : RN_GRAPH_DUMP_TEXT);
}

void rn_frame_release(rn_frame *f) {
    if (!f) return;
    free(f->rgba8);
    free(f->hdr);
    free(f->depth);
    free(f->normal);
    free(f->albedo);
    free(f->coc);
    f->rgba8 = NULL;
    f->hdr = f->depth = f->normal = f->albedo = f->coc = NULL;
}
