/* pass_billboards.c — frame step 5 (before the lighting): the talk's billboard reflections and
 * their static shadows. Every emissive quad of the scene and every lamp glow is a textured quad
 * (rn_scene_billboards.c) the reflected eye rays are tested against (refl_shadow_body.glsl).
 *   - once per scene: the billboards' texture array (RGBA8 sRGB, 64x64, seven blur levels per
 *     billboard layer, premultiplied colour and opacity), the static scene's distance-field volume
 * (128x32x64 R16F of exact box/capsule distances over the occluders' bounds) and a host-visible
 * billboard buffer;
 *   - every frame: the billboards into that buffer (the glows turned toward the camera: they
 *     move), then "billboard cull": per light tile, the billboards a reflected ray of the tile may
 *     hit (billboard_cull*.comp), into a graph buffer;
 *   - then "billboard reflections" at half resolution (refl_shadow*.comp): for the surface under
 *     each texel, its reflected ray's ~3 nearest hits among its tile's billboards, with
 *     reflection_shadows their visibility sphere-traced through the volume, composited front to
 *     back (premultiplied colour and the transmittance left for the fill); the lighting
 *     upsamples it bilaterally and composites it over its fill (binding 17). Traced in the
 *     lighting per sample, the billboards cost the 1280x720 street's lighting passes 150-200 ms
 *     on llvmpipe; at half resolution a quarter of the rays (glossy reflections, blurred by
 *     their lobe, lose little).
 * With the effect off the lighting still binds a buffer and a mask (the CPU's buffer and a 1x1
 * stand-in; its shaders skip them). Also the debug views distance_field (a horizontal slice of
 * the volume at the camera's height, seen from above) and reflection_shadows (the upsampled
 * mask), billboard_view.frag. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

_Static_assert(RN_BILLBOARD_TEX_SIZE == NC_GPU_BB_TEX_SIZE &&
                   RN_BILLBOARD_TEX_LEVELS == NC_GPU_BB_TEX_LEVELS,
               "the shaders' billboard texture layout is the scene's");

#define SDF_NX RN_SDF_NX
#define SDF_NY RN_SDF_NY
#define SDF_NZ RN_SDF_NZ
#define SDF_CLAMP_M 32.0f /* R16F keeps ~1.5 cm steps there */
#define SDF_PAD_M RN_SDF_PAD_M

/* The head of the billboard buffer (billboards.glsl BillboardBuf), then the records. */
typedef struct bb_head {
    uint32_t count, tiles_x, tiles_y;
    /* bits 0-7 the reflections' pixel step: 2 (half resolution), 1 (the full-res reference);
     * bit 8: the cull keeps every billboard (rn_renderer_set_light_cull off) */
    uint32_t pad;
    float sdf_lo[4], sdf_scale[4];
} bb_head;
#define BB_RECORDS_BYTES                                                                           \
    ((VkDeviceSize)sizeof(bb_head) + NC_GPU_MAX_BILLBOARDS * sizeof(rn_gpu_billboard))

/* What the half-resolution billboard reflections show: a frame with the same key (the same
 * G-buffer and billboards) reads them as they are, so a change of lens, exposure or anything
 * after the lighting costs neither billboard pass. Compared bytewise (zeroed before filling). */
typedef struct bb_key {
    float view_proj[16]; /* the camera */
    float eye[3];
    uint32_t scene, width, height, samples;
    /* the sub-frame's jitter (rn_frame.c fill_frame_ubo: the sub-frame, their count, the seed):
     * sub-frames of one frame see different G-buffers */
    uint32_t sub_frame, sub_frames, seed;
    uint32_t effects; /* every effect but those after the lighting (BB_KEY_FX_IGNORED) */
    uint32_t lod_off, mesh_cull_off; /* the renderer's geometry switches */
    uint32_t cull_off;               /* every billboard in every tile (the cull's reference) */
    double time_s;
    uint64_t billboards; /* FNV-1a of this frame's billboard records (upload_billboards) */
} bb_key;
#define BB_KEY_FX_IGNORED (NC_FX_BIT(NC_FX_DOF) | NC_FX_BIT(NC_FX_TONEMAP))

