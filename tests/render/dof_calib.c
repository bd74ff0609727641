/* dof_calib.c — bokeh depth of field against the thin lens of API.md on scene=calibration
 * (five 2 mm emitters of radiance 1000 at d = 1, 2, 4, 8, 16 m), 1280x720, linear HDR read back
 * through format=exr:
 *   - each out-of-focus sphere's bokeh has the thin-lens CoC diameter within 2 px, over five
 *     lens settings (background and foreground bokeh, three focal lengths), and from 20 px
 *     within 2% of the thin lens applied to the sphere's own image (a 2 mm sphere is up to
 *     18 px across at 150 mm: its disc convolved with the aperture, measured the same way);
 *     (spheres under the MSAA sample spacing, invisible with or without DoF, are skipped);
 *   - the bokeh's shape has IoU >= 0.9 with the requested aperture (circle, hexagon, octagon,
 *     blades:5), and with the aperture turned clockwise by bokeh_rotation (not the upright one);
 *   - a bokeh's summed light is within 5% of the same sphere's light in the DoF-off frame (for
 *     bokeh of 20 px and more; smaller ones within 25%, a known limit);
 *   - the in-focus sphere scatters nothing: its pixels equal the DoF-off frame;
 *   - changing only focus moves which sphere is sharp, in the expected direction.
 * The expected geometry is computed here from API.md, independently of the renderer. */
#include "rt_common.h"

#define W 1280
#define H 720
#define NS 5
static const double sph_d[NS] = {1, 2, 4, 8, 16};
static const double sph_k[NS] = {0.2, 0.1, 0.0, -0.1, -0.2};

typedef struct lens {
    double focal_mm; /* 0 = from the fov: API.md's calibration scene has 40 degrees unless given */
    double fstop, focus_m;
} lens;

/* No focal_length in the query: the renderer takes it from the fov, and the calibration scene's
 * fov is API.md's documented 40 degrees when none is given (none is) */
static double lens_focal(const lens *L) {
    return L->focal_mm > 0 ? L->focal_mm : rt_focal_mm_from_fov(40.0);
}

/* API.md's thin lens (rt_common.h), unsigned: a bokeh's diameter */
static double coc_px(const lens *L, double d_m) {
    return fabs(rt_thin_lens_coc_px(lens_focal(L), L->fstop, L->focus_m, d_m, H));
}

static bool render_calib(const lens *L, const char *bokeh, bool dof, rn_frame *f) {
    char fl[48] = "";
    if (L->focal_mm > 0) snprintf(fl, sizeof fl, "&focal_length=%g", L->focal_mm);
    /* the far spheres are under a pixel: MSAA (on by default) gives them their footprint, and
     * its 1x depth is the nearest sample's, so a partly covered pixel carries the sphere's CoC */
    return rt_render_q(
               f, NULL,
               "scene=calibration&width=%d&height=%d&format=exr&layers=rgba&fstop=%g&focus=%g%s"
               "&bokeh=%s&effects=%s",
               W, H, L->fstop, L->focus_m, fl, bokeh, dof ? "all" : "-dof") &&
           f->hdr;
}

