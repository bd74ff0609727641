/* rn_status.c — names of rn_status values, and the failure path of rn_check.h's checks. */
#include "rn_status.h"

#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

#include "rn_check.h"

const char *rn_status_str(rn_status s) {
    static const char *const names[RN_STATUS_COUNT] = {
        "ok",           "invalid argument", "out of memory", "no Vulkan device",
        "Vulkan error", "device lost",      "unsupported",   "encode error",
        "I/O error",    "internal error",   "cancelled",
    };
    if ((unsigned)s >= RN_STATUS_COUNT) return "unknown status";
    return names[s];
}

static atomic_uint check_failures;

void rn_check_failed(const char *expr, const char *file, int line) {
    atomic_fetch_add(&check_failures, 1);
    fprintf(stderr, "nocturne: internal check failed: %s at %s:%d\n", expr, file, line);
#ifdef RN_CHECK_ABORT
    abort();
#endif
}

unsigned rn_check_failures(void) { return atomic_load(&check_failures); }
