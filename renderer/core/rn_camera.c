/* rn_camera.c — the camera of a frame from the request and the scene's presets: position,
 * target, field of view or thin-lens focal length (36x24 mm sensor), focus, exposure; the
 * circle of confusion; frustum culling of boxes. */
#include <math.h>

#include "rn_internal.h"
#include "rn_pass_util.h"

void rn_camera_setup(rn_camera *cam, const rn_scene *scene, const nc_frame_params *p, uint32_t w,
                     uint32_t h) {
    const rn_camera_preset *pr =
        &scene->presets[p->preset < (nc_preset)scene->preset_count ? p->preset : 0];
    rn_vec3 ppos = rn_v3(pr->pos[0], pr->pos[1], pr->pos[2]);
    rn_vec3 ptgt = rn_v3(pr->target[0], pr->target[1], pr->target[2]);
    cam->pos = p->has_cam_pos
                   ? rn_v3((float)p->cam_pos[0], (float)p->cam_pos[1], (float)p->cam_pos[2])
                   : ppos;
    cam->target = p->has_cam_target ? rn_v3((float)p->cam_target[0], (float)p->cam_target[1],
                                            (float)p->cam_target[2])
                                    : ptgt;
    if (rn_v3_len(rn_v3_sub(cam->target, cam->pos)) < 1e-5f) {
        /* only one of position/target was overridden and they coincide: keep the preset's
         * viewing direction */
        rn_vec3 fwd = rn_v3_norm(rn_v3_sub(ptgt, ppos));
        cam->target = rn_v3_add(cam->pos, fwd);
    }
    cam->up = rn_v3(0, 1, 0);
    float half_h_mm = (float)(API_SENSOR_H_MM * 0.5);
    if (p->has_focal_length) {
        cam->focal_mm = (float)p->focal_length_mm;
        cam->fov_deg = 2.f * atanf(half_h_mm / cam->focal_mm) * 180.f / (float)M_PI;
    } else {
        cam->fov_deg = p->has_fov ? (float)p->fov_deg : pr->fov_deg;
        cam->focal_mm = half_h_mm / tanf(cam->fov_deg * (float)M_PI / 360.f);
    }
    cam->focus_m = p->has_focus ? (float)p->focus_m : pr->focus_m;
    cam->fstop = (float)p->fstop;
    cam->ev100_auto = p->ev100_auto;
    cam->ev100 = p->has_ev100 ? (float)p->ev100 : pr->ev100;
    cam->aspect = (float)w / (float)h;
    cam->near = 0.02f;
    cam->view = rn_m4_look_at(cam->pos, cam->target, cam->up);
    cam->proj = rn_m4_perspective_rz(cam->fov_deg * (float)M_PI / 180.f, cam->aspect, cam->near);
    cam->view_proj = rn_m4_mul(cam->proj, cam->view);
    cam->inv_view_proj = rn_m4_inverse(cam->view_proj);
}

float rn_camera_coc_px(const rn_camera *cam, float depth_m, uint32_t image_h) {
    if (!(depth_m > 0.f) || !isfinite(depth_m)) depth_m = 1e9f;
    double f = cam->focal_mm;         /* mm */
    double S = cam->focus_m * 1000.0; /* mm */
    double d = depth_m * 1000.0;
    if (S <= f) S = f * 1.0001;
    double c_mm = f * f / (cam->fstop * (S - f)) * fabs(d - S) / d;
    double px = c_mm * image_h / API_SENSOR_H_MM;
    return (float)(d >= S ? px : -px);
}

bool rn_aabb_outside(const rn_mat4 *vp, const float mn[3], const float mx[3], bool test_far) {
    int out[6] = {0};
    for (int i = 0; i < 8; i++) {
        rn_vec3 c = rn_v3(i & 1 ? mx[0] : mn[0], i & 2 ? mx[1] : mn[1], i & 4 ? mx[2] : mn[2]);
        float v[4];
        rn_m4_mul_point(vp, c, v);
        out[0] += v[0] > v[3];
        out[1] += v[0] < -v[3];
        out[2] += v[1] > v[3];
        out[3] += v[1] < -v[3];
        out[4] += v[3] <= 0.f;
        out[5] += test_far && v[2] > v[3];
    }
    for (int k = 0; k < 6; k++)
        if (out[k] == 8) return true;
    return false;
}
