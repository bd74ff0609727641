/* pass_readback.c — frame step 13: copies only what the request needs into this pass's
 * host-visible readback buffer (grown on demand): the 8-bit view for PNG/JPEG; for EXR the HDR
 * colour, depth, normals and albedo the chosen layers need. Its finish decodes the copies into
 * the rn_frame the caller gets (half floats, octahedral normals, sqrt-encoded albedo, depth from
 * reverse Z, and the circle of confusion from depth). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rn_pass_util.h"

enum { RB_LDR = 0, RB_HDR, RB_DEPTH, RB_NORMAL, RB_ALBEDO, RB_MAX = 4 };

typedef struct readback_state {
    rn_buffer buf;
    float *half_lut;       /* 65536 entries: half -> float */
    float albedo_lut[256]; /* 8-bit G-buffer albedo code -> linear (albedo_decode) */
} readback_state;

/* The copy layout of a frame, from declare to record and finish. */
typedef struct readback_frame {
    uint32_t count;
    int what[RB_MAX];
    rn_res src[RB_MAX];
    VkFormat format[RB_MAX];
    VkDeviceSize offset[RB_MAX];
    rn_res dst;
} readback_frame;

static float half_to_float(uint16_t h) {
    uint32_t s = (h >> 15) & 1, e = (h >> 10) & 31, m = h & 1023;
    float v;
    if (e == 0) v = ldexpf((float)m, -24);
    else if (e == 31) v = m ? NAN : INFINITY;
    else v = ldexpf((float)(m | 1024), (int)e - 25);
    return s ? -v : v;
}

static void drop_caches(rn_renderer *r, void *state) {
    rn_buffer_destroy(&r->ctx, &((readback_state *)state)->buf);
}

static void destroy(rn_renderer *r, void *state) {
    readback_state *s = state;
    if (!s) return;
    drop_caches(r, s);
    free(s->half_lut);
    free(s);
}

static rn_status create(rn_renderer *r, void **state) {
    (void)r;
    readback_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    s->half_lut = rn_malloc(65536 * sizeof(float));
    if (!s->half_lut) {
        free(s);
        return RN_ERR_NO_MEMORY;
    }
    for (uint32_t i = 0; i < 65536; i++) s->half_lut[i] = half_to_float((uint16_t)i);
    for (int i = 0; i < 256; i++)
        s->albedo_lut[i] = (float)(i * i) / (255.f * 255.f); /* albedo_decode */
    *state = s;
    return RN_OK;
}

/* Bytes per texel of the formats the readback copies; 0 for one it cannot decode. */
static VkDeviceSize texel_size(VkFormat f) {
    switch (f) {
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
    case VK_FORMAT_R16G16B16A16_SNORM: return 8;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_D32_SFLOAT: return 4; /* the depth aspect */
    default: return 0;
    }
}

static void record(const rn_record_ctx *rc, void *state, void *data) {
    (void)state;
    const readback_frame *f = data;
    rn_renderer *r = rc->r;
    rn_buffer *buf = rn_graph_vk_buffer(r, f->dst);
    for (uint32_t i = 0; i < f->count; i++) {
        rn_image *img = rn_graph_vk_image(r, f->src[i]);
        VkBufferImageCopy c = {
            .bufferOffset = f->offset[i],
            .imageSubresource = {rn_format_is_depth(img->desc.format) ? VK_IMAGE_ASPECT_DEPTH_BIT
                                                                      : VK_IMAGE_ASPECT_COLOR_BIT,
                                 0, 0, 1},
            .imageExtent = {rc->fc->width, rc->fc->height, 1},
        };
        vkCmdCopyImageToBuffer(rc->cmd, img->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               buf->buffer, 1, &c);
    }
    /* make the copies visible to the host after the fence */
    VkMemoryBarrier2 mb = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2,
        .srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT,
        .srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT,
        .dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT,
        .dstAccessMask = VK_ACCESS_2_HOST_READ_BIT,
    };
    VkDependencyInfo di = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                           .memoryBarrierCount = 1,
                           .pMemoryBarriers = &mb};
    vkCmdPipelineBarrier2(rc->cmd, &di);
}

