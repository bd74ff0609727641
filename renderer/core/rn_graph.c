/* rn_graph.c — the frame-graph compiler (CPU only; see rn_graph.h for the model).
 *
 * Each frame the renderer declares passes and versioned resources here; rn_graph_compile then
 * derives everything rn_graph_vk.c needs to record the frame: the execution order, which passes
 * are culled, the sync2 barriers before each pass and after the last one, the usage flags of
 * every image/buffer, the physical slots transient resources alias into, and the load/store ops
 * and layout of every attachment access (rn_graph_attachment_ops). Nothing here
 * touches a device, so all of it is unit-tested without a GPU (tests/unit/test_graph.c).
 *
 * Safe on any sequence of declaration calls: bad handles and full tables record the first error
 * in g->error and return RN_GRAPH_NONE, and rn_graph_compile then refuses the graph.
 */
#include "rn_graph.h"
#include "rn_fault.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* Access bits that are writes: a later dependency must make these available. */
#define RN_WRITE_ACCESS_MASK                                                                       \
    (VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |     \
     VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_SHADER_WRITE_BIT |                         \
     VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_HOST_WRITE_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT)

/* ---------------------------------------------------------------------------------------------
 * Access table
 * ------------------------------------------------------------------------------------------- */

rn_access_info rn_access_info_get(rn_access a) {
    rn_access_info i;
    memset(&i, 0, sizeof i);
    const VkPipelineStageFlags2 tests =
        VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    switch (a) {
    case RN_ACCESS_COLOR_WRITE:
    case RN_ACCESS_COLOR_RW:
    case RN_ACCESS_RESOLVE_DST:
        i.stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        i.access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
        /* Blending (and loadOp LOAD) reads the attachment. */
        if (a == RN_ACCESS_COLOR_RW) i.access |= VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT;
        i.layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        i.image_usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
        i.writes = true;
        break;
    case RN_ACCESS_DEPTH_WRITE:
    case RN_ACCESS_DEPTH_RW:
        /* Even a cleared depth buffer is read by the depth test after the clear. */
        i.stage = tests;
        i.access = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                   VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
        i.layout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
        i.image_usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
        i.writes = true;
        i.depth = true;
        break;
    case RN_ACCESS_DEPTH_READ:
        i.stage = tests;
        i.access = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
        i.layout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
        i.image_usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
        i.depth = true;
        break;
    case RN_ACCESS_SAMPLED_FRAGMENT:
    case RN_ACCESS_SAMPLED_COMPUTE:
    case RN_ACCESS_SAMPLED_VERTEX:
        i.stage = a == RN_ACCESS_SAMPLED_FRAGMENT ? VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT
                  : a == RN_ACCESS_SAMPLED_COMPUTE
                      ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
                      /* vertex, tessellation and geometry shaders,
                       * valid whichever of those features is on */
                      : VK_PIPELINE_STAGE_2_PRE_RASTERIZATION_SHADERS_BIT;
        i.access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
        /* Depth-format images are sampled in DEPTH_STENCIL_READ_ONLY_OPTIMAL instead; the
         * format is a property of the resource, so rn_graph_compile applies that. */
        i.layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        i.image_usage = VK_IMAGE_USAGE_SAMPLED_BIT;
        break;
    case RN_ACCESS_STORAGE_READ:
    case RN_ACCESS_STORAGE_WRITE:
    case RN_ACCESS_STORAGE_RW:
        i.stage = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
        i.access = a == RN_ACCESS_STORAGE_READ ? VK_ACCESS_2_SHADER_STORAGE_READ_BIT
                   : a == RN_ACCESS_STORAGE_WRITE
                       ? VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT
                       : VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
        i.layout = VK_IMAGE_LAYOUT_GENERAL;
        i.image_usage = VK_IMAGE_USAGE_STORAGE_BIT;
        i.buffer_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
        i.writes = a != RN_ACCESS_STORAGE_READ;
        break;
    case RN_ACCESS_STORAGE_READ_FRAGMENT:
        /* storage read by the vertex or fragment shaders of a draw */
        i.stage = VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
        i.access = VK_ACCESS_2_SHADER_STORAGE_READ_BIT;
        i.layout = VK_IMAGE_LAYOUT_GENERAL;
        i.image_usage = VK_IMAGE_USAGE_STORAGE_BIT;
        i.buffer_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
        break;
    case RN_ACCESS_TRANSFER_SRC:
        /* ALL_TRANSFER covers copies, blits, resolves and clears alike. */
        i.stage = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
        i.access = VK_ACCESS_2_TRANSFER_READ_BIT;
        i.layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        i.image_usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        i.buffer_usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
        break;
    case RN_ACCESS_TRANSFER_DST:
        i.stage = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
        i.access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        i.layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        i.image_usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        i.buffer_usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        i.writes = true;
        break;
    case RN_ACCESS_UNIFORM_READ:
        i.stage = VK_PIPELINE_STAGE_2_PRE_RASTERIZATION_SHADERS_BIT |
                  VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
        i.access = VK_ACCESS_2_UNIFORM_READ_BIT;
        i.buffer_usage = VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
        break;
    case RN_ACCESS_VERTEX_READ:
        i.stage = VK_PIPELINE_STAGE_2_VERTEX_INPUT_BIT;
        i.access = VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_INDEX_READ_BIT;
        i.buffer_usage = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
        break;
    case RN_ACCESS_INDIRECT_READ:
        i.stage = VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT;
        i.access = VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT;
        i.buffer_usage = VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
        break;
    case RN_ACCESS_COUNT:
    default: break;
    }
    return i;
}

