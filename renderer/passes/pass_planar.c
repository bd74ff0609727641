/* pass_planar.c — frame step 4b (before lighting): the planar reflection of the ground plane
 * (planar_reflections), as the Samaritan talk uses it for the wet street: the scene rendered from
 * the camera mirrored about y = 0 (the street's road, rn_scene_street.c) with a clip plane there,
 * at half the frame's width and height, lit by a simple forward model of the frame's lights plus
 * emissive surfaces (planar.vert/.frag), the sky where nothing is hit (planar_sky.frag); then a
 * blurred mip chain (planar_mips.comp: downsample + blur per level). The result is a persistent
 * image this pass owns, handed to the lighting through RN_BB_REFL_PLANAR (lighting binding 10),
 * which reads it for ground samples by their reflected ray, mip by roughness and hit distance
 * (reflections.glsl).
 *
 * It is kept across frames: it depends on the camera, the scene, the time, the frame size and
 * the effects the mirrored render reads (ibl), not on the lens (focus, f-stop, bokeh), the
 * exposure or anything after lighting (dof, tonemap), so a frame that changes only those renders
 * nothing and samples the image as it is (rn_frame.planar_renders counts the renders). With the
 * effect off, or the camera not above the plane, the slot is a 1x1 cleared image the shaders do
 * not use. */
#include <math.h>
#include <string.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

#define PLANAR_FORMAT RN_HDR_FORMAT /* RGB radiance, A the hit distance from the mirrored eye */
#define PLANAR_MAX_MIPS 7           /* 640x360 at 1280x720 down to 10x6: blur of ~64 texels */
/* The render's size against the frame: half its width and height (RN_SIZE_QUARTER, DIV 4,
 * halves the pass's cost again: 16-18 ms against 32-39 ms on puddle here, busy host) */
#define PLANAR_REL RN_SIZE_HALF
#define PLANAR_DIV 2u

/* What the image shows: a frame with the same key samples it as it is. Compared bytewise
 * (zeroed before filling: no stray padding). */
typedef struct planar_key {
    float view_proj[16]; /* the camera: position, direction, fov, aspect, near */
    float eye[3];
    uint32_t scene, width, height;
    uint32_t effects; /* those the mirrored render reads (PLANAR_KEY_FX) */
    double time_s;
} planar_key;
#define PLANAR_KEY_FX (NC_FX_BIT(NC_FX_IBL) | NC_FX_BIT(NC_FX_PLANAR_REFLECTIONS))

typedef struct planar_state {
    rn_pipeline scene_pipe; /* planar.vert/.frag: the mirrored scene (none without clip planes) */
    rn_pipeline sky_pipe;   /* planar_sky.frag: the sky where nothing was hit */
    rn_pipeline mips_pipe;  /* planar_mips.comp */
    rn_image img;           /* the reflection and its mips (PLANAR_FORMAT) */
    VkImageView level_views[PLANAR_MAX_MIPS];
    rn_kept kept; /* img across frames, for key */
    planar_key key;
} planar_state;

typedef struct planar_frame {
    bool on;          /* effect on, the camera above the plane, a device that can */
    bool cached;      /* the image already shows this frame's reflection */
    rn_kept_frame kf; /* the graph pass that finishes the image this sub-frame, if any */
    planar_key key;
} planar_frame;

typedef struct planar_data {
    rn_res color, depth, out; /* the mirrored render (half size), its depth; the result */
    rn_mat4 mirror_vp;
} planar_data;

static bool device_can(const rn_renderer *r) {
    VkPhysicalDeviceFeatures f;
    vkGetPhysicalDeviceFeatures(r->ctx.phys, &f);
    return f.shaderClipDistance == VK_TRUE;
}

static void drop_caches(rn_renderer *r, void *state) {
    planar_state *s = state;
    for (uint32_t i = 0; i < PLANAR_MAX_MIPS; i++)
        if (s->level_views[i]) vkDestroyImageView(r->ctx.device, s->level_views[i], NULL);
    memset(s->level_views, 0, sizeof s->level_views);
    rn_image_destroy(&r->ctx, &s->img);
    rn_kept_drop(&s->kept);
}

static void destroy(rn_renderer *r, void *state) {
    planar_state *s = state;
    if (!s) return;
    drop_caches(r, s);
    rn_pipeline_destroy(&r->ctx, &s->scene_pipe);
    rn_pipeline_destroy(&r->ctx, &s->sky_pipe);
    rn_pipeline_destroy(&r->ctx, &s->mips_pipe);
    free(s);
}

