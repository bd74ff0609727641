/* rn_resources.c — device memory sub-allocation (64 MiB blocks per memory type, first-fit free
 * lists, so no resource ever gets its own VkDeviceMemory), images, buffers, one-shot command
 * buffers and image barriers. */
#include <stdio.h>
#include <string.h>

#include "rn_internal.h"

static uint32_t find_type(const rn_ctx *ctx, uint32_t bits, VkMemoryPropertyFlags want) {
    for (uint32_t i = 0; i < ctx->mem_props.memoryTypeCount; i++)
        if ((bits & (1u << i)) && (ctx->mem_props.memoryTypes[i].propertyFlags & want) == want)
            return i;
    return UINT32_MAX;
}

static bool block_take(rn_mem_block *b, VkDeviceSize size, VkDeviceSize align,
                       VkDeviceSize *offset) {
    for (uint32_t i = 0; i < b->free_count; i++) {
        VkDeviceSize start = (b->free[i].offset + align - 1) & ~(align - 1);
        VkDeviceSize end = b->free[i].offset + b->free[i].size;
        if (start + size > end) continue;
        VkDeviceSize head = start - b->free[i].offset, tail = end - (start + size);
        if (head && tail) {
            if (b->free_count >= RN_MEM_MAX_FREE) continue;
            memmove(&b->free[i + 2], &b->free[i + 1], (b->free_count - i - 1) * sizeof b->free[0]);
            b->free[i].size = head;
            b->free[i + 1].offset = start + size;
            b->free[i + 1].size = tail;
            b->free_count++;
        } else if (head) {
            b->free[i].size = head;
        } else if (tail) {
            b->free[i].offset = start + size;
            b->free[i].size = tail;
        } else {
            memmove(&b->free[i], &b->free[i + 1], (b->free_count - i - 1) * sizeof b->free[0]);
            b->free_count--;
        }
        *offset = start;
        return true;
    }
    return false;
}

static void block_give(rn_mem_block *b, VkDeviceSize offset, VkDeviceSize size) {
    uint32_t i = 0;
    while (i < b->free_count && b->free[i].offset < offset) i++;
    /* merge with neighbours */
    bool merged_prev = i > 0 && b->free[i - 1].offset + b->free[i - 1].size == offset;
    bool merged_next = i < b->free_count && offset + size == b->free[i].offset;
    if (merged_prev && merged_next) {
        b->free[i - 1].size += size + b->free[i].size;
        memmove(&b->free[i], &b->free[i + 1], (b->free_count - i - 1) * sizeof b->free[0]);
        b->free_count--;
    } else if (merged_prev) {
        b->free[i - 1].size += size;
    } else if (merged_next) {
        b->free[i].offset = offset;
        b->free[i].size += size;
    } else if (b->free_count < RN_MEM_MAX_FREE) {
        memmove(&b->free[i + 1], &b->free[i], (b->free_count - i) * sizeof b->free[0]);
        b->free[i].offset = offset;
        b->free[i].size = size;
        b->free_count++;
    } /* else: the range leaks until the block empties; the free list is large enough in practice */
}