static rn_status ensure_buffer(rn_renderer *r, readback_state *s, VkDeviceSize size) {
    if (s->buf.buffer && s->buf.size >= size) return RN_OK;
    rn_buffer_destroy(&r->ctx, &s->buf);
    return rn_buffer_create(&r->ctx, size, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                            VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                VK_MEMORY_PROPERTY_HOST_COHERENT_BIT |
                                VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
                            "readback", &s->buf);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    readback_state *s = state;
    readback_frame *f = frame;
    f->count = 0;
    if (!fc->last_sub_frame) return RN_OK;
    rn_graph *g = fc->graph;
    const nc_frame_params *prm = fc->params;
    static const rn_bb_slot slot[] = {[RB_LDR] = RN_BB_LDR,
                                      [RB_HDR] = RN_BB_HDR,
                                      [RB_DEPTH] = RN_BB_DEPTH_RESOLVED,
                                      [RB_NORMAL] = RN_BB_NORMAL_RESOLVED,
                                      [RB_ALBEDO] = RN_BB_ALBEDO_RESOLVED};
    if (prm->format != NC_FORMAT_EXR) {
        f->what[f->count++] = RB_LDR;
    } else {
        uint32_t L = prm->exr_layers;
        if (L & NC_LAYER_RGBA) f->what[f->count++] = RB_HDR;
        if (L & (NC_LAYER_Z | NC_LAYER_COC)) f->what[f->count++] = RB_DEPTH;
        if (L & NC_LAYER_N) f->what[f->count++] = RB_NORMAL;
        if (L & NC_LAYER_ALBEDO) f->what[f->count++] = RB_ALBEDO;
    }
    VkDeviceSize off = 0;
    for (uint32_t i = 0; i < f->count; i++) {
        f->src[i] = rn_bb_get(fc, slot[f->what[i]]);
        uint32_t ri = rn_graph_resource_of(g, f->src[i]);
        if (ri == RN_GRAPH_NONE) {
            rn_logf(&fc->r->ctx.log, RN_LOG_ERROR, "readback: no pass provided %s",
                    rn_bb_names[slot[f->what[i]]]);
            return RN_ERR_INTERNAL;
        }
        f->format[i] = g->resources[ri].image.format;
        /* a slot's producer changed its format without teaching finish to decode it */
        if (NEVER(texel_size(f->format[i]) == 0)) return RN_ERR_INTERNAL;
        f->offset[i] = off;
        off += (VkDeviceSize)fc->width * fc->height * texel_size(f->format[i]);
        off = (off + 255) & ~(VkDeviceSize)255;
    }
    RN_TRY(ensure_buffer(fc->r, s, off));
    uint32_t p = rn_graph_add_pass(g, "readback", record, s);
    rn_graph_pass_attach(g, p, f);
    rn_graph_side_effect(g, p);
    for (uint32_t i = 0; i < f->count; i++) rn_graph_read(g, p, f->src[i], RN_ACCESS_TRANSFER_SRC);
    rn_res buf = rn_graph_import_buffer(g, "readback", s->buf.size, &s->buf);
    f->dst = rn_graph_write(g, p, buf, RN_ACCESS_TRANSFER_DST);
    rn_graph_output(g, f->dst);
    return RN_OK;
}

static void oct_decode(float x, float y, float n[3]) {
    float z = 1.f - fabsf(x) - fabsf(y);
    if (z < 0) {
        float ox = (1.f - fabsf(y)) * (x >= 0 ? 1.f : -1.f);
        float oy = (1.f - fabsf(x)) * (y >= 0 ? 1.f : -1.f);
        x = ox, y = oy;
    }
    float l = sqrtf(x * x + y * y + z * z);
    if (l <= 0) l = 1;
    n[0] = x / l, n[1] = y / l, n[2] = z / l;
}

/* Decode the mapped copies into the frame's host buffers. Sky pixels carry the zero codes
 * (cleared at 1x, written by the 4x resolve): albedo 0, and the normal the zero octahedral code
 * decodes to. */
