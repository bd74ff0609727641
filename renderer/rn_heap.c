/* rn_heap.c — see rn_heap.h.
 *
 * A software Vulkan device (lavapipe) allocates and frees its bins and geometry-shader output
 * on the heap for every draw; glibc returns the top of each heap to the kernel as soon as it
 * is free and grows it back on the next draw, and every returned page faults again when it is
 * touched: on the 2-core VMs that made the DoF scatter swing between 27 and 125 ms with the
 * number of quads. Keeping freed memory (trim only above 512 MiB) and growing heaps 64 MiB at
 * a time removes that; the process keeps its peak heap, which it reaches again next frame. */
#include "rn_heap.h"

#include <stdlib.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

void rn_heap_tune(void) {
#ifdef __GLIBC__
    /* an environment that tunes malloc itself keeps its settings */
    if (getenv("GLIBC_TUNABLES") || getenv("MALLOC_TRIM_THRESHOLD_") || getenv("MALLOC_TOP_PAD_") ||
        getenv("MALLOC_MMAP_THRESHOLD_"))
        return;
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    mallopt(M_TOP_PAD, 64 << 20);
    /* setting the trim threshold freezes glibc's sliding mmap threshold at 128 KiB: blocks up
     * to 32 MiB (glibc's ceiling) come from the heap too, or each would be mapped anew */
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
#endif
}

void rn_heap_trim(void) {
#ifdef __GLIBC__
    malloc_trim(0); /* every arena, and the free pages inside them too (glibc >= 2.8) */
#endif
}
