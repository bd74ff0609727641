/* pass_shadow.c — frame step 2: depth-only shadow maps for the harsh lights (spot lamps),
 * one layer of a D32 array per shadowed light, casters culled per light frustum. Its prepare
 * picks the shadowed lights (the frame uniforms carry their layers and matrices). The array is
 * this pass's, kept across frames: a frame whose shadowed lights are those it already holds
 * declares no pass and samples it as it is. */
#include "rn_pass_util.h"
#include <math.h>
#include <string.h>

#include "nc_shaders_all.h"

#define SHADOW_SIZE 1024

typedef struct shadow_state {
    rn_pipeline pipe;
    /* Shadow maps kept across frames: they depend on the scene, its (static) casters and the
     * shadowed lights, not on the camera, so a frame whose shadowed lights are the cached
     * ones' renders none (nothing in the scenes moves with time; anything that does must
     * clear valid). */
    rn_image cache;
    VkImageLayout layout;
    bool valid;
    uint32_t scene, key_count, key[RN_MAX_SHADOWS];
} shadow_state;

typedef struct shadow_frame {
    bool on;           /* shadows asked for and some light casts them */
    bool cached;       /* the cache already holds this frame's maps */
    uint32_t pass;     /* the graph pass rendering them this sub-frame, else RN_GRAPH_NONE */
    bool valid_before; /* the cache's validity before that pass was declared */
} shadow_frame;

typedef struct shadow_data {
    rn_res out;
} shadow_data;

static rn_status create(rn_renderer *r, void **state) {
    rn_pipeline_desc d = {
        .name = "shadow",
        .vs = RN_SPV(spv_shadow_vert),
        .push_size = 64,
        .vertex_input = true,
        .position_only = true,
        .cull = VK_CULL_MODE_NONE,
        .depth_test = true,
        .depth_write = true,
        .depth_compare = VK_COMPARE_OP_LESS_OR_EQUAL,
        .depth_bias = true,
        .depth_clamp = true,
        .depth_format = RN_SHADOW_FORMAT,
    };
    return rn_pass_state_with_pipeline(r, sizeof(shadow_state), &d, state);
}

/* One caster into the shadow view m, culled against that view's frustum (the far plane too: the
 * light's range) per mesh and per cluster, the visible clusters that follow each other in one
 * draw; no facing test, since shadows draw both faces. Adds the triangles drawn to *tris. */