static rn_status finish(void *state, void *frame, rn_frame_ctx *fc) {
    readback_state *s = state;
    const readback_frame *f = frame;
    if (!fc->last_sub_frame) return RN_OK;
    double t0 = rn_now_ms();
    rn_frame *out = fc->out;
    const uint8_t *base = s->buf.mem.mapped;
    size_t npx = (size_t)fc->width * fc->height;
    for (uint32_t i = 0; i < f->count; i++) {
        const uint8_t *src = base + f->offset[i];
        VkFormat fmt = f->format[i];
        switch (f->what[i]) {
        case RB_LDR:
            if (!(out->rgba8 = rn_malloc(npx * 4))) return RN_ERR_NO_MEMORY;
            memcpy(out->rgba8, src, npx * 4);
            break;
        case RB_HDR:
            if (!(out->hdr = rn_malloc(npx * 4 * sizeof(float)))) return RN_ERR_NO_MEMORY;
            if (fmt == VK_FORMAT_R32G32B32A32_SFLOAT) {
                memcpy(out->hdr, src, npx * 16);
            } else {
                const uint16_t *h = (const uint16_t *)src;
                for (size_t k = 0; k < npx * 4; k++) out->hdr[k] = s->half_lut[h[k]];
            }
            for (size_t k = 0; k < npx; k++) out->hdr[k * 4 + 3] = 1.f;
            break;
        case RB_DEPTH: {
            /* D32 at 1x (the G-buffer's), R32F at 4x (the light cull's) */
            const float *d = (const float *)src;
            if (!(out->depth = rn_malloc(npx * sizeof(float)))) return RN_ERR_NO_MEMORY;
            for (size_t k = 0; k < npx; k++)
                out->depth[k] = d[k] > 0.f ? fc->cam.near / d[k] : INFINITY;
            if (fc->params->exr_layers & NC_LAYER_COC) {
                if (!(out->coc = rn_malloc(npx * sizeof(float)))) return RN_ERR_NO_MEMORY;
                for (size_t k = 0; k < npx; k++)
                    out->coc[k] = rn_camera_coc_px(&fc->cam, out->depth[k], fc->height);
            }
            if (!(fc->params->exr_layers & NC_LAYER_Z)) {
                free(out->depth);
                out->depth = NULL;
            }
            break;
        }
        case RB_NORMAL:
            if (!(out->normal = rn_malloc(npx * 3 * sizeof(float)))) return RN_ERR_NO_MEMORY;
            if (fmt == VK_FORMAT_R16G16B16A16_SNORM) {
                const int16_t *h = (const int16_t *)src; /* max(c / 32767, -1) */
                for (size_t k = 0; k < npx; k++)
                    oct_decode(fmaxf(h[k * 4] / 32767.f, -1.f), fmaxf(h[k * 4 + 1] / 32767.f, -1.f),
                               &out->normal[k * 3]);
            } else {
                const uint16_t *h = (const uint16_t *)src; /* RGBA16F */
                for (size_t k = 0; k < npx; k++)
                    oct_decode(s->half_lut[h[k * 4]], s->half_lut[h[k * 4 + 1]],
                               &out->normal[k * 3]);
            }
            break;
        case RB_ALBEDO:
            if (!(out->albedo = rn_malloc(npx * 3 * sizeof(float)))) return RN_ERR_NO_MEMORY;
            for (size_t k = 0; k < npx; k++)
                for (int c = 0; c < 3; c++) out->albedo[k * 3 + c] = s->albedo_lut[src[k * 4 + c]];
            break;
        }
    }
    out->readback_ms = rn_now_ms() - t0;
    return RN_OK;
}

const rn_pass_desc rn_pass_readback = {
    .name = "readback",
    .reads = RN_BB_BIT(LDR) | RN_BB_BIT(HDR) | RN_BB_BIT(DEPTH_RESOLVED) |
             RN_BB_BIT(NORMAL_RESOLVED) | RN_BB_BIT(ALBEDO_RESOLVED),
    .frame_size = sizeof(readback_frame),
    .create = create,
    .declare = declare,
    .finish = finish,
    .drop_caches = drop_caches,
    .destroy = destroy,
};
