/* test_render_exr.c — a rendered multi-layer EXR capture (format=exr), encoded exactly as the
 * server sends it and read back with the OpenEXRCore reader: one scanline part with every layer
 * of API.md (R,G,B,A half; Z float; N.X/Y/Z, albedo.R/G/B half; coc.Y float), every header
 * attribute, and sane values: Z positive and growing from the face to the wall behind on the
 * close-up and consistent with worldToNDC/worldToCamera (the road comes out at y = 0), unit
 * normals, albedo in [0, 1], and coc.Y equal to the thin-lens formula of API.md at every pixel,
 * changing sign at the focus distance. `layers=` subsets are honoured. */
#include <openexr.h>

#include "nc_exr_image.h"
#include "rt_common.h"

static exr_result_t open_mem(exr_context_t *ctx, nc_exr_mem *src) {
    return nc_exr_mem_open(ctx, src, EXR_CONTEXT_FLAG_STRICT_HEADER, "capture.exr");
}

static float attr_float(exr_context_t ctx, const char *name) {
    const exr_attribute_t *a = NULL;
    if (exr_get_attribute_by_name(ctx, 0, name, &a) != EXR_ERR_SUCCESS || !a ||
        a->type != EXR_ATTR_FLOAT) {
        NC_CHECKF(false, "float attribute %s missing", name);
        return NAN;
    }
    return a->f;
}

static void check_m44f(exr_context_t ctx, const char *name, const float *want) {
    const exr_attribute_t *a = NULL;
    NC_CHECKF(exr_get_attribute_by_name(ctx, 0, name, &a) == EXR_ERR_SUCCESS && a &&
                  a->type == EXR_ATTR_M44F,
              "m44f attribute %s missing", name);
    if (a && a->type == EXR_ATTR_M44F)
        NC_CHECKF(memcmp(a->m44f->m, want, 64) == 0, "%s differs from the frame's", name);
}

static bool attr_string(exr_context_t ctx, const char *name, char *out, size_t cap) {
    int32_t len = 0;
    const char *str = NULL;
    out[0] = '\0';
    if (exr_attr_get_string(ctx, 0, name, &len, &str) != EXR_ERR_SUCCESS || !str || len < 0 ||
        (size_t)len >= cap) {
        NC_CHECKF(false, "string attribute %s missing", name);
        return false;
    }
    memcpy(out, str, (size_t)len);
    out[len] = '\0';
    return true;
}

/* Encode f as p asks and open it; *bytes must be freed by the caller. */
static bool encode_open(const nc_frame_params *p, const rn_frame *f, uint8_t **bytes,
                        nc_exr_mem *src, exr_context_t *ctx) {
    size_t size = 0;
    rn_status st = rn_frame_encode(rt_r, p, f, bytes, &size, NULL);
    NC_CHECKF(st == RN_OK, "encode: %s", rn_status_str(st));
    if (st != RN_OK) return false;
    src->data = *bytes;
    src->size = size;
    exr_result_t rv = open_mem(ctx, src);
    NC_CHECKF(rv == EXR_ERR_SUCCESS, "exr_start_read: %s", exr_get_default_error_message(rv));
    return rv == EXR_ERR_SUCCESS;
}

