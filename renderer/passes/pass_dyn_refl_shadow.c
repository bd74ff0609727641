/* pass_dyn_refl_shadow.c — frame step 5c (before lighting): dynamic reflection shadows, the
 * Samaritan talk's "crucial for grounding objects" part of reflection_shadows, for a single
 * reflection plane, the ground (y = 0): the dynamic objects (the character: rn_mesh.dynamic) are
 * drawn from the mirrored eye into a small image storing, per texel, how far along the reflected
 * ray they are (dyn_refl_occluder.frag, quarter of the frame's width and height); then one quad per
 * occluding texel, its size computed from that stored depth, is blended into a mask
 * (dyn_refl_mask.vert/.frag) that darkens the reflections they block. The mask goes to the
 * lighting through RN_BB_REFL_DYN_SHADOW (binding 11; reflections.glsl refl_dyn_visibility):
 * the ground's cubemap/sky fill and the billboard reflections composited over the fill are
 * multiplied by it; the planar reflection needs none (the character is in its image).
 *
 * Kept across frames like the planar reflection (the same key: camera, scene, time, size), so a
 * lens-only change renders nothing. Without the effect, a camera not above the plane or no dynamic
 * object in the mirrored view, the slot is a 1x1 cleared (unshadowed) mask. */
#include <math.h>
#include <string.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

#define MASK_FORMAT VK_FORMAT_R16_SFLOAT
#define OCC_FORMAT VK_FORMAT_R32G32_SFLOAT
/* The glossy spread the quads are sized for (radians): a wet street's reflections (specular
 * power ~500: reflections.glsl refl_spread) */
#define DYN_SPREAD 0.08f

typedef struct dyn_key {
    float view_proj[16];
    float eye[3];
    uint32_t scene, width, height;
    double time_s;
} dyn_key;

typedef struct dyn_state {
    rn_pipeline occ_pipe;  /* planar.vert + dyn_refl_occluder.frag */
    rn_pipeline mask_pipe; /* dyn_refl_mask.vert/.frag */
    rn_image mask;         /* persistent, quarter size */
    rn_kept kept;          /* mask across frames, for key */
    dyn_key key;
} dyn_state;

typedef struct dyn_frame {
    bool on, cached;
    rn_kept_frame kf; /* the mask pass this sub-frame, if any */
    dyn_key key;
    int32_t rect[4]; /* occluder texels the dynamic objects can cover: x0, y0, w, h */
} dyn_frame;

typedef struct dyn_data {
    rn_res occ, depth, out;
    rn_mat4 mirror_vp;
    int32_t rect[4];
} dyn_data;

static bool device_can(const rn_renderer *r) {
    VkPhysicalDeviceFeatures f;
    vkGetPhysicalDeviceFeatures(r->ctx.phys, &f);
    return f.shaderClipDistance == VK_TRUE;
}

static void drop_caches(rn_renderer *r, void *state) {
    dyn_state *s = state;
    rn_image_destroy(&r->ctx, &s->mask);
    rn_kept_drop(&s->kept);
}

static void destroy(rn_renderer *r, void *state) {
    dyn_state *s = state;
    if (!s) return;
    drop_caches(r, s);
    rn_pipeline_destroy(&r->ctx, &s->occ_pipe);
    rn_pipeline_destroy(&r->ctx, &s->mask_pipe);
    free(s);
}

