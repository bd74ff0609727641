/* pass_lighting.c — frame step 5: deferred lighting of the G-buffer into the HDR target (lights
 * of each tile with filtered shadows, the two-layer wet specular, environment, emissive, sky).
 * With msaa off: one full-screen pass. With msaa on, Samaritan's two passes over the 4x target:
 *   "lighting"        stencil == 0: shaded once per pixel, the result written to every sample
 *   "lighting edges"  every sample of the edge pixels (stencil == 1), one compute invocation
 *                     per sample over the edge list the edge pass appended (indirect dispatch),
 *                     adding onto the 4x target in place
 * and, for tests and the bench, a reference that shades every sample of every pixel (sample-rate
 * shading via gl_SampleID). Pipeline-statistics queries count each pass's shader invocations. With the debug views
 * albedo/normal/depth/shadow nobody reads the result and the graph culls these passes. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

enum { PIPE_1X = 0, PIPE_PIXEL, PIPE_SAMPLE, PIPE_REFERENCE, PIPE_COUNT };

typedef struct lighting_state {
    rn_pipeline pipe[PIPE_COUNT];
    rn_frame_ctx *fc;
    rn_res in[5], tiles, edges, list, out;
} lighting_state;

static rn_status create(rn_renderer *r, void **state) {
    lighting_state *s = calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = RN_OK;
    VkStencilOpState test = {VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, VK_COMPARE_OP_EQUAL, 0xff, 0, 0};
    for (int i = 0; i < PIPE_COUNT; i++) {
        bool ms = i != PIPE_1X;
        if (ms && !(r->ctx.color_samples & VK_SAMPLE_COUNT_4_BIT)) break;
        if (i == PIPE_SAMPLE) {
            const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT;
            rn_pipeline_desc c = {
                .name = "lighting 4x edge samples",
                .cs = RN_SPV(spv_lighting_edges_comp),
                .bindings = {RN_B_UBO, RN_B_TEX(cs), RN_B_TEX(cs), RN_B_TEX(cs), RN_B_TEX(cs), RN_B_TEX(cs),
                             RN_B_SSBO(cs), RN_B_SSBO(cs), RN_B_SSBO(cs), RN_B_STORAGE_IMG(cs)},
                .binding_count = 10,
                .push_size = 4,
            };
            if ((st = rn_pipeline_create(r, &c, &s->pipe[i])) != RN_OK) goto fail;
            continue;
        }
        rn_pipeline_desc d = {
            .name = i == PIPE_1X ? "lighting" : i == PIPE_PIXEL ? "lighting 4x per pixel" : "lighting 4x reference",
            .vs = RN_SPV(spv_fullscreen_vert),
            .fs = i == PIPE_1X ? RN_SPV(spv_lighting_frag) : i == PIPE_PIXEL ? RN_SPV(spv_lighting_ms_frag)
                                                                             : RN_SPV(spv_lighting_ms_sample_frag),
            .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                         RN_B_SSBO(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_SSBO(VK_SHADER_STAGE_FRAGMENT_BIT)},
            .binding_count = 8,
            .blend = RN_BLEND_ADD,
            .color_formats = {RN_HDR_FORMAT},
            .color_count = 1,
            .samples = ms ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT,
            .sample_shading = i == PIPE_REFERENCE,
            .depth_format = i == PIPE_PIXEL ? VK_FORMAT_S8_UINT : VK_FORMAT_UNDEFINED,
            .stencil_test = i == PIPE_PIXEL,
            .stencil = test,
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
    for (int i = 0; i < 4; i++) w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, s->in[i]), r->samp_nearest_clamp);
    w[5] = rn_write_sampled_array(5, rn_graph_vk_image(r, s->in[4]), r->samp_shadow);
    w[6] = rn_write_buffer(6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->tiles));
    /* host-reset per frame, read after the fence (outside the graph like the frame uniforms) */
    w[7] = rn_write_buffer(7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &r->counters);
    uint32_t n = 8;
    bool compute = p == &s->pipe[PIPE_SAMPLE];
    if (compute) {
        w[n++] = rn_write_buffer(8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, s->list));
        w[n++] = rn_write_storage_image(9, rn_graph_vk_image(r, s->out));
    }
    vkCmdBindPipeline(cmd, compute ? VK_PIPELINE_BIND_POINT_COMPUTE : VK_PIPELINE_BIND_POINT_GRAPHICS, p->pipeline);
    rn_push_descriptors(cmd, p, w, n);
}