bool rn_access_is_attachment(rn_access a) {
    switch (a) {
    case RN_ACCESS_COLOR_WRITE:
    case RN_ACCESS_COLOR_RW:
    case RN_ACCESS_DEPTH_WRITE:
    case RN_ACCESS_DEPTH_RW:
    case RN_ACCESS_DEPTH_READ:
    case RN_ACCESS_RESOLVE_DST: return true;
    default: return false;
    }
}

/* Whether access `a` makes sense on a resource of `kind` (images: attachments and sampling;
 * buffers: uniform/vertex/indirect; both: storage and transfer). */
static bool access_fits_kind(rn_access a, rn_res_kind kind) {
    switch (a) {
    case RN_ACCESS_STORAGE_READ:
    case RN_ACCESS_STORAGE_WRITE:
    case RN_ACCESS_STORAGE_RW:
    case RN_ACCESS_STORAGE_READ_FRAGMENT:
    case RN_ACCESS_TRANSFER_SRC:
    case RN_ACCESS_TRANSFER_DST: return true;
    case RN_ACCESS_UNIFORM_READ:
    case RN_ACCESS_VERTEX_READ:
    case RN_ACCESS_INDIRECT_READ: return kind == RN_RES_BUFFER;
    default: return kind == RN_RES_IMAGE;
    }
}

bool rn_format_is_depth(VkFormat f) {
    switch (f) {
    case VK_FORMAT_D16_UNORM:
    case VK_FORMAT_X8_D24_UNORM_PACK32:
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_S8_UINT:
    case VK_FORMAT_D16_UNORM_S8_UINT:
    case VK_FORMAT_D24_UNORM_S8_UINT:
    case VK_FORMAT_D32_SFLOAT_S8_UINT: return true;
    default: return false;
    }
}

bool rn_format_has_stencil(VkFormat f) {
    return f == VK_FORMAT_S8_UINT || f == VK_FORMAT_D16_UNORM_S8_UINT ||
           f == VK_FORMAT_D24_UNORM_S8_UINT || f == VK_FORMAT_D32_SFLOAT_S8_UINT;
}

bool rn_format_has_depth(VkFormat f) { return rn_format_is_depth(f) && f != VK_FORMAT_S8_UINT; }

/* ---------------------------------------------------------------------------------------------
 * Declaration
 * ------------------------------------------------------------------------------------------- */

/* Records the first error only: later ones are usually consequences of it. */
static void graph_fail(rn_graph *g, const char *fmt, ...) {
    if (g->error[0]) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(g->error, sizeof g->error, fmt, ap);
    va_end(ap);
    if (!g->error[0]) snprintf(g->error, sizeof g->error, "graph error");
}

static void copy_name(char dst[32], const char *src) {
    size_t n = 0;
    if (src)
        while (n < 31 && src[n]) n++;
    if (n) memcpy(dst, src, n);
    dst[n] = '\0';
}

void rn_graph_reset(rn_graph *g) {
    if (!g) return;
    memset(g, 0, sizeof *g);
}

void rn_graph_set_frame_size(rn_graph *g, uint32_t width, uint32_t height) {
    if (!g) return;
    if (!width || !height) {
        graph_fail(g, "frame size %ux%u is empty", width, height);
        return;
    }
    g->frame_width = width;
    g->frame_height = height;
}

void rn_graph_rel_size(const rn_graph *g, rn_size_rel rel, uint32_t *width, uint32_t *height) {
    /* Rounded up, so the texels of a reduced image cover every pixel of the frame. */
    uint32_t div = rel == RN_SIZE_HALF ? 2 : rel == RN_SIZE_QUARTER ? 4 : 1;
    uint32_t w = g ? g->frame_width : 0, h = g ? g->frame_height : 0;
    if (width) *width = (w + div - 1) / div;
    if (height) *height = (h + div - 1) / div;
}

static rn_res new_version(rn_graph *g, uint32_t resource, uint32_t writer) {
    if (g->version_count >= RN_GRAPH_MAX_VERSIONS) {
        graph_fail(g, "too many resource versions (max %d)", RN_GRAPH_MAX_VERSIONS);
        return RN_GRAPH_NONE;
    }
    uint32_t v = g->version_count++;
    g->versions[v].resource = resource;
    g->versions[v].writer = writer;
    g->versions[v].output = false;
    return v;
}

