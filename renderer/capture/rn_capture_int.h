/* rn_capture_int.h — private to renderer/capture: the growing output buffer every encoder writes
 * into, and the argument checks the encoders and decoders share. Not installed, not used
 * outside this directory. */
#ifndef RN_CAPTURE_INT_H
#define RN_CAPTURE_INT_H

#include <stddef.h>
#include <stdint.h>

#include "rn_capture.h"

/* Output of an encoder. `size` is the high-water mark of what was written (EXR writes at offsets,
 * out of order, like pwrite); `failed` is sticky once a growth failed. */
typedef struct rn_membuf {
    uint8_t *data;
    size_t size, cap;
    int failed;
} rn_membuf;

/* Reserve room for at least `cap` bytes. Returns 0 on success, -1 (and sets failed) on OOM. */
int rn_membuf_reserve(rn_membuf *b, size_t cap);

/* Copy `n` bytes to byte offset `off`, growing as needed; a gap reads as zeros. 0 or -1. */
int rn_membuf_write_at(rn_membuf *b, size_t off, const void *src, size_t n);

/* Hand the bytes to the caller (shrunk to size), leaving b empty. */
void rn_membuf_take(rn_membuf *b, uint8_t **out, size_t *out_size);

void rn_membuf_free(rn_membuf *b);

/* True when w x h is inside RN_IMAGE_MAX_SIDE / RN_IMAGE_MAX_PIXELS (both >= 1). */
int rn_image_size_ok(long long w, long long h);

#endif
