/* pass_light_cull.c — frame step 5a: tiled light culling (light_cull.comp) from the depth
 * buffer into a per-16x16-tile light mask the deferred lighting pass loops over. With msaa on
 * it also writes the 1x depth everything after the 4x passes reads (RN_BB_DEPTH_RESOLVED: each
 * pixel's nearest sample, R32F): its loop reads every sample anyway, and a separate full-screen
 * depth resolve cost 4.5 ms at 1280x720 where this costs 0.8. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct cull_state {
    rn_pipeline pipe[2]; /* by sample count: [0] 1x depth, [1] every sample of 4x depth */
} cull_state;

typedef struct cull_data {
    rn_res depth, out, depth_1x;
} cull_data;

static rn_status create(rn_renderer *r, void **state) {
    cull_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_pipeline_desc d = {
        .name = "light cull",
        .cs = RN_SPV(spv_light_cull_comp),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_COMPUTE_BIT),
                     RN_B_SSBO(VK_SHADER_STAGE_COMPUTE_BIT)},
        .binding_count = 3,
        .push_size = 4,
    };
    rn_status st = rn_pipeline_create(r, &d, &s->pipe[0]);
    if (st == RN_OK && (r->ctx.color_samples & VK_SAMPLE_COUNT_4_BIT)) {
        d.name = "light cull 4x";
        d.cs = RN_SPV(spv_light_cull_ms_comp);
        /* the 1x depth */
        d.bindings[3] = (rn_binding)RN_B_STORAGE_IMG(VK_SHADER_STAGE_COMPUTE_BIT);
        d.binding_count = 4;
        st = rn_pipeline_create(r, &d, &s->pipe[1]);
    }
    if (st != RN_OK) {
        rn_pass_state_by_samples_destroy(r, s);
        return st;
    }
    *state = s;
    return RN_OK;
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    cull_state *s = state;
    const cull_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    const rn_pipeline *p = rn_pipeline_for_samples(fc, s->pipe);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->pipeline);
    rn_write w[4] = {
        rn_write_frame(fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->depth), r->samp_nearest_clamp),
        rn_write_buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->out))};
    uint32_t nw = 3;
    if (fc->samples != VK_SAMPLE_COUNT_1_BIT)
        w[nw++] = rn_write_storage_image(3, rn_graph_vk_image(r, d->depth_1x));
    rn_push_descriptors(cmd, p, w, nw);
    uint32_t keep_all = r->light_cull_off;
    vkCmdPushConstants(cmd, p->layout, VK_SHADER_STAGE_ALL, 0, 4, &keep_all);
    /* one invocation per tile, NC_GPU_LIGHT_CULL_GROUP^2 tiles a group */
    const uint32_t t = NC_GPU_LIGHT_TILE, gr = NC_GPU_LIGHT_CULL_GROUP;
    vkCmdDispatch(cmd, ((fc->width + t - 1) / t + gr - 1) / gr,
                  ((fc->height + t - 1) / t + gr - 1) / gr, 1);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "light cull", record, state);
    cull_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    /* every sample's depth, so a tile's range covers both sides of its silhouettes */
    d->depth = rn_bb_get(fc, RN_BB_DEPTH);
    rn_graph_read(g, p, d->depth, RN_ACCESS_SAMPLED_COMPUTE);
    const uint32_t t = NC_GPU_LIGHT_TILE;
    uint64_t tiles = (uint64_t)((fc->width + t - 1) / t) * ((fc->height + t - 1) / t);
    rn_res buf = rn_graph_create_buffer(g, "light tiles", tiles * 4);
    d->out = rn_graph_write(g, p, buf, RN_ACCESS_STORAGE_WRITE);
    rn_bb_set(fc, RN_BB_LIGHT_TILES, d->out);
    if (fc->samples != VK_SAMPLE_COUNT_1_BIT) {
        rn_image_desc id = {.format = VK_FORMAT_R32_SFLOAT, .rel = RN_SIZE_FULL};
        rn_res z = rn_graph_create_image(g, "depth 1x", &id);
        d->depth_1x = rn_graph_write(g, p, z, RN_ACCESS_STORAGE_WRITE);
        rn_bb_set(fc, RN_BB_DEPTH_RESOLVED, d->depth_1x);
    }
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_by_samples_destroy(r, state); }

const rn_pass_desc rn_pass_light_cull = {
    .name = "light cull",
    .reads = RN_BB_BIT(DEPTH),
    .writes = RN_BB_BIT(LIGHT_TILES) | RN_BB_BIT(DEPTH_RESOLVED),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