/* Declares resource + its first version, or records an error and returns RN_GRAPH_NONE. */
static rn_res new_resource(rn_graph *g, const char *name, rn_res_kind kind, const rn_image_desc *d,
                           uint64_t size, bool imported, void *external, VkImageLayout current,
                           VkImageLayout final_layout) {
    if (kind == RN_RES_IMAGE && !d) {
        graph_fail(g, "image '%.31s' declared without a description", name ? name : "");
        return RN_GRAPH_NONE;
    }
    if (g->resource_count >= RN_GRAPH_MAX_RESOURCES) {
        graph_fail(g, "too many resources (max %d) at '%.31s'", RN_GRAPH_MAX_RESOURCES,
                   name ? name : "");
        return RN_GRAPH_NONE;
    }
    if (g->version_count >= RN_GRAPH_MAX_VERSIONS) {
        graph_fail(g, "too many resource versions (max %d)", RN_GRAPH_MAX_VERSIONS);
        return RN_GRAPH_NONE;
    }
    if (kind == RN_RES_IMAGE && d->rel != RN_SIZE_ABSOLUTE) {
        if ((unsigned)d->rel >= RN_SIZE_REL_COUNT) {
            graph_fail(g, "image '%.31s' has an invalid relative size %u", name ? name : "",
                       (unsigned)d->rel);
            return RN_GRAPH_NONE;
        }
        if (!g->frame_width) {
            graph_fail(g, "image '%.31s' is sized relative to the frame, but no frame size is set",
                       name ? name : "");
            return RN_GRAPH_NONE;
        }
    }
    g->compiled = false;
    uint32_t ri = g->resource_count++;
    rn_graph_resource *res = &g->resources[ri];
    memset(res, 0, sizeof *res);
    copy_name(res->name, name);
    res->kind = kind;
    if (kind == RN_RES_IMAGE) {
        res->image = *d;
        /* Resolved now, so a pass can read the size it got at declare time; rel is kept for
         * the dump. */
        if (d->rel != RN_SIZE_ABSOLUTE)
            rn_graph_rel_size(g, d->rel, &res->image.width, &res->image.height);
        /* Normalise the "0 = 1" defaults so descriptions compare equal when aliasing. */
        if (!res->image.layers) res->image.layers = 1;
        if (!res->image.mips) res->image.mips = 1;
        if (!res->image.samples) res->image.samples = VK_SAMPLE_COUNT_1_BIT;
    }
    res->buffer_size = size;
    res->imported = imported;
    res->external = external;
    res->import_layout = kind == RN_RES_IMAGE ? current : VK_IMAGE_LAYOUT_UNDEFINED;
    res->export_layout = kind == RN_RES_IMAGE ? final_layout : VK_IMAGE_LAYOUT_UNDEFINED;
    res->first_pass = res->last_pass = RN_GRAPH_NONE;
    res->physical = RN_GRAPH_NONE;
    return new_version(g, ri, RN_GRAPH_NONE);
}

rn_res rn_graph_create_image(rn_graph *g, const char *name, const rn_image_desc *d) {
    if (!g) return RN_GRAPH_NONE;
    return new_resource(g, name, RN_RES_IMAGE, d, 0, false, NULL, VK_IMAGE_LAYOUT_UNDEFINED,
                        VK_IMAGE_LAYOUT_UNDEFINED);
}

rn_res rn_graph_create_buffer(rn_graph *g, const char *name, uint64_t size) {
    if (!g) return RN_GRAPH_NONE;
    return new_resource(g, name, RN_RES_BUFFER, NULL, size, false, NULL, VK_IMAGE_LAYOUT_UNDEFINED,
                        VK_IMAGE_LAYOUT_UNDEFINED);
}

rn_res rn_graph_import_image(rn_graph *g, const char *name, const rn_image_desc *d, void *external,
                             VkImageLayout current, VkImageLayout final_layout) {
    if (!g) return RN_GRAPH_NONE;
    return new_resource(g, name, RN_RES_IMAGE, d, 0, true, external, current, final_layout);
}

rn_res rn_graph_import_buffer(rn_graph *g, const char *name, uint64_t size, void *external) {
    if (!g) return RN_GRAPH_NONE;
    return new_resource(g, name, RN_RES_BUFFER, NULL, size, true, external,
                        VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_UNDEFINED);
}

uint32_t rn_graph_add_pass(rn_graph *g, const char *name, rn_graph_record_fn record, void *user) {
    if (!g) return RN_GRAPH_NONE;
    if (g->pass_count >= RN_GRAPH_MAX_PASSES) {
        graph_fail(g, "too many passes (max %d) at '%.31s'", RN_GRAPH_MAX_PASSES, name ? name : "");
        return RN_GRAPH_NONE;
    }
    g->compiled = false;
    rn_graph_pass *p = &g->passes[g->pass_count];
    memset(p, 0, sizeof *p);
    copy_name(p->name, name);
    p->record = record;
    p->user = user;
    return g->pass_count++;
}

void *rn_graph_alloc(rn_graph *g, size_t size) {
    if (!g) return NULL;
    size_t need = (size + 15) & ~(size_t)15;
    if (!size || need > sizeof g->arena - g->arena_used) {
        graph_fail(g, "%zu bytes of pass data do not fit the arena (%zu left)", size,
                   sizeof g->arena - g->arena_used);
        return NULL;
    }
    void *p = g->arena + g->arena_used;
    g->arena_used += need;
    memset(p, 0, need);
    return p;
}

void rn_graph_pass_attach(rn_graph *g, uint32_t pass, void *data) {
    if (!g) return;
    if (pass >= g->pass_count) {
        graph_fail(g, "pass_attach: invalid pass handle %u", pass);
        return;
    }
    g->passes[pass].data = data;
}

void *rn_graph_pass_data(rn_graph *g, uint32_t pass, size_t size) {
    if (!g) return NULL;
    if (pass >= g->pass_count) {
        graph_fail(g, "pass_data: invalid pass handle %u", pass);
        return NULL;
    }
    rn_graph_pass *p = &g->passes[pass];
    if (!p->data) p->data = rn_graph_alloc(g, size); /* a second call: the same block */
    return p->data;
}

bool rn_graph_pass_kept(const rn_graph *g, uint32_t pass) {
    return g && pass < g->pass_count && !g->passes[pass].culled;
}

void rn_graph_side_effect(rn_graph *g, uint32_t pass) {
    if (!g) return;
    if (pass >= g->pass_count) {
        graph_fail(g, "side_effect: invalid pass handle %u", pass);
        return;
    }
    g->passes[pass].side_effect = true;
}