static rn_status create(rn_renderer *r, void **state) {
    dyn_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = RN_OK;
    if (device_can(r)) {
        rn_pipeline_desc d = {
            .name = "dyn refl occluders",
            .vs = RN_SPV(spv_planar_vert),
            .fs = RN_SPV(spv_dyn_refl_occluder_frag),
            .bindings = {RN_B_UBO},
            .binding_count = 1,
            .push_size = 80, /* planar.vert's: {material, mesh, pad, pad}, mirrored VP */
            .vertex_input = true,
            .cull = VK_CULL_MODE_FRONT_BIT, /* mirrored: see pass_planar.c */
            .depth_test = true,
            .depth_write = true,
            .depth_compare = VK_COMPARE_OP_GREATER_OR_EQUAL,
            .depth_format = RN_DEPTH_FORMAT,
            .color_formats = {OCC_FORMAT},
            .color_count = 1,
        };
        if ((st = rn_pipeline_create(r, &d, &s->occ_pipe)) != RN_OK) goto fail;
        rn_pipeline_desc m = {
            .name = "dyn refl mask",
            .vs = RN_SPV(spv_dyn_refl_mask_vert),
            .fs = RN_SPV(spv_dyn_refl_mask_frag),
            .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_VERTEX_BIT)},
            .binding_count = 2,
            .push_size = 32,
            .blend = RN_BLEND_ALPHA,
            .color_formats = {MASK_FORMAT},
            .color_count = 1,
        };
        if ((st = rn_pipeline_create(r, &m, &s->mask_pipe)) != RN_OK) goto fail;
    }
    *state = s;
    return RN_OK;
fail:
    destroy(r, s);
    return st;
}

static uint32_t device_effects(const rn_renderer *r, void *state) {
    (void)state;
    return device_can(r) ? NC_FX_BIT(NC_FX_REFLECTION_SHADOWS) : 0;
}

/* The occluder texels (of a w x h image) the dynamic meshes project to in the mirrored view:
 * false when none is in it. */
static bool dynamic_rect(const rn_frame_ctx *fc, const rn_mat4 *mvp, uint32_t w, uint32_t h,
                         int32_t rect[4]) {
    const rn_scene *sc = &fc->r->scenes[fc->params->scene].cpu;
    float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    bool any = false, behind = false;
    for (uint32_t i = 0; i < sc->mesh_count; i++) {
        const rn_mesh *m = &sc->meshes[i];
        if (!m->dynamic || !m->index_count || m->shadow_only || m->lod_child) continue;
        if (m->bounds_max[1] <= 1e-3f || rn_aabb_outside(mvp, m->bounds_min, m->bounds_max, false))
            continue;
        any = true;
        for (int c = 0; c < 8; c++) {
            rn_vec3 p = rn_v3((c & 1) ? m->bounds_max[0] : m->bounds_min[0],
                              (c & 2) ? m->bounds_max[1] : m->bounds_min[1],
                              (c & 4) ? m->bounds_max[2] : m->bounds_min[2]);
            float q[4];
            rn_m4_mul_point(mvp, p, q);
            if (!(q[3] > 1e-4f)) {
                behind = true;
                continue;
            }
            x0 = fminf(x0, q[0] / q[3]), x1 = fmaxf(x1, q[0] / q[3]);
            y0 = fminf(y0, q[1] / q[3]), y1 = fmaxf(y1, q[1] / q[3]);
        }
    }
    if (!any) return false;
    if (behind) x0 = y0 = -1.f, x1 = y1 = 1.f; /* a box around the eye: the whole image */
    int32_t tx0 = (int32_t)floorf((fmaxf(x0, -1.f) * 0.5f + 0.5f) * (float)w) - 1;
    int32_t ty0 = (int32_t)floorf((fmaxf(y0, -1.f) * 0.5f + 0.5f) * (float)h) - 1;
    int32_t tx1 = (int32_t)ceilf((fminf(x1, 1.f) * 0.5f + 0.5f) * (float)w) + 1;
    int32_t ty1 = (int32_t)ceilf((fminf(y1, 1.f) * 0.5f + 0.5f) * (float)h) + 1;
    if (tx0 < 0) tx0 = 0;
    if (ty0 < 0) ty0 = 0;
    if (tx1 > (int32_t)w) tx1 = (int32_t)w;
    if (ty1 > (int32_t)h) ty1 = (int32_t)h;
    if (tx1 <= tx0 || ty1 <= ty0) return false;
    rect[0] = tx0, rect[1] = ty0, rect[2] = tx1 - tx0, rect[3] = ty1 - ty0;
    return true;
}