rn_status rn_mem_alloc(rn_ctx *ctx, const VkMemoryRequirements *req, VkMemoryPropertyFlags want,
                       rn_alloc *out) {
    memset(out, 0, sizeof *out);
    out->block = UINT32_MAX;
    uint32_t type = find_type(ctx, req->memoryTypeBits, want);
    if (type == UINT32_MAX && (want & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT))
        type = find_type(ctx, req->memoryTypeBits, want & ~VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (type == UINT32_MAX) {
        rn_logf(&ctx->log, RN_LOG_ERROR, "no memory type for bits 0x%x flags 0x%x",
                req->memoryTypeBits, want);
        return RN_ERR_UNSUPPORTED;
    }
    VkDeviceSize align = req->alignment;
    VkDeviceSize gran = ctx->props.limits.bufferImageGranularity;
    if (gran > align) align = gran; /* images and buffers share blocks */
    if (align == 0) align = 1;
    /* every allocation counts for the fault injection, sub-allocations included (only a few
     * create blocks) */
    if (rn_fault_hit(RN_FAULT_VULKAN))
        return rn_vk_fail(ctx, VK_ERROR_OUT_OF_DEVICE_MEMORY, "rn_mem_alloc (injected)", __FILE__,
                          __LINE__);
    rn_allocator *A = &ctx->alloc;
    for (uint32_t i = 0; i < A->block_count; i++) {
        rn_mem_block *b = &A->blocks[i];
        if (!b->memory || b->type_index != type) continue;
        VkDeviceSize off;
        if (block_take(b, req->size, align, &off)) {
            out->block = i;
            out->offset = off;
            out->size = req->size;
            out->mapped = b->mapped ? (uint8_t *)b->mapped + off : NULL;
            b->live++;
            A->bytes_live += req->size;
            return RN_OK;
        }
    }
    /* new block: a dedicated size for huge requests, else the standard block */
    uint32_t slot = UINT32_MAX;
    for (uint32_t i = 0; i < A->block_count; i++)
        if (!A->blocks[i].memory) {
            slot = i;
            break;
        }
    if (slot == UINT32_MAX) {
        if (A->block_count >= RN_MEM_MAX_BLOCKS) {
            rn_logf(&ctx->log, RN_LOG_ERROR, "device memory: block table full");
            return RN_ERR_NO_MEMORY;
        }
        slot = A->block_count++;
    }
    rn_mem_block *b = &A->blocks[slot];
    memset(b, 0, sizeof *b);
    VkDeviceSize size = req->size > RN_MEM_BLOCK_SIZE ? req->size : RN_MEM_BLOCK_SIZE;
    VkMemoryAllocateInfo ai = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
        .allocationSize = size,
        .memoryTypeIndex = type,
    };
    RN_VK(ctx, RN_FAULT_VK(vkAllocateMemory(ctx->device, &ai, NULL, &b->memory)));
    RN_NAME(ctx, VK_OBJECT_TYPE_DEVICE_MEMORY, b->memory, "memory block %u (type %u)", slot, type);
    b->size = size;
    b->type_index = type;
    if (ctx->mem_props.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
        VkResult r = vkMapMemory(ctx->device, b->memory, 0, VK_WHOLE_SIZE, 0, &b->mapped);
        if (r != VK_SUCCESS) {
            vkFreeMemory(ctx->device, b->memory, NULL);
            b->memory = VK_NULL_HANDLE;
            return rn_vk_fail(ctx, r, "vkMapMemory", __FILE__, __LINE__);
        }
    }
    b->free_count = 1;
    b->free[0].offset = 0;
    b->free[0].size = size;
    A->bytes_reserved += size;
    VkDeviceSize off;
    if (NEVER(!block_take(b, req->size, align, &off))) return RN_ERR_INTERNAL; /* fresh block */
    out->block = slot;
    out->offset = off;
    out->size = req->size;
    out->mapped = b->mapped ? (uint8_t *)b->mapped + off : NULL;
    b->live++;
    A->bytes_live += req->size;
    return RN_OK;
}

void rn_mem_free(rn_ctx *ctx, rn_alloc *a) {
    if (!a || a->block == UINT32_MAX || a->size == 0) return;
    rn_allocator *A = &ctx->alloc;
    rn_mem_block *b = &A->blocks[a->block];
    block_give(b, a->offset, a->size);
    A->bytes_live -= a->size;
    if (--b->live == 0 && b->size > RN_MEM_BLOCK_SIZE) {
        /* huge dedicated blocks go back to the driver at once */
        vkFreeMemory(ctx->device, b->memory, NULL);
        A->bytes_reserved -= b->size;
        memset(b, 0, sizeof *b);
    }
    memset(a, 0, sizeof *a);
    a->block = UINT32_MAX;
}

