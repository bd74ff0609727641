/* rn.h — the renderer's public interface: everything that makes pixels, usable without the
 * server. One rn_renderer owns one Vulkan device; it is not thread-safe and is meant to be driven
 * by a single render thread (DESIGN.md: the renderer needs no locks). */
#ifndef RN_H
#define RN_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "../api/nc_params.h"
#include "rn_status.h"

#define RN_MAX_PASSES 48

typedef struct rn_renderer rn_renderer;

typedef struct rn_renderer_desc {
    const char *device; /* name substring or index; NULL = NOCTURNE_DEVICE env, else best */
    bool validate;      /* enable VK_LAYER_KHRONOS_validation + debug messenger */
    rn_log_fn log;      /* NULL = stderr */
    void *log_user;
    const char *head_gltf; /* optional user head mesh (glTF/GLB), NULL = the sculpted bust */
    /* Longest a frame may run on the device before it is declared hung (lost: RN_ERR_DEVICE_LOST
     * from then on). 0 = NOCTURNE_FENCE_TIMEOUT_S, else 20 s (300 s on a CPU device). */
    double fence_timeout_s;
} rn_renderer_desc;

typedef struct rn_pass_time {
    char name[32];
    double gpu_ms;
} rn_pass_time;

/* One rendered frame, read back to host memory. Only what the request needs is filled; the rest
 * stays NULL. Buffers belong to the frame: free with rn_frame_release. */
typedef struct rn_frame {
    int width, height;
    uint8_t *rgba8; /* PNG/JPEG: the final (or debug) view, sRGB 8-bit RGBA, top row first */
    float *hdr;     /* EXR: linear scene-referred radiance RGBA */
    float *depth;   /* EXR: camera-space depth in metres (+inf for sky) */
    float *normal;  /* EXR: world normal xyz */
    float *albedo;  /* EXR: albedo rgb */
    float *coc;     /* EXR: signed circle of confusion in pixels (+ behind focus) */

    rn_pass_time passes[RN_MAX_PASSES];
    int pass_count;
    double gpu_ms;      /* sum of pass GPU times */
    double frame_ms;    /* submit to fence, wall clock */
    double readback_ms; /* copy of mapped readback memory into the frame's buffers */
    double cpu_ms;      /* recording + graph compile */

    /* MSAA lighting statistics (pipeline-statistics queries): fragment-shader invocations of
     * pass 1 (every pixel: it runs the edge heuristic and discards edges) and compute
     * invocations of pass 2 (per sample of edge pixels); in the all-samples reference mode
     * everything is counted in [1]. Zero with msaa off. */
    uint64_t lighting_invocations[2];
    /* What the lighting shaders count themselves: [0] pixels pass 1 shaded (not discarded),
     * [1] samples shaded per sample. Exact on every driver, whereas lavapipe's query counts
     * every rasterised pixel. */
    uint64_t lighting_shaded[2];
    int samples; /* G-buffer sample count used */
    /* Geometry submitted after culling on the CPU, summed over sub-frames: the G-buffer's meshes,
     * draw calls and triangles, and the triangles of the shadow maps rendered (0 when every map
     * came from the cache). */
    uint32_t gbuffer_meshes, gbuffer_draws;
    uint64_t gbuffer_triangles, shadow_triangles;
    /* The G-buffer's fragment-shader invocations (pipeline statistics, summed over sub-frames;
     * 0 where the device has no such queries): lavapipe counts every pixel it rasterises, shaded
     * whether or not a nearer surface hides it, so this is the G-buffer's cost there. */
    uint64_t gbuffer_invocations;
    /* Planar reflection images rendered (pass_planar.c), summed over sub-frames: 0 when the
     * frame sampled the one kept from an earlier frame (only the lens, exposure or effects after
     * lighting changed) or the effect is off. */
    uint32_t planar_renders;
    uint64_t planar_triangles; /* the triangles those renders drew (after culling) */
    /* Dynamic reflection shadow masks rendered (pass_dyn_refl_shadow.c), likewise: 0 when the
     * frame used the kept one, none was needed (no dynamic object in the mirror) or it is off. */
    uint32_t dyn_refl_shadow_renders;
    /* Half-resolution billboard reflections traced (pass_billboards.c), likewise: 0 when the
     * frame read those kept from an earlier frame with the same G-buffer and billboards (only the
     * lens, exposure or effects after lighting changed) or the effect is off. */
    uint32_t billboard_renders;
    /* A frame that is not the full frame the request asked for: effects asked for (NC_FX_BIT)
     * that are not in it, and whether the scene's textures were stand-ins (they could not be
     * built; the renderer tries again on the next frame). Such a frame must not be cached as
     * the full one (the server sends it without an ETag, and says what is missing). */
    uint32_t effects_missing;
    bool textures_missing;

    /* Camera of the frame, for EXR attributes and tests. */
    float world_to_camera[16], world_to_ndc[16]; /* row-major */
    float cam_pos[3];
    float fov_deg, focus_m, fstop, focal_length_mm, ev100;
} rn_frame;

