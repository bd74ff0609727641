/* rn_graph_dump.c — a compiled frame graph as text or Graphviz dot (`nocturne render --graph`):
 * passes in execution order with what each reads and writes (attachments with their derived
 * load/store ops) and the barriers placed before it, culled passes, and the transient resources
 * with their size (relative to the frame, where declared so) and the physical slot each was
 * given (resources sharing a slot share one image). CPU only, like the compiler. */
#include <stdio.h>

#include "rn_graph.h"

static const char *const access_names[RN_ACCESS_COUNT] = {
    [RN_ACCESS_COLOR_WRITE] = "color-write",
    [RN_ACCESS_COLOR_RW] = "color-rw",
    [RN_ACCESS_DEPTH_WRITE] = "depth-write",
    [RN_ACCESS_DEPTH_RW] = "depth-rw",
    [RN_ACCESS_DEPTH_READ] = "depth-read",
    [RN_ACCESS_SAMPLED_FRAGMENT] = "sampled-fragment",
    [RN_ACCESS_SAMPLED_COMPUTE] = "sampled-compute",
    [RN_ACCESS_SAMPLED_VERTEX] = "sampled-vertex",
    [RN_ACCESS_STORAGE_READ] = "storage-read",
    [RN_ACCESS_STORAGE_WRITE] = "storage-write",
    [RN_ACCESS_STORAGE_RW] = "storage-rw",
    [RN_ACCESS_RESOLVE_DST] = "resolve-dst",
    [RN_ACCESS_TRANSFER_SRC] = "transfer-src",
    [RN_ACCESS_TRANSFER_DST] = "transfer-dst",
    [RN_ACCESS_UNIFORM_READ] = "uniform-read",
    [RN_ACCESS_VERTEX_READ] = "vertex-read",
    [RN_ACCESS_INDIRECT_READ] = "indirect-read",
    [RN_ACCESS_STORAGE_READ_FRAGMENT] = "storage-read-fragment",
};

static const char *access_name(rn_access a) {
    return (unsigned)a < RN_ACCESS_COUNT && access_names[a] ? access_names[a] : "?";
}

static const char *layout_name(VkImageLayout l) {
    switch (l) {
    case VK_IMAGE_LAYOUT_UNDEFINED: return "undefined";
    case VK_IMAGE_LAYOUT_GENERAL: return "general";
    case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL: return "color-attachment";
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL: return "depth-attachment";
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL: return "depth-read-only";
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL: return "shader-read";
    case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL: return "transfer-src";
    case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL: return "transfer-dst";
    default: return "other";
    }
}

static const char *load_name(VkAttachmentLoadOp op) {
    switch (op) {
    case VK_ATTACHMENT_LOAD_OP_LOAD: return "load";
    case VK_ATTACHMENT_LOAD_OP_CLEAR: return "clear";
    case VK_ATTACHMENT_LOAD_OP_DONT_CARE: return "dont-care";
    default: return "?";
    }
}

static const char *store_name(VkAttachmentStoreOp op) {
    switch (op) {
    case VK_ATTACHMENT_STORE_OP_STORE: return "store";
    case VK_ATTACHMENT_STORE_OP_DONT_CARE: return "dont-care";
    case VK_ATTACHMENT_STORE_OP_NONE: return "none";
    default: return "?";
    }
}

static const char *rel_name(rn_size_rel rel) {
    switch (rel) {
    case RN_SIZE_FULL: return "full";
    case RN_SIZE_HALF: return "half";
    case RN_SIZE_QUARTER: return "quarter";
    default: return "?";
    }
}

/* The formats the renderer uses; others print their number. */
static const char *format_name(VkFormat f, char buf[16]) {
    switch (f) {
    case VK_FORMAT_R8_UNORM: return "R8";
    case VK_FORMAT_R8G8B8A8_UNORM: return "RGBA8";
    case VK_FORMAT_R8G8B8A8_SRGB: return "RGBA8_SRGB";
    case VK_FORMAT_R16G16B16A16_SNORM: return "RGBA16_SNORM";
    case VK_FORMAT_R16G16B16A16_SFLOAT: return "RGBA16F";
    case VK_FORMAT_R32_SFLOAT: return "R32F";
    case VK_FORMAT_R32G32_SFLOAT: return "RG32F";
    case VK_FORMAT_R32G32B32A32_SFLOAT: return "RGBA32F";
    case VK_FORMAT_D16_UNORM: return "D16";
    case VK_FORMAT_D32_SFLOAT: return "D32F";
    case VK_FORMAT_D24_UNORM_S8_UINT: return "D24S8";
    case VK_FORMAT_D32_SFLOAT_S8_UINT: return "D32FS8";
    case VK_FORMAT_S8_UINT: return "S8";
    default: snprintf(buf, 16, "format %d", (int)f); return buf;
    }
}

static void describe_resource(FILE *out, const rn_graph_resource *res) {
    char fb[16];
    if (res->kind == RN_RES_BUFFER) {
        fprintf(out, "buffer %llu bytes", (unsigned long long)res->buffer_size);
        return;
    }
    const rn_image_desc *d = &res->image;
    fprintf(out, "%ux%u %s", d->width, d->height, format_name(d->format, fb));
    if (d->rel != RN_SIZE_ABSOLUTE) fprintf(out, " (%s)", rel_name(d->rel));
    if (d->samples > 1) fprintf(out, " x%d samples", (int)d->samples);
    if (d->layers > 1) fprintf(out, " %u layers", d->layers);
    if (d->mips > 1) fprintf(out, " %u mips", d->mips);
}

