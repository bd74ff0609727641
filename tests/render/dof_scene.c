/* dof_scene.c — bokeh depth of field on the demo street (label `render`, validation on):
 *   - pixels at the focus distance equal the DoF-off frame (PSNR > 40 dB over in-focus pixels
 *     out of reach of any foreground bokeh);
 *   - the `dof` toggle off culls every dof pass, and view=coc shows the thin-lens CoC;
 *   - the expected CoC is the thin lens of API.md computed here, c = f^2 / (N (S - f)) |d - S| / d
 *     on the 24 mm sensor height scaled to the image, with d the EXR Z layer and f, N, S from the
 *     query (fov, fstop and focus are given explicitly): the EXR coc.Y layer equals it (a missing
 *     layer fails), and so does view=coc (to its 8-bit steps) at every out-of-focus pixel;
 *   - the 1-or-4 heuristic on `closeup`: the share of 1-quad blocks is reported (from the coc
 *     view's green channel, the decision the geometry shader reads), and in-focus texels scatter
 *     nothing. */
#include "rt_common.h"

#define W 640
#define H 360

/* The close-up preset's lens made explicit, so the expected CoC needs nothing from the renderer:
 * its 30 degree fov (a 24 mm sensor height: f = 12 mm / tan 15 deg) and its focus on the head. */
#define CLOSEUP_LENS "preset=closeup&fov=30&focus=0.785"
static const double closeup_focus_m = 0.785;

/* API.md's thin lens (rt_common.h) for CLOSEUP_LENS, signed (+ behind the focus), in pixels of
 * an image h pixels high */
static double thin_lens_coc(double fstop, double depth_m, int h) {
    return rt_thin_lens_coc_px(rt_focal_mm_from_fov(30.0), fstop, closeup_focus_m, depth_m, h);
}

/* The EXR's coc.Y against the thin lens from its Z: a missing layer is a failure, not a pass. */
static bool check_coc_layer(const rn_frame *exr, double fstop, const char *what) {
    NC_CHECKF(exr->coc && exr->depth, "%s: the EXR lacks its coc.Y or Z layer", what);
    if (!exr->coc || !exr->depth) return false;
    long bad = 0;
    double worst = 0;
    for (size_t k = 0; k < (size_t)exr->width * exr->height; k++) {
        double want = thin_lens_coc(fstop, exr->depth[k], exr->height);
        double err = fabs(exr->coc[k] - want);
        if (err > worst) worst = err;
        bad += !(err <= 1e-3 * fabs(want) + 1e-3);
    }
    fprintf(stderr, "  %s: coc.Y vs the thin lens from Z: worst %.2g px\n", what, worst);
    NC_CHECKF(bad == 0, "%s: %ld coc.Y values off the thin lens (worst %.3g px)", what, bad, worst);
    return true;
}

static bool has_dof_pass(const rn_frame *f) {
    for (int i = 0; i < f->pass_count; i++)
        if (!strncmp(f->passes[i].name, "dof", 3)) return true;
    return false;
}

static void focus_plane_unchanged(void) {
    rn_frame on, off, exr;
    memset(&on, 0, sizeof on), memset(&off, 0, sizeof off), memset(&exr, 0, sizeof exr);
    const char *q = "width=640&height=360&" CLOSEUP_LENS "&fstop=2";
    if (!rt_render_q(&on, NULL, "%s", q) || !rt_render_q(&off, NULL, "%s&effects=-dof", q) ||
        !rt_render_q(&exr, NULL, "%s&format=exr&layers=z,coc", q) ||
        !check_coc_layer(&exr, 2.0, "closeup f/2"))
        goto done;
    NC_CHECK(has_dof_pass(&on));
    NC_CHECK(!has_dof_pass(&off));
    /* the thin lens from Z, not the renderer's CoC, says what is in focus */
    float *coc = malloc(sizeof(float) * W * H);
    NC_REQUIRE(coc);
    for (int i = 0; i < W * H; i++) coc[i] = (float)thin_lens_coc(2.0, exr.depth[i], H);
    /* foreground reach: dilate the foreground pixels by the largest foreground CoC radius */
    float fg_max = 0;
    for (int i = 0; i < W * H; i++)
        if (coc[i] <= -1.f && -coc[i] > fg_max) fg_max = -coc[i];
    int reach = (int)ceilf(fg_max / 2) + 2;
    double se = 0;
    long n = 0, fg = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            if (fabsf(coc[y * W + x]) >= 1.f) continue;
            bool near_fg = false;
            for (int yy = y - reach; yy <= y + reach && !near_fg && fg_max > 0; yy++)
                for (int xx = x - reach; xx <= x + reach; xx++)
                    if (xx >= 0 && yy >= 0 && xx < W && yy < H && coc[yy * W + xx] <= -1.f) {
                        near_fg = true;
                        break;
                    }
            if (near_fg) {
                fg++;
                continue;
            }
            for (int c = 0; c < 3; c++) {
                double d = (double)on.rgba8[(y * W + x) * 4 + c] - off.rgba8[(y * W + x) * 4 + c];
                se += d * d;
            }
            n++;
        }
    free(coc);
    double psnr = se > 0 ? 10 * log10(255.0 * 255.0 / (se / (3.0 * n))) : INFINITY;
    fprintf(stderr,
            "  %ld in-focus pixels (%ld more near foreground bokeh): PSNR %.1f dB vs dof off\n", n,
            fg, psnr);
    NC_CHECKF(n > W * H / 50, "only %ld in-focus pixels", n);
    NC_CHECKF(psnr > 40.0, "PSNR %.1f dB", psnr);
