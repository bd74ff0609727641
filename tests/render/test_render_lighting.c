/* test_render_lighting.c — lighting properties measured on the pixels, with the geometry computed
 * here from the scene (lights from the renderer's /v1/scene JSON, the bust's triangles from
 * rn_scene_build) and points projected with the camera the frame reports:
 *   - inside a street lamp's cone the ground is brighter than just outside its outer cone;
 *   - a ground point the bust shadows from a lamp is darker with `shadows` on than off, and the
 *     shadow debug view agrees;
 *   - each effect the renderer implements changes the frame, the others are accepted and change
 *     nothing;
 *   - view=albedo|normal|depth|shadow are distinct images with the properties their names
 *     promise; the other views either work or answer RN_ERR_UNSUPPORTED. */
#include <cjson/cJSON.h>

#include "renderer/scene/rn_scene.h"
#include "rt_common.h"

#define DEG (M_PI / 180.0)

typedef struct spot {
    double pos[3], dir[3], inner_deg, outer_deg, intensity, range;
    bool shadow;
} spot;

static spot spots[16];
static int nspots;

static bool vec3_of(const cJSON *a, double out[3]) {
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != 3) return false;
    for (int k = 0; k < 3; k++) {
        const cJSON *v = cJSON_GetArrayItem(a, k);
        if (!cJSON_IsNumber(v)) return false;
        out[k] = v->valuedouble;
    }
    return true;
}

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static void norm3(double a[3]) {
    double l = sqrt(dot3(a, a));
    for (int k = 0; k < 3; k++) a[k] /= l;
}

/* The spot lights as the renderer publishes them (GET /v1/scene). */
static void test_scene_lights(void) {
    char *json = rn_scene_json(rt_r, NC_SCENE_STREET);
    NC_REQUIRE(json);
    cJSON *root = cJSON_Parse(json);
    free(json);
    NC_REQUIRE(root);
    const cJSON *lights = cJSON_GetObjectItem(root, "lights"), *l;
    nspots = 0;
    cJSON_ArrayForEach(l, lights) {
        const cJSON *type = cJSON_GetObjectItem(l, "type");
        if (!cJSON_IsString(type) || strcmp(type->valuestring, "spot") != 0 || nspots == 16)
            continue;
        spot *s = &spots[nspots];
        NC_CHECK(vec3_of(cJSON_GetObjectItem(l, "position"), s->pos));
        NC_CHECK(vec3_of(cJSON_GetObjectItem(l, "direction"), s->dir));
        norm3(s->dir);
        s->inner_deg = cJSON_GetNumberValue(cJSON_GetObjectItem(l, "inner_deg"));
        s->outer_deg = cJSON_GetNumberValue(cJSON_GetObjectItem(l, "outer_deg"));
        s->intensity = cJSON_GetNumberValue(cJSON_GetObjectItem(l, "intensity_cd"));
        s->range = cJSON_GetNumberValue(cJSON_GetObjectItem(l, "range_m"));
        s->shadow = cJSON_IsTrue(cJSON_GetObjectItem(l, "cast_shadow"));
        NC_CHECK(s->inner_deg > 0 && s->outer_deg > s->inner_deg && s->outer_deg < 90 &&
                 s->intensity > 0);
        NC_CHECKF(s->dir[1] < -0.5, "street lamp %d does not point down", nspots);
        nspots++;
    }
    cJSON_Delete(root);
    /* the issue: at least three street lamps as harsh shadow-casting spot lights */
    int shadowed = 0;
    for (int i = 0; i < nspots; i++) shadowed += spots[i].shadow;
    NC_CHECKF(shadowed >= 3, "%d shadow-casting spot lights", shadowed);
}

/* Where the ray from the light at angle `ang` off its axis, turned by azimuth `az` around it,
 * meets the ground y = 0. */
