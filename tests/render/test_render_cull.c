/* test_render_cull.c — CPU culling of the G-buffer's and the shadow maps' geometry is real and
 * never drops what reaches a pixel: every preset (4x MSAA + DoF, the default frame) rendered with
 * culling on and off (rn_renderer_set_mesh_cull) gives the same image within the goldens'
 * tolerance while the renderer's counters show fewer triangles drawn; a view looking down the
 * east half of the street draws far fewer meshes than the whole street; the bust seen from the
 * front leaves its back clusters out; each shadow view draws only the casters in its frustum, and
 * the shadows seen (view=shadow) stay the same. */
#include "rt_common.h"

#define W 320
#define H 180
#define TOL 8         /* per channel, of 255: the goldens' (test_render_presets.c) */
#define MAX_FAIL 0.01 /* fraction of pixels allowed beyond it */
/* The shadow view's: the shadow maps' culling is exact (only whole clusters wholly outside a
 * light's frustum are left out) and shadows cover little of a night street (dropping every
 * caster changes 0.2-0.9% of its pixels), so allow only a handful. */
#define SHADOW_MAX_FAIL 0.0005

/* The frame of query q with culling on and off (shadow maps rendered afresh for both, so their
 * triangles are counted), compared: returns false when either failed to render. */
static bool both(const char *q, rn_frame *on, rn_frame *off) {
    nc_frame_params p;
    rn_renderer_drop_caches(rt_r, false);
    rn_renderer_set_mesh_cull(rt_r, true);
    if (!rt_render_q(on, &p, "%s", q)) return false;
    rn_renderer_drop_caches(rt_r, false);
    rn_renderer_set_mesh_cull(rt_r, false);
    bool ok = rt_render_q(off, &p, "%s", q);
    rn_renderer_set_mesh_cull(rt_r, true);
    if (!ok) rn_frame_release(on);
    return ok;
}

/* Culled and unculled frames differ in at most max_fail of their pixels beyond TOL. */
static void same_image(const rn_frame *a, const rn_frame *b, const char *what, double max_fail) {
    nc_img_diff d = nc_image_compare(a->rgba8, b->rgba8, a->width, a->height, TOL);
    printf("%-10s culled vs unculled: max channel diff %d, %.3f%% beyond %d\n", what, d.max_diff,
           100.0 * d.fail_fraction, TOL);
    NC_CHECKF(d.fail_fraction <= max_fail, "%s: %.3f%% of pixels differ by more than %d", what,
              100.0 * d.fail_fraction, TOL);
}

/* Every preset: same picture, fewer (never more) triangles in the G-buffer and the shadows. */
static void test_presets_unchanged(void) {
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        char q[128];
        snprintf(q, sizeof q, "preset=%s&width=%d&height=%d", nc_preset_names[i], W, H);
        rn_frame on, off;
        if (!both(q, &on, &off)) continue;
        printf("%-10s G-buffer meshes %u / %u, draws %u / %u, triangles %llu / %llu; shadow "
               "triangles %llu / %llu (culled / unculled)\n",
               nc_preset_names[i], on.gbuffer_meshes, off.gbuffer_meshes, on.gbuffer_draws,
               off.gbuffer_draws, (unsigned long long)on.gbuffer_triangles,
               (unsigned long long)off.gbuffer_triangles, (unsigned long long)on.shadow_triangles,
               (unsigned long long)off.shadow_triangles);
        same_image(&on, &off, nc_preset_names[i], MAX_FAIL);
        NC_CHECKF(off.gbuffer_triangles > 0 && on.gbuffer_triangles < off.gbuffer_triangles,
                  "%s: culling drew %llu of %llu G-buffer triangles", nc_preset_names[i],
                  (unsigned long long)on.gbuffer_triangles,
                  (unsigned long long)off.gbuffer_triangles);
        NC_CHECKF(on.gbuffer_meshes <= off.gbuffer_meshes, "%s: %u meshes culled, %u not",
                  nc_preset_names[i], on.gbuffer_meshes, off.gbuffer_meshes);
        NC_CHECKF(off.shadow_triangles > 0 && on.shadow_triangles < off.shadow_triangles,
                  "%s: shadow triangles %llu culled, %llu not", nc_preset_names[i],
                  (unsigned long long)on.shadow_triangles,
                  (unsigned long long)off.shadow_triangles);
        rn_frame_release(&on);
        rn_frame_release(&off);
        /* the shadowed fraction of every lamp on screen: the shadow maps' casters */
        snprintf(q, sizeof q, "preset=%s&width=%d&height=%d&view=shadow", nc_preset_names[i], W, H);
        if (!both(q, &on, &off)) continue;
        char what[32];
        snprintf(what, sizeof what, "%s shadow", nc_preset_names[i]);
        same_image(&on, &off, what, SHADOW_MAX_FAIL);
        rn_frame_release(&on);
        rn_frame_release(&off);
    }
}