static double lum(const rn_frame *f, int x, int y) {
    const float *p = f->hdr + ((size_t)y * f->width + x) * 4;
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

typedef struct bokeh_meas {
    double energy; /* summed luminance in the window */
    double cx, cy; /* light centroid */
    double peak;
    double diameter; /* of the area above half the plateau, as an equivalent circle */
    double iou;      /* with the ideal aperture of the expected diameter at the centroid */
} bokeh_meas;

/* Inside test of the aperture (circumradius 1, y down, first vertex up, then turned clockwise
 * by rot radians), as API.md's shapes. */
static bool ideal_inside(int blades, double rot, double x, double y) {
    if (blades < 3) return x * x + y * y <= 1.0;
    double ap = cos(M_PI / blades);
    for (int k = 0; k < blades; k++) {
        double a = rot + (2.0 * k + 1.0) * M_PI / blades;
        if (x * sin(a) - y * cos(a) > ap) return false;
    }
    return true;
}

static double ideal_area(int blades) {
    return blades < 3 ? M_PI : 0.5 * blades * sin(2.0 * M_PI / blades);
}

/* Measure the bokeh around screen point (px, py) whose expected diameter is c, against the
 * aperture turned clockwise by rot_deg. */
static bokeh_meas measure_rot(const rn_frame *f, double px, double py, double c, int blades,
                              double rot_deg) {
    bokeh_meas m = {0};
    int r = (int)(c / 2 + 8);
    int x0 = (int)px - r, x1 = (int)px + r, y0 = (int)py - r, y1 = (int)py + r;
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 >= f->width) x1 = f->width - 1;
    if (y1 >= f->height) y1 = f->height - 1;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double l = lum(f, x, y);
            m.energy += l;
            m.cx += l * (x + 0.5);
            m.cy += l * (y + 0.5);
            if (l > m.peak) m.peak = l;
        }
    if (m.energy <= 0) return m;
    m.cx /= m.energy;
    m.cy /= m.energy;
    /* plateau: mean over the inner part of the expected disc */
    double inner = 0.3 * c / 2, plateau = 0;
    int n = 0;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double dx = x + 0.5 - m.cx, dy = y + 0.5 - m.cy;
            if (dx * dx + dy * dy <= inner * inner) plateau += lum(f, x, y), n++;
        }
    if (!n) return m;
    plateau /= n;
    long above = 0, inter = 0, uni = 0;
    double R = c / 2;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            bool a = lum(f, x, y) > 0.5 * plateau;
            bool b = ideal_inside(blades, rot_deg * M_PI / 180.0, (x + 0.5 - m.cx) / R,
                                  (y + 0.5 - m.cy) / R);
            above += a;
            inter += a && b;
            uni += a || b;
        }
    /* the diameter of the aperture (circumcircle) whose area matches */
    m.diameter = 2.0 * sqrt((double)above / ideal_area(blades));
    m.iou = uni ? (double)inter / (double)uni : 0;
    return m;
}

static bokeh_meas measure(const rn_frame *f, double px, double py, double c, int blades) {
    return measure_rot(f, px, py, c, blades, 0);
}

static bool sphere_px(const rn_frame *f, int i, double *x, double *y) {
    double p[3] = {-0.5 * sph_d[i] * sph_k[i], 0.0, -sph_d[i]};
    return rt_project(f, p, x, y, NULL);
}

/* What measure_rot reports for an ideal thin-lens bokeh: the sphere's sharp image (a uniform
 * disc: radius 2 mm at d, s = 2 * 2 mm / d * f, in pixels f * H / 24 mm) convolved with the
 * aperture of diameter c, integrated over each pixel, then the same half-plateau area turned into
 * an equivalent diameter. For a point source this is c up to the pixel grid; an 18 px sphere
 * image (150 mm at 1 m) rounds the aperture's outline and its corners, and the half-level area
 * shrinks by 1-2% (more for a triangle), which is the thin lens's answer for an extended source,
 * not an error of the renderer. */
