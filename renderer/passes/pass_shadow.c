/* pass_shadow.c — frame step 2: depth-only shadow maps for the harsh lights (spot lamps),
 * one layer of a D32 array per shadowed light, casters culled per light frustum. The array is
 * the renderer's, kept across frames: a frame whose shadowed lights are those it already holds
 * (rn_renderer.c, shadow_key_matches) declares no pass and samples it as it is. */
#include "rn_pass_util.h"
#include "nc_shaders_all.h"

typedef struct shadow_state {
    rn_pipeline pipe;
    rn_frame_ctx *fc;
    rn_res out;
} shadow_state;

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

static void record(void *user, void *cmdp) {
    shadow_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_gpu_scene *sc = &r->scenes[fc->params->scene];
    rn_image *img = rn_graph_vk_image(r, s->out);
    uint32_t layers = img->desc.layers;
    for (uint32_t l = 0; l < layers; l++) {
        VkRenderingAttachmentInfo da = {
            .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
            .imageView = layers > 1 ? img->layer_views[l] : img->view,
            .imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
            .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR,
            .storeOp = VK_ATTACHMENT_STORE_OP_STORE,
            .clearValue = {.depthStencil = {1.f, 0}},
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
                if (rn_aabb_outside(m, mesh->bounds_min, mesh->bounds_max, true)) continue;
                vkCmdDrawIndexed(cmd, mesh->index_count, 1, mesh->first_index, mesh->vertex_offset,
                                 0);
            }
        }
        vkCmdEndRendering(cmd);
    }
}

static void declare(void *state, rn_frame_ctx *fc) {
    shadow_state *s = state;
    s->fc = fc;
    bool on = (fc->effects & NC_FX_BIT(NC_FX_SHADOWS)) && fc->shadow_count > 0;
    if (!on) fc->shadow_count = 0;
    rn_graph *g = fc->graph;
    rn_renderer *r = fc->r;
    fc->shadow_pass = UINT32_MAX;
    rn_res img;
    if (on) {
        /* the renderer's persistent maps: when they already show these lights, nothing to render */
        img = rn_graph_import_image(g, "shadow maps", &r->shadow_cache.desc, &r->shadow_cache,
                                    r->shadow_layout,
                                    VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL);
        if (fc->shadow_cached) {
            s->out = fc->bb.shadow = img;
            return;
        }
    } else {
        /* one small cleared layer for the sampler */
        rn_image_desc d = {.format = RN_SHADOW_FORMAT, .width = 16, .height = 16, .layers = 1};
        img = rn_graph_create_image(g, "shadow maps", &d);
    }
    uint32_t p = rn_graph_add_pass(g, "shadow", record, s);
    if (on) fc->shadow_pass = p;
    s->out = fc->bb.shadow = rn_graph_write(g, p, img, RN_ACCESS_DEPTH_WRITE);
}

static void destroy(rn_renderer *r, void *state) { rn_pass_state_destroy(r, state); }

const rn_pass_desc rn_pass_shadow = {"shadow", create, declare, destroy};