uint32_t rn_mem_release_empty(rn_ctx *ctx) {
    /* Empty standard blocks stay between frames (the next frame's transients take them again
     * without a driver call); on lavapipe each one is host memory, so when idle they go back. */
    rn_allocator *A = &ctx->alloc;
    uint32_t freed = 0;
    for (uint32_t i = 0; i < A->block_count; i++) {
        rn_mem_block *b = &A->blocks[i];
        if (!b->memory || b->live) continue;
        vkFreeMemory(ctx->device, b->memory, NULL);
        A->bytes_reserved -= b->size;
        memset(b, 0, sizeof *b);
        freed++;
    }
    while (A->block_count && !A->blocks[A->block_count - 1].memory) A->block_count--;
    return freed;
}

void rn_allocator_destroy(rn_ctx *ctx) {
    rn_allocator *A = &ctx->alloc;
    for (uint32_t i = 0; i < A->block_count; i++)
        if (A->blocks[i].memory) vkFreeMemory(ctx->device, A->blocks[i].memory, NULL);
    memset(A, 0, sizeof *A);
}

/* rn_image_create; with cube its layers cube faces (6 a cube, square): a cube-compatible image
 * whose view is a cube array (rn_image_create_cubes); with depth_3d > 0 a 3D image that deep
 * (rn_image_create_3d). */
static rn_status image_create(rn_ctx *ctx, const rn_image_desc *d, bool cube, uint32_t depth_3d,
                              VkImageUsageFlags usage, const char *name, rn_image *out) {
    rn_status st = RN_OK;
    memset(out, 0, sizeof *out);
    out->mem.block = UINT32_MAX;
    out->desc = *d;
    if (!out->desc.layers) out->desc.layers = 1;
    if (!out->desc.mips) out->desc.mips = 1;
    if (!out->desc.samples) out->desc.samples = VK_SAMPLE_COUNT_1_BIT;
    out->usage = usage;
    bool depth = rn_format_is_depth(d->format);
    out->aspect = depth ? (rn_format_has_depth(d->format) ? VK_IMAGE_ASPECT_DEPTH_BIT : 0) |
                              (rn_format_has_stencil(d->format) ? VK_IMAGE_ASPECT_STENCIL_BIT : 0)
                        : VK_IMAGE_ASPECT_COLOR_BIT;
    VkImageCreateInfo ici = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO,
        .imageType = depth_3d ? VK_IMAGE_TYPE_3D : VK_IMAGE_TYPE_2D,
        .format = d->format,
        .extent = {d->width, d->height, depth_3d ? depth_3d : 1},
        .mipLevels = out->desc.mips,
        .arrayLayers = out->desc.layers,
        .samples = out->desc.samples,
        .tiling = VK_IMAGE_TILING_OPTIMAL,
        .usage = usage,
        .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED,
        .flags = cube ? VK_IMAGE_CREATE_CUBE_COMPATIBLE_BIT : 0,
    };
    if (NEVER(cube && (out->desc.layers % 6 || d->width != d->height))) return RN_ERR_INTERNAL;
    RN_VK_GOTO(ctx, RN_FAULT_VK(vkCreateImage(ctx->device, &ici, NULL, &out->image)), st);
    RN_NAME(ctx, VK_OBJECT_TYPE_IMAGE, out->image, "%s", name);
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(ctx->device, out->image, &req);
    if ((st = rn_mem_alloc(ctx, &req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &out->mem)) != RN_OK)
        goto fail;
    RN_VK_GOTO(ctx,
               vkBindImageMemory(ctx->device, out->image, ctx->alloc.blocks[out->mem.block].memory,
                                 out->mem.offset),
               st);
    VkImageViewCreateInfo vci = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO,
        .image = out->image,
        .viewType = cube                   ? VK_IMAGE_VIEW_TYPE_CUBE_ARRAY
                    : depth_3d             ? VK_IMAGE_VIEW_TYPE_3D
                    : out->desc.layers > 1 ? VK_IMAGE_VIEW_TYPE_2D_ARRAY
                                           : VK_IMAGE_VIEW_TYPE_2D,
        .format = d->format,
        .subresourceRange = {out->aspect, 0, out->desc.mips, 0, out->desc.layers},
    };
    if (usage &
        (VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT)) {
        RN_VK_GOTO(ctx, RN_FAULT_VK(vkCreateImageView(ctx->device, &vci, NULL, &out->view)), st);
        RN_NAME(ctx, VK_OBJECT_TYPE_IMAGE_VIEW, out->view, "%s view", name);
        if (depth && rn_format_has_depth(d->format) && (usage & VK_IMAGE_USAGE_SAMPLED_BIT)) {
            vci.subresourceRange.aspectMask = VK_IMAGE_ASPECT_DEPTH_BIT;
            RN_VK_GOTO(ctx, vkCreateImageView(ctx->device, &vci, NULL, &out->depth_view), st);
            RN_NAME(ctx, VK_OBJECT_TYPE_IMAGE_VIEW, out->depth_view, "%s depth view", name);
        }
        if (out->desc.layers == 1 && !depth_3d && (usage & VK_IMAGE_USAGE_SAMPLED_BIT) &&
            out->desc.samples == VK_SAMPLE_COUNT_1_BIT &&
            (!depth || rn_format_has_depth(d->format))) {
            vci.viewType = VK_IMAGE_VIEW_TYPE_2D_ARRAY;
            vci.subresourceRange.aspectMask =
                depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
            RN_VK_GOTO(ctx, vkCreateImageView(ctx->device, &vci, NULL, &out->array_view), st);
            RN_NAME(ctx, VK_OBJECT_TYPE_IMAGE_VIEW, out->array_view, "%s array view", name);
        }
        if (out->desc.layers > 1 && !cube) {
            for (uint32_t l = 0; l < out->desc.layers && l < RN_IMAGE_MAX_LAYER_VIEWS; l++) {
                vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
                vci.subresourceRange = (VkImageSubresourceRange){out->aspect, 0, 1, l, 1};
                RN_VK_GOTO(ctx, vkCreateImageView(ctx->device, &vci, NULL, &out->layer_views[l]),
                           st);
                RN_NAME(ctx, VK_OBJECT_TYPE_IMAGE_VIEW, out->layer_views[l], "%s layer %u", name,
                        l);
            }
        }
    }
    return RN_OK;
