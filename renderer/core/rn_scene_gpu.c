/* rn_scene_gpu.c — uploads a generated rn_scene once: one vertex and one index buffer for every
 * mesh, the material records (SSBO), and the procedural textures as two 2D arrays (sRGB colour,
 * linear normal/height/puddle) with a full mip chain built by blits; one descriptor set (set 1)
 * binds them for the whole frame. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rn_internal.h"

static rn_status upload_buffer(rn_renderer *r, const void *data, VkDeviceSize size,
                               VkBufferUsageFlags usage, const char *name, rn_buffer *out) {
    rn_ctx *ctx = &r->ctx;
    /* lavapipe and most discrete drivers expose host-visible device memory for small
     * static data; fall back to a staging copy where they don't */
    rn_status st = rn_buffer_create(ctx, size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                    VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, name, out);
    if (st != RN_OK) return st;
    if (out->mem.mapped) {
        memcpy(out->mem.mapped, data, size);
        return RN_OK;
    }
    rn_buffer staging;
    st =
        rn_buffer_create(ctx, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                         "staging", &staging);
    if (st != RN_OK) return st;
    memcpy(staging.mem.mapped, data, size);
    VkCommandBuffer cmd;
    if ((st = rn_cmd_begin_once(ctx, &cmd)) == RN_OK) {
        VkBufferCopy c = {0, 0, size};
        vkCmdCopyBuffer(cmd, staging.buffer, out->buffer, 1, &c);
        st = rn_cmd_end_once(ctx, cmd);
    }
    rn_buffer_destroy(ctx, &staging);
    return st;
}

/* The scene's textures of one kind (sRGB or linear) as one mipmapped 2D array; with `fallback`,
 * or when the scene has none, a 4x4 single-layer stand-in (white albedo, flat normal, no
 * puddles: materials index past its one layer, which Vulkan clamps to it). */
