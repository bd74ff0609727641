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
    uint32_t validation_errors;
    uint32_t validation_warnings;
    rn_allocator alloc;
    VkSampleCountFlags color_samples; /* supported colour sample counts */
    VkFormat gbuf_normal_format; /* G-buffer normals: RGBA16 SNORM where the device renders to it,
                                    else RGBA16F */
} rn_ctx;

rn_status rn_vk_fail(rn_ctx *ctx, VkResult r, const char *call, const char *file, int line);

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

/* The frame uniform block (rn_gpu_frame, rn_gpu_light) and the limits: one definition with the
 * shaders in gpu_shared.h, checked against std140 there. */
#define RN_MAX_LIGHTS NC_GPU_MAX_LIGHTS
#define RN_MAX_SHADOWS NC_GPU_MAX_SHADOWS
/* The MSAA edge list: layout in gpu_shared.h (its head: rn_gpu_edge_list, then the pixels) */
#define RN_EDGE_WINDOW                                                                             \
    ((uint32_t)NC_EDGE_WINDOW_GROUPS * NC_EDGE_GROUP_PIXELS) /* pixels per window */
#define RN_EDGE_LIST_HEADER ((uint32_t)sizeof(rn_gpu_edge_list))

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
} rn_gpu_scene;

/* ---- the blackboard: resources of the frame shared between passes ----
 * One row per slot: its enum and what it holds. A pass's descriptor names the slots its declare
 * reads and writes (rn_pass_desc.reads/.writes), which orders the declares (rn_pass_order), and
 * rn_bb_get/rn_bb_set check every access against those masks. A slot only one pass uses is not a
 * slot: that pass keeps the handle in its own per-frame data. */
#define RN_BB_SLOTS(X)                                                                             \
    X(SHADOW, "shadow maps: D32 array, one layer per shadowed light")                              \
    X(GB_ALBEDO, "G-buffer albedo (sqrt-encoded) + SSS mask, frame samples")                       \
    X(GB_SPEC, "G-buffer specular colour + power")                                                 \
    X(GB_NORMAL, "G-buffer normals: two octahedral codes")                                         \
    X(DEPTH, "depth, frame samples (reverse Z)")                                                   \
    X(DEPTH_RESOLVED, "1x depth: the G-buffer's at 1x, the light cull's nearest sample at 4x")     \
    X(NORMAL_RESOLVED, "1x normals for readback and debug views")                                  \
    X(ALBEDO_RESOLVED, "1x albedo for readback and debug views")                                   \
    X(LIGHT_TILES, "per-tile light masks")                                                         \
    X(HDR, "the scene's HDR colour: lit, then each pass after lighting modifies it in turn")       \
    X(EXPOSURE, "auto-exposure buffer (metered EV100)")                                            \
    X(LDR, "the 8-bit output: the tonemapped frame or a debug view")

typedef enum rn_bb_slot {
#define RN_BB_ENUM(name, what) RN_BB_##name,
    RN_BB_SLOTS(RN_BB_ENUM)
#undef RN_BB_ENUM
        RN_BB_COUNT
} rn_bb_slot;
#define RN_BB_BIT(slot) (1u << RN_BB_##slot)
_Static_assert(RN_BB_COUNT <= 32, "blackboard masks are 32-bit");
extern const char *const rn_bb_names[RN_BB_COUNT];

struct rn_pass_desc;

/* Per-frame state handed to every pass. Lives on rn_render's stack for one frame; passes never
 * keep a pointer to it (their record step gets it back through rn_record_ctx). */
