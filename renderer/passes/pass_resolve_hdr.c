/* pass_resolve_hdr.c — frame step 8 (msaa on): box resolve of the 4x HDR scene colour to 1x
 * for everything after it (translucency, depth of field, tonemap, EXR). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct rh_state {
    rn_pipeline pipe;
} rh_state;

typedef struct rh_data {
    rn_res in, out;
} rh_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "hdr resolve",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_resolve_hdr_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 2,
        .color_formats = {RN_HDR_FORMAT},
        .color_count = 1,
    };
    return rn_pass_state_with_pipeline(r, sizeof(rh_state), &d, state);
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    rh_state *s = state;
    const rh_data *d = data;
    rn_renderer *r = rc->r;
    rn_res c = d->out;
    rn_write w[2] = {rn_write_frame(rc->fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->in), r->samp_nearest_clamp)};
    rn_draw_fullscreen(rc, &s->pipe, &c, 1, RN_GRAPH_NONE, w, 2, rc->fc->width, rc->fc->height);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return RN_OK;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "hdr resolve", record, state);
    rh_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->in = rn_bb_get(fc, RN_BB_HDR);
    rn_graph_read(g, p, d->in, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_image_desc id = {.format = RN_HDR_FORMAT, .rel = RN_SIZE_FULL};
    rn_res res = rn_graph_create_image(g, "hdr 1x", &id);
    d->out = rn_graph_write(g, p, res, RN_ACCESS_COLOR_WRITE);
    rn_bb_set(fc, RN_BB_HDR, d->out);
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_resolve_hdr = {
    .name = "hdr resolve",
    .reads = RN_BB_BIT(HDR),
    .writes = RN_BB_BIT(HDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
