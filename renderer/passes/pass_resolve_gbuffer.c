/* pass_resolve_gbuffer.c — frame step 3b (msaa on): single-sampled copies of the 4x G-buffer for
 * the 1x consumers, as two passes so that each is culled unless read: "depth resolve" (the
 * nearest sample's depth: depth of field, after-DoF depth tests, readback; resolve_depth.frag)
 * and "gbuffer resolve" (that sample's albedo and normals: debug views, EXR layers;
 * resolve_gbuffer.frag). With msaa off the G-buffer itself is 1x and this declares nothing. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct rg_state {
    rn_pipeline depth, colour;
    rn_frame_ctx *fc;
    rn_res in[3], out[3];
} rg_state;

static rn_status create(rn_renderer *r, void **state) {
    rg_state *s = calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_pipeline_desc d = {
        .name = "depth resolve",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_resolve_depth_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 2,
        .depth_format = RN_DEPTH_FORMAT,
        .depth_test = true,
        .depth_write = true,
        .depth_compare = VK_COMPARE_OP_ALWAYS,
    };
    rn_status st = rn_pipeline_create(r, &d, &s->depth);
    if (st == RN_OK) {
        rn_pipeline_desc c = {
            .name = "gbuffer resolve",
            .vs = RN_SPV(spv_fullscreen_vert),
            .fs = RN_SPV(spv_resolve_gbuffer_frag),
            .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
            .binding_count = 4,
            .color_formats = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_NORMAL_FORMAT(r)},
            .color_count = 2,
        };
        st = rn_pipeline_create(r, &c, &s->colour);
    }
    if (st != RN_OK) {
        rn_pipeline_destroy(&r->ctx, &s->depth);
        free(s);
        return st;
    }
    *state = s;
    return RN_OK;
}

static void record_depth(void *user, void *cmdp) {
    rg_state *s = user;
    rn_renderer *r = s->fc->r;
    rn_attach d = {.res = s->out[2], .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_write w[2] = {rn_write_frame(s->fc), rn_write_sampled(1, rn_graph_vk_image(r, s->in[2]), r->samp_nearest_clamp)};
    rn_draw_fullscreen(r, cmdp, &s->depth, NULL, 0, &d, w, 2, s->fc->width, s->fc->height);
}

static void record_colour(void *user, void *cmdp) {
    rg_state *s = user;
    rn_renderer *r = s->fc->r;
    rn_attach c[2] = {{.res = s->out[0], .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE},
                      {.res = s->out[1], .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE}};
    rn_write w[4] = {rn_write_frame(s->fc)};
    for (int i = 0; i < 3; i++) w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, s->in[i]), r->samp_nearest_clamp);
    rn_draw_fullscreen(r, cmdp, &s->colour, c, 2, NULL, w, 4, s->fc->width, s->fc->height);
}

static void declare(void *state, rn_frame_ctx *fc) {
    rg_state *s = state;
    s->fc = fc;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return;
    rn_graph *g = fc->graph;
    rn_res ins[3] = {fc->bb.gb_albedo, fc->bb.gb_normal, fc->bb.depth};
    const VkFormat fmts[3] = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_NORMAL_FORMAT(fc->r), RN_DEPTH_FORMAT};
    static const char *const names[3] = {"albedo 1x", "normals 1x", "depth 1x"};
    for (int i = 0; i < 3; i++) s->in[i] = ins[i];
    uint32_t pd = rn_graph_add_pass(g, "depth resolve", record_depth, s);
    rn_graph_read(g, pd, fc->bb.depth, RN_ACCESS_SAMPLED_FRAGMENT);
    uint32_t pc = rn_graph_add_pass(g, "gbuffer resolve", record_colour, s);
    for (int i = 0; i < 3; i++) rn_graph_read(g, pc, ins[i], RN_ACCESS_SAMPLED_FRAGMENT);
    for (int i = 0; i < 3; i++) {
        rn_image_desc d = {.format = fmts[i], .width = fc->width, .height = fc->height};
        rn_res res = rn_graph_create_image(g, names[i], &d);
        s->out[i] = rn_graph_write(g, i < 2 ? pc : pd, res, i < 2 ? RN_ACCESS_COLOR_WRITE : RN_ACCESS_DEPTH_WRITE);
    }
    fc->bb.albedo_resolved = s->out[0];
    fc->bb.normal_resolved = s->out[1];
    fc->bb.depth_resolved = s->out[2];
}

static void destroy(rn_renderer *r, void *state) {
    rg_state *s = state;
    if (!s) return;
    rn_pipeline_destroy(&r->ctx, &s->depth);
    rn_pipeline_destroy(&r->ctx, &s->colour);
    free(s);
}

const rn_pass_desc rn_pass_resolve_gbuffer = {"gbuffer resolve", create, declare, destroy};
