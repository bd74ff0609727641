/* rn_pipeline.c — pipelines from rn_pipeline_desc (sokol-style: zero means default), push
 * descriptors for set 0, and dynamic-rendering helpers passes use while recording. */
#include <stdio.h>
#include <string.h>

#include "rn_internal.h"

static rn_status make_module(rn_renderer *r, rn_shader_code c, const char *name, const char *stage,
                             VkShaderModule *out) {
    VkShaderModuleCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
        .codeSize = c.size,
        .pCode = c.code,
    };
    RN_VK(&r->ctx, RN_FAULT_VK(vkCreateShaderModule(r->ctx.device, &ci, NULL, out)));
    RN_NAME(&r->ctx, VK_OBJECT_TYPE_SHADER_MODULE, *out, "%s.%s", name, stage);
    return RN_OK;
}

rn_status rn_pipeline_create(rn_renderer *r, const rn_pipeline_desc *d, rn_pipeline *out) {
    rn_ctx *ctx = &r->ctx;
    rn_status st = RN_OK;
    memset(out, 0, sizeof *out);
    VkShaderModule mods[6] = {0};
    VkPipelineShaderStageCreateInfo stages[6];
    uint32_t nstages = 0;

    VkDescriptorSetLayoutBinding binds[RN_MAX_BINDINGS];
    for (uint32_t i = 0; i < d->binding_count; i++) {
        binds[i] = (VkDescriptorSetLayoutBinding){
            .binding = i,
            .descriptorType = d->bindings[i].type,
            .descriptorCount = d->bindings[i].count ? d->bindings[i].count : 1,
            .stageFlags = d->bindings[i].stages ? d->bindings[i].stages : VK_SHADER_STAGE_ALL,
        };
    }
    VkDescriptorSetLayoutCreateInfo sli = {
        .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
        .flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR,
        .bindingCount = d->binding_count,
        .pBindings = binds,
    };
    RN_VK_GOTO(ctx,
               RN_FAULT_VK(vkCreateDescriptorSetLayout(ctx->device, &sli, NULL, &out->set_layout)),
               st);
    RN_NAME(ctx, VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, out->set_layout, "%s set0", d->name);
    VkDescriptorSetLayout layouts[2] = {out->set_layout, r->scenes[0].set_layout};
    VkPushConstantRange pcr = {
        .stageFlags = VK_SHADER_STAGE_ALL, .offset = 0, .size = d->push_size};
    VkPipelineLayoutCreateInfo pli = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
        .setLayoutCount = d->use_scene_set ? 2 : 1,
        .pSetLayouts = layouts,
        .pushConstantRangeCount = d->push_size ? 1 : 0,
        .pPushConstantRanges = &pcr,
    };
    RN_VK_GOTO(ctx, RN_FAULT_VK(vkCreatePipelineLayout(ctx->device, &pli, NULL, &out->layout)), st);
    RN_NAME(ctx, VK_OBJECT_TYPE_PIPELINE_LAYOUT, out->layout, "%s layout", d->name);

    if (d->cs.code) {
        if ((st = make_module(r, d->cs, d->name, "comp", &mods[0])) != RN_OK) goto fail;
        VkComputePipelineCreateInfo cci = {
            .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
            .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                      .stage = VK_SHADER_STAGE_COMPUTE_BIT,
                      .module = mods[0],
                      .pName = "main",
                      .pSpecializationInfo = d->spec},
            .layout = out->layout,
        };
        RN_VK_GOTO(ctx,
                   RN_FAULT_VK(vkCreateComputePipelines(ctx->device, VK_NULL_HANDLE, 1, &cci, NULL,
                                                        &out->pipeline)),
                   st);
        out->bind_point = VK_PIPELINE_BIND_POINT_COMPUTE;
        RN_NAME(ctx, VK_OBJECT_TYPE_PIPELINE, out->pipeline, "%s", d->name);
        vkDestroyShaderModule(ctx->device, mods[0], NULL);
        return RN_OK;
    }

    struct {
        rn_shader_code c;
        VkShaderStageFlagBits s;
        const char *n;
    } list[] = {
        {d->vs, VK_SHADER_STAGE_VERTEX_BIT, "vert"},
        {d->tcs, VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT, "tesc"},
        {d->tes, VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT, "tese"},
        {d->gs, VK_SHADER_STAGE_GEOMETRY_BIT, "geom"},
        {d->fs, VK_SHADER_STAGE_FRAGMENT_BIT, "frag"},
    };
    for (uint32_t i = 0; i < 5; i++) {
        if (!list[i].c.code) continue;
        if ((st = make_module(r, list[i].c, d->name, list[i].n, &mods[nstages])) != RN_OK)
            goto fail;
        stages[nstages] = (VkPipelineShaderStageCreateInfo){
            .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
            .stage = list[i].s,
            .module = mods[nstages],
            .pName = "main",
            .pSpecializationInfo = d->spec,
        };
        nstages++;
    }
    VkVertexInputBindingDescription vb = {
        .binding = 0, .stride = sizeof(rn_vertex), .inputRate = VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription va[4] = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(rn_vertex, pos)},
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(rn_vertex, normal)},
        {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(rn_vertex, tangent)},
        {3, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(rn_vertex, uv)},
    };
    VkPipelineVertexInputStateCreateInfo vi = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO,
        .vertexBindingDescriptionCount = d->vertex_input ? 1 : 0,
        .pVertexBindingDescriptions = &vb,
        .vertexAttributeDescriptionCount = d->vertex_input ? (d->position_only ? 1 : 4) : 0,
        .pVertexAttributeDescriptions = va,
    };
    VkPipelineInputAssemblyStateCreateInfo ia = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO,
        .topology = d->topology_given ? d->topology : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST,
    };
    VkPipelineTessellationStateCreateInfo ts = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_TESSELLATION_STATE_CREATE_INFO,
        .patchControlPoints = d->patch_points ? d->patch_points : 3,
    };
    VkPipelineViewportStateCreateInfo vps = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO,
        .viewportCount = 1,
        .scissorCount = 1,
    };
    VkPipelineRasterizationStateCreateInfo rs = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO,
        .depthClampEnable = d->depth_clamp,
        .polygonMode = VK_POLYGON_MODE_FILL,
        .cullMode = d->cull,
        .frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE,
        .depthBiasEnable = d->depth_bias,
        .lineWidth = 1.f,
    };
    VkSampleCountFlagBits samples = d->samples ? d->samples : VK_SAMPLE_COUNT_1_BIT;
    VkPipelineMultisampleStateCreateInfo ms = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO,
        .rasterizationSamples = samples,
        .sampleShadingEnable = d->sample_shading,
        .minSampleShading = 1.f,
    };
    VkPipelineDepthStencilStateCreateInfo ds = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO,
        .depthTestEnable = d->depth_test,
        .depthWriteEnable = d->depth_write,
        .depthCompareOp = d->depth_compare ? d->depth_compare : VK_COMPARE_OP_GREATER_OR_EQUAL,
        .stencilTestEnable = d->stencil_test,
        .front = d->stencil,
        .back = d->stencil,
        .maxDepthBounds = 1.f,
    };
    VkPipelineColorBlendAttachmentState cba[8];
    for (uint32_t i = 0; i < d->color_count; i++) {
        cba[i] = (VkPipelineColorBlendAttachmentState){
            .colorWriteMask = d->color_write_mask ? d->color_write_mask : 0xf,
        };
        if (d->blend == RN_BLEND_ADD) {
            cba[i].blendEnable = VK_TRUE;
            cba[i].srcColorBlendFactor = VK_BLEND_FACTOR_ONE;
            cba[i].dstColorBlendFactor = VK_BLEND_FACTOR_ONE;
            cba[i].colorBlendOp = VK_BLEND_OP_ADD;
            cba[i].srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
            cba[i].dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
            cba[i].alphaBlendOp = VK_BLEND_OP_ADD;
        } else if (d->blend == RN_BLEND_ALPHA || d->blend == RN_BLEND_PREMUL) {
            cba[i].blendEnable = VK_TRUE;
            cba[i].srcColorBlendFactor =
                d->blend == RN_BLEND_ALPHA ? VK_BLEND_FACTOR_SRC_ALPHA : VK_BLEND_FACTOR_ONE;
            cba[i].dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
            cba[i].colorBlendOp = VK_BLEND_OP_ADD;
            cba[i].srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
            cba[i].dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
            cba[i].alphaBlendOp = VK_BLEND_OP_ADD;
        }
    }
    VkPipelineColorBlendStateCreateInfo cb = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO,
        .attachmentCount = d->color_count,
        .pAttachments = cba,
    };
    VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR,
                            VK_DYNAMIC_STATE_DEPTH_BIAS, VK_DYNAMIC_STATE_STENCIL_REFERENCE};
    VkPipelineDynamicStateCreateInfo dys = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO,
        .dynamicStateCount = 4,
        .pDynamicStates = dyn,
    };
    bool has_stencil = rn_format_has_stencil(d->depth_format);
    VkPipelineRenderingCreateInfo pri = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO,
        .colorAttachmentCount = d->color_count,
        .pColorAttachmentFormats = d->color_formats,
        .depthAttachmentFormat =
            rn_format_has_depth(d->depth_format) ? d->depth_format : VK_FORMAT_UNDEFINED,
        .stencilAttachmentFormat = has_stencil ? d->depth_format : VK_FORMAT_UNDEFINED,
    };
    VkGraphicsPipelineCreateInfo gci = {
        .sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO,
        .pNext = &pri,
        .stageCount = nstages,
        .pStages = stages,
        .pVertexInputState = &vi,
        .pInputAssemblyState = &ia,
        .pTessellationState = d->tcs.code ? &ts : NULL,
        .pViewportState = &vps,
        .pRasterizationState = &rs,
        .pMultisampleState = &ms,
        .pDepthStencilState = &ds,
        .pColorBlendState = &cb,
        .pDynamicState = &dys,
        .layout = out->layout,
    };
    RN_VK_GOTO(ctx,
               RN_FAULT_VK(vkCreateGraphicsPipelines(ctx->device, VK_NULL_HANDLE, 1, &gci, NULL,
                                                     &out->pipeline)),
               st);
    RN_NAME(ctx, VK_OBJECT_TYPE_PIPELINE, out->pipeline, "%s", d->name);
    out->bind_point = VK_PIPELINE_BIND_POINT_GRAPHICS;
    for (uint32_t i = 0; i < nstages; i++) vkDestroyShaderModule(ctx->device, mods[i], NULL);
    return RN_OK;
