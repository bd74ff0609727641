/* rn_device.c — Vulkan instance, validation messenger, physical-device selection and the
 * logical device. Selection prefers a discrete GPU, then an integrated one, then anything else
 * (lavapipe); `--device` / NOCTURNE_DEVICE choose by index or name substring. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rn_internal.h"

static void default_log(void *user, rn_log_level level, const char *msg) {
    (void)user;
    const char *env = getenv("NOCTURNE_LOG");
    rn_log_level min = env && !strcmp(env, "debug") ? RN_LOG_DEBUG : RN_LOG_INFO;
    if (level < min) return;
    static const char *const names[] = {"debug", "info", "warn", "error"};
    fprintf(stderr, "nocturne %s: %s\n", names[level & 3], msg);
}

void rn_logf(const rn_log *log, rn_log_level level, const char *fmt, ...) {
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (log && log->fn) log->fn(log->user, level, buf);
    else default_log(NULL, level, buf);
}

const char *rn_vk_result_str(VkResult r) {
    switch (r) {
#define C(x)                                                                                       \
    case x: return #x
        C(VK_SUCCESS);
        C(VK_NOT_READY);
        C(VK_TIMEOUT);
        C(VK_INCOMPLETE);
        C(VK_ERROR_OUT_OF_HOST_MEMORY);
        C(VK_ERROR_OUT_OF_DEVICE_MEMORY);
        C(VK_ERROR_INITIALIZATION_FAILED);
        C(VK_ERROR_DEVICE_LOST);
        C(VK_ERROR_MEMORY_MAP_FAILED);
        C(VK_ERROR_LAYER_NOT_PRESENT);
        C(VK_ERROR_EXTENSION_NOT_PRESENT);
        C(VK_ERROR_FEATURE_NOT_PRESENT);
        C(VK_ERROR_INCOMPATIBLE_DRIVER);
        C(VK_ERROR_TOO_MANY_OBJECTS);
        C(VK_ERROR_FORMAT_NOT_SUPPORTED);
        C(VK_ERROR_FRAGMENTED_POOL);
        C(VK_ERROR_OUT_OF_POOL_MEMORY);
#undef C
    default: return "VK_ERROR_(other)";
    }
}

rn_status rn_vk_fail(rn_ctx *ctx, VkResult r, const char *call, const char *file, int line) {
    rn_logf(&ctx->log, RN_LOG_ERROR, "%s failed at %s:%d: %s (%d)", call, file, line,
            rn_vk_result_str(r), (int)r);
    if (r == VK_ERROR_DEVICE_LOST) ctx->device_lost = true;
    return ctx->device_lost ? RN_ERR_DEVICE_LOST
           : (r == VK_ERROR_OUT_OF_HOST_MEMORY || r == VK_ERROR_OUT_OF_DEVICE_MEMORY)
               ? RN_ERR_NO_MEMORY
               : RN_ERR_VULKAN;
}

void rn_name(rn_ctx *ctx, VkObjectType type, uint64_t handle, const char *fmt, ...) {
    if (!ctx->debug_utils || !handle || !vkSetDebugUtilsObjectNameEXT) return;
    char buf[128];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    VkDebugUtilsObjectNameInfoEXT ni = {
        .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT,
        .objectType = type,
        .objectHandle = handle,
        .pObjectName = buf,
    };
    vkSetDebugUtilsObjectNameEXT(ctx->device, &ni);
}

static VKAPI_ATTR VkBool32 VKAPI_CALL debug_cb(VkDebugUtilsMessageSeverityFlagBitsEXT sev,
                                               VkDebugUtilsMessageTypeFlagsEXT type,
                                               const VkDebugUtilsMessengerCallbackDataEXT *data,
                                               void *user) {
    rn_ctx *ctx = user;
    (void)type;
    if (sev & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
        ctx->validation_errors++;
        rn_logf(&ctx->log, RN_LOG_ERROR, "validation: %s", data->pMessage);
    } else if (sev & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        ctx->validation_warnings++;
        rn_logf(&ctx->log, RN_LOG_WARN, "validation: %s", data->pMessage);
    }
    return VK_FALSE;
}

/* 1 when the instance layer exists, 0 when not, -1 out of memory (which must not read as "not
 * installed": a validating run would go on without validation). */