typedef struct rn_frame_ctx {
    struct rn_renderer *r;
    const nc_frame_params *params;
    rn_frame *out; /* the result: passes' finish steps fill their parts */
    rn_camera cam;
    uint32_t width, height;
    VkSampleCountFlagBits samples;
    uint32_t effects; /* effective: requested & implemented */
    uint32_t sub_frame, sub_frames;
    bool last_sub_frame;    /* sub_frame + 1 == sub_frames: the one the outputs come from */
    rn_res bb[RN_BB_COUNT]; /* the blackboard (RN_GRAPH_NONE = not declared this sub-frame) */
    rn_graph *graph;
    VkBuffer frame_ubo;
    VkDeviceSize frame_ubo_offset;
    uint32_t light_count;               /* lights that can reach the view */
    uint32_t light_list[RN_MAX_LIGHTS]; /* scene light index of each */
    /* the shadowed lights, chosen by the shadow pass's prepare (the frame uniforms carry each
     * light's layer and matrix) */
    uint32_t shadow_count;
    uint32_t shadow_light[RN_MAX_SHADOWS]; /* light index per shadow layer */
    rn_mat4 shadow_mats[RN_MAX_SHADOWS];
    /* blackboard checking: the pass whose declare runs, and the first violation */
    const struct rn_pass_desc *declaring;
    uint32_t bb_set_mask; /* slots set this sub-frame */
    rn_status bb_error;
} rn_frame_ctx;

/* What a pass's record step gets (rn_graph_record_fn's ctx). */
typedef struct rn_record_ctx {
    struct rn_renderer *r;
    const rn_frame_ctx *fc;
    VkCommandBuffer cmd;
    uint32_t pass; /* the graph pass being recorded (its attachments' ops come from the graph) */
} rn_record_ctx;

/* The blackboard, checked: reading a slot the pass's descriptor does not list in .reads, or
 * writing one not in .writes, or a second creator (a pass that writes a slot without reading
 * it) setting a slot already set this sub-frame, logs the pass and slot and fails the frame
 * with RN_ERR_INTERNAL: the declared masks are what orders the passes, so they must be true. */
rn_res rn_bb_get(rn_frame_ctx *fc, rn_bb_slot slot);
void rn_bb_set(rn_frame_ctx *fc, rn_bb_slot slot, rn_res res);

/* ---- the pass interface: one file per technique exports one (or a few) of these ----
 * Per frame, for each pass in rn_pass_order: prepare (once), then per sub-frame declare; after
 * each sub-frame's fence, finish. State that outlives a frame (pipelines, caches, persistent
 * images) is the pass's `state`; what a frame needs between steps lives in `frame` (frame_size
 * zeroed bytes per frame) or, for the record step, in the graph pass's data
 * (rn_graph_pass_data). */
typedef struct rn_pass_desc {
    const char *name;
    uint32_t effects;  /* NC_FX_BIT()s this pass implements (listed by /v1/effects) */
    uint32_t views;    /* RN_VIEW_BIT()s of the debug views (or final) it draws */
    uint32_t view_fx;  /* effects those views need (e.g. edges: msaa) */
    uint32_t reads;    /* RN_BB_BIT()s of the slots its declare reads */
    uint32_t writes;   /* and writes (both: it modifies the slot in turn) */
    size_t frame_size; /* per-frame bytes handed to prepare/declare/finish */
    /* Create pipelines and persistent resources; *state receives the pass's private state. */
    rn_status (*create)(struct rn_renderer *r, void **state);
    /* Optional: which of .effects work on this device (default all). */
    uint32_t (*device_effects)(const struct rn_renderer *r, void *state);
    /* Optional, once per frame before any declare (choices the frame uniforms need, caches). */
    rn_status (*prepare)(void *state, void *frame, rn_frame_ctx *fc);
    /* Declare this sub-frame's passes into fc->graph (or nothing: effect off, culled). */
    rn_status (*declare)(void *state, void *frame, rn_frame_ctx *fc);
    /* Optional, after each sub-frame's fence: readback, counters, cache bookkeeping. */
    rn_status (*finish)(void *state, void *frame, rn_frame_ctx *fc);
    void (*destroy)(struct rn_renderer *r, void *state);
} rn_pass_desc;
#define RN_VIEW_BIT(v) (1u << (v))

/* Order a pass list by its blackboard dependencies (rn_passes.c): a slot's creators (write,
 * don't read) before its modifiers (read and write; among themselves in list order: the HDR
 * chain) before its readers; otherwise list order. Writes n indices into order; false (with a
 * message in err) on a cycle. */
bool rn_pass_order(const rn_pass_desc *const *list, uint32_t n, uint32_t *order, char *err,
                   size_t err_cap);

/* Called from a pass's record callback: resolve a graph resource to its GPU object. */
rn_image *rn_graph_vk_image(struct rn_renderer *r, rn_res res);
rn_buffer *rn_graph_vk_buffer(struct rn_renderer *r, rn_res res);

