/* pass_lighting.c — frame step 5: deferred lighting of the G-buffer into the HDR target (lights
 * of each tile with filtered shadows, the two-layer wet specular, environment, sky; emissive
 * surfaces add theirs afterwards in pass_emissive.c). With msaa off: one full-screen pass. With
 * msaa on, Samaritan's two passes over the 4x target, as the talk lists them:
 *   1. clear stencil, set stencil write
 *   2. "lighting" (rn_pass_lighting): if heuristic(depth/normal) discard, otherwise shade per
 *      pixel; the shaded pixels write stencil 1 to all their samples (msaa.glsl's heuristic)
 *   3./4. "lighting edges" (rn_pass_lighting_edges): every sample of the pixels whose stencil
 *      stayed clear, one compute invocation per sample over the list pass_edges.c compacts from
 *      that stencil (indirect dispatch), stored into the 4x target
 * and, for tests and the bench, a reference that shades every sample of every pixel (sample-rate
 * shading via gl_SampleID). Pipeline-statistics queries count each pass's shader invocations.
 * With the debug views albedo/normal/depth/shadow nobody reads the result and the graph culls
 * these passes. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

enum { PIPE_1X = 0, PIPE_PIXEL, PIPE_SAMPLE, PIPE_REFERENCE, PIPE_COUNT };

typedef struct lighting_state {
    rn_pipeline pipe[PIPE_COUNT];
    rn_frame_ctx *fc;
    rn_res in[5], tiles, edges, list, out;
} lighting_state;

/* The pipelines of pass 2 (edges) or of the others. */
static rn_status create(rn_renderer *r, void **state, bool edges) {
    lighting_state *s = calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = RN_OK;
    /* pass 1 marks what it shaded: a discarded fragment writes no stencil (no early tests) */
    VkStencilOpState mark = {VK_STENCIL_OP_KEEP,
                             VK_STENCIL_OP_REPLACE,
                             VK_STENCIL_OP_KEEP,
                             VK_COMPARE_OP_ALWAYS,
                             0xff,
                             0xff,
                             1};
    for (int i = 0; i < PIPE_COUNT; i++) {
        bool ms = i != PIPE_1X;
        if (ms && !(r->ctx.color_samples & VK_SAMPLE_COUNT_4_BIT)) break;
        if ((i == PIPE_SAMPLE) != edges) continue;
        if (i == PIPE_SAMPLE) {
            const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT;
            rn_pipeline_desc c = {
                .name = "lighting 4x edge samples",
                .cs = RN_SPV(spv_lighting_edges_comp),
                .bindings = {RN_B_UBO, RN_B_TEX(cs), RN_B_TEX(cs), RN_B_TEX(cs), RN_B_TEX(cs),
                             RN_B_TEX(cs), RN_B_SSBO(cs), RN_B_SSBO(cs), RN_B_SSBO(cs),
                             RN_B_STORAGE_IMG(cs)},
                .binding_count = 10,
                .push_size = 4,
            };
            if ((st = rn_pipeline_create(r, &c, &s->pipe[i])) != RN_OK) goto fail;
            continue;
        }
        rn_pipeline_desc d = {
            .name = i == PIPE_1X      ? "lighting"
                    : i == PIPE_PIXEL ? "lighting 4x per pixel"
                                      : "lighting 4x reference",
            .vs = RN_SPV(spv_fullscreen_vert),
            .fs = i == PIPE_1X      ? RN_SPV(spv_lighting_frag)
                  : i == PIPE_PIXEL ? RN_SPV(spv_lighting_ms_frag)
                                    : RN_SPV(spv_lighting_ms_sample_frag),
            .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_SSBO(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_SSBO(VK_SHADER_STAGE_FRAGMENT_BIT)},
            .binding_count = 8,
            .color_formats = {RN_HDR_FORMAT},
            .color_count = 1,
            .samples = ms ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT,
            .sample_shading = i == PIPE_REFERENCE,
            .depth_format = i == PIPE_PIXEL ? RN_EDGE_STENCIL_FORMAT : VK_FORMAT_UNDEFINED,
            .stencil_test = i == PIPE_PIXEL,
            .stencil = mark,
        };
        if ((st = rn_pipeline_create(r, &d, &s->pipe[i])) != RN_OK) goto fail;
    }
    *state = s;
    return RN_OK;
fail:
    for (int i = 0; i < PIPE_COUNT; i++) rn_pipeline_destroy(&r->ctx, &s->pipe[i]);
    free(s);
    return st;
}