static void record_1x(void *user, void *cmdp) {
    lighting_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_LOAD};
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

/* A full-screen 4x pass: per pixel where the edge stencil is 0, or the all-samples reference. */
static void record_pass(lighting_state *s, VkCommandBuffer cmd, int pipe) {
    rn_frame_ctx *fc = s->fc;
    rn_attach c = {.res = s->out, .load = VK_ATTACHMENT_LOAD_OP_LOAD};
    rn_attach st = {.res = s->edges, .load = VK_ATTACHMENT_LOAD_OP_LOAD};
    bool stencil = pipe == PIPE_PIXEL;
    rn_begin_rendering(fc->r, cmd, &c, 1, stencil ? &st : NULL, true, fc->width, fc->height);
    bind_inputs(s, cmd, &s->pipe[pipe]);
    if (stencil) vkCmdSetStencilReference(cmd, VK_STENCIL_FACE_FRONT_AND_BACK, 0);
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
        vkCmdDispatchIndirect(cmd, rn_graph_vk_buffer(r, s->list)->buffer, 16 + 16 * (VkDeviceSize)w);
    }
    stats_end(r, cmd, 1);
}

static void record_pixel(void *user, void *cmd) { record_pass(user, cmd, PIPE_PIXEL); }
static void record_reference(void *user, void *cmd) { record_pass(user, cmd, PIPE_REFERENCE); }

static void declare(void *state, rn_frame_ctx *fc) {
    lighting_state *s = state;
    s->fc = fc;
    rn_graph *g = fc->graph;
    rn_res ins[5] = {fc->bb.gb_albedo, fc->bb.gb_spec, fc->bb.gb_normal, fc->bb.depth, fc->bb.shadow};
    for (int i = 0; i < 5; i++) s->in[i] = ins[i];
    s->tiles = fc->bb.light_tiles;
    rn_res hdr = fc->bb.hdr; /* holds the emissive the G-buffer pass wrote */
    bool ms = fc->samples != VK_SAMPLE_COUNT_1_BIT;
    bool reference = ms && fc->r->msaa_reference;
    typedef struct step { const char *name; rn_graph_record_fn fn; rn_access access; } step;
    step steps[2];
    int n = 0;
    if (!ms) {
        steps[n++] = (step){"lighting", record_1x, RN_ACCESS_COLOR_RW};
    } else if (reference) {
        steps[n++] = (step){"lighting all samples", record_reference, RN_ACCESS_COLOR_RW};
    } else {
        s->edges = fc->bb.edges;
        s->list = fc->bb.edge_list;
        steps[n++] = (step){"lighting", record_pixel, RN_ACCESS_COLOR_RW};
        steps[n++] = (step){"lighting edges", record_sample, RN_ACCESS_STORAGE_RW};
    }
    for (int k = 0; k < n; k++) {
        uint32_t p = rn_graph_add_pass(g, steps[k].name, steps[k].fn, s);
        bool compute = steps[k].fn == record_sample;
        for (int i = 0; i < 5; i++)
            rn_graph_read(g, p, ins[i], compute ? RN_ACCESS_SAMPLED_COMPUTE : RN_ACCESS_SAMPLED_FRAGMENT);
        rn_graph_read(g, p, fc->bb.light_tiles, compute ? RN_ACCESS_STORAGE_READ : RN_ACCESS_STORAGE_READ_FRAGMENT);
        if (compute) {
            rn_graph_read(g, p, fc->bb.edge_list, RN_ACCESS_INDIRECT_READ);
            rn_graph_read(g, p, fc->bb.edge_list, RN_ACCESS_STORAGE_READ);
        } else if (ms && !reference) {
            rn_graph_read(g, p, fc->bb.edges, RN_ACCESS_DEPTH_READ);
        }
        hdr = rn_graph_write(g, p, hdr, steps[k].access);
    }
    s->out = fc->bb.hdr = hdr;
}

static void destroy(rn_renderer *r, void *state) {
    lighting_state *s = state;
    if (!s) return;
    for (int i = 0; i < PIPE_COUNT; i++) rn_pipeline_destroy(&r->ctx, &s->pipe[i]);
    free(s);
}

const rn_pass_desc rn_pass_lighting = {"lighting", create, declare, destroy};
