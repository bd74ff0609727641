/* pass_edges.c — `view=edges`: the pixels Samaritan's edge heuristic (msaa.glsl) sends to the
 * per-sample lighting pass, shown over the G-buffer (edges_view.frag). The edge list itself is
 * the lighting technique's (pass_lighting.c). Needs the 4x G-buffer, so the msaa effect. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct edges_state {
    rn_pipeline view;
} edges_state;

typedef struct edges_data {
    rn_res depth, normal, albedo, spec, ldr;
} edges_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc v = {
        .name = "edges view",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_edges_view_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 5,
        .color_formats = {RN_LDR_FORMAT},
        .color_count = 1,
    };
    return rn_pass_state_with_pipeline(r, sizeof(edges_state), &v, state);
}

static void record_view(const rn_record_ctx *rc, void *state, void *data) {
    edges_state *s = state;
    const edges_data *d = data;
    rn_renderer *r = rc->r;
    rn_res c = d->ldr;
    rn_write w[5] = {rn_write_frame(rc->fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->depth), r->samp_nearest_clamp),
                     rn_write_sampled(2, rn_graph_vk_image(r, d->normal), r->samp_nearest_clamp),
                     rn_write_sampled(3, rn_graph_vk_image(r, d->albedo), r->samp_nearest_clamp),
                     rn_write_sampled(4, rn_graph_vk_image(r, d->spec), r->samp_nearest_clamp)};
    rn_draw_fullscreen(rc, &s->view, &c, 1, RN_GRAPH_NONE, w, 5, rc->fc->width, rc->fc->height);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT || fc->params->view != NC_VIEW_EDGES ||
        !fc->last_sub_frame)
        return RN_OK;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "edges view", record_view, state);
    edges_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->depth = rn_bb_get(fc, RN_BB_DEPTH);
    d->normal = rn_bb_get(fc, RN_BB_GB_NORMAL);
    d->albedo = rn_bb_get(fc, RN_BB_GB_ALBEDO);
    d->spec = rn_bb_get(fc, RN_BB_GB_SPEC);
    rn_graph_read(g, p, d->depth, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->normal, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->albedo, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->spec, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_image_desc id = {.format = RN_LDR_FORMAT, .rel = RN_SIZE_FULL};
    rn_res ldr = rn_graph_create_image(g, "ldr", &id);
    d->ldr = rn_graph_write(g, p, ldr, RN_ACCESS_COLOR_WRITE);
    rn_bb_set(fc, RN_BB_LDR, d->ldr);
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_edges = {
    .name = "edges view",
    .views = RN_VIEW_BIT(NC_VIEW_EDGES),
    .view_fx = NC_FX_BIT(NC_FX_MSAA),
    .reads = RN_BB_BIT(DEPTH) | RN_BB_BIT(GB_NORMAL) | RN_BB_BIT(GB_ALBEDO) | RN_BB_BIT(GB_SPEC),
    .writes = RN_BB_BIT(LDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
