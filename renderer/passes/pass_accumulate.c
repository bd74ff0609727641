/* pass_accumulate.c — accumulate=N: adds each jittered sub-frame's HDR image into a persistent
 * RGBA32F accumulation image (weight 1/N, fixed order). Declares nothing when N = 1. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct accum_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in, out;
} accum_state;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "accumulate",
        .cs = RN_SPV(spv_accumulate_comp),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_COMPUTE_BIT),
                     RN_B_STORAGE_IMG(VK_SHADER_STAGE_COMPUTE_BIT)},
        .binding_count = 3,
    };
    return rn_pass_state_with_pipeline(r, sizeof(accum_state), &d, state);
}

static void record(void *user, void *cmdp) {
    accum_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->pipe.pipeline);
    rn_write w[3] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, s->in), r->samp_nearest_clamp),
                     rn_write_storage_image(2, rn_graph_vk_image(r, s->out))};
    rn_push_descriptors(cmd, &s->pipe, w, 3);
    vkCmdDispatch(cmd, (fc->width + 7) / 8, (fc->height + 7) / 8, 1);
}

static void declare(void *state, rn_frame_ctx *fc) {
    accum_state *s = state;
    s->fc = fc;
    if (fc->sub_frames <= 1) return;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "accumulate", record, s);
    s->in = fc->bb.hdr;
    rn_graph_read(g, p, fc->bb.hdr, RN_ACCESS_SAMPLED_COMPUTE);
    s->out = rn_graph_write(g, p, fc->bb.accum,
                            fc->sub_frame ? RN_ACCESS_STORAGE_RW : RN_ACCESS_STORAGE_WRITE);
    fc->bb.accum = s->out;
    if (fc->sub_frame + 1 < fc->sub_frames)
        rn_graph_output(g, s->out); /* intermediate sub-frame: the accumulation is the product */
    else fc->bb.hdr = s->out;       /* last: everything after reads the mean */
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_accumulate = {"accumulate", create, declare, destroy};
