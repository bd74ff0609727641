/* rn_graph.h — the frame graph (Filament FrameGraph / Granite style), CPU side.
 *
 * Each frame the renderer declares passes and the resources they read and write; compiling
 * orders the passes (topologically, ties broken by declaration order), culls passes whose
 * outputs nobody reads, derives every barrier and layout transition, and assigns transient
 * resources to physical slots so that resources with disjoint lifetimes and equal descriptions
 * share one image; it also derives each attachment's load/store ops and layout from what the
 * passes declared, so that passes need not hard-code them. Nothing here touches a VkDevice:
 * only Vulkan's enums and flags are used, so the compiler is unit-tested without a GPU.
 * rn_graph_vk.c realises a compiled graph.
 *
 * Resources are versioned: a handle names one version of a resource. Writing a resource takes
 * the version being overwritten (or modified) and returns the new version; reads name the
 * version they need. That makes dependencies explicit, so declaration order does not matter.
 */
#ifndef RN_GRAPH_H
#define RN_GRAPH_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <vulkan/vulkan_core.h>

#define RN_GRAPH_MAX_PASSES 64
#define RN_GRAPH_MAX_RESOURCES 128
#define RN_GRAPH_MAX_VERSIONS 512
#define RN_GRAPH_MAX_ACCESSES 16 /* per pass */
#define RN_GRAPH_MAX_BARRIERS 32 /* per pass */
#define RN_GRAPH_NONE UINT32_MAX

typedef uint32_t rn_res; /* a resource version handle; RN_GRAPH_NONE = none */

typedef enum rn_res_kind { RN_RES_IMAGE = 0, RN_RES_BUFFER } rn_res_kind;

/* An image size relative to the frame (rn_graph_set_frame_size), rounded up: half of 161 is 81,
 * a quarter of it 41 (= half of the half, so a chain of halvings lands on the same size). */
typedef enum rn_size_rel {
    RN_SIZE_ABSOLUTE = 0, /* width/height as given */
    RN_SIZE_FULL,         /* the frame's size */
    RN_SIZE_HALF,
    RN_SIZE_QUARTER,
    RN_SIZE_REL_COUNT
} rn_size_rel;

typedef struct rn_image_desc {
    VkFormat format;
    uint32_t width, height;        /* ignored (and filled in) when rel is not ABSOLUTE */
    uint32_t layers;               /* 0 = 1 */
    uint32_t mips;                 /* 0 = 1 */
    VkSampleCountFlagBits samples; /* 0 = 1 */
    rn_size_rel rel;               /* 0 = absolute */
} rn_image_desc;

/* How a pass touches a resource. Each maps to (stage, access, layout, usage) in
 * rn_access_info(). *_WRITE and *_RW accesses create a new version. */
typedef enum rn_access {
    RN_ACCESS_COLOR_WRITE = 0,       /* colour attachment, contents discarded/cleared */
    RN_ACCESS_COLOR_RW,              /* colour attachment, loaded (blending onto it) */
    RN_ACCESS_DEPTH_WRITE,           /* depth/stencil attachment written (cleared) */
    RN_ACCESS_DEPTH_RW,              /* depth/stencil attachment loaded and written */
    RN_ACCESS_DEPTH_READ,            /* depth/stencil attachment, test only (read-only layout) */
    RN_ACCESS_SAMPLED_FRAGMENT,      /* sampled in a fragment shader */
    RN_ACCESS_SAMPLED_COMPUTE,       /* sampled in a compute shader */
    RN_ACCESS_SAMPLED_VERTEX,        /* sampled in vertex/geometry shaders */
    RN_ACCESS_STORAGE_READ,          /* storage image/buffer read in compute */
    RN_ACCESS_STORAGE_WRITE,         /* storage image/buffer written in compute */
    RN_ACCESS_STORAGE_RW,            /* storage read-modify-write in compute */
    RN_ACCESS_RESOLVE_DST,           /* MSAA resolve target (colour attachment stage) */
    RN_ACCESS_TRANSFER_SRC,          /* copied from (readback) */
    RN_ACCESS_TRANSFER_DST,          /* copied / cleared into */
    RN_ACCESS_UNIFORM_READ,          /* uniform buffer, any graphics or compute stage */
    RN_ACCESS_VERTEX_READ,           /* vertex/index buffer */
    RN_ACCESS_INDIRECT_READ,         /* indirect draw arguments */
    RN_ACCESS_STORAGE_READ_FRAGMENT, /* storage buffer/image read in vertex/fragment shaders */
    RN_ACCESS_COUNT
} rn_access;

typedef struct rn_access_info {
    VkPipelineStageFlags2 stage;
    VkAccessFlags2 access;
    VkImageLayout layout; /* for images */
    VkImageUsageFlags image_usage;
    VkBufferUsageFlags buffer_usage;
    bool writes;
    bool depth; /* depth/stencil aspect */
} rn_access_info;

/* The one definition of depth/stencil formats (the graph's layouts, image aspects, attachments):
 * any depth and/or stencil format; those with a stencil aspect; those with a depth aspect. */