static rn_status upload_array(rn_renderer *r, const rn_scene *s, bool srgb, bool fallback,
                              rn_image *out) {
    rn_ctx *ctx = &r->ctx;
    uint32_t size = s->tex_size ? s->tex_size : 4;
    uint32_t layers = 0;
    for (uint32_t i = 0; i < s->texture_count; i++) layers += s->textures[i].srgb == srgb;
    bool dummy = layers == 0 || fallback;
    if (dummy) {
        layers = 1;
        size = 4;
    }
    uint32_t mips = 1;
    while ((size >> mips) > 0) mips++;
    rn_image_desc d = {
        .format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM,
        .width = size,
        .height = size,
        .layers = layers,
        .mips = mips,
    };
    RN_TRY(rn_image_create(ctx, &d,
                           VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                               VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                           srgb ? "scene textures (sRGB)" : "scene textures (linear)", out));
    /* the layered image's full view must be an array even with one layer */
    if (layers == 1) {
        vkDestroyImageView(ctx->device, out->view, NULL);
        out->view = VK_NULL_HANDLE; /* a failed create below must not leave it to be freed twice */
        VkImageViewCreateInfo vci = {
            .sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO,
            .image = out->image,
            .viewType = VK_IMAGE_VIEW_TYPE_2D_ARRAY,
            .format = d.format,
            .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, mips, 0, 1},
        };
        RN_VK(ctx, RN_FAULT_VK(vkCreateImageView(ctx->device, &vci, NULL, &out->view)));
        RN_NAME(ctx, VK_OBJECT_TYPE_IMAGE_VIEW, out->view, "%s array view",
                srgb ? "scene textures (sRGB)" : "scene textures (linear)");
    }
    VkDeviceSize layer_bytes = (VkDeviceSize)size * size * 4;
    rn_buffer staging;
    RN_TRY(
        rn_buffer_create(ctx, layer_bytes * layers, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                         "texture staging", &staging));
    uint32_t l = 0;
    if (dummy) {
        memset(staging.mem.mapped, srgb ? 255 : 128, layer_bytes);
        if (fallback && !srgb) /* alpha = puddle mask: none */
            for (VkDeviceSize k = 3; k < layer_bytes; k += 4)
                ((uint8_t *)staging.mem.mapped)[k] = 0;
    } else {
        for (uint32_t i = 0; i < s->texture_count; i++)
            if (s->textures[i].srgb == srgb)
                memcpy((uint8_t *)staging.mem.mapped + layer_bytes * l++, s->textures[i].rgba,
                       layer_bytes);
    }
    VkCommandBuffer cmd;
    rn_status st = rn_cmd_begin_once(ctx, &cmd);
    if (st != RN_OK) goto done;
    rn_cmd_image_barrier(cmd, out, VK_PIPELINE_STAGE_2_NONE, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkBufferImageCopy c = {
        .imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, layers},
        .imageExtent = {size, size, 1},
    };
    vkCmdCopyBufferToImage(cmd, staging.buffer, out->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &c);
    for (uint32_t m = 1; m < mips; m++) {
        VkImageMemoryBarrier2 b = {
            .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2,
            .srcStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
            .srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT,
            .dstStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
            .dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT,
            .oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
            .newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
            .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .image = out->image,
            .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, m - 1, 1, 0, layers},
        };
        VkDependencyInfo di = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                               .imageMemoryBarrierCount = 1,
                               .pImageMemoryBarriers = &b};
        vkCmdPipelineBarrier2(cmd, &di);
        int32_t sw = (int32_t)(size >> (m - 1)), dw = (int32_t)(size >> m);
        VkImageBlit blit = {
            .srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, m - 1, 0, layers},
            .srcOffsets = {{0, 0, 0}, {sw, sw, 1}},
            .dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, m, 0, layers},
            .dstOffsets = {{0, 0, 0}, {dw, dw, 1}},
        };
        vkCmdBlitImage(cmd, out->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, out->image,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
    }
    /* all but the last mip are in TRANSFER_SRC, the last in TRANSFER_DST */
    VkImageMemoryBarrier2 fin[2] = {
        {
            .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2,
            .srcStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
            .srcAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
            .dstStageMask = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
            .dstAccessMask = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
            .oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
            .newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
            .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .image = out->image,
            .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, mips - 1, 0, layers},
        },
        {
            .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2,
            .srcStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
            .srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT,
            .dstStageMask = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
            .dstAccessMask = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
            .oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
            .newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
            .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
            .image = out->image,
            .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, mips - 1, 1, 0, layers},
        },
    };
    VkDependencyInfo di = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                           .imageMemoryBarrierCount = mips > 1 ? 2 : 1,
                           .pImageMemoryBarriers = mips > 1 ? fin : &fin[1]};
    vkCmdPipelineBarrier2(cmd, &di);
    st = rn_cmd_end_once(ctx, cmd);
done:
    rn_buffer_destroy(ctx, &staging);
    return st;
}

