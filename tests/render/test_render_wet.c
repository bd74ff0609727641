/* test_render_wet.c — the wet street's point-light reflections (issue #16, lighting.glsl
 * spec_lengthy), measured on scene=mirror's HDR frame (format=exr) at 320x180 with depth of field
 * off, so a pixel holds exactly what the lighting wrote:
 *   - energy: light 0's highlight on the mirror ground, summed over the image below the quads
 *     (where nothing else is lit), is the same within 5% for every stretch setting (1, 2, 4, 8,
 *     16; seen from the steep preset, so that no streak leaves the frame), while it gets longer
 *     toward the viewer (its rows above 1% of its peak: at least twice as many at 4 as at 1)
 *     and not much wider;
 *   - stretch 1 is the plain normalised Blinn-Phong: with wet off the highlight differs only by
 *     the fade toward the light's range instead of its reach (computed here at the mirror
 *     point), within 3%;
 *   - not distance bound: light 1's range does not reach the ground, yet with wet on its
 *     reflection shows there (> 0), and with wet off that region is exactly black. */
#include "renderer/scene/rn_scene.h"
#include "gpu_shared.h"
#include "rt_common.h"

#define W 320
#define H 180
/* the ground's reflections of the scene (planar, billboards) off: the quads' and the wall's
 * mirror images lie in the rows below them, where the highlights are measured */
#define QUERY                                                                                      \
    "scene=mirror&preset=street&width=320&height=180&format=exr&effects=-dof,-planar_"             \
    "reflections,-billboard_reflections"
/* the steep camera: even the longest streak (stretch 16) stays inside the frame */
#define QUERY_STEEP                                                                                \
    "scene=mirror&preset=overview&width=320&height=180&format=exr&effects=-dof,-planar_"           \
    "reflections,-billboard_reflections"

typedef struct region {
    int x0, x1, y0, y1; /* [x0, x1) x [y0, y1) */
} region;

/* Both highlights lie on the ground nearer than the quads: the rows below the quads' bottom
 * edge (projected), light 0's in the right half, light 1's in the left. */
static bool regions(const rn_frame *f, region *r0, region *r1) {
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    double lowest = 0;
    for (int i = 0; i < RN_MIRROR_QUADS; i++) {
        double p[3] = {g.quad_lo[i][0], g.quad_lo[i][1], g.quad_lo[i][2]}, x, y;
        if (!rt_project(f, p, &x, &y, NULL)) return false;
        lowest = y > lowest ? y : lowest;
    }
    /* the wall stands on the ground nearer than the quads: below its foot too */
    double foot[3] = {g.wall_lo[0], 0.0, g.wall_hi[2]}, x, y;
    if (!rt_project(f, foot, &x, &y, NULL)) return false;
    lowest = y > lowest ? y : lowest;
    int top = (int)ceil(lowest) + 2;
    *r0 = (region){f->width / 2, f->width, top, f->height};
    *r1 = (region){0, f->width / 2, top, f->height};
    return top < f->height - 10;
}

