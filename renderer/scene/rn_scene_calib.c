/* rn_scene_calib.c — the calibration scene of API.md: black, no lights, five tiny unlit
 * emitters at known positions so lens and image tests have exact answers. */
#include <stdio.h>
#include <string.h>

#include "rn_scene_int.h"

void rn_calib_sphere_pos(int i, float out[3]) {
    static const float d[RN_CALIB_SPHERES] = {1, 2, 4, 8, 16};
    static const float k[RN_CALIB_SPHERES] = {0.2f, 0.1f, 0.0f, -0.1f, -0.2f};
    rn_v3set(out, -0.5f * d[i] * k[i], 0.0f, -d[i]);
}

void rn_scene_calibration(rn_sb *b) {
    rn_scene *s = b->s;
    rn_material m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "calib_emitter");
    m.flags = RN_MAT_UNLIT | RN_MAT_EMISSIVE;
    rn_v3set(m.emissive, RN_CALIB_RADIANCE, RN_CALIB_RADIANCE, RN_CALIB_RADIANCE);
    m.spec_power = 1.0f;
    m.uv_scale = 1.0f;
    m.albedo_tex = m.normal_tex = m.emissive_tex = RN_TEX_NONE;
    uint32_t mi = rn_sb_material(b, &m);
    for (int i = 0; i < RN_CALIB_SPHERES; i++) {
        float c[3];
        char name[32];
        rn_calib_sphere_pos(i, c);
        rn_sb_mesh_begin(b);
        rn_geom_icosphere(b, c, RN_CALIB_RADIUS_M, 4);
        snprintf(name, sizeof name, "calib_sphere_%d", i);
        rn_sb_mesh_end(b, name, mi, false);
    }
    /* one layer in each texture array so the renderer never has to create an empty array */
    uint8_t *px;
    if (rn_sb_texture(b, "black", true, &px) >= 0)
        memset(px, 0, (size_t)s->tex_size * s->tex_size * 4);
    if (rn_sb_texture(b, "flat_normal", false, &px) >= 0)
        for (size_t i = 0; i < (size_t)s->tex_size * s->tex_size; i++) {
            px[i * 4 + 0] = 128;
            px[i * 4 + 1] = 128;
            px[i * 4 + 2] = 128;
            px[i * 4 + 3] = 0;
        }
    static const char *const names[NC_PRESET_COUNT] = {"closeup", "street", "puddle", "overview"};
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        rn_camera_preset *p = &s->presets[i];
        memset(p, 0, sizeof *p);
        snprintf(p->name, sizeof p->name, "%s", names[i]);
        rn_v3set(p->target, 0, 0, -1);
        p->fov_deg = 40.0f;
        p->focus_m = 4.0f;
        p->ev100 = 9.0f;
    }
    s->preset_count = NC_PRESET_COUNT;
    s->has_sky = false;
}
