/* rn_cmd_render.c — `nocturne render [name=value ...] -o FILE`: one frame offline, through the
 * same api/ parser and validation as the HTTP API, encoded by format= or the file's suffix.
 * Options: --device D, --validate, --timings (per-pass GPU times to stderr), --quiet, --graph or
 * --graph=dot (the frame's compiled graph to stdout, as text or Graphviz dot). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../capture/rn_capture.h"
#include "rn_internal.h"

static const char *suffix_format(const char *path) {
    const char *dot = strrchr(path, '.');
    if (!dot) return NULL;
    if (!strcasecmp(dot, ".png")) return "png";
    if (!strcasecmp(dot, ".jpg") || !strcasecmp(dot, ".jpeg")) return "jpeg";
    if (!strcasecmp(dot, ".exr")) return "exr";
    return NULL;
}

/* Encode a rendered frame as p->format; used by the CLI, tests and benches. *out from malloc. */
rn_status rn_frame_encode(const rn_renderer *r, const nc_frame_params *p, const rn_frame *f,
                          uint8_t **out, size_t *size, double *encode_ms) {
    double t0 = rn_now_ms();
    rn_status st;
    if (p->format == NC_FORMAT_PNG) {
        /* level 1, SUB filter, Huffman only: on rendered frames (film-grain dither, shading
         * noise) LZ77 matching finds little, so this is both the fastest and the smallest of the
         * fast settings (measured on closeup/street: 19-24 ms vs 28-32 ms for RLE/default) */
        rn_png_opts o = {
            .level = 1, .filter = RN_PNG_FILTER_SUB, .strategy = RN_PNG_STRATEGY_HUFFMAN};
        st = rn_png_encode_ex(f->rgba8, f->width, f->height, &o, out, size);
    } else if (p->format == NC_FORMAT_JPEG) {
        st = rn_jpeg_encode(f->rgba8, f->width, f->height, p->quality, out, size);
    } else {
        char canon[API_QUERY_MAX];
        if (api_params_canonical(p, canon, sizeof canon) < 0) canon[0] = '\0';
        rn_exr_desc d = {
            .width = f->width,
            .height = f->height,
            .compression = (int)p->exr_compression,
            .layers = p->exr_layers,
            .rgba = f->hdr,
            .depth = f->depth,
            .normal = f->normal,
            .albedo = f->albedo,
            .coc = f->coc,
            .focus_m = f->focus_m,
            .aperture_fstop = f->fstop,
            .focal_length_mm = f->focal_length_mm,
            .params = canon,
            .build = rn_renderer_build_id(r),
            .threads = 2,
        };
        memcpy(d.world_to_camera, f->world_to_camera, 64);
        memcpy(d.world_to_ndc, f->world_to_ndc, 64);
        st = rn_exr_encode(&d, out, size);
    }
    if (encode_ms) *encode_ms = rn_now_ms() - t0;
    return st;
}

int nc_cmd_render(int argc, char **argv) {
    const char *outpath = NULL, *device = NULL;
    bool validate = false, timings = false, quiet = false;
    int graph = 0; /* 1 text, 2 dot */
    char *kv[128];
    int nkv = 0;
    bool format_given = false;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-o") && i + 1 < argc) {
            outpath = argv[++i];
        } else if (!strcmp(argv[i], "--device") && i + 1 < argc) {
            device = argv[++i];
        } else if (!strcmp(argv[i], "--validate")) {
            validate = true;
        } else if (!strcmp(argv[i], "--timings")) {
            timings = true;
        } else if (!strcmp(argv[i], "--quiet")) {
            quiet = true;
        } else if (!strcmp(argv[i], "--graph") || !strcmp(argv[i], "--graph=text")) {
            graph = 1;
        } else if (!strcmp(argv[i], "--graph=dot")) {
            graph = 2;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "nocturne render: unknown option '%s'\n", argv[i]);
            return 2;
        } else if (nkv < 127) {
            if (!strncmp(argv[i], "format=", 7)) format_given = true;
            kv[nkv++] = argv[i];
        } else {
            fprintf(stderr, "nocturne render: too many parameters\n");
            return 2;
        }
    }
    if (!outpath) {
        fprintf(
            stderr,
            "usage: nocturne render [name=value ...] -o FILE [--device D] [--validate] [--timings]"
            " [--graph[=dot]]\n");
        return 2;
    }
    char fmtarg[32];
    if (!format_given) {
        const char *f = suffix_format(outpath);
        if (f) {
            snprintf(fmtarg, sizeof fmtarg, "format=%s", f);
            kv[nkv++] = fmtarg;
        }
    }
    nc_frame_params p;
    api_params_defaults(&p);
    api_errors *e = calloc(1, sizeof *e);
    if (!e) return 1;
    if (!api_params_parse_args(nkv, kv, &p, e)) {
        fprintf(stderr, "nocturne render: %s\n", e->title);
        for (int i = 0; i < e->count; i++)
            fprintf(stderr, "  %s: %s\n", e->params[i].name, e->params[i].reason);
        free(e);
        return 2;
    }
    free(e);
    rn_renderer_desc desc = {.device = device, .validate = validate};
    rn_renderer *r;
    rn_status st = rn_renderer_create(&desc, &r);
    if (st != RN_OK) {
        fprintf(stderr, "nocturne render: renderer: %s\n", rn_status_str(st));
        return st == RN_ERR_NO_DEVICE ? 77 : 1;
    }
    rn_frame f;
    double t0 = rn_now_ms();
    st = rn_render(r, &p, &f);
    double render_ms = rn_now_ms() - t0;
    int rc = 0;
    if (st != RN_OK) {
        fprintf(stderr, "nocturne render: %s\n", rn_status_str(st));
        rc = 1;
        goto done;
    }
    uint8_t *bytes = NULL;
    size_t size = 0;
    double enc_ms = 0;
    st = rn_frame_encode(r, &p, &f, &bytes, &size, &enc_ms);
    if (st != RN_OK) {
        fprintf(stderr, "nocturne render: encode: %s\n", rn_status_str(st));
        rc = 1;
        goto done;
    }
    FILE *fp = fopen(outpath, "wb");
    if (!fp || fwrite(bytes, 1, size, fp) != size) {
        fprintf(stderr, "nocturne render: cannot write %s\n", outpath);
        rc = 1;
    }
    if (fp && fclose(fp) != 0) rc = 1;
    free(bytes);
    if (timings) {
        for (int i = 0; i < f.pass_count; i++)
            fprintf(stderr, "  %-16s %8.2f ms\n", f.passes[i].name, f.passes[i].gpu_ms);
        fprintf(stderr, "  %-16s %8.2f ms\n  %-16s %8.2f ms\n  %-16s %8.2f ms\n  %-16s %8.2f ms\n",
                "gpu (sum)", f.gpu_ms, "render (wall)", render_ms, "readback", f.readback_ms,
                "encode", enc_ms);
    }
    if (graph) rn_renderer_dump_graph(r, stdout, graph == 2);
    if (!quiet && rc == 0)
        fprintf(stderr, "nocturne: wrote %s (%dx%d %s, %zu bytes, %.0f ms) on %s\n", outpath,
                p.width, p.height, nc_format_names[p.format], size, render_ms,
                rn_renderer_device_name(r));
    if (validate && rn_renderer_validation_errors(r)) {
        fprintf(stderr, "nocturne render: %u validation errors\n",
                rn_renderer_validation_errors(r));
        rc = 3;
    }
done:
    rn_frame_release(&f);
    rn_renderer_destroy(r);
    return rc;
}