typedef struct bb_state {
    rn_pipeline cull[2], shadow[2]; /* 1x, 4x */
    rn_image dummy_mask;            /* 1x1: the lighting's binding 17 with the effect off */
    rn_image refl;                  /* the half-resolution reflections, kept across frames */
    rn_kept kept;                   /* refl for key */
    bb_key key;
} bb_state;

typedef struct bb_frame {
    bool on, cached;
    rn_kept_frame kf; /* the graph pass that writes refl this sub-frame, if any */
    bb_key key;
} bb_frame;

typedef struct bb_data {
    rn_res depth, normal, spec, buf, mask;
    const rn_buffer *src;
    bool ms;
} bb_data;

static void destroy(rn_renderer *r, void *state) {
    bb_state *s = state;
    if (!s) return;
    for (int i = 0; i < 2; i++) {
        rn_pipeline_destroy(&r->ctx, &s->cull[i]);
        rn_pipeline_destroy(&r->ctx, &s->shadow[i]);
    }
    rn_image_destroy(&r->ctx, &s->dummy_mask);
    rn_image_destroy(&r->ctx, &s->refl);
    free(s);
}

static void drop_caches(rn_renderer *r, void *state) {
    bb_state *s = state;
    rn_image_destroy(&r->ctx, &s->refl);
    s->refl.mem.block = UINT32_MAX;
    rn_kept_drop(&s->kept);
}

/* refl at w x h (a new one shows nothing yet) */
static rn_status ensure_refl(rn_renderer *r, bb_state *s, uint32_t w, uint32_t h) {
    if (s->refl.image && s->refl.desc.width == w && s->refl.desc.height == h) return RN_OK;
    drop_caches(r, s);
    rn_image_desc d = {.format = VK_FORMAT_R32G32B32A32_UINT, .width = w, .height = h};
    RN_TRY(rn_image_create(&r->ctx, &d, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT,
                           "billboard reflections", &s->refl));
    return RN_OK;
}

