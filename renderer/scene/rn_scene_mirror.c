/* rn_scene_mirror.c — the reflection test scene (`scene=mirror`): a mirror-flat ground (black
 * albedo, F0 1, the highest specular power: roughness 0) under a black sky, three emissive quads
 * standing on it at known places, a wall in front of the left one, and two point lights. Its
 * reflections have exact answers: a quad's reflection in the ground is its mirror image about
 * y = 0, seen through the same camera.
 *  - The wall stands just in front of the left quad, taller than it. It hides that quad, and
 *    every ray reflected toward it from the ground in front of the wall (where the middle and
 *    right quads' reflections lie), so that quad's reflection must be black where light would
 *    otherwise leak through the wall: a reflection-shadow test compares the left and middle
 *    quads' reflections in one frame.
 *  - The lights light nothing but the ground's specular (and the wall): the first is within its
 *    range of the ground, the second too high for its range to reach it, so only its
 *    reflection (the wet street's, which the range does not bound) can show there.
 *  - The ground is a wet material with no wetness: the wet model leaves it as it is but marks
 *    it wet, so its highlights take the lengthy point-light specular.
 * The quads are unlit emitters. rn_mirror_layout gives the positions to tests. */
#include <stdio.h>
#include <string.h>

#include "rn_scene_int.h"

void rn_mirror_layout(rn_mirror_geom *g) {
    memset(g, 0, sizeof *g);
    /* quads: centre x, bottom y, z, half width, height; left one behind the wall */
    static const float q[RN_MIRROR_QUADS][5] = {
        {-1.6f, 0.4f, -8.0f, 0.5f, 1.0f},
        {0.0f, 0.4f, -8.0f, 0.5f, 1.0f},
        {1.6f, 0.4f, -8.0f, 0.5f, 1.0f},
    };
    static const float rgb[RN_MIRROR_QUADS][3] = {
        {1.0f, 0.25f, 0.1f}, {0.2f, 1.0f, 0.3f}, {0.2f, 0.4f, 1.0f}};
    for (int i = 0; i < RN_MIRROR_QUADS; i++) {
        g->quad_lo[i][0] = q[i][0] - q[i][3];
        g->quad_lo[i][1] = q[i][1];
        g->quad_lo[i][2] = q[i][2];
        g->quad_hi[i][0] = q[i][0] + q[i][3];
        g->quad_hi[i][1] = q[i][1] + q[i][4];
        g->quad_hi[i][2] = q[i][2];
        for (int c = 0; c < 3; c++) g->quad_radiance[i][c] = RN_MIRROR_RADIANCE * rgb[i][c];
    }
    /* the wall: 1 m before the left quad and 0.4 m taller; the street preset's camera (2 m up
     * at z = 2) sees the quads reflected in the ground between z = -3.9 and -6.3, in front */
    rn_v3set(g->wall_lo, -2.3f, 0.0f, -7.2f);
    rn_v3set(g->wall_hi, -0.9f, 1.8f, -7.0f);
    rn_v3set(g->light_pos[0], 3.0f, 1.2f, -5.0f);
    g->light_range_m[0] = 6.0f;
    /* 2.1 m up with a 2 m range: the street preset sees its reflection 4.1 m from it, within its
     * wet reach (3 x 2 m), at about (-1, 0, -1.2) */
    rn_v3set(g->light_pos[1], -2.0f, 2.1f, -4.5f);
    g->light_range_m[1] = 2.0f;
}

static uint32_t material(rn_sb *b, const char *name, uint32_t flags, const float albedo[3],
                         float f0, float power, const float emissive[3]) {
    rn_material m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "%s", name);
    m.flags = flags;
    for (int c = 0; c < 3; c++) {
        m.albedo[c] = albedo[c];
        m.spec_color[c] = f0;
        m.emissive[c] = emissive ? emissive[c] : 0.0f;
    }
    m.spec_power = power;
    m.uv_scale = 1.0f;
    m.albedo_tex = m.normal_tex = m.emissive_tex = RN_TEX_NONE;
    return rn_sb_material(b, &m);
}

