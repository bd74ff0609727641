/* pass_resolve_gbuffer.c — frame step 3b (msaa on): single-sampled copies of the 4x G-buffer's
 * albedo and normals for the 1x consumers (debug views, EXR layers): "gbuffer resolve", culled
 * unless read, takes the nearest sample's (resolve_gbuffer.frag). The 1x depth comes from the
 * 4x light cull, whose loop reads every sample anyway (pass_light_cull.c). With msaa off the
 * G-buffer itself is 1x and this declares nothing. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct rg_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in[3], out[2];
} rg_state;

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

static void record(void *user, void *cmdp) {
    rg_state *s = user;
    rn_renderer *r = s->fc->r;
    rn_attach c[2] = {{.res = s->out[0], .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE},
                      {.res = s->out[1], .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE}};
    rn_write w[4] = {rn_write_frame(s->fc)};
    for (int i = 0; i < 3; i++)
        w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, s->in[i]), r->samp_nearest_clamp);
    rn_draw_fullscreen(r, cmdp, &s->pipe, c, 2, NULL, w, 4, s->fc->width, s->fc->height);
}

static void declare(void *state, rn_frame_ctx *fc) {
    rg_state *s = state;
    s->fc = fc;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return;
    rn_graph *g = fc->graph;
    rn_res ins[3] = {fc->bb.gb_albedo, fc->bb.gb_normal, fc->bb.depth};
    const VkFormat fmts[2] = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_NORMAL_FORMAT(fc->r)};
    static const char *const names[2] = {"albedo 1x", "normals 1x"};
    uint32_t p = rn_graph_add_pass(g, "gbuffer resolve", record, s);
    for (int i = 0; i < 3; i++) {
        s->in[i] = ins[i];
        rn_graph_read(g, p, ins[i], RN_ACCESS_SAMPLED_FRAGMENT);
    }
    for (int i = 0; i < 2; i++) {
        rn_image_desc d = {.format = fmts[i], .width = fc->width, .height = fc->height};
        rn_res res = rn_graph_create_image(g, names[i], &d);
        s->out[i] = rn_graph_write(g, p, res, RN_ACCESS_COLOR_WRITE);
    }
    fc->bb.albedo_resolved = s->out[0];
    fc->bb.normal_resolved = s->out[1];
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_resolve_gbuffer = {"gbuffer resolve", create, declare, destroy};