static void bind_inputs(lighting_state *s, VkCommandBuffer cmd, const rn_pipeline *p) {
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_write w[10] = {rn_write_frame(fc)};
    for (int i = 0; i < 4; i++)
        w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, s->in[i]), r->samp_nearest_clamp);
    w[5] = rn_write_sampled_array(5, rn_graph_vk_image(r, s->in[4]), r->samp_shadow);
    w[6] = rn_write_buffer(6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->tiles));
    /* host-reset per frame, read after the fence (outside the graph like the frame uniforms) */
    w[7] = rn_write_buffer(7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &r->counters);
    uint32_t n = 8;
    bool compute = p == &s->pipe[PIPE_SAMPLE];
    if (compute) {
        w[n++] =
            rn_write_buffer(8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->list));
        w[n++] = rn_write_storage_image(9, rn_graph_vk_image(r, s->out));
    }
    vkCmdBindPipeline(cmd,
                      compute ? VK_PIPELINE_BIND_POINT_COMPUTE : VK_PIPELINE_BIND_POINT_GRAPHICS,
                      p->pipeline);
    rn_push_descriptors(cmd, p, w, n);
}

static void record_1x(void *user, void *cmdp) {
    lighting_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_begin_rendering(fc->r, cmd, &c, 1, NULL, false, fc->width, fc->height);
    bind_inputs(s, cmd, &s->pipe[PIPE_1X]);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

/* Pipeline-statistics query q (0: per-pixel pass, 1: per-sample pass) around a pass's work. */
static void stats_begin(rn_renderer *r, VkCommandBuffer cmd, uint32_t q) {
    if (!r->stats) return;
    vkCmdBeginQuery(cmd, r->stats, q, 0);
    r->stats_used[q] = true;
}

static void stats_end(rn_renderer *r, VkCommandBuffer cmd, uint32_t q) {
    if (r->stats) vkCmdEndQuery(cmd, r->stats, q);
}

/* A full-screen 4x pass: pass 1 (per pixel, discarding edges, marking the stencil), or the
 * all-samples reference. Every sample either pass leaves unwritten is an edge's, which pass 2
 * stores: the target is not loaded. */
static void record_pass(lighting_state *s, VkCommandBuffer cmd, int pipe) {
    rn_frame_ctx *fc = s->fc;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_DONT_CARE};
    rn_attach st = {
        .res = s->edges, .load = VK_ATTACHMENT_LOAD_OP_CLEAR, .clear = {.depthStencil = {0.f, 0}}};
    bool stencil = pipe == PIPE_PIXEL;
    rn_begin_rendering(fc->r, cmd, &c, 1, stencil ? &st : NULL, false, fc->width, fc->height);
    bind_inputs(s, cmd, &s->pipe[pipe]);
    if (stencil) vkCmdSetStencilReference(cmd, VK_STENCIL_FACE_FRONT_AND_BACK, 1);
    uint32_t query = stencil ? 0 : 1;
    stats_begin(fc->r, cmd, query);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    stats_end(fc->r, cmd, query);
    vkCmdEndRendering(cmd);
}

/* Pass 2: a compute dispatch over the edge list (the group count is in the list's header). */
static void record_sample(void *user, void *cmdp) {
    lighting_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_renderer *r = s->fc->r;
    bind_inputs(s, cmd, &s->pipe[PIPE_SAMPLE]);
    stats_begin(r, cmd, 1);
    /* one dispatch per window of the list this frame can fill */
    uint64_t px = (uint64_t)s->fc->width * s->fc->height;
    for (uint32_t w = 0; w < NC_EDGE_WINDOWS && (uint64_t)w * RN_EDGE_WINDOW < px; w++) {
        uint32_t first = w * RN_EDGE_WINDOW;
        vkCmdPushConstants(cmd, s->pipe[PIPE_SAMPLE].layout, VK_SHADER_STAGE_ALL, 0, 4, &first);
        vkCmdDispatchIndirect(cmd, rn_graph_vk_buffer(r, s->list)->buffer,
                              16 + 16 * (VkDeviceSize)w);
    }
    stats_end(r, cmd, 1);
}