static void draw_caster(VkCommandBuffer cmd, bool cull_off, const rn_mat4 *m, const rn_scene *s,
                        const rn_mesh *mesh, uint64_t *tris) {
    if (!cull_off && rn_aabb_outside(m, mesh->bounds_min, mesh->bounds_max, true)) return;
    if (!mesh->cluster_count || cull_off) {
        vkCmdDrawIndexed(cmd, mesh->index_count, 1, mesh->first_index, mesh->vertex_offset, 0);
        *tris += mesh->index_count / 3;
        return;
    }
    uint32_t first = 0, count = 0;
    for (uint32_t c = 0; c <= mesh->cluster_count; c++) {
        const rn_cluster *cl =
            c < mesh->cluster_count ? &s->clusters[mesh->cluster_first + c] : NULL;
        bool keep = cl && !rn_aabb_outside(m, cl->bounds_min, cl->bounds_max, true);
        if (keep && count && first + count == cl->first_index) {
            count += cl->index_count;
            continue;
        }
        if (count) {
            vkCmdDrawIndexed(cmd, count, 1, first, mesh->vertex_offset, 0);
            *tris += count / 3;
        }
        first = keep ? cl->first_index : 0;
        count = keep ? cl->index_count : 0;
    }
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    shadow_state *s = state;
    const shadow_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_gpu_scene *sc = &r->scenes[fc->params->scene];
    rn_image *img = rn_graph_vk_image(r, d->out);
    uint32_t layers = img->desc.layers;
    rn_graph_attachment ops = rn_attachment_ops(rc, d->out); /* clear to 1, store */
    for (uint32_t l = 0; l < layers; l++) {
        VkRenderingAttachmentInfo da = {
            .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
            .imageView = layers > 1 ? img->layer_views[l] : img->view,
            .imageLayout = ops.layout,
            .loadOp = ops.load,
            .storeOp = ops.store,
            .clearValue = ops.clear,
        };
        VkRenderingInfo ri = {
            .sType = VK_STRUCTURE_TYPE_RENDERING_INFO,
            .renderArea = {{0, 0}, {img->desc.width, img->desc.height}},
            .layerCount = 1,
            .pDepthAttachment = &da,
        };
        vkCmdBeginRendering(cmd, &ri);
        if (l < fc->shadow_count) {
            rn_set_viewport(cmd, 0, 0, (float)img->desc.width, (float)img->desc.height);
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->pipe.pipeline);
            vkCmdSetDepthBias(cmd, 1.25f, 0.f, 1.75f);
            rn_bind_scene(cmd, NULL, sc); /* position only: no materials */
            const rn_mat4 *m = &fc->shadow_mats[l];
            vkCmdPushConstants(cmd, s->pipe.layout, VK_SHADER_STAGE_ALL, 0, 64, m->m);
            for (uint32_t i = 0; i < sc->cpu.mesh_count; i++) {
                const rn_mesh *mesh = &sc->cpu.meshes[i];
                if (!mesh->cast_shadow || !mesh->index_count) continue;
                if (sc->cpu.materials[mesh->material].flags & RN_MAT_AFTER_DOF)
                    continue; /* flares */
                draw_caster(cmd, r->mesh_cull_off, m, &sc->cpu, mesh, &fc->out->shadow_triangles);
            }
        }
        vkCmdEndRendering(cmd);
    }
}

/* Spot-light shadow frustum: a perspective wide enough for the outer cone. */
static rn_mat4 spot_shadow_matrix(const rn_light *L) {
    rn_vec3 pos = rn_v3(L->pos[0], L->pos[1], L->pos[2]);
    rn_vec3 dir = rn_v3_norm(rn_v3(L->dir[0], L->dir[1], L->dir[2]));
    rn_vec3 up = fabsf(dir.y) > 0.9f ? rn_v3(0, 0, 1) : rn_v3(0, 1, 0);
    rn_mat4 view = rn_m4_look_at(pos, rn_v3_add(pos, dir), up);
    float fov = fminf(2.f * L->outer_deg + 4.f, 170.f) * (float)M_PI / 180.f;
    float range = L->range_m > 0 ? L->range_m : 30.f;
    rn_mat4 proj = rn_m4_perspective(fov, 1.f, 0.1f, range);
    return rn_m4_mul(proj, view);
}

/* The persistent shadow array for `layers` shadowed lights (recreated, and invalid, when the
 * count changes). */
static rn_status ensure_cache(rn_renderer *r, shadow_state *s, uint32_t layers) {
    if (s->cache.image && s->cache.desc.layers == layers) return RN_OK;
    rn_image_destroy(&r->ctx, &s->cache);
    s->valid = false;
    s->layout = VK_IMAGE_LAYOUT_UNDEFINED;
    rn_image_desc d = {
        .format = RN_SHADOW_FORMAT, .width = SHADOW_SIZE, .height = SHADOW_SIZE, .layers = layers};
    return rn_image_create(&r->ctx, &d,
                           VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                           "shadow maps (cached)", &s->cache);
}

static bool key_matches(const shadow_state *s, const rn_frame_ctx *fc) {
    if (!s->valid || s->scene != (uint32_t)fc->params->scene || s->key_count != fc->shadow_count)
        return false;
    return !memcmp(s->key, fc->shadow_light, fc->shadow_count * sizeof fc->shadow_light[0]);
}

/* The shadowed lights: spot lamps that cast and light the view, up to RN_MAX_SHADOWS (a light
 * that reaches it only by its reflection in wet surfaces gets none). */