bool rn_format_is_depth(VkFormat f);
bool rn_format_has_stencil(VkFormat f);
bool rn_format_has_depth(VkFormat f);

/* The accesses with load/store ops at vkCmdBeginRendering: COLOR_*, DEPTH_*, RESOLVE_DST. */
bool rn_access_is_attachment(rn_access a);

/* Stage/access/layout of an access; for depth accesses `depth` is set and the layout is the
 * depth/stencil one. */
rn_access_info rn_access_info_get(rn_access a);

typedef struct rn_barrier {
    uint32_t resource; /* resource index (not version) */
    VkPipelineStageFlags2 src_stage, dst_stage;
    VkAccessFlags2 src_access, dst_access;
    VkImageLayout old_layout, new_layout; /* images; UNDEFINED old = contents discarded */
} rn_barrier;

/* A pass's record step: ctx is the renderer's typed record context (rn_record_ctx: renderer,
 * frame, command buffer; opaque here), state the pass's persistent state given to
 * rn_graph_add_pass, data its per-frame data (rn_graph_pass_data; NULL if it took none). */
struct rn_record_ctx;
typedef void (*rn_graph_record_fn)(const struct rn_record_ctx *ctx, void *state, void *data);

#define RN_GRAPH_ARENA_BYTES 16384 /* per-frame pass data, all passes together */

/* What a pass's attachment access needs at vkCmdBeginRendering, derived by rn_graph_compile from
 * the declared accesses (rn_graph_attachment_ops). */
typedef struct rn_graph_attachment {
    rn_access access;
    /* LOAD when the access reads the previous version (COLOR_RW, DEPTH_RW, DEPTH_READ), CLEAR
     * when declared with rn_graph_write_clear, else DONT_CARE. */
    VkAttachmentLoadOp load;
    /* NONE for a read-only depth access (DEPTH_READ); STORE when a kept pass reads the version
     * produced, it is a frame output, or it is the last kept version of an imported image (its
     * contents outlive the frame); else DONT_CARE. */
    VkAttachmentStoreOp store;
    /* The layout of the resource during the pass (DEPTH_STENCIL_READ_ONLY_OPTIMAL for DEPTH_READ,
     * also when the pass samples the same image). */
    VkImageLayout layout;
    VkClearValue clear; /* for load == CLEAR */
} rn_graph_attachment;

typedef struct rn_graph_pass {
    char name[32];
    rn_graph_record_fn record;
    void *user;       /* the pass's persistent state */
    void *data;       /* its per-frame data, in the graph's arena */
    bool side_effect; /* never culled (e.g. readback copies, timestamps) */
    uint32_t access_count;
    struct {
        uint32_t resource;
        uint32_t version_in;  /* version read (or RN_GRAPH_NONE) */
        uint32_t version_out; /* version produced (or RN_GRAPH_NONE) */
        rn_access access;
        bool clear; /* declared with rn_graph_write_clear */
        VkClearValue clear_value;
        /* compile results, for attachment accesses (rn_graph_attachment_ops) */
        VkAttachmentLoadOp load;
        VkAttachmentStoreOp store;
        VkImageLayout layout;
    } accesses[RN_GRAPH_MAX_ACCESSES];
    /* compile results */
    bool culled;
    uint32_t barrier_count;
    rn_barrier barriers[RN_GRAPH_MAX_BARRIERS]; /* to place before the pass */
} rn_graph_pass;

typedef struct rn_graph_resource {
    char name[32];
    rn_res_kind kind;
    rn_image_desc image;
    uint64_t buffer_size;
    bool imported;               /* owned outside the graph; never aliased */
    VkImageLayout import_layout; /* layout it is in when the frame starts */
    VkImageLayout export_layout; /* layout to leave it in (UNDEFINED = don't care) */
    void *external;              /* imported: caller's handle (e.g. rn_image *) */
    /* compile results */
    VkImageUsageFlags usage; /* union over all accesses */
    VkBufferUsageFlags buffer_usage;
    uint32_t first_pass, last_pass; /* in execution order, RN_GRAPH_NONE if unused */
    uint32_t physical;              /* transient: slot index shared by aliases */
    bool used;
} rn_graph_resource;

