/* rn_capture.h — image encoders (PNG via libpng, JPEG via libturbojpeg, OpenEXR via the
 * OpenEXRCore C API, all written into memory) and the decoders tests use to check them.
 * Thread-safe: no shared state, so the server encodes on worker threads while the render thread
 * renders. Encoders take trusted pixel data; decoders are safe on untrusted bytes. */
#ifndef RN_CAPTURE_H
#define RN_CAPTURE_H

#include <stddef.h>
#include <stdint.h>

#include "../rn_status.h"

/* Size limits of every encoder and decoder here: a header claiming more is rejected before
 * anything is allocated for its pixels. */
enum { RN_IMAGE_MAX_SIDE = 16384, RN_IMAGE_MAX_PIXELS = 64 * 1024 * 1024 };

/* PNG of 8-bit RGBA pixels (rows top to bottom, stride w*4), written as 8-bit RGB (alpha
 * dropped when every alpha is 255, else RGBA). level: zlib level 0..9; live frames use 1 with the
 * SUB filter (see DESIGN.md's encode costs). *out is malloc'd; caller frees. */
rn_status rn_png_encode(const uint8_t *rgba, int w, int h, int level, uint8_t **out,
                        size_t *out_size);

/* PNG encoder knobs beyond the level, for benchmarks and offline captures; zero fields mean the
 * live-frame defaults rn_png_encode uses. */
enum { RN_PNG_FILTER_SUB = 0, RN_PNG_FILTER_NONE, RN_PNG_FILTER_ADAPTIVE }; /* adaptive: all five */
enum {
    RN_PNG_STRATEGY_AUTO = 0,
    RN_PNG_STRATEGY_DEFAULT,
    RN_PNG_STRATEGY_RLE,
    RN_PNG_STRATEGY_HUFFMAN
};
typedef struct rn_png_opts {
    int level;    /* zlib level 0..9 */
    int filter;   /* RN_PNG_FILTER_* */
    int strategy; /* RN_PNG_STRATEGY_*; AUTO picks the faster one measured for the filter */
} rn_png_opts;
rn_status rn_png_encode_ex(const uint8_t *rgba, int w, int h, const rn_png_opts *opts,
                           uint8_t **out, size_t *out_size);

/* JPEG (4:2:0, baseline) of 8-bit RGBA pixels at quality 1..100. *out from malloc. */
rn_status rn_jpeg_encode(const uint8_t *rgba, int w, int h, int quality, uint8_t **out,
                         size_t *out_size);

/* Decoders to RGBA8 (malloc'd). Safe on any bytes: bad data -> RN_ERR_ENCODE. */
rn_status rn_png_decode(const uint8_t *data, size_t size, uint8_t **rgba, int *w, int *h);
rn_status rn_jpeg_decode(const uint8_t *data, size_t size, uint8_t **rgba, int *w, int *h);

/* EXR compression, values equal to nc_exr_compression of api/nc_params.h. */
enum { RN_EXR_ZIP = 0, RN_EXR_NONE, RN_EXR_PIZ, RN_EXR_RLE, RN_EXR_ZIPS };

/* Layer mask, equal to NC_LAYER_* of api/nc_params.h. */
enum { RN_EXR_RGBA = 1, RN_EXR_Z = 2, RN_EXR_N = 4, RN_EXR_ALBEDO = 8, RN_EXR_COC = 16 };

typedef struct rn_exr_desc {
    int width, height;
    int compression;     /* RN_EXR_* */
    unsigned layers;     /* RN_EXR_* mask; a layer whose pointer is NULL is skipped */
    const float *rgba;   /* w*h*4 linear HDR, written as half R,G,B,A */
    const float *depth;  /* w*h camera-space depth (m), float Z */
    const float *normal; /* w*h*3 world normal, half N.X,N.Y,N.Z */
    const float *albedo; /* w*h*3, half albedo.R,G,B */
    const float *coc;    /* w*h signed circle of confusion (px), float coc.Y */
    /* header attributes */
    float focus_m, aperture_fstop, focal_length_mm;
    float world_to_camera[16], world_to_ndc[16]; /* row-major m44f, OpenEXR convention */
    const char *cap_date;                        /* "YYYY:MM:DD HH:MM:SS"; NULL = now */
    const char *params;                          /* nocturne:params (canonical parameters) */
    const char *build;                           /* nocturne:build */
    int threads;                                 /* compression threads, 0 = one */
} rn_exr_desc;

/* Encode a one-part scanline EXR into memory. *out from malloc; caller frees. */
rn_status rn_exr_encode(const rn_exr_desc *d, uint8_t **out, size_t *out_size);

#endif
