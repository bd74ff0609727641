/* rn_exr.c — OpenEXR capture (format=exr): one part, scanline, lossless, written into memory
 * with the OpenEXRCore C API. Layers are the frame's linear HDR colour plus the G-buffer
 * products a compositor wants (depth, normal, albedo, circle of confusion); the header carries
 * the lens and camera so a capture can be matched to the request that made it.
 *
 * Threads: chunks are independent, so with desc->threads > 1 the chunks are packed and
 * compressed by a few pthreads (the calling thread is one of them) into per-chunk buffers, then
 * the calling thread writes them in increasing-y order. Only the calling thread ever writes to
 * the output buffer. */
#include <openexr.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#define RN_EXR_ZIP_LEVEL 1
#include <time.h>

#include "rn_capture_int.h"

enum { RN_EXR_MAX_THREADS = 16, RN_EXR_MAX_CHANNELS = 12 };

typedef struct exr_chan {
    const char *name;
    exr_pixel_type_t type;
    const float *src; /* interleaved: ncomp floats a pixel, this channel at src[comp] */
    int ncomp, comp;
} exr_chan;

typedef struct exr_stash {
    uint8_t *data;
    size_t size;
} exr_stash;

typedef struct exr_job {
    exr_context_t ctx;
    int part, width;
    const exr_chan *chans;
    int nchans;
    const exr_chunk_info_t *chunks;
    int nchunks;
    exr_stash *stash; /* NULL: one thread, the library writes each chunk as it is compressed */
    atomic_int next;  /* next chunk index to take */
    atomic_int err;   /* first failure (exr_result_t or -1 for out of memory), 0 while fine */
} exr_job;

static int64_t exr_write_cb(exr_const_context_t ctxt, void *user, const void *buffer, uint64_t sz,
                            uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
    rn_membuf *b = user;
    if (sz > SIZE_MAX || offset > SIZE_MAX ||
        rn_membuf_write_at(b, (size_t)offset, buffer, (size_t)sz) != 0) {
        if (error_cb) error_cb(ctxt, EXR_ERR_OUT_OF_MEMORY, "capture buffer growth failed");
        return -1;
    }
    return (int64_t)sz;
}

/* The library's default handler prints to stderr; failures reach the caller as a status. */
static void exr_error_cb(exr_const_context_t ctxt, exr_result_t code, const char *msg) {
    (void)ctxt;
    (void)code;
    (void)msg;
}

/* Replaces the pipeline's write step when several threads encode: keep the compressed bytes
 * for the calling thread to write in order. */
static exr_result_t exr_stash_chunk(exr_encode_pipeline_t *p) {
    exr_job *job = p->encoding_user_data;
    int idx = p->chunk.idx;
    if (idx < 0 || idx >= job->nchunks) return EXR_ERR_INVALID_ARGUMENT;
    exr_stash *s = &job->stash[idx];
    s->data = malloc(p->compressed_bytes ? p->compressed_bytes : 1);
    if (!s->data) return EXR_ERR_OUT_OF_MEMORY;
    memcpy(s->data, p->compressed_buffer, p->compressed_bytes);
    s->size = p->compressed_bytes;
    return EXR_ERR_SUCCESS;
}

static int exr_point_channels(exr_encode_pipeline_t *p, const exr_job *job, int start_y) {
    for (int c = 0; c < p->channel_count; c++) {
        exr_coding_channel_info_t *ci = &p->channels[c];
        const exr_chan *src = NULL;
        for (int k = 0; k < job->nchans; k++)
            if (strcmp(job->chans[k].name, ci->channel_name) == 0) src = &job->chans[k];
        if (!src) return -1;
        size_t first =
            (size_t)start_y * (size_t)job->width * (size_t)src->ncomp + (size_t)src->comp;
        ci->encode_from_ptr = (const uint8_t *)(src->src + first);
        ci->user_pixel_stride = src->ncomp * (int32_t)sizeof(float);
        ci->user_line_stride = job->width * src->ncomp * (int32_t)sizeof(float);
        ci->user_bytes_per_element = (int16_t)sizeof(float);
        ci->user_data_type = EXR_PIXEL_FLOAT;
    }
    return 0;
}

static void exr_fail(exr_job *job, int code) {
    int expected = 0;
    atomic_compare_exchange_strong(&job->err, &expected, code ? code : -1);
}

