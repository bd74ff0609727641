/* pass_after_dof.c — frame step 11: translucency composed after depth of field. Meshes whose
 * material has RN_MAT_AFTER_DOF (the street lamps' lens glows and streaks) are skipped by the
 * G-buffer and shadow passes and drawn here instead, as camera-facing sprites added onto the HDR
 * colour after DoF (and accumulation) and before exposure and tonemap, so they stay sharp at any
 * focus: the talk's shader-graph node that keeps lens flares and chosen particles out of the
 * blur. Depth-tested, read-only, against the 1x scene depth so that whatever stands in front of
 * a flare (the bust) hides it. Last sub-frame only, like DoF: the sprites are not jittered and
 * add once onto the accumulated mean.
 *
 * NOCTURNE_AFTER_DOF=0 (read once at create) leaves the after-DoF materials out altogether: the
 * reference the render tests subtract to measure exactly what they add. */
#include <stdio.h>
#include <string.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct after_dof_state {
    rn_pipeline pipe;
    bool disabled; /* NOCTURNE_AFTER_DOF=0 */
} after_dof_state;

typedef struct after_dof_data {
    rn_res copy_src, copy_dst; /* the blit that makes a colour-attachable copy of the HDR slot */
    rn_res hdr, depth;
} after_dof_data;

static rn_status create(rn_renderer *r, void **state) {
    after_dof_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    const char *e = getenv("NOCTURNE_AFTER_DOF");
    s->disabled = e && strcmp(e, "0") == 0;
    rn_pipeline_desc d = {
        .name = "after dof",
        .vs = RN_SPV(spv_after_dof_vert),
        .fs = RN_SPV(spv_after_dof_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_VERTEX_BIT)},
        .binding_count = 2,
        .use_scene_set = true,
        .push_size = 16,
        .vertex_input = true,
        .cull = VK_CULL_MODE_NONE,
        /* no depth test: a flare shows over everything, faded by its source's visibility */
        .color_formats = {RN_HDR_FORMAT},
        .color_count = 1,
        .blend = RN_BLEND_ADD,
    };
    rn_status st = rn_pipeline_create(r, &d, &s->pipe);
    if (st != RN_OK) {
        free(s);
        return st;
    }
    *state = s;
    return RN_OK;
}

static bool after_dof_mesh(const rn_scene *sc, const rn_mesh *m) {
    return m->index_count && m->material < sc->material_count &&
           (sc->materials[m->material].flags & RN_MAT_AFTER_DOF);
}

/* The HDR slot is the imported RGBA32F accumulation when DoF is off and accumulate > 1: a storage
 * image that cannot be a colour attachment, so it is first blitted (exact, nearest) into an
 * RGBA16F image the sprites can blend onto. */
static void record_copy(const rn_record_ctx *rc, void *state, void *data) {
    (void)state;
    const after_dof_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_image *src = rn_graph_vk_image(r, d->copy_src), *dst = rn_graph_vk_image(r, d->copy_dst);
    VkImageBlit2 region = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_BLIT_2,
        .srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
        .srcOffsets = {{0, 0, 0}, {(int32_t)fc->width, (int32_t)fc->height, 1}},
        .dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
        .dstOffsets = {{0, 0, 0}, {(int32_t)fc->width, (int32_t)fc->height, 1}},
    };
    VkBlitImageInfo2 bi = {
        .sType = VK_STRUCTURE_TYPE_BLIT_IMAGE_INFO_2,
        .srcImage = src->image,
        .srcImageLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
        .dstImage = dst->image,
        .dstImageLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
        .regionCount = 1,
        .pRegions = &region,
        .filter = VK_FILTER_NEAREST,
    };
    vkCmdBlitImage2(cmd, &bi);
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    after_dof_state *s = state;
    const after_dof_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_gpu_scene *sc = &r->scenes[fc->params->scene];
    rn_res c = d->hdr;
    rn_begin_rendering(rc, &c, 1, RN_GRAPH_NONE, fc->width, fc->height);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->pipe.pipeline);
    rn_write w[2] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->depth), r->samp_nearest_clamp)};
    rn_push_descriptors(cmd, &s->pipe, w, 2);
    rn_bind_scene(cmd, &s->pipe, sc);
    /* a handful of sprites: no culling (their bounds are their centres; the quads are not) and no
     * sorting (additive blending commutes) */
    for (uint32_t i = 0; i < sc->cpu.mesh_count; i++) {
        const rn_mesh *mesh = &sc->cpu.meshes[i];
        if (after_dof_mesh(&sc->cpu, mesh)) rn_draw_mesh(cmd, &s->pipe, sc, i);
    }
    vkCmdEndRendering(cmd);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    after_dof_state *s = state;
    if (s->disabled || !fc->last_sub_frame || fc->params->view == NC_VIEW_REFLECTIONS) return RN_OK;
    const rn_scene *sc = &fc->r->scenes[fc->params->scene].cpu;
    bool any = false;
    for (uint32_t i = 0; i < sc->mesh_count && !any; i++) any = after_dof_mesh(sc, &sc->meshes[i]);
    if (!any) return RN_OK; /* scenes without such materials keep their frames bit for bit */
    rn_graph *g = fc->graph;
    after_dof_data *d = rn_graph_alloc(g, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    rn_res hdr = rn_bb_get(fc, RN_BB_HDR);
    const rn_graph_resource *hr = &g->resources[rn_graph_resource_of(g, hdr)];
    if (hr->imported || hr->image.format != RN_HDR_FORMAT) {
        uint32_t cp = rn_graph_add_pass(g, "after dof copy", record_copy, s);
        rn_graph_pass_attach(g, cp, d);
        d->copy_src = hdr;
        rn_graph_read(g, cp, hdr, RN_ACCESS_TRANSFER_SRC);
        rn_image_desc id = {.format = RN_HDR_FORMAT, .rel = RN_SIZE_FULL};
        d->copy_dst = hdr = rn_graph_write(g, cp, rn_graph_create_image(g, "hdr after dof", &id),
                                           RN_ACCESS_TRANSFER_DST);
    }
    uint32_t p = rn_graph_add_pass(g, "after dof", record, s);
    rn_graph_pass_attach(g, p, d);
    d->depth = rn_bb_get(fc, RN_BB_DEPTH_RESOLVED);
    rn_graph_read(g, p, d->depth, RN_ACCESS_SAMPLED_VERTEX);
    d->hdr = rn_graph_write(g, p, hdr, RN_ACCESS_COLOR_RW);
    rn_bb_set(fc, RN_BB_HDR, d->hdr);
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) {
    after_dof_state *s = state;
    if (!s) return;
    rn_pipeline_destroy(&r->ctx, &s->pipe);
    free(s);
}

const rn_pass_desc rn_pass_after_dof = {
    .name = "after_dof",
    .reads = RN_BB_BIT(HDR) | RN_BB_BIT(DEPTH_RESOLVED),
    .writes = RN_BB_BIT(HDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