void rn_scene_mirror(rn_sb *b) {
    rn_scene *s = b->s;
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    const float black[3] = {0, 0, 0}, grey[3] = {0.3f, 0.3f, 0.3f};
    /* the ground: 40 x 40 m, facing +y (eu x ev) */
    uint32_t mg = material(b, "mirror_ground", RN_MAT_WET, black, 1.0f, 8192.0f, NULL);
    rn_sb_mesh_begin(b);
    const float o[3] = {-20.0f, 0.0f, 20.0f}, eu[3] = {40.0f, 0, 0}, ev[3] = {0, 0, -40.0f};
    rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, NULL);
    rn_sb_mesh_end(b, "mirror_ground", mg, false);
    for (int i = 0; i < RN_MIRROR_QUADS; i++) {
        char name[32];
        snprintf(name, sizeof name, "mirror_quad_%d", i);
        uint32_t mq = material(b, name, RN_MAT_UNLIT | RN_MAT_EMISSIVE, black, 0.0f, 1.0f,
                               g.quad_radiance[i]);
        rn_sb_mesh_begin(b);
        /* facing +z, toward the cameras */
        const float qo[3] = {g.quad_lo[i][0], g.quad_lo[i][1], g.quad_lo[i][2]};
        const float qu[3] = {g.quad_hi[i][0] - g.quad_lo[i][0], 0, 0};
        const float qv[3] = {0, g.quad_hi[i][1] - g.quad_lo[i][1], 0};
        rn_geom_quad(b, qo, qu, qv, 1, 1, 1.0f, NULL);
        rn_sb_mesh_end(b, name, mq, false);
    }
    uint32_t mw = material(b, "mirror_wall", 0, grey, 0.04f, 16.0f, NULL);
    rn_sb_mesh_begin(b);
    rn_geom_box(b, g.wall_lo, g.wall_hi, 1.0f, 0);
    rn_sb_mesh_end(b, "mirror_wall", mw, true);
    rn_sb_occluder_box(b, g.wall_lo, g.wall_hi); /* the reflection shadows' distance field */

    for (int i = 0; i < RN_MIRROR_LIGHTS; i++) {
        rn_light l;
        memset(&l, 0, sizeof l);
        l.type = RN_LIGHT_POINT;
        memcpy(l.pos, g.light_pos[i], sizeof l.pos);
        rn_v3set(l.color, 1.0f, 0.85f, 0.6f);
        l.intensity_cd = 200.0f;
        l.radius_m = 0.05f;
        l.range_m = g.light_range_m[i];
        rn_sb_light(b, &l);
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
    /* every preset looks down the ground at the quads from 2 m up; they differ in distance
     * and height so tests can pick a grazing or a steep view */
    static const char *const names[NC_PRESET_COUNT] = {"closeup", "street", "puddle", "overview"};
    static const float cam[NC_PRESET_COUNT][6] = {
        {0.0f, 1.2f, -2.0f, 0.0f, 0.6f, -8.0f}, /* closeup: nearer, lower */
        {0.0f, 2.0f, 2.0f, 0.0f, 0.3f, -8.0f},  /* street: the wall test's camera */
        {0.0f, 0.6f, 0.0f, 0.0f, 0.2f, -8.0f},  /* puddle: grazing */
        {0.0f, 6.0f, 4.0f, 0.0f, 0.0f, -7.0f},  /* overview: steep */
    };
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        rn_camera_preset *p = &s->presets[i];
        memset(p, 0, sizeof *p);
        snprintf(p->name, sizeof p->name, "%s", names[i]);
        rn_v3set(p->pos, cam[i][0], cam[i][1], cam[i][2]);
        rn_v3set(p->target, cam[i][3], cam[i][4], cam[i][5]);
        p->fov_deg = 50.0f;
        p->focus_m = 9.0f;
        p->ev100 = 7.0f;
    }
    s->preset_count = NC_PRESET_COUNT;
    s->has_sky = false;
}