rn_status rn_renderer_create(const rn_renderer_desc *desc, rn_renderer **out);
void rn_renderer_destroy(rn_renderer *r);

/* Render one frame for p (validated by api/). Reads back only what p->format / p->exr_layers need.
 * On failure *out is zeroed. Returns RN_ERR_DEVICE_LOST forever once the device is lost. */
rn_status rn_render(rn_renderer *r, const nc_frame_params *p, rn_frame *out);
void rn_frame_release(rn_frame *f);
/* Progressive accumulation (the stream's refinement): renders sub-frames [first, last) of the
 * accumulate = N sequence of p (N = p->accumulate, 1 <= last <= N) into the same running
 * accumulation rn_render uses, and outputs the mean of sub-frames [0, last). It continues the
 * accumulation the previous call left when that call rendered [.., first) of the same parameters
 * and nothing overwrote it since (any other accumulated frame or a cache drop does); otherwise it
 * renders [0, last) now. With last = N the frame equals rn_render(p) exactly. Render thread. */
rn_status rn_render_progressive(rn_renderer *r, const nc_frame_params *p, uint32_t first,
                                uint32_t last, rn_frame *out);
/* Cancellation: while *flag is true, rn_render stops at its next sub-frame boundary (before each
 * sub-frame is recorded, the first one included) and answers RN_ERR_CANCELLED with *out zeroed;
 * work already submitted to the device always completes first, so the renderer stays
 * consistent. The flag is the caller's (another thread may set it at any time); NULL = never
 * cancelled. Render thread only, like rn_render. */
void rn_renderer_set_cancel(rn_renderer *r, const atomic_bool *flag);

const char *rn_renderer_device_name(const rn_renderer *r);
const char *rn_renderer_build_id(const rn_renderer *r); /* version + shader hash */
uint32_t rn_renderer_validation_errors(const rn_renderer *r);
bool rn_renderer_device_lost(const rn_renderer *r);
/* Write the compiled frame graph of the last frame rendered (its last sub-frame) as text, or as
 * Graphviz dot (`nocturne render --graph[=dot]`). Render thread only. */
void rn_renderer_dump_graph(const rn_renderer *r, FILE *out, bool dot);
/* Device memory as the renderer's sub-allocator sees it, for tests and /metrics: VkDeviceMemory
 * blocks held (every image and buffer is a sub-range of one), bytes reserved in them and bytes
 * in use, and how many transient images/buffers the frame graph has created so far (frames of
 * a size already seen reuse theirs, so this stops growing). */
typedef struct rn_memory_stats {
    uint32_t device_blocks;
    uint64_t bytes_reserved, bytes_live;
    uint64_t transients_created;
    uint32_t device_resets; /* rn_renderer_reset_device calls so far, rn_renderer_trim's too */
} rn_memory_stats;
void rn_renderer_memory_stats(const rn_renderer *r, rn_memory_stats *out);

/* Why p's view cannot be rendered by this renderer (e.g. "view 'sss' is not implemented yet"),
 * or NULL when it can; rn_render answers RN_ERR_UNSUPPORTED exactly when this is non-NULL.
 * Pure: safe from any thread. */
const char *rn_view_unsupported(const nc_frame_params *p);
/* The views some pass draws (bit v = NC_VIEW v), and the effects view v needs; from the pass
 * list, so pure like rn_view_unsupported. */
uint32_t rn_views_implemented(void);
uint32_t rn_view_effects_needed(nc_view v);

/* Test/bench knob: shade every sample of every pixel (the MSAA reference) instead of per pixel
 * on non-edges and per sample on edges. */
void rn_renderer_set_msaa_reference(rn_renderer *r, bool on);

/* Test knob: trace the billboard reflections for every pixel (sample 0) instead of every second
 * one, the reference the half-resolution ones and their bilateral upsampling are measured
 * against. */
void rn_renderer_set_billboards_full_res(rn_renderer *r, bool on);

/* Test knob: with culling off every tile of the light cull keeps every light and every tile of
 * the billboard cull every billboard, so a frame rendered both ways shows whether culling ever
 * dropped a light or a billboard that reaches a pixel. */
void rn_renderer_set_light_cull(rn_renderer *r, bool on);

/* Test/bench knob: with levels of detail off every mesh is drawn at its finest level. */
void rn_renderer_set_lod(rn_renderer *r, bool on);

/* Test knob: with culling off the G-buffer, emissive and shadow passes draw every mesh and every
 * cluster of it (no frustum, facing or screen-size culling on the CPU), so a frame rendered both
 * ways shows whether culling ever dropped geometry that reaches a pixel. */
void rn_renderer_set_mesh_cull(rn_renderer *r, bool on);