uint32_t rn_graph_resource_of(const rn_graph *g, rn_res r) {
    if (!g || r >= g->version_count) return RN_GRAPH_NONE;
    return g->versions[r].resource;
}

/* Shared checks of read/write; returns the pass, or NULL after recording an error. */
static rn_graph_pass *check_access(rn_graph *g, const char *what, uint32_t pass, rn_res r,
                                   rn_access a) {
    if (pass >= g->pass_count) {
        graph_fail(g, "%s: invalid pass handle %u", what, pass);
        return NULL;
    }
    rn_graph_pass *p = &g->passes[pass];
    if (r >= g->version_count) {
        graph_fail(g, "%s: pass '%s' uses invalid resource handle %u", what, p->name, r);
        return NULL;
    }
    if ((unsigned)a >= RN_ACCESS_COUNT) {
        graph_fail(g, "%s: pass '%s' uses invalid access %u", what, p->name, (unsigned)a);
        return NULL;
    }
    const rn_graph_resource *res = &g->resources[g->versions[r].resource];
    if (!access_fits_kind(a, res->kind)) {
        graph_fail(g, "%s: pass '%s': access %u does not apply to %s '%s'", what, p->name,
                   (unsigned)a, res->kind == RN_RES_IMAGE ? "image" : "buffer", res->name);
        return NULL;
    }
    if (res->kind == RN_RES_IMAGE && res->image.format != VK_FORMAT_UNDEFINED) {
        bool depth_fmt = rn_format_is_depth(res->image.format);
        bool depth_acc = rn_access_info_get(a).depth;
        bool color_acc =
            a == RN_ACCESS_COLOR_WRITE || a == RN_ACCESS_COLOR_RW || a == RN_ACCESS_RESOLVE_DST;
        if ((depth_acc && !depth_fmt) || (color_acc && depth_fmt)) {
            graph_fail(g, "%s: pass '%s': %s access to %s image '%s'", what, p->name,
                       depth_acc ? "depth" : "colour", depth_fmt ? "depth" : "colour", res->name);
            return NULL;
        }
    }
    if (p->access_count >= RN_GRAPH_MAX_ACCESSES) {
        graph_fail(g, "%s: pass '%s' has too many accesses (max %d)", what, p->name,
                   RN_GRAPH_MAX_ACCESSES);
        return NULL;
    }
    g->compiled = false;
    return p;
}

void rn_graph_read(rn_graph *g, uint32_t pass, rn_res r, rn_access a) {
    if (!g) return;
    rn_graph_pass *p = check_access(g, "read", pass, r, a);
    if (!p) return;
    if (rn_access_info_get(a).writes) {
        graph_fail(g, "read: pass '%s' declares writing access %u as a read of '%s'", p->name,
                   (unsigned)a, g->resources[g->versions[r].resource].name);
        return;
    }
    uint32_t i = p->access_count++;
    memset(&p->accesses[i], 0, sizeof p->accesses[i]);
    p->accesses[i].resource = g->versions[r].resource;
    p->accesses[i].version_in = r;
    p->accesses[i].version_out = RN_GRAPH_NONE;
    p->accesses[i].access = a;
}

static rn_res write_access(rn_graph *g, uint32_t pass, rn_res r, rn_access a,
                           const VkClearValue *clear) {
    rn_graph_pass *p = check_access(g, clear ? "write_clear" : "write", pass, r, a);
    if (!p) return RN_GRAPH_NONE;
    uint32_t res = g->versions[r].resource;
    if (!rn_access_info_get(a).writes) {
        graph_fail(g, "write: pass '%s' declares read-only access %u as a write of '%s'", p->name,
                   (unsigned)a, g->resources[res].name);
        return RN_GRAPH_NONE;
    }
    /* Versions of one resource form a chain: only its tip may be written, or two passes would
     * both claim to produce "the next" contents. */
    for (uint32_t v = r + 1; v < g->version_count; v++) {
        if (g->versions[v].resource == res) {
            graph_fail(g, "write: pass '%s' writes an old version of '%s'", p->name,
                       g->resources[res].name);
            return RN_GRAPH_NONE;
        }
    }
    rn_res out = new_version(g, res, pass);
    if (out == RN_GRAPH_NONE) return RN_GRAPH_NONE;
    bool rw = a == RN_ACCESS_COLOR_RW || a == RN_ACCESS_DEPTH_RW || a == RN_ACCESS_STORAGE_RW;
    uint32_t i = p->access_count++;
    memset(&p->accesses[i], 0, sizeof p->accesses[i]);
    p->accesses[i].resource = res;
    p->accesses[i].version_in = rw ? r : RN_GRAPH_NONE;
    p->accesses[i].version_out = out;
    p->accesses[i].access = a;
    if (clear) {
        p->accesses[i].clear = true;
        p->accesses[i].clear_value = *clear;
    }
    return out;
}

rn_res rn_graph_write(rn_graph *g, uint32_t pass, rn_res r, rn_access a) {
    if (!g) return RN_GRAPH_NONE;
    return write_access(g, pass, r, a, NULL);
}

rn_res rn_graph_write_clear(rn_graph *g, uint32_t pass, rn_res r, rn_access a, VkClearValue clear) {
    if (!g) return RN_GRAPH_NONE;
    /* Only a write that discards the previous contents can start with a clear: an RW access
     * loads them, and a resolve or transfer has no load op. */
    if (a != RN_ACCESS_COLOR_WRITE && a != RN_ACCESS_DEPTH_WRITE) {
        graph_fail(g, "write_clear: access %u cannot clear (COLOR_WRITE or DEPTH_WRITE only)",
                   (unsigned)a);
        return RN_GRAPH_NONE;
    }
    return write_access(g, pass, r, a, &clear);
}

