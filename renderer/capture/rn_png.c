/* rn_png.c — PNG encoder (libpng into memory) for /v1/frame and the session stream's stills, and
 * the PNG decoder tests and goldens use. Live frames favour speed: zlib level 1, the SUB filter
 * only, and RGB whenever the frame is opaque (a quarter less to filter and deflate). */
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "rn_capture_int.h"

/* Which encodes the AUTO strategy runs with Z_RLE (see the measurement where it is used). */
#define RN_PNG_AUTO_RLE(level, filter) ((level) <= 3 && (filter) != RN_PNG_FILTER_ADAPTIVE)

static void png_write_cb(png_structp png, png_bytep data, size_t n) {
    rn_membuf *b = png_get_io_ptr(png);
    /* longjmp out through png_error: libpng's own cleanup then runs in the caller's setjmp branch
     */
    if (rn_membuf_write_at(b, b->size, data, n) != 0) png_error(png, "out of memory");
}

static void png_flush_cb(png_structp png) { (void)png; }

/* libpng prints warnings to stderr by default; a server encoding trusted pixels has none worth a
 * log line, and errors arrive through the setjmp branch as a status. */
static void png_error_cb(png_structp png, png_const_charp msg) {
    (void)msg;
    png_longjmp(png, 1);
}
static void png_warning_cb(png_structp png, png_const_charp msg) {
    (void)png;
    (void)msg;
}

static int all_opaque(const uint8_t *rgba, size_t npix) {
    for (size_t i = 0; i < npix; i++)
        if (rgba[i * 4 + 3] != 255) return 0;
    return 1;
}

rn_status rn_png_encode_ex(const uint8_t *rgba, int w, int h, const rn_png_opts *opts,
                           uint8_t **out, size_t *out_size) {
    if (out) *out = NULL;
    if (out_size) *out_size = 0;
    if (!rgba || !opts || !out || !out_size || !rn_image_size_ok(w, h)) return RN_ERR_INVALID;
    if (opts->level < 0 || opts->level > 9) return RN_ERR_INVALID;
    if (opts->filter < RN_PNG_FILTER_SUB || opts->filter > RN_PNG_FILTER_ADAPTIVE)
        return RN_ERR_INVALID;
    if (opts->strategy < RN_PNG_STRATEGY_AUTO || opts->strategy > RN_PNG_STRATEGY_HUFFMAN)
        return RN_ERR_INVALID;

    const int opaque = all_opaque(rgba, (size_t)w * (size_t)h);
    int filters = PNG_FILTER_SUB;
    if (opts->filter == RN_PNG_FILTER_NONE) filters = PNG_FILTER_NONE;
    if (opts->filter == RN_PNG_FILTER_ADAPTIVE) filters = PNG_ALL_FILTERS;
    /* After SUB, flat and smooth areas become runs of equal residual bytes, which Z_RLE (matches
     * at distance 1 only) codes without the hash-chain search. bench_encode at level 1, 1280x720:
     * on a grainy night frame Z_RLE was ~4% faster and ~11% smaller than the default strategy; on
     * a mostly black frame equally fast and 3x smaller. Huffman-only is faster still on grainy
     * frames but 70x larger on flat ones, so it is opt-in. */
    int strategy = Z_DEFAULT_STRATEGY;
    if (opts->strategy == RN_PNG_STRATEGY_RLE ||
        (opts->strategy == RN_PNG_STRATEGY_AUTO && RN_PNG_AUTO_RLE(opts->level, opts->filter)))
        strategy = Z_RLE;
    if (opts->strategy == RN_PNG_STRATEGY_HUFFMAN) strategy = Z_HUFFMAN_ONLY;

    rn_membuf buf = {0};
    /* A first guess that saves most regrowth for a level-1 live frame; growth handles the rest. */
    if (rn_membuf_reserve(&buf, (size_t)w * (size_t)h + 1024) != 0) return RN_ERR_NO_MEMORY;

    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, png_error_cb, png_warning_cb);
    if (!png) {
        rn_membuf_free(&buf);
        return RN_ERR_NO_MEMORY;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        rn_membuf_free(&buf);
        return RN_ERR_NO_MEMORY;
    }
    if (setjmp(png_jmpbuf(png))) {
        /* Only png, info and buf are live here; none is modified after setjmp in a register. */
        rn_status st = buf.failed ? RN_ERR_NO_MEMORY : RN_ERR_ENCODE;
        png_destroy_write_struct(&png, &info);
        rn_membuf_free(&buf);
        return st;
    }
    png_set_write_fn(png, &buf, png_write_cb, png_flush_cb);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8,
                 opaque ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, opts->level);
    png_set_compression_strategy(png, strategy);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
    png_write_info(png, info);
    /* For RGB output the rows stay 4 bytes a pixel: libpng strips the (opaque) fourth byte. */
    if (opaque) png_set_filler(png, 0, PNG_FILLER_AFTER);
    for (int y = 0; y < h; y++) png_write_row(png, rgba + (size_t)y * (size_t)w * 4);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    rn_membuf_take(&buf, out, out_size);
    return RN_OK;
}

rn_status rn_png_encode(const uint8_t *rgba, int w, int h, int level, uint8_t **out,
                        size_t *out_size) {
    rn_png_opts o = {.level = level, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_AUTO};
    return rn_png_encode_ex(rgba, w, h, &o, out, out_size);
}

rn_status rn_png_decode(const uint8_t *data, size_t size, uint8_t **rgba, int *w, int *h) {
    if (rgba) *rgba = NULL;
    if (w) *w = 0;
    if (h) *h = 0;
    if (!data || !rgba || !w || !h) return RN_ERR_INVALID;
    if (size < 8 || png_sig_cmp(data, 0, 8) != 0) return RN_ERR_ENCODE;

    /* The simplified API keeps its own setjmp inside libpng and frees on every failure. It
     * gives 8-bit sRGB: files we write (8-bit, no gAMA) come back byte for byte. */
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&img, data, size)) {
        png_image_free(&img);
        return RN_ERR_ENCODE;
    }
    if (!rn_image_size_ok(img.width, img.height)) {
        png_image_free(&img);
        return RN_ERR_ENCODE;
    }
    img.format = PNG_FORMAT_RGBA;
    size_t n = PNG_IMAGE_SIZE(img);
    uint8_t *pix = malloc(n);
    if (!pix) {
        png_image_free(&img);
        return RN_ERR_NO_MEMORY;
    }
    if (!png_image_finish_read(&img, NULL, pix, 0, NULL)) {
        png_image_free(&img);
        free(pix);
        return RN_ERR_ENCODE;
    }
    png_image_free(&img);
    *rgba = pix;
    *w = (int)img.width;
    *h = (int)img.height;
    return RN_OK;
}