typedef struct rn_graph {
    uint32_t pass_count, resource_count, version_count;
    uint32_t frame_width, frame_height; /* what RN_SIZE_* images are relative to; 0 = unset */
    rn_graph_pass passes[RN_GRAPH_MAX_PASSES];
    rn_graph_resource resources[RN_GRAPH_MAX_RESOURCES];
    struct {
        uint32_t resource;
        uint32_t writer;
        bool output;
    } versions[RN_GRAPH_MAX_VERSIONS];
    /* compile results */
    bool compiled; /* the last rn_graph_compile succeeded and nothing was declared since */
    uint32_t order_count;
    uint32_t order[RN_GRAPH_MAX_PASSES]; /* pass indices in execution order */
    uint32_t physical_count;             /* transient slots */
    /* Per physical slot: the union of its aliases' usage (create the image/buffer with these),
     * and the first resource placed in it, whose description is the slot's. */
    VkImageUsageFlags physical_usage[RN_GRAPH_MAX_RESOURCES];
    VkBufferUsageFlags physical_buffer_usage[RN_GRAPH_MAX_RESOURCES];
    uint32_t physical_resource[RN_GRAPH_MAX_RESOURCES];
    uint32_t final_barrier_count; /* export transitions after the last pass */
    rn_barrier final_barriers[RN_GRAPH_MAX_RESOURCES];
    char error[128]; /* first declaration/compile error */
    size_t arena_used;
    _Alignas(16) unsigned char arena[RN_GRAPH_ARENA_BYTES];
} rn_graph;

/* Start a new frame's declarations (the graph object is reused across frames). Clears the frame
 * size too. */
void rn_graph_reset(rn_graph *g);
/* The frame size that images declared with a relative size (rn_image_desc.rel) resolve against:
 * set it after rn_graph_reset, before declaring them (declaring one without it is an error). */
void rn_graph_set_frame_size(rn_graph *g, uint32_t width, uint32_t height);
/* The size of `rel` for this graph's frame (rounded up); 0x0 when no frame size is set. For
 * ABSOLUTE: the frame size. */
void rn_graph_rel_size(const rn_graph *g, rn_size_rel rel, uint32_t *width, uint32_t *height);

/* Declare a transient image/buffer; returns its first (empty) version. */
rn_res rn_graph_create_image(rn_graph *g, const char *name, const rn_image_desc *d);
rn_res rn_graph_create_buffer(rn_graph *g, const char *name, uint64_t size);
/* Declare an imported resource whose current contents are valid (version readable). */
rn_res rn_graph_import_image(rn_graph *g, const char *name, const rn_image_desc *d, void *external,
                             VkImageLayout current, VkImageLayout final_layout);
rn_res rn_graph_import_buffer(rn_graph *g, const char *name, uint64_t size, void *external);

uint32_t rn_graph_add_pass(rn_graph *g, const char *name, rn_graph_record_fn record, void *user);
void rn_graph_side_effect(rn_graph *g, uint32_t pass);
/* Per-frame data of a pass (what its record step needs from declare: resource handles, sizes,
 * modes), `size` zeroed bytes from the graph's arena, handed to its record callback and valid
 * until the next reset. NULL, with g->error, when the arena is full or the pass is invalid; a
 * second call returns the same block (size must not grow). */
void *rn_graph_pass_data(rn_graph *g, uint32_t pass, size_t size);
/* The same for a technique whose passes share one block: `size` zeroed bytes of the arena
 * (NULL with g->error when full), then attached to each pass that records from it. */
void *rn_graph_alloc(rn_graph *g, size_t size);
void rn_graph_pass_attach(rn_graph *g, uint32_t pass, void *data);
/* After compile: whether a pass runs (declared and not culled). */
bool rn_graph_pass_kept(const rn_graph *g, uint32_t pass);
/* Pass reads version r. */
void rn_graph_read(rn_graph *g, uint32_t pass, rn_res r, rn_access a);
/* Pass writes (or read-modify-writes) version r; returns the new version. */
rn_res rn_graph_write(rn_graph *g, uint32_t pass, rn_res r, rn_access a);
/* The same for COLOR_WRITE or DEPTH_WRITE, clearing the attachment to `clear` first (its load op
 * becomes CLEAR). */
rn_res rn_graph_write_clear(rn_graph *g, uint32_t pass, rn_res r, rn_access a, VkClearValue clear);
/* Mark a version as a frame output: the passes producing it are kept. */
void rn_graph_output(rn_graph *g, rn_res r);

uint32_t rn_graph_resource_of(const rn_graph *g, rn_res r);

/* Order, cull, derive barriers, assign physical slots. Returns false (with g->error) on a
 * malformed graph: reading an unwritten transient, a cycle, overflow of a limit. */
bool rn_graph_compile(rn_graph *g);

/* The attachment ops of `pass`'s attachment access (COLOR_*, DEPTH_*, RESOLVE_DST) to the
 * resource of `res` (any version of it: the one read or the one written) after a successful
 * rn_graph_compile. False when the pass is culled or has no attachment access to it, or the
 * graph is not compiled; *out is then untouched. */
bool rn_graph_attachment_ops(const rn_graph *g, uint32_t pass, rn_res res,
                             rn_graph_attachment *out);

typedef enum rn_graph_dump_format {
    RN_GRAPH_DUMP_TEXT = 0,
    RN_GRAPH_DUMP_DOT
} rn_graph_dump_format;

/* Write a compiled graph (rn_graph_dump.c): passes in execution order with their accesses and
 * the barriers before them, culled passes, resources with their physical slots, the export
 * transitions; or the same as a Graphviz digraph. */
void rn_graph_dump(const rn_graph *g, FILE *out, rn_graph_dump_format format);

#endif