void rn_graph_output(rn_graph *g, rn_res r) {
    if (!g) return;
    if (r >= g->version_count) {
        graph_fail(g, "output: invalid resource handle %u", r);
        return;
    }
    g->versions[r].output = true;
}

/* ---------------------------------------------------------------------------------------------
 * Compilation
 * ------------------------------------------------------------------------------------------- */

/* What the barrier walk knows about one resource between passes. */
typedef struct res_state {
    VkImageLayout layout;
    /* Source scope a new dependency must include to be ordered after the latest write (or
     * layout transition), and the write accesses to make available. */
    VkPipelineStageFlags2 wstage;
    VkAccessFlags2 waccess;
    /* Stages that read since that write: a write or transition must wait for them (WAR). */
    VkPipelineStageFlags2 rstage;
    /* Where that write is already visible, so further reads there need no barrier. */
    VkPipelineStageFlags2 vis_stage;
    VkAccessFlags2 vis_access;
    bool started;
} res_state;

/* The per-resource merge of one pass's accesses. */
typedef struct merged_access {
    uint32_t resource;
    VkPipelineStageFlags2 stage;
    VkAccessFlags2 access;
    VkImageLayout layout;
    bool writes;
} merged_access;

static VkImageLayout access_layout(const rn_graph *g, uint32_t resource, rn_access a) {
    const rn_graph_resource *res = &g->resources[resource];
    if (res->kind != RN_RES_IMAGE) return VK_IMAGE_LAYOUT_UNDEFINED;
    rn_access_info info = rn_access_info_get(a);
    /* A depth image sampled in the read-only depth layout can also be depth-tested in the same
     * pass (e.g. soft particles, deferred lighting with depth-bounds style culling). */
    if (info.image_usage == VK_IMAGE_USAGE_SAMPLED_BIT && rn_format_is_depth(res->image.format))
        return VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL;
    return info.layout;
}

static bool desc_equal(const rn_graph_resource *a, const rn_graph_resource *b) {
    if (a->kind != b->kind) return false;
    if (a->kind == RN_RES_BUFFER) return a->buffer_size == b->buffer_size;
    return a->image.format == b->image.format && a->image.width == b->image.width &&
           a->image.height == b->image.height && a->image.layers == b->image.layers &&
           a->image.mips == b->image.mips && a->image.samples == b->image.samples;
}

static void clear_results(rn_graph *g) {
    g->compiled = false;
    for (uint32_t p = 0; p < g->pass_count; p++) {
        rn_graph_pass *pp = &g->passes[p];
        pp->culled = false;
        pp->barrier_count = 0;
        for (uint32_t i = 0; i < pp->access_count; i++) {
            pp->accesses[i].load = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
            pp->accesses[i].store = VK_ATTACHMENT_STORE_OP_DONT_CARE;
            pp->accesses[i].layout = VK_IMAGE_LAYOUT_UNDEFINED;
        }
    }
    for (uint32_t r = 0; r < g->resource_count; r++) {
        rn_graph_resource *res = &g->resources[r];
        res->usage = 0;
        res->buffer_usage = 0;
        res->first_pass = res->last_pass = RN_GRAPH_NONE;
        res->physical = RN_GRAPH_NONE;
        res->used = false;
    }
    g->order_count = 0;
    g->physical_count = 0;
    g->final_barrier_count = 0;
}

/* Keeps side-effect passes and producers of outputs, then everything they read from. */
static void cull(rn_graph *g, bool kept[RN_GRAPH_MAX_PASSES]) {
    uint32_t stack[RN_GRAPH_MAX_PASSES], n = 0;
    memset(kept, 0, sizeof(bool) * RN_GRAPH_MAX_PASSES);
    for (uint32_t p = 0; p < g->pass_count; p++)
        if (g->passes[p].side_effect) kept[p] = true, stack[n++] = p;
    for (uint32_t v = 0; v < g->version_count; v++) {
        uint32_t w = g->versions[v].writer;
        if (g->versions[v].output && w != RN_GRAPH_NONE && !kept[w]) kept[w] = true, stack[n++] = w;
    }
    while (n) {
        const rn_graph_pass *p = &g->passes[stack[--n]];
        for (uint32_t i = 0; i < p->access_count; i++) {
            uint32_t vin = p->accesses[i].version_in;
            if (vin == RN_GRAPH_NONE) continue;
            uint32_t w = g->versions[vin].writer;
            if (w != RN_GRAPH_NONE && !kept[w]) kept[w] = true, stack[n++] = w;
        }
    }
    for (uint32_t p = 0; p < g->pass_count; p++) g->passes[p].culled = !kept[p];
}