static rn_status create(rn_renderer *r, void **state) {
    planar_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = RN_OK;
    if (device_can(r)) {
        rn_pipeline_desc d = {
            .name = "planar",
            .vs = RN_SPV(spv_planar_vert),
            .fs = RN_SPV(spv_planar_frag),
            .bindings = {RN_B_UBO},
            .binding_count = 1,
            .use_scene_set = true,
            .push_size = 80, /* {material, mesh, pad, pad}, the mirrored view-projection */
            .vertex_input = true,
            /* the reflection reverses every triangle's winding: what faces the mirrored eye
             * winds clockwise */
            .cull = VK_CULL_MODE_FRONT_BIT,
            .depth_test = true,
            .depth_write = true,
            .depth_compare = VK_COMPARE_OP_GREATER_OR_EQUAL,
            .depth_format = RN_DEPTH_FORMAT,
            .color_formats = {PLANAR_FORMAT},
            .color_count = 1,
        };
        if ((st = rn_pipeline_create(r, &d, &s->scene_pipe)) != RN_OK) goto fail;
        /* at depth 0 (infinitely far), tested, not written: it shades only texels nothing
         * covered (a compute pass would pay the sky for every texel on lavapipe) */
        rn_pipeline_desc k = {
            .name = "planar sky",
            .vs = RN_SPV(spv_fullscreen_vert),
            .fs = RN_SPV(spv_planar_sky_frag),
            .bindings = {RN_B_UBO},
            .binding_count = 1,
            .depth_test = true,
            .depth_compare = VK_COMPARE_OP_GREATER_OR_EQUAL,
            .depth_format = RN_DEPTH_FORMAT,
            .color_formats = {PLANAR_FORMAT},
            .color_count = 1,
        };
        if ((st = rn_pipeline_create(r, &k, &s->sky_pipe)) != RN_OK) goto fail;
        const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT;
        rn_pipeline_desc m = {
            .name = "planar mips",
            .cs = RN_SPV(spv_planar_mips_comp),
            .bindings = {RN_B_UBO, RN_B_TEX(cs), RN_B_STORAGE_IMG(cs)},
            .binding_count = 3,
            .push_size = 16,
        };
        if ((st = rn_pipeline_create(r, &m, &s->mips_pipe)) != RN_OK) goto fail;
    }
    *state = s;
    return RN_OK;
fail:
    destroy(r, s);
    return st;
}

static uint32_t device_effects(const rn_renderer *r, void *state) {
    (void)state;
    return device_can(r) ? NC_FX_BIT(NC_FX_PLANAR_REFLECTIONS) : 0;
}

/* The persistent image for a w x h reflection (recreated, and invalid, when the size changes),
 * with one view per level for the mip chain's dispatches. */
static rn_status ensure_image(rn_renderer *r, planar_state *s, uint32_t w, uint32_t h) {
    if (s->img.image && s->img.desc.width == w && s->img.desc.height == h) return RN_OK;
    drop_caches(r, s);
    uint32_t mips = 1;
    while (mips < PLANAR_MAX_MIPS && (w >> mips) >= 4 && (h >> mips) >= 4) mips++;
    rn_image_desc d = {.format = PLANAR_FORMAT, .width = w, .height = h, .mips = mips};
    rn_status st =
        rn_image_create(&r->ctx, &d, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                        "planar reflection", &s->img);
    if (st != RN_OK) return st;
    for (uint32_t i = 0; i < mips; i++) {
        VkImageViewCreateInfo vci = {
            .sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO,
            .image = s->img.image,
            .viewType = VK_IMAGE_VIEW_TYPE_2D,
            .format = PLANAR_FORMAT,
            .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, i, 1, 0, 1},
        };
        RN_VK_GOTO(&r->ctx,
                   RN_FAULT_VK(vkCreateImageView(r->ctx.device, &vci, NULL, &s->level_views[i])),
                   st);
        RN_NAME(&r->ctx, VK_OBJECT_TYPE_IMAGE_VIEW, s->level_views[i], "planar reflection mip %u",
                i);
    }
    return RN_OK;
fail:
    drop_caches(r, s);
    return st;
}

