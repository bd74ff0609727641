/* pass_resolve_hdr.c — frame step 8 (msaa on): box resolve of the 4x HDR scene colour to 1x
 * for everything after it (translucency, depth of field, tonemap, EXR). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct rh_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in, out;
} rh_state;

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

static void record(void *user, void *cmdp) {
    rh_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_write w[2] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, s->in), r->samp_nearest_clamp)};
    rn_draw_fullscreen(r, cmd, &s->pipe, &c, 1, NULL, w, 2, fc->width, fc->height);
}

static void declare(void *state, rn_frame_ctx *fc) {
    rh_state *s = state;
    s->fc = fc;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "hdr resolve", record, s);
    s->in = fc->bb.hdr;
    rn_graph_read(g, p, fc->bb.hdr, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_image_desc d = {.format = RN_HDR_FORMAT, .width = fc->width, .height = fc->height};
    rn_res res = rn_graph_create_image(g, "hdr 1x", &d);
    s->out = fc->bb.hdr = rn_graph_write(g, p, res, RN_ACCESS_COLOR_WRITE);
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_resolve_hdr = {"hdr resolve", create, declare, destroy};
