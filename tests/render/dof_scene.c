/* dof_scene.c — bokeh depth of field on the demo street (label `render`, validation on):
 *   - pixels at the focus distance equal the DoF-off frame (PSNR > 40 dB over in-focus pixels
 *     out of reach of any foreground bokeh);
 *   - the `dof` toggle off culls every dof pass, and view=coc shows the thin-lens CoC;
 *   - the 1-or-4 heuristic on `closeup`: the share of 1-quad blocks is reported (from the coc
 *     view's green channel, the decision the geometry shader reads), and in-focus texels scatter
 *     nothing. */
#include "rt_common.h"

#define W 640
#define H 360

static bool has_dof_pass(const rn_frame *f) {
    for (int i = 0; i < f->pass_count; i++)
        if (!strncmp(f->passes[i].name, "dof", 3)) return true;
    return false;
}

static void focus_plane_unchanged(void) {
    rn_frame on, off, exr;
    memset(&on, 0, sizeof on), memset(&off, 0, sizeof off), memset(&exr, 0, sizeof exr);
    const char *q = "width=640&height=360&preset=closeup&fstop=2";
    if (!rt_render_q(&on, NULL, "%s", q) || !rt_render_q(&off, NULL, "%s&effects=-dof", q) ||
        !rt_render_q(&exr, NULL, "%s&format=exr&layers=coc", q) || !exr.coc)
        goto done;
    NC_CHECK(has_dof_pass(&on));
    NC_CHECK(!has_dof_pass(&off));
    /* foreground reach: dilate the foreground pixels by the largest foreground CoC radius */
    float fg_max = 0;
    for (int i = 0; i < W * H; i++)
        if (exr.coc[i] <= -1.f && -exr.coc[i] > fg_max) fg_max = -exr.coc[i];
    int reach = (int)ceilf(fg_max / 2) + 2;
    double se = 0;
    long n = 0, fg = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            if (fabsf(exr.coc[y * W + x]) >= 1.f) continue;
            bool near_fg = false;
            for (int yy = y - reach; yy <= y + reach && !near_fg && fg_max > 0; yy++)
                for (int xx = x - reach; xx <= x + reach; xx++)
                    if (xx >= 0 && yy >= 0 && xx < W && yy < H && exr.coc[yy * W + xx] <= -1.f) {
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
    double psnr = se > 0 ? 10 * log10(255.0 * 255.0 / (se / (3.0 * n))) : INFINITY;
    fprintf(stderr, "  %ld in-focus pixels (%ld more near foreground bokeh): PSNR %.1f dB vs dof off\n", n, fg, psnr);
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
        if (!rt_render_q(&v, NULL, "width=1280&height=720&preset=closeup&fstop=%s&view=coc", fs) ||
            !rt_render_q(&exr, NULL, "width=1280&height=720&preset=closeup&fstop=%s&format=exr&layers=coc", fs) ||
            !exr.coc) {
            rn_frame_release(&v), rn_frame_release(&exr);
            return;
        }
        const int w = 1280, h = 720;
        long one = 0, own = 0, bad_focus = 0, focus_texels = 0, coc_mismatch = 0;
        for (int y = 0; y + 1 < h; y += 2)
            for (int x = 0; x + 1 < w; x += 2) {
                bool all_focus = true;
                for (int j = 0; j < 4; j++) {
                    int i = (y + (j >> 1)) * w + x + (j & 1);
                    const uint8_t *p = v.rgba8 + (size_t)i * 4;
                    float c = exr.coc[i];
                    all_focus = all_focus && fabsf(c) < 1.f;
                    /* the view's CoC is the EXR's coc.Y (8-bit, 0.25 px steps) */
                    double shown = (c < 0 ? p[0] : p[2]) * 64.0 / 255.0;
                    if (fabsf(c) >= 1.05f && fabsf(c) < 63.f && fabs(shown - fabsf(c)) > 0.5) coc_mismatch++;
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
                "  closeup f/%s: 1-quad blocks %.0f, own-quad texels %.0f (>= %.0f blocks): 1-quad share %.2f of "
                "scattering blocks, quads %.0f; %ld in-focus texels, %ld of them scatter\n",
                fs, blocks1, quads4, quads4 / 4, blocks1 / (blocks1 + quads4 / 4), blocks1 + quads4, focus_texels,
                bad_focus);
        NC_CHECKF(bad_focus == 0, "%ld in-focus texels scatter", bad_focus);
        NC_CHECK(focus_texels > 0);
        NC_CHECK(blocks1 > 0 && quads4 > 0);
        NC_CHECKF(coc_mismatch < w * h / 1000, "%ld pixels where the coc view disagrees with coc.Y", coc_mismatch);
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
    for (size_t k = 0; ok && k < (size_t)v.width * v.height; k++) lit += v.rgba8[k * 4] || v.rgba8[k * 4 + 2];
    NC_CHECKF(lit > 0, "coc view is blank");
    if (ok) rn_frame_release(&v);
    NC_CHECKF(rn_renderer_validation_errors(fresh) == 0, "%u validation errors", rn_renderer_validation_errors(fresh));
    rn_renderer_destroy(fresh);
}

int main(void) {
    rt_begin();
    RT_RUN(focus_plane_unchanged);
    RT_RUN(heuristic_closeup);
    RT_RUN(coc_view_without_dof);
    return rt_end();
}