fail:
    rn_image_destroy(ctx, out);
    return st;
}

rn_status rn_image_create(rn_ctx *ctx, const rn_image_desc *d, VkImageUsageFlags usage,
                          const char *name, rn_image *out) {
    return image_create(ctx, d, false, 0, usage, name, out);
}

rn_status rn_image_create_cubes(rn_ctx *ctx, const rn_image_desc *d, VkImageUsageFlags usage,
                                const char *name, rn_image *out) {
    return image_create(ctx, d, true, 0, usage, name, out);
}

rn_status rn_image_create_3d(rn_ctx *ctx, const rn_image_desc *d, uint32_t depth,
                             VkImageUsageFlags usage, const char *name, rn_image *out) {
    return image_create(ctx, d, false, depth ? depth : 1, usage, name, out);
}

void rn_image_destroy(rn_ctx *ctx, rn_image *img) {
    if (!img || !ctx->device) return;
    for (uint32_t l = 0; l < RN_IMAGE_MAX_LAYER_VIEWS; l++)
        if (img->layer_views[l]) vkDestroyImageView(ctx->device, img->layer_views[l], NULL);
    if (img->depth_view) vkDestroyImageView(ctx->device, img->depth_view, NULL);
    if (img->array_view) vkDestroyImageView(ctx->device, img->array_view, NULL);
    if (img->view) vkDestroyImageView(ctx->device, img->view, NULL);
    if (img->image) vkDestroyImage(ctx->device, img->image, NULL);
    rn_mem_free(ctx, &img->mem);
    memset(img, 0, sizeof *img);
    img->mem.block = UINT32_MAX;
}