static bool cone_ground_point(const spot *s, double ang, double az, double out[3]) {
    double a[3] = {s->dir[0], s->dir[1], s->dir[2]};
    double h[3] = {-a[2], 0, a[0]}; /* horizontal, perpendicular to the axis */
    norm3(h);
    double v[3] = {a[1] * h[2] - a[2] * h[1], a[2] * h[0] - a[0] * h[2], a[0] * h[1] - a[1] * h[0]};
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = cos(ang) * a[k] + sin(ang) * (cos(az) * h[k] + sin(az) * v[k]);
    if (d[1] >= -1e-3) return false;
    double t = -s->pos[1] / d[1];
    for (int k = 0; k < 3; k++) out[k] = s->pos[k] + t * d[k];
    out[1] = 0;
    return true;
}

/* Angle (degrees) of ground point g off the light's axis. */
static double off_axis_deg(const spot *s, const double g[3]) {
    double d[3] = {g[0] - s->pos[0], g[1] - s->pos[1], g[2] - s->pos[2]};
    norm3(d);
    return acos(fmin(1.0, dot3(d, s->dir))) / DEG;
}

/* Inside the cone of the lamp farthest from every other light: the road under it is much
 * brighter than the road just outside its outer cone. The camera looks down at the pool from
 * across the street. */
static void test_cone(void) {
    NC_REQUIRE(nspots >= 1);
    int best = -1;
    double best_sep = 0;
    for (int i = 0; i < nspots; i++) {
        double sep = 1e9;
        for (int j = 0; j < nspots; j++) {
            if (j == i) continue;
            double d[3] = {spots[i].pos[0] - spots[j].pos[0], 0, spots[i].pos[2] - spots[j].pos[2]};
            sep = fmin(sep, sqrt(dot3(d, d)));
        }
        if (sep > best_sep) best_sep = sep, best = i;
    }
    const spot *s = &spots[best];
    double g[3];
    NC_REQUIRE(cone_ground_point(s, 0, 0, g));
    double away[3] = {g[0] - s->pos[0], 0, g[2] - s->pos[2]};
    norm3(away);
    double cam[3] = {g[0] + 5.5 * away[0], 9.0, g[2] + 5.5 * away[2]};
    rn_frame f, fa;
    /* the lamp's own light: without ibl (the scene's reflection probes light the ground outside
     * the cone too, the lit windows' bounce and reflection, about a tenth of the pool's
     * radiance, which the tonemapped ratio below would not keep 4x apart) and without the
     * windows' reflections on the wet ground around the pool (billboards, planar) */
    const char *cq = "preset=street&width=320&height=180&fov=70&cam_pos=%.3f,%.3f,%.3f&cam_target="
                     "%.3f,0,%.3f&effects=all,-ibl,-billboard_reflections,-planar_reflections";
    NC_REQUIRE(rt_render_q(&f, NULL, cq, cam[0], cam[1], cam[2], g[0], g[2]));
    /* albedo of the same view: the ratio final/albedo removes the cobble texture */
    char q2[512];
    snprintf(q2, sizeof q2, cq, cam[0], cam[1], cam[2], g[0], g[2]);
    if (!rt_render_q(&fa, NULL, "%s&view=albedo", q2)) {
        rn_frame_release(&f);
        return;
    }
    printf("cone test: lamp %d at (%.2f, %.2f, %.2f), pool centre (%.2f, 0, %.2f), inner %.0f, "
           "outer %.0f deg\n",
           best, s->pos[0], s->pos[1], s->pos[2], g[0], g[2], s->inner_deg, s->outer_deg);
    double in_min = 1e9, out_max = 0;
    int n_in = 0, n_out = 0;
    const double in_angles[] = {0, 0.5 * s->inner_deg, 0.8 * s->inner_deg};
    for (int ai = 0; ai < 3; ai++)
        for (int k = 0; k < 8; k++) {
            double p[3], x, y;
            if (!cone_ground_point(s, in_angles[ai] * DEG, k * 45 * DEG, p)) continue;
            if (fabs(p[2]) > 3.8 || !rt_project(&f, p, &x, &y, NULL))
                continue; /* the road only (y = 0) */
            double l = rt_patch_lum(&f, (int)x, (int)y, 2),
                   a = rt_patch_lum(&fa, (int)x, (int)y, 2);
            if (l < 0 || a <= 0.001) continue;
            in_min = fmin(in_min, l / a);
            n_in++;
            if (ai == 0) break;
        }
    for (int k = 0; k < 48; k++) {
        double p[3], x, y;
        if (!cone_ground_point(s, (s->outer_deg + (k < 24 ? 5 : 10)) * DEG, (k % 24) * 15 * DEG, p))
            continue;
        if (fabs(p[2]) > 3.8 || !rt_project(&f, p, &x, &y, NULL)) continue;
        NC_CHECK(off_axis_deg(s, p) > s->outer_deg);
        double l = rt_patch_lum(&f, (int)x, (int)y, 2), a = rt_patch_lum(&fa, (int)x, (int)y, 2);
        if (l < 0 || a <= 0.001) continue;
        out_max = fmax(out_max, l / a);
        n_out++;
    }
    printf("  %d points inside (min lum/albedo %.4f), %d just outside the outer cone (max %.4f)\n",
           n_in, in_min, n_out, out_max);
    NC_CHECKF(n_in >= 5 && n_out >= 3, "only %d inside / %d outside points in view", n_in, n_out);
    NC_CHECKF(in_min > 4.0 * out_max, "inside the cone %.4f is not much brighter than outside %.4f",
              in_min, out_max);
    rn_frame_release(&f);
    rn_frame_release(&fa);
}