/* Take chunks until none are left or another worker failed. One pipeline a worker, reused
 * across its chunks so the packing and compression buffers are allocated once. */
static void *exr_worker(void *arg) {
    exr_job *job = arg;
    exr_encode_pipeline_t pipe;
    memset(&pipe, 0, sizeof pipe);
    int have_pipe = 0;
    for (;;) {
        if (atomic_load(&job->err)) break;
        int idx = atomic_fetch_add(&job->next, 1);
        if (idx >= job->nchunks) break;
        const exr_chunk_info_t *ci = &job->chunks[idx];
        exr_result_t rv;
        if (!have_pipe) {
            rv = exr_encoding_initialize(job->ctx, job->part, ci, &pipe);
            if (rv != EXR_ERR_SUCCESS) {
                exr_fail(job, rv);
                break;
            }
            have_pipe = 1;
            if (exr_point_channels(&pipe, job, ci->start_y) != 0) {
                exr_fail(job, EXR_ERR_INVALID_ARGUMENT);
                break;
            }
            rv = exr_encoding_choose_default_routines(job->ctx, job->part, &pipe);
            if (rv != EXR_ERR_SUCCESS) {
                exr_fail(job, rv);
                break;
            }
            if (job->stash) {
                pipe.encoding_user_data = job;
                pipe.write_fn = exr_stash_chunk;
                /* chunks finish out of order here; ordering is restored when writing */
                pipe.yield_until_ready_fn = NULL;
            }
        } else {
            rv = exr_encoding_update(job->ctx, job->part, ci, &pipe);
            if (rv != EXR_ERR_SUCCESS) {
                exr_fail(job, rv);
                break;
            }
            if (exr_point_channels(&pipe, job, ci->start_y) != 0) {
                exr_fail(job, EXR_ERR_INVALID_ARGUMENT);
                break;
            }
        }
        rv = exr_encoding_run(job->ctx, job->part, &pipe);
        if (rv != EXR_ERR_SUCCESS) {
            exr_fail(job, rv);
            break;
        }
    }
    if (have_pipe) exr_encoding_destroy(job->ctx, &pipe);
    return NULL;
}

static int chan_cmp(const void *a, const void *b) {
    return strcmp(((const exr_chan *)a)->name, ((const exr_chan *)b)->name);
}

/* "YYYY:MM:DD HH:MM:SS", the form the capDate standard attribute requires. */
static int cap_date_ok(const char *s) {
    static const char pat[] = "dddd:dd:dd dd:dd:dd";
    if (strlen(s) != sizeof pat - 1) return 0;
    for (size_t i = 0; pat[i]; i++) {
        if (pat[i] == 'd' ? (s[i] < '0' || s[i] > '9') : s[i] != pat[i]) return 0;
    }
    return 1;
}

static int exr_collect_channels(const rn_exr_desc *d, exr_chan *ch) {
    int n = 0;
    if ((d->layers & RN_EXR_RGBA) && d->rgba) {
        static const char *names[4] = {"R", "G", "B", "A"};
        for (int i = 0; i < 4; i++) ch[n++] = (exr_chan){names[i], EXR_PIXEL_HALF, d->rgba, 4, i};
    }
    if ((d->layers & RN_EXR_Z) && d->depth)
        ch[n++] = (exr_chan){"Z", EXR_PIXEL_FLOAT, d->depth, 1, 0};
    if ((d->layers & RN_EXR_N) && d->normal) {
        static const char *names[3] = {"N.X", "N.Y", "N.Z"};
        for (int i = 0; i < 3; i++) ch[n++] = (exr_chan){names[i], EXR_PIXEL_HALF, d->normal, 3, i};
    }
    if ((d->layers & RN_EXR_ALBEDO) && d->albedo) {
        static const char *names[3] = {"albedo.R", "albedo.G", "albedo.B"};
        for (int i = 0; i < 3; i++) ch[n++] = (exr_chan){names[i], EXR_PIXEL_HALF, d->albedo, 3, i};
    }
    if ((d->layers & RN_EXR_COC) && d->coc)
        ch[n++] = (exr_chan){"coc.Y", EXR_PIXEL_FLOAT, d->coc, 1, 0};
    /* EXR requires the channel list in byte order of the names (uppercase before lowercase). */
    qsort(ch, (size_t)n, sizeof *ch, chan_cmp);
    return n;
}