static void test_closeup_capture(void) {
    rn_frame f;
    nc_frame_params p;
    /* every lens value given (the preset's: 30 degree fov, focus 0.785 m to the eyes, f/2.8),
     * so the thin lens below takes them from the request and API.md, none from the frame */
    NC_REQUIRE(rt_render_q(&f, &p,
                           "preset=closeup&width=320&height=180&format=exr&fov=30&focus=0.785"
                           "&fstop=2.8"));
    NC_CHECK(f.hdr && f.depth && f.normal && f.albedo && f.coc);
    uint8_t *bytes = NULL;
    nc_exr_mem src;
    exr_context_t ctx = NULL;
    if (!encode_open(&p, &f, &bytes, &src, &ctx)) {
        free(bytes);
        rn_frame_release(&f);
        return;
    }
    int parts = 0;
    exr_storage_t storage;
    exr_compression_t comp;
    NC_CHECK(exr_get_count(ctx, &parts) == EXR_ERR_SUCCESS && parts == 1);
    NC_CHECK(exr_get_storage(ctx, 0, &storage) == EXR_ERR_SUCCESS &&
             storage == EXR_STORAGE_SCANLINE);
    NC_CHECK(exr_get_compression(ctx, 0, &comp) == EXR_ERR_SUCCESS && comp == EXR_COMPRESSION_ZIP);

    /* attributes */
    NC_CHECKF(attr_float(ctx, "focus") == f.focus_m, "focus %g vs %g", attr_float(ctx, "focus"),
              f.focus_m);
    NC_CHECK(attr_float(ctx, "aperture") == f.fstop && fabsf(f.fstop - 2.8f) < 1e-6f);
    NC_CHECK(attr_float(ctx, "pinholeFocalLength") == f.focal_length_mm);
    NC_CHECK(attr_float(ctx, "nominalFocalLength") == f.focal_length_mm);
    /* the 30 degree vertical fov asked, on a 24 mm high sensor */
    NC_CHECKF(fabs(f.focal_length_mm - rt_focal_mm_from_fov(30.0)) < 1e-3, "focal length %g",
              f.focal_length_mm);
    check_m44f(ctx, "worldToCamera", f.world_to_camera);
    check_m44f(ctx, "worldToNDC", f.world_to_ndc);
    char s[8192], canon[8192];
    if (attr_string(ctx, "capDate", s, sizeof s)) {
        int Y, M, D, h, m, sec;
        char tail;
        NC_CHECKF(
            strlen(s) == 19 &&
                sscanf(s, "%4d:%2d:%2d %2d:%2d:%2d%c", &Y, &M, &D, &h, &m, &sec, &tail) == 6 &&
                Y >= 2024 && M >= 1 && M <= 12 && D >= 1 && D <= 31 && h < 24 && m < 60 && sec < 61,
            "capDate '%s'", s);
    }
    NC_REQUIRE(api_params_canonical(&p, canon, sizeof canon) >= 0);
    if (attr_string(ctx, "nocturne:params", s, sizeof s))
        NC_CHECKF(!strcmp(s, canon) && strstr(s, "format=exr"), "nocturne:params '%s', want '%s'",
                  s, canon);
    if (attr_string(ctx, "nocturne:build", s, sizeof s))
        NC_CHECKF(!strcmp(s, rn_renderer_build_id(rt_r)) && s[0], "nocturne:build '%s'", s);

    /* channels: names (sorted, as EXR stores them) and types */
    static const char *want[12] = {"A", "B", "G",        "N.X",      "N.Y",      "N.Z",
                                   "R", "Z", "albedo.B", "albedo.G", "albedo.R", "coc.Y"};
    nc_exr_image im;
    bool read_ok = nc_exr_read_channels(ctx, &im);
    NC_CHECK(read_ok);
    NC_CHECKF(im.nch == 12, "%d channels", im.nch);
    NC_CHECK(im.w == 320 && im.h == 180);
    for (int c = 0; c < im.nch && c < 12; c++) {
        NC_CHECKF(!strcmp(im.names[c], want[c]), "channel %d is %s, want %s", c, im.names[c],
                  want[c]);
        bool is_float = !strcmp(want[c], "Z") || !strcmp(want[c], "coc.Y");
        NC_CHECKF(im.types[c] == (is_float ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF), "%s type %d",
                  want[c], (int)im.types[c]);
    }
    exr_finish(&ctx);
    free(bytes);
    const float *R = nc_exr_plane(&im, "R"), *G = nc_exr_plane(&im, "G"),
                *B = nc_exr_plane(&im, "B"), *A = nc_exr_plane(&im, "A");
    const float *Z = nc_exr_plane(&im, "Z"), *NX = nc_exr_plane(&im, "N.X"),
                *NY = nc_exr_plane(&im, "N.Y"), *NZ = nc_exr_plane(&im, "N.Z");
    const float *AR = nc_exr_plane(&im, "albedo.R"), *AG = nc_exr_plane(&im, "albedo.G"),
                *AB = nc_exr_plane(&im, "albedo.B");
    const float *C = nc_exr_plane(&im, "coc.Y");
    if (!read_ok || !R || !G || !B || !A || !Z || !NX || !NY || !NZ || !AR || !AG || !AB || !C ||
        im.w != 320 || im.h != 180) {
        nc_exr_image_free(&im);
        rn_frame_release(&f);
        NC_REQUIRE(false);
    }
    const int W = 320, H = 180;
    size_t npx = (size_t)W * H;

    /* values read back equal the frame's (half: within rounding) */
    long bad_rgb = 0, bad_z = 0, bad_n = 0, bad_alb = 0, bad_coc = 0, finite = 0, coc_neg = 0,
         coc_pos = 0;
    /* focus and f-number asked, focal length from the 30 degrees asked on 24 mm */
    double S = 785.0, fl = rt_focal_mm_from_fov(30.0), N = 2.8;
    NC_CHECKF(fabsf(f.focus_m - 0.785f) < 1e-6f, "frame focus %g, asked 0.785", f.focus_m);
    double worst_coc = 0, sum_rgb = 0;
    for (size_t k = 0; k < npx; k++) {
        const float *c = f.hdr + k * 4;
        for (int ch = 0; ch < 3; ch++) {
            float got = (ch == 0 ? R : ch == 1 ? G : B)[k];
            if (!(got >= 0) || fabsf(got - c[ch]) > fabsf(c[ch]) / 1024 + 1e-6f) bad_rgb++;
        }
        sum_rgb += R[k] + G[k] + B[k];
        if (A[k] != 1.0f) bad_rgb++;
        if (Z[k] != f.depth[k]) bad_z++;
        if (!isfinite(Z[k])) continue;
        finite++;
        if (!(Z[k] > 0)) bad_z++;
        double nl = sqrt((double)NX[k] * NX[k] + (double)NY[k] * NY[k] + (double)NZ[k] * NZ[k]);
        if (fabs(nl - 1) > 0.01) bad_n++;
        if (!(AR[k] >= 0 && AR[k] <= 1 && AG[k] >= 0 && AG[k] <= 1 && AB[k] >= 0 && AB[k] <= 1))
            bad_alb++;
        /* API.md's thin lens (rt_common.h), + behind the focus */
        double d = Z[k] * 1000.0;
        double want_c = rt_thin_lens_coc_px(fl, N, S / 1000.0, Z[k], H);
        double err = fabs(C[k] - want_c);
        if (err > 1e-3 * fabs(want_c) + 1e-4) bad_coc++;
        if (err > worst_coc) worst_coc = err;
        if (d < S * 0.98) coc_neg += C[k] < 0;
        if (d > S * 1.02) coc_pos += C[k] > 0;
        if ((d < S * 0.98 && C[k] >= 0) || (d > S * 1.02 && C[k] <= 0)) bad_coc++;
    }
    printf("  closeup EXR: %ld finite-depth pixels of %zu; coc < 0 in front of focus: %ld, > 0 "
           "behind: %ld; worst coc error "
           "%.2g px; mean RGB %.3f\n",
           finite, npx, coc_neg, coc_pos, worst_coc, sum_rgb / (3.0 * npx));
    NC_CHECKF(bad_rgb == 0, "%ld bad R/G/B/A values", bad_rgb);
    NC_CHECKF(sum_rgb > 0, "black HDR");
    NC_CHECKF(bad_z == 0, "%ld bad Z values", bad_z);
    NC_CHECKF(bad_n == 0, "%ld normals not unit length", bad_n);
    NC_CHECKF(bad_alb == 0, "%ld albedo values outside [0, 1]", bad_alb);
    NC_CHECKF(bad_coc == 0, "%ld coc.Y values off the thin-lens formula (worst %.3g px)", bad_coc,
              worst_coc);
    NC_CHECKF(finite > (long)npx * 9 / 10, "only %ld pixels have a surface", finite);
    NC_CHECKF(coc_neg > 100 && coc_pos > 1000,
              "coc.Y does not change sign around the focus (%ld / %ld)", coc_neg, coc_pos);

    /* depth grows from the face (centre) to the wall behind it (top corners, ~8 m) */
    double zface = Z[(size_t)(H / 2 - 10) * W + W / 2],
           zwall = fmin(Z[5 * W + 5], Z[5 * W + W - 6]);
    printf("  Z at the face %.3f m (focus %.3f m), at the wall %.2f m\n", zface, f.focus_m, zwall);
    NC_CHECKF(zface > 0.3 && zface < 1.2 && zwall > 4.0 && zwall > 5 * zface,
              "Z face %.3f, wall %.3f", zface, zwall);
    /* along the centre column, from the head down to the ground in front of the bust: the wall
     * above the head is the farthest thing in the column */
    float zmax_top = 0;
    for (int y = 0; y < 20; y++)
        zmax_top =
            fmaxf(zmax_top, isfinite(Z[(size_t)y * W + W / 2]) ? Z[(size_t)y * W + W / 2] : 0);
    NC_CHECK(zmax_top > zface);

    /* the matrices agree with the pixels: every surface pixel, lifted into camera space from its Z
     * (x right, y up, looking down -z), through inverse(worldToCamera) and back through
     * worldToNDC, lands on itself; and the up-facing surfaces low in the frame (the road, y = 0,
     * and the sidewalk, y = 0.15) come out at their height. */
    double th = tan(f.fov_deg * M_PI / 360.0), asp = (double)W / H;
    const float *M = f.world_to_camera; /* row-vector: cam = p * M; M's 3x3 is a rotation */
    double cp[3];
    for (int j = 0; j < 3; j++)
        cp[j] = -(M[12] * M[j * 4 + 0] + M[13] * M[j * 4 + 1] + M[14] * M[j * 4 + 2]);
    NC_CHECKF(fabs(cp[0] - f.cam_pos[0]) < 1e-4 && fabs(cp[1] - f.cam_pos[1]) < 1e-4 &&
                  fabs(cp[2] - f.cam_pos[2]) < 1e-4,
              "worldToCamera puts the camera at (%.4f, %.4f, %.4f), frame says (%.4f, %.4f, %.4f)",
              cp[0], cp[1], cp[2], f.cam_pos[0], f.cam_pos[1], f.cam_pos[2]);
    long moved = 0, up = 0, up_ok = 0;
    for (int y = 0; y < H; y += 3)
        for (int x = 0; x < W; x += 3) {
            size_t k = (size_t)y * W + x;
            if (!isfinite(Z[k])) continue;
            double nx = ((x + 0.5) / W) * 2 - 1, ny = ((y + 0.5) / H) * 2 - 1;
            double c[3] = {nx * th * asp * Z[k], -ny * th * Z[k], -Z[k]}, w[3];
            /* world = (cam - t) * R^T with cam = p * R + t */
            for (int j = 0; j < 3; j++)
                w[j] = (c[0] - M[12]) * M[j * 4 + 0] + (c[1] - M[13]) * M[j * 4 + 1] +
                       (c[2] - M[14]) * M[j * 4 + 2];
            double px, py, vd;
            if (!rt_project(&f, w, &px, &py, &vd) || fabs(px - (x + 0.5)) > 0.01 ||
                fabs(py - (y + 0.5)) > 0.01 || fabs(vd - Z[k]) > 1e-3 * Z[k])
                moved++;
            if (y > H * 0.85 && NY[k] > 0.97) {
                up++;
                up_ok += fabs(w[1]) < 0.03 || fabs(w[1] - 0.15) < 0.03;
            }
        }
    printf("  %ld up-facing low pixels, %ld of them at road/sidewalk height\n", up, up_ok);
    NC_CHECKF(moved == 0, "%ld pixels do not reproject onto themselves through worldToNDC", moved);
    NC_CHECKF(up >= 20 && up_ok >= up * 8 / 10,
              "only %ld of %ld up-facing low pixels at ground height", up_ok, up);
    nc_exr_image_free(&im);
    rn_frame_release(&f);
}