static int has_layer(const char *name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, NULL);
    VkLayerProperties *props = rn_calloc(n ? n : 1, sizeof *props);
    if (!props) return -1;
    vkEnumerateInstanceLayerProperties(&n, props);
    bool found = false;
    for (uint32_t i = 0; i < n; i++) found |= !strcmp(props[i].layerName, name);
    free(props);
    return found;
}

/* 1, 0 or -1 (out of memory), as has_layer. */
static int has_instance_ext(const char *name) {
    uint32_t n = 0;
    vkEnumerateInstanceExtensionProperties(NULL, &n, NULL);
    VkExtensionProperties *props = rn_calloc(n ? n : 1, sizeof *props);
    if (!props) return -1;
    vkEnumerateInstanceExtensionProperties(NULL, &n, props);
    bool found = false;
    for (uint32_t i = 0; i < n; i++) found |= !strcmp(props[i].extensionName, name);
    free(props);
    return found;
}

static int device_rank(VkPhysicalDeviceType t) {
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
    }
}

static bool device_usable(VkPhysicalDevice pd, uint32_t *family) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(pd, &p);
    if (p.apiVersion < VK_API_VERSION_1_3) return false;
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, NULL);
    VkQueueFamilyProperties q[16];
    if (n > 16) n = 16;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, q);
    for (uint32_t i = 0; i < n; i++)
        if ((q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) && (q[i].queueFlags & VK_QUEUE_COMPUTE_BIT) &&
            q[i].timestampValidBits) {
            *family = i;
            return true;
        }
    return false;
}

static rn_status pick_device(rn_ctx *ctx, const char *want) {
    uint32_t n = 0;
    RN_VK(ctx, vkEnumeratePhysicalDevices(ctx->instance, &n, NULL));
    if (!n) {
        rn_logf(&ctx->log, RN_LOG_ERROR, "no Vulkan physical device");
        return RN_ERR_NO_DEVICE;
    }
    VkPhysicalDevice devs[16];
    if (n > 16) n = 16;
    RN_VK(ctx, vkEnumeratePhysicalDevices(ctx->instance, &n, devs));
    int best = -1, best_rank = -1;
    uint32_t best_family = 0;
    char *end = NULL;
    long want_index = want && *want ? strtol(want, &end, 10) : -1;
    bool by_index = want && *want && end && *end == '\0';
    for (uint32_t i = 0; i < n; i++) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(devs[i], &p);
        uint32_t fam;
        bool ok = device_usable(devs[i], &fam);
        rn_logf(&ctx->log, RN_LOG_DEBUG, "device %u: %s (type %d)%s", i, p.deviceName,
                (int)p.deviceType, ok ? "" : " [unusable: needs Vulkan 1.3 graphics+compute]");
        if (!ok) continue;
        if (want && *want) {
            bool match = by_index ? (long)i == want_index : strstr(p.deviceName, want) != NULL;
            if (!match) continue;
        }
        int rank = device_rank(p.deviceType);
        if (rank > best_rank) {
            best = (int)i;
            best_rank = rank;
            best_family = fam;
        }
    }
    if (best < 0) {
        rn_logf(&ctx->log, RN_LOG_ERROR, "no usable Vulkan device%s%s",
                want && *want ? " matching " : "", want && *want ? want : "");
        return RN_ERR_NO_DEVICE;
    }
    ctx->phys = devs[best];
    ctx->queue_family = best_family;
    vkGetPhysicalDeviceProperties(ctx->phys, &ctx->props);
    vkGetPhysicalDeviceMemoryProperties(ctx->phys, &ctx->mem_props);
    snprintf(ctx->device_name, sizeof ctx->device_name, "%s", ctx->props.deviceName);
    ctx->color_samples = ctx->props.limits.framebufferColorSampleCounts &
                         ctx->props.limits.framebufferDepthSampleCounts;
    rn_logf(&ctx->log, RN_LOG_INFO, "device: %s (index %d, driver %u.%u.%u)", ctx->device_name,
            best, VK_API_VERSION_MAJOR(ctx->props.driverVersion),
            VK_API_VERSION_MINOR(ctx->props.driverVersion),
            VK_API_VERSION_PATCH(ctx->props.driverVersion));
    return RN_OK;
}

/* Whether a 2D optimal-tiling image of this format and usage exists at all of these sample counts.
 */
