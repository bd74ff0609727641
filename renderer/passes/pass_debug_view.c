/* pass_debug_view.c — `view=albedo|normal|depth|shadow`: visualises a G-buffer stage buffer as
 * the 8-bit output instead of the tonemapped frame (lighting and tonemap are then culled). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct debug_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in[4], out;
} debug_state;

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

static void record(void *user, void *cmdp) {
    debug_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_write w[5] = {rn_write_frame(fc)};
    for (int i = 0; i < 3; i++)
        w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, s->in[i]), r->samp_nearest_clamp);
    w[4] = rn_write_sampled_array(4, rn_graph_vk_image(r, s->in[3]), r->samp_shadow);
    rn_draw_fullscreen(r, cmd, &s->pipe, &c, 1, NULL, w, 5, fc->width, fc->height);
}

static bool handles(nc_view v) {
    return v == NC_VIEW_ALBEDO || v == NC_VIEW_NORMAL || v == NC_VIEW_DEPTH || v == NC_VIEW_SHADOW;
}

static void declare(void *state, rn_frame_ctx *fc) {
    debug_state *s = state;
    s->fc = fc;
    if (fc->sub_frame + 1 < fc->sub_frames || !handles(fc->params->view)) return;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "debug view", record, s);
    rn_res ins[4] = {fc->bb.albedo_resolved, fc->bb.normal_resolved, fc->bb.depth_resolved,
                     fc->bb.shadow};
    for (int i = 0; i < 4; i++) {
        s->in[i] = ins[i];
        rn_graph_read(g, p, ins[i], RN_ACCESS_SAMPLED_FRAGMENT);
    }
    rn_image_desc d = {.format = RN_LDR_FORMAT, .width = fc->width, .height = fc->height};
    rn_res ldr = rn_graph_create_image(g, "ldr", &d);
    s->out = fc->bb.ldr = rn_graph_write(g, p, ldr, RN_ACCESS_COLOR_WRITE);
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_debug_view = {"debug view", create, declare, destroy};