fail:
    for (uint32_t i = 0; i < 6; i++)
        if (mods[i]) vkDestroyShaderModule(ctx->device, mods[i], NULL);
    rn_pipeline_destroy(ctx, out);
    /* out of memory and device loss are the device's; any other refusal of our embedded shaders
     * and fixed state (VK_ERROR_UNKNOWN, an invalid shader) is a bug of ours */
    return st == RN_ERR_VULKAN ? RN_ERR_INTERNAL : st;
}

void rn_pipeline_destroy(rn_ctx *ctx, rn_pipeline *p) {
    if (!p || !ctx->device) return;
    if (p->pipeline) vkDestroyPipeline(ctx->device, p->pipeline, NULL);
    if (p->layout) vkDestroyPipelineLayout(ctx->device, p->layout, NULL);
    if (p->set_layout) vkDestroyDescriptorSetLayout(ctx->device, p->set_layout, NULL);
    memset(p, 0, sizeof *p);
}

void rn_push_descriptors(VkCommandBuffer cmd, const rn_pipeline *p, const rn_write *w, uint32_t n) {
    VkWriteDescriptorSet ws[RN_MAX_BINDINGS];
    VkDescriptorImageInfo ii[RN_MAX_BINDINGS];
    VkDescriptorBufferInfo bi[RN_MAX_BINDINGS];
    if (n > RN_MAX_BINDINGS) n = RN_MAX_BINDINGS;
    for (uint32_t i = 0; i < n; i++) {
        ws[i] = (VkWriteDescriptorSet){
            .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET,
            .dstBinding = w[i].binding,
            .descriptorCount = 1,
            .descriptorType = w[i].type,
        };
        if (w[i].type == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER ||
            w[i].type == VK_DESCRIPTOR_TYPE_STORAGE_BUFFER) {
            bi[i] = (VkDescriptorBufferInfo){w[i].buffer, w[i].offset,
                                             w[i].range ? w[i].range : VK_WHOLE_SIZE};
            ws[i].pBufferInfo = &bi[i];
        } else {
            ii[i] = (VkDescriptorImageInfo){w[i].sampler, w[i].view, w[i].layout};
            ws[i].pImageInfo = &ii[i];
        }
    }
    vkCmdPushDescriptorSetKHR(cmd, p->bind_point, p->layout, 0, n, ws);
}

