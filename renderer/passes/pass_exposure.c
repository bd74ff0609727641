/* pass_exposure.c — the exposure buffer the tonemapper reads (this pass's, persistent and
 * host-visible) and, for ev100=auto, the metering of the HDR frame into it; its finish reports
 * the metered EV100 with the frame. A fixed-EV100 frame runs no pass at all. */
#include <string.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct exposure_state {
    rn_pipeline pipe;
    rn_buffer buf; /* auto-exposure result: [0] scale, [1] EV100 (exposure.comp) */
} exposure_state;

typedef struct exposure_data {
    rn_res in, out;
} exposure_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "exposure",
        .cs = RN_SPV(spv_exposure_comp),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_COMPUTE_BIT),
                     RN_B_SSBO(VK_SHADER_STAGE_COMPUTE_BIT)},
        .binding_count = 3,
    };
    RN_TRY(rn_pass_state_with_pipeline(r, sizeof(exposure_state), &d, state));
    exposure_state *s = *state;
    rn_status st = rn_buffer_create(
        &r->ctx, 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, "exposure",
        &s->buf);
    if (st != RN_OK) {
        rn_pass_state_destroy(r, s);
        *state = NULL;
        return st;
    }
    memset(s->buf.mem.mapped, 0, 256);
    return RN_OK;
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    exposure_state *s = state;
    const exposure_data *d = data;
    rn_renderer *r = rc->r;
    vkCmdBindPipeline(rc->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->pipe.pipeline);
    rn_write w[3] = {
        rn_write_frame(rc->fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->in), r->samp_linear_clamp),
        rn_write_buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->out))};
    rn_push_descriptors(rc->cmd, &s->pipe, w, 3);
    vkCmdDispatch(rc->cmd, 1, 1, 1);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    exposure_state *s = state;
    rn_graph *g = fc->graph;
    rn_res buf = rn_graph_import_buffer(g, "exposure", s->buf.size, &s->buf);
    if (!fc->cam.ev100_auto || !fc->last_sub_frame) {
        rn_bb_set(fc, RN_BB_EXPOSURE, buf);
        return RN_OK;
    }
    uint32_t p = rn_graph_add_pass(g, "exposure", record, s);
    exposure_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->in = rn_bb_get(fc, RN_BB_HDR);
    rn_graph_read(g, p, d->in, RN_ACCESS_SAMPLED_COMPUTE);
    d->out = rn_graph_write(g, p, buf, RN_ACCESS_STORAGE_WRITE);
    rn_bb_set(fc, RN_BB_EXPOSURE, d->out);
    /* the metered EV100 is reported with every frame (and written into EXR captures), so it is
     * an output even when no tonemapped view reads it */
    rn_graph_output(g, d->out);
    return RN_OK;
}

static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    exposure_state *s = state;
    if (fc->cam.ev100_auto && fc->last_sub_frame)
        fc->out->ev100 = ((const rn_gpu_exposure *)s->buf.mem.mapped)->ev100_auto;
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) {
    exposure_state *s = state;
    if (!s) return;
    rn_buffer_destroy(&r->ctx, &s->buf);
    rn_pass_state_destroy(r, state);
}

const rn_pass_desc rn_pass_exposure = {
    .name = "exposure",
    .reads = RN_BB_BIT(HDR),
    .writes = RN_BB_BIT(EXPOSURE),
    .create = create,
    .declare = declare,
    .finish = finish,
    .destroy = destroy,
};