static uint64_t fnv1a(const void *p, size_t n, uint64_t h) {
    const uint8_t *b = p;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

/* An image's every level and layer from UNDEFINED to SHADER_READ_ONLY, after an optional copy of
 * `regions` from staging (or a clear to zero when staging is NULL). */
static rn_status fill_image(rn_ctx *ctx, rn_image *img, const rn_buffer *staging,
                            const VkBufferImageCopy *regions, uint32_t nregions) {
    VkCommandBuffer cmd;
    RN_TRY(rn_cmd_begin_once(ctx, &cmd));
    rn_cmd_image_barrier(cmd, img, VK_PIPELINE_STAGE_2_NONE, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    if (staging) {
        vkCmdCopyBufferToImage(cmd, staging->buffer, img->image,
                               VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, nregions, regions);
    } else {
        VkClearColorValue zero = {.uint32 = {0, 0, 0, 0}};
        VkImageSubresourceRange all = {VK_IMAGE_ASPECT_COLOR_BIT, 0, VK_REMAINING_MIP_LEVELS, 0,
                                       VK_REMAINING_ARRAY_LAYERS};
        vkCmdClearColorImage(cmd, img->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &all);
    }
    rn_cmd_image_barrier(
        cmd, img, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
        VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
        VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
        VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    return rn_cmd_end_once(ctx, cmd);
}

static rn_status create(rn_renderer *r, void **state) {
    bb_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    s->dummy_mask.mem.block = UINT32_MAX;
    s->refl.mem.block = UINT32_MAX;
    rn_status st = RN_OK;
    const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT;
    bool ms4 = (r->ctx.color_samples & VK_SAMPLE_COUNT_4_BIT) != 0;
    for (int i = 0; i < 2; i++) {
        if (i == 1 && !ms4) break;
        rn_pipeline_desc c = {
            .name = i ? "billboard cull 4x" : "billboard cull",
            .cs = i ? RN_SPV(spv_billboard_cull_ms_comp) : RN_SPV(spv_billboard_cull_comp),
            .bindings = {RN_B_UBO, RN_B_TEX(cs), RN_B_TEX(cs), RN_B_SSBO(cs), RN_B_SSBO(cs),
                         RN_B_TEX(cs)},
            .binding_count = 6,
        };
        if ((st = rn_pipeline_create(r, &c, &s->cull[i])) != RN_OK) goto fail;
        rn_pipeline_desc h = {
            .name = i ? "billboard reflections 4x" : "billboard reflections",
            .cs = i ? RN_SPV(spv_refl_shadow_ms_comp) : RN_SPV(spv_refl_shadow_comp),
            .bindings = {RN_B_UBO, RN_B_TEX(cs), RN_B_TEX(cs), RN_B_SSBO(cs), RN_B_TEX(cs),
                         RN_B_STORAGE_IMG(cs), RN_B_TEX(cs), RN_B_TEX(cs)},
            .binding_count = 8,
        };
        if ((st = rn_pipeline_create(r, &h, &s->shadow[i])) != RN_OK) goto fail;
    }
    rn_image_desc md = {.format = VK_FORMAT_R32G32B32A32_UINT, .width = 1, .height = 1};
    if ((st = rn_image_create(&r->ctx, &md,
                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                              "reflection shadows (off)", &s->dummy_mask)) != RN_OK)
        goto fail;
    if ((st = fill_image(&r->ctx, &s->dummy_mask, NULL, NULL, 0)) != RN_OK) goto fail;
    *state = s;
    return RN_OK;
fail:
    destroy(r, s);
    return st;
}

/* IEEE half of a finite float (round to nearest; the volume's values are within +-SDF_CLAMP_M). */
static uint16_t half_of(float f) {
    uint32_t x;
    memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u;
    int32_t e = (int32_t)((x >> 23) & 0xff) - 127 + 15;
    uint32_t m = x & 0x7fffffu;
    if (e <= 0) { /* subnormal or zero */
        if (e < -10) return (uint16_t)sign;
        m |= 0x800000u;
        uint32_t sh = (uint32_t)(14 - e);
        return (uint16_t)(sign | ((m + (1u << (sh - 1))) >> sh));
    }
    if (e >= 31) return (uint16_t)(sign | 0x7bffu);
    uint32_t h = sign | ((uint32_t)e << 10) | (m >> 13);
    if (m & 0x1000u) h++; /* round (carries into the exponent correctly) */
    return (uint16_t)h;
}

static rn_status staging_create(rn_ctx *ctx, VkDeviceSize size, rn_buffer *out) {
    return rn_buffer_create(ctx, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                            VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                            "billboard staging", out);
}

static rn_status make_texture(rn_renderer *r, rn_gpu_scene *g) {
    rn_ctx *ctx = &r->ctx;
    const rn_scene *s = &g->cpu;
    uint32_t layers = s->billboard_layers;
    if (!layers || !s->billboard_pixels) return RN_ERR_INTERNAL;
    rn_image_desc d = {.format = VK_FORMAT_R8G8B8A8_SRGB,
                       .width = RN_BILLBOARD_TEX_SIZE,
                       .height = RN_BILLBOARD_TEX_SIZE,
                       .layers = layers * RN_BILLBOARD_TEX_LEVELS};
    RN_TRY(rn_image_create(ctx, &d, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                           "billboard textures", &g->billboard_tex));
    uint64_t lb = rn_billboard_layer_bytes();
    rn_buffer staging;
    RN_TRY(staging_create(ctx, lb * layers, &staging));
    memcpy(staging.mem.mapped, s->billboard_pixels, (size_t)(lb * layers));
    VkBufferImageCopy c = {
        .imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, d.layers},
        .imageExtent = {RN_BILLBOARD_TEX_SIZE, RN_BILLBOARD_TEX_SIZE, 1},
    };
    rn_status st = fill_image(ctx, &g->billboard_tex, &staging, &c, 1);
    rn_buffer_destroy(ctx, &staging);
    return st;
}

static rn_status make_volume(rn_renderer *r, rn_gpu_scene *g, float lo[3], float hi[3]) {
    rn_ctx *ctx = &r->ctx;
    const rn_scene *s = &g->cpu;
    rn_occluders_bounds(s, SDF_PAD_M, lo, hi);
    const size_t n = (size_t)SDF_NX * SDF_NY * SDF_NZ;
    float *v = rn_malloc(n * sizeof *v);
    if (!v) return RN_ERR_NO_MEMORY;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    rn_occluders_volume(s, lo, hi, SDF_NX, SDF_NY, SDF_NZ, SDF_CLAMP_M, v);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    rn_logf(&ctx->log, RN_LOG_INFO,
            "scene %s: distance field %ux%ux%u over %.1f x %.1f x %.1f m from %u occluders in "
            "%.1f ms",
            nc_scene_names[s->id], SDF_NX, SDF_NY, SDF_NZ, hi[0] - lo[0], hi[1] - lo[1],
            hi[2] - lo[2], s->occluder_count,
            (double)(t1.tv_sec - t0.tv_sec) * 1e3 + (double)(t1.tv_nsec - t0.tv_nsec) * 1e-6);
    rn_image_desc d = {.format = VK_FORMAT_R16_SFLOAT, .width = SDF_NX, .height = SDF_NY};
    rn_status st = rn_image_create_3d(ctx, &d, SDF_NZ,
                                      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                      "distance field", &g->sdf);
    rn_buffer staging = {.mem.block = UINT32_MAX};
    if (st == RN_OK) st = staging_create(ctx, n * 2, &staging);
    if (st == RN_OK) {
        uint16_t *h = staging.mem.mapped;
        for (size_t i = 0; i < n; i++) h[i] = half_of(v[i]);
        VkBufferImageCopy c = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                               .imageExtent = {SDF_NX, SDF_NY, SDF_NZ}};
        st = fill_image(ctx, &g->sdf, &staging, &c, 1);
    }
    rn_buffer_destroy(ctx, &staging);
    free(v);
    return st;
}

/* The scene's billboard resources, on its first frame. */
static rn_status ensure_scene(rn_renderer *r, rn_gpu_scene *g) {
    if (g->billboards_ready) return RN_OK;
    rn_ctx *ctx = &r->ctx;
    float lo[3], hi[3];
    rn_status st = make_texture(r, g);
    if (st == RN_OK) st = make_volume(r, g, lo, hi);
    if (st == RN_OK)
        st = rn_buffer_create(ctx, BB_RECORDS_BYTES, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                              VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                  VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                              "billboards (CPU)", &g->billboard_buf);
    if (st != RN_OK) {
        rn_image_destroy(ctx, &g->billboard_tex);
        rn_image_destroy(ctx, &g->sdf);
        rn_buffer_destroy(ctx, &g->billboard_buf);
        return st;
    }
    bb_head *h = g->billboard_buf.mem.mapped;
    memset(h, 0, sizeof *h);
    float vox = 0.0f;
    for (int k = 0; k < 3; k++) {
        const uint32_t dim[3] = {SDF_NX, SDF_NY, SDF_NZ};
        h->sdf_lo[k] = lo[k];
        h->sdf_scale[k] = 1.0f / (hi[k] - lo[k]);
        vox = fmaxf(vox, (hi[k] - lo[k]) / (float)dim[k]);
    }
    h->sdf_lo[3] = vox;
    g->billboards_ready = true;
    return RN_OK;
}

static float len3(const float v[3]) { return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* This frame's billboards into the CPU's buffer (the previous frame's fence has passed): the
 * glows turned about their v axis to face the camera. */
static void upload_billboards(const rn_frame_ctx *fc, rn_gpu_scene *g) {
    const rn_scene *s = &g->cpu;
    bb_head *h = g->billboard_buf.mem.mapped;
    rn_gpu_billboard *out = (rn_gpu_billboard *)(h + 1);
    uint32_t n =
        s->billboard_count < NC_GPU_MAX_BILLBOARDS ? s->billboard_count : NC_GPU_MAX_BILLBOARDS;
    const float eye[3] = {fc->cam.pos.x, fc->cam.pos.y, fc->cam.pos.z};
    for (uint32_t i = 0; i < n; i++) {
        const rn_billboard *b = &s->billboards[i];
        float u[3], v[3], nrm[3];
        memcpy(u, b->half_u, sizeof u);
        memcpy(v, b->half_v, sizeof v);
        if (b->flags & RN_BILLBOARD_FACE_EYE) {
            float lv = len3(v), lu = len3(u);
            float vd[3] = {v[0] / lv, v[1] / lv, v[2] / lv};
            float to[3] = {eye[0] - b->center[0], eye[1] - b->center[1], eye[2] - b->center[2]};
            float along = to[0] * vd[0] + to[1] * vd[1] + to[2] * vd[2];
            for (int k = 0; k < 3; k++) to[k] -= along * vd[k];
            float lt = len3(to);
            if (lt > 1e-4f) {
                /* u = v x n, so that u x v = n points at the eye */
                float ud[3] = {vd[1] * to[2] - vd[2] * to[1], vd[2] * to[0] - vd[0] * to[2],
                               vd[0] * to[1] - vd[1] * to[0]};
                for (int k = 0; k < 3; k++) u[k] = ud[k] / lt * lu;
            }
        }
        nrm[0] = u[1] * v[2] - u[2] * v[1];
        nrm[1] = u[2] * v[0] - u[0] * v[2];
        nrm[2] = u[0] * v[1] - u[1] * v[0];
        float ln = len3(nrm), lu2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2],
              lv2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        rn_gpu_billboard *o = &out[i];
        for (int k = 0; k < 3; k++) {
            o->center[k] = b->center[k];
            o->axis_u[k] = lu2 > 0 ? u[k] / lu2 : 0.0f;
            o->axis_v[k] = lv2 > 0 ? v[k] / lv2 : 0.0f;
            o->normal[k] = ln > 0 ? nrm[k] / ln : 0.0f;
            o->radiance[k] = b->radiance[k];
        }
        o->center[3] = (float)b->layer;
        o->axis_u[3] = sqrtf(lu2);
        o->axis_v[3] = sqrtf(lv2);
        o->normal[3] = (b->flags & RN_BILLBOARD_TWO_SIDED) ? (float)NC_GPU_BB_TWO_SIDED : 0.0f;
        o->radiance[3] = b->opacity;
    }
    h->count = n;
    /* the pixel step the reflections trace at; with the light culling off (render.billboards'
     * reference) every tile keeps every billboard */
    h->pad = (fc->r->billboards_full_res ? 1u : 2u) | (fc->r->light_cull_off ? 0x100u : 0u);
}

static rn_status prepare(void *state, void *frame, rn_frame_ctx *fc) {
    bb_state *s = state;
    bb_frame *f = frame;
    f->kf.pass = RN_GRAPH_NONE;
    f->on = (fc->effects & NC_FX_BIT(NC_FX_BILLBOARD_REFLECTIONS)) != 0;
    f->cached = false;
    rn_gpu_scene *g = &fc->r->scenes[fc->params->scene];
    RN_TRY(ensure_scene(fc->r, g));
    upload_billboards(fc, g);
    if (!f->on) return RN_OK;
    /* RN_SIZE_HALF of this frame, rounded up as the graph does (the graph's own size is the
     * previous frame's until this one is declared) */
    uint32_t div = fc->r->billboards_full_res ? 1u : 2u; /* the reference: every pixel */
    RN_TRY(ensure_refl(fc->r, s, (fc->width + div - 1) / div, (fc->height + div - 1) / div));
    return RN_OK;
}

/* This sub-frame's key, and whether the kept reflections show it. */
static void make_key(const bb_state *s, bb_frame *f, const rn_frame_ctx *fc) {
    const rn_gpu_scene *g = &fc->r->scenes[fc->params->scene];
    const bb_head *h = g->billboard_buf.mem.mapped;
    memset(&f->key, 0, sizeof f->key);
    memcpy(f->key.view_proj, fc->cam.view_proj.m, sizeof f->key.view_proj);
    f->key.eye[0] = fc->cam.pos.x, f->key.eye[1] = fc->cam.pos.y, f->key.eye[2] = fc->cam.pos.z;
    f->key.scene = (uint32_t)fc->params->scene;
    f->key.width = fc->width, f->key.height = fc->height;
    f->key.samples = (uint32_t)fc->samples;
    f->key.effects = fc->effects & ~BB_KEY_FX_IGNORED;
    f->key.lod_off = fc->r->lod_off, f->key.mesh_cull_off = fc->r->mesh_cull_off;
    f->key.cull_off = fc->r->light_cull_off;
    f->key.time_s = fc->params->time_s;
    if (fc->sub_frames > 1) f->key.sub_frame = fc->sub_frame, f->key.sub_frames = fc->sub_frames;
    f->key.seed = (uint32_t)fc->params->seed; /* the frame's shaders see it */
    f->key.billboards =
        fnv1a(h, sizeof *h + h->count * sizeof(rn_gpu_billboard), 0xcbf29ce484222325ull);
    f->cached = rn_kept_shows(&s->kept, &s->key, &f->key, sizeof f->key);
}

static void record_cull(const rn_record_ctx *rc, void *state, void *data) {
    bb_state *s = state;
    const bb_data *d = data;
    rn_renderer *r = rc->r;
    const rn_pipeline *p = &s->cull[d->ms];
    rn_write w[6] = {
        rn_write_frame(rc->fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->depth), r->samp_nearest_clamp),
        rn_write_sampled(2, rn_graph_vk_image(r, d->normal), r->samp_nearest_clamp),
        rn_write_buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->buf)),
        rn_write_buffer(4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, d->src),
        rn_write_sampled(5, rn_graph_vk_image(r, d->spec), r->samp_nearest_clamp),
    };
    vkCmdBindPipeline(rc->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->pipeline);
    rn_push_descriptors(rc->cmd, p, w, 6);
    const uint32_t t = NC_GPU_LIGHT_TILE, gsz = NC_GPU_LIGHT_CULL_GROUP;
    uint32_t tx = (rc->fc->width + t - 1) / t, ty = (rc->fc->height + t - 1) / t;
    vkCmdDispatch(rc->cmd, (tx + gsz - 1) / gsz, (ty + gsz - 1) / gsz, 1);
}

