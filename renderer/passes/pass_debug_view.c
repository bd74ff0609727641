/* pass_debug_view.c — `view=albedo|normal|depth|shadow`: visualises a G-buffer stage buffer as
 * the 8-bit output instead of the tonemapped frame (lighting and tonemap are then culled). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct debug_state {
    rn_pipeline pipe;
} debug_state;

typedef struct debug_data {
    rn_res in[4], out;
} debug_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "debug view",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_debug_view_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 5,
        .color_formats = {RN_LDR_FORMAT},
        .color_count = 1,
    };
    return rn_pass_state_with_pipeline(r, sizeof(debug_state), &d, state);
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    debug_state *s = state;
    const debug_data *d = data;
    rn_renderer *r = rc->r;
    rn_res c = d->out;
    rn_write w[5] = {rn_write_frame(rc->fc)};
    for (int i = 0; i < 3; i++)
        w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, d->in[i]), r->samp_nearest_clamp);
    w[4] = rn_write_sampled_array(4, rn_graph_vk_image(r, d->in[3]), r->samp_shadow);
    rn_draw_fullscreen(rc, &s->pipe, &c, 1, RN_GRAPH_NONE, w, 5, rc->fc->width, rc->fc->height);
}

#define VIEWS                                                                                      \
    (RN_VIEW_BIT(NC_VIEW_ALBEDO) | RN_VIEW_BIT(NC_VIEW_NORMAL) | RN_VIEW_BIT(NC_VIEW_DEPTH) |      \
     RN_VIEW_BIT(NC_VIEW_SHADOW))

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    if (!fc->last_sub_frame || !(VIEWS & RN_VIEW_BIT(fc->params->view))) return RN_OK;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "debug view", record, state);
    debug_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    const rn_bb_slot ins[4] = {RN_BB_ALBEDO_RESOLVED, RN_BB_NORMAL_RESOLVED, RN_BB_DEPTH_RESOLVED,
                               RN_BB_SHADOW};
    for (int i = 0; i < 4; i++) {
        d->in[i] = rn_bb_get(fc, ins[i]);
        rn_graph_read(g, p, d->in[i], RN_ACCESS_SAMPLED_FRAGMENT);
    }
    rn_image_desc id = {.format = RN_LDR_FORMAT, .rel = RN_SIZE_FULL};
    rn_res ldr = rn_graph_create_image(g, "ldr", &id);
    d->out = rn_graph_write(g, p, ldr, RN_ACCESS_COLOR_WRITE);
    rn_bb_set(fc, RN_BB_LDR, d->out);
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_debug_view = {
    .name = "debug view",
    .views = VIEWS,
    .reads = RN_BB_BIT(ALBEDO_RESOLVED) | RN_BB_BIT(NORMAL_RESOLVED) | RN_BB_BIT(DEPTH_RESOLVED) |
             RN_BB_BIT(SHADOW),
    .writes = RN_BB_BIT(LDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
