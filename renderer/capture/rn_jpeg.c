/* rn_jpeg.c — JPEG encoder (libturbojpeg) for the MJPEG session stream and format=jpeg frames,
 * and the decoder tests use. 4:2:0 with the fast DCT: the stream wants milliseconds, and the
 * fast DCT's error is far below what 4:2:0 already gives away at q85. */
#include <stdlib.h>
#include <turbojpeg.h>

#include "rn_capture_int.h"

rn_status rn_jpeg_encode(const uint8_t *rgba, int w, int h, int quality, uint8_t **out,
                         size_t *out_size) {
    if (out) *out = NULL;
    if (out_size) *out_size = 0;
    if (!rgba || !out || !out_size || !rn_image_size_ok(w, h) || quality < 1 || quality > 100)
        return RN_ERR_INVALID;

    /* Encode into our own malloc'd worst-case buffer (NOREALLOC), so the caller frees with
     * free() and never with tjFree(). */
    unsigned long cap = tjBufSize(w, h, TJSAMP_420);
    if (cap == (unsigned long)-1) return RN_ERR_INVALID;
    unsigned char *buf = malloc(cap);
    if (!buf) return RN_ERR_NO_MEMORY;
    tjhandle tj = tjInitCompress();
    if (!tj) {
        free(buf);
        return RN_ERR_NO_MEMORY;
    }
    unsigned long size = cap;
    int rc = tjCompress2(tj, rgba, w, 0, h, TJPF_RGBA, &buf, &size, TJSAMP_420, quality,
                         TJFLAG_FASTDCT | TJFLAG_NOREALLOC);
    tjDestroy(tj);
    if (rc != 0 || size == 0 || size > cap) {
        free(buf);
        return RN_ERR_ENCODE;
    }
    unsigned char *shrunk = realloc(buf, size);
    *out = shrunk ? shrunk : buf;
    *out_size = size;
    return RN_OK;
}

rn_status rn_jpeg_decode(const uint8_t *data, size_t size, uint8_t **rgba, int *w, int *h) {
    if (rgba) *rgba = NULL;
    if (w) *w = 0;
    if (h) *h = 0;
    if (!data || !rgba || !w || !h) return RN_ERR_INVALID;
    if (size < 4 || size > (size_t)(unsigned long)-1) return RN_ERR_ENCODE;

    tjhandle tj = tjInitDecompress();
    if (!tj) return RN_ERR_NO_MEMORY;
    rn_status st = RN_ERR_ENCODE;
    uint8_t *pix = NULL;
    int iw = 0, ih = 0, subsamp = 0, colorspace = 0;
    if (tjDecompressHeader3(tj, data, (unsigned long)size, &iw, &ih, &subsamp, &colorspace) != 0)
        goto done;
    if (!rn_image_size_ok(iw, ih)) goto done;
    pix = malloc((size_t)iw * (size_t)ih * 4);
    if (!pix) {
        st = RN_ERR_NO_MEMORY;
        goto done;
    }
    /* STOPONWARNING turns a truncated or corrupt stream into an error instead of a grey-filled
     * image; LIMITSCANS bounds the work a hostile progressive file can ask for. */
    if (tjDecompress2(tj, data, (unsigned long)size, pix, iw, 0, ih, TJPF_RGBA,
                      TJFLAG_STOPONWARNING | TJFLAG_LIMITSCANS) != 0)
        goto done;
    *rgba = pix;
    *w = iw;
    *h = ih;
    pix = NULL;
    st = RN_OK;
done:
    free(pix);
    tjDestroy(tj);
    return st;
}
