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
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct emissive_state {
    rn_pipeline pipe[2]; /* by sample count: [0] = 1x, [1] = 4x */
    rn_frame_ctx *fc;
    rn_res depth, out;
    uint32_t order[RN_MAX_DRAWS];
    uint32_t count;
} emissive_state;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = rn_mesh_pipeline_desc("emissive", RN_SPV(spv_emissive_frag));
    d.depth_bias = true;
    d.blend = RN_BLEND_ADD;
    d.color_formats[0] = RN_HDR_FORMAT;
    d.color_count = 1;
    return rn_pass_state_by_samples(r, sizeof(emissive_state), d, "emissive 4x", state);
}

static void record(void *user, void *cmdp) {
    emissive_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_gpu_scene *sc = &r->scenes[fc->params->scene];
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_LOAD};
    rn_attach depth = {.res = s->depth, .load = VK_ATTACHMENT_LOAD_OP_LOAD};
    rn_begin_rendering(r, cmd, &c, 1, &depth, true, fc->width, fc->height);
    const rn_pipeline *p = rn_pipeline_for_samples(fc, s->pipe);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->pipeline);
    vkCmdSetDepthBias(cmd, 4.f, 0.f, 0.f); /* 4 units of the triangle's depth precision, nearer */
    rn_write w[1] = {rn_write_frame(fc)};
    rn_push_descriptors(cmd, p, w, 1);
    rn_bind_scene(cmd, p, sc);
    for (uint32_t k = 0; k < s->count; k++) rn_draw_mesh(cmd, p, sc, s->order[k]);
    vkCmdEndRendering(cmd);
}

static void declare(void *state, rn_frame_ctx *fc) {
    emissive_state *s = state;
    s->fc = fc;
    rn_gpu_scene *sc = &fc->r->scenes[fc->params->scene];
    s->count = rn_visible_meshes(fc, sc, true, s->order);
    if (!s->count) return; /* nothing glows in view */
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "emissive", record, s);
    s->depth = fc->bb.depth;
    rn_graph_read(g, p, fc->bb.depth, RN_ACCESS_DEPTH_READ);
    s->out = fc->bb.hdr = rn_graph_write(g, p, fc->bb.hdr, RN_ACCESS_COLOR_RW);
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_by_samples_destroy(r, state); }

const rn_pass_desc rn_pass_emissive = {"emissive", create, declare, destroy};
