/* nc_exr_image.h — decode every channel of part 0 of an in-memory scanline EXR to float planes
 * with OpenEXRCore (the reader render tests check the capture encoder and the HDR goldens
 * with). Header only; the including target links OpenEXR. */
#ifndef NC_EXR_IMAGE_H
#define NC_EXR_IMAGE_H
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

#include "nc_exr_mem.h"

#define NC_EXR_MAXCH 16
typedef struct nc_exr_image {
    int w, h, nch;
    char names[NC_EXR_MAXCH][32];
    exr_pixel_type_t types[NC_EXR_MAXCH];
    float *planes[NC_EXR_MAXCH]; /* w*h each, decoded to float by the library */
} nc_exr_image;

static inline const float *nc_exr_plane(const nc_exr_image *im, const char *name) {
    for (int c = 0; c < im->nch; c++)
        if (!strcmp(im->names[c], name)) return im->planes[c];
    return NULL;
}

static inline void nc_exr_image_free(nc_exr_image *im) {
    for (int c = 0; c < im->nch; c++) {
        free(im->planes[c]);
        im->planes[c] = NULL;
    }
    im->nch = 0;
}

/* Read every channel of part 0 of an open context as float planes. */
static inline bool nc_exr_read_channels(exr_context_t ctx, nc_exr_image *im) {
    memset(im, 0, sizeof *im);
    exr_attr_box2i_t dw;
    if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS) return false;
    im->w = dw.max.x - dw.min.x + 1;
    im->h = dw.max.y - dw.min.y + 1;
    const exr_attr_chlist_t *cl = NULL;
    if (im->w <= 0 || im->h <= 0 || exr_get_channels(ctx, 0, &cl) != EXR_ERR_SUCCESS || !cl ||
        cl->num_channels > NC_EXR_MAXCH)
        return false;
    for (int c = 0; c < cl->num_channels; c++) {
        snprintf(im->names[c], sizeof im->names[c], "%s", cl->entries[c].name.str);
        im->types[c] = cl->entries[c].pixel_type;
        im->planes[c] = calloc((size_t)im->w * im->h, sizeof(float));
        im->nch = c + 1;
        if (!im->planes[c]) return false;
    }
    int32_t lines = 0;
    if (exr_get_scanlines_per_chunk(ctx, 0, &lines) != EXR_ERR_SUCCESS || lines <= 0) return false;
    exr_decode_pipeline_t dec;
    memset(&dec, 0, sizeof dec);
    bool have = false, ok = true;
    for (int y = dw.min.y; ok && y <= dw.max.y; y += lines) {
        exr_chunk_info_t ci;
        ok = exr_read_scanline_chunk_info(ctx, 0, y, &ci) == EXR_ERR_SUCCESS;
        if (!ok) break;
        ok = (have ? exr_decoding_update(ctx, 0, &ci, &dec)
                   : exr_decoding_initialize(ctx, 0, &ci, &dec)) == EXR_ERR_SUCCESS;
        if (!ok) break;
        have = true;
        for (int c = 0; ok && c < dec.channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            float *dst = (float *)nc_exr_plane(im, ch->channel_name);
            ok = dst != NULL;
            if (!ok) break;
            ch->decode_to_ptr = (uint8_t *)(dst + (size_t)(ci.start_y - dw.min.y) * im->w);
            ch->user_pixel_stride = 4;
            ch->user_line_stride = im->w * 4;
            ch->user_bytes_per_element = 4;
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (ok && y == dw.min.y)
            ok = exr_decoding_choose_default_routines(ctx, 0, &dec) == EXR_ERR_SUCCESS;
        if (ok) ok = exr_decoding_run(ctx, 0, &dec) == EXR_ERR_SUCCESS;
    }
    if (have) exr_decoding_destroy(ctx, &dec);
    return ok;
}

/* Decode EXR bytes (strict header) into *im; false (with *im freed) on any failure. */
static inline bool nc_exr_decode(const uint8_t *data, size_t size, nc_exr_image *im,
                                 const char *name) {
    nc_exr_mem src = {data, size};
    exr_context_t ctx = NULL;
    memset(im, 0, sizeof *im);
    if (nc_exr_mem_open(&ctx, &src, EXR_CONTEXT_FLAG_STRICT_HEADER, name) != EXR_ERR_SUCCESS)
        return false;
    bool ok = nc_exr_read_channels(ctx, im);
    exr_finish(&ctx);
    if (!ok) nc_exr_image_free(im);
    return ok;
}

#endif
