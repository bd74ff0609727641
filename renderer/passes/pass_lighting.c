/* pass_lighting.c — frame step 5: deferred lighting of the G-buffer into the HDR target (lights
 * with filtered shadows, the two-layer wet specular, environment, emissive, sky). With the
 * debug views albedo/normal/depth/shadow this pass has no reader and the graph culls it. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct lighting_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in[6], tiles, out;
} lighting_state;

static rn_status create(rn_renderer *r, void **state) {
    lighting_state *s = calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_pipeline_desc d = {
        .name = "lighting",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_lighting_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_SSBO(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 8,
        .color_formats = {RN_HDR_FORMAT},
        .color_count = 1,
    };
    rn_status st = rn_pipeline_create(r, &d, &s->pipe);
    if (st != RN_OK) {
        free(s);
        return st;
    }
    *state = s;
    return RN_OK;
}

static void record(void *user, void *cmdp) {
    lighting_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_begin_rendering(r, cmd, &c, 1, NULL, false, fc->width, fc->height);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->pipe.pipeline);
    rn_write w[8] = {rn_write_frame(fc)};
    for (int i = 0; i < 5; i++) w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, s->in[i]), r->samp_nearest_clamp);
    w[6] = rn_write_sampled(6, rn_graph_vk_image(r, s->in[5]), r->samp_shadow);
    w[7] = rn_write_buffer(7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->tiles));
    rn_push_descriptors(cmd, &s->pipe, w, 8);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

static void declare(void *state, rn_frame_ctx *fc) {
    lighting_state *s = state;
    s->fc = fc;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "lighting", record, s);
    rn_res ins[6] = {fc->bb.gb_albedo, fc->bb.gb_spec, fc->bb.gb_normal, fc->bb.gb_emissive, fc->bb.depth, fc->bb.shadow};
    for (int i = 0; i < 6; i++) {
        s->in[i] = ins[i];
        rn_graph_read(g, p, ins[i], RN_ACCESS_SAMPLED_FRAGMENT);
    }
    s->tiles = fc->bb.light_tiles;
    rn_graph_read(g, p, fc->bb.light_tiles, RN_ACCESS_STORAGE_READ_FRAGMENT);
    rn_image_desc d = {.format = RN_HDR_FORMAT, .width = fc->width, .height = fc->height};
    rn_res hdr = rn_graph_create_image(g, "hdr", &d);
    s->out = fc->bb.hdr = rn_graph_write(g, p, hdr, RN_ACCESS_COLOR_WRITE);
}

static void destroy(rn_renderer *r, void *state) {
    lighting_state *s = state;
    if (!s) return;
    rn_pipeline_destroy(&r->ctx, &s->pipe);
    free(s);
}

const rn_pass_desc rn_pass_lighting = {"lighting", create, declare, destroy};