void rn_set_viewport(VkCommandBuffer cmd, float x, float y, float w, float h) {
    VkViewport vp = {x, y, w, h, 0.f, 1.f};
    VkRect2D sc = {{(int32_t)x, (int32_t)y}, {(uint32_t)w, (uint32_t)h}};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
}

rn_graph_attachment rn_attachment_ops(const rn_record_ctx *rc, rn_res res) {
    rn_graph_attachment a;
    if (rn_graph_attachment_ops(&rc->r->graph, rc->pass, res, &a)) return a;
    rc->r->record_errors++;
    rn_logf(&rc->r->ctx.log, RN_LOG_ERROR,
            "pass '%s' renders into resource version %u it did not declare as an attachment",
            rc->pass < rc->r->graph.pass_count ? rc->r->graph.passes[rc->pass].name : "?", res);
    return (rn_graph_attachment){.load = VK_ATTACHMENT_LOAD_OP_LOAD,
                                 .store = VK_ATTACHMENT_STORE_OP_STORE,
                                 .layout = VK_IMAGE_LAYOUT_GENERAL};
}

void rn_begin_rendering(const rn_record_ctx *rc, const rn_res *colors, uint32_t n, rn_res depth,
                        uint32_t width, uint32_t height) {
    rn_renderer *r = rc->r;
    VkRenderingAttachmentInfo ca[8];
    for (uint32_t i = 0; i < n && i < 8; i++) {
        rn_image *img = rn_graph_vk_image(r, colors[i]);
        rn_graph_attachment a = rn_attachment_ops(rc, colors[i]);
        ca[i] = (VkRenderingAttachmentInfo){
            .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
            .imageView = img->view,
            .imageLayout = a.layout,
            .loadOp = a.load,
            .storeOp = a.store,
            .clearValue = a.clear,
        };
    }
    VkRenderingAttachmentInfo da = {0}, sa = {0};
    bool stencil = false;
    bool has_depth = false;
    if (depth != RN_GRAPH_NONE) {
        rn_image *img = rn_graph_vk_image(r, depth);
        rn_graph_attachment a = rn_attachment_ops(rc, depth);
        stencil = rn_format_has_stencil(img->desc.format);
        has_depth = rn_format_has_depth(img->desc.format);
        da = (VkRenderingAttachmentInfo){
            .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
            .imageView = img->view,
            .imageLayout = a.layout,
            .loadOp = a.load,
            .storeOp = a.store,
            .clearValue = a.clear,
        };
        sa = da;
    }
    VkRenderingInfo ri = {
        .sType = VK_STRUCTURE_TYPE_RENDERING_INFO,
        .renderArea = {{0, 0}, {width, height}},
        .layerCount = 1,
        .colorAttachmentCount = n,
        .pColorAttachments = ca,
        .pDepthAttachment = has_depth ? &da : NULL,
        .pStencilAttachment = stencil ? &sa : NULL,
    };
    vkCmdBeginRendering(rc->cmd, &ri);
    rn_set_viewport(rc->cmd, 0, 0, (float)width, (float)height);
}

void rn_draw_fullscreen(const rn_record_ctx *rc, const rn_pipeline *p, const rn_res *colors,
                        uint32_t n, rn_res depth, const rn_write *w, uint32_t nw, uint32_t width,
                        uint32_t height) {
    rn_begin_rendering(rc, colors, n, depth, width, height);
    vkCmdBindPipeline(rc->cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->pipeline);
    rn_push_descriptors(rc->cmd, p, w, nw);
    vkCmdDraw(rc->cmd, 3, 1, 0, 0);
    vkCmdEndRendering(rc->cmd);
}