static void dump_text(const rn_graph *g, FILE *out) {
    uint32_t culled = 0, imported = 0, transient = 0;
    for (uint32_t p = 0; p < g->pass_count; p++) culled += g->passes[p].culled;
    for (uint32_t r = 0; r < g->resource_count; r++) {
        imported += g->resources[r].imported;
        transient += !g->resources[r].imported && g->resources[r].used;
    }
    fprintf(out,
            "frame graph: %u passes (%u culled), %u resources (%u imported), %u transient in %u "
            "slots\n",
            g->pass_count, culled, g->resource_count, imported, transient, g->physical_count);
    for (uint32_t i = 0; i < g->order_count; i++) {
        const rn_graph_pass *p = &g->passes[g->order[i]];
        fprintf(out, "%2u. %s%s\n", i + 1, p->name, p->side_effect ? " (side effect)" : "");
        for (uint32_t b = 0; b < p->barrier_count; b++) {
            const rn_barrier *br = &p->barriers[b];
            const rn_graph_resource *res = &g->resources[br->resource];
            if (res->kind == RN_RES_BUFFER) fprintf(out, "      barrier %-20s memory\n", res->name);
            else
                fprintf(out, "      barrier %-20s %s -> %s\n", res->name,
                        layout_name(br->old_layout), layout_name(br->new_layout));
        }
        for (uint32_t a = 0; a < p->access_count; a++) {
            uint32_t r = p->accesses[a].resource;
            bool writes = p->accesses[a].version_out != RN_GRAPH_NONE;
            rn_access acc = p->accesses[a].access;
            fprintf(out, "      %-7s %-20s %s", writes ? "writes" : "reads", g->resources[r].name,
                    access_name(acc));
            if (rn_access_is_attachment(acc))
                fprintf(out, " (load %s, store %s)", load_name(p->accesses[a].load),
                        store_name(p->accesses[a].store));
            fprintf(out, "\n");
        }
    }
    for (uint32_t p = 0; p < g->pass_count; p++)
        if (g->passes[p].culled) fprintf(out, "culled: %s\n", g->passes[p].name);
    fprintf(out, "resources:\n");
    for (uint32_t r = 0; r < g->resource_count; r++) {
        const rn_graph_resource *res = &g->resources[r];
        fprintf(out, "  %-20s ", res->name);
        describe_resource(out, res);
        if (res->imported) fprintf(out, ", imported");
        else if (!res->used) fprintf(out, ", unused");
        else
            fprintf(out, ", slot %u, passes %u..%u", res->physical, res->first_pass + 1,
                    res->last_pass + 1);
        fprintf(out, "\n");
    }
    for (uint32_t b = 0; b < g->final_barrier_count; b++) {
        const rn_barrier *br = &g->final_barriers[b];
        fprintf(out, "export %-20s %s -> %s\n", g->resources[br->resource].name,
                layout_name(br->old_layout), layout_name(br->new_layout));
    }
}

/* Passes are boxes (dashed when culled), resources ellipses (filled when imported); an edge
 * from a resource to the pass reading it, from a pass to the resource it writes. */
static void dump_dot(const rn_graph *g, FILE *out) {
    fprintf(out, "digraph frame {\n  rankdir=LR;\n  node [fontname=\"monospace\"];\n");
    for (uint32_t p = 0; p < g->pass_count; p++) {
        const rn_graph_pass *ps = &g->passes[p];
        fprintf(out, "  p%u [shape=box, label=\"%s\"%s];\n", p, ps->name,
                ps->culled ? ", style=dashed" : "");
    }
    for (uint32_t r = 0; r < g->resource_count; r++) {
        const rn_graph_resource *res = &g->resources[r];
        char fb[16];
        fprintf(out, "  r%u [shape=ellipse, label=\"%s\\n", r, res->name);
        if (res->kind == RN_RES_BUFFER)
            fprintf(out, "%llu bytes", (unsigned long long)res->buffer_size);
        else
            fprintf(out, "%ux%u %s", res->image.width, res->image.height,
                    format_name(res->image.format, fb));
        if (res->kind == RN_RES_IMAGE && res->image.rel != RN_SIZE_ABSOLUTE)
            fprintf(out, " (%s)", rel_name(res->image.rel));
        if (!res->imported && res->used) fprintf(out, "\\nslot %u", res->physical);
        fprintf(out, "\"%s];\n", res->imported ? ", style=filled" : "");
    }
    for (uint32_t p = 0; p < g->pass_count; p++) {
        const rn_graph_pass *ps = &g->passes[p];
        for (uint32_t a = 0; a < ps->access_count; a++) {
            uint32_t r = ps->accesses[a].resource;
            rn_access acc = ps->accesses[a].access;
            const char *an = access_name(acc);
            bool in = ps->accesses[a].version_in != RN_GRAPH_NONE,
                 outv = ps->accesses[a].version_out != RN_GRAPH_NONE;
            /* A kept pass's load/store ops go on the edge of what it produces (read-only depth:
             * on the edge it reads). */
            char ops[48] = "";
            if (rn_access_is_attachment(acc) && !ps->culled)
                snprintf(ops, sizeof ops, "\\nload %s, store %s", load_name(ps->accesses[a].load),
                         store_name(ps->accesses[a].store));
            if (in) fprintf(out, "  r%u -> p%u [label=\"%s%s\"];\n", r, p, an, outv ? "" : ops);
            if (outv) fprintf(out, "  p%u -> r%u [label=\"%s%s\"];\n", p, r, an, ops);
        }
    }
    fprintf(out, "}\n");
}

void rn_graph_dump(const rn_graph *g, FILE *out, rn_graph_dump_format format) {
    if (format == RN_GRAPH_DUMP_DOT) dump_dot(g, out);
    else dump_text(g, out);
}