static void record_shadow(const rn_record_ctx *rc, void *state, void *data) {
    bb_state *s = state;
    const bb_data *d = data;
    rn_renderer *r = rc->r;
    const rn_pipeline *p = &s->shadow[d->ms];
    const rn_gpu_scene *g = &r->scenes[rc->fc->params->scene];
    rn_image *mask = rn_graph_vk_image(r, d->mask);
    rn_write w[8] = {
        rn_write_frame(rc->fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->depth), r->samp_nearest_clamp),
        rn_write_sampled(2, rn_graph_vk_image(r, d->normal), r->samp_nearest_clamp),
        rn_write_buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->buf)),
        rn_write_sampled(4, &g->sdf, r->samp_linear_clamp),
        rn_write_storage_image(5, mask),
        rn_write_sampled(6, rn_graph_vk_image(r, d->spec), r->samp_nearest_clamp),
        rn_write_sampled_array(7, &g->billboard_tex, r->samp_linear_clamp),
    };
    vkCmdBindPipeline(rc->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->pipeline);
    rn_push_descriptors(rc->cmd, p, w, 8);
    const uint32_t gsz = NC_GPU_REFL_SHADOW_GROUP;
    /* the kept image is the frame's half size (prepare) */
    uint32_t w2 = mask->desc.width, h2 = mask->desc.height;
    vkCmdDispatch(rc->cmd, (w2 + gsz - 1) / gsz, (h2 + gsz - 1) / gsz, 1);
}