static double lum(const float *c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

static double region_sum(const rn_frame *f, region r) {
    double s = 0;
    for (int y = r.y0; y < r.y1; y++)
        for (int x = r.x0; x < r.x1; x++) s += lum(f->hdr + ((size_t)y * f->width + x) * 4);
    return s;
}

/* Rows and columns of r holding a pixel above 1% of its brightest. */
static void extent(const rn_frame *f, region r, int *rows, int *cols) {
    double peak = 0;
    for (int y = r.y0; y < r.y1; y++)
        for (int x = r.x0; x < r.x1; x++) {
            double v = lum(f->hdr + ((size_t)y * f->width + x) * 4);
            peak = v > peak ? v : peak;
        }
    int ny = 0, nx = 0;
    for (int y = r.y0; y < r.y1; y++) {
        bool any = false;
        for (int x = r.x0; x < r.x1 && !any; x++)
            any = lum(f->hdr + ((size_t)y * f->width + x) * 4) > 0.01 * peak;
        ny += any;
    }
    for (int x = r.x0; x < r.x1; x++) {
        bool any = false;
        for (int y = r.y0; y < r.y1 && !any; y++)
            any = lum(f->hdr + ((size_t)y * f->width + x) * 4) > 0.01 * peak;
        nx += any;
    }
    *rows = ny, *cols = nx;
}

static void test_energy(void) {
    const float stretch[] = {1, 2, 4, 8, 16};
    double sum[5];
    int rows[5], cols[5];
    region r0, r1;
    for (int i = 0; i < 5; i++) {
        rn_renderer_set_wet_stretch(rt_r, stretch[i]);
        rn_frame f;
        NC_REQUIRE(rt_render_q(&f, NULL, QUERY_STEEP));
        NC_REQUIRE(f.hdr && regions(&f, &r0, &r1));
        sum[i] = region_sum(&f, r0);
        extent(&f, r0, &rows[i], &cols[i]);
        printf("stretch %4.1f: light 0's highlight %.4f (sum of luminance), %d rows x %d columns\n",
               stretch[i], sum[i], rows[i], cols[i]);
        rn_frame_release(&f);
    }
    rn_renderer_set_wet_stretch(rt_r, 0);
    for (int i = 1; i < 5; i++)
        NC_CHECKF(fabs(sum[i] / sum[0] - 1.0) <= 0.05, "stretch %.0f keeps %.3f of the energy",
                  stretch[i], sum[i] / sum[0]);
    NC_CHECK(sum[0] > 0);
    NC_CHECKF(rows[2] >= 2 * rows[0], "stretch 4: %d rows, stretch 1: %d", rows[2], rows[0]);
    NC_CHECKF(cols[2] <= cols[0] + 2, "stretch 4: %d columns, stretch 1: %d", cols[2], cols[0]);
    /* no streak may touch the frame's bottom row, or energy would leave the frame */
    NC_CHECK(rows[4] < r0.y1 - r0.y0);
}

static double window(double d, double range) {
    double x = d / range, w = 1.0 - x * x * x * x;
    w = w < 0 ? 0 : w > 1 ? 1 : w;
    return w * w;
}

/* Stretch 1 against wet off: light 0 is within its range, so its highlight is the same lobe; only
 * the distance fade differs (wet: toward NC_GPU_WET_REACH times the range). */
static void test_stretch_one_is_blinn(void) {
    rn_renderer_set_wet_stretch(rt_r, 1);
    rn_frame a, b;
    region r0, r1;
    NC_REQUIRE(rt_render_q(&a, NULL, QUERY));
    rn_renderer_set_wet_stretch(rt_r, 0);
    NC_REQUIRE(rt_render_q(&b, NULL, QUERY ",-wet"));
    NC_REQUIRE(a.hdr && b.hdr && regions(&a, &r0, &r1));
    double sa = region_sum(&a, r0), sb = region_sum(&b, r0);
    /* the mirror point: where the ray from the camera to the light's image below the ground
     * meets the ground */
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    double cam[3] = {a.cam_pos[0], a.cam_pos[1], a.cam_pos[2]};
    const float *L = g.light_pos[0];
    double t = cam[1] / (cam[1] + L[1]), q[3];
    for (int k = 0; k < 3; k++) q[k] = cam[k] + t * ((k == 1 ? -L[1] : L[k]) - cam[k]);
    double d = sqrt(pow(q[0] - L[0], 2) + pow(q[1] - L[1], 2) + pow(q[2] - L[2], 2));
    double want = window(d, g.light_range_m[0]) / window(d, NC_GPU_WET_REACH * g.light_range_m[0]);
    printf("light 0's highlight: stretch 1 %.4f, wet off %.4f: ratio %.4f, the fades' %.4f "
           "(mirror point %.2f m from the light)\n",
           sa, sb, sb / sa, want, d);
    NC_CHECKF(fabs(sb / sa / want - 1.0) <= 0.03, "wet off / stretch 1 = %.4f, want %.4f", sb / sa,
              want);
    rn_frame_release(&a);
    rn_frame_release(&b);
}

static void test_beyond_range(void) {
    rn_frame on, off;
    region r0, r1;
    NC_REQUIRE(rt_render_q(&on, NULL, QUERY));
    NC_REQUIRE(rt_render_q(&off, NULL, QUERY ",-wet"));
    NC_REQUIRE(on.hdr && off.hdr && regions(&on, &r0, &r1));
    double s_on = region_sum(&on, r1), s_off = region_sum(&off, r1);
    int rows, cols;
    extent(&on, r1, &rows, &cols);
    printf("light 1 (its range short of the ground): reflection %.4f with wet, %.4f without; "
           "%d rows x %d columns\n",
           s_on, s_off, rows, cols);
    NC_CHECKF(s_off == 0.0, "wet off: %.6f where only light 1's reflection could be", s_off);
    /* at least a tenth of light 0's (nearer, in range) highlight */
    NC_CHECKF(s_on > 0.1 * region_sum(&on, r0), "wet on: light 1 reflects %.4f", s_on);
    NC_CHECK(rows >= 3);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

int main(void) {
    rt_begin();
    RT_RUN(test_energy);
    RT_RUN(test_stretch_one_is_blinn);
    RT_RUN(test_beyond_range);
    return rt_end();
}
