/* pass_gbuffer.c — frame step 3: the G-buffer in Samaritan's fat layout (albedo + SSS mask,
 * specular colour + power, diffuse and specular normals) and depth, at the frame's sample count
 * (4 with msaa, else 1). Emissive radiance is added after lighting (pass_emissive.c). Also the
 * visible meshes in draw order, which that pass shares. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct gbuffer_state {
    rn_pipeline pipe[2]; /* by sample count: [0] = 1x, [1] = 4x */
    VkQueryPool stats;   /* one pipeline-statistics query: fragment-shader invocations */
} gbuffer_state;

typedef struct gbuffer_frame {
    uint32_t pass; /* this sub-frame's G-buffer pass, else RN_GRAPH_NONE */
} gbuffer_frame;

typedef struct gbuffer_data {
    rn_res out[4];
} gbuffer_data;

/* What the passes drawing the scene's meshes through gbuffer.vert share (the G-buffer and the
 * emissive forward pass): the frame UBO, the scene set, {material, mesh} push constants, the mesh
 * vertex stream, back faces culled (every mesh is closed or seen from its front), the depth test
 * against RN_DEPTH_FORMAT. */
rn_pipeline_desc rn_mesh_pipeline_desc(const char *name, rn_shader_code fs) {
    return (rn_pipeline_desc){
        .name = name,
        .vs = RN_SPV(spv_gbuffer_vert),
        .fs = fs,
        .bindings = {RN_B_UBO},
        .binding_count = 1,
        .use_scene_set = true,
        .push_size = 16,
        .vertex_input = true,
        .cull = VK_CULL_MODE_BACK_BIT,
        .depth_test = true,
        .depth_compare = VK_COMPARE_OP_GREATER_OR_EQUAL,
        .depth_format = RN_DEPTH_FORMAT,
    };
}

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = rn_mesh_pipeline_desc("gbuffer", RN_SPV(spv_gbuffer_frag));
    d.depth_write = true;
    d.color_formats[0] = RN_GBUF_ALBEDO_FORMAT;
    d.color_formats[1] = RN_GBUF_SPEC_FORMAT;
    d.color_formats[2] = RN_GBUF_NORMAL_FORMAT(r);
    d.color_count = 3;
    RN_TRY(rn_pass_state_by_samples(r, sizeof(gbuffer_state), d, "gbuffer 4x", state));
    /* the fragments shaded: what the G-buffer costs on a rasteriser that shades every one it
     * rasterises (llvmpipe at 4x) */
    gbuffer_state *s = *state;
    VkPhysicalDeviceFeatures feats;
    vkGetPhysicalDeviceFeatures(r->ctx.phys, &feats);
    if (feats.pipelineStatisticsQuery) {
        VkQueryPoolCreateInfo qi = {
            .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
            .queryType = VK_QUERY_TYPE_PIPELINE_STATISTICS,
            .queryCount = 1,
            .pipelineStatistics = VK_QUERY_PIPELINE_STATISTIC_FRAGMENT_SHADER_INVOCATIONS_BIT,
        };
        if (vkCreateQueryPool(r->ctx.device, &qi, NULL, &s->stats) != VK_SUCCESS)
            s->stats = VK_NULL_HANDLE; /* the count stays 0: nothing else needs it */
        else RN_NAME(&r->ctx, VK_OBJECT_TYPE_QUERY_POOL, s->stats, "gbuffer statistics");
    }
    return RN_OK;
}

/* A mesh whose bounds span less than this many pixels at their nearest point is not drawn: at
 * 4x MSAA it could cover a sample or two at most, below what the goldens can see. */
#define RN_CULL_MIN_PX 0.5f

/* The meshes the G-buffer draws (or only its emissive ones), front to back by the nearest point
 * of their bounds, so early depth testing rejects hidden fragments (the software rasteriser
 * pays for every shaded fragment); ties by index. Outside the view frustum, or smaller than
 * RN_CULL_MIN_PX, they are left out (unless rn_renderer_set_mesh_cull turned culling off). Each
 * at the level of detail that distance needs (rn_lod_select; lod_child meshes are only drawn
 * in their parent's place). After-DoF materials (lens flares) are pass_after_dof.c's. */
