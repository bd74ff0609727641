/* pass_readback.c — frame step 13: copies only what the request needs into the host-visible
 * readback buffer: the 8-bit view for PNG/JPEG; for EXR the HDR colour, depth, normals and
 * albedo the chosen layers need. The copy layout is recorded in the frame context for
 * rn_renderer.c to convert. */
#include "rn_pass_util.h"

typedef struct readback_state {
    rn_frame_ctx *fc;
    rn_res src[4];
    rn_res dst;
} readback_state;

static rn_status create(rn_renderer *r, void **state) {
    (void)r;
    readback_state *s = calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    *state = s;
    return RN_OK;
}

static void record(void *user, void *cmdp) {
    readback_state *s = user;
    VkCommandBuffer cmd = cmdp;
    rn_frame_ctx *fc = s->fc;
    rn_renderer *r = fc->r;
    rn_buffer *buf = rn_graph_vk_buffer(r, s->dst);
    for (uint32_t i = 0; i < fc->readback_count; i++) {
        rn_image *img = rn_graph_vk_image(r, s->src[i]);
        VkBufferImageCopy c = {
            .bufferOffset = fc->readback_offset[i],
            .imageSubresource = {rn_format_is_depth(img->desc.format) ? VK_IMAGE_ASPECT_DEPTH_BIT
                                                                      : VK_IMAGE_ASPECT_COLOR_BIT,
                                 0, 0, 1},
            .imageExtent = {fc->width, fc->height, 1},
        };
        vkCmdCopyImageToBuffer(cmd, img->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf->buffer,
                               1, &c);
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
    vkCmdPipelineBarrier2(cmd, &di);
}

static void declare(void *state, rn_frame_ctx *fc) {
    readback_state *s = state;
    s->fc = fc;
    fc->readback_count = 0;
    if (fc->sub_frame + 1 < fc->sub_frames) return;
    rn_graph *g = fc->graph;
    uint32_t p = rn_graph_add_pass(g, "readback", record, s);
    rn_graph_side_effect(g, p);
    const nc_frame_params *prm = fc->params;
    rn_res want[4];
    uint32_t n = 0;
    if (prm->format != NC_FORMAT_EXR) {
        want[n++] = fc->bb.ldr;
    } else {
        uint32_t L = prm->exr_layers;
        if (L & NC_LAYER_RGBA) want[n++] = fc->bb.hdr;
        if (L & (NC_LAYER_Z | NC_LAYER_COC)) want[n++] = fc->bb.depth_resolved;
        if (L & NC_LAYER_N) want[n++] = fc->bb.normal_resolved;
        if (L & NC_LAYER_ALBEDO) want[n++] = fc->bb.albedo_resolved;
    }
    VkDeviceSize off = 0;
    for (uint32_t i = 0; i < n; i++) {
        s->src[i] = want[i];
        rn_graph_read(g, p, want[i], RN_ACCESS_TRANSFER_SRC);
        const rn_graph_resource *res = &g->resources[rn_graph_resource_of(g, want[i])];
        fc->readback_format[i] = res->image.format;
        fc->readback_res[i] = want[i];
        fc->readback_offset[i] = off;
        VkDeviceSize texel = rn_readback_texel_size(res->image.format);
        off += (VkDeviceSize)fc->width * fc->height * texel;
        off = (off + 255) & ~(VkDeviceSize)255;
    }
    fc->readback_count = n;
    fc->readback_size = off;
    s->dst = fc->bb.readback = rn_graph_write(g, p, fc->bb.readback, RN_ACCESS_TRANSFER_DST);
    rn_graph_output(g, s->dst);
}

static void destroy(rn_renderer *r, void *state) {
    (void)r;
    free(state);
}

const rn_pass_desc rn_pass_readback = {"readback", create, declare, destroy};