static double model_diameter(const lens *L, int i, double c, int blades, double rot_deg, double cx,
                             double cy) {
    double s = 2.0 * 2.0 / (sph_d[i] * 1000.0) * lens_focal(L) * H / RT_SENSOR_H_MM; /* px */
    /* 48 points spread evenly over the source disc (sunflower), 4x4 points over each pixel */
    enum { NSRC = 48, SUB = 4 };
    double qx[NSRC], qy[NSRC];
    for (int k = 0; k < NSRC; k++) {
        double rr = 0.5 * s * sqrt((k + 0.5) / NSRC), a = k * 2.39996322972865332;
        qx[k] = rr * cos(a), qy[k] = rr * sin(a);
    }
    int r = (int)(c / 2 + s / 2 + 4);
    int x0 = (int)cx - r, x1 = (int)cx + r, y0 = (int)cy - r, y1 = (int)cy + r;
    int w = x1 - x0 + 1;
    double *v = calloc((size_t)w * (size_t)(y1 - y0 + 1), sizeof *v);
    if (!v) return NAN;
    double R = c / 2, rot = rot_deg * M_PI / 180.0;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            int in = 0;
            for (int sy = 0; sy < SUB; sy++)
                for (int sx = 0; sx < SUB; sx++) {
                    double px = x + (sx + 0.5) / SUB - cx, py = y + (sy + 0.5) / SUB - cy;
                    for (int k = 0; k < NSRC; k++)
                        in += ideal_inside(blades, rot, (px - qx[k]) / R, (py - qy[k]) / R);
                }
            v[(size_t)(y - y0) * w + (x - x0)] = (double)in / (SUB * SUB * NSRC);
        }
    double inner = 0.3 * c / 2, plateau = 0;
    int n = 0;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
            if (dx * dx + dy * dy <= inner * inner)
                plateau += v[(size_t)(y - y0) * w + (x - x0)], n++;
        }
    plateau = n ? plateau / n : 1.0;
    long above = 0;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) above += v[(size_t)(y - y0) * w + (x - x0)] > 0.5 * plateau;
    free(v);
    return 2.0 * sqrt((double)above / ideal_area(blades));
}

/* One lens setting: diameter, shape (IoU from iou_min_px), energy; the in-focus sphere unchanged.
 */