static rn_status prepare(void *state, void *frame, rn_frame_ctx *fc) {
    planar_state *s = state;
    planar_frame *f = frame;
    f->kf.pass = RN_GRAPH_NONE;
    /* below (or on) the plane the mirror shows nothing of the scene above it */
    f->on = (fc->effects & NC_FX_BIT(NC_FX_PLANAR_REFLECTIONS)) && s->scene_pipe.pipeline &&
            fc->cam.pos.y > 1e-3f;
    if (!f->on) return RN_OK;
    /* PLANAR_REL's size, rounded up as the graph does */
    uint32_t w = (fc->width + PLANAR_DIV - 1) / PLANAR_DIV;
    uint32_t h = (fc->height + PLANAR_DIV - 1) / PLANAR_DIV;
    RN_TRY(ensure_image(fc->r, s, w, h));
    memset(&f->key, 0, sizeof f->key);
    memcpy(f->key.view_proj, fc->cam.view_proj.m, sizeof f->key.view_proj);
    f->key.eye[0] = fc->cam.pos.x, f->key.eye[1] = fc->cam.pos.y, f->key.eye[2] = fc->cam.pos.z;
    f->key.scene = (uint32_t)fc->params->scene;
    f->key.width = fc->width, f->key.height = fc->height;
    f->key.effects = fc->effects & PLANAR_KEY_FX;
    f->key.time_s = fc->params->time_s;
    f->cached = rn_kept_shows(&s->kept, &s->key, &f->key, sizeof f->key);
    return RN_OK;
}

/* The meshes the mirror can show, front to back from the mirrored eye, at the level of detail
 * the half-size image needs: outside the mirrored frustum, on or below the plane (the road
 * itself), and those the G-buffer leaves out (shadow-only, after-DoF flares) are not drawn. */
static uint32_t mirrored_meshes(const rn_frame_ctx *fc, const rn_gpu_scene *sc, const rn_mat4 *mvp,
                                uint32_t order[RN_MAX_DRAWS]) {
    float dist[RN_MAX_DRAWS];
    uint32_t n = 0;
    const float px_per_m_at_1m = 0.25f * fabsf(fc->cam.proj.m[5]) * (float)fc->height;
    const float eye[3] = {fc->cam.pos.x, -fc->cam.pos.y, fc->cam.pos.z};
    for (uint32_t i = 0; i < sc->cpu.mesh_count && n < RN_MAX_DRAWS; i++) {
        const rn_mesh *mesh = &sc->cpu.meshes[i];
        if (!mesh->index_count || mesh->shadow_only || mesh->lod_child) continue;
        if (sc->cpu.materials[mesh->material].flags & RN_MAT_AFTER_DOF) continue;
        if (mesh->bounds_max[1] <= 1e-3f) continue;
        if (!fc->r->mesh_cull_off &&
            rn_aabb_outside(mvp, mesh->bounds_min, mesh->bounds_max, false))
            continue;
        /* the mirrored eye against the box (unmirrored: the eye's image below the plane) */
        float d2 = 0;
        for (int k = 0; k < 3; k++) {
            float lo = mesh->bounds_min[k], hi = mesh->bounds_max[k];
            float v = eye[k] < lo ? lo - eye[k] : eye[k] > hi ? eye[k] - hi : 0.f;
            d2 += v * v;
        }
        uint32_t j = n++;
        while (j > 0 && dist[j - 1] > d2) {
            dist[j] = dist[j - 1];
            order[j] = order[j - 1];
            j--;
        }
        dist[j] = d2;
        order[j] = fc->r->lod_off ? i : rn_lod_select(&sc->cpu, i, px_per_m_at_1m, sqrtf(d2));
    }
    return n;
}

/* Whether every triangle of cluster c faces away from eye e (meshoptimizer's cone test; as the
 * G-buffer's, pass_gbuffer.c). The mirror shows the scene as the mirrored eye sees it, so that
 * is the eye: a cluster facing away from it is what the flipped culling drops anyway. */
static bool cluster_backfacing(const rn_cluster *c, const float e[3]) {
    float d[3] = {c->cone_apex[0] - e[0], c->cone_apex[1] - e[1], c->cone_apex[2] - e[2]};
    float len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0.f)) return false;
    float dot = d[0] * c->cone_axis[0] + d[1] * c->cone_axis[1] + d[2] * c->cone_axis[2];
    return dot >= c->cone_cutoff * len;
}

/* Mesh i with its clusters culled against the mirrored view (outside its frustum, below the
 * plane, facing away from the mirrored eye), the kept ones that follow each other in one draw.
 * Returns the triangles drawn. */
