/* rn_heap.h — process-wide malloc tuning for a program that renders on a software Vulkan device.
 * The renderer library never changes process state itself; the programs that want this (the
 * nocturne command, the render tests and the benchmarks) call it first thing in main(). */
#ifndef RN_HEAP_H
#define RN_HEAP_H

/* Keep freed heap memory (glibc: trim above 512 MiB, grow 64 MiB at a time, blocks up to 32 MiB
 * from the heap). Does nothing where the environment tunes malloc itself (GLIBC_TUNABLES,
 * MALLOC_*_) or the C library is not glibc. Not thread-safe: call before starting threads. */
void rn_heap_tune(void);

/* Gives the heap memory malloc keeps (free, but above the trim threshold rn_heap_tune sets, or
 * inside the heap) back to the kernel: for an idle process after it freed a large frame. Costs
 * page faults when the memory is touched again, so never between the frames of a busy stream.
 * Thread-safe; does nothing where the C library is not glibc. */
void rn_heap_trim(void);

#endif