static bool format_renders(VkPhysicalDevice phys, VkFormat fmt, VkImageUsageFlags usage,
                           VkSampleCountFlags samples) {
    VkImageFormatProperties ip;
    if (vkGetPhysicalDeviceImageFormatProperties(
            phys, fmt, VK_IMAGE_TYPE_2D, VK_IMAGE_TILING_OPTIMAL, usage, 0, &ip) != VK_SUCCESS)
        return false;
    return (ip.sampleCounts & samples) == samples;
}

/* How long a frame may run on the device before it counts as hung: desc->fence_timeout_s, else
 * NOCTURNE_FENCE_TIMEOUT_S, else 20 s on a GPU and 300 s on a CPU device (lavapipe takes seconds
 * for one large DoF frame on two cores; declaring it lost would be sticky). */
static uint64_t fence_timeout_ns(rn_ctx *ctx, const rn_renderer_desc *desc) {
    double s = desc->fence_timeout_s;
    const char *env = getenv("NOCTURNE_FENCE_TIMEOUT_S");
    if (!(s > 0) && env && *env) s = strtod(env, NULL);
    if (!(s > 0)) s = ctx->props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? 300.0 : 20.0;
    if (s > 1e6) s = 1e6;
    return (uint64_t)(s * 1e9);
}

rn_status rn_wait_fence(rn_ctx *ctx) {
    /* an injected timeout (tests) still lets the work finish first, as a lost device's pending
     * work counts as done: what is tested is the answer to VK_TIMEOUT, not a driver's state */
    bool injected = rn_fault_hit(RN_FAULT_FENCE);
    VkResult vr = vkWaitForFences(ctx->device, 1, &ctx->fence, VK_TRUE, ctx->fence_timeout_ns);
    if (injected && vr == VK_SUCCESS) vr = VK_TIMEOUT;
    if (vr == VK_SUCCESS) return RN_OK;
    if (vr == VK_TIMEOUT) {
        rn_logf(&ctx->log, RN_LOG_ERROR,
                "the device did not finish a frame in %.1f s: hung, treating it as lost",
                (double)ctx->fence_timeout_ns * 1e-9);
        ctx->device_lost = true;
        ctx->device_hung = true;
        return RN_ERR_DEVICE_LOST;
    }
    return rn_vk_fail(ctx, vr, "vkWaitForFences", __FILE__, __LINE__);
}

void rn_device_idle(rn_ctx *ctx) {
    if (!ctx->device) return;
    /* a hung device never goes idle: give its last frame one more bounded wait, and if it has
     * still not finished, tear down without waiting (the objects may be in use; on a truly hung
     * device that is the lesser evil next to a shutdown that never ends) */
    if (ctx->device_hung && ctx->fence &&
        vkWaitForFences(ctx->device, 1, &ctx->fence, VK_TRUE, ctx->fence_timeout_ns) ==
            VK_TIMEOUT) {
        rn_logf(&ctx->log, RN_LOG_ERROR, "hung device: destroying without waiting for it");
        return;
    }
    vkDeviceWaitIdle(ctx->device);
}