static rn_status prepare(void *state, void *frame, rn_frame_ctx *fc) {
    shadow_state *s = state;
    shadow_frame *f = frame;
    const rn_scene *sc = &fc->r->scenes[fc->params->scene].cpu;
    fc->shadow_count = 0;
    if (!(fc->effects & NC_FX_BIT(NC_FX_SHADOWS))) return RN_OK;
    for (uint32_t li = 0; li < fc->light_lit && fc->shadow_count < RN_MAX_SHADOWS; li++) {
        uint32_t i = fc->light_list[li];
        const rn_light *L = &sc->lights[i];
        if (!L->cast_shadow || L->type != RN_LIGHT_SPOT) continue;
        fc->shadow_light[fc->shadow_count] = i;
        fc->shadow_mats[fc->shadow_count] = spot_shadow_matrix(L);
        fc->shadow_count++;
    }
    f->on = fc->shadow_count > 0;
    if (!f->on) return RN_OK;
    RN_TRY(ensure_cache(fc->r, s, fc->shadow_count));
    f->cached = key_matches(s, fc);
    return RN_OK;
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    shadow_state *s = state;
    shadow_frame *f = frame;
    rn_graph *g = fc->graph;
    f->pass = RN_GRAPH_NONE;
    rn_res img;
    if (f->on) {
        /* the persistent maps: when they already show these lights, nothing to render */
        img = rn_graph_import_image(g, "shadow maps", &s->cache.desc, &s->cache, s->layout,
                                    VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL);
        if (f->cached) {
            rn_bb_set(fc, RN_BB_SHADOW, img);
            return RN_OK;
        }
    } else {
        /* one small cleared layer for the sampler */
        rn_image_desc d = {.format = RN_SHADOW_FORMAT, .width = 16, .height = 16, .layers = 1};
        img = rn_graph_create_image(g, "shadow maps", &d);
    }
    uint32_t p = rn_graph_add_pass(g, "shadow", record, s);
    shadow_data *d = rn_graph_pass_data(g, p, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->out = rn_graph_write_clear(g, p, img, RN_ACCESS_DEPTH_WRITE,
                                  (VkClearValue){.depthStencil = {1.f, 0}});
    rn_bb_set(fc, RN_BB_SHADOW, d->out);
    if (f->on) {
        /* maps being rendered over are no longer the old lights' (valid again in finish) */
        f->pass = p;
        f->valid_before = s->valid;
        s->valid = false;
    }
    return RN_OK;
}

static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    shadow_state *s = state;
    shadow_frame *f = frame;
    if (f->pass == RN_GRAPH_NONE) return RN_OK;
    if (!rn_graph_pass_kept(fc->graph, f->pass)) {
        s->valid = f->valid_before; /* culled: the maps were not touched */
        return RN_OK;
    }
    /* rendered (and left sampleable) this sub-frame: the next frames with these lights reuse
     * them */
    s->layout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    s->valid = true;
    s->scene = (uint32_t)fc->params->scene;
    s->key_count = fc->shadow_count;
    memcpy(s->key, fc->shadow_light, fc->shadow_count * sizeof fc->shadow_light[0]);
    f->cached = true;
    return RN_OK;
}

static void drop_caches(rn_renderer *r, void *state) {
    shadow_state *s = state;
    rn_image_destroy(&r->ctx, &s->cache);
    s->valid = false;
    s->layout = VK_IMAGE_LAYOUT_UNDEFINED;
}

static void destroy(rn_renderer *r, void *state) {
    shadow_state *s = state;
    if (!s) return;
    drop_caches(r, s);
    rn_pass_state_destroy(r, state);
}

const rn_pass_desc rn_pass_shadow = {
    .name = "shadow",
    .effects = NC_FX_BIT(NC_FX_SHADOWS),
    .writes = RN_BB_BIT(SHADOW),
    .frame_size = sizeof(shadow_frame),
    .create = create,
    .prepare = prepare,
    .declare = declare,
    .finish = finish,
    .drop_caches = drop_caches,
    .destroy = destroy,
};