/* Bytes of the billboard buffer for a frame: head, records, the tiles' lists. */
static uint64_t buffer_bytes(const rn_frame_ctx *fc) {
    const uint32_t t = NC_GPU_LIGHT_TILE;
    uint64_t tiles = (uint64_t)((fc->width + t - 1) / t) * ((fc->height + t - 1) / t);
    return BB_RECORDS_BYTES + tiles * NC_GPU_BB_TILE_UINTS * 4;
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    bb_state *s = state;
    bb_frame *f = frame;
    rn_graph *g = fc->graph;
    rn_gpu_scene *gs = &fc->r->scenes[fc->params->scene];
    bool on = f->on;
    f->kf.pass = RN_GRAPH_NONE;
    if (on) make_key(s, f, fc);
    rn_image_desc mdd = {.format = VK_FORMAT_R32G32B32A32_UINT, .width = 1, .height = 1};
    if (!on || f->cached) {
        /* what the lighting binds with the effect off (it does not read them then), and what
         * the debug views read the volume's placement from with the reflections cached */
        rn_bb_set(fc, RN_BB_BILLBOARDS,
                  rn_graph_import_buffer(g, "billboards (CPU)", gs->billboard_buf.size,
                                         &gs->billboard_buf));
    }
    rn_res refl = RN_GRAPH_NONE;
    if (on)
        refl = rn_graph_import_image(g, "billboard reflections", &s->refl.desc, &s->refl,
                                     s->kept.layout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    if (on && f->cached) {
        rn_bb_set(fc, RN_BB_REFL_SHADOW, refl);
        return RN_OK;
    }
    if (!on) {
        rn_bb_set(fc, RN_BB_REFL_SHADOW,
                  rn_graph_import_image(g, "billboard reflections (off)", &mdd, &s->dummy_mask,
                                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                        VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL));
        return RN_OK;
    }
    bb_data *d = rn_graph_alloc(g, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->ms = fc->samples != VK_SAMPLE_COUNT_1_BIT;
    d->src = &gs->billboard_buf;
    d->depth = rn_bb_get(fc, RN_BB_DEPTH);
    d->normal = rn_bb_get(fc, RN_BB_GB_NORMAL);
    d->spec = rn_bb_get(fc, RN_BB_GB_SPEC);
    uint32_t p = rn_graph_add_pass(g, "billboard cull", record_cull, s);
    rn_graph_pass_attach(g, p, d);
    rn_graph_read(g, p, d->depth, RN_ACCESS_SAMPLED_COMPUTE);
    rn_graph_read(g, p, d->normal, RN_ACCESS_SAMPLED_COMPUTE);
    rn_graph_read(g, p, d->spec, RN_ACCESS_SAMPLED_COMPUTE);
    d->buf = rn_graph_write(g, p, rn_graph_create_buffer(g, "billboard tiles", buffer_bytes(fc)),
                            RN_ACCESS_STORAGE_WRITE);
    rn_bb_set(fc, RN_BB_BILLBOARDS, d->buf);
    /* the billboard reflections themselves, at half resolution, with their shadows where
     * reflection_shadows is on (the shader reads the switch), into the kept image */
    uint32_t q = rn_graph_add_pass(g, "billboard reflections", record_shadow, s);
    rn_graph_pass_attach(g, q, d);
    rn_graph_read(g, q, d->depth, RN_ACCESS_SAMPLED_COMPUTE);
    rn_graph_read(g, q, d->normal, RN_ACCESS_SAMPLED_COMPUTE);
    rn_graph_read(g, q, d->spec, RN_ACCESS_SAMPLED_COMPUTE);
    rn_graph_read(g, q, d->buf, RN_ACCESS_STORAGE_READ);
    d->mask = rn_graph_write(g, q, refl, RN_ACCESS_STORAGE_WRITE);
    rn_bb_set(fc, RN_BB_REFL_SHADOW, d->mask);
    rn_kept_rewrite(&s->kept, &f->kf, q);
    return RN_OK;
}

static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    bb_state *s = state;
    bb_frame *f = frame;
    if (!rn_kept_finish(&s->kept, &f->kf, fc->graph, &s->key, &f->key, sizeof f->key)) return RN_OK;
    f->cached = true;
    fc->out->billboard_renders++;
    return RN_OK;
}

const rn_pass_desc rn_pass_billboards = {
    .name = "billboards",
    .effects = NC_FX_BIT(NC_FX_BILLBOARD_REFLECTIONS) | NC_FX_BIT(NC_FX_REFLECTION_SHADOWS),
    .reads = RN_BB_BIT(DEPTH) | RN_BB_BIT(GB_NORMAL) | RN_BB_BIT(GB_SPEC),
    .writes = RN_BB_BIT(BILLBOARDS) | RN_BB_BIT(REFL_SHADOW),
    .frame_size = sizeof(bb_frame),
    .create = create,
    .prepare = prepare,
    .declare = declare,
    .finish = finish,
    .drop_caches = drop_caches,
    .destroy = destroy,
};

/* ---- debug views: view=distance_field, view=reflection_shadows ---- */

typedef struct bbv_data {
    rn_res depth, normal, buf, mask, out;
} bbv_data;

static rn_status view_create(rn_renderer *r, void **state) {
    const VkShaderStageFlags fs = VK_SHADER_STAGE_FRAGMENT_BIT;
    rn_pipeline_desc d = {
        .name = "billboard debug view",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_billboard_view_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(fs), RN_B_TEX(fs), RN_B_SSBO(fs), RN_B_TEX(fs),
                     RN_B_TEX(fs)},
        .binding_count = 6,
        .color_formats = {RN_LDR_FORMAT},
        .color_count = 1,
    };
    return rn_pass_state_with_pipeline(r, sizeof(rn_pipeline), &d, state);
}