rn_status rn_buffer_create(rn_ctx *ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                           VkMemoryPropertyFlags mem, const char *name, rn_buffer *out) {
    rn_status st = RN_OK;
    memset(out, 0, sizeof *out);
    out->mem.block = UINT32_MAX;
    out->size = size;
    VkBufferCreateInfo bci = {
        .sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
        .size = size ? size : 16,
        .usage = usage,
    };
    RN_VK_GOTO(ctx, RN_FAULT_VK(vkCreateBuffer(ctx->device, &bci, NULL, &out->buffer)), st);
    RN_NAME(ctx, VK_OBJECT_TYPE_BUFFER, out->buffer, "%s", name);
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx->device, out->buffer, &req);
    if ((st = rn_mem_alloc(ctx, &req, mem, &out->mem)) != RN_OK) goto fail;
    RN_VK_GOTO(ctx,
               vkBindBufferMemory(ctx->device, out->buffer,
                                  ctx->alloc.blocks[out->mem.block].memory, out->mem.offset),
               st);
    return RN_OK;
fail:
    rn_buffer_destroy(ctx, out);
    return st;
}

void rn_buffer_destroy(rn_ctx *ctx, rn_buffer *b) {
    if (!b || !ctx->device) return;
    if (b->buffer) vkDestroyBuffer(ctx->device, b->buffer, NULL);
    rn_mem_free(ctx, &b->mem);
    memset(b, 0, sizeof *b);
    b->mem.block = UINT32_MAX;
}

rn_status rn_cmd_begin_once(rn_ctx *ctx, VkCommandBuffer *cmd) {
    VkCommandBufferAllocateInfo ai = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
        .commandPool = ctx->cmd_pool,
        .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
        .commandBufferCount = 1,
    };
    RN_VK(ctx, RN_FAULT_VK(vkAllocateCommandBuffers(ctx->device, &ai, cmd)));
    VkCommandBufferBeginInfo bi = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
        .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT,
    };
    VkResult r = vkBeginCommandBuffer(*cmd, &bi);
    if (r != VK_SUCCESS) {
        vkFreeCommandBuffers(ctx->device, ctx->cmd_pool, 1, cmd);
        return rn_vk_fail(ctx, r, "vkBeginCommandBuffer", __FILE__, __LINE__);
    }
    return RN_OK;
}

rn_status rn_cmd_end_once(rn_ctx *ctx, VkCommandBuffer cmd) {
    rn_status st = RN_OK;
    RN_VK_GOTO(ctx, vkEndCommandBuffer(cmd), st);
    VkSubmitInfo si = {
        .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cmd};
    RN_VK_GOTO(ctx, vkResetFences(ctx->device, 1, &ctx->fence), st);
    RN_VK_GOTO(ctx, vkQueueSubmit(ctx->queue, 1, &si, ctx->fence), st);
    if ((st = rn_wait_fence(ctx)) != RN_OK && ctx->device_hung)
        return st; /* still pending on a hung device: the pool frees it when it is destroyed */
fail:
    vkFreeCommandBuffers(ctx->device, ctx->cmd_pool, 1, &cmd);
    return st;
}

void rn_cmd_image_barrier(VkCommandBuffer cmd, const rn_image *img, VkPipelineStageFlags2 src_stage,
                          VkAccessFlags2 src_access, VkImageLayout old_layout,
                          VkPipelineStageFlags2 dst_stage, VkAccessFlags2 dst_access,
                          VkImageLayout new_layout) {
    VkImageMemoryBarrier2 b = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2,
        .srcStageMask = src_stage,
        .srcAccessMask = src_access,
        .dstStageMask = dst_stage,
        .dstAccessMask = dst_access,
        .oldLayout = old_layout,
        .newLayout = new_layout,
        .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
        .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
        .image = img->image,
        .subresourceRange = {img->aspect, 0, VK_REMAINING_MIP_LEVELS, 0, VK_REMAINING_ARRAY_LAYERS},
    };
    VkDependencyInfo di = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                           .imageMemoryBarrierCount = 1,
                           .pImageMemoryBarriers = &b};
    vkCmdPipelineBarrier2(cmd, &di);
}
