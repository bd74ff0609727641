/* rn_device.h — the device and its memory (rn_device.c, rn_resources.c): logging, the Vulkan
 * check macros, the device-memory sub-allocator and the device context. Private to renderer/. */
#ifndef RN_DEVICE_H
#define RN_DEVICE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <time.h>
#include <volk.h>

#include "../rn.h"
#include "../rn_check.h"
#include "../rn_fault.h"

/* Monotonic wall clock in milliseconds (CPU-side timings of a frame). */
static inline double rn_now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* ---- logging ---- */

typedef struct rn_log {
    rn_log_fn fn;
    void *user;
} rn_log;

void rn_logf(const rn_log *log, rn_log_level level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

const char *rn_vk_result_str(VkResult r);

/* Log the failing call with file, line and VkResult, mark device loss (sticky), and return
 * RN_ERR_VULKAN / RN_ERR_DEVICE_LOST from the enclosing function. Never asserts. */
#define RN_VK(ctx, call)                                                                           \
    do {                                                                                           \
        VkResult rn_vk_r_ = (call);                                                                \
        if (rn_vk_r_ != VK_SUCCESS) return rn_vk_fail((ctx), rn_vk_r_, #call, __FILE__, __LINE__); \
    } while (0)
/* Same, but jumps to `fail` after setting `st` (for constructors with goto unwinding). */
#define RN_VK_GOTO(ctx, call, st)                                                                  \
    do {                                                                                           \
        VkResult rn_vk_r_ = (call);                                                                \
        if (rn_vk_r_ != VK_SUCCESS) {                                                              \
            (st) = rn_vk_fail((ctx), rn_vk_r_, #call, __FILE__, __LINE__);                         \
            goto fail;                                                                             \
        }                                                                                          \
    } while (0)
/* A Vulkan object creation or memory allocation the fault injection (rn_fault.h) may fail. */
#define RN_FAULT_VK(call) (rn_fault_hit(RN_FAULT_VULKAN) ? VK_ERROR_OUT_OF_DEVICE_MEMORY : (call))
#define RN_TRY(expr)                                                                               \
    do {                                                                                           \
        rn_status rn_try_s_ = (expr);                                                              \
        if (rn_try_s_ != RN_OK) return rn_try_s_;                                                  \
    } while (0)

/* ---- device memory sub-allocation ---- */

#define RN_MEM_BLOCK_SIZE (64ull << 20)
#define RN_MEM_MAX_BLOCKS 64
#define RN_MEM_MAX_FREE 256

typedef struct rn_mem_block {
    VkDeviceMemory memory;
    VkDeviceSize size;
    uint32_t type_index;
    void *mapped; /* persistently mapped when host-visible */
    uint32_t free_count;
    struct {
        VkDeviceSize offset, size;
    } free[RN_MEM_MAX_FREE];
    uint32_t live; /* allocations in this block */
} rn_mem_block;

typedef struct rn_alloc {
    uint32_t block; /* UINT32_MAX = none */
    VkDeviceSize offset, size;
    void *mapped; /* host pointer when the memory is mapped */
} rn_alloc;

typedef struct rn_allocator {
    rn_mem_block blocks[RN_MEM_MAX_BLOCKS];
    uint32_t block_count;
    VkDeviceSize bytes_live, bytes_reserved;
} rn_allocator;

/* ---- the device context ---- */

typedef struct rn_ctx {
    rn_log log;
    VkInstance instance;
    VkDebugUtilsMessengerEXT messenger;
    bool debug_utils;
    VkPhysicalDevice phys;
    VkPhysicalDeviceProperties props;
    VkPhysicalDeviceMemoryProperties mem_props;
    VkDevice device;
    VkQueue queue;
    uint32_t queue_family;
    VkCommandPool cmd_pool;
    VkFence fence;
    char device_name[256];
    bool device_lost; /* sticky */
    bool device_hung; /* device_lost because a fence wait timed out (rn_wait_fence) */
    uint64_t fence_timeout_ns;
    uint32_t validation_errors;
    uint32_t validation_warnings;
    rn_allocator alloc;
    VkSampleCountFlags color_samples; /* supported colour sample counts */
    VkFormat gbuf_normal_format; /* G-buffer normals: RGBA16 SNORM where the device renders to it,
                                    else RGBA16F */
} rn_ctx;

rn_status rn_vk_fail(rn_ctx *ctx, VkResult r, const char *call, const char *file, int line);

/* Wait for ctx->fence, at most ctx->fence_timeout_ns: a timeout means a hung device, which is
 * marked lost (sticky) and answers RN_ERR_DEVICE_LOST, so no thread waits on it forever. */
rn_status rn_wait_fence(rn_ctx *ctx);
/* vkDeviceWaitIdle before destruction, skipped on a hung device (it would never return). */
void rn_device_idle(rn_ctx *ctx);

rn_status rn_ctx_create(rn_ctx *ctx, const rn_renderer_desc *desc);
void rn_ctx_destroy(rn_ctx *ctx);
/* Name a Vulkan object for debuggers and validation messages (no-op without debug utils). */
void rn_name(rn_ctx *ctx, VkObjectType type, uint64_t handle, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
#define RN_NAME(ctx, type, h, ...) rn_name((ctx), (type), (uint64_t)(uintptr_t)(h), __VA_ARGS__)

rn_status rn_mem_alloc(rn_ctx *ctx, const VkMemoryRequirements *req, VkMemoryPropertyFlags want,
                       rn_alloc *out);
void rn_mem_free(rn_ctx *ctx, rn_alloc *a);
/* Gives every empty block back to the driver; returns how many. Nothing may be in flight that
 * uses them (they are empty: nothing can be). */
uint32_t rn_mem_release_empty(rn_ctx *ctx);
void rn_allocator_destroy(rn_ctx *ctx);

#endif
