/* rn_fault.c — see rn_fault.h. */
#include "rn_fault.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

static atomic_bool armed_any; /* the fast path: false when no kind is armed */
static struct {
    atomic_uint_fast64_t target; /* first call to fail; 0 = disarmed */
    atomic_uint_fast64_t last;   /* last call to fail */
    atomic_uint_fast64_t calls;
    atomic_bool fired;
} faults[RN_FAULT_KIND_COUNT];

void rn_fault_arm(rn_fault_kind kind, uint64_t n) { rn_fault_arm_range(kind, n, n); }

void rn_fault_arm_range(rn_fault_kind kind, uint64_t first, uint64_t last) {
    if ((unsigned)kind >= RN_FAULT_KIND_COUNT) return;
    atomic_store(&faults[kind].target, 0);
    atomic_store(&faults[kind].calls, 0);
    atomic_store(&faults[kind].fired, false);
    atomic_store(&faults[kind].last, last < first ? first : last);
    atomic_store(&faults[kind].target, first);
    bool any = false;
    for (int k = 0; k < RN_FAULT_KIND_COUNT; k++) any |= atomic_load(&faults[k].target) != 0;
    atomic_store(&armed_any, any);
}

void rn_fault_disarm_all(void) {
    for (int k = 0; k < RN_FAULT_KIND_COUNT; k++) atomic_store(&faults[k].target, 0);
    atomic_store(&armed_any, false);
}

uint64_t rn_fault_calls(rn_fault_kind kind) {
    return (unsigned)kind < RN_FAULT_KIND_COUNT ? atomic_load(&faults[kind].calls) : 0;
}

bool rn_fault_fired(rn_fault_kind kind) {
    return (unsigned)kind < RN_FAULT_KIND_COUNT && atomic_load(&faults[kind].fired);
}

bool rn_fault_hit(rn_fault_kind kind) {
    if (!atomic_load_explicit(&armed_any, memory_order_relaxed)) return false;
    uint64_t target = atomic_load(&faults[kind].target);
    if (!target) return false;
    /* each call gets its own count, even with two threads allocating */
    uint64_t c = atomic_fetch_add(&faults[kind].calls, 1) + 1;
    if (c < target || c > atomic_load(&faults[kind].last)) return false;
    atomic_store(&faults[kind].fired, true);
    return true;
}

void *rn_malloc(size_t size) { return rn_fault_hit(RN_FAULT_HOST) ? NULL : malloc(size); }
void *rn_calloc(size_t n, size_t size) {
    return rn_fault_hit(RN_FAULT_HOST) ? NULL : calloc(n, size);
}
void *rn_realloc(void *p, size_t size) {
    return rn_fault_hit(RN_FAULT_HOST) ? NULL : realloc(p, size);
}

bool rn_fault_arm_spec(const char *spec) {
    static const char *const names[RN_FAULT_KIND_COUNT] = {"host", "vulkan", "fence", "graph",
                                                           "textures"};
    uint64_t n[RN_FAULT_KIND_COUNT] = {0}, m[RN_FAULT_KIND_COUNT] = {0};
    bool named[RN_FAULT_KIND_COUNT] = {false};
    const char *p = spec;
    while (p && *p) {
        int k = 0;
        while (k < RN_FAULT_KIND_COUNT && strncmp(p, names[k], strlen(names[k]))) k++;
        if (k == RN_FAULT_KIND_COUNT || p[strlen(names[k])] != ':') return false;
        char *end;
        named[k] = true;
        n[k] = m[k] = strtoull(p + strlen(names[k]) + 1, &end, 10);
        if (end == p + strlen(names[k]) + 1) return false;
        if (*end == '-') {
            const char *q = end + 1;
            m[k] = strtoull(q, &end, 10);
            if (end == q) return false;
        }
        if (*end && *end != ',') return false;
        p = *end ? end + 1 : end;
    }
    for (int k = 0; k < RN_FAULT_KIND_COUNT; k++) /* the kinds named; the others stay as they are */
        if (named[k]) rn_fault_arm_range((rn_fault_kind)k, n[k], m[k]);
    return true;
}
