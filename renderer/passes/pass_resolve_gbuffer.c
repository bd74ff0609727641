/* pass_resolve_gbuffer.c — frame step 3b (msaa on): single-sampled copies of the 4x G-buffer's
 * albedo and normals for the 1x consumers (debug views, EXR layers): "gbuffer resolve", culled
 * unless read, takes the nearest sample's (resolve_gbuffer.frag). The 1x depth comes from the
 * 4x light cull, whose loop reads every sample anyway (pass_light_cull.c). With msaa off the
 * G-buffer itself is 1x and this declares nothing. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct rg_state {
    rn_pipeline pipe;
} rg_state;

typedef struct rg_data {
    rn_res in[3], out[2];
} rg_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc c = {
        .name = "gbuffer resolve",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_resolve_gbuffer_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 4,
        .color_formats = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_NORMAL_FORMAT(r)},
        .color_count = 2,
    };
    return rn_pass_state_with_pipeline(r, sizeof(rg_state), &c, state);
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    rg_state *s = state;
    const rg_data *d = data;
    rn_renderer *r = rc->r;
    rn_res c[2] = {d->out[0], d->out[1]};
    rn_write w[4] = {rn_write_frame(rc->fc)};
    for (int i = 0; i < 3; i++)
        w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, d->in[i]), r->samp_nearest_clamp);
    rn_draw_fullscreen(rc, &s->pipe, c, 2, RN_GRAPH_NONE, w, 4, rc->fc->width, rc->fc->height);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return RN_OK;
    rn_graph *g = fc->graph;
    const rn_bb_slot ins[3] = {RN_BB_GB_ALBEDO, RN_BB_GB_NORMAL, RN_BB_DEPTH};
    const rn_bb_slot outs[2] = {RN_BB_ALBEDO_RESOLVED, RN_BB_NORMAL_RESOLVED};
    const VkFormat fmts[2] = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_NORMAL_FORMAT(fc->r)};
    static const char *const names[2] = {"albedo 1x", "normals 1x"};
    uint32_t p = rn_graph_add_pass(g, "gbuffer resolve", record, state);
    rg_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    for (int i = 0; i < 3; i++) {
        d->in[i] = rn_bb_get(fc, ins[i]);
        rn_graph_read(g, p, d->in[i], RN_ACCESS_SAMPLED_FRAGMENT);
    }
    for (int i = 0; i < 2; i++) {
        rn_image_desc id = {.format = fmts[i], .rel = RN_SIZE_FULL};
        rn_res res = rn_graph_create_image(g, names[i], &id);
        d->out[i] = rn_graph_write(g, p, res, RN_ACCESS_COLOR_WRITE);
        rn_bb_set(fc, outs[i], d->out[i]);
    }
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_resolve_gbuffer = {
    .name = "gbuffer resolve",
    .reads = RN_BB_BIT(GB_ALBEDO) | RN_BB_BIT(GB_NORMAL) | RN_BB_BIT(DEPTH),
    .writes = RN_BB_BIT(ALBEDO_RESOLVED) | RN_BB_BIT(NORMAL_RESOLVED),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
