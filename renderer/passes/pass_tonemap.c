/* pass_tonemap.c — frame step 12: exposure and the filmic curve to 8-bit sRGB (the final view).
 * Debug views replace it (pass_debug_view.c). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct tonemap_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res in, exposure, out;
} tonemap_state;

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

static void record(void *user, void *cmdp) {
    tonemap_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_write w[3] = {
        rn_write_frame(fc), rn_write_sampled(1, rn_graph_vk_image(r, s->in), r->samp_nearest_clamp),
        rn_write_buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->exposure))};
    rn_draw_fullscreen(r, cmd, &s->pipe, &c, 1, NULL, w, 3, fc->width, fc->height);
}

static void declare(void *state, rn_frame_ctx *fc) {
    tonemap_state *s = state;
    s->fc = fc;
    if (fc->sub_frame + 1 < fc->sub_frames || fc->params->view != NC_VIEW_FINAL) return;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "tonemap", record, s);
    s->in = fc->bb.hdr;
    s->exposure = fc->bb.exposure;
    rn_graph_read(g, p, fc->bb.hdr, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, fc->bb.exposure, RN_ACCESS_STORAGE_READ_FRAGMENT);
    rn_image_desc d = {.format = RN_LDR_FORMAT, .width = fc->width, .height = fc->height};
    rn_res ldr = rn_graph_create_image(g, "ldr", &d);
    s->out = fc->bb.ldr = rn_graph_write(g, p, ldr, RN_ACCESS_COLOR_WRITE);
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_tonemap = {"tonemap", create, declare, destroy};