static void record_pixel(void *user, void *cmd) { record_pass(user, cmd, PIPE_PIXEL); }
static void record_reference(void *user, void *cmd) { record_pass(user, cmd, PIPE_REFERENCE); }

/* The reads every lighting pass makes: the G-buffer, the shadow maps and the tiles' lights. */
static void read_inputs(lighting_state *s, rn_frame_ctx *fc, uint32_t p, bool compute) {
    rn_graph *g = fc->graph;
    rn_res ins[5] = {fc->bb.gb_albedo, fc->bb.gb_spec, fc->bb.gb_normal, fc->bb.depth,
                     fc->bb.shadow};
    for (int i = 0; i < 5; i++) {
        s->in[i] = ins[i];
        rn_graph_read(g, p, ins[i],
                      compute ? RN_ACCESS_SAMPLED_COMPUTE : RN_ACCESS_SAMPLED_FRAGMENT);
    }
    s->tiles = fc->bb.light_tiles;
    rn_graph_read(g, p, fc->bb.light_tiles,
                  compute ? RN_ACCESS_STORAGE_READ : RN_ACCESS_STORAGE_READ_FRAGMENT);
}

static void declare(void *state, rn_frame_ctx *fc) {
    lighting_state *s = state;
    s->fc = fc;
    rn_graph *g = fc->graph;
    bool ms = fc->samples != VK_SAMPLE_COUNT_1_BIT;
    bool reference = ms && fc->r->msaa_reference;
    uint32_t p = rn_graph_add_pass(g, reference ? "lighting all samples" : "lighting",
                                   !ms         ? record_1x
                                   : reference ? record_reference
                                               : record_pixel,
                                   s);
    read_inputs(s, fc, p, false);
    rn_image_desc d = {
        .format = RN_HDR_FORMAT, .width = fc->width, .height = fc->height, .samples = fc->samples};
    rn_res hdr = rn_graph_create_image(g, ms ? "hdr 4x" : "hdr", &d);
    s->out = fc->bb.hdr = rn_graph_write(g, p, hdr, RN_ACCESS_COLOR_WRITE);
    if (ms && !reference) {
        rn_image_desc sd = {.format = RN_EDGE_STENCIL_FORMAT,
                            .width = fc->width,
                            .height = fc->height,
                            .samples = fc->samples};
        rn_res st = rn_graph_create_image(g, "pass-1 stencil", &sd);
        s->edges = fc->bb.edges = rn_graph_write(g, p, st, RN_ACCESS_DEPTH_WRITE);
    }
}

/* Pass 2 (msaa on, not the reference): after pass_edges.c has listed the pixels pass 1 left. */
static void declare_edges(void *state, rn_frame_ctx *fc) {
    lighting_state *s = state;
    s->fc = fc;
    if (fc->bb.edge_list == RN_GRAPH_NONE) return; /* msaa off, or the all-samples reference */
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "lighting edges", record_sample, s);
    read_inputs(s, fc, p, true);
    s->list = fc->bb.edge_list;
    rn_graph_read(g, p, fc->bb.edge_list, RN_ACCESS_INDIRECT_READ);
    rn_graph_read(g, p, fc->bb.edge_list, RN_ACCESS_STORAGE_READ);
    s->out = fc->bb.hdr = rn_graph_write(g, p, fc->bb.hdr, RN_ACCESS_STORAGE_RW);
}

static void destroy(rn_renderer *r, void *state) {
    lighting_state *s = state;
    if (!s) return;
    for (int i = 0; i < PIPE_COUNT; i++) rn_pipeline_destroy(&r->ctx, &s->pipe[i]);
    free(s);
}

static rn_status create_pixel(rn_renderer *r, void **state) { return create(r, state, false); }
static rn_status create_edges(rn_renderer *r, void **state) { return create(r, state, true); }

const rn_pass_desc rn_pass_lighting = {"lighting", create_pixel, declare, destroy};
const rn_pass_desc rn_pass_lighting_edges = {"lighting edges", create_edges, declare_edges,
                                             destroy};