static rn_status prepare(void *state, void *frame, rn_frame_ctx *fc) {
    dyn_state *s = state;
    dyn_frame *f = frame;
    f->kf.pass = RN_GRAPH_NONE;
    f->on = (fc->effects & NC_FX_BIT(NC_FX_REFLECTION_SHADOWS)) && s->occ_pipe.pipeline &&
            fc->cam.pos.y > 1e-3f;
    if (!f->on) return RN_OK;
    uint32_t w = (fc->width + 3) / 4, h = (fc->height + 3) / 4; /* RN_SIZE_QUARTER */
    rn_mat4 mvp = rn_mirror_view_proj(&fc->cam);
    if (!(f->on = dynamic_rect(fc, &mvp, w, h, f->rect))) return RN_OK;
    if (!s->mask.image || s->mask.desc.width != w || s->mask.desc.height != h) {
        drop_caches(fc->r, s);
        rn_image_desc d = {.format = MASK_FORMAT, .width = w, .height = h};
        RN_TRY(rn_image_create(&fc->r->ctx, &d,
                               VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                               "dynamic reflection shadows", &s->mask));
    }
    memset(&f->key, 0, sizeof f->key);
    memcpy(f->key.view_proj, fc->cam.view_proj.m, sizeof f->key.view_proj);
    f->key.eye[0] = fc->cam.pos.x, f->key.eye[1] = fc->cam.pos.y, f->key.eye[2] = fc->cam.pos.z;
    f->key.scene = (uint32_t)fc->params->scene;
    f->key.width = fc->width, f->key.height = fc->height;
    f->key.time_s = fc->params->time_s;
    f->cached = rn_kept_shows(&s->kept, &s->key, &f->key, sizeof f->key);
    return RN_OK;
}

static void record_occluders(const rn_record_ctx *rc, void *state, void *data) {
    dyn_state *s = state;
    const dyn_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_gpu_scene *sc = &rc->r->scenes[fc->params->scene];
    const rn_image *img = rn_graph_vk_image(rc->r, d->occ);
    rn_begin_rendering(rc, &d->occ, 1, d->depth, img->desc.width, img->desc.height);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->occ_pipe.pipeline);
    rn_write w[1] = {rn_write_frame(fc)};
    rn_push_descriptors(cmd, &s->occ_pipe, w, 1);
    rn_bind_scene(cmd, NULL, sc);
    vkCmdPushConstants(cmd, s->occ_pipe.layout, VK_SHADER_STAGE_ALL, 16, 64, d->mirror_vp.m);
    for (uint32_t i = 0; i < sc->cpu.mesh_count; i++) {
        const rn_mesh *m = &sc->cpu.meshes[i];
        if (!m->dynamic || !m->index_count || m->shadow_only || m->lod_child) continue;
        if (rn_aabb_outside(&d->mirror_vp, m->bounds_min, m->bounds_max, false)) continue;
        rn_draw_mesh(cmd, &s->occ_pipe, sc, i);
    }
    vkCmdEndRendering(cmd);
}

static void record_mask(const rn_record_ctx *rc, void *state, void *data) {
    dyn_state *s = state;
    const dyn_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    rn_renderer *r = rc->r;
    rn_begin_rendering(rc, &d->out, 1, RN_GRAPH_NONE, s->mask.desc.width, s->mask.desc.height);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->mask_pipe.pipeline);
    rn_write w[2] = {rn_write_frame(rc->fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->occ), r->samp_nearest_clamp)};
    rn_push_descriptors(cmd, &s->mask_pipe, w, 2);
    struct {
        int32_t rect[4];
        float k[4];
    } pc = {{d->rect[0], d->rect[1], d->rect[2], d->rect[3]}, {DYN_SPREAD, 0, 0, 0}};
    vkCmdPushConstants(cmd, s->mask_pipe.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, &pc);
    vkCmdDraw(cmd, 6, (uint32_t)(d->rect[2] * d->rect[3]), 0, 0);
    vkCmdEndRendering(cmd);
}