done:
    rn_frame_release(&on), rn_frame_release(&off), rn_frame_release(&exr);
}

/* view=coc: red foreground / blue background CoC magnitude (64 px = 255), green the scatter
 * decision of the pixel's half-res texel: 0 none, 128 merged 1-quad block, 255 own quad. */
static void heuristic_closeup(void) {
    for (int k = 0; k < 2; k++) {
        const char *fs = k ? "8" : "1.4";
        rn_frame v, exr;
        memset(&v, 0, sizeof v), memset(&exr, 0, sizeof exr);
        char what[32];
        snprintf(what, sizeof what, "closeup f/%s", fs);
        if (!rt_render_q(&v, NULL, "width=1280&height=720&" CLOSEUP_LENS "&fstop=%s&view=coc",
                         fs) ||
            !rt_render_q(&exr, NULL,
                         "width=1280&height=720&" CLOSEUP_LENS "&fstop=%s&format=exr&layers=z,coc",
                         fs) ||
            !check_coc_layer(&exr, atof(fs), what)) {
            rn_frame_release(&v), rn_frame_release(&exr);
            return;
        }
        const int w = 1280, h = 720;
        long one = 0, own = 0, bad_focus = 0, focus_texels = 0, coc_mismatch = 0, compared = 0;
        double worst_view = 0;
        for (int y = 0; y + 1 < h; y += 2)
            for (int x = 0; x + 1 < w; x += 2) {
                bool all_focus = true;
                for (int j = 0; j < 4; j++) {
                    int i = (y + (j >> 1)) * w + x + (j & 1);
                    const uint8_t *p = v.rgba8 + (size_t)i * 4;
                    double c = thin_lens_coc(atof(fs), exr.depth[i], h);
                    all_focus = all_focus && fabs(c) < 1.0;
                    /* the view shows the shader's CoC in 8-bit steps of 64/255 px: half a step
                     * of rounding (0.126 px), plus 0.5% for float rounding in the shader */
                    double shown = (c < 0 ? p[0] : p[2]) * 64.0 / 255.0;
                    double err = fabs(shown - fabs(c));
                    if (fabs(c) >= 1.05 && fabs(c) < 63.0) {
                        compared++;
                        if (err > worst_view && err <= 4.0) worst_view = err;
                        if (err > 0.13 + 0.005 * fabs(c)) coc_mismatch++;
                    }
                }
                uint8_t g = v.rgba8[((size_t)y * w + x) * 4 + 1];
                if (g > 100 && g < 160) one++;
                if (g > 200) own++;
                if (all_focus) {
                    focus_texels++;
                    if (g != 0) bad_focus++;
                }
            }
        /* texels -> blocks: a merged block has 4 texels, a 4-quad block up to 4 own quads */
        double blocks1 = one / 4.0, quads4 = (double)own;
        fprintf(stderr,
                "  closeup f/%s: 1-quad blocks %.0f, own-quad texels %.0f (>= %.0f blocks): 1-quad "
                "share %.2f of "
                "scattering blocks, quads %.0f; %ld in-focus texels, %ld of them scatter\n",
                fs, blocks1, quads4, quads4 / 4, blocks1 / (blocks1 + quads4 / 4), blocks1 + quads4,
                focus_texels, bad_focus);
        NC_CHECKF(bad_focus == 0, "%ld in-focus texels scatter", bad_focus);
        NC_CHECK(focus_texels > 0);
        NC_CHECK(blocks1 > 0 && quads4 > 0);
        fprintf(
            stderr,
            "  closeup f/%s: view=coc vs the thin lens: %ld of %ld out-of-focus pixels off by more "
            "than 0.13 px + 0.5%% (worst under 4 px: %.3f px)\n",
            fs, coc_mismatch, compared, worst_view);
        NC_CHECKF(compared > w * h / 4, "only %ld out-of-focus pixels", compared);
        NC_CHECKF(coc_mismatch == 0, "%ld pixels where the coc view disagrees with the thin lens",
                  coc_mismatch);
        rn_frame_release(&v), rn_frame_release(&exr);
    }
}

/* view=coc with dof off on a renderer that has never run DoF: the prepare pass reads the
 * bokeh normalisation table, which must exist then too (validation on) and the view shows the
 * frame's CoC. */
static void coc_view_without_dof(void) {
    rn_renderer_desc d = {.validate = true, .log = rt_log};
    rn_renderer *fresh = NULL;
    NC_REQUIRE(rn_renderer_create(&d, &fresh) == RN_OK);
    rn_renderer *keep = rt_r;
    rt_r = fresh;
    rn_frame v;
    bool ok = rt_render_q(&v, NULL, "width=160&height=90&preset=closeup&view=coc&effects=-dof");
    rt_r = keep;
    NC_CHECK(ok);
    long lit = 0;
    for (size_t k = 0; ok && k < (size_t)v.width * v.height; k++)
        lit += v.rgba8[k * 4] || v.rgba8[k * 4 + 2];
    NC_CHECKF(lit > 0, "coc view is blank");
    if (ok) rn_frame_release(&v);
    NC_CHECKF(rn_renderer_validation_errors(fresh) == 0, "%u validation errors",
              rn_renderer_validation_errors(fresh));
    rn_renderer_destroy(fresh);
}

int main(void) {
    rt_begin();
    RT_RUN(focus_plane_unchanged);
    RT_RUN(heuristic_closeup);
    RT_RUN(coc_view_without_dof);
    return rt_end();
}
