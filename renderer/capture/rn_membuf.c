/* rn_membuf.c — the growing memory buffer the PNG and EXR writers stream into, so an encoded
 * frame never touches the filesystem on its way to an HTTP response. */
#include <stdlib.h>
#include <string.h>

#include "rn_capture_int.h"

int rn_membuf_reserve(rn_membuf *b, size_t cap) {
    if (b->failed) return -1;
    if (cap <= b->cap) return 0;
    size_t ncap = b->cap ? b->cap : 4096;
    while (ncap < cap) {
        if (ncap > SIZE_MAX / 2) {
            ncap = cap;
            break;
        }
        ncap *= 2;
    }
    uint8_t *p = realloc(b->data, ncap);
    if (!p) {
        b->failed = 1;
        return -1;
    }
    b->data = p;
    b->cap = ncap;
    return 0;
}

int rn_membuf_write_at(rn_membuf *b, size_t off, const void *src, size_t n) {
    if (off > SIZE_MAX - n) {
        b->failed = 1;
        return -1;
    }
    if (rn_membuf_reserve(b, off + n) != 0) return -1;
    /* A gap (EXR fills its chunk offset table last, at exr_finish) must read as zeros.
     * Nothing past size is ever zeroed ahead of time, so a generous reserve costs no page. */
    if (off > b->size) memset(b->data + b->size, 0, off - b->size);
    if (n) memcpy(b->data + off, src, n);
    if (off + n > b->size) b->size = off + n;
    return 0;
}

void rn_membuf_take(rn_membuf *b, uint8_t **out, size_t *out_size) {
    uint8_t *p = b->data;
    if (p && b->size && b->size < b->cap) {
        uint8_t *q = realloc(p, b->size);
        if (q) p = q; /* shrinking failed: the larger block is still valid */
    }
    *out = p;
    *out_size = b->size;
    b->data = NULL;
    b->size = b->cap = 0;
}

void rn_membuf_free(rn_membuf *b) {
    free(b->data);
    b->data = NULL;
    b->size = b->cap = 0;
}

int rn_image_size_ok(long long w, long long h) {
    return w >= 1 && h >= 1 && w <= RN_IMAGE_MAX_SIDE && h <= RN_IMAGE_MAX_SIDE &&
           w * h <= (long long)RN_IMAGE_MAX_PIXELS;
}