/* layers= picks a subset: only those channels are written (and read back), and none=... the
 * HDR-only capture carries just R,G,B,A. NONE compression too. */
static void test_layer_subset(void) {
    rn_frame f;
    nc_frame_params p;
    NC_REQUIRE(rt_render_q(
        &f, &p, "preset=street&width=160&height=90&format=exr&layers=z,coc&exr_compression=none"));
    NC_CHECK(f.depth && f.coc);
    uint8_t *bytes = NULL;
    nc_exr_mem src;
    exr_context_t ctx = NULL;
    if (encode_open(&p, &f, &bytes, &src, &ctx)) {
        exr_compression_t comp;
        NC_CHECK(exr_get_compression(ctx, 0, &comp) == EXR_ERR_SUCCESS &&
                 comp == EXR_COMPRESSION_NONE);
        nc_exr_image im;
        NC_CHECK(nc_exr_read_channels(ctx, &im));
        NC_CHECKF(im.nch == 2 && !strcmp(im.names[0], "Z") && !strcmp(im.names[1], "coc.Y"),
                  "%d channels: %s ...", im.nch, im.nch ? im.names[0] : "");
        const float *Z = nc_exr_plane(&im, "Z");
        if (Z && f.depth) NC_CHECK(memcmp(Z, f.depth, sizeof(float) * 160 * 90) == 0);
        /* the street: sky pixels have no surface, Z = +inf */
        long inf = 0;
        for (int k = 0; Z && k < 160 * 90; k++) inf += isinf(Z[k]) && Z[k] > 0;
        NC_CHECKF(inf > 0, "no sky in the street view's Z");
        nc_exr_image_free(&im);
        exr_finish(&ctx);
    }
    free(bytes);
    rn_frame_release(&f);
}

int main(void) {
    rt_begin();
    RT_RUN(test_closeup_capture);
    RT_RUN(test_layer_subset);
    return rt_end();
}