/* Standing at the bust and looking east along the street: the west half (buildings, lamps,
 * the bust behind the eye) is outside the frustum. */
static void test_half_street_culled(void) {
    rn_frame on, off;
    if (!both("preset=street&cam_pos=0.5,1.7,0.5&cam_target=20,2,0.5&fov=50&width=320&height=180",
              &on, &off))
        return;
    printf("east view: G-buffer meshes %u of %u, triangles %llu of %llu\n", on.gbuffer_meshes,
           off.gbuffer_meshes, (unsigned long long)on.gbuffer_triangles,
           (unsigned long long)off.gbuffer_triangles);
    same_image(&on, &off, "east view", MAX_FAIL);
    NC_CHECKF(on.gbuffer_meshes * 10 < off.gbuffer_meshes * 7,
              "looking east: %u of %u meshes drawn", on.gbuffer_meshes, off.gbuffer_meshes);
    NC_CHECKF(on.gbuffer_triangles * 10 < off.gbuffer_triangles,
              "looking east: %llu of %llu triangles drawn (the bust is behind the eye)",
              (unsigned long long)on.gbuffer_triangles, (unsigned long long)off.gbuffer_triangles);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* The close-up sees the bust from the front: its clusters facing away are left out, so well
 * under the unculled triangles are drawn even though every mesh is in view. */
static void test_back_faces_culled(void) {
    rn_frame on, off;
    if (!both("preset=closeup&width=320&height=180", &on, &off)) return;
    same_image(&on, &off, "closeup", MAX_FAIL);
    NC_CHECKF(on.gbuffer_triangles * 10 < off.gbuffer_triangles * 8,
              "close-up: %llu of %llu triangles drawn", (unsigned long long)on.gbuffer_triangles,
              (unsigned long long)off.gbuffer_triangles);
    NC_CHECKF(on.gbuffer_draws >= on.gbuffer_meshes, "%u draws for %u meshes", on.gbuffer_draws,
              on.gbuffer_meshes);
    rn_frame_release(&on);
    rn_frame_release(&off);
}

/* The G-buffer shades little more than the street's visible surfaces: between two buildings of a
 * row the side walls below the lower roof are not built (hidden, yet every fragment of them would
 * be shaded at 4x on llvmpipe). Fragment-shader invocations per pixel of the street preset,
 * where facades at grazing angles show those walls the most (lavapipe, which counts whole 4x4
 * blocks: 3.56 with them trimmed, 4.26 drawn whole, at 320x180; a GPU counts fewer). */
static void test_hidden_side_walls_not_drawn(void) {
    rn_frame f;
    nc_frame_params p;
    if (!rt_render_q(&f, &p, "preset=street&width=%d&height=%d", W, H)) return;
    double per_px = (double)f.gbuffer_invocations / ((double)W * H);
    printf("street: G-buffer fragment-shader invocations %llu, %.2f per pixel\n",
           (unsigned long long)f.gbuffer_invocations, per_px);
    if (f.gbuffer_invocations) /* 0: no pipeline-statistics queries on this device */
        NC_CHECKF(per_px < 3.9, "street: %.2f G-buffer fragments shaded per pixel", per_px);
    rn_frame_release(&f);
}

int main(void) {
    rt_begin();
    RT_RUN(test_presets_unchanged);
    RT_RUN(test_half_street_culled);
    RT_RUN(test_back_faces_culled);
    RT_RUN(test_hidden_side_walls_not_drawn);
    return rt_end();
}