static exr_compression_t exr_compression_of(int c) {
    switch (c) {
    case RN_EXR_NONE: return EXR_COMPRESSION_NONE;
    case RN_EXR_PIZ: return EXR_COMPRESSION_PIZ;
    case RN_EXR_RLE: return EXR_COMPRESSION_RLE;
    case RN_EXR_ZIPS: return EXR_COMPRESSION_ZIPS;
    default: return EXR_COMPRESSION_ZIP;
    }
}

static exr_result_t exr_set_header(exr_context_t ctx, int part, const rn_exr_desc *d,
                                   const char *date) {
    exr_result_t rv = EXR_ERR_SUCCESS;
    exr_attr_m44f_t w2c, w2n;
    memcpy(w2c.m, d->world_to_camera, sizeof w2c.m);
    memcpy(w2n.m, d->world_to_ndc, sizeof w2n.m);
    if (!rv) rv = exr_attr_set_float(ctx, part, "focus", d->focus_m);
    if (!rv) rv = exr_attr_set_float(ctx, part, "aperture", d->aperture_fstop);
    if (!rv) rv = exr_attr_set_float(ctx, part, "pinholeFocalLength", d->focal_length_mm);
    if (!rv) rv = exr_attr_set_float(ctx, part, "nominalFocalLength", d->focal_length_mm);
    if (!rv) rv = exr_attr_set_m44f(ctx, part, "worldToCamera", &w2c);
    if (!rv) rv = exr_attr_set_m44f(ctx, part, "worldToNDC", &w2n);
    if (!rv) rv = exr_attr_set_string(ctx, part, "capDate", date);
    if (!rv) rv = exr_attr_set_string(ctx, part, "nocturne:params", d->params ? d->params : "");
    if (!rv) rv = exr_attr_set_string(ctx, part, "nocturne:build", d->build ? d->build : "");
    return rv;
}

static rn_status exr_status_of(int err) {
    if (err == -1 || err == EXR_ERR_OUT_OF_MEMORY) return RN_ERR_NO_MEMORY;
    return RN_ERR_ENCODE;
}