uint32_t rn_visible_meshes(const rn_frame_ctx *fc, const rn_gpu_scene *sc, bool emissive_only,
                           uint32_t order[RN_MAX_DRAWS]) {
    float dist[RN_MAX_DRAWS];
    uint32_t n = 0;
    /* pixels one metre spans at 1 m (vertical), for the level of detail */
    const float px_per_m_at_1m = 0.5f * fabsf(fc->cam.proj.m[5]) * (float)fc->height;
    for (uint32_t i = 0; i < sc->cpu.mesh_count && n < RN_MAX_DRAWS; i++) {
        const rn_mesh *mesh = &sc->cpu.meshes[i];
        if (!mesh->index_count || mesh->shadow_only || mesh->lod_child) continue;
        uint32_t flags = sc->cpu.materials[mesh->material].flags;
        if (flags & RN_MAT_AFTER_DOF) continue;
        if (emissive_only && !(flags & RN_MAT_EMISSIVE)) continue;
        bool cull = !fc->r->mesh_cull_off;
        if (cull && rn_aabb_outside(&fc->cam.view_proj, mesh->bounds_min, mesh->bounds_max, false))
            continue;
        float d2 = 0, diag2 = 0;
        const float cp[3] = {fc->cam.pos.x, fc->cam.pos.y, fc->cam.pos.z};
        for (int k = 0; k < 3; k++) {
            float v = cp[k] < mesh->bounds_min[k]   ? mesh->bounds_min[k] - cp[k]
                      : cp[k] > mesh->bounds_max[k] ? cp[k] - mesh->bounds_max[k]
                                                    : 0.f;
            d2 += v * v;
            float e = mesh->bounds_max[k] - mesh->bounds_min[k];
            diag2 += e * e;
        }
        /* the bounds' diagonal at their nearest point: never smaller than what is drawn */
        if (cull && d2 > 0.f && sqrtf(diag2) * px_per_m_at_1m < RN_CULL_MIN_PX * sqrtf(d2))
            continue;
        uint32_t j = n++;
        while (j > 0 && dist[j - 1] > d2) { /* stable: equal distances keep index order */
            dist[j] = dist[j - 1];
            order[j] = order[j - 1];
            j--;
        }
        dist[j] = d2;
        order[j] = fc->r->lod_off ? i : rn_lod_select(&sc->cpu, i, px_per_m_at_1m, sqrtf(d2));
    }
    return n;
}

/* Whether every triangle of cluster c faces away from eye e (the pipeline culls back faces):
 * meshoptimizer's cone test, conservative for perspective views. */
static bool cluster_backfacing(const rn_cluster *c, rn_vec3 e) {
    float d[3] = {c->cone_apex[0] - e.x, c->cone_apex[1] - e.y, c->cone_apex[2] - e.z};
    float len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0.f)) return false;
    float dot = d[0] * c->cone_axis[0] + d[1] * c->cone_axis[1] + d[2] * c->cone_axis[2];
    return dot >= c->cone_cutoff * len;
}

/* Mesh i with its clusters culled against the view (outside the frustum, or facing away), the
 * visible ones that follow each other in the index buffer in one draw. Returns the draws made
 * and adds the triangles drawn to *tris. */