static uint64_t draw_mirrored(VkCommandBuffer cmd, const rn_pipeline *p, const rn_frame_ctx *fc,
                              const rn_gpu_scene *sc, const rn_mat4 *mvp, uint32_t i) {
    const rn_mesh *mesh = &sc->cpu.meshes[i];
    if (!mesh->cluster_count || fc->r->mesh_cull_off) {
        rn_draw_mesh(cmd, p, sc, i);
        return mesh->index_count / 3;
    }
    const float eye[3] = {fc->cam.pos.x, -fc->cam.pos.y, fc->cam.pos.z};
    uint32_t pc[4] = {mesh->material, i, 0, 0};
    vkCmdPushConstants(cmd, p->layout, VK_SHADER_STAGE_ALL, 0, 16, pc);
    uint64_t tris = 0;
    uint32_t first = 0, count = 0;
    for (uint32_t c = 0; c <= mesh->cluster_count; c++) {
        const rn_cluster *cl =
            c < mesh->cluster_count ? &sc->cpu.clusters[mesh->cluster_first + c] : NULL;
        bool keep = cl && cl->bounds_max[1] > 1e-3f && !cluster_backfacing(cl, eye) &&
                    !rn_aabb_outside(mvp, cl->bounds_min, cl->bounds_max, false);
        if (keep && count && first + count == cl->first_index) {
            count += cl->index_count;
            continue;
        }
        if (count) {
            vkCmdDrawIndexed(cmd, count, 1, first, mesh->vertex_offset, 0);
            tris += count / 3;
        }
        first = keep ? cl->first_index : 0;
        count = keep ? cl->index_count : 0;
    }
    return tris;
}

static void record_scene(const rn_record_ctx *rc, void *state, void *data) {
    planar_state *s = state;
    const planar_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_gpu_scene *sc = &r->scenes[fc->params->scene];
    const rn_image *img = rn_graph_vk_image(r, d->color);
    rn_begin_rendering(rc, &d->color, 1, d->depth, img->desc.width, img->desc.height);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->scene_pipe.pipeline);
    rn_write w[1] = {rn_write_frame(fc)};
    rn_push_descriptors(cmd, &s->scene_pipe, w, 1);
    rn_bind_scene(cmd, &s->scene_pipe, sc);
    vkCmdPushConstants(cmd, s->scene_pipe.layout, VK_SHADER_STAGE_ALL, 16, 64, d->mirror_vp.m);
    uint32_t order[RN_MAX_DRAWS];
    uint32_t n = mirrored_meshes(fc, sc, &d->mirror_vp, order);
    for (uint32_t k = 0; k < n; k++)
        fc->out->planar_triangles +=
            draw_mirrored(cmd, &s->scene_pipe, fc, sc, &d->mirror_vp, order[k]);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->sky_pipe.pipeline);
    rn_push_descriptors(cmd, &s->sky_pipe, w, 1);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

/* Level 0 from the render, then each level from the one above, with
 * a barrier between them (the graph sees one write of the whole image: GENERAL throughout). */
static void record_mips(const rn_record_ctx *rc, void *state, void *data) {
    planar_state *s = state;
    const planar_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    rn_renderer *r = rc->r;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->mips_pipe.pipeline);
    for (uint32_t i = 0; i < s->img.desc.mips; i++) {
        rn_write w[3] = {rn_write_frame(rc->fc)};
        if (i == 0)
            w[1] = rn_write_sampled(1, rn_graph_vk_image(r, d->color), r->samp_nearest_clamp);
        else
            w[1] = (rn_write){.binding = 1,
                              .type = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                              .view = s->level_views[i - 1],
                              .layout = VK_IMAGE_LAYOUT_GENERAL,
                              .sampler = r->samp_linear_clamp};
        w[2] = (rn_write){.binding = 2,
                          .type = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                          .view = s->level_views[i],
                          .layout = VK_IMAGE_LAYOUT_GENERAL};
        rn_push_descriptors(cmd, &s->mips_pipe, w, 3);
        uint32_t lw = s->img.desc.width >> i, lh = s->img.desc.height >> i;
        if (!lw) lw = 1;
        if (!lh) lh = 1;
        int32_t pc[4] = {(int32_t)lw, (int32_t)lh, (int32_t)i, 0};
        vkCmdPushConstants(cmd, s->mips_pipe.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, pc);
        vkCmdDispatch(cmd, (lw + 7) / 8, (lh + 7) / 8, 1);
        if (i + 1 == s->img.desc.mips) break;
        VkImageMemoryBarrier2 b = {
            .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2,
            .srcStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
            .srcAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
            .dstStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
            .dstAccessMask = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
            .oldLayout = VK_IMAGE_LAYOUT_GENERAL,
            .newLayout = VK_IMAGE_LAYOUT_GENERAL,
            .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .image = s->img.image,
            .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, i, 1, 0, 1},
        };
        VkDependencyInfo di = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                               .imageMemoryBarrierCount = 1,
                               .pImageMemoryBarriers = &b};
        vkCmdPipelineBarrier2(cmd, &di);
    }
}