static void view_record(const rn_record_ctx *rc, void *state, void *data) {
    const bbv_data *d = data;
    rn_renderer *r = rc->r;
    const rn_gpu_scene *g = &r->scenes[rc->fc->params->scene];
    rn_res c = d->out;
    rn_write w[6] = {
        rn_write_frame(rc->fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->depth), r->samp_nearest_clamp),
        rn_write_sampled(2, rn_graph_vk_image(r, d->normal), r->samp_nearest_clamp),
        rn_write_buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->buf)),
        rn_write_sampled(4, &g->sdf, r->samp_linear_clamp),
        rn_write_sampled(5, rn_graph_vk_image(r, d->mask), r->samp_nearest_clamp),
    };
    rn_draw_fullscreen(rc, state, &c, 1, RN_GRAPH_NONE, w, 6, rc->fc->width, rc->fc->height);
}

static rn_status view_declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    /* each of the two descriptors draws its own view */
    if (!fc->last_sub_frame || !(fc->declaring->views & RN_VIEW_BIT(fc->params->view)))
        return RN_OK;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "billboard debug view", view_record, state);
    bbv_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->depth = rn_bb_get(fc, RN_BB_DEPTH_RESOLVED);
    d->normal = rn_bb_get(fc, RN_BB_NORMAL_RESOLVED);
    d->buf = rn_bb_get(fc, RN_BB_BILLBOARDS);
    d->mask = rn_bb_get(fc, RN_BB_REFL_SHADOW);
    rn_graph_read(g, p, d->depth, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->normal, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->buf, RN_ACCESS_STORAGE_READ_FRAGMENT);
    rn_graph_read(g, p, d->mask, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_image_desc id = {.format = RN_LDR_FORMAT, .rel = RN_SIZE_FULL};
    d->out = rn_graph_write(g, p, rn_graph_create_image(g, "ldr", &id), RN_ACCESS_COLOR_WRITE);
    rn_bb_set(fc, RN_BB_LDR, d->out);
    return RN_OK;
}