rn_status rn_exr_encode(const rn_exr_desc *d, uint8_t **out, size_t *out_size) {
    if (out) *out = NULL;
    if (out_size) *out_size = 0;
    if (!d || !out || !out_size || !rn_image_size_ok(d->width, d->height)) return RN_ERR_INVALID;
    if (d->compression < RN_EXR_ZIP || d->compression > RN_EXR_ZIPS) return RN_ERR_INVALID;
    if (d->layers & ~(unsigned)(RN_EXR_RGBA | RN_EXR_Z | RN_EXR_N | RN_EXR_ALBEDO | RN_EXR_COC))
        return RN_ERR_INVALID;
    if (d->threads < 0) return RN_ERR_INVALID;
    if (d->cap_date && !cap_date_ok(d->cap_date)) return RN_ERR_INVALID;

    exr_chan chans[RN_EXR_MAX_CHANNELS];
    int nchans = exr_collect_channels(d, chans);
    if (nchans == 0) return RN_ERR_INVALID;

    char now[32];
    const char *date = d->cap_date;
    if (!date) {
        time_t t = time(NULL);
        struct tm tm;
        if (!localtime_r(&t, &tm) || strftime(now, sizeof now, "%Y:%m:%d %H:%M:%S", &tm) == 0)
            return RN_ERR_ENCODE;
        date = now;
    }

    rn_membuf buf = {0};
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = &buf;
    init.write_fn = exr_write_cb;
    init.error_handler_fn = exr_error_cb;
    init.max_image_width = RN_IMAGE_MAX_SIDE;
    init.max_image_height = RN_IMAGE_MAX_SIDE;

    exr_context_t ctx = NULL;
    exr_chunk_info_t *chunks = NULL;
    exr_stash *stash = NULL;
    exr_job *job = NULL;
    int nchunks = 0, part = 0, err = 0;
    /* The name is only informational with a custom write function. */
    exr_result_t rv = exr_start_write(&ctx, "capture.exr", EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        rn_membuf_free(&buf);
        return exr_status_of(rv);
    }
    rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part);
    if (!rv)
        rv = exr_initialize_required_attr_simple(ctx, part, d->width, d->height,
                                                 exr_compression_of(d->compression));
    /* zlib level: the renderer's float data (noisy mantissas) makes the default level 6 spend
     * most of its time for a few percent of size; level RN_EXR_ZIP_LEVEL keeps captures
     * lossless and several times faster */
    if (!rv && (d->compression == RN_EXR_ZIP || d->compression == RN_EXR_ZIPS)) {
        const char *lv = getenv("NOCTURNE_EXR_ZIP_LEVEL");
        rv = exr_set_zip_compression_level(ctx, part, lv ? atoi(lv) : RN_EXR_ZIP_LEVEL);
    }
    for (int c = 0; !rv && c < nchans; c++)
        rv = exr_add_channel(ctx, part, chans[c].name, chans[c].type, EXR_PERCEPTUALLY_LOGARITHMIC,
                             1, 1);
    if (!rv) rv = exr_set_header(ctx, part, d, date);
    if (!rv) rv = exr_write_header(ctx);
    int32_t count = 0, lines = 0;
    if (!rv) rv = exr_get_chunk_count(ctx, part, &count);
    if (!rv) rv = exr_get_scanlines_per_chunk(ctx, part, &lines);
    if (rv) {
        err = rv;
        goto done;
    }
    nchunks = count;
    /* Reserve the uncompressed size up front: a chunk is stored raw when compression does not
     * shrink it, so this is (nearly) an upper bound and the buffer never regrows; untouched
     * pages of a generous reserve are never faulted in. */
    size_t raw = 0;
    for (int c = 0; c < nchans; c++) raw += chans[c].type == EXR_PIXEL_HALF ? 2 : 4;
    raw *= (size_t)d->width * (size_t)d->height;
    if (rn_membuf_reserve(&buf, buf.size + raw + (size_t)nchunks * 16 + 4096) != 0) {
        err = -1;
        goto done;
    }
    chunks = calloc((size_t)(nchunks > 0 ? nchunks : 1), sizeof *chunks);
    job = calloc(1, sizeof *job);
    if (!chunks || !job) {
        err = -1;
        goto done;
    }
    for (int i = 0; i < nchunks && !rv; i++)
        rv = exr_write_scanline_chunk_info(ctx, part, i * lines, &chunks[i]);
    if (rv) {
        err = rv;
        goto done;
    }

    /* Uncompressed chunks cost a copy each; threads would only add overhead there. */
    int nthreads = d->threads > 1 ? d->threads : 1;
    if (nthreads > RN_EXR_MAX_THREADS) nthreads = RN_EXR_MAX_THREADS;
    if (nthreads > nchunks) nthreads = nchunks > 0 ? nchunks : 1;
    if (d->compression == RN_EXR_NONE) nthreads = 1;
    if (nthreads > 1) {
        stash = calloc((size_t)nchunks, sizeof *stash);
        if (!stash) {
            err = -1;
            goto done;
        }
    }
    *job = (exr_job){.ctx = ctx,
                     .part = part,
                     .width = d->width,
                     .chans = chans,
                     .nchans = nchans,
                     .chunks = chunks,
                     .nchunks = nchunks,
                     .stash = stash};
    atomic_init(&job->next, 0);
    atomic_init(&job->err, 0);

    pthread_t tids[RN_EXR_MAX_THREADS];
    int started = 0;
    for (int t = 1; t < nthreads; t++) {
        if (pthread_create(&tids[started], NULL, exr_worker, job) != 0) break; /* fewer is fine */
        started++;
    }
    exr_worker(job);
    for (int t = 0; t < started; t++) pthread_join(tids[t], NULL);
    err = atomic_load(&job->err);

    for (int i = 0; !err && stash && i < nchunks; i++) {
        rv = exr_write_scanline_chunk(ctx, part, chunks[i].start_y, stash[i].data, stash[i].size);
        if (rv) err = rv;
    }

done:
    if (stash)
        for (int i = 0; i < nchunks; i++) free(stash[i].data);
    free(stash);
    free(chunks);
    free(job);
    /* exr_finish writes the chunk offset table; it must succeed for the file to be complete. */
    rv = exr_finish(&ctx);
    if (!err && rv) err = rv;
    if (!err && buf.failed) err = -1;
    if (err) {
        rn_membuf_free(&buf);
        return exr_status_of(err);
    }
    rn_membuf_take(&buf, out, out_size);
    return RN_OK;
}
