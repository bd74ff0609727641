/* rn_status.c — names of rn_status values. */
#include "rn_status.h"

const char *rn_status_str(rn_status s) {
    static const char *const names[RN_STATUS_COUNT] = {
        "ok",          "invalid argument", "out of memory", "no Vulkan device", "Vulkan error",
        "device lost", "unsupported",      "encode error",  "I/O error",        "internal error",
    };
    if ((unsigned)s >= RN_STATUS_COUNT) return "unknown status";
    return names[s];
}