static void view_destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

#define VIEW_READS                                                                                 \
    (RN_BB_BIT(DEPTH_RESOLVED) | RN_BB_BIT(NORMAL_RESOLVED) | RN_BB_BIT(BILLBOARDS) |              \
     RN_BB_BIT(REFL_SHADOW))

/* Two descriptors of the one view pass: the mask needs its effects, the volume none. */
const rn_pass_desc rn_pass_distance_field_view = {
    .name = "distance field view",
    .views = RN_VIEW_BIT(NC_VIEW_DISTANCE_FIELD),
    .reads = VIEW_READS,
    .writes = RN_BB_BIT(LDR),
    .create = view_create,
    .declare = view_declare,
    .destroy = view_destroy,
};

const rn_pass_desc rn_pass_reflection_shadows_view = {
    .name = "reflection shadows view",
    .views = RN_VIEW_BIT(NC_VIEW_REFLECTION_SHADOWS),
    .view_fx = NC_FX_BIT(NC_FX_BILLBOARD_REFLECTIONS) | NC_FX_BIT(NC_FX_REFLECTION_SHADOWS),
    .reads = VIEW_READS,
    .writes = RN_BB_BIT(LDR),
    .create = view_create,
    .declare = view_declare,
    .destroy = view_destroy,
};
