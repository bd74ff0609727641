/* pass_lighting.c — frame step 5: deferred lighting of the G-buffer into the HDR target (lights
 * of each tile with filtered shadows, the two-layer wet specular, the environment from the
 * reflection probes pass_probes.c built (bindings 12, 13: reflections.glsl), sky; emissive
 * surfaces add theirs afterwards in pass_emissive.c). With msaa off: one full-screen pass. With
 * msaa on, Samaritan's two passes over the 4x target, as the talk lists them:
 *   1. clear stencil, set stencil write
 *   2. "lighting": if heuristic(depth/normal) discard, otherwise shade per pixel; the shaded
 *      pixels write stencil 1 to all their samples (msaa.glsl's heuristic)
 *   3./4. "lighting edges": every sample of the pixels whose stencil stayed clear, one compute
 *      invocation per sample over the list "edge list" compacts from that stencil (their
 *      count, a VkDispatchIndirectCommand per window of RN_EDGE_WINDOW pixels, then the
 *      pixels; indirect dispatch), stored into the 4x target
 * and, for tests and the bench, a reference that shades every sample of every pixel (sample-rate
 * shading via gl_SampleID). Pipeline-statistics queries count each pass's shader invocations and
 * the shaders count what they shade (this pass's counters, read in finish). With the debug
 * views albedo/normal/depth/shadow nobody reads the result and the graph culls these passes. */
#include <string.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

enum { PIPE_1X = 0, PIPE_PIXEL, PIPE_SAMPLE, PIPE_REFERENCE, PIPE_COUNT };

typedef struct lighting_state {
    rn_pipeline pipe[PIPE_COUNT];
    rn_pipeline list_pipe; /* the edge list (edge_list.comp) */
    rn_buffer counters;    /* [0] pixels pass 1 shaded, [1] samples shaded per sample (host) */
    VkQueryPool stats;     /* 2 pipeline-statistics queries: pass 1, pass 2 (or the reference) */
} lighting_state;

/* What the lighting passes of one sub-frame record from. */
typedef struct lighting_data {
    rn_res in[5], tiles, stencil, list, out;
    rn_res planar;             /* the planar reflection with its mips (pass_planar.c), binding 10 */
    rn_res dyn_shadow;         /* dynamic reflection shadows (pass_dyn_refl_shadow.c), binding 11 */
    rn_res probes, probe_data; /* the reflection probes' cube array and buffer, 12 and 13 */
    rn_res billboards, refl_shadow; /* bindings 14, 17 (pass_billboards.c) */
    bool stats;                     /* the statistics queries are recorded (and were reset) */
} lighting_data;

typedef struct lighting_frame {
    uint32_t pass[2]; /* the graph passes whose queries 0 and 1 count, RN_GRAPH_NONE if none */
} lighting_frame;

static void destroy(rn_renderer *r, void *state) {
    lighting_state *s = state;
    if (!s) return;
    for (int i = 0; i < PIPE_COUNT; i++) rn_pipeline_destroy(&r->ctx, &s->pipe[i]);
    rn_pipeline_destroy(&r->ctx, &s->list_pipe);
    rn_buffer_destroy(&r->ctx, &s->counters);
    if (s->stats) vkDestroyQueryPool(r->ctx.device, s->stats, NULL);
    free(s);
}

/* Set 0 of every lighting pipeline runs to binding 17: the reflection terms' inputs
 * (reflections.glsl; the reserved numbers of each technique); a number no technique of this
 * build binds is declared and never written (no shader reads it). The fragment passes have no
 * 8 and 9 (the edge list and the storage target of pass 2). */
enum { LIGHTING_BINDINGS = 18 };
static void reflection_bindings(rn_pipeline_desc *d, VkShaderStageFlags st) {
    for (uint32_t b = d->cs.code ? 10 : 8; b < LIGHTING_BINDINGS; b++)
        d->bindings[b] = (rn_binding)RN_B_TEX(st);
    /* 10 planar reflection, 11 dynamic reflection shadows, 12 probe cube array */
    d->bindings[13] = (rn_binding)RN_B_SSBO(st); /* the probes' positions, box and SH9 */
    d->bindings[14] = (rn_binding)RN_B_SSBO(st); /* billboards and their tile lists */
    /* 15 billboard texture array, 16 distance-field volume, 17 reflection-shadow mask */
}

