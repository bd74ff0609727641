/* rn_internal.h — the renderer's private header: the renderer object (its transients, its pass
 * list in run order, per-frame scratch), scene upload and graph realisation, over the headers
 * split by concern: rn_device.h (device, memory, logging), rn_gpu.h (GPU objects, pipelines),
 * rn_frame.h (the frame, the blackboard and the pass interface). Nothing outside renderer/
 * includes these. */
#ifndef RN_INTERNAL_H
#define RN_INTERNAL_H

#include <stddef.h>
#include <stdatomic.h>

#include "rn_device.h"
#include "rn_frame.h"
#include "rn_gpu.h"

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
    /* What belongs to the renderer rather than to its device: rn_renderer_reset_device keeps
     * every field before RN_RENDERER_DEVICE_PART and zeroes the rest, so a new switch or
     * counter that must survive a reset goes here. */
    rn_renderer_desc desc; /* as created */
    char desc_device[128];
    uint32_t device_resets;
    uint64_t frame_index;
    uint64_t transients_created;
    /* the switches of rn.h */
    bool msaa_reference;
    bool billboards_full_res;  /* rn_renderer_set_billboards_full_res */
    bool light_cull_off;       /* rn_renderer_set_light_cull: every tile keeps every light */
    bool lod_off;              /* rn_renderer_set_lod: every mesh at its finest level */
    bool mesh_cull_off;        /* rn_renderer_set_mesh_cull: every mesh and cluster drawn */
    float wet_stretch;         /* rn_renderer_set_wet_stretch; 0: NC_GPU_WET_STRETCH */
    const atomic_bool *cancel; /* rn_renderer_set_cancel: checked between sub-frames */

    /* the device and everything on it (RN_RENDERER_DEVICE_PART) */
    bool reset_when_idle; /* a frame over the transient budget ran since the last reset */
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
    VkDeviceSize transient_bytes;

    VkCommandBuffer cmd;
    VkQueryPool timestamps;
    uint32_t record_errors; /* broken invariants met while recording (rn_attachment_ops) */
    uint32_t ts_capacity;
    /* What the accumulation image holds for rn_render_progressive to continue: the first
     * accum_done sub-frames of the frame whose canonical parameters are accum_key (0 = nothing
     * usable: another accumulated frame or a cache drop overwrote it). */
    uint32_t accum_done;
    char accum_key[1024];

    /* Set while pass_probes.c renders its captures of the scene: frames of the scene alone,
     * without what belongs to the camera (pass_after_dof.c's lens flares). */
    bool scene_capture;

    /* per-pass timing of the last executed graph */
    rn_pass_time last_times[RN_MAX_PASSES];
    uint32_t last_time_count;
};

typedef struct rn_renderer rn_renderer;
#define RN_RENDERER_DEVICE_PART offsetof(rn_renderer, reset_when_idle)

/* Scene upload (rn_scene_gpu.c). */
rn_status rn_gpu_scene_load(rn_renderer *r, nc_scene_id id);
void rn_gpu_scene_destroy(rn_renderer *r, rn_gpu_scene *s);
/* What the frame lacks because of the scene (stand-in textures): into out's missing fields. */
void rn_gpu_scene_report(const rn_gpu_scene *g, uint32_t effects, rn_frame *out);

/* Graph realisation (rn_graph_vk.c): allocate/reuse transients for the compiled graph, record
 * every pass with barriers, labels and timestamps into cmd. */
rn_status rn_graph_vk_execute(rn_renderer *r, const rn_frame_ctx *fc, VkCommandBuffer cmd);
rn_status rn_graph_vk_collect_times(rn_renderer *r);
void rn_graph_vk_trim(rn_renderer *r);
void rn_graph_vk_destroy(rn_renderer *r);

/* The pass list (passes/rn_passes.c), NULL-terminated, in the frame order of DESIGN.md. */
extern const rn_pass_desc *const rn_pass_list[];

#endif
