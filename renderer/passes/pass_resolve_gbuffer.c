/* pass_resolve_gbuffer.c — frame step 3b (msaa on): 1x albedo, normals and depth from the 4x
 * G-buffer (resolve_gbuffer.frag) for the single-sampled consumers: debug views, depth of field,
 * readback. With msaa off the G-buffer itself is 1x and this declares nothing. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct rg_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in[3], out[3];
} rg_state;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "gbuffer resolve",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_resolve_gbuffer_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 4,
        .color_formats = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_NORMAL_FORMAT},
        .color_count = 2,
        .depth_format = RN_DEPTH_FORMAT,
        .depth_test = true,
        .depth_write = true,
        .depth_compare = VK_COMPARE_OP_ALWAYS,
    };
    return rn_pass_state_with_pipeline(r, sizeof(rg_state), &d, state);
}

static void record(void *user, void *cmdp) {
    rg_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_attach c[2] = {{.res = s->out[0], .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE},
                      {.res = s->out[1], .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE}};
    rn_attach d = {.res = s->out[2], .load = VK_ATTACHMENT_LOAD_OP_CLEAR, .clear = {.depthStencil = {0.f, 0}}};
    rn_write w[4] = {rn_write_frame(fc)};
    for (int i = 0; i < 3; i++) w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, s->in[i]), r->samp_nearest_clamp);
    rn_draw_fullscreen(r, cmd, &s->pipe, c, 2, &d, w, 4, fc->width, fc->height);
}

static void declare(void *state, rn_frame_ctx *fc) {
    rg_state *s = state;
    s->fc = fc;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "gbuffer resolve", record, s);
    rn_res ins[3] = {fc->bb.gb_albedo, fc->bb.gb_normal, fc->bb.depth};
    static const VkFormat fmts[3] = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_NORMAL_FORMAT, RN_DEPTH_FORMAT};
    static const char *const names[3] = {"albedo 1x", "normals 1x", "depth 1x"};
    for (int i = 0; i < 3; i++) {
        s->in[i] = ins[i];
        rn_graph_read(g, p, ins[i], RN_ACCESS_SAMPLED_FRAGMENT);
        rn_image_desc d = {.format = fmts[i], .width = fc->width, .height = fc->height};
        rn_res res = rn_graph_create_image(g, names[i], &d);
        s->out[i] = rn_graph_write(g, p, res, i < 2 ? RN_ACCESS_COLOR_WRITE : RN_ACCESS_DEPTH_WRITE);
    }
    fc->bb.albedo_resolved = s->out[0];
    fc->bb.normal_resolved = s->out[1];
    fc->bb.depth_resolved = s->out[2];
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_resolve_gbuffer = {"gbuffer resolve", create, declare, destroy};
