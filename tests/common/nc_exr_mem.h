/* nc_exr_mem.h — open an EXR held in memory with OpenEXRCore (for tests that decode what the
 * renderer or the capture code encoded). Header only. */
#ifndef NC_EXR_MEM_H
#define NC_EXR_MEM_H
#include <openexr.h>
#include <stdint.h>
#include <string.h>

typedef struct nc_exr_mem {
    const uint8_t *data;
    size_t size;
} nc_exr_mem;

static inline int64_t nc_exr_mem_read(exr_const_context_t ctxt, void *user, void *buffer,
                                      uint64_t sz, uint64_t offset,
                                      exr_stream_error_func_ptr_t error_cb) {
    (void)ctxt, (void)error_cb;
    const nc_exr_mem *m = user;
    if (offset >= m->size) return 0;
    uint64_t n = m->size - offset < sz ? m->size - offset : sz;
    memcpy(buffer, m->data + offset, n);
    return (int64_t)n;
}

static inline int64_t nc_exr_mem_size(exr_const_context_t ctxt, void *user) {
    (void)ctxt;
    return (int64_t)((const nc_exr_mem *)user)->size;
}

/* exr_start_read on src (which must outlive ctx) with the given context flags. */
static inline exr_result_t nc_exr_mem_open(exr_context_t *ctx, nc_exr_mem *src, int flags,
                                           const char *name) {
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = src;
    init.read_fn = nc_exr_mem_read;
    init.size_fn = nc_exr_mem_size;
    init.flags = flags;
    return exr_start_read(ctx, name, &init);
}

#endif