/* ---- the bust's shadow ---- */

#define GRID 400   /* ground cells per side */
#define CELL 0.02  /* metres */
#define GX0 (-4.0) /* grid origin (x and z) */

/* Rasterise the bust's triangles, projected from light position lp onto y = 0, into mask. */
static void shadow_mask(const rn_scene *sc, const double lp[3], uint8_t *mask) {
    for (uint32_t m = 0; m < sc->mesh_count; m++) {
        const rn_mesh *me = &sc->meshes[m];
        /* the character: every shadow-casting mesh within a metre of the origin */
        if (!me->cast_shadow || me->bounds_min[0] < -1 || me->bounds_max[0] > 1 ||
            me->bounds_min[2] < -1 || me->bounds_max[2] > 1 || me->bounds_max[1] > 2.5)
            continue;
        for (uint32_t t = 0; t + 2 < me->index_count; t += 3) {
            double q[3][2];
            bool ok = true;
            for (int c = 0; c < 3; c++) {
                const float *v =
                    sc->vertices[me->vertex_offset + sc->indices[me->first_index + t + c]].pos;
                double k = lp[1] / (lp[1] - v[1]);
                if (!(v[1] < lp[1] - 0.01)) ok = false;
                q[c][0] = lp[0] + k * (v[0] - lp[0]);
                q[c][1] = lp[2] + k * (v[2] - lp[2]);
            }
            if (!ok) continue;
            double area = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) -
                          (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
            if (fabs(area) < 1e-12) continue;
            double mnx = fmin(q[0][0], fmin(q[1][0], q[2][0])),
                   mxx = fmax(q[0][0], fmax(q[1][0], q[2][0]));
            double mnz = fmin(q[0][1], fmin(q[1][1], q[2][1])),
                   mxz = fmax(q[0][1], fmax(q[1][1], q[2][1]));
            int i0 = (int)floor((mnx - GX0) / CELL), i1 = (int)ceil((mxx - GX0) / CELL);
            int j0 = (int)floor((mnz - GX0) / CELL), j1 = (int)ceil((mxz - GX0) / CELL);
            for (int j = j0 < 0 ? 0 : j0; j <= j1 && j < GRID; j++)
                for (int i = i0 < 0 ? 0 : i0; i <= i1 && i < GRID; i++) {
                    double px = GX0 + (i + 0.5) * CELL, pz = GX0 + (j + 0.5) * CELL;
                    double w0 = (q[1][0] - px) * (q[2][1] - pz) - (q[2][0] - px) * (q[1][1] - pz);
                    double w1 = (q[2][0] - px) * (q[0][1] - pz) - (q[0][0] - px) * (q[2][1] - pz);
                    double w2 = (q[0][0] - px) * (q[1][1] - pz) - (q[1][0] - px) * (q[0][1] - pz);
                    if ((w0 >= 0 && w1 >= 0 && w2 >= 0) || (w0 <= 0 && w1 <= 0 && w2 <= 0))
                        mask[j * GRID + i] = 1;
                }
        }
    }
}