/* Dependency edges between kept passes, as predecessor bit sets (RN_GRAPH_MAX_PASSES = 64). */
static void build_edges(const rn_graph *g, const bool kept[RN_GRAPH_MAX_PASSES],
                        uint64_t preds[RN_GRAPH_MAX_PASSES]) {
    _Static_assert(RN_GRAPH_MAX_PASSES <= 64, "predecessor sets are 64-bit masks");
    /* prev[v]: the version of the same resource that v replaced. */
    uint32_t prev[RN_GRAPH_MAX_VERSIONS], tip[RN_GRAPH_MAX_RESOURCES];
    for (uint32_t r = 0; r < g->resource_count; r++) tip[r] = RN_GRAPH_NONE;
    for (uint32_t v = 0; v < g->version_count; v++) {
        uint32_t r = g->versions[v].resource;
        prev[v] = tip[r];
        tip[r] = v;
    }
    /* Bit set of kept passes reading each version (RW accesses included). */
    uint64_t readers[RN_GRAPH_MAX_VERSIONS];
    memset(readers, 0, sizeof(uint64_t) * g->version_count);
    for (uint32_t p = 0; p < g->pass_count; p++) {
        if (!kept[p]) continue;
        for (uint32_t i = 0; i < g->passes[p].access_count; i++) {
            uint32_t vin = g->passes[p].accesses[i].version_in;
            if (vin != RN_GRAPH_NONE) readers[vin] |= 1ull << p;
        }
    }
    memset(preds, 0, sizeof(uint64_t) * RN_GRAPH_MAX_PASSES);
    for (uint32_t p = 0; p < g->pass_count; p++) {
        if (!kept[p]) continue;
        const rn_graph_pass *pp = &g->passes[p];
        for (uint32_t i = 0; i < pp->access_count; i++) {
            uint32_t vin = pp->accesses[i].version_in, vout = pp->accesses[i].version_out;
            if (vin != RN_GRAPH_NONE) { /* RAW */
                uint32_t w = g->versions[vin].writer;
                if (w != RN_GRAPH_NONE) preds[p] |= 1ull << w;
            }
            if (vout != RN_GRAPH_NONE && prev[vout] != RN_GRAPH_NONE) {
                uint32_t old = prev[vout];
                uint32_t w = g->versions[old].writer;
                if (w != RN_GRAPH_NONE && kept[w]) preds[p] |= 1ull << w; /* WAW */
                preds[p] |= readers[old];                                 /* WAR */
            }
        }
        preds[p] &= ~(1ull << p); /* a pass reading what it overwrites is not a cycle */
    }
}

/* Kahn's algorithm, always taking the earliest-declared ready pass. */
static bool topo_order(rn_graph *g, const bool kept[RN_GRAPH_MAX_PASSES],
                       const uint64_t preds[RN_GRAPH_MAX_PASSES]) {
    uint64_t remaining = 0;
    for (uint32_t p = 0; p < g->pass_count; p++)
        if (kept[p]) remaining |= 1ull << p;
    while (remaining) {
        uint32_t pick = RN_GRAPH_NONE;
        for (uint32_t p = 0; p < g->pass_count; p++) {
            if ((remaining >> p & 1) && !(preds[p] & remaining)) {
                pick = p;
                break;
            }
        }
        if (pick == RN_GRAPH_NONE) {
            for (uint32_t p = 0; p < g->pass_count; p++) {
                if (remaining >> p & 1) {
                    graph_fail(g, "dependency cycle through pass '%s'", g->passes[p].name);
                    break;
                }
            }
            return false;
        }
        remaining &= ~(1ull << pick);
        g->order[g->order_count++] = pick;
    }
    return true;
}

/* Merges a pass's accesses per resource; false (with an error) on conflicting layouts. */
static bool merge_accesses(rn_graph *g, const rn_graph_pass *p, merged_access *m, uint32_t *count) {
    uint32_t n = 0;
    for (uint32_t i = 0; i < p->access_count; i++) {
        uint32_t r = p->accesses[i].resource;
        rn_access_info info = rn_access_info_get(p->accesses[i].access);
        VkImageLayout layout = access_layout(g, r, p->accesses[i].access);
        uint32_t k = 0;
        while (k < n && m[k].resource != r) k++;
        if (k == n) {
            m[n].resource = r;
            m[n].stage = 0;
            m[n].access = 0;
            m[n].layout = layout;
            m[n].writes = false;
            n++;
        } else if (m[k].layout != layout) {
            graph_fail(g, "pass '%s' needs '%s' in two layouts (%d and %d)", p->name,
                       g->resources[r].name, (int)m[k].layout, (int)layout);
            return false;
        }
        m[k].stage |= info.stage;
        m[k].access |= info.access;
        m[k].writes |= info.writes;
    }
    *count = n;
    return true;
}

/* Decides the barrier (if any) placing access `m` after state `s`, and advances `s`. */
static bool barrier_for(res_state *s, const merged_access *m, rn_barrier *b) {
    bool need = false, transition = m->layout != s->layout;
    VkPipelineStageFlags2 src_stage = 0;
    VkAccessFlags2 src_access = 0;
    if (transition || m->writes) {
        /* Layout transitions are writes too: both wait on the last write and all reads since. */
        src_stage = s->wstage | s->rstage;
        src_access = s->waccess;
        need = transition || src_stage != 0;
    } else if (s->wstage && ((m->stage & ~s->vis_stage) || (m->access & ~s->vis_access))) {
        src_stage = s->wstage;
        src_access = s->waccess;
        need = true;
    }
    if (need) {
        b->src_stage = src_stage;
        b->dst_stage = m->stage;
        b->src_access = src_access;
        b->dst_access = m->access;
        b->old_layout = s->layout;
        b->new_layout = m->layout;
    }
    if (m->writes) {
        s->wstage = m->stage;
        s->waccess = m->access & RN_WRITE_ACCESS_MASK;
        s->rstage = 0;
        s->vis_stage = 0;
        s->vis_access = 0;
    } else if (transition) {
        /* Later dependencies chain through this pass's stages; the transition and the write
         * before it were made available by this barrier. */
        s->wstage = m->stage;
        s->waccess = 0;
        s->rstage = m->stage;
        s->vis_stage = m->stage;
        s->vis_access = m->access;
    } else {
        if (need) {
            s->vis_stage |= m->stage;
            s->vis_access |= m->access;
        }
        s->rstage |= m->stage;
    }
    s->layout = m->layout;
    return need;
}