/* The stand-in: a cleared 1x1 mask (nothing shadowed). */
static void record_clear(const rn_record_ctx *rc, void *state, void *data) {
    (void)state;
    const dyn_data *d = data;
    rn_begin_rendering(rc, &d->out, 1, RN_GRAPH_NONE, 1, 1);
    vkCmdEndRendering(rc->cmd);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    dyn_state *s = state;
    dyn_frame *f = frame;
    rn_graph *g = fc->graph;
    f->kf.pass = RN_GRAPH_NONE;
    if (!f->on) {
        rn_image_desc od = {.format = MASK_FORMAT, .width = 1, .height = 1};
        uint32_t p = rn_graph_add_pass(g, "dyn refl shadow (none)", record_clear, s);
        dyn_data *d = rn_graph_pass_data(g, p, sizeof *d);
        if (!d) return RN_ERR_INTERNAL;
        d->out = rn_graph_write_clear(g, p, rn_graph_create_image(g, "dyn refl shadow (none)", &od),
                                      RN_ACCESS_COLOR_WRITE, (VkClearValue){0});
        rn_bb_set(fc, RN_BB_REFL_DYN_SHADOW, d->out);
        return RN_OK;
    }
    rn_res mask = rn_graph_import_image(g, "dyn refl shadow", &s->mask.desc, &s->mask,
                                        s->kept.layout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    if (f->cached) {
        rn_bb_set(fc, RN_BB_REFL_DYN_SHADOW, mask);
        return RN_OK;
    }
    dyn_data *d = rn_graph_alloc(g, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->mirror_vp = rn_mirror_view_proj(&fc->cam);
    memcpy(d->rect, f->rect, sizeof d->rect);
    uint32_t p = rn_graph_add_pass(g, "dyn refl occluders", record_occluders, s);
    rn_graph_pass_attach(g, p, d);
    rn_image_desc od = {.format = OCC_FORMAT, .rel = RN_SIZE_QUARTER};
    d->occ = rn_graph_write_clear(g, p, rn_graph_create_image(g, "dyn refl occluders", &od),
                                  RN_ACCESS_COLOR_WRITE, (VkClearValue){0});
    rn_image_desc dd = {.format = RN_DEPTH_FORMAT, .rel = RN_SIZE_QUARTER};
    d->depth =
        rn_graph_write_clear(g, p, rn_graph_create_image(g, "dyn refl depth", &dd),
                             RN_ACCESS_DEPTH_WRITE, (VkClearValue){.depthStencil = {0.f, 0}});
    uint32_t pm = rn_graph_add_pass(g, "dyn refl mask", record_mask, s);
    rn_graph_pass_attach(g, pm, d);
    rn_graph_read(g, pm, d->occ, RN_ACCESS_SAMPLED_VERTEX);
    d->out = rn_graph_write_clear(g, pm, mask, RN_ACCESS_COLOR_WRITE, (VkClearValue){0});
    rn_bb_set(fc, RN_BB_REFL_DYN_SHADOW, d->out);
    rn_kept_rewrite(&s->kept, &f->kf, pm);
    return RN_OK;
}

static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    dyn_state *s = state;
    dyn_frame *f = frame;
    if (!rn_kept_finish(&s->kept, &f->kf, fc->graph, &s->key, &f->key, sizeof f->key)) return RN_OK;
    f->cached = true;
    fc->out->dyn_refl_shadow_renders++;
    return RN_OK;
}

const rn_pass_desc rn_pass_dyn_refl_shadow = {
    .name = "dyn_refl_shadow",
    .effects = NC_FX_BIT(NC_FX_REFLECTION_SHADOWS),
    .writes = RN_BB_BIT(REFL_DYN_SHADOW),
    .frame_size = sizeof(dyn_frame),
    .create = create,
    .device_effects = device_effects,
    .prepare = prepare,
    .declare = declare,
    .finish = finish,
    .drop_caches = drop_caches,
    .destroy = destroy,
};
