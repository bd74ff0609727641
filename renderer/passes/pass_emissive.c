/* pass_emissive.c — frame step 6, the first of the forward passes that render into the same
 * (4x) HDR target after deferred lighting: emissive surfaces (lit windows, the neon sign, lamp
 * glass, the calibration spheres) add their radiance. They are drawn again with the G-buffer's
 * vertex shader (precise position) against its depth, so each sample gets the emission of the
 * surface the G-buffer holds there, and the G-buffer itself needs no emissive target: on
 * lavapipe every 4x target costs every sample of every surface (this one cost the 4x G-buffer
 * ~15 ms at 1280x720 for the few percent of pixels that glow). The test is GREATER_OR_EQUAL
 * (reverse Z) with a bias of a few units of depth precision toward the camera, not EQUAL: two
 * pipelines need not rasterise bit-identical depths, and no surface lies that close in front
 * of a glowing one. */
#include <string.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct emissive_state {
    rn_pipeline pipe[2]; /* by sample count: [0] = 1x, [1] = 4x */
} emissive_state;

typedef struct emissive_data {
    rn_res depth, out;
    uint32_t count;
    uint32_t order[RN_MAX_DRAWS];
} emissive_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = rn_mesh_pipeline_desc("emissive", RN_SPV(spv_emissive_frag));
    d.depth_bias = true;
    d.blend = RN_BLEND_ADD;
    d.color_formats[0] = RN_HDR_FORMAT;
    d.color_count = 1;
    return rn_pass_state_by_samples(r, sizeof(emissive_state), d, "emissive 4x", state);
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    emissive_state *s = state;
    const emissive_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_gpu_scene *sc = &r->scenes[fc->params->scene];
    rn_begin_rendering(rc, &d->out, 1, d->depth, fc->width, fc->height);
    const rn_pipeline *p = rn_pipeline_for_samples(fc, s->pipe);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->pipeline);
    vkCmdSetDepthBias(cmd, 4.f, 0.f, 0.f); /* 4 units of the triangle's depth precision, nearer */
    rn_write w[1] = {rn_write_frame(fc)};
    rn_push_descriptors(cmd, p, w, 1);
    rn_bind_scene(cmd, p, sc);
    for (uint32_t k = 0; k < d->count; k++) rn_draw_mesh(cmd, p, sc, d->order[k]);
    vkCmdEndRendering(cmd);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    rn_gpu_scene *sc = &fc->r->scenes[fc->params->scene];
    uint32_t order[RN_MAX_DRAWS];
    /* view=reflections shows the reflected radiance alone */
    if (fc->params->view == NC_VIEW_REFLECTIONS) return RN_OK;
    uint32_t count = rn_visible_meshes(fc, sc, true, order);
    if (!count) return RN_OK; /* nothing glows in view */
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "emissive", record, state);
    emissive_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->count = count;
    memcpy(d->order, order, count * sizeof order[0]);
    d->depth = rn_bb_get(fc, RN_BB_DEPTH);
    rn_graph_read(g, p, d->depth, RN_ACCESS_DEPTH_READ);
    d->out = rn_graph_write(g, p, rn_bb_get(fc, RN_BB_HDR), RN_ACCESS_COLOR_RW);
    rn_bb_set(fc, RN_BB_HDR, d->out);
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_by_samples_destroy(r, state); }

const rn_pass_desc rn_pass_emissive = {
    .name = "emissive",
    .reads = RN_BB_BIT(DEPTH) | RN_BB_BIT(HDR),
    .writes = RN_BB_BIT(HDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
