/* pass_accumulate.c — accumulate=N: adds each jittered sub-frame's HDR image into a persistent
 * RGBA32F accumulation image (weight 1/N, fixed order), this pass's, kept across frames of the
 * same size. Declares nothing when N = 1. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct accum_state {
    rn_pipeline pipe;
    rn_image accum; /* RGBA32F accumulation (resized on demand) */
    VkImageLayout layout;
} accum_state;

typedef struct accum_data {
    rn_res in, out;
} accum_data;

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

static void record(const rn_record_ctx *rc, void *state, void *data) {
    accum_state *s = state;
    const accum_data *d = data;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    vkCmdBindPipeline(rc->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->pipe.pipeline);
    rn_write w[3] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->in), r->samp_nearest_clamp),
                     rn_write_storage_image(2, rn_graph_vk_image(r, d->out))};
    rn_push_descriptors(rc->cmd, &s->pipe, w, 3);
    const uint32_t gr = NC_GPU_ACCUM_GROUP;
    vkCmdDispatch(rc->cmd, (fc->width + gr - 1) / gr, (fc->height + gr - 1) / gr, 1);
}

static rn_status prepare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    accum_state *s = state;
    if (fc->sub_frames <= 1) return RN_OK;
    if (s->accum.image && s->accum.desc.width == fc->width && s->accum.desc.height == fc->height)
        return RN_OK;
    rn_image_destroy(&fc->r->ctx, &s->accum);
    rn_image_desc d = {
        .format = VK_FORMAT_R32G32B32A32_SFLOAT, .width = fc->width, .height = fc->height};
    s->layout = VK_IMAGE_LAYOUT_UNDEFINED;
    return rn_image_create(&fc->r->ctx, &d,
                           VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                               VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                           "accumulation", &s->accum);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    accum_state *s = state;
    if (fc->sub_frames <= 1) return RN_OK;
    rn_graph *g = fc->graph;
    rn_res acc = rn_graph_import_image(g, "accumulation", &s->accum.desc, &s->accum, s->layout,
                                       VK_IMAGE_LAYOUT_GENERAL);
    uint32_t p = rn_graph_add_pass(g, "accumulate", record, s);
    accum_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->in = rn_bb_get(fc, RN_BB_HDR);
    rn_graph_read(g, p, d->in, RN_ACCESS_SAMPLED_COMPUTE);
    d->out =
        rn_graph_write(g, p, acc, fc->sub_frame ? RN_ACCESS_STORAGE_RW : RN_ACCESS_STORAGE_WRITE);
    if (!fc->last_sub_frame)
        rn_graph_output(g, d->out); /* intermediate sub-frame: the accumulation is the product */
    else rn_bb_set(fc, RN_BB_HDR, d->out); /* last: everything after reads the mean */
    return RN_OK;
}

static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    accum_state *s = state;
    if (fc->sub_frames > 1) s->layout = VK_IMAGE_LAYOUT_GENERAL; /* the graph's export layout */
    return RN_OK;
}

static void drop_caches(rn_renderer *r, void *state) {
    accum_state *s = state;
    rn_image_destroy(&r->ctx, &s->accum);
    s->layout = VK_IMAGE_LAYOUT_UNDEFINED;
}

static void destroy(rn_renderer *r, void *state) {
    accum_state *s = state;
    if (!s) return;
    drop_caches(r, s);
    rn_pass_state_destroy(r, state);
}

const rn_pass_desc rn_pass_accumulate = {
    .name = "accumulate",
    .reads = RN_BB_BIT(HDR),
    .writes = RN_BB_BIT(HDR),
    .create = create,
    .prepare = prepare,
    .declare = declare,
    .finish = finish,
    .drop_caches = drop_caches,
    .destroy = destroy,
};
