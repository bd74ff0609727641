/* rn_pass_util.h — small helpers shared by the pass files: descriptor writes for the frame
 * uniform block and for sampled images (choosing the view and layout the frame graph uses). */
#ifndef RN_PASS_UTIL_H
#define RN_PASS_UTIL_H

#include <stdlib.h>
#include <string.h>

#include "rn_internal.h"

static inline rn_write rn_write_frame(const rn_frame_ctx *fc) {
    return (rn_write){.binding = 0,
                      .type = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                      .buffer = fc->frame_ubo,
                      .offset = fc->frame_ubo_offset,
                      .range = sizeof(rn_gpu_frame)};
}

static inline rn_write rn_write_sampled(uint32_t binding, const rn_image *img, VkSampler s) {
    bool depth = rn_format_is_depth(img->desc.format);
    return (rn_write){.binding = binding,
                      .type = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                      .view = depth && img->depth_view ? img->depth_view : img->view,
                      .layout = depth ? VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL
                                      : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                      .sampler = s};
}

/* A sampled image bound to a sampler2DArray*: the whole view when it has layers, else its
 * one-layer array view. */
static inline rn_write rn_write_sampled_array(uint32_t binding, const rn_image *img, VkSampler s) {
    rn_write w = rn_write_sampled(binding, img, s);
    if (img->desc.layers <= 1 && img->array_view) w.view = img->array_view;
    return w;
}

static inline rn_write rn_write_storage_image(uint32_t binding, const rn_image *img) {
    return (rn_write){.binding = binding,
                      .type = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                      .view = img->view,
                      .layout = VK_IMAGE_LAYOUT_GENERAL};
}

static inline rn_write rn_write_buffer(uint32_t binding, VkDescriptorType type,
                                       const rn_buffer *b) {
    return (rn_write){
        .binding = binding, .type = type, .buffer = b->buffer, .offset = 0, .range = VK_WHOLE_SIZE};
}

#define RN_B_UBO                                                                                   \
    { VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_ALL, 1 }
#define RN_B_TEX(stage)                                                                            \
    { VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, (stage), 1 }
#define RN_B_SSBO(stage)                                                                           \
    { VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, (stage), 1 }
#define RN_B_STORAGE_IMG(stage)                                                                    \
    { VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, (stage), 1 }

#define RN_GBUF_ALBEDO_FORMAT                                                                      \
    VK_FORMAT_R8G8B8A8_UNORM /* sqrt(albedo): albedo_encode in common.glsl */
#define RN_GBUF_SPEC_FORMAT VK_FORMAT_R8G8B8A8_UNORM
/* two octahedral codes (rn_device.c) */
#define RN_GBUF_NORMAL_FORMAT(r) ((r)->ctx.gbuf_normal_format)
/* MSAA pass 1's stencil is its own image: 1 where it shaded, 0 on edges */
#define RN_DEPTH_FORMAT VK_FORMAT_D32_SFLOAT
#define RN_EDGE_STENCIL_FORMAT VK_FORMAT_S8_UINT
#define RN_HDR_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT
#define RN_LDR_FORMAT VK_FORMAT_R8G8B8A8_UNORM
#define RN_SHADOW_FORMAT VK_FORMAT_D32_SFLOAT

/* Most passes own one pipeline, the first member of their state: allocate the state (size
 * bytes, zeroed), create the pipeline into it, hand it out; on failure nothing is left behind. */
static inline rn_status rn_pass_state_with_pipeline(rn_renderer *r, size_t size,
                                                    const rn_pipeline_desc *d, void **state) {
    rn_pipeline *s = rn_calloc(1, size);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = rn_pipeline_create(r, d, s);
    if (st != RN_OK) {
        free(s);
        return st;
    }
    *state = s;
    return RN_OK;
}

/* The matching destroy (NULL is a no-op). */
static inline void rn_pass_state_destroy(rn_renderer *r, void *state) {
    if (!state) return;
    rn_pipeline_destroy(&r->ctx, state);
    free(state);
}

/* Frustum test of an axis-aligned box against a view-projection (true = certainly outside). */
bool rn_aabb_outside(const rn_mat4 *vp, const float mn[3], const float mx[3], bool test_far);

/* The scene's geometry for the passes that draw its meshes: its vertex and index buffers and,
 * with p (a pipeline with use_scene_set), set 1 = its materials and textures. */
static inline void rn_bind_scene(VkCommandBuffer cmd, const rn_pipeline *p,
                                 const rn_gpu_scene *sc) {
    if (p)
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->layout, 1, 1, &sc->set, 0,
                                NULL);
    VkDeviceSize off = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &sc->vertices.buffer, &off);
    vkCmdBindIndexBuffer(cmd, sc->indices.buffer, 0, VK_INDEX_TYPE_UINT32);
}

/* Draw mesh i of the scene with the push constants the material shaders read: {material, mesh}. */
static inline void rn_draw_mesh(VkCommandBuffer cmd, const rn_pipeline *p, const rn_gpu_scene *sc,
                                uint32_t i) {
    const rn_mesh *mesh = &sc->cpu.meshes[i];
    uint32_t pc[4] = {mesh->material, i, 0, 0};
    vkCmdPushConstants(cmd, p->layout, VK_SHADER_STAGE_ALL, 0, 16, pc);
    vkCmdDrawIndexed(cmd, mesh->index_count, 1, mesh->first_index, mesh->vertex_offset, 0);
}

/* Pipeline d at 1x in out[0] and, where the device renders 4x, at 4x in out[1] (named name4x): the
 * passes that draw at the frame's sample count. On failure neither is left. */