static rn_status create(rn_renderer *r, void **state) {
    lighting_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = RN_OK;
    rn_ctx *ctx = &r->ctx;
    /* pass 1 marks what it shaded: a discarded fragment writes no stencil (no early tests) */
    VkStencilOpState mark = {VK_STENCIL_OP_KEEP,
                             VK_STENCIL_OP_REPLACE,
                             VK_STENCIL_OP_KEEP,
                             VK_COMPARE_OP_ALWAYS,
                             0xff,
                             0xff,
                             1};
    bool ms4 = (ctx->color_samples & VK_SAMPLE_COUNT_4_BIT) != 0;
    for (int i = 0; i < PIPE_COUNT; i++) {
        bool ms = i != PIPE_1X;
        if (ms && !ms4) break;
        if (i == PIPE_SAMPLE) {
            const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT;
            rn_pipeline_desc c = {
                .name = "lighting 4x edge samples",
                .cs = RN_SPV(spv_lighting_edges_comp),
                .bindings = {RN_B_UBO, RN_B_TEX(cs), RN_B_TEX(cs), RN_B_TEX(cs), RN_B_TEX(cs),
                             RN_B_TEX(cs), RN_B_SSBO(cs), RN_B_SSBO(cs), RN_B_SSBO(cs),
                             RN_B_STORAGE_IMG(cs)},
                .binding_count = LIGHTING_BINDINGS,
                .push_size = 4,
            };
            reflection_bindings(&c, cs);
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
            .binding_count = LIGHTING_BINDINGS,
            .color_formats = {RN_HDR_FORMAT},
            .color_count = 1,
            .samples = ms ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT,
            .sample_shading = i == PIPE_REFERENCE,
            .depth_format = i == PIPE_PIXEL ? RN_EDGE_STENCIL_FORMAT : VK_FORMAT_UNDEFINED,
            .stencil_test = i == PIPE_PIXEL,
            .stencil = mark,
        };
        reflection_bindings(&d, VK_SHADER_STAGE_FRAGMENT_BIT);
        if ((st = rn_pipeline_create(r, &d, &s->pipe[i])) != RN_OK) goto fail;
    }
    if (ms4) {
        rn_pipeline_desc l = {
            .name = "edge list",
            .cs = RN_SPV(spv_edge_list_comp),
            .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_COMPUTE_BIT),
                         RN_B_SSBO(VK_SHADER_STAGE_COMPUTE_BIT)},
            .binding_count = 3,
        };
        if ((st = rn_pipeline_create(r, &l, &s->list_pipe)) != RN_OK) goto fail;
        VkPhysicalDeviceFeatures feats;
        vkGetPhysicalDeviceFeatures(ctx->phys, &feats);
        if (feats.pipelineStatisticsQuery) {
            VkQueryPoolCreateInfo qi = {
                .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                .queryType = VK_QUERY_TYPE_PIPELINE_STATISTICS,
                .queryCount = 2,
                /* pass 1 is a fragment pass, pass 2 a compute dispatch */
                .pipelineStatistics = VK_QUERY_PIPELINE_STATISTIC_FRAGMENT_SHADER_INVOCATIONS_BIT |
                                      VK_QUERY_PIPELINE_STATISTIC_COMPUTE_SHADER_INVOCATIONS_BIT,
            };
            RN_VK_GOTO(ctx, vkCreateQueryPool(ctx->device, &qi, NULL, &s->stats), st);
            RN_NAME(ctx, VK_OBJECT_TYPE_QUERY_POOL, s->stats, "msaa lighting statistics");
        }
    }
    if ((st = rn_buffer_create(ctx, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                   VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                               "lighting counters", &s->counters)) != RN_OK)
        goto fail;
    *state = s;
    return RN_OK;
