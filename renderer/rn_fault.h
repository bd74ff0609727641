/* rn_fault.h — process-wide fault injection for tests: fail the Nth host allocation, the Nth
 * Vulkan object creation or memory allocation, the Nth fence wait (as a timeout), the Nth
 * frame-graph compile or the Nth scene texture build, counted from when it is armed. Always
 * compiled in: when nothing is armed a hook costs one relaxed atomic load, and the tests then
 * exercise the library the product links, not a special build. Thread-safe (scene textures are
 * generated on a second thread). */
#ifndef RN_FAULT_H
#define RN_FAULT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef enum rn_fault_kind {
    RN_FAULT_HOST = 0, /* rn_malloc / rn_calloc / rn_realloc return NULL */
    RN_FAULT_VULKAN,   /* an image, buffer, view, memory, pipeline, pool... creation fails */
    RN_FAULT_FENCE,    /* a fence wait times out (a hung device) */
    RN_FAULT_GRAPH,    /* the frame graph fails to compile (an internal error) */
    RN_FAULT_TEXTURES, /* a scene's texture arrays cannot be built (stand-ins are used) */
    RN_FAULT_KIND_COUNT
} rn_fault_kind;

/* Fail the nth call of `kind` from now (1 = the next one), once; n = 0 disarms `kind`. */
void rn_fault_arm(rn_fault_kind kind, uint64_t n);
/* Fail calls first..last of `kind` from now. */
void rn_fault_arm_range(rn_fault_kind kind, uint64_t first, uint64_t last);
void rn_fault_disarm_all(void);
/* Calls of `kind` counted since it was armed, and whether the armed fault has fired. */
uint64_t rn_fault_calls(rn_fault_kind kind);
bool rn_fault_fired(rn_fault_kind kind);

/* Arm from a spec such as "vulkan:3,textures:1-3" (kinds host, vulkan, fence, graph, textures;
 * N or a range N-M; kinds not named stay as they are); false, with nothing armed, when the spec
 * does not parse. For the HTTP tests
 * the server arms NOCTURNE_FAULT_OPEN this way before it creates the renderer, and NOCTURNE_FAULT
 * after its startup test render. */
bool rn_fault_arm_spec(const char *spec);

/* The hook: counts one call of `kind`; true when this call must fail. */
bool rn_fault_hit(rn_fault_kind kind);

/* The renderer's host allocations go through these (so RN_FAULT_HOST can fail them). */
void *rn_malloc(size_t size);
void *rn_calloc(size_t n, size_t size);
void *rn_realloc(void *p, size_t size);

#endif
