/* pass_accumulate.c — accumulate=N: adds each jittered sub-frame's HDR image into a persistent
 * RGBA32F accumulation image (weight 1/N, fixed order), this pass's, kept across frames of the
 * same size. Declares nothing when N = 1. A progressive step (rn_render_progressive) that stops
 * after k < N sub-frames keeps the accumulation as it is and hands the passes after it the mean
 * so far, accumulation x N / k, in a transient image; the step that reaches N reads the
 * accumulation itself, as accumulate=N does. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct accum_state {
    rn_pipeline pipe;
    rn_image accum; /* RGBA32F accumulation (resized on demand) */
    VkImageLayout layout;
} accum_state;

typedef struct accum_data {
    rn_res in, out;
    rn_res mean;      /* progressive step: the mean so far; RN_GRAPH_NONE otherwise */
    float mean_scale; /* N / k for the mean image */
} accum_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "accumulate",
        .cs = RN_SPV(spv_accumulate_comp),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_COMPUTE_BIT),
                     RN_B_STORAGE_IMG(VK_SHADER_STAGE_COMPUTE_BIT),
                     RN_B_STORAGE_IMG(VK_SHADER_STAGE_COMPUTE_BIT)},
        .binding_count = 4,
        .push_size = 16,
    };
    return rn_pass_state_with_pipeline(r, sizeof(accum_state), &d, state);
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    accum_state *s = state;
    const accum_data *d = data;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    vkCmdBindPipeline(rc->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->pipe.pipeline);
    /* without a mean image binding 3 is the accumulation again, never written (scale 0) */
    rn_res mean = d->mean != RN_GRAPH_NONE ? d->mean : d->out;
    rn_write w[4] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->in), r->samp_nearest_clamp),
                     rn_write_storage_image(2, rn_graph_vk_image(r, d->out)),
                     rn_write_storage_image(3, rn_graph_vk_image(r, mean))};
    rn_push_descriptors(rc->cmd, &s->pipe, w, 4);
    float pc[4] = {d->mean != RN_GRAPH_NONE ? d->mean_scale : 0.f, 0, 0, 0};
    vkCmdPushConstants(rc->cmd, s->pipe.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, pc);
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
    fc->r->accum_done = 0;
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
    d->mean = RN_GRAPH_NONE;
    if (fc->last_sub_frame && fc->sub_end < fc->sub_frames) { /* a progressive step's last */
        rn_graph_output(g, d->out); /* the accumulation goes on in the next step */
        rn_image_desc md = {.format = VK_FORMAT_R32G32B32A32_SFLOAT, .rel = RN_SIZE_FULL};
        d->mean = rn_graph_write(g, p, rn_graph_create_image(g, "accumulated mean", &md),
                                 RN_ACCESS_STORAGE_WRITE);
        d->mean_scale = (float)fc->sub_frames / (float)fc->sub_end;
        rn_bb_set(fc, RN_BB_HDR, d->mean);
    } else if (!fc->last_sub_frame)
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
    r->accum_done = 0; /* nothing left for a progressive step to continue */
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