/* The stand-in when there is no reflection: cleared, never read by the shaders (fx off or the
 * camera below the plane), but binding 10 needs an image. */
static void record_clear(const rn_record_ctx *rc, void *state, void *data) {
    (void)state;
    const planar_data *d = data;
    rn_begin_rendering(rc, &d->out, 1, RN_GRAPH_NONE, 1, 1);
    vkCmdEndRendering(rc->cmd);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    planar_state *s = state;
    planar_frame *f = frame;
    rn_graph *g = fc->graph;
    f->kf.pass = RN_GRAPH_NONE;
    if (!f->on) {
        rn_image_desc od = {.format = PLANAR_FORMAT, .width = 1, .height = 1};
        uint32_t p = rn_graph_add_pass(g, "planar (off)", record_clear, s);
        planar_data *d = rn_graph_pass_data(g, p, sizeof *d);
        if (!d) return RN_ERR_INTERNAL;
        d->out = rn_graph_write_clear(g, p, rn_graph_create_image(g, "planar (off)", &od),
                                      RN_ACCESS_COLOR_WRITE, (VkClearValue){0});
        rn_bb_set(fc, RN_BB_REFL_PLANAR, d->out);
        return RN_OK;
    }
    rn_res img = rn_graph_import_image(g, "planar reflection", &s->img.desc, &s->img,
                                       s->kept.layout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    if (f->cached) {
        rn_bb_set(fc, RN_BB_REFL_PLANAR, img);
        return RN_OK;
    }
    planar_data *d = rn_graph_alloc(g, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->mirror_vp = rn_mirror_view_proj(&fc->cam);
    uint32_t p = rn_graph_add_pass(g, "planar", record_scene, s);
    rn_graph_pass_attach(g, p, d);
    rn_image_desc cd = {.format = PLANAR_FORMAT, .rel = PLANAR_REL};
    d->color = rn_graph_write_clear(g, p, rn_graph_create_image(g, "planar render", &cd),
                                    RN_ACCESS_COLOR_WRITE, (VkClearValue){0});
    rn_image_desc dd = {.format = RN_DEPTH_FORMAT, .rel = PLANAR_REL};
    d->depth =
        rn_graph_write_clear(g, p, rn_graph_create_image(g, "planar depth", &dd),
                             RN_ACCESS_DEPTH_WRITE, (VkClearValue){.depthStencil = {0.f, 0}});
    uint32_t pm = rn_graph_add_pass(g, "planar mips", record_mips, s);
    rn_graph_pass_attach(g, pm, d);
    rn_graph_read(g, pm, d->color, RN_ACCESS_SAMPLED_COMPUTE);
    d->out = rn_graph_write(g, pm, img, RN_ACCESS_STORAGE_WRITE);
    rn_bb_set(fc, RN_BB_REFL_PLANAR, d->out);
    rn_kept_rewrite(&s->kept, &f->kf, pm);
    return RN_OK;
}

static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    planar_state *s = state;
    planar_frame *f = frame;
    /* rendered: the next sub-frames and frames with this key reuse it */
    if (!rn_kept_finish(&s->kept, &f->kf, fc->graph, &s->key, &f->key, sizeof f->key)) return RN_OK;
    f->cached = true;
    fc->out->planar_renders++;
    return RN_OK;
}

const rn_pass_desc rn_pass_planar = {
    .name = "planar",
    .effects = NC_FX_BIT(NC_FX_PLANAR_REFLECTIONS),
    .writes = RN_BB_BIT(REFL_PLANAR),
    .frame_size = sizeof(planar_frame),
    .create = create,
    .device_effects = device_effects,
    .prepare = prepare,
    .declare = declare,
    .finish = finish,
    .drop_caches = drop_caches,
    .destroy = destroy,
};