static void write_texture_set(rn_renderer *r, rn_gpu_scene *g) {
    VkDescriptorImageInfo ii[2] = {
        {r->samp_linear_repeat, g->tex_srgb.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {r->samp_linear_repeat, g->tex_linear.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
    };
    VkWriteDescriptorSet w[2];
    for (uint32_t k = 0; k < 2; k++)
        w[k] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
                                      .dstSet = g->set,
                                      .dstBinding = 1 + k,
                                      .descriptorCount = 1,
                                      .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                                      .pImageInfo = &ii[k]};
    vkUpdateDescriptorSets(r->ctx.device, 2, w, 0, NULL);
}

/* Both texture arrays. A failure (device or host memory) does not fail the scene: it renders
 * with the stand-ins (g->textures_missing, reported on every frame as missing textures and, when
 * asked for, the wet effect whose puddles live in the normal textures) and the next frame tries
 * again from the CPU pixels, kept until then. Only a lost device, or stand-ins that cannot be
 * made either, fail. */
static rn_status upload_textures(rn_renderer *r, rn_gpu_scene *g) {
    rn_ctx *ctx = &r->ctx;
    rn_scene *s = &g->cpu;
    rn_image srgb = {.mem.block = UINT32_MAX}, lin = {.mem.block = UINT32_MAX};
    /* (a scene without textures has nothing to miss, and no fault to inject) */
    rn_status st = s->texture_count && rn_fault_hit(RN_FAULT_TEXTURES)
                       ? RN_ERR_NO_MEMORY
                       : upload_array(r, s, true, false, &srgb);
    if (st == RN_OK) st = upload_array(r, s, false, false, &lin);
    if (st == RN_OK) {
        rn_image_destroy(ctx, &g->tex_srgb);
        rn_image_destroy(ctx, &g->tex_linear);
        g->tex_srgb = srgb;
        g->tex_linear = lin;
        if (g->set) write_texture_set(r, g);
        if (g->textures_missing)
            rn_logf(&ctx->log, RN_LOG_INFO, "scene %s: textures built", nc_scene_names[s->id]);
        g->textures_missing = false;
        /* the pixels live on the device now; keep the CPU scene's geometry and materials only */
        for (uint32_t i = 0; i < s->texture_count; i++) {
            free(s->textures[i].rgba);
            s->textures[i].rgba = NULL;
        }
        return RN_OK;
    }
    rn_image_destroy(ctx, &srgb);
    rn_image_destroy(ctx, &lin);
    if (ctx->device_lost) return st;
    if (g->textures_missing) return RN_OK; /* still the stand-ins */
    rn_logf(&ctx->log, RN_LOG_WARN,
            "scene %s: textures could not be built (%s): rendering without them until they can",
            nc_scene_names[s->id], rn_status_str(st));
    st = upload_array(r, s, true, true, &g->tex_srgb);
    if (st == RN_OK) st = upload_array(r, s, false, true, &g->tex_linear);
    if (st == RN_OK) g->textures_missing = true;
    return st;
}

void rn_gpu_scene_report(const rn_gpu_scene *g, uint32_t effects, rn_frame *out) {
    if (!g->textures_missing) return;
    out->textures_missing = true;
    out->effects_missing |= effects & NC_FX_BIT(NC_FX_WET);
}

static rn_status gpu_scene_upload(rn_renderer *r, rn_gpu_scene *g, nc_scene_id id);

rn_status rn_gpu_scene_load(rn_renderer *r, nc_scene_id id) {
    rn_gpu_scene *g = &r->scenes[id];
    if (g->uploaded) return g->textures_missing ? upload_textures(r, g) : RN_OK;
    rn_status st = rn_scene_build(id, &g->cpu);
    if (st != RN_OK) return st;
    st = gpu_scene_upload(r, g, id);
    /* a half-made upload is torn down, so a later request builds it afresh instead of leaking
     * (or reusing) the first attempt's buffers */
    if (st != RN_OK) rn_gpu_scene_destroy(r, g);
    return st;
}

static rn_status gpu_scene_upload(rn_renderer *r, rn_gpu_scene *g, nc_scene_id id) {
    rn_ctx *ctx = &r->ctx;
    rn_status st = RN_OK;
    rn_scene *s = &g->cpu;
    /* a material's texture index is its layer within its own array (sRGB or linear) */
    rn_gpu_material *mats = rn_calloc(s->material_count ? s->material_count : 1, sizeof *mats);
    if (!mats) return RN_ERR_NO_MEMORY;
    for (uint32_t i = 0; i < s->material_count; i++) {
        const rn_material *m = &s->materials[i];
        rn_gpu_material *o = &mats[i];
        memcpy(o->albedo, m->albedo, 12);
        o->albedo[3] = m->wetness;
        memcpy(o->spec, m->spec_color, 12);
        o->spec[3] = m->spec_power;
        memcpy(o->emissive, m->emissive, 12);
        o->emissive[3] = m->uv_scale > 0 ? m->uv_scale : 1.f;
        memcpy(o->sss, m->sss_color, 12);
        o->sss[3] = m->sss_radius_m;
        o->tex[0] = m->albedo_tex;
        o->tex[1] = m->normal_tex;
        o->tex[2] = m->emissive_tex;
        o->tex[3] = (int32_t)m->flags;
    }
    char name[64];
    snprintf(name, sizeof name, "%s vertices", nc_scene_names[id]);
    st = upload_buffer(r, s->vertices, (VkDeviceSize)s->vertex_count * sizeof(rn_vertex),
                       VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, name, &g->vertices);
    if (st == RN_OK) {
        snprintf(name, sizeof name, "%s indices", nc_scene_names[id]);
        st = upload_buffer(r, s->indices, (VkDeviceSize)s->index_count * 4,
                           VK_BUFFER_USAGE_INDEX_BUFFER_BIT, name, &g->indices);
    }
    if (st == RN_OK) {
        snprintf(name, sizeof name, "%s materials", nc_scene_names[id]);
        st = upload_buffer(r, mats,
                           (VkDeviceSize)(s->material_count ? s->material_count : 1) * sizeof *mats,
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, name, &g->materials);
    }
    free(mats);
    if (st == RN_OK) st = upload_textures(r, g);
    if (st != RN_OK) return st;

    VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1},
                                     {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2}};
    VkDescriptorPoolCreateInfo pci = {
        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO,
        .maxSets = 1,
        .poolSizeCount = 2,
        .pPoolSizes = sizes,
    };
    RN_VK(ctx, RN_FAULT_VK(vkCreateDescriptorPool(ctx->device, &pci, NULL, &g->pool)));
    RN_NAME(ctx, VK_OBJECT_TYPE_DESCRIPTOR_POOL, g->pool, "%s scene pool", nc_scene_names[id]);
    VkDescriptorSetAllocateInfo ai = {
        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
        .descriptorPool = g->pool,
        .descriptorSetCount = 1,
        .pSetLayouts = &g->set_layout,
    };
    RN_VK(ctx, RN_FAULT_VK(vkAllocateDescriptorSets(ctx->device, &ai, &g->set)));
    RN_NAME(ctx, VK_OBJECT_TYPE_DESCRIPTOR_SET, g->set, "%s scene set", nc_scene_names[id]);
    VkDescriptorBufferInfo bi = {g->materials.buffer, 0, VK_WHOLE_SIZE};
    VkDescriptorImageInfo ii[2] = {
        {r->samp_linear_repeat, g->tex_srgb.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {r->samp_linear_repeat, g->tex_linear.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
    };
    VkWriteDescriptorSet w[3] = {
        {.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
         .dstSet = g->set,
         .dstBinding = 0,
         .descriptorCount = 1,
         .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
         .pBufferInfo = &bi},
        {.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
         .dstSet = g->set,
         .dstBinding = 1,
         .descriptorCount = 1,
         .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
         .pImageInfo = &ii[0]},
        {.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
         .dstSet = g->set,
         .dstBinding = 2,
         .descriptorCount = 1,
         .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
         .pImageInfo = &ii[1]},
    };
    vkUpdateDescriptorSets(ctx->device, 3, w, 0, NULL);
    g->uploaded = true;
    return RN_OK;
}

void rn_gpu_scene_destroy(rn_renderer *r, rn_gpu_scene *g) {
    rn_ctx *ctx = &r->ctx;
    if (g->pool) vkDestroyDescriptorPool(ctx->device, g->pool, NULL);
    rn_image_destroy(ctx, &g->tex_srgb);
    rn_image_destroy(ctx, &g->tex_linear);
    rn_buffer_destroy(ctx, &g->vertices);
    rn_buffer_destroy(ctx, &g->indices);
    rn_buffer_destroy(ctx, &g->materials);
    rn_image_destroy(ctx, &g->billboard_tex);
    rn_image_destroy(ctx, &g->sdf);
    rn_buffer_destroy(ctx, &g->billboard_buf);
    g->billboards_ready = false;
    rn_scene_free(&g->cpu);
    g->pool = VK_NULL_HANDLE;
    g->set = VK_NULL_HANDLE;
    g->uploaded = false;
    g->textures_missing = false;
}