/* Greedy slot assignment in order of first use. alias_prev[r] gets the resource that used r's
 * slot just before r (RN_GRAPH_NONE for a fresh slot). */
static void assign_slots(rn_graph *g, uint32_t alias_prev[RN_GRAPH_MAX_RESOURCES]) {
    uint32_t byfirst[RN_GRAPH_MAX_RESOURCES], n = 0;
    uint32_t slot_last[RN_GRAPH_MAX_RESOURCES], slot_tail[RN_GRAPH_MAX_RESOURCES];
    for (uint32_t r = 0; r < g->resource_count; r++) {
        alias_prev[r] = RN_GRAPH_NONE;
        const rn_graph_resource *res = &g->resources[r];
        if (res->imported || !res->used) continue;
        /* insertion sort by (first_pass, declaration) */
        uint32_t k = n++;
        while (k > 0 && g->resources[byfirst[k - 1]].first_pass > res->first_pass) {
            byfirst[k] = byfirst[k - 1];
            k--;
        }
        byfirst[k] = r;
    }
    for (uint32_t i = 0; i < n; i++) {
        uint32_t r = byfirst[i];
        rn_graph_resource *res = &g->resources[r];
        uint32_t slot = RN_GRAPH_NONE;
        for (uint32_t s = 0; s < g->physical_count; s++) {
            if (slot_last[s] < res->first_pass &&
                desc_equal(&g->resources[g->physical_resource[s]], res)) {
                slot = s;
                break;
            }
        }
        if (slot == RN_GRAPH_NONE) {
            slot = g->physical_count++;
            g->physical_resource[slot] = r;
            g->physical_usage[slot] = 0;
            g->physical_buffer_usage[slot] = 0;
            slot_tail[slot] = RN_GRAPH_NONE;
        }
        alias_prev[r] = slot_tail[slot];
        slot_tail[slot] = r;
        slot_last[slot] = res->last_pass;
        res->physical = slot;
        g->physical_usage[slot] |= res->usage;
        g->physical_buffer_usage[slot] |= res->buffer_usage;
    }
}

/* Load and store ops of the kept passes' attachment accesses. Contents are loaded only where
 * the access reads them, and stored only where something after the pass can see them: a kept
 * reader of the version produced, a frame output, or the image an imported resource is left
 * with (it outlives the frame). Anything else is DONT_CARE, which tilers need not write back. */
static void derive_attachment_ops(rn_graph *g, const bool kept[RN_GRAPH_MAX_PASSES]) {
    bool read[RN_GRAPH_MAX_VERSIONS];
    uint32_t last_kept[RN_GRAPH_MAX_RESOURCES]; /* last version a kept pass wrote */
    memset(read, 0, sizeof(bool) * g->version_count);
    for (uint32_t r = 0; r < g->resource_count; r++) last_kept[r] = RN_GRAPH_NONE;
    for (uint32_t p = 0; p < g->pass_count; p++) {
        if (!kept[p]) continue;
        for (uint32_t i = 0; i < g->passes[p].access_count; i++) {
            uint32_t vin = g->passes[p].accesses[i].version_in;
            if (vin != RN_GRAPH_NONE) read[vin] = true;
        }
    }
    /* Versions are numbered in creation order and only a chain's tip is written: the last
     * kept writer's version is the resource's final contents. */
    for (uint32_t v = 0; v < g->version_count; v++) {
        uint32_t w = g->versions[v].writer;
        if (w != RN_GRAPH_NONE && kept[w]) last_kept[g->versions[v].resource] = v;
    }
    for (uint32_t p = 0; p < g->pass_count; p++) {
        if (!kept[p]) continue;
        rn_graph_pass *pp = &g->passes[p];
        for (uint32_t i = 0; i < pp->access_count; i++) {
            rn_access a = pp->accesses[i].access;
            if (!rn_access_is_attachment(a)) continue;
            uint32_t r = pp->accesses[i].resource, vout = pp->accesses[i].version_out;
            pp->accesses[i].layout = access_layout(g, r, a);
            if (a == RN_ACCESS_COLOR_RW || a == RN_ACCESS_DEPTH_RW || a == RN_ACCESS_DEPTH_READ)
                pp->accesses[i].load = VK_ATTACHMENT_LOAD_OP_LOAD;
            else if (pp->accesses[i].clear) pp->accesses[i].load = VK_ATTACHMENT_LOAD_OP_CLEAR;
            else pp->accesses[i].load = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
            if (vout == RN_GRAPH_NONE) /* read-only depth: nothing written, nothing to store */
                pp->accesses[i].store = VK_ATTACHMENT_STORE_OP_NONE;
            else if (read[vout] || g->versions[vout].output ||
                     (g->resources[r].imported && last_kept[r] == vout))
                pp->accesses[i].store = VK_ATTACHMENT_STORE_OP_STORE;
            else pp->accesses[i].store = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        }
    }
}

