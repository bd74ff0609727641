/* rn_gpu.h — GPU objects (rn_resources.c, rn_pipeline.c, rn_scene_gpu.c): images, buffers,
 * one-shot commands, pipelines and their push descriptors, the scene's buffers and textures.
 * Private to renderer/. */
#ifndef RN_GPU_H
#define RN_GPU_H

#include "../scene/rn_scene.h"
#include "rn_device.h"
#include "rn_graph.h"

/* ---- GPU resources ---- */

#define RN_IMAGE_MAX_LAYER_VIEWS 8

typedef struct rn_image {
    VkImage image;
    VkImageView view; /* whole image (2D, 2D array for layers > 1) */
    VkImageView layer_views[RN_IMAGE_MAX_LAYER_VIEWS];
    VkImageView depth_view; /* depth-only aspect view of a depth/stencil image */
    VkImageView
        array_view; /* 2D-array view of a sampled single-layer image (shaders that index layers) */
    rn_alloc mem;
    rn_image_desc desc;
    VkImageUsageFlags usage;
    VkImageAspectFlags aspect;
} rn_image;

typedef struct rn_buffer {
    VkBuffer buffer;
    rn_alloc mem;
    VkDeviceSize size;
} rn_buffer;

rn_status rn_image_create(rn_ctx *ctx, const rn_image_desc *d, VkImageUsageFlags usage,
                          const char *name, rn_image *out);
/* An array of cubes: d's layers are their faces (6 a cube, +x -x +y -y +z -z; square), its view a
 * cube array (samplerCubeArray; the device's imageCubeArray feature). */
rn_status rn_image_create_cubes(rn_ctx *ctx, const rn_image_desc *d, VkImageUsageFlags usage,
                                const char *name, rn_image *out);
/* The same as a 3D image `depth` deep (one layer, one level; a 3D view). */
rn_status rn_image_create_3d(rn_ctx *ctx, const rn_image_desc *d, uint32_t depth,
                             VkImageUsageFlags usage, const char *name, rn_image *out);
void rn_image_destroy(rn_ctx *ctx, rn_image *img);
rn_status rn_buffer_create(rn_ctx *ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                           VkMemoryPropertyFlags mem, const char *name, rn_buffer *out);
void rn_buffer_destroy(rn_ctx *ctx, rn_buffer *b);

/* One-shot command buffer: begin, record, submit and wait. */
rn_status rn_cmd_begin_once(rn_ctx *ctx, VkCommandBuffer *cmd);
rn_status rn_cmd_end_once(rn_ctx *ctx, VkCommandBuffer cmd);

void rn_cmd_image_barrier(VkCommandBuffer cmd, const rn_image *img, VkPipelineStageFlags2 src_stage,
                          VkAccessFlags2 src_access, VkImageLayout old_layout,
                          VkPipelineStageFlags2 dst_stage, VkAccessFlags2 dst_access,
                          VkImageLayout new_layout);

/* ---- pipelines ---- */

typedef struct rn_shader_code {
    const uint32_t *code;
    size_t size; /* bytes */
} rn_shader_code;
#define RN_SPV(name) ((rn_shader_code){name, name##_size})

#define RN_MAX_BINDINGS 24

typedef struct rn_binding {
    VkDescriptorType type;
    VkShaderStageFlags stages;
    uint32_t count; /* 0 = 1 */
} rn_binding;

typedef struct rn_pipeline_desc {
    const char *name;
    rn_shader_code vs, fs, gs, tcs, tes, cs;
    /* set 0: push descriptors, bindings 0..n-1 */
    rn_binding bindings[RN_MAX_BINDINGS];
    uint32_t binding_count;
    bool use_scene_set; /* set 1 = the scene's textures and materials */
    uint32_t push_size; /* push-constant bytes (all stages) */
    /* graphics */
    bool vertex_input;   /* rn_vertex stream at binding 0 */
    bool position_only;  /* with vertex_input: only location 0 (position) */
    bool topology_given; /* else a triangle list (POINT_LIST is 0: zero can't mean default) */
    VkPrimitiveTopology topology;
    uint32_t patch_points;
    VkCullModeFlags cull;
    bool depth_test, depth_write;
    VkCompareOp depth_compare; /* 0 = GREATER_OR_EQUAL (reverse Z) */
    bool depth_bias;
    bool depth_clamp;
    bool stencil_test;
    VkStencilOpState stencil; /* front and back */
    VkFormat color_formats[8];
    uint32_t color_count;
    VkFormat depth_format;         /* UNDEFINED = none */
    VkSampleCountFlagBits samples; /* 0 = 1 */
    bool sample_shading;
    enum { RN_BLEND_NONE = 0, RN_BLEND_ADD, RN_BLEND_ALPHA, RN_BLEND_PREMUL } blend;
    uint32_t color_write_mask; /* 0 = RGBA */
    const VkSpecializationInfo *spec;
} rn_pipeline_desc;

typedef struct rn_pipeline {
    VkPipeline pipeline;
    VkPipelineLayout layout;
    VkDescriptorSetLayout set_layout;
    VkPipelineBindPoint bind_point;
} rn_pipeline;

struct rn_renderer;
rn_status rn_pipeline_create(struct rn_renderer *r, const rn_pipeline_desc *d, rn_pipeline *out);
void rn_pipeline_destroy(rn_ctx *ctx, rn_pipeline *p);

/* Push descriptor writes for set 0. */
typedef struct rn_write {
    uint32_t binding;
    VkDescriptorType type;
    VkImageView view;
    VkImageLayout layout;
    VkSampler sampler;
    VkBuffer buffer;
    VkDeviceSize offset, range;
} rn_write;
void rn_push_descriptors(VkCommandBuffer cmd, const rn_pipeline *p, const rn_write *w, uint32_t n);

/* Scene resources on the GPU. */
typedef struct rn_gpu_scene {
    rn_scene cpu;
    rn_buffer vertices, indices, materials;
    rn_image tex_srgb, tex_linear; /* 2D arrays */
    VkDescriptorSetLayout set_layout;
    VkDescriptorPool pool;
    VkDescriptorSet set;
    bool uploaded;
    bool textures_missing; /* rendering with stand-in textures (rn_scene_gpu.c upload_textures) */
    /* the reflection billboards' texture array, the static scene's distance-field volume and the
     * host-visible billboard buffer the CPU refills each frame: made by pass_billboards.c on the
     * scene's first frame, read by the lighting (bindings 15, 16) */
    rn_image billboard_tex, sdf;
    rn_buffer billboard_buf;
    bool billboards_ready;
} rn_gpu_scene;

#endif
