/* pass_exposure.c — ev100=auto: meters the HDR frame into the exposure buffer the tonemapper
 * reads (a persistent buffer, so a fixed EV100 frame needs no pass at all). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct exposure_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in, out;
} exposure_state;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "exposure",
        .cs = RN_SPV(spv_exposure_comp),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_COMPUTE_BIT),
                     RN_B_SSBO(VK_SHADER_STAGE_COMPUTE_BIT)},
        .binding_count = 3,
    };
    return rn_pass_state_with_pipeline(r, sizeof(exposure_state), &d, state);
}

static void record(void *user, void *cmdp) {
    exposure_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->pipe.pipeline);
    rn_write w[3] = {
        rn_write_frame(fc), rn_write_sampled(1, rn_graph_vk_image(r, s->in), r->samp_linear_clamp),
        rn_write_buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->out))};
    rn_push_descriptors(cmd, &s->pipe, w, 3);
    vkCmdDispatch(cmd, 1, 1, 1);
}

static void declare(void *state, rn_frame_ctx *fc) {
    exposure_state *s = state;
    s->fc = fc;
    if (!fc->cam.ev100_auto || fc->sub_frame + 1 < fc->sub_frames) return;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "exposure", record, s);
    s->in = fc->bb.hdr;
    rn_graph_read(g, p, fc->bb.hdr, RN_ACCESS_SAMPLED_COMPUTE);
    s->out = fc->bb.exposure = rn_graph_write(g, p, fc->bb.exposure, RN_ACCESS_STORAGE_WRITE);
    /* the metered EV100 is reported with every frame (and written into EXR captures), so it is
     * an output even when no tonemapped view reads it */
    rn_graph_output(g, s->out);
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_exposure = {"exposure", create, declare, destroy};
