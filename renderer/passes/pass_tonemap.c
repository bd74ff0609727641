/* pass_tonemap.c — frame step 12: exposure and the filmic curve to 8-bit sRGB (the final view,
 * and view=reflections, whose HDR holds only the reflected radiance). Other debug views replace
 * it (pass_debug_view.c). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct tonemap_state {
    rn_pipeline pipe;
} tonemap_state;

typedef struct tonemap_data {
    rn_res in, exposure, out;
} tonemap_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "tonemap",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_tonemap_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_SSBO(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 3,
        .color_formats = {RN_LDR_FORMAT},
        .color_count = 1,
    };
    return rn_pass_state_with_pipeline(r, sizeof(tonemap_state), &d, state);
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    tonemap_state *s = state;
    const tonemap_data *d = data;
    rn_renderer *r = rc->r;
    rn_res c = d->out;
    rn_write w[3] = {
        rn_write_frame(rc->fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->in), r->samp_nearest_clamp),
        rn_write_buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->exposure))};
    rn_draw_fullscreen(rc, &s->pipe, &c, 1, RN_GRAPH_NONE, w, 3, rc->fc->width, rc->fc->height);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    /* the final frame, or view=reflections: the lighting's reflected radiance alone, exposed
     * and tonemapped as the frame is */
    nc_view v = fc->params->view;
    if (!fc->last_sub_frame || (v != NC_VIEW_FINAL && v != NC_VIEW_REFLECTIONS)) return RN_OK;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "tonemap", record, state);
    tonemap_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->in = rn_bb_get(fc, RN_BB_HDR);
    d->exposure = rn_bb_get(fc, RN_BB_EXPOSURE);
    rn_graph_read(g, p, d->in, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->exposure, RN_ACCESS_STORAGE_READ_FRAGMENT);
    rn_image_desc id = {.format = RN_LDR_FORMAT, .rel = RN_SIZE_FULL};
    rn_res ldr = rn_graph_create_image(g, "ldr", &id);
    d->out = rn_graph_write(g, p, ldr, RN_ACCESS_COLOR_WRITE);
    rn_bb_set(fc, RN_BB_LDR, d->out);
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_tonemap = {
    .name = "tonemap",
    .effects = NC_FX_BIT(NC_FX_TONEMAP),
    .views = RN_VIEW_BIT(NC_VIEW_FINAL) | RN_VIEW_BIT(NC_VIEW_REFLECTIONS),
    .reads = RN_BB_BIT(HDR) | RN_BB_BIT(EXPOSURE),
    .writes = RN_BB_BIT(LDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
