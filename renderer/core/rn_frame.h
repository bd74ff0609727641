/* rn_frame.h — one frame as the passes see it: the frame uniforms' limits, the camera, the
 * blackboard, the frame and record contexts, the pass interface and the record helpers
 * (rn_frame.c, rn_pipeline.c, rn_camera.c, passes/). Private to renderer/. */
#ifndef RN_FRAME_H
#define RN_FRAME_H

#include "gpu_shared.h"
#include "rn_gpu.h"
#include "rn_math.h"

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
    X(LDR, "the 8-bit output: the tonemapped frame or a debug view")                               \
    X(REFL_PLANAR, "planar reflection of the ground plane: HDR + hit distance, blurred mips")      \
    X(REFL_DYN_SHADOW, "dynamic reflection shadow mask of the ground plane (mirrored view)")       \
    X(PROBES, "reflection probe cubemaps: a cube array, prefiltered mips (persistent)")            \
    X(PROBE_DATA, "reflection probe positions, parallax box and SH9 irradiance (persistent)")      \
    X(BILLBOARDS, "reflection billboards and their per-light-tile lists (lighting binding 14)")    \
    X(REFL_SHADOW, "reflection-shadow mask, half res (lighting binding 17)")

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
    /* sub-frames in the mean this call shows: sub_frames, or fewer for a progressive step
     * (rn_render_progressive), whose last sub-frame then gives the outputs */
    uint32_t sub_end;
    bool last_sub_frame;    /* sub_frame + 1 == sub_end: the one the outputs come from */
    rn_res bb[RN_BB_COUNT]; /* the blackboard (RN_GRAPH_NONE = not declared this sub-frame) */
    rn_graph *graph;
    VkBuffer frame_ubo;
    VkDeviceSize frame_ubo_offset;
    uint32_t light_count;               /* lights that can reach the view */
    uint32_t light_list[RN_MAX_LIGHTS]; /* scene light index of each */
    /* the first light_lit of them light the view (their range reaches it); the rest reach it
     * only with their reflections in wet surfaces (wet on) and get no shadow map */
    uint32_t light_lit;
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
    /* Optional, at the start of every frame before anything of it is set up: build what the
     * pass keeps of the frame's scene (pass_probes.c: its captures of the scene), which may
     * render frames of its own with rn_render; those call this too, so the pass must not
     * recurse. The device is idle. */
    rn_status (*scene_build)(struct rn_renderer *r, void *state, const nc_frame_params *p);
    /* Optional, once per frame before any declare (choices the frame uniforms need, caches). */
    rn_status (*prepare)(void *state, void *frame, rn_frame_ctx *fc);
    /* Declare this sub-frame's passes into fc->graph (or nothing: effect off, culled). */
    rn_status (*declare)(void *state, void *frame, rn_frame_ctx *fc);
    /* Optional, after each sub-frame's fence: readback, counters, cache bookkeeping. */
    rn_status (*finish)(void *state, void *frame, rn_frame_ctx *fc);
    /* Optional: give back what it keeps between frames (caches, persistent images) so the next
     * frame builds it again (rn_renderer_drop_caches; the device is idle). */
    void (*drop_caches)(struct rn_renderer *r, void *state);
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

/* Camera from params and scene presets (rn_camera.c). */
void rn_camera_setup(rn_camera *cam, const rn_scene *scene, const nc_frame_params *p, uint32_t w,
                     uint32_t h);
float rn_camera_coc_px(const rn_camera *cam, float depth_m, uint32_t image_h);

#endif