/* Move the reflection billboards of a scene (rn_billboard, renderer/scene/rn_scene.h): its list
 * becomes b[0..n-1] (n <= NC_GPU_MAX_BILLBOARDS, 1024), from the next frame on; the layers index
 * the scene's billboard texture array (layer 0 is plain white). Loads the scene if it is not yet.
 * RN_ERR_INVALID for a bad scene, too many billboards or a layer past the array. Render thread
 * only. */
struct rn_billboard;
rn_status rn_renderer_set_billboards(rn_renderer *r, nc_scene_id scene,
                                     const struct rn_billboard *b, uint32_t n);

/* Test/bench knob: how far the wet street's point-light highlights stretch toward the viewer
 * (1: round, the plain normalised Blinn-Phong; default and 0: NC_GPU_WET_STRETCH). The stretched
 * lobe keeps its energy, so a test can sum a highlight at several settings. Clamped to 1..16. */
void rn_renderer_set_wet_stretch(rn_renderer *r, float stretch);

/* Give back every cache kept between frames (transient images and buffers, the readback buffer,
 * accumulation and shadow maps; with `scenes`, the uploaded scenes too): the next frame makes
 * them again, bit-identically. For memory pressure and the fault-injection test. */
void rn_renderer_drop_caches(rn_renderer *r, bool scenes);

/* What an idle renderer may keep in device memory after rn_renderer_trim released its transients
 * before it gives the passes' caches back too: the scenes with the shadow maps and readback
 * buffer of a frame up to about 1280x720 fit (64 MiB on lavapipe); a larger frame's readback
 * buffer or accumulation image does not. */
#define RN_TRIM_KEEP_DEFAULT (96ull << 20)

/* For a renderer that is idle (the server calls it when its queue has been empty a moment; never
 * between the frames of a busy stream): gives back the frame graph's transient images and
 * buffers; when the device memory still reserved is over keep_bytes, every pass cache too (as
 * rn_renderer_drop_caches(r, false) does); then every empty device-memory block to the driver.
 * The next frame makes what it needs again, bit-identically. Host heap memory the driver freed
 * stays with malloc: rn_heap_trim (rn_heap.h) returns it. Returns the bytes of device memory
 * given back. Render thread only. */
uint64_t rn_renderer_trim(rn_renderer *r, uint64_t keep_bytes);
/* Destroys the device and everything on it and creates them again as rn_renderer_create did;
 * the switches, cancel flag and counters stay. lavapipe keeps the host memory its rasteriser
 * grew for the largest frame (bins and scene data: ~240 MB after 4096x2048) until its device
 * goes, so rn_renderer_trim calls this after a frame over the transient budget. About 0.5 s
 * here. On failure the renderer answers RN_ERR_DEVICE_LOST from then on. */
rn_status rn_renderer_reset_device(rn_renderer *r);

/* The reflection probes of image-based lighting (ibl; pass_probes.c), for tests and the bench:
 * rn_renderer_probes builds those of `scene` now if no frame has yet (as the first frame with ibl
 * would) and describes them: count 0 for a scene without probes. rn_renderer_probe_level reads
 * level `level` of probe `probe` back from the device (probe count + i: probe i's irradiance
 * cube, the SH evaluated per texel): 6 faces of (face >> level)^2 RGBA floats,
 * in Vulkan's face order (+x, -x, +y, -y, +z, -z), rows top first (renderer/core/rn_cubemap.h);
 * *out from malloc. Render thread only. */
typedef struct rn_probe_info {
    uint32_t count, face, levels; /* probes, base face texels, mip levels */
    float pos[8][3];
    float sh[8][9][3];    /* per probe: SH9 of irradiance / pi (rgb) */
    float irradiance_max; /* the brightest luminance a capture's texel adds to the SH */
    /* the last build: its captures (the frames), prefilter and SH, all of it with the upload */
    double capture_ms, prefilter_ms, build_ms;
    uint32_t builds; /* builds so far on this device */
} rn_probe_info;
rn_status rn_renderer_probes(rn_renderer *r, nc_scene_id scene, rn_probe_info *info);
rn_status rn_renderer_probe_level(rn_renderer *r, uint32_t probe, uint32_t level, float **out);

/* Mask (NC_FX_BIT) of effects this renderer actually implements; the others are accepted by the
 * API and ignored. */
uint32_t rn_renderer_effects_implemented(const rn_renderer *r);

/* Encode a rendered frame as p->format (PNG level 1 / JPEG at p->quality / EXR with p's layers,
 * compression and the frame's camera attributes). *out from malloc; encode_ms may be NULL.
 * Thread-safe with respect to the renderer (reads only the build id). */
rn_status rn_frame_encode(const rn_renderer *r, const nc_frame_params *p, const rn_frame *f,
                          uint8_t **out, size_t *size, double *encode_ms);

/* Scene description for /v1/scene as JSON (malloc'd). */
char *rn_scene_json(rn_renderer *r, nc_scene_id scene);

#endif
