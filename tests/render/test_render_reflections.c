/* test_render_reflections.c — what the reflection techniques have in common (issue #16):
 *   - view=reflections is the lighting's reflected radiance alone, exposed and tonemapped like
 *     the frame: black where no surface is (the sky), black on a surface with no specular (the
 *     mirror scene's emissive quads, which the final frame shows), lit on the wet street; with
 *     every reflection effect off it is black;
 *   - it is not the final frame, and nothing after the lighting (emissive surfaces, DoF) is in
 *     it: the same with and without dof. */
#include "renderer/scene/rn_scene.h"
#include "rt_common.h"

/* Mean luminance of rows [y0, y1) of the HDR (format=exr) frame. */
static double rows_lum(const rn_frame *f, int y0, int y1) {
    double s = 0;
    for (int y = y0; y < y1; y++)
        for (int x = 0; x < f->width; x++) {
            const float *c = f->hdr + ((size_t)y * f->width + x) * 4;
            s += 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        }
    return s / ((double)(y1 - y0) * f->width);
}

/* The largest luminance over the pixels that see no surface (depth +inf) and their count. */
static double sky_max(const rn_frame *f, long *n) {
    double m = 0;
    *n = 0;
    for (size_t i = 0; i < (size_t)f->width * f->height; i++) {
        if (!isinf(f->depth[i])) continue;
        const float *c = f->hdr + i * 4;
        double l = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        m = l > m ? l : m;
        (*n)++;
    }
    return m;
}

static double patch_lum(const rn_frame *f, int cx, int cy, int r) {
    double s = 0;
    int n = 0;
    for (int y = cy - r; y <= cy + r; y++)
        for (int x = cx - r; x <= cx + r; x++) {
            if (x < 0 || y < 0 || x >= f->width || y >= f->height) continue;
            const float *c = f->hdr + ((size_t)y * f->width + x) * 4;
            s += 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
            n++;
        }
    return n ? s / n : -1;
}

static bool same_hdr(const rn_frame *a, const rn_frame *b) {
    return a->hdr && b->hdr && a->width == b->width && a->height == b->height &&
           !memcmp(a->hdr, b->hdr, (size_t)a->width * a->height * 4 * sizeof(float));
}

#define STREET "preset=street&width=160&height=90&format=exr"

static void test_view_reflections(void) {
    rn_frame fin, refl, refl_nodof, none;
    NC_REQUIRE(rt_render_q(&fin, NULL, STREET));
    NC_REQUIRE(rt_render_q(&refl, NULL, STREET "&view=reflections"));
    NC_REQUIRE(rt_render_q(&refl_nodof, NULL, STREET "&view=reflections&effects=-dof"));
    NC_REQUIRE(rt_render_q(&none, NULL,
                           STREET "&view=reflections&effects=-ibl,-planar_reflections,"
                                  "-billboard_reflections"));
    NC_REQUIRE(fin.hdr && refl.hdr && refl_nodof.hdr && none.hdr);
    /* the street preset's top rows are sky, its bottom rows the wet street */
    long nsky;
    double sky = sky_max(&refl, &nsky), street = rows_lum(&refl, 70, 90);
    printf("view=reflections (cd/m^2): sky pixels (%ld) at most %.5f, street rows %.5f; final "
           "frame: top rows %.5f, street %.5f; all reflection effects off: %.5f\n",
           nsky, sky, street, rows_lum(&fin, 0, 4), rows_lum(&fin, 70, 90), rows_lum(&none, 0, 90));
    NC_CHECK(!same_hdr(&fin, &refl));
    NC_CHECKF(same_hdr(&refl, &refl_nodof), "dof must not touch view=reflections");
    NC_CHECKF(nsky > 100 && rows_lum(&fin, 0, 4) > 0.0 && sky == 0.0,
              "sky up to %.6f in view=reflections (%ld pixels)", sky, nsky);
    NC_CHECKF(street > 0.0 && street < rows_lum(&fin, 70, 90), "the wet street reflects %.6f",
              street);
    NC_CHECKF(rows_lum(&none, 0, 90) == 0.0, "with no reflection effect the view is black");
    rn_frame *all[] = {&fin, &refl, &refl_nodof, &none};
    for (size_t i = 0; i < 4; i++) rn_frame_release(all[i]);
}

/* The mirror scene's quads are unlit emitters with no specular: the final frame shows them, the
 * reflection view does not; their pixels are found by projecting their centres. */
static void test_view_reflections_emitters(void) {
    rn_frame fin, refl;
    const char *q = "scene=mirror&preset=street&width=160&height=90&format=exr&effects=-dof";
    NC_REQUIRE(rt_render_q(&fin, NULL, "%s", q));
    NC_REQUIRE(rt_render_q(&refl, NULL, "%s&view=reflections", q));
    NC_REQUIRE(fin.hdr && refl.hdr);
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    for (int i = 1; i < RN_MIRROR_QUADS; i++) { /* quad 0 is behind the wall */
        double c[3] = {0.5 * (g.quad_lo[i][0] + g.quad_hi[i][0]),
                       0.5 * (g.quad_lo[i][1] + g.quad_hi[i][1]), g.quad_lo[i][2]},
               x, y;
        NC_REQUIRE(rt_project(&fin, c, &x, &y, NULL));
        double lf = patch_lum(&fin, (int)x, (int)y, 1), lr = patch_lum(&refl, (int)x, (int)y, 1);
        printf("quad %d at (%.0f, %.0f): final %.3f cd/m^2, view=reflections %.3f\n", i, x, y, lf,
               lr);
        NC_CHECK(lf > 1.0 && lr == 0.0);
    }
    rn_frame_release(&fin);
    rn_frame_release(&refl);
}

int main(void) {
    rt_begin();
    RT_RUN(test_view_reflections);
    RT_RUN(test_view_reflections_emitters);
    return rt_end();
}