fail:
    destroy(r, s);
    return st;
}

/* MSAA (this technique's two-pass 4x lighting) needs a device with 4x colour targets, which every
 * Vulkan device has; ibl and wet are shaded here whatever the device. */
static uint32_t device_effects(const rn_renderer *r, void *state) {
    (void)state;
    uint32_t fx = NC_FX_BIT(NC_FX_IBL) | NC_FX_BIT(NC_FX_WET);
    if (r->ctx.color_samples & VK_SAMPLE_COUNT_4_BIT) fx |= NC_FX_BIT(NC_FX_MSAA);
    return fx;
}

static void bind_inputs(const rn_record_ctx *rc, const lighting_state *s, const lighting_data *d,
                        const rn_pipeline *p) {
    rn_renderer *r = rc->r;
    VkCommandBuffer cmd = rc->cmd;
    rn_write w[LIGHTING_BINDINGS] = {rn_write_frame(rc->fc)};
    for (int i = 0; i < 4; i++)
        w[1 + i] = rn_write_sampled(1 + i, rn_graph_vk_image(r, d->in[i]), r->samp_nearest_clamp);
    w[5] = rn_write_sampled_array(5, rn_graph_vk_image(r, d->in[4]), r->samp_shadow);
    w[6] = rn_write_buffer(6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->tiles));
    /* host-reset per sub-frame, read after the fence (outside the graph like the frame
     * uniforms) */
    w[7] = rn_write_buffer(7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &s->counters);
    w[8] = rn_write_sampled(10, rn_graph_vk_image(r, d->planar), r->samp_linear_clamp);
    w[9] = rn_write_sampled(11, rn_graph_vk_image(r, d->dyn_shadow), r->samp_linear_clamp);
    w[10] = rn_write_sampled(12, rn_graph_vk_image(r, d->probes), r->samp_linear_clamp);
    w[11] = rn_write_buffer(13, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                            rn_graph_vk_buffer(r, d->probe_data));
    uint32_t n = 12;
    bool compute = p == &s->pipe[PIPE_SAMPLE];
    if (compute) {
        w[n++] =
            rn_write_buffer(8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->list));
        w[n++] = rn_write_storage_image(9, rn_graph_vk_image(r, d->out));
    }
    const rn_gpu_scene *g = &r->scenes[rc->fc->params->scene];
    w[n++] = rn_write_buffer(14, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                             rn_graph_vk_buffer(r, d->billboards));
    w[n++] = rn_write_sampled_array(15, &g->billboard_tex, r->samp_linear_clamp);
    w[n++] = rn_write_sampled(16, &g->sdf, r->samp_linear_clamp);
    w[n++] = rn_write_sampled(17, rn_graph_vk_image(r, d->refl_shadow), r->samp_nearest_clamp);
    vkCmdBindPipeline(cmd,
                      compute ? VK_PIPELINE_BIND_POINT_COMPUTE : VK_PIPELINE_BIND_POINT_GRAPHICS,
                      p->pipeline);
    rn_push_descriptors(cmd, p, w, n);
}

static void record_1x(const rn_record_ctx *rc, void *state, void *data) {
    const lighting_data *d = data;
    rn_begin_rendering(rc, &d->out, 1, RN_GRAPH_NONE, rc->fc->width, rc->fc->height);
    bind_inputs(rc, state, d, &((lighting_state *)state)->pipe[PIPE_1X]);
    vkCmdDraw(rc->cmd, 3, 1, 0, 0);
    vkCmdEndRendering(rc->cmd);
}

/* Pipeline-statistics query q (0: per-pixel pass, 1: per-sample pass) around a pass's work; the
 * first recorded pass resets both. */
static void stats_begin(const lighting_state *s, const lighting_data *d, VkCommandBuffer cmd,
                        uint32_t q) {
    if (s->stats && d->stats) vkCmdBeginQuery(cmd, s->stats, q, 0);
}

