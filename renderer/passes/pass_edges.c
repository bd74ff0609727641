/* pass_edges.c — frame step 5, between the two MSAA lighting passes: pass 1 (pass_lighting.c)
 * ran Samaritan's edge heuristic, shaded the pixels whose samples see one surface and marked
 * them in its stencil; the pixels it discarded, stencil still clear, are the edges. A compute
 * pass compacts them into the edge list (fc->bb.edge_list: their count, a
 * VkDispatchIndirectCommand per window of RN_EDGE_WINDOW pixels, then the pixels), over which
 * pass 2 shades each sample. Also `view=edges` (the same heuristic, msaa.glsl). */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct edges_state {
    rn_pipeline list_pipe, view;
    rn_frame_ctx *fc;
    rn_res depth, normal, albedo, spec, out, ldr, list;
} edges_state;

static rn_status create(rn_renderer *r, void **state) {
    edges_state *s = calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = RN_OK;
    if (!(r->ctx.color_samples & VK_SAMPLE_COUNT_4_BIT)) {
        *state = s; /* no 4x on this device: msaa stays off */
        return RN_OK;
    }
    rn_pipeline_desc l = {
        .name = "edge list",
        .cs = RN_SPV(spv_edge_list_comp),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_COMPUTE_BIT),
                     RN_B_SSBO(VK_SHADER_STAGE_COMPUTE_BIT)},
        .binding_count = 3,
    };
    if ((st = rn_pipeline_create(r, &l, &s->list_pipe)) != RN_OK) goto fail;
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
    if ((st = rn_pipeline_create(r, &v, &s->view)) != RN_OK) goto fail;
    *state = s;
    return RN_OK;
fail:
    rn_pipeline_destroy(&r->ctx, &s->list_pipe);
    rn_pipeline_destroy(&r->ctx, &s->view);
    free(s);
    return st;
}

/* An empty list: length 0, every window's dispatch 0 x 1 x 1 groups. */
static void record_reset(void *user, void *cmdp) {
    edges_state *s = user;
    uint32_t head[RN_EDGE_LIST_HEADER / 4] = {0};
    for (int w = 0; w < NC_EDGE_WINDOWS; w++) head[4 + 4 * w + 1] = head[4 + 4 * w + 2] = 1;
    const rn_buffer *b = rn_graph_vk_buffer(s->fc->r, s->list);
    vkCmdUpdateBuffer(cmdp, b->buffer, 0, sizeof head, head);
}

static void record_list(void *user, void *cmdp) {
    edges_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->list_pipe.pipeline);
    rn_write w[3] = {
        rn_write_frame(fc),
        rn_write_sampled(1, rn_graph_vk_image(r, s->out), r->samp_nearest_clamp),
        rn_write_buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->list))};
    rn_push_descriptors(cmd, &s->list_pipe, w, 3);
    /* 8 x 8 invocations a group, 16 pixels in a row each */
    vkCmdDispatch(cmd, (fc->width + 127) / 128, (fc->height + 7) / 8, 1);
}

static void record_view(void *user, void *cmdp) {
    edges_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_attach c = {.res = s->ldr, .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_write w[5] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, s->depth), r->samp_nearest_clamp),
                     rn_write_sampled(2, rn_graph_vk_image(r, s->normal), r->samp_nearest_clamp),
                     rn_write_sampled(3, rn_graph_vk_image(r, s->albedo), r->samp_nearest_clamp),
                     rn_write_sampled(4, rn_graph_vk_image(r, s->spec), r->samp_nearest_clamp)};
    rn_draw_fullscreen(r, cmd, &s->view, &c, 1, NULL, w, 5, fc->width, fc->height);
}

static void declare(void *state, rn_frame_ctx *fc) {
    edges_state *s = state;
    s->fc = fc;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return;
    rn_graph *g = fc->graph;
    s->depth = fc->bb.depth;
    s->normal = fc->bb.gb_normal;
    s->albedo = fc->bb.gb_albedo;
    s->spec = fc->bb.gb_spec;
    if (fc->bb.edges != RN_GRAPH_NONE) { /* pass 1's stencil: absent in the all-samples reference */
        s->out = fc->bb.edges;
        /* worst case every pixel is an edge */
        rn_res list = rn_graph_create_buffer(
            g, "edge list", RN_EDGE_LIST_HEADER + 4 * (uint64_t)fc->width * fc->height);
        uint32_t r0 = rn_graph_add_pass(g, "edge list reset", record_reset, s);
        list = rn_graph_write(g, r0, list, RN_ACCESS_TRANSFER_DST);
        uint32_t pl = rn_graph_add_pass(g, "edge list", record_list, s);
        rn_graph_read(g, pl, fc->bb.edges, RN_ACCESS_SAMPLED_COMPUTE);
        s->list = fc->bb.edge_list = rn_graph_write(g, pl, list, RN_ACCESS_STORAGE_RW);
    }
    if (fc->params->view == NC_VIEW_EDGES && fc->sub_frame + 1 == fc->sub_frames) {
        uint32_t p = rn_graph_add_pass(g, "edges view", record_view, s);
        rn_graph_read(g, p, fc->bb.depth, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_graph_read(g, p, fc->bb.gb_normal, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_graph_read(g, p, fc->bb.gb_albedo, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_graph_read(g, p, fc->bb.gb_spec, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_image_desc d = {.format = RN_LDR_FORMAT, .width = fc->width, .height = fc->height};
        rn_res ldr = rn_graph_create_image(g, "ldr", &d);
        s->ldr = fc->bb.ldr = rn_graph_write(g, p, ldr, RN_ACCESS_COLOR_WRITE);
    }
}

static void destroy(rn_renderer *r, void *state) {
    edges_state *s = state;
    if (!s) return;
    rn_pipeline_destroy(&r->ctx, &s->list_pipe);
    rn_pipeline_destroy(&r->ctx, &s->view);
    free(s);
}

const rn_pass_desc rn_pass_edges = {"edges", create, declare, destroy};