static inline rn_status rn_pipelines_by_samples(rn_renderer *r, rn_pipeline_desc d,
                                                const char *name4x, rn_pipeline out[2]) {
    d.samples = VK_SAMPLE_COUNT_1_BIT;
    rn_status st = rn_pipeline_create(r, &d, &out[0]);
    if (st == RN_OK && (r->ctx.color_samples & VK_SAMPLE_COUNT_4_BIT)) {
        d.name = name4x;
        d.samples = VK_SAMPLE_COUNT_4_BIT;
        if ((st = rn_pipeline_create(r, &d, &out[1])) != RN_OK)
            rn_pipeline_destroy(&r->ctx, &out[0]);
    }
    return st;
}

/* rn_pass_state_with_pipeline for the passes drawing at the frame's sample count: their state
 * (size bytes, zeroed) begins with rn_pipeline pipe[2], filled by rn_pipelines_by_samples. */
static inline rn_status rn_pass_state_by_samples(rn_renderer *r, size_t size, rn_pipeline_desc d,
                                                 const char *name4x, void **state) {
    rn_pipeline *s = rn_calloc(1, size);
    if (!s) return RN_ERR_NO_MEMORY;
    rn_status st = rn_pipelines_by_samples(r, d, name4x, s);
    if (st != RN_OK) {
        free(s);
        return st;
    }
    *state = s;
    return RN_OK;
}

/* The matching destroy (NULL is a no-op). */
static inline void rn_pass_state_by_samples_destroy(rn_renderer *r, void *state) {
    if (!state) return;
    rn_pipeline *pipes = state;
    for (int i = 0; i < 2; i++) rn_pipeline_destroy(&r->ctx, &pipes[i]);
    free(state);
}

/* The pipeline of out[2] (rn_pipelines_by_samples) for the frame's sample count. */
static inline const rn_pipeline *rn_pipeline_for_samples(const rn_frame_ctx *fc,
                                                         const rn_pipeline pipes[2]) {
    return &pipes[fc->samples == VK_SAMPLE_COUNT_4_BIT ? 1 : 0];
}

/* The pipeline state the passes drawing the scene's meshes share (gbuffer.vert, scene set, depth
 * test; pass_gbuffer.c). */
rn_pipeline_desc rn_mesh_pipeline_desc(const char *name, rn_shader_code fs);

enum { RN_MAX_DRAWS = 1024 };
/* The meshes the G-buffer draws this frame, front to back, each at the level of detail its
 * distance needs (rn_lod_select; pass_gbuffer.c); emissive_only: just those with emissive
 * materials, for pass_emissive.c. Returns how many were written to order. */
uint32_t rn_visible_meshes(const rn_frame_ctx *fc, const rn_gpu_scene *sc, bool emissive_only,
                           uint32_t order[RN_MAX_DRAWS]);

/* The camera mirrored about the ground plane y = 0: view_proj times diag(1, -1, 1, 1)
 * (pass_planar.c's reflection, pass_dyn_refl_shadow.c's occluders). */
static inline rn_mat4 rn_mirror_view_proj(const rn_camera *cam) {
    rn_mat4 m = rn_m4_identity();
    m.m[5] = -1.f;
    return rn_m4_mul(cam->view_proj, m);
}

/* An image a pass keeps from frame to frame and rewrites only when what it shows changes (the
 * planar reflection, the dynamic reflection shadows, the billboard reflections). The pass keeps
 * its own key struct beside it, zeroed before filling and compared bytewise (padding too). */
typedef struct rn_kept {
    VkImageLayout layout; /* the image's layout between frames (UNDEFINED: never written) */
    bool valid;           /* it shows the frame of the pass's kept key */
} rn_kept;

/* One sub-frame's use of it: the graph pass that rewrites it (RN_GRAPH_NONE: none) and the
 * validity before that pass was declared. */
typedef struct rn_kept_frame {
    uint32_t pass;
    bool valid_before;
} rn_kept_frame;

/* Whether the kept image shows the frame of key (n bytes; kept_key: the one it was made for). */
static inline bool rn_kept_shows(const rn_kept *k, const void *kept_key, const void *key,
                                 size_t n) {
    return k->valid && !memcmp(kept_key, key, n);
}

/* Declared: graph pass `pass` rewrites the image this sub-frame, so until it has run the image
 * shows no key (valid again in rn_kept_finish). */
static inline void rn_kept_rewrite(rn_kept *k, rn_kept_frame *f, uint32_t pass) {
    f->pass = pass;
    f->valid_before = k->valid;
    k->valid = false;
}

/* After the sub-frame: true when its rewrite ran, the image left sampleable (the graph's export
 * layout) and showing key, copied into kept_key; a rewrite the graph culled (nobody read the
 * image) left it, and its validity, as they were. False too when there was no rewrite. */
static inline bool rn_kept_finish(rn_kept *k, const rn_kept_frame *f, const rn_graph *g,
                                  void *kept_key, const void *key, size_t n) {
    if (f->pass == RN_GRAPH_NONE) return false;
    if (!rn_graph_pass_kept(g, f->pass)) {
        k->valid = f->valid_before;
        return false;
    }
    k->layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    k->valid = true;
    memcpy(kept_key, key, n);
    return true;
}

/* The image is gone (or about to be remade): nothing kept. */
static inline void rn_kept_drop(rn_kept *k) {
    k->valid = false;
    k->layout = VK_IMAGE_LAYOUT_UNDEFINED;
}

#endif