static void stats_end(const lighting_state *s, const lighting_data *d, VkCommandBuffer cmd,
                      uint32_t q) {
    if (s->stats && d->stats) vkCmdEndQuery(cmd, s->stats, q);
}

/* A full-screen 4x pass: pass 1 (per pixel, discarding edges, marking the stencil), or the
 * all-samples reference. Every sample either pass leaves unwritten is an edge's, which pass 2
 * stores: the target is not loaded. */
static void record_pass(const rn_record_ctx *rc, lighting_state *s, const lighting_data *d,
                        int pipe) {
    VkCommandBuffer cmd = rc->cmd;
    if (s->stats && d->stats) vkCmdResetQueryPool(cmd, s->stats, 0, 2);
    bool stencil = pipe == PIPE_PIXEL;
    rn_begin_rendering(rc, &d->out, 1, stencil ? d->stencil : RN_GRAPH_NONE, rc->fc->width,
                       rc->fc->height);
    bind_inputs(rc, s, d, &s->pipe[pipe]);
    if (stencil) vkCmdSetStencilReference(cmd, VK_STENCIL_FACE_FRONT_AND_BACK, 1);
    uint32_t query = stencil ? 0 : 1;
    stats_begin(s, d, cmd, query);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    stats_end(s, d, cmd, query);
    vkCmdEndRendering(cmd);
}

static void record_pixel(const rn_record_ctx *rc, void *state, void *data) {
    record_pass(rc, state, data, PIPE_PIXEL);
}
static void record_reference(const rn_record_ctx *rc, void *state, void *data) {
    record_pass(rc, state, data, PIPE_REFERENCE);
}

/* An empty list: length 0, every window's dispatch 0 x 1 x 1 groups. */
static void record_list_reset(const rn_record_ctx *rc, void *state, void *data) {
    (void)state;
    const lighting_data *d = data;
    rn_gpu_edge_list head = {0};
    for (int w = 0; w < NC_EDGE_WINDOWS; w++) head.dispatch[w][1] = head.dispatch[w][2] = 1;
    const rn_buffer *b = rn_graph_vk_buffer(rc->r, d->list);
    vkCmdUpdateBuffer(rc->cmd, b->buffer, 0, sizeof head, &head);
}

/* The pixels pass 1 left (stencil still clear), compacted into the list. */
static void record_list(const rn_record_ctx *rc, void *state, void *data) {
    lighting_state *s = state;
    const lighting_data *d = data;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    vkCmdBindPipeline(rc->cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s->list_pipe.pipeline);
    rn_write w[3] = {
        rn_write_frame(fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->stencil), r->samp_nearest_clamp),
        rn_write_buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, rn_graph_vk_buffer(r, d->list))};
    rn_push_descriptors(rc->cmd, &s->list_pipe, w, 3);
    /* NC_EDGE_LIST_GROUP^2 invocations a group, NC_EDGE_LIST_ROW pixels in a row each */
    const uint32_t gx = NC_EDGE_LIST_ROW * NC_EDGE_LIST_GROUP, gy = NC_EDGE_LIST_GROUP;
    vkCmdDispatch(rc->cmd, (fc->width + gx - 1) / gx, (fc->height + gy - 1) / gy, 1);
}

/* Pass 2: a compute dispatch over the edge list (the group count is in the list's header). */
static void record_sample(const rn_record_ctx *rc, void *state, void *data) {
    lighting_state *s = state;
    const lighting_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    bind_inputs(rc, s, d, &s->pipe[PIPE_SAMPLE]);
    stats_begin(s, d, cmd, 1);
    /* one dispatch per window of the list this frame can fill */
    uint64_t px = (uint64_t)rc->fc->width * rc->fc->height;
    for (uint32_t w = 0; w < NC_EDGE_WINDOWS && (uint64_t)w * RN_EDGE_WINDOW < px; w++) {
        uint32_t first = w * RN_EDGE_WINDOW;
        vkCmdPushConstants(cmd, s->pipe[PIPE_SAMPLE].layout, VK_SHADER_STAGE_ALL, 0, 4, &first);
        vkCmdDispatchIndirect(cmd, rn_graph_vk_buffer(rc->r, d->list)->buffer,
                              16 + 16 * (VkDeviceSize)w);
    }
    stats_end(s, d, cmd, 1);
}