/* Helpers passes use while recording. Begin dynamic rendering into the colour attachments and
 * the depth/stencil one (RN_GRAPH_NONE: none) of the pass being recorded, with the load/store
 * ops, clear values and layouts the graph derived from the pass's declared accesses
 * (rn_graph_attachment_ops), and a viewport of width x height. */
void rn_begin_rendering(const rn_record_ctx *rc, const rn_res *colors, uint32_t n, rn_res depth,
                        uint32_t width, uint32_t height);
/* The load/store ops, clear value and layout of one attachment of the pass being recorded; an
 * attachment the pass did not declare is our bug: logged, counted (the frame fails with
 * RN_ERR_INTERNAL) and given LOAD/STORE. */
rn_graph_attachment rn_attachment_ops(const rn_record_ctx *rc, rn_res res);
void rn_set_viewport(VkCommandBuffer cmd, float x, float y, float w, float h);
/* The full-screen passes' whole record step: begin rendering into colors (and depth), bind p,
 * push set 0 = w, draw the full-screen triangle (fullscreen.vert), end. */
void rn_draw_fullscreen(const rn_record_ctx *rc, const rn_pipeline *p, const rn_res *colors,
                        uint32_t n, rn_res depth, const rn_write *w, uint32_t nw, uint32_t width,
                        uint32_t height);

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
    size_t frame_offset; /* its frame_size bytes in frame_scratch */
} rn_pass_entry;

struct rn_renderer {
    rn_ctx ctx;
    rn_gpu_scene scenes[NC_SCENE_COUNT];
    uint32_t implemented;
    char build_id[64];

    VkSampler samp_linear_repeat, samp_linear_clamp, samp_nearest_clamp, samp_shadow;
    rn_buffer frame_ubo; /* host-visible, one rn_gpu_frame */

    rn_pass_entry passes[RN_MAX_PASSES]; /* in rn_pass_order's order */
    uint32_t pass_count;
    size_t frame_scratch_size; /* all passes' frame_size, each rounded to 16 */
    void *frame_scratch;

    rn_graph graph;
    rn_transient transients[RN_MAX_TRANSIENTS];
    uint32_t slot_to_transient[RN_GRAPH_MAX_RESOURCES];
    uint64_t frame_index;
    VkDeviceSize transient_bytes;
    uint64_t transients_created;

    VkCommandBuffer cmd;
    VkQueryPool timestamps;
    uint32_t record_errors; /* broken invariants met while recording (rn_attachment_ops) */
    bool msaa_reference;
    bool light_cull_off; /* rn_renderer_set_light_cull: every tile keeps every light */
    bool lod_off;        /* rn_renderer_set_lod: every mesh at its finest level */
    uint32_t ts_capacity;

    /* per-pass timing of the last executed graph */
    rn_pass_time last_times[RN_MAX_PASSES];
    uint32_t last_time_count;
};

typedef struct rn_renderer rn_renderer;

/* Scene upload (rn_scene_gpu.c). */
rn_status rn_gpu_scene_load(rn_renderer *r, nc_scene_id id);
void rn_gpu_scene_destroy(rn_renderer *r, rn_gpu_scene *s);

/* Graph realisation (rn_graph_vk.c): allocate/reuse transients for the compiled graph, record
 * every pass with barriers, labels and timestamps into cmd. */
rn_status rn_graph_vk_execute(rn_renderer *r, const rn_frame_ctx *fc, VkCommandBuffer cmd);
rn_status rn_graph_vk_collect_times(rn_renderer *r);
void rn_graph_vk_trim(rn_renderer *r);
void rn_graph_vk_destroy(rn_renderer *r);

/* Camera from params and scene presets (rn_camera.c). */
void rn_camera_setup(rn_camera *cam, const rn_scene *scene, const nc_frame_params *p, uint32_t w,
                     uint32_t h);
float rn_camera_coc_px(const rn_camera *cam, float depth_m, uint32_t image_h);

/* The pass list (passes/rn_passes.c), NULL-terminated, in the frame order of DESIGN.md. */
extern const rn_pass_desc *const rn_pass_list[];

#endif