static uint32_t draw_mesh_culled(const rn_record_ctx *rc, const rn_pipeline *p,
                                 const rn_gpu_scene *sc, uint32_t i, uint64_t *tris) {
    const rn_frame_ctx *fc = rc->fc;
    const rn_mesh *mesh = &sc->cpu.meshes[i];
    if (!mesh->cluster_count || fc->r->mesh_cull_off) {
        rn_draw_mesh(rc->cmd, p, sc, i);
        *tris += mesh->index_count / 3;
        return 1;
    }
    uint32_t pc[4] = {mesh->material, i, 0, 0};
    vkCmdPushConstants(rc->cmd, p->layout, VK_SHADER_STAGE_ALL, 0, 16, pc);
    uint32_t draws = 0, first = 0, count = 0;
    for (uint32_t c = 0; c <= mesh->cluster_count; c++) {
        const rn_cluster *cl =
            c < mesh->cluster_count ? &sc->cpu.clusters[mesh->cluster_first + c] : NULL;
        bool keep = cl && !cluster_backfacing(cl, fc->cam.pos) &&
                    !rn_aabb_outside(&fc->cam.view_proj, cl->bounds_min, cl->bounds_max, false);
        if (keep && count && first + count == cl->first_index) {
            count += cl->index_count;
            continue;
        }
        if (count) {
            vkCmdDrawIndexed(rc->cmd, count, 1, first, mesh->vertex_offset, 0);
            *tris += count / 3;
            draws++;
        }
        first = keep ? cl->first_index : 0;
        count = keep ? cl->index_count : 0;
    }
    return draws;
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    gbuffer_state *s = state;
    const gbuffer_data *gd = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_gpu_scene *sc = &r->scenes[fc->params->scene];
    if (s->stats) vkCmdResetQueryPool(cmd, s->stats, 0, 1);
    rn_begin_rendering(rc, gd->out, 3, gd->out[3], fc->width, fc->height);
    if (s->stats) vkCmdBeginQuery(cmd, s->stats, 0, 0);
    const rn_pipeline *p = rn_pipeline_for_samples(fc, s->pipe);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->pipeline);
    rn_write w[1] = {rn_write_frame(fc)};
    rn_push_descriptors(cmd, p, w, 1);
    rn_bind_scene(cmd, p, sc);
    uint32_t order[RN_MAX_DRAWS];
    uint32_t n = rn_visible_meshes(fc, sc, false, order);
    uint32_t draws = 0;
    uint64_t tris = 0;
    for (uint32_t k = 0; k < n; k++) draws += draw_mesh_culled(rc, p, sc, order[k], &tris);
    fc->out->gbuffer_meshes += n;
    fc->out->gbuffer_draws += draws;
    fc->out->gbuffer_triangles += tris;
    if (s->stats) vkCmdEndQuery(cmd, s->stats, 0);
    vkCmdEndRendering(cmd);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    gbuffer_frame *f = frame;
    rn_graph *g = fc->graph;
    rn_image_desc id = {.rel = RN_SIZE_FULL, .samples = fc->samples};
    const VkFormat fmts[4] = {RN_GBUF_ALBEDO_FORMAT, RN_GBUF_SPEC_FORMAT,
                              RN_GBUF_NORMAL_FORMAT(fc->r), RN_DEPTH_FORMAT};
    static const char *const names[4] = {"gbuffer albedo", "gbuffer specular", "gbuffer normals",
                                         "depth"};
    static const rn_bb_slot slots[4] = {RN_BB_GB_ALBEDO, RN_BB_GB_SPEC, RN_BB_GB_NORMAL,
                                        RN_BB_DEPTH};
    uint32_t p = rn_graph_add_pass(g, "gbuffer", record, state);
    f->pass = p;
    gbuffer_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    /* At 4x the colour targets are not cleared (only depth): every reader of a sample that no
     * surface covered (depth 0) ignores its colour — lighting shades the sky there, and the
     * 1x resolve and the edges view write zero — and clearing three 4x targets cost ~3 ms at
     * 1280x720. At 1x the debug views and the EXR layers read the targets themselves. */
    bool ms = fc->samples != VK_SAMPLE_COUNT_1_BIT;
    for (int i = 0; i < 4; i++) {
        id.format = fmts[i];
        rn_res res = rn_graph_create_image(g, names[i], &id);
        if (i == 3)
            d->out[i] = rn_graph_write_clear(g, p, res, RN_ACCESS_DEPTH_WRITE,
                                             (VkClearValue){.depthStencil = {0.f, 0}});
        else if (!ms)
            d->out[i] = rn_graph_write_clear(g, p, res, RN_ACCESS_COLOR_WRITE, (VkClearValue){0});
        else d->out[i] = rn_graph_write(g, p, res, RN_ACCESS_COLOR_WRITE);
        rn_bb_set(fc, slots[i], d->out[i]);
    }
    /* single-sampled: the G-buffer itself is what readback and the 1x passes use (at 4x the
     * gbuffer resolve and the light cull provide them) */
    if (fc->samples == VK_SAMPLE_COUNT_1_BIT) {
        rn_bb_set(fc, RN_BB_DEPTH_RESOLVED, d->out[3]);
        rn_bb_set(fc, RN_BB_NORMAL_RESOLVED, d->out[2]);
        rn_bb_set(fc, RN_BB_ALBEDO_RESOLVED, d->out[0]);
    }
    return RN_OK;
}

/* The sub-frame's fragment-shader invocations into rn_frame (summed over sub-frames). */
static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    gbuffer_state *s = state;
    const gbuffer_frame *f = frame;
    if (!s->stats || f->pass == RN_GRAPH_NONE || !rn_graph_pass_kept(fc->graph, f->pass))
        return RN_OK;
    uint64_t v = 0;
    RN_VK(&fc->r->ctx,
          vkGetQueryPoolResults(fc->r->ctx.device, s->stats, 0, 1, sizeof v, &v, sizeof v,
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    fc->out->gbuffer_invocations += v;
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) {
    gbuffer_state *s = state;
    if (s && s->stats) vkDestroyQueryPool(r->ctx.device, s->stats, NULL);
    rn_pass_state_by_samples_destroy(r, state);
}

const rn_pass_desc rn_pass_gbuffer = {
    .name = "gbuffer",
    .writes = RN_BB_BIT(GB_ALBEDO) | RN_BB_BIT(GB_SPEC) | RN_BB_BIT(GB_NORMAL) | RN_BB_BIT(DEPTH) |
              RN_BB_BIT(DEPTH_RESOLVED) | RN_BB_BIT(NORMAL_RESOLVED) | RN_BB_BIT(ALBEDO_RESOLVED),
    .frame_size = sizeof(gbuffer_frame),
    .create = create,
    .declare = declare,
    .finish = finish,
    .destroy = destroy,
};