/* The lamp nearest the bust; the ground point deepest inside the bust's shadow from it (away
 * from the feet, inside the lamp's inner cone, on the road); a camera from the side. Final
 * luminance there is lower with shadows on than off; the shadow debug view is never brighter
 * with shadows on, and shows some shadow in view. */
static void test_bust_shadow(void) {
    NC_REQUIRE(nspots >= 1);
    int li = 0;
    for (int i = 1; i < nspots; i++)
        if (spots[i].shadow &&
            dot3(spots[i].pos, spots[i].pos) < dot3(spots[li].pos, spots[li].pos))
            li = i;
    const spot *s = &spots[li];
    NC_REQUIRE(s->shadow);
    rn_scene sc;
    NC_REQUIRE(rn_scene_build(NC_SCENE_STREET, &sc) == RN_OK);
    uint8_t *mask = calloc(GRID * GRID, 1);
    int *dist = malloc(sizeof(int) * GRID * GRID);
    if (!mask || !dist) {
        free(mask), free(dist), rn_scene_free(&sc);
        NC_REQUIRE(false);
    }
    shadow_mask(&sc, s->pos, mask);
    rn_scene_free(&sc);
    /* chessboard distance to the nearest lit cell, two passes */
    for (int k = 0; k < GRID * GRID; k++) dist[k] = mask[k] ? GRID : 0;
    for (int j = 0; j < GRID; j++)
        for (int i = 0; i < GRID; i++) {
            int *d = &dist[j * GRID + i];
            if (!*d) continue;
            if (i == 0 || j == 0) *d = 1;
            else {
                int m = dist[j * GRID + i - 1];
                m = fmin(m, dist[(j - 1) * GRID + i]);
                m = fmin(m, dist[(j - 1) * GRID + i - 1]);
                if (i + 1 < GRID) m = fmin(m, dist[(j - 1) * GRID + i + 1]);
                *d = (int)fmin(*d, m + 1);
            }
        }
    int bi = -1, bj = -1, bd = 0;
    for (int j = GRID - 1; j >= 0; j--)
        for (int i = GRID - 1; i >= 0; i--) {
            int *d = &dist[j * GRID + i];
            if (!*d) continue;
            if (i == GRID - 1 || j == GRID - 1) *d = 1;
            else {
                int m = dist[j * GRID + i + 1];
                m = fmin(m, dist[(j + 1) * GRID + i]);
                m = fmin(m, dist[(j + 1) * GRID + i + 1]);
                if (i > 0) m = fmin(m, dist[(j + 1) * GRID + i - 1]);
                *d = (int)fmin(*d, m + 1);
            }
            double p[3] = {GX0 + (i + 0.5) * CELL, 0, GX0 + (j + 0.5) * CELL};
            /* away from the feet (the coat hides the ground there), on the road, in full light */
            if (sqrt(p[0] * p[0] + p[2] * p[2]) < 0.7 || fabs(p[2]) > 3.8 ||
                off_axis_deg(s, p) > s->inner_deg - 3)
                continue;
            if (*d > bd) bd = *d, bi = i, bj = j;
        }
    long cells = 0;
    for (int k = 0; k < GRID * GRID; k++) cells += mask[k];
    free(mask);
    free(dist);
    NC_REQUIRE(bi >= 0 && bd >= 4); /* at least 8 cm deep inside the shadow */
    double P[3] = {GX0 + (bi + 0.5) * CELL, 0, GX0 + (bj + 0.5) * CELL};
    /* camera from the side of the shadow, so the bust is not between it and the point */
    double out_dir[3] = {P[0], 0, P[2]};
    norm3(out_dir);
    double perp[3] = {-out_dir[2], 0, out_dir[0]};
    double cam[3] = {P[0] + 3.2 * perp[0], 2.8, P[2] + 3.2 * perp[2]};
    printf("shadow test: lamp %d at (%.2f, %.2f, %.2f); bust shadow %.2f m^2; deepest point (%.2f, "
           "0, %.2f), %d cm in; camera "
           "(%.2f, %.2f, %.2f)\n",
           li, s->pos[0], s->pos[1], s->pos[2], cells * CELL * CELL, P[0], P[2], bd * 2, cam[0],
           cam[1], cam[2]);
    char q[512];
    snprintf(
        q, sizeof q,
        "preset=closeup&width=320&height=180&fov=60&cam_pos=%.3f,%.3f,%.3f&cam_target=%.3f,0,%.3f",
        cam[0], cam[1], cam[2], P[0], P[2]);
    rn_frame on, off, son, soff;
    NC_REQUIRE(rt_render_q(&on, NULL, "%s", q));
    if (!rt_render_q(&off, NULL, "%s&effects=-shadows", q)) {
        rn_frame_release(&on);
        return;
    }
    double x, y;
    NC_CHECK(rt_project(&on, P, &x, &y, NULL));
    NC_CHECKF(fabs(x - 160) < 1 && fabs(y - 90) < 1, "target projects to (%.1f, %.1f)", x, y);
    /* a patch well inside the shadow: its radius on screen stays inside the computed depth */
    double lon = rt_patch_lum(&on, (int)x, (int)y, 2), loff = rt_patch_lum(&off, (int)x, (int)y, 2);
    printf("  luminance at the shadowed point: shadows on %.4f, off %.4f (ratio %.2f)\n", lon, loff,
           lon / loff);
    NC_CHECKF(lon < 0.85 * loff, "shadowed point not darker with shadows on: %.4f vs %.4f", lon,
              loff);
    if (!nc_test_cur_fail_) {
        nc_png_save(RT_OUT_DIR "/shadow_on.png", on.rgba8, on.width, on.height);
        nc_png_save(RT_OUT_DIR "/shadow_off.png", off.rgba8, off.width, off.height);
    }
    /* shadow debug view: lit fraction (sum over shadowed lamps, clamped to 1) */
    if (rt_render_q(&son, NULL, "%s&view=shadow", q)) {
        if (rt_render_q(&soff, NULL, "%s&view=shadow&effects=-shadows", q)) {
            double von = rt_patch_lum(&son, (int)x, (int)y, 2),
                   voff = rt_patch_lum(&soff, (int)x, (int)y, 2);
            /* the view darkens where shadowed and never brightens anywhere */
            nc_img_diff d = nc_image_compare(son.rgba8, soff.rgba8, son.width, son.height, 16);
            long brighter = 0;
            for (size_t k = 0; k < (size_t)son.width * son.height; k++)
                brighter += son.rgba8[k * 4] > soff.rgba8[k * 4] + 2;
            printf("  shadow view at the point: on %.3f, off %.3f; %.1f%% of pixels differ, %ld "
                   "brighter with shadows\n",
                   von, voff, 100 * d.fail_fraction, brighter);
            NC_CHECKF(von < 0.8 * voff,
                      "the bust's shadow does not show in view=shadow: %.3f on vs %.3f off", von,
                      voff);
            NC_CHECKF(brighter == 0, "%ld pixels brighter in view=shadow with shadows on",
                      brighter);
            rn_frame_release(&soff);
        }
        rn_frame_release(&son);
    }
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* Tiled light culling is conservative: with every light kept in every tile the frame is the
 * same to the bit in linear HDR, on every preset, at 1x and 4x (each sample's depth counts). A
 * light the cull drops where it reaches a surface would show as a missing pool of light. */
static void test_cull_keeps_every_reaching_light(void) {
    static const char *const presets[] = {"street", "closeup", "puddle", "overview"};
    for (int i = 0; i < 4; i++)
        for (int msaa = 0; msaa < 2; msaa++) {
            rn_frame a, b;
            const char *q = "preset=%s&width=320&height=180&effects=-dof%s&format=exr&layers=rgba";
            NC_REQUIRE(rt_render_q(&a, NULL, q, presets[i], msaa ? "" : ",-msaa"));
            rn_renderer_set_light_cull(rt_r, false);
            bool ok = rt_render_q(&b, NULL, q, presets[i], msaa ? "" : ",-msaa");
            rn_renderer_set_light_cull(rt_r, true);
            NC_REQUIRE(ok);
            long differ = 0;
            for (size_t k = 0; k < (size_t)a.width * a.height * 4; k++)
                differ += a.hdr[k] != b.hdr[k];
            NC_CHECKF(differ == 0, "%s msaa=%d: %ld HDR values differ with light culling off",
                      presets[i], msaa, differ);
            rn_frame_release(&a);
            rn_frame_release(&b);
        }
}

/* Every implemented effect changes the frame when switched off; every other one is accepted
 * and ignored (identical bytes). */
static void test_toggles(void) {
    uint32_t impl = rn_renderer_effects_implemented(rt_r);
    NC_CHECK((impl & ~NC_FX_ALL) == 0);
    NC_CHECKF((impl & NC_FX_BIT(NC_FX_SHADOWS)) && (impl & NC_FX_BIT(NC_FX_TONEMAP)),
              "implemented mask 0x%x", impl);
    const char *base = "preset=puddle&width=160&height=90";
    rn_frame all;
    NC_REQUIRE(rt_render_q(&all, NULL, "%s", base));
    /* depth of field needs a frame with a focus pull to show at 160x90: the closeup, wide open */
    const char *dof_base = "preset=closeup&width=160&height=90&fstop=1.4";
    rn_frame dof_all;
    NC_REQUIRE(rt_render_q(&dof_all, NULL, "%s", dof_base));
    /* reflection shadows need a reflection that something static hides: the mirror scene's
     * quad behind its wall (the street has few), seen in billboard reflections (the planar
     * reflection takes the ground over where it is on, and is exact without shadows) */
    const char *rs_base = "scene=mirror&preset=street&width=160&height=90&effects=-planar_"
                          "reflections";
    rn_frame rs_all;
    NC_REQUIRE(rt_render_q(&rs_all, NULL, "%s", rs_base));
    for (int e = 0; e < NC_FX_COUNT; e++) {
        rn_frame f;
        bool dof = e == NC_FX_DOF, rs = e == NC_FX_REFLECTION_SHADOWS;
        if (!rt_render_q(&f, NULL, rs ? "%s,-%s" : "%s&effects=-%s",
                         dof  ? dof_base
                         : rs ? rs_base
                              : base,
                         nc_effect_names[e]))
            continue;
        const rn_frame *ref = dof ? &dof_all : rs ? &rs_all : &all;
        nc_img_diff d = nc_image_compare(ref->rgba8, f.rgba8, f.width, f.height, 2);
        bool on = impl & NC_FX_BIT(e);
        printf("  -%-22s %s: %5.1f%% of pixels changed (max %d)\n", nc_effect_names[e],
               on ? "implemented" : "ignored    ", 100 * d.fail_fraction, d.max_diff);
        if (on)
            NC_CHECKF(d.fail_fraction > 0.002, "switching off %s changes only %.2f%% of pixels",
                      nc_effect_names[e], 100 * d.fail_fraction);
        else
            NC_CHECKF(rt_same_rgba(ref, &f), "%s is not implemented but changes the frame",
                      nc_effect_names[e]);
        rn_frame_release(&f);
    }
    rn_frame_release(&dof_all);
    rn_frame_release(&rs_all);
    /* effects=none is a valid request too */
    rn_frame none;
    if (rt_render_q(&none, NULL, "%s&effects=none", base)) {
        NC_CHECK(!rt_same_rgba(&all, &none));
        rn_frame_release(&none);
    }
    rn_frame_release(&all);
}

/* Debug views: distinct images with their promised meaning; unimplemented ones refuse cleanly. */
static void test_views(void) {
    const char *base = "preset=closeup&width=160&height=90";
    rn_frame v[NC_VIEW_COUNT];
    memset(v, 0, sizeof v);
    const nc_view required[] = {NC_VIEW_FINAL, NC_VIEW_ALBEDO, NC_VIEW_NORMAL, NC_VIEW_DEPTH,
                                NC_VIEW_SHADOW};
    for (int i = 0; i < NC_VIEW_COUNT; i++) {
        nc_frame_params p;
        if (!rt_params(&p, "%s&view=%s", base, nc_view_names[i])) continue;
        rn_status st = rn_render(rt_r, &p, &v[i]);
        bool req = false;
        for (size_t k = 0; k < sizeof required / sizeof *required; k++)
            req |= required[k] == (nc_view)i;
        printf("  view=%-12s %s\n", nc_view_names[i], rn_status_str(st));
        if (req) {
            NC_CHECKF(st == RN_OK && v[i].rgba8, "view=%s: %s", nc_view_names[i],
                      rn_status_str(st));
        } else {
            NC_CHECKF(st == RN_OK || st == RN_ERR_UNSUPPORTED, "view=%s: %s", nc_view_names[i],
                      rn_status_str(st));
            if (st != RN_OK) NC_CHECK(v[i].rgba8 == NULL && v[i].width == 0);
        }
    }
    for (int i = 0; i < NC_VIEW_COUNT; i++)
        for (int j = i + 1; j < NC_VIEW_COUNT; j++) {
            if (!v[i].rgba8 || !v[j].rgba8) continue;
            nc_img_diff d = nc_image_compare(v[i].rgba8, v[j].rgba8, 160, 90, 16);
            NC_CHECKF(d.fail_fraction > 0.2, "view=%s and view=%s look alike (%.1f%% differ)",
                      nc_view_names[i], nc_view_names[j], 100 * d.fail_fraction);
        }
    /* depth: the face (centre) is nearer, hence brighter, than the wall behind (top corners) */
    if (v[NC_VIEW_DEPTH].rgba8) {
        double face = rt_patch_lum(&v[NC_VIEW_DEPTH], 80, 40, 2);
        double wall = fmax(rt_patch_lum(&v[NC_VIEW_DEPTH], 4, 4, 2),
                           rt_patch_lum(&v[NC_VIEW_DEPTH], 155, 4, 2));
        NC_CHECKF(face > wall, "depth view: face %.3f, wall %.3f", face, wall);
    }
    /* normal: n*0.5+0.5, so the wall facing the camera (+z) is blue-dominant at the top corners */
    if (v[NC_VIEW_NORMAL].rgba8) {
        const uint8_t *px = v[NC_VIEW_NORMAL].rgba8 + (4 * 160 + 4) * 4;
        NC_CHECKF(px[2] > 200 && px[0] > 60 && px[0] < 200 && px[1] > 60 && px[1] < 200,
                  "wall normal rgb %d %d %d", px[0], px[1], px[2]);
    }
    /* albedo and normal views do not depend on exposure or tonemapping */
    for (int k = 0; k < 2; k++) {
        nc_view vv = k ? NC_VIEW_NORMAL : NC_VIEW_ALBEDO;
        rn_frame e;
        if (v[vv].rgba8 && rt_render_q(&e, NULL, "%s&view=%s&ev100=-3&effects=-tonemap", base,
                                       nc_view_names[vv])) {
            NC_CHECKF(rt_same_rgba(&v[vv], &e), "view=%s depends on exposure", nc_view_names[vv]);
            rn_frame_release(&e);
        }
    }
    for (int i = 0; i < NC_VIEW_COUNT; i++) rn_frame_release(&v[i]);
}

static bool has_pass(const rn_frame *f, const char *name) {
    for (int i = 0; i < f->pass_count; i++)
        if (!strcmp(f->passes[i].name, name)) return true;
    return false;
}

/* Render q on a renderer of its own, created for it: a frame with no shadow cache behind it
 * (frames own their pixels; the renderer may go). */
static bool render_uncached(const char *q, rn_frame *f) {
    rn_renderer_desc d = {.validate = true, .log = rt_log};
    rn_renderer *fresh = NULL, *keep = rt_r;
    memset(f, 0, sizeof *f);
    rn_status st = rn_renderer_create(&d, &fresh);
    NC_CHECKF(st == RN_OK, "rn_renderer_create: %s", rn_status_str(st));
    if (st != RN_OK) return false;
    rt_r = fresh;
    bool ok = rt_render_q(f, NULL, "%s", q);
    rt_r = keep;
    NC_CHECK(rn_renderer_validation_errors(fresh) == 0);
    rn_renderer_destroy(fresh);
    return ok;
}

/* Shadow maps are kept across frames: a frame whose shadowed lights are the cached ones renders
 * no shadow pass and equals the frame that rendered them, bit for bit; other lights (another
 * view of the street) render theirs, and going back renders the first ones again, identically.
 * Two views along the street follow: the first reaches the lamps closeup reaches (it keeps their
 * maps), the second as many lamps but not the same ones (those behind each camera are out of
 * range), so it renders its own; each equals its frame from a renderer with no cache. Between
 * the two, the second view's lights in a frame that reads no shadow map (view=edges: the graph
 * culls the shadow pass): its maps are not rendered, so the cache must not claim them. */
static void test_shadow_cache(void) {
    const char *a = "preset=closeup&width=160&height=90&effects=-dof",
               *b = "preset=overview&width=160&height=90",
               *c = "cam_pos=4,1.7,0.5&cam_target=-10,1.2,0&width=160&height=90&effects=-dof",
               *e = "cam_pos=9,1.7,0.5&cam_target=25,1.2,0&width=160&height=90&effects=-dof";
    rn_frame f0, f1, g, f2, fc, fcoc, fe, solo_c, solo_e;
    rn_renderer_desc d = {.validate = true, .log = rt_log};
    rn_renderer *fresh = NULL;
    NC_REQUIRE(rn_renderer_create(&d, &fresh) == RN_OK); /* a cache of its own, empty */
    rn_renderer *keep = rt_r;
    rt_r = fresh;
    bool ok = rt_render_q(&f0, NULL, "%s", a) && rt_render_q(&f1, NULL, "%s", a) &&
              rt_render_q(&g, NULL, "%s", b) && rt_render_q(&f2, NULL, "%s", a) &&
              rt_render_q(&fc, NULL, "%s", c) && rt_render_q(&fcoc, NULL, "%s&view=edges", e) &&
              rt_render_q(&fe, NULL, "%s", e);
    rt_r = keep;
    NC_REQUIRE(ok);
    NC_REQUIRE(render_uncached(c, &solo_c) && render_uncached(e, &solo_e));
    printf("  shadow pass: first frame %d, same lights %d, other view %d, back %d, "
           "street views %d %d\n",
           has_pass(&f0, "shadow"), has_pass(&f1, "shadow"), has_pass(&g, "shadow"),
           has_pass(&f2, "shadow"), has_pass(&fc, "shadow"), has_pass(&fe, "shadow"));
    NC_CHECK(has_pass(&f0, "shadow"));
    NC_CHECK(!has_pass(&f1, "shadow"));
    NC_CHECK(rt_same_rgba(&f0, &f1));
    NC_CHECK(rt_same_rgba(&f0, &f2));
    NC_CHECK(has_pass(&g, "shadow") && !has_pass(&fc, "shadow") && has_pass(&fe, "shadow"));
    NC_CHECKF(!has_pass(&fcoc, "shadow"), "view=edges reads no shadow map: its pass is culled");
    NC_CHECKF(rt_same_rgba(&fc, &solo_c), "%s after %s differs from its uncached frame (%ld px)", c,
              a, rt_count_diff_pixels(fc.rgba8, solo_c.rgba8, fc.width, fc.height, 0));
    NC_CHECKF(rt_same_rgba(&fe, &solo_e), "%s after %s differs from its uncached frame (%ld px)", e,
              c, rt_count_diff_pixels(fe.rgba8, solo_e.rgba8, fe.width, fe.height, 0));
    rn_frame *all[] = {&f0, &f1, &g, &f2, &fc, &fcoc, &fe, &solo_c, &solo_e};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) rn_frame_release(all[i]);
    NC_CHECK(rn_renderer_validation_errors(fresh) == 0);
    rn_renderer_destroy(fresh);
}

int main(void) {
    rt_begin();
    RT_RUN(test_shadow_cache);
    RT_RUN(test_scene_lights);
    RT_RUN(test_cone);
    RT_RUN(test_bust_shadow);
    RT_RUN(test_toggles);
    RT_RUN(test_cull_keeps_every_reaching_light);
    RT_RUN(test_views);
    return rt_end();
}
