/* rn_status.h — status codes of the renderer and its capture encoders. Anything a request or a
 * driver can cause is reported through these, never through assert. */
#ifndef RN_STATUS_H
#define RN_STATUS_H

typedef enum rn_status {
    RN_OK = 0,
    RN_ERR_INVALID,     /* bad argument from the caller */
    RN_ERR_NO_MEMORY,   /* host allocation failed */
    RN_ERR_NO_DEVICE,   /* no Vulkan device (or none matching --device) */
    RN_ERR_VULKAN,      /* a Vulkan call failed (logged with call, file, VkResult) */
    RN_ERR_DEVICE_LOST, /* sticky: the device is gone; every later call returns this */
    RN_ERR_UNSUPPORTED, /* the device lacks a needed feature, or a feature is not built */
    RN_ERR_ENCODE,      /* an image encoder failed */
    RN_ERR_IO,          /* file or shader I/O */
    RN_ERR_INTERNAL,    /* our bug, not the caller's: a graph that does not compile, a pipeline
                           the driver rejects, a broken invariant (NEVER/ALWAYS in rn_check.h) */
    RN_ERR_CANCELLED,   /* the caller's cancel flag was set (rn_renderer_set_cancel) */
    RN_STATUS_COUNT
} rn_status;

const char *rn_status_str(rn_status s);

/* Log levels and a replaceable sink (tests capture messages through it). */
typedef enum rn_log_level { RN_LOG_DEBUG = 0, RN_LOG_INFO, RN_LOG_WARN, RN_LOG_ERROR } rn_log_level;
typedef void (*rn_log_fn)(void *user, rn_log_level level, const char *msg);

#endif