/* The reads every lighting pass makes: the G-buffer, the shadow maps, the tiles' lights and the
 * reflection probes. */
static void read_inputs(rn_graph *g, const lighting_data *d, uint32_t p, bool compute) {
    for (int i = 0; i < 5; i++)
        rn_graph_read(g, p, d->in[i],
                      compute ? RN_ACCESS_SAMPLED_COMPUTE : RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->probes,
                  compute ? RN_ACCESS_SAMPLED_COMPUTE : RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->tiles,
                  compute ? RN_ACCESS_STORAGE_READ : RN_ACCESS_STORAGE_READ_FRAGMENT);
    rn_graph_read(g, p, d->planar,
                  compute ? RN_ACCESS_SAMPLED_COMPUTE : RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->dyn_shadow,
                  compute ? RN_ACCESS_SAMPLED_COMPUTE : RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->probe_data,
                  compute ? RN_ACCESS_STORAGE_READ : RN_ACCESS_STORAGE_READ_FRAGMENT);
    rn_graph_read(g, p, d->billboards,
                  compute ? RN_ACCESS_STORAGE_READ : RN_ACCESS_STORAGE_READ_FRAGMENT);
    rn_graph_read(g, p, d->refl_shadow,
                  compute ? RN_ACCESS_SAMPLED_COMPUTE : RN_ACCESS_SAMPLED_FRAGMENT);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    lighting_state *s = state;
    lighting_frame *f = frame;
    rn_graph *g = fc->graph;
    bool ms = fc->samples != VK_SAMPLE_COUNT_1_BIT;
    bool reference = ms && fc->r->msaa_reference;
    lighting_data *d = rn_graph_alloc(g, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    const rn_bb_slot ins[5] = {RN_BB_GB_ALBEDO, RN_BB_GB_SPEC, RN_BB_GB_NORMAL, RN_BB_DEPTH,
                               RN_BB_SHADOW};
    for (int i = 0; i < 5; i++) d->in[i] = rn_bb_get(fc, ins[i]);
    d->tiles = rn_bb_get(fc, RN_BB_LIGHT_TILES);
    d->planar = rn_bb_get(fc, RN_BB_REFL_PLANAR);
    d->dyn_shadow = rn_bb_get(fc, RN_BB_REFL_DYN_SHADOW);
    d->probes = rn_bb_get(fc, RN_BB_PROBES);
    d->probe_data = rn_bb_get(fc, RN_BB_PROBE_DATA);
    d->billboards = rn_bb_get(fc, RN_BB_BILLBOARDS);
    d->refl_shadow = rn_bb_get(fc, RN_BB_REFL_SHADOW);
    d->stencil = d->list = RN_GRAPH_NONE;
    d->stats = ms && s->stats;
    memset(s->counters.mem.mapped, 0, 16); /* the previous sub-frame's were read in finish */
    f->pass[0] = f->pass[1] = RN_GRAPH_NONE;

    uint32_t p = rn_graph_add_pass(g, reference ? "lighting all samples" : "lighting",
                                   !ms         ? record_1x
                                   : reference ? record_reference
                                               : record_pixel,
                                   s);
    rn_graph_pass_attach(g, p, d);
    read_inputs(g, d, p, false);
    rn_image_desc hd = {.format = RN_HDR_FORMAT, .rel = RN_SIZE_FULL, .samples = fc->samples};
    d->out = rn_graph_write(g, p, rn_graph_create_image(g, ms ? "hdr 4x" : "hdr", &hd),
                            RN_ACCESS_COLOR_WRITE);
    if (ms) f->pass[reference ? 1 : 0] = p;
    if (ms && !reference) {
        rn_image_desc sd = {
            .format = RN_EDGE_STENCIL_FORMAT, .rel = RN_SIZE_FULL, .samples = fc->samples};
        rn_res st = rn_graph_create_image(g, "pass-1 stencil", &sd);
        d->stencil = rn_graph_write_clear(g, p, st, RN_ACCESS_DEPTH_WRITE,
                                          (VkClearValue){.depthStencil = {0.f, 0}});
        /* the edge list: worst case every pixel is an edge */
        rn_res list = rn_graph_create_buffer(
            g, "edge list", RN_EDGE_LIST_HEADER + 4 * (uint64_t)fc->width * fc->height);
        uint32_t r0 = rn_graph_add_pass(g, "edge list reset", record_list_reset, s);
        rn_graph_pass_attach(g, r0, d);
        list = rn_graph_write(g, r0, list, RN_ACCESS_TRANSFER_DST);
        uint32_t pl = rn_graph_add_pass(g, "edge list", record_list, s);
        rn_graph_pass_attach(g, pl, d);
        rn_graph_read(g, pl, d->stencil, RN_ACCESS_SAMPLED_COMPUTE);
        d->list = rn_graph_write(g, pl, list, RN_ACCESS_STORAGE_RW);
        /* pass 2 */
        uint32_t p2 = rn_graph_add_pass(g, "lighting edges", record_sample, s);
        rn_graph_pass_attach(g, p2, d);
        read_inputs(g, d, p2, true);
        rn_graph_read(g, p2, d->list, RN_ACCESS_INDIRECT_READ);
        rn_graph_read(g, p2, d->list, RN_ACCESS_STORAGE_READ);
        d->out = rn_graph_write(g, p2, d->out, RN_ACCESS_STORAGE_RW);
        f->pass[1] = p2;
    }
    rn_bb_set(fc, RN_BB_HDR, d->out);
    return RN_OK;
}

/* After the fence: what the shaders counted and the statistics queries, summed over sub-frames
 * (zero with msaa off). */
static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    lighting_state *s = state;
    const lighting_frame *f = frame;
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) return RN_OK;
    rn_ctx *ctx = &fc->r->ctx;
    const uint32_t *counted = s->counters.mem.mapped;
    for (uint32_t q = 0; q < 2; q++) {
        fc->out->lighting_shaded[q] += counted[q];
        if (!s->stats || !rn_graph_pass_kept(fc->graph, f->pass[q])) continue;
        uint64_t v[2] = {0, 0}; /* fragment, compute invocations (bit order) */
        RN_VK(ctx, vkGetQueryPoolResults(ctx->device, s->stats, q, 1, sizeof v, v, sizeof v,
                                         VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
        fc->out->lighting_invocations[q] += v[0] + v[1];
    }
    return RN_OK;
}

const rn_pass_desc rn_pass_lighting = {
    .name = "lighting",
    .effects = NC_FX_BIT(NC_FX_MSAA) | NC_FX_BIT(NC_FX_IBL) | NC_FX_BIT(NC_FX_WET),
    .reads = RN_BB_BIT(GB_ALBEDO) | RN_BB_BIT(GB_SPEC) | RN_BB_BIT(GB_NORMAL) | RN_BB_BIT(DEPTH) |
             RN_BB_BIT(SHADOW) | RN_BB_BIT(LIGHT_TILES) | RN_BB_BIT(REFL_PLANAR) |
             RN_BB_BIT(REFL_DYN_SHADOW) | RN_BB_BIT(PROBES) | RN_BB_BIT(PROBE_DATA) |
             RN_BB_BIT(BILLBOARDS) | RN_BB_BIT(REFL_SHADOW),
    .writes = RN_BB_BIT(HDR),
    .frame_size = sizeof(lighting_frame),
    .create = create,
    .device_effects = device_effects,
    .declare = declare,
    .finish = finish,
    .destroy = destroy,
};