bool rn_graph_attachment_ops(const rn_graph *g, uint32_t pass, rn_res res,
                             rn_graph_attachment *out) {
    if (!g || !out || !g->compiled || pass >= g->pass_count || g->passes[pass].culled) return false;
    uint32_t r = rn_graph_resource_of(g, res);
    if (r == RN_GRAPH_NONE) return false;
    const rn_graph_pass *p = &g->passes[pass];
    for (uint32_t i = 0; i < p->access_count; i++) {
        if (p->accesses[i].resource != r || !rn_access_is_attachment(p->accesses[i].access))
            continue;
        out->access = p->accesses[i].access;
        out->load = p->accesses[i].load;
        out->store = p->accesses[i].store;
        out->layout = p->accesses[i].layout;
        out->clear = p->accesses[i].clear_value;
        return true;
    }
    return false;
}

bool rn_graph_compile(rn_graph *g) {
    if (!g) return false;
    if (g->error[0]) return false;      /* a declaration already failed */
    if (rn_fault_hit(RN_FAULT_GRAPH)) { /* tests: the renderer's answer to its own bug */
        snprintf(g->error, sizeof g->error, "injected compile failure (rn_fault)");
        return false;
    }
    clear_results(g);

    /* Reading a transient before anything wrote it is a declaration bug, culled or not. */
    for (uint32_t p = 0; p < g->pass_count; p++) {
        const rn_graph_pass *pp = &g->passes[p];
        for (uint32_t i = 0; i < pp->access_count; i++) {
            uint32_t vin = pp->accesses[i].version_in;
            if (vin == RN_GRAPH_NONE) continue;
            const rn_graph_resource *res = &g->resources[g->versions[vin].resource];
            if (g->versions[vin].writer == RN_GRAPH_NONE && !res->imported) {
                graph_fail(g, "pass '%s' reads '%s' before anything writes it", pp->name,
                           res->name);
                return false;
            }
        }
    }

    bool kept[RN_GRAPH_MAX_PASSES];
    uint64_t preds[RN_GRAPH_MAX_PASSES];
    cull(g, kept);
    build_edges(g, kept, preds);
    if (!topo_order(g, kept, preds)) return false;

    /* Usage and lifetimes over the kept passes. */
    for (uint32_t o = 0; o < g->order_count; o++) {
        const rn_graph_pass *pp = &g->passes[g->order[o]];
        for (uint32_t i = 0; i < pp->access_count; i++) {
            rn_graph_resource *res = &g->resources[pp->accesses[i].resource];
            rn_access_info info = rn_access_info_get(pp->accesses[i].access);
            if (res->kind == RN_RES_IMAGE) res->usage |= info.image_usage;
            else res->buffer_usage |= info.buffer_usage;
            if (!res->used) res->first_pass = o;
            res->last_pass = o;
            res->used = true;
        }
    }

    uint32_t alias_prev[RN_GRAPH_MAX_RESOURCES];
    assign_slots(g, alias_prev);

    /* Barriers. */
    res_state st[RN_GRAPH_MAX_RESOURCES];
    memset(st, 0, sizeof(res_state) * g->resource_count);
    for (uint32_t r = 0; r < g->resource_count; r++) {
        const rn_graph_resource *res = &g->resources[r];
        st[r].layout = VK_IMAGE_LAYOUT_UNDEFINED;
        if (res->imported) {
            /* Frame boundary: whatever touched it before this frame is unknown. */
            st[r].layout = res->import_layout;
            st[r].wstage = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
            st[r].waccess = VK_ACCESS_2_MEMORY_WRITE_BIT;
        }
    }
    for (uint32_t o = 0; o < g->order_count; o++) {
        rn_graph_pass *pp = &g->passes[g->order[o]];
        merged_access m[RN_GRAPH_MAX_ACCESSES];
        uint32_t mc = 0;
        if (!merge_accesses(g, pp, m, &mc)) return false;
        for (uint32_t k = 0; k < mc; k++) {
            uint32_t r = m[k].resource;
            res_state *s = &st[r];
            if (!s->started && !g->resources[r].imported && alias_prev[r] != RN_GRAPH_NONE) {
                /* Reusing an alias's memory: discard its contents (layout UNDEFINED) but wait
                 * for everything it did, or its last pass could still be reading/writing. */
                const res_state *ps = &st[alias_prev[r]];
                s->wstage = ps->wstage | ps->rstage;
                s->waccess = ps->waccess;
            }
            s->started = true;
            rn_barrier b;
            if (!barrier_for(s, &m[k], &b)) continue;
            if (pp->barrier_count >= RN_GRAPH_MAX_BARRIERS) { /* cannot happen: accesses < 32 */
                graph_fail(g, "pass '%s' needs too many barriers", pp->name);
                return false;
            }
            b.resource = r;
            pp->barriers[pp->barrier_count++] = b;
        }
    }

    derive_attachment_ops(g, kept);

    /* Export transitions after the last pass. */
    for (uint32_t r = 0; r < g->resource_count; r++) {
        const rn_graph_resource *res = &g->resources[r];
        if (!res->imported || res->kind != RN_RES_IMAGE ||
            res->export_layout == VK_IMAGE_LAYOUT_UNDEFINED)
            continue;
        const res_state *s = &st[r];
        if (!res->used && s->layout == res->export_layout) continue;
        rn_barrier *b = &g->final_barriers[g->final_barrier_count++];
        b->resource = r;
        b->src_stage = s->wstage | s->rstage;
        b->src_access = s->waccess;
        b->dst_stage = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        b->dst_access = VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;
        b->old_layout = s->layout;
        b->new_layout = res->export_layout;
    }
    g->compiled = true;
    return true;
}
