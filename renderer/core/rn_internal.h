/* rn_internal.h — the renderer's private header (one per module, SQLite style): the device
 * context, memory sub-allocator, GPU resources, pipelines, the Vulkan check macro, logging, and
 * the per-frame context passes see. Nothing outside renderer/ includes this. */
#ifndef RN_INTERNAL_H
#define RN_INTERNAL_H

#include "gpu_shared.h"
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <time.h>
#include <volk.h>

#include "../rn.h"
#include "../rn_check.h"
#include "../rn_fault.h"
#include "../scene/rn_scene.h"
#include "rn_graph.h"
#include "rn_math.h"

/* Monotonic wall clock in milliseconds (CPU-side timings of a frame). */
static inline double rn_now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* ---- logging ---- */

typedef struct rn_log {
    rn_log_fn fn;
    void *user;
} rn_log;

void rn_logf(const rn_log *log, rn_log_level level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

const char *rn_vk_result_str(VkResult r);

/* Log the failing call with file, line and VkResult, mark device loss (sticky), and return
 * RN_ERR_VULKAN / RN_ERR_DEVICE_LOST from the enclosing function. Never asserts. */
#define RN_VK(ctx, call)                                                                           \
    do {                                                                                           \
        VkResult rn_vk_r_ = (call);                                                                \
        if (rn_vk_r_ != VK_SUCCESS) return rn_vk_fail((ctx), rn_vk_r_, #call, __FILE__, __LINE__); \
    } while (0)
/* Same, but jumps to `fail` after setting `st` (for constructors with goto unwinding). */
#define RN_VK_GOTO(ctx, call, st)                                                                  \
    do {                                                                                           \
        VkResult rn_vk_r_ = (call);                                                                \
        if (rn_vk_r_ != VK_SUCCESS) {                                                              \
            (st) = rn_vk_fail((ctx), rn_vk_r_, #call, __FILE__, __LINE__);                         \
            goto fail;                                                                             \
        }                                                                                          \
    } while (0)
/* A Vulkan object creation or memory allocation the fault injection (rn_fault.h) may fail. */
#define RN_FAULT_VK(call) (rn_fault_hit(RN_FAULT_VULKAN) ? VK_ERROR_OUT_OF_DEVICE_MEMORY : (call))
#define RN_TRY(expr)                                                                               \
    do {                                                                                           \
        rn_status rn_try_s_ = (expr);                                                              \
        if (rn_try_s_ != RN_OK) return rn_try_s_;                                                  \
    } while (0)

/* ---- device memory sub-allocation ---- */

#define RN_MEM_BLOCK_SIZE (64ull << 20)
#define RN_MEM_MAX_BLOCKS 64
#define RN_MEM_MAX_FREE 256

typedef struct rn_mem_block {
    VkDeviceMemory memory;
    VkDeviceSize size;
    uint32_t type_index;
    void *mapped; /* persistently mapped when host-visible */
    uint32_t free_count;
    struct {
        VkDeviceSize offset, size;
    } free[RN_MEM_MAX_FREE];
    uint32_t live; /* allocations in this block */
} rn_mem_block;

typedef struct rn_alloc {
    uint32_t block; /* UINT32_MAX = none */
    VkDeviceSize offset, size;
    void *mapped; /* host pointer when the memory is mapped */
} rn_alloc;

typedef struct rn_allocator {
    rn_mem_block blocks[RN_MEM_MAX_BLOCKS];
    uint32_t block_count;
    VkDeviceSize bytes_live, bytes_reserved;
} rn_allocator;

/* ---- the device context ---- */

typedef struct rn_ctx {
    rn_log log;
    VkInstance instance;
    VkDebugUtilsMessengerEXT messenger;
    bool debug_utils;
    VkPhysicalDevice phys;
    VkPhysicalDeviceProperties props;
    VkPhysicalDeviceMemoryProperties mem_props;
    VkDevice device;
    VkQueue queue;
    uint32_t queue_family;
    VkCommandPool cmd_pool;
    VkFence fence;
    char device_name[256];
    bool device_lost; /* sticky */
    bool device_hung; /* device_lost because a fence wait timed out (rn_wait_fence) */
    uint64_t fence_timeout_ns;
    uint32_t validation_errors;
    uint32_t validation_warnings;
    rn_allocator alloc;
    VkSampleCountFlags color_samples; /* supported colour sample counts */
    VkFormat gbuf_normal_format; /* G-buffer normals: RGBA16 SNORM where the device renders to it,
                                    else RGBA16F */
} rn_ctx;

rn_status rn_vk_fail(rn_ctx *ctx, VkResult r, const char *call, const char *file, int line);

/* Wait for ctx->fence, at most ctx->fence_timeout_ns: a timeout means a hung device, which is
 * marked lost (sticky) and answers RN_ERR_DEVICE_LOST, so no thread waits on it forever. */
rn_status rn_wait_fence(rn_ctx *ctx);
/* vkDeviceWaitIdle before destruction, skipped on a hung device (it would never return). */
void rn_device_idle(rn_ctx *ctx);

rn_status rn_ctx_create(rn_ctx *ctx, const rn_renderer_desc *desc);
void rn_ctx_destroy(rn_ctx *ctx);
/* Name a Vulkan object for debuggers and validation messages (no-op without debug utils). */
void rn_name(rn_ctx *ctx, VkObjectType type, uint64_t handle, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
#define RN_NAME(ctx, type, h, ...) rn_name((ctx), (type), (uint64_t)(uintptr_t)(h), __VA_ARGS__)

rn_status rn_mem_alloc(rn_ctx *ctx, const VkMemoryRequirements *req, VkMemoryPropertyFlags want,
                       rn_alloc *out);
void rn_mem_free(rn_ctx *ctx, rn_alloc *a);
void rn_allocator_destroy(rn_ctx *ctx);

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

#define RN_MAX_BINDINGS 16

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

/* ---- per-frame data ---- */

#define RN_MAX_LIGHTS 16
#define RN_MAX_SHADOWS 8
/* The MSAA edge list: layout in gpu_shared.h */
#define RN_EDGE_WINDOW                                                                             \
    ((uint32_t)NC_EDGE_WINDOW_GROUPS * NC_EDGE_GROUP_PIXELS) /* pixels per window */
#define RN_EDGE_LIST_HEADER (16 + 16 * NC_EDGE_WINDOWS)

/* std140 mirror of shaders/common.glsl `Frame`. Keep the two in sync. */
typedef struct rn_gpu_light {
    float pos_radius[4];  /* xyz position, w source radius */
    float dir_type[4];    /* xyz direction (spot), w type (0 spot, 1 point) */
    float color[4];       /* rgb = colour * intensity (cd), w = range */
    float cone[4];        /* cos outer, cos inner, shadow layer (-1 none), unused */
    float shadow_mat[16]; /* world -> shadow clip (column-major) */
} rn_gpu_light;

typedef struct rn_gpu_frame {
    float view[16], proj[16], view_proj[16], inv_view_proj[16];
    float cam_pos[4];    /* xyz, w = time */
    float resolution[4]; /* w, h, 1/w, 1/h */
    float jitter[4];     /* xy pixel jitter, z frame index, w accumulate count */
    float exposure[4];   /* x exposure scale, y ev100, z auto (1/0), w tonemap on */
    float sky_zenith[4], sky_horizon[4], ambient[4];
    float lens[4];     /* focus m, fstop, focal mm, coc px per (mm) */
    uint32_t flags[4]; /* x effects mask, y view, z light count, w seed */
    float near_far[4]; /* near, shadow bias, unused, unused */
    float cam_axis[4]; /* xyz the camera's forward direction (world), w unused */
    rn_gpu_light lights[RN_MAX_LIGHTS];
} rn_gpu_frame;

typedef struct rn_camera {
    rn_vec3 pos, target, up;
    float fov_deg, aspect, near;
    float focus_m, fstop, focal_mm, ev100;
    bool ev100_auto;
    rn_mat4 view, proj, view_proj, inv_view_proj;
} rn_camera;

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
} rn_gpu_scene;

/* Resources of the frame being built, shared between passes (the blackboard). */
typedef struct rn_blackboard {
    rn_res shadow; /* D32 array, one layer per shadowed light */
    rn_res gb_albedo, gb_spec, gb_normal, depth;
    rn_res hdr;      /* lit scene, RGBA16F */
    rn_res accum;    /* accumulation over sub-frames (imported) */
    rn_res exposure; /* auto-exposure buffer */
    rn_res ldr;      /* final 8-bit output */
    rn_res readback; /* readback buffer (imported) */
    rn_res depth_resolved, normal_resolved, albedo_resolved; /* 1x versions for readback */
    rn_res light_tiles;                                      /* per-tile light masks */
    rn_res edges;     /* 4x S8: MSAA pass 1's stencil, 0 on edge pixels (else RN_GRAPH_NONE) */
    rn_res edge_list; /* edge pixel count, a dispatch per window, then x | y << 16 each */
} rn_blackboard;

/* Per-frame state handed to every pass. */
typedef struct rn_frame_ctx {
    struct rn_renderer *r;
    const nc_frame_params *params;
    rn_camera cam;
    uint32_t width, height;
    VkSampleCountFlagBits samples;
    uint32_t effects; /* effective: requested & implemented */
    uint32_t sub_frame, sub_frames;
    rn_blackboard bb;
    rn_graph *graph;
    VkBuffer frame_ubo;
    VkDeviceSize frame_ubo_offset;
    uint32_t light_count;               /* lights that can reach the view */
    uint32_t light_list[RN_MAX_LIGHTS]; /* scene light index of each */
    uint32_t shadow_count;
    uint32_t shadow_light[RN_MAX_SHADOWS]; /* light index per shadow layer */
    rn_mat4 shadow_mats[RN_MAX_SHADOWS];
    bool shadow_cached;   /* the renderer's shadow cache already holds these maps */
    uint32_t shadow_pass; /* the graph pass rendering them this frame, else UINT32_MAX */
    /* readback layout, filled by the readback pass */
    uint32_t readback_count;
    rn_res readback_res[4];
    VkFormat readback_format[4];
    VkDeviceSize readback_offset[4];
    VkDeviceSize readback_size;
} rn_frame_ctx;

static inline VkDeviceSize rn_readback_texel_size(VkFormat f) {
    switch (f) {
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
    case VK_FORMAT_R16G16B16A16_SNORM: return 8;
    default: return 4; /* RGBA8, R32F, D32 depth aspect */
    }
}

/* ---- the pass interface: one file per pass exports one of these ---- */

typedef struct rn_pass_desc {
    const char *name;
    /* Create pipelines; *state receives the pass's private state. */
    rn_status (*create)(struct rn_renderer *r, void **state);
    /* Declare the pass (or passes) into fc->graph for this frame, reading and writing the
     * blackboard. May declare nothing (effect off). */
    void (*declare)(void *state, rn_frame_ctx *fc);
    void (*destroy)(struct rn_renderer *r, void *state);
} rn_pass_desc;

/* Called from a pass's record callback: resolve a graph resource to its GPU object. */
rn_image *rn_graph_vk_image(struct rn_renderer *r, rn_res res);
rn_buffer *rn_graph_vk_buffer(struct rn_renderer *r, rn_res res);

/* Helpers passes use while recording. */
typedef struct rn_attach {
    rn_res res;
    VkAttachmentLoadOp load;
    VkClearValue clear;
} rn_attach;
void rn_begin_rendering(struct rn_renderer *r, VkCommandBuffer cmd, const rn_attach *colors,
                        uint32_t n, const rn_attach *depth, bool depth_read_only, uint32_t width,
                        uint32_t height);
void rn_set_viewport(VkCommandBuffer cmd, float x, float y, float w, float h);
/* The full-screen passes' whole record step: begin rendering into colors (and depth), bind p,
 * push set 0 = w, draw the full-screen triangle (fullscreen.vert), end. */
void rn_draw_fullscreen(struct rn_renderer *r, VkCommandBuffer cmd, const rn_pipeline *p,
                        const rn_attach *colors, uint32_t n, const rn_attach *depth,
                        const rn_write *w, uint32_t nw, uint32_t width, uint32_t height);

/* ---- the renderer ---- */

#define RN_MAX_TRANSIENTS 96
#define RN_TRANSIENT_BUDGET (768ull << 20)

typedef struct rn_transient {
    bool in_use;
    rn_res_kind kind;
    rn_image_desc desc;
    VkImageUsageFlags usage;
    VkBufferUsageFlags buffer_usage;
    uint64_t buffer_size;
    rn_image image;
    rn_buffer buffer;
    uint64_t last_frame;
    bool claimed; /* by a slot of the current frame */
    VkDeviceSize bytes;
} rn_transient;

typedef struct rn_pass_entry {
    const rn_pass_desc *desc;
    void *state;
} rn_pass_entry;

struct rn_renderer {
    rn_ctx ctx;
    rn_gpu_scene scenes[NC_SCENE_COUNT];
    uint32_t implemented;
    char build_id[64];

    VkSampler samp_linear_repeat, samp_linear_clamp, samp_nearest_clamp, samp_shadow;
    rn_buffer frame_ubo; /* host-visible, one rn_gpu_frame */
    rn_buffer readback;  /* host-visible, grows */
    rn_image accum;      /* RGBA32F accumulation (persistent, resized on demand) */
    /* Shadow maps kept across frames: they depend on the scene, its (static) casters and the
     * shadowed lights, not on the camera, so a frame whose shadowed lights are the cached
     * ones' renders none (nothing in the scenes moves with time; anything that does must
     * clear shadow_valid). */
    rn_image shadow_cache;
    VkImageLayout shadow_layout;
    bool shadow_valid;
    uint32_t shadow_scene, shadow_key_count, shadow_key[RN_MAX_SHADOWS];
    VkImageLayout accum_layout;
    rn_buffer exposure_buf; /* auto-exposure result (persistent, host-visible) */
    rn_buffer counters;     /* lighting invocation counters (host-visible) */

    rn_pass_entry passes[RN_MAX_PASSES];
    uint32_t pass_count;

    rn_graph graph;
    rn_transient transients[RN_MAX_TRANSIENTS];
    uint32_t slot_to_transient[RN_GRAPH_MAX_RESOURCES];
    uint64_t frame_index;
    VkDeviceSize transient_bytes;
    uint64_t transients_created;

    VkCommandBuffer cmd;
    VkQueryPool timestamps;
    VkQueryPool stats; /* 2 pipeline-statistics queries: MSAA lighting pass 1, pass 2 */
    bool stats_used[2];
    bool msaa_reference;
    bool light_cull_off; /* rn_renderer_set_light_cull: every tile keeps every light */
    bool lod_off;        /* rn_renderer_set_lod: every mesh at its finest level */
    uint32_t ts_capacity;

    float *half_lut;       /* 65536 entries: half -> float, for EXR readback */
    float albedo_lut[256]; /* 8-bit G-buffer albedo code -> linear (albedo_decode) */

    /* per-pass timing of the last executed graph */
    rn_pass_time last_times[RN_MAX_PASSES];
    uint32_t last_time_count;
};

typedef struct rn_renderer rn_renderer;

/* Scene upload (rn_scene_gpu.c). */
rn_status rn_gpu_scene_load(rn_renderer *r, nc_scene_id id);
void rn_gpu_scene_destroy(rn_renderer *r, rn_gpu_scene *s);
/* What the frame lacks because of the scene (stand-in textures): into out's missing fields. */
void rn_gpu_scene_report(const rn_gpu_scene *g, uint32_t effects, rn_frame *out);

/* Graph realisation (rn_graph_vk.c): allocate/reuse transients for the compiled graph, record
 * every pass with barriers, labels and timestamps into cmd. */
rn_status rn_graph_vk_execute(rn_renderer *r, VkCommandBuffer cmd);
rn_status rn_graph_vk_collect_times(rn_renderer *r);
void rn_graph_vk_trim(rn_renderer *r);
void rn_graph_vk_destroy(rn_renderer *r);

/* Camera from params and scene presets (rn_camera.c). */
void rn_camera_setup(rn_camera *cam, const rn_scene *scene, const nc_frame_params *p, uint32_t w,
                     uint32_t h);
float rn_camera_coc_px(const rn_camera *cam, float depth_m, uint32_t image_h);

/* The pass list (passes/rn_passes.c). */
extern const rn_pass_desc *const rn_pass_list[];

#endif