rn_status rn_ctx_create(rn_ctx *ctx, const rn_renderer_desc *desc) {
    rn_status st = RN_OK;
    ctx->log.fn = desc->log;
    ctx->log.user = desc->log_user;
    if (volkInitialize() != VK_SUCCESS) {
        rn_logf(&ctx->log, RN_LOG_ERROR, "no Vulkan loader (libvulkan.so.1)");
        return RN_ERR_NO_DEVICE;
    }
    const char *layers[1];
    uint32_t layer_count = 0;
    if (desc->validate) {
        int have = has_layer("VK_LAYER_KHRONOS_validation");
        if (have < 0) return RN_ERR_NO_MEMORY;
        if (have) layers[layer_count++] = "VK_LAYER_KHRONOS_validation";
        else {
            rn_logf(&ctx->log, RN_LOG_ERROR,
                    "--validate: VK_LAYER_KHRONOS_validation not installed");
            return RN_ERR_UNSUPPORTED;
        }
    }
    const char *exts[2];
    uint32_t ext_count = 0;
    int du = has_instance_ext(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (du < 0) return RN_ERR_NO_MEMORY;
    ctx->debug_utils = du == 1;
    if (ctx->debug_utils) exts[ext_count++] = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;

    VkApplicationInfo app = {
        .sType = VK_STRUCTURE_TYPE_APPLICATION_INFO,
        .pApplicationName = "nocturne",
        .applicationVersion = 1,
        .pEngineName = "nocturne",
        .apiVersion = VK_API_VERSION_1_3,
    };
    VkDebugUtilsMessengerCreateInfoEXT mci = {
        .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
        .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                           VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
        .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT,
        .pfnUserCallback = debug_cb,
        .pUserData = ctx,
    };
    VkInstanceCreateInfo ici = {
        .sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO,
        .pNext = desc->validate && ctx->debug_utils ? &mci : NULL,
        .pApplicationInfo = &app,
        .enabledLayerCount = layer_count,
        .ppEnabledLayerNames = layers,
        .enabledExtensionCount = ext_count,
        .ppEnabledExtensionNames = exts,
    };
    VkResult vr = vkCreateInstance(&ici, NULL, &ctx->instance);
    if (vr != VK_SUCCESS) {
        rn_logf(&ctx->log, RN_LOG_ERROR, "vkCreateInstance: %s", rn_vk_result_str(vr));
        return vr == VK_ERROR_INCOMPATIBLE_DRIVER ? RN_ERR_NO_DEVICE : RN_ERR_VULKAN;
    }
    volkLoadInstance(ctx->instance);
    if (desc->validate && ctx->debug_utils)
        RN_VK_GOTO(ctx, vkCreateDebugUtilsMessengerEXT(ctx->instance, &mci, NULL, &ctx->messenger),
                   st);

    const char *want = desc->device;
    if (!want || !*want) want = getenv("NOCTURNE_DEVICE");
    if ((st = pick_device(ctx, want)) != RN_OK) goto fail;

    VkPhysicalDeviceFeatures avail;
    vkGetPhysicalDeviceFeatures(ctx->phys, &avail);
    if (!avail.geometryShader || !avail.sampleRateShading || !avail.depthClamp) {
        rn_logf(&ctx->log, RN_LOG_ERROR,
                "device lacks geometry shaders / sample shading / depth clamp");
        st = RN_ERR_UNSUPPORTED;
        goto fail;
    }
    {
        /* 4x MSAA's per-sample pass is a compute shader adding into the 4x HDR target and its edge
         * list is compacted with subgroup ballots: without those, msaa stays off (1x only) */
        VkPhysicalDeviceSubgroupProperties sg = {
            .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
        VkPhysicalDeviceProperties2 p2 = {.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2,
                                          .pNext = &sg};
        vkGetPhysicalDeviceProperties2(ctx->phys, &p2);
        const VkSubgroupFeatureFlags need = VK_SUBGROUP_FEATURE_BASIC_BIT |
                                            VK_SUBGROUP_FEATURE_ARITHMETIC_BIT |
                                            VK_SUBGROUP_FEATURE_BALLOT_BIT;
        if (!avail.shaderStorageImageMultisample ||
            !(ctx->props.limits.storageImageSampleCounts & VK_SAMPLE_COUNT_4_BIT) ||
            (sg.supportedOperations & need) != need ||
            !(sg.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT)) {
            rn_logf(
                &ctx->log, RN_LOG_WARN,
                "device lacks multisampled storage images or compute subgroup ballots: msaa off");
            ctx->color_samples &= ~(VkSampleCountFlags)VK_SAMPLE_COUNT_4_BIT;
        }
        /* MSAA pass 1's stencil is an S8_UINT image, sampled by the edge list: optional in Vulkan
         */
        if ((ctx->color_samples & VK_SAMPLE_COUNT_4_BIT) &&
            !format_renders(ctx->phys, VK_FORMAT_S8_UINT,
                            VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT |
                                VK_IMAGE_USAGE_SAMPLED_BIT,
                            VK_SAMPLE_COUNT_4_BIT)) {
            rn_logf(&ctx->log, RN_LOG_WARN, "device lacks 4x S8_UINT stencil images: msaa off");
            ctx->color_samples &= ~(VkSampleCountFlags)VK_SAMPLE_COUNT_4_BIT;
        }
        /* G-buffer normals in RGBA16 SNORM (finer than half floats near +-1, and cheaper for
         * lavapipe to write) where the device renders to it at every sample count msaa uses;
         * else RGBA16F, which every device must */
        const VkImageUsageFlags nu = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                     VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        VkSampleCountFlags ns =
            VK_SAMPLE_COUNT_1_BIT | (ctx->color_samples & VK_SAMPLE_COUNT_4_BIT);
        ctx->gbuf_normal_format = format_renders(ctx->phys, VK_FORMAT_R16G16B16A16_SNORM, nu, ns)
                                      ? VK_FORMAT_R16G16B16A16_SNORM
                                      : VK_FORMAT_R16G16B16A16_SFLOAT;
    }
    float prio = 1.f;
    VkDeviceQueueCreateInfo qci = {
        .sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
        .queueFamilyIndex = ctx->queue_family,
        .queueCount = 1,
        .pQueuePriorities = &prio,
    };
    VkPhysicalDeviceVulkan13Features f13 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES,
        .dynamicRendering = VK_TRUE,
        .synchronization2 = VK_TRUE,
        /* SPIR-V 1.6 (vulkan1.3 target) declares compute sizes with LocalSizeId */
        .maintenance4 = VK_TRUE,
    };
    VkPhysicalDeviceVulkan12Features f12 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES,
        .pNext = &f13,
        .hostQueryReset = VK_TRUE,
        .scalarBlockLayout = VK_FALSE,
    };
    VkPhysicalDeviceFeatures2 f2 = {
        .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2,
        .pNext = &f12,
        .features =
            {
                .geometryShader = VK_TRUE,
                .tessellationShader = avail.tessellationShader,
                .sampleRateShading = VK_TRUE,
                .depthClamp = VK_TRUE,
                .independentBlend = avail.independentBlend,
                .multiViewport = avail.multiViewport,
                .samplerAnisotropy = avail.samplerAnisotropy,
                .pipelineStatisticsQuery = avail.pipelineStatisticsQuery,
                .fragmentStoresAndAtomics = avail.fragmentStoresAndAtomics,
                .shaderStorageImageMultisample = avail.shaderStorageImageMultisample,
                .fillModeNonSolid = avail.fillModeNonSolid,
                .depthBiasClamp = avail.depthBiasClamp,
                .imageCubeArray = avail.imageCubeArray,
                .shaderImageGatherExtended = avail.shaderImageGatherExtended,
                .shaderClipDistance = avail.shaderClipDistance, /* planar reflection */
            },
    };
    const char *dev_exts[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    VkDeviceCreateInfo dci = {
        .sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO,
        .pNext = &f2,
        .queueCreateInfoCount = 1,
        .pQueueCreateInfos = &qci,
        .enabledExtensionCount = 1,
        .ppEnabledExtensionNames = dev_exts,
    };
    RN_VK_GOTO(ctx, vkCreateDevice(ctx->phys, &dci, NULL, &ctx->device), st);
    vkGetDeviceQueue(ctx->device, ctx->queue_family, 0, &ctx->queue);
    RN_NAME(ctx, VK_OBJECT_TYPE_DEVICE, ctx->device, "nocturne device");
    RN_NAME(ctx, VK_OBJECT_TYPE_QUEUE, ctx->queue, "nocturne queue");

    VkCommandPoolCreateInfo pci = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
        .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
        .queueFamilyIndex = ctx->queue_family,
    };
    RN_VK_GOTO(ctx, RN_FAULT_VK(vkCreateCommandPool(ctx->device, &pci, NULL, &ctx->cmd_pool)), st);
    RN_NAME(ctx, VK_OBJECT_TYPE_COMMAND_POOL, ctx->cmd_pool, "command pool");
    VkFenceCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    RN_VK_GOTO(ctx, RN_FAULT_VK(vkCreateFence(ctx->device, &fci, NULL, &ctx->fence)), st);
    RN_NAME(ctx, VK_OBJECT_TYPE_FENCE, ctx->fence, "frame fence");
    ctx->fence_timeout_ns = fence_timeout_ns(ctx, desc);
    return RN_OK;
fail:
    rn_ctx_destroy(ctx);
    return st;
}

void rn_ctx_destroy(rn_ctx *ctx) {
    if (!ctx) return;
    if (ctx->device) {
        rn_device_idle(ctx);
        rn_allocator_destroy(ctx);
        if (ctx->fence) vkDestroyFence(ctx->device, ctx->fence, NULL);
        if (ctx->cmd_pool) vkDestroyCommandPool(ctx->device, ctx->cmd_pool, NULL);
        vkDestroyDevice(ctx->device, NULL);
    }
    if (ctx->messenger) vkDestroyDebugUtilsMessengerEXT(ctx->instance, ctx->messenger, NULL);
    if (ctx->instance) vkDestroyInstance(ctx->instance, NULL);
    ctx->device = VK_NULL_HANDLE;
    ctx->instance = VK_NULL_HANDLE;
    ctx->messenger = VK_NULL_HANDLE;
}