static void check_lens_iou(const lens *L, const char *bokeh, int blades, double iou_min_px) {
    rn_frame on, off;
    memset(&on, 0, sizeof on);
    memset(&off, 0, sizeof off);
    int measured = 0;
    if (!render_calib(L, bokeh, true, &on) || !render_calib(L, bokeh, false, &off)) goto done;
    for (int i = 0; i < NS; i++) {
        double x, y;
        NC_REQUIRE(sphere_px(&on, i, &x, &y));
        double c = coc_px(L, sph_d[i]);
        bokeh_meas ref = measure(&off, x, y, c < 4 ? 4 : c, blades);
        if (!(ref.energy > 0)) {
            /* 2 mm far away is under the MSAA sample spacing: nothing to blur */
            fprintf(stderr, "  f=%.0fmm: sphere %d (d=%gm) covers no sample: skipped\n",
                    lens_focal(L), i, sph_d[i]);
            continue;
        }
        measured++;
        if (c < 1.0) {
            /* in focus: no scatter, the very same pixels */
            double maxd = 0;
            for (int yy = (int)y - 4; yy <= (int)y + 4; yy++)
                for (int xx = (int)x - 4; xx <= (int)x + 4; xx++) {
                    double d = fabs(lum(&on, xx, yy) - lum(&off, xx, yy));
                    if (d > maxd) maxd = d;
                }
            fprintf(stderr,
                    "  f=%.0fmm f/%.1f S=%.0fm sphere %d (d=%gm) in focus: max |on-off| %.4g of "
                    "peak %.4g\n",
                    lens_focal(L), L->fstop, L->focus_m, i, sph_d[i], maxd, ref.peak);
            NC_CHECKF(maxd <= 1e-3 * ref.peak, "in-focus sphere %d changed by %g", i, maxd);
            continue;
        }
        bokeh_meas m = measure(&on, x, y, c, blades);
        double er = m.energy / ref.energy;
        /* the thin lens's diameter for this extended source, measured as the bokeh is */
        double dmod = model_diameter(L, i, c, blades, 0, m.cx, m.cy);
        double rel = m.diameter / dmod - 1;
        fprintf(stderr,
                "  f=%.0fmm f/%.1f S=%gm %s sphere %d (d=%gm): CoC %.2f px, bokeh %.2f px (thin "
                "lens on "
                "the sphere's image %.2f px: %+.2f%%), IoU %.3f, light %.3f of dof-off\n",
                lens_focal(L), L->fstop, L->focus_m, bokeh, i, sph_d[i], c, m.diameter, dmod,
                100 * rel, m.iou, er);
        /* every size: small quads integrate the shape's summed-area table exactly, and a
         * sphere's texel takes only its own samples' coverage (dof_prepare.frag) */
        NC_CHECKF(fabs(er - 1.0) <= 0.05, "sphere %d: light %.3f of the in-focus frame's", i, er);
        NC_CHECKF(fabs(m.diameter - c) <= 2.0, "sphere %d: bokeh %.2f px, thin lens %.2f px", i,
                  m.diameter, c);
        /* 2% relative from 20 px (a triangle from 24 px, where its corners are more than a pixel
         * or two): measured -0.4..+1.4% over 14 bokehs of 21..80 px here and in shapes() and
         * rotation() (a triangle +1.8% at 66 px); a CoC 3% larger moves each past +2%, 3% smaller
         * the most of them past -2%. Under 20 px the outline's
         * ring of half-covered pixels is a pixel's width on a diameter of a dozen pixels: 2%
         * would be a quarter of a pixel (measured -2.7% at 13.6 px, +2.1% at 12 px, +4.7% for a
         * triangle at 16 px), so there only the 2 px bound above holds. */
        if (c >= fmax(20.0, iou_min_px))
            NC_CHECKF(fabs(rel) <= 0.02,
                      "sphere %d: bokeh %.2f px, thin lens %.2f px (CoC %.2f): %+.2f%%", i,
                      m.diameter, dmod, c, 100 * rel);
        /* the shape from 10 px: a smaller bokeh covers under ~80 pixels, and the ring of pixels
         * its outline cuts (half in, half out at the half-plateau threshold) is most of them */
        if (c >= iou_min_px) {
            NC_CHECKF(m.iou >= 0.9, "sphere %d: IoU %.3f with the %s aperture", i, m.iou, bokeh);
        }
    }
    NC_CHECKF(measured >= 3, "only %d spheres visible", measured);
done:
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* Background bokeh (focus 2 m, spheres behind), 85 mm: 57, -, 28, 42, 50 px. */
static void check_lens(const lens *L, const char *bokeh, int blades) {
    check_lens_iou(L, bokeh, blades, 10.0);
}

static void lens_85mm_f2_focus2(void) {
    lens L = {85, 2.0, 2.0};
    check_lens(&L, "circle", 0);
}

/* 50 mm f/1.4 focused at 4 m: foreground 41 and 14 px, background 7 and 10 px. */
static void lens_50mm_f1_4_focus4(void) {
    lens L = {50, 1.4, 4.0};
    check_lens(&L, "circle", 0);
}

/* The calibration fov (33 mm), f/1.4, focused on the nearest sphere: 12..23 px behind. */
static void lens_fov40_f1_4_focus1(void) {
    lens L = {0, 1.4, 1.0};
    check_lens(&L, "hexagon", 6);
}

/* Foreground bokeh (focus 16 m, everything in front), 150 mm f/8 (every sphere covers samples):
 * 80, 37, 16, 5 px, the far one in focus. */
static void lens_150mm_f8_focus16(void) {
    lens L = {150, 8.0, 16.0};
    check_lens(&L, "octagon", 8);
}

/* Both layers at once, 150 mm f/8 focused at 4 m: foreground 66 and 22 px, background 11 and
 * 16 px. */
static void lens_150mm_f8_focus4(void) {
    lens L = {150, 8.0, 4.0};
    check_lens(&L, "circle", 0);
}

/* The shape that fills the least of its square (a triangle: 41 %), so the tallest kernel, for
 * the light of small bokehs: the lens settings above that hold the smallest. Its IoU from 24 px:
 * under that its corners are a pixel or two, and a missed corner costs a triangle 0.1 of IoU. */
static void triangle_aperture(void) {
    lens a = {150, 8.0, 4.0}, b = {0, 1.4, 1.0};
    check_lens_iou(&a, "blades:3", 3, 24.0);
    check_lens_iou(&b, "blades:3", 3, 24.0);
}

/* Aperture shapes on the largest bokeh (57 px). */
static void shapes(void) {
    lens L = {85, 2.0, 2.0};
    static const char *const names[3] = {"hexagon", "blades:5", "octagon"};
    static const int blades[3] = {6, 5, 8};
    for (int s = 0; s < 3; s++) {
        rn_frame f;
        if (!render_calib(&L, names[s], true, &f)) continue;
        double x, y, c = coc_px(&L, sph_d[0]);
        if (sphere_px(&f, 0, &x, &y)) {
            bokeh_meas m = measure(&f, x, y, c, blades[s]);
            /* the wrong shape must fit worse: the test can tell shapes apart */
            bokeh_meas other = measure(&f, x, y, c, 0);
            double dmod = model_diameter(&L, 0, c, blades[s], 0, m.cx, m.cy);
            fprintf(stderr,
                    "  %s: IoU %.3f (circle %.3f), diameter %.2f of %.2f px (thin lens on the "
                    "image %.2f: "
                    "%+.2f%%)\n",
                    names[s], m.iou, other.iou, m.diameter, c, dmod, 100 * (m.diameter / dmod - 1));
            NC_CHECKF(fabs(m.diameter / dmod - 1) <= 0.02, "%s: diameter %.2f px, thin lens %.2f",
                      names[s], m.diameter, dmod);
            NC_CHECKF(m.iou >= 0.9, "%s: IoU %.3f", names[s], m.iou);
            NC_CHECKF(m.iou > other.iou, "%s: fits no better than a circle (%.3f vs %.3f)",
                      names[s], m.iou, other.iou);
        }
        rn_frame_release(&f);
    }
}

static bool same_hdr(const rn_frame *a, const rn_frame *b) {
    return a->hdr && b->hdr && a->width == b->width && a->height == b->height &&
           memcmp(a->hdr, b->hdr, (size_t)a->width * a->height * 4 * sizeof(float)) == 0;
}

/* bokeh_rotation turns the aperture clockwise, on the largest bokeh (57 px). A hexagon turned
 * 30 degrees (half its 60-degree symmetry: as far from upright as it gets) must fit the turned
 * ideal and clearly not the upright one; turned 15, it must fit +15 and clearly not -15 (the
 * direction). bokeh_rotation=0 is the default bit for bit, also once the texture was regenerated
 * for other angles in between; a circle is unchanged by any rotation. The bit-exact checks run
 * at 320x180, where the near sphere's bokeh is still 14 px. */
static void rotation(void) {
    lens L = {85, 2.0, 2.0};
    const char *small = "scene=calibration&width=320&height=180&format=exr&layers=rgba&fstop=2&"
                        "focus=2&focal_length=85";
    rn_frame def, turned, zero, circle, circle_turned, f;
    memset(&def, 0, sizeof def), memset(&turned, 0, sizeof turned), memset(&zero, 0, sizeof zero);
    memset(&circle, 0, sizeof circle), memset(&circle_turned, 0, sizeof circle_turned),
        memset(&f, 0, sizeof f);
    if (!rt_render_q(&def, NULL, "%s", small) ||
        !rt_render_q(&turned, NULL, "%s&bokeh_rotation=30", small))
        goto done;
    NC_CHECKF(!same_hdr(&def, &turned), "bokeh_rotation=30 changed nothing at 320x180");
    static const double rot[2] = {30, 15}, wrong[2] = {0, -15};
    for (int k = 0; k < 2; k++) {
        char bokeh[48];
        snprintf(bokeh, sizeof bokeh, "hexagon&bokeh_rotation=%g", rot[k]);
        double x, y, c = coc_px(&L, sph_d[0]);
        if (!render_calib(&L, bokeh, true, &f)) goto done;
        NC_CHECK(sphere_px(&f, 0, &x, &y));
        bokeh_meas m = measure_rot(&f, x, y, c, 6, rot[k]);
        bokeh_meas o = measure_rot(&f, x, y, c, 6, wrong[k]);
        double dmod = model_diameter(&L, 0, c, 6, rot[k], m.cx, m.cy);
        fprintf(stderr,
                "  hexagon turned %g: IoU %.3f (turned %g: %.3f), diameter %.2f of %.2f px (thin "
                "lens on "
                "the image %.2f: %+.2f%%)\n",
                rot[k], m.iou, wrong[k], o.iou, m.diameter, c, dmod, 100 * (m.diameter / dmod - 1));
        NC_CHECKF(fabs(m.diameter / dmod - 1) <= 0.02,
                  "turned %g: diameter %.2f px, thin lens %.2f", rot[k], m.diameter, dmod);
        NC_CHECKF(m.iou >= 0.9, "turned %g: IoU %.3f", rot[k], m.iou);
        /* ideal hexagons 30 degrees apart overlap at IoU 0.866 at most */
        NC_CHECKF(o.iou <= m.iou - 0.05, "turned %g fits %g as well (%.3f vs %.3f)", rot[k],
                  wrong[k], o.iou, m.iou);
        rn_frame_release(&f);
    }
    if (!rt_render_q(&zero, NULL, "%s&bokeh_rotation=0", small)) goto done;
    NC_CHECKF(same_hdr(&def, &zero), "bokeh_rotation=0 differs from the default");
    if (!rt_render_q(&circle, NULL, "%s&bokeh=circle", small) ||
        !rt_render_q(&circle_turned, NULL, "%s&bokeh=circle&bokeh_rotation=45", small))
        goto done;
    NC_CHECKF(same_hdr(&circle, &circle_turned), "a turned circle differs");
done:
    rn_frame_release(&def), rn_frame_release(&turned), rn_frame_release(&zero);
    rn_frame_release(&circle), rn_frame_release(&circle_turned), rn_frame_release(&f);
}

/* Focus moves sharpness: with focus at d_i, sphere i is the sharpest (highest peak over light)
 * and nearer/farther spheres get sharper as the focus approaches them. */
static void focus_moves_sharpness(void) {
    double sharp[3][NS];
    static const double focus[3] = {1.0, 4.0, 16.0};
    for (int k = 0; k < 3; k++) {
        lens L = {150, 8.0, focus[k]};
        rn_frame f;
        if (!render_calib(&L, "circle", true, &f)) return;
        for (int i = 0; i < NS; i++) {
            double x, y;
            sphere_px(&f, i, &x, &y);
            bokeh_meas m = measure(&f, x, y, coc_px(&L, sph_d[i]) + 4, 0);
            sharp[k][i] = m.energy > 0 ? m.peak / m.energy : 0;
        }
        rn_frame_release(&f);
        int best = 0;
        for (int i = 1; i < NS; i++)
            if (sharp[k][i] > sharp[k][best]) best = i;
        fprintf(stderr, "  focus %gm: sharpest sphere %d (d=%gm)\n", focus[k], best, sph_d[best]);
        NC_CHECKF(sph_d[best] == focus[k], "focus %g m: sharpest sphere at %g m", focus[k],
                  sph_d[best]);
    }
    /* moving the focus away from the near sphere blurs it, towards the far one sharpens it */
    NC_CHECK(sharp[0][0] > sharp[1][0] && sharp[1][0] > sharp[2][0]);
    NC_CHECK(sharp[0][4] < sharp[1][4] && sharp[1][4] < sharp[2][4]);
}

int main(void) {
    rt_begin();
    RT_RUN(lens_85mm_f2_focus2);
    RT_RUN(lens_50mm_f1_4_focus4);
    RT_RUN(lens_fov40_f1_4_focus1);
    RT_RUN(lens_150mm_f8_focus16);
    RT_RUN(lens_150mm_f8_focus4);
    RT_RUN(triangle_aperture);
    RT_RUN(shapes);
    RT_RUN(rotation);
    RT_RUN(focus_moves_sharpness);
    return rt_end();
}
