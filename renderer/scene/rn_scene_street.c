/* rn_scene_street.c — the wet night street of the demo scene: road (cobbles between asphalt
 * strips), kerbs, sidewalks, two rows of facades at z = +-7 with window recesses, ledges,
 * doors and shop fronts, a neon sign, street lamps (harsh shadow-casting spots), small glow
 * lights, the camera presets and the night sky. Everything is placed from a seeded hash. */
#include <stdio.h>
#include <string.h>

#include "rn_scene_int.h"

typedef struct street_mats {
    uint32_t cobble, asphalt, sidewalk, kerb, brick, plaster, trim, window, shop, door, neon,
        neon_board, lamp_metal, lamp_glass_warm, lamp_glass_white, lamp_flare_warm,
        lamp_flare_white;
} street_mats;

static rn_material mat(const char *name, uint32_t flags, float alb, float f0, float power) {
    rn_material m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "%s", name);
    m.flags = flags;
    rn_v3set(m.albedo, alb, alb, alb);
    rn_v3set(m.spec_color, f0, f0, f0);
    m.spec_power = power;
    m.uv_scale = 1.0f;
    m.albedo_tex = m.normal_tex = m.emissive_tex = RN_TEX_NONE;
    return m;
}

static void make_materials(rn_sb *b, const rn_tex_ids *t, street_mats *M) {
    rn_material m = mat("cobblestone", RN_MAT_WET, 1.0f, 0.04f, 80.0f);
    m.wetness = 0.6f;
    m.uv_scale = 1.0f / 1.76f; /* 16 stones per tile: ~11 cm cobbles */
    m.albedo_tex = t->cobble_alb;
    m.normal_tex = t->cobble_nrm;
    M->cobble = rn_sb_material(b, &m);
    m = mat("asphalt", RN_MAT_WET, 1.0f, 0.04f, 48.0f);
    m.wetness = 0.5f;
    m.uv_scale = 0.25f;
    m.albedo_tex = t->asphalt_alb;
    m.normal_tex = t->asphalt_nrm;
    M->asphalt = rn_sb_material(b, &m);
    m = mat("sidewalk", RN_MAT_WET, 1.1f, 0.04f, 48.0f);
    m.wetness = 0.4f;
    m.uv_scale = 1.0f / 4.4f; /* the cobble layer at 4 m tiles: ~27 cm paving setts */
    m.albedo_tex = t->cobble_alb;
    m.normal_tex = t->cobble_nrm;
    M->sidewalk = rn_sb_material(b, &m);
    m = mat("kerb", RN_MAT_WET, 0.75f, 0.04f, 64.0f);
    m.wetness = 0.5f;
    m.uv_scale = 0.5f;
    m.albedo_tex = t->plaster_alb;
    m.normal_tex = t->plaster_nrm;
    M->kerb = rn_sb_material(b, &m);
    m = mat("brick", 0, 1.0f, 0.03f, 16.0f);
    m.uv_scale = 1.0f / 0.9f;
    m.albedo_tex = t->brick_alb;
    m.normal_tex = t->brick_nrm;
    M->brick = rn_sb_material(b, &m);
    m = mat("plaster", 0, 1.0f, 0.03f, 12.0f);
    m.uv_scale = 0.5f;
    m.albedo_tex = t->plaster_alb;
    m.normal_tex = t->plaster_nrm;
    M->plaster = rn_sb_material(b, &m);
    m = mat("stone_trim", 0, 0.8f, 0.035f, 24.0f);
    m.uv_scale = 1.0f;
    m.albedo_tex = t->plaster_alb;
    m.normal_tex = t->plaster_nrm;
    M->trim = rn_sb_material(b, &m);
    m = mat("window", RN_MAT_EMISSIVE, 0.04f, 0.04f, 1024.0f);
    rn_v3set(m.emissive, 30.0f, 30.0f, 30.0f);
    m.emissive_tex = t->window_emi;
    M->window = rn_sb_material(b, &m);
    m = mat("shop_window", RN_MAT_EMISSIVE, 0.04f, 0.04f, 1024.0f);
    rn_v3set(m.emissive, 80.0f, 80.0f, 80.0f);
    m.emissive_tex = t->window_emi;
    M->shop = rn_sb_material(b, &m);
    m = mat("door", 0, 1.0f, 0.04f, 40.0f);
    rn_v3set(m.albedo, 0.9f, 0.55f, 0.35f);
    m.albedo_tex = t->metal_alb;
    m.normal_tex = t->metal_nrm;
    M->door = rn_sb_material(b, &m);
    m = mat("neon", RN_MAT_EMISSIVE, 0.02f, 0.04f, 256.0f);
    rn_v3set(m.emissive, 650.0f, 650.0f, 650.0f);
    m.emissive_tex = t->neon_emi;
    M->neon = rn_sb_material(b, &m);
    m = mat("neon_board", 0, 0.05f, 0.04f, 64.0f);
    M->neon_board = rn_sb_material(b, &m);
    m = mat("lamp_metal", 0, 1.0f, 0.06f, 90.0f);
    m.uv_scale = 1.0f;
    m.albedo_tex = t->metal_alb;
    m.normal_tex = t->metal_nrm;
    M->lamp_metal = rn_sb_material(b, &m);
    m = mat("lamp_glass_sodium", RN_MAT_EMISSIVE, 0.1f, 0.04f, 512.0f);
    rn_v3set(m.emissive, 24000.0f, 14400.0f, 6700.0f);
    M->lamp_glass_warm = rn_sb_material(b, &m);
    m = mat("lamp_glass_white", RN_MAT_EMISSIVE, 0.1f, 0.04f, 512.0f);
    rn_v3set(m.emissive, 24000.0f, 21600.0f, 18700.0f);
    M->lamp_glass_white = rn_sb_material(b, &m);
    /* the lamps' lens glow: composed after depth of field (the talk's shader-graph node), so it
     * stays sharp however far out of focus the lamp is; radiance at the sprite's centre */
    m = mat("lamp_flare_sodium", RN_MAT_EMISSIVE | RN_MAT_UNLIT | RN_MAT_AFTER_DOF, 0.0f, 0.0f,
            1.0f);
    rn_v3set(m.emissive, 300.0f, 180.0f, 84.0f);
    M->lamp_flare_warm = rn_sb_material(b, &m);
    m = mat("lamp_flare_white", RN_MAT_EMISSIVE | RN_MAT_UNLIT | RN_MAT_AFTER_DOF, 0.0f, 0.0f,
            1.0f);
    rn_v3set(m.emissive, 300.0f, 270.0f, 234.0f);
    M->lamp_flare_white = rn_sb_material(b, &m);
}

/* ---- ground ---- */
static void ground(rn_sb *b, const street_mats *M) {
    /* quads with normal +y: u along +x, v along -z */
    rn_sb_mesh_begin(b);
    rn_geom_quad(b, (float[3]){-40, 0, 2.5f}, (float[3]){80, 0, 0}, (float[3]){0, 0, -5.0f}, 80, 5,
                 1.0f, (float[2]){-40, -2.5f});
    rn_sb_mesh_end(b, "road_cobbles", M->cobble, true);
    rn_sb_mesh_begin(b);
    rn_geom_quad(b, (float[3]){-40, 0, 4.0f}, (float[3]){80, 0, 0}, (float[3]){0, 0, -1.5f}, 80, 2,
                 1.0f, (float[2]){-40, -4.0f});
    rn_geom_quad(b, (float[3]){-40, 0, -2.5f}, (float[3]){80, 0, 0}, (float[3]){0, 0, -1.5f}, 80, 2,
                 1.0f, (float[2]){-40, 2.5f});
    rn_sb_mesh_end(b, "road_asphalt", M->asphalt, true);
    rn_sb_mesh_begin(b);
    rn_geom_box(b, (float[3]){-40, 0, 4.0f}, (float[3]){40, 0.15f, 4.25f}, 1.0f,
                0x1 | 0x2 | 0x4 | 0x20);
    rn_geom_box(b, (float[3]){-40, 0, -4.25f}, (float[3]){40, 0.15f, -4.0f}, 1.0f,
                0x1 | 0x2 | 0x4 | 0x10);
    rn_sb_mesh_end(b, "kerbs", M->kerb, true);
    rn_sb_mesh_begin(b);
    rn_geom_quad(b, (float[3]){-40, 0.15f, 7.0f}, (float[3]){80, 0, 0}, (float[3]){0, 0, -2.75f},
                 40, 2, 1.0f, (float[2]){-40, -7.0f});
    rn_geom_quad(b, (float[3]){-40, 0.15f, -4.25f}, (float[3]){80, 0, 0}, (float[3]){0, 0, -2.75f},
                 40, 2, 1.0f, (float[2]){-40, 4.25f});
    rn_sb_mesh_end(b, "sidewalks", M->sidewalk, true);
}

/* ---- facades ---- */

/* A point on a facade: a along the facade (street-facing right), y up, d out of the wall. */
typedef struct facade {
    float zf, side; /* wall plane z; side = +1 for the wall at z=-7 (faces +z), -1 at z=+7 */
} facade;
static void fpt(const facade *f, float a, float y, float d, float o[3]) {
    rn_v3set(o, f->side * a, y, f->zf + f->side * d);
}
static void fvec(const facade *f, float a, float y, float d, float o[3]) {
    rn_v3set(o, f->side * a, y, f->side * d);
}
/* wall quad on the facade plane (depth d), world-anchored uvs */
static void fwall(rn_sb *b, const facade *f, float a0, float y0, float a1, float y1, float d) {
    if (a1 - a0 < 1e-4f || y1 - y0 < 1e-4f) return;
    float o[3], eu[3], ev[3];
    fpt(f, a0, y0, d, o);
    fvec(f, a1 - a0, 0, 0, eu);
    fvec(f, 0, y1 - y0, 0, ev);
    rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, (float[2]){a0, -y0});
}
/* an opening [a0,a1]x[y0,y1] recessed by `depth`: the four reveals (in the open mesh) */
static void reveals(rn_sb *b, const facade *f, float a0, float y0, float a1, float y1,
                    float depth) {
    float o[3], eu[3], ev[3];
    /* left reveal faces +a, right faces -a, top faces -y, sill faces +y */
    fpt(f, a0, y0, 0, o);
    fvec(f, 0, 0, -depth, eu);
    fvec(f, 0, y1 - y0, 0, ev);
    rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, (float[2]){a0, -y0});
    fpt(f, a1, y0, -depth, o);
    fvec(f, 0, 0, depth, eu);
    rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, (float[2]){a1, -y0});
    fpt(f, a0, y1, -depth, o);
    fvec(f, a1 - a0, 0, 0, eu);
    fvec(f, 0, 0, depth, ev);
    rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, (float[2]){a0, -y1});
    fpt(f, a0, y0, 0, o);
    fvec(f, 0, 0, -depth, ev);
    rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, (float[2]){a0, -y0});
}

typedef struct opening {
    float a0, a1, y0, y1, depth;
    int kind; /* 0 window, 1 shop window, 2 door */
} opening;

#define MAX_OPEN 16

static const float ground_h = 4.2f, floor_h = 3.2f;

/* Floors of a building asked to be about H tall, and the height of its roof. */
static int floors_of(float H) { return 1 + (int)((H - ground_h) / floor_h); }
static float top_of(float H) { return ground_h + (float)(floors_of(H) - 1) * floor_h + 0.6f; }

/* side0 / side1: the height from which the side wall at a0 / a1 shows. Between two buildings of
 * a row it is the lower roof: the part below lies against the neighbour, closed in by its front
 * wall and roof, never seen from the street or above it, yet a tiling rasteriser at 4x MSAA
 * shades every fragment of it (no early depth rejection there). 0 at the row's ends. */
static void building(rn_sb *b, const street_mats *M, const facade *f, float a0, float a1, float H,
                     uint32_t seed, int index, float side0, float side1) {
    int floors = floors_of(H);
    float Htop = top_of(H);
    uint32_t wall_mat = (rn_hash_u32(seed) & 1) ? M->brick : M->plaster;
    float w = a1 - a0;
    int cols = (int)(w / 2.7f);
    if (cols < 2) cols = 2;
    float pitch = w / (float)cols;
    char name[32];

    opening op[MAX_OPEN];
    /* wall + reveals */
    rn_sb_mesh_begin(b);
    for (int fl = 0; fl < floors; fl++) {
        float fy = fl == 0 ? 0.15f : ground_h + (float)(fl - 1) * floor_h;
        float ftop = fl == 0 ? ground_h : fy + floor_h;
        if (fl == floors - 1) ftop = Htop;
        int no = 0;
        for (int c = 0; c < cols && no < MAX_OPEN; c++) {
            float ca = a0 + pitch * ((float)c + 0.5f);
            opening o;
            uint32_t h = rn_hash3i(index, fl, c + (int)seed);
            if (fl == 0) {
                bool door = (c == (int)(rn_hash_u32(seed * 3u) % (uint32_t)cols));
                if (door) o = (opening){ca - 0.6f, ca + 0.6f, 0.15f, 2.55f, 0.35f, 2};
                else if (rn_hash01(h) < 0.6f)
                    o = (opening){
                        ca - pitch * 0.5f + 0.3f, ca + pitch * 0.5f - 0.3f, 0.65f, 2.35f, 0.22f, 1};
                else o = (opening){ca - 0.6f, ca + 0.6f, 0.95f, 2.35f, 0.2f, 0};
            } else {
                o = (opening){ca - 0.6f, ca + 0.6f, fy + 0.85f, fy + 2.55f, 0.18f, 0};
            }
            op[no++] = o;
        }
        /* band below the openings, between them, above them (openings share y within a floor
         * except on the ground floor, handled by per-opening pieces) */
        float prev = a0;
        for (int i = 0; i < no; i++) {
            fwall(b, f, prev, fy, op[i].a0, ftop, 0);
            fwall(b, f, op[i].a0, fy, op[i].a1, op[i].y0, 0);
            fwall(b, f, op[i].a0, op[i].y1, op[i].a1, ftop, 0);
            reveals(b, f, op[i].a0, op[i].y0, op[i].a1, op[i].y1, op[i].depth);
            prev = op[i].a1;
        }
        fwall(b, f, prev, fy, a1, ftop, 0);
        /* openings' back faces go into their own meshes below; remember them per floor */
        for (int i = 0; i < no; i++) {
            /* stash in the vertex stream later: rebuild from the same hash, see below */
            (void)i;
        }
    }
    /* side walls and roof (back at |z| = 15) */
    {
        float o[3], eu[3], ev[3], depth = 8.0f;
        /* uvs as for the whole wall: v = height */
        if (side0 < Htop) {
            fpt(f, a0, side0, -depth, o);
            fvec(f, 0, 0, depth, eu);
            fvec(f, 0, Htop - side0, 0, ev);
            rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, (float[2]){0, side0});
        }
        if (side1 < Htop) {
            fpt(f, a1, side1, 0, o);
            fvec(f, 0, 0, -depth, eu);
            fvec(f, 0, Htop - side1, 0, ev);
            rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, (float[2]){0, side1});
        }
        fvec(f, 0, Htop, 0, ev);
        fpt(f, a0, Htop, 0, o);
        fvec(f, a1 - a0, 0, 0, eu);
        fvec(f, 0, 0, -depth, ev);
        rn_geom_quad(b, o, eu, ev, 1, 1, 1.0f, NULL);
    }
    snprintf(name, sizeof name, "facade_%c%d", f->side > 0 ? 'n' : 's', index);
    rn_sb_mesh_end(b, name, wall_mat, true);
    {
        /* the building as one solid box for the reflection shadows' distance field: its window
         * recesses (0.2 m) are well under a voxel */
        float p0[3], p1[3];
        fpt(f, a0, 0.0f, 0.0f, p0);
        fpt(f, a1, Htop, -8.0f, p1);
        rn_sb_occluder_box(b, p0, p1);
    }

    /* ledges at each floor line, sills under windows, a cornice at the top */
    rn_sb_mesh_begin(b);
    for (int fl = 1; fl < floors; fl++) {
        float fy = ground_h + (float)(fl - 1) * floor_h, lo[3], hi[3], p0[3], p1[3];
        fpt(f, a0, fy - 0.18f, 0.12f, p0);
        fpt(f, a1, fy, -0.01f, p1);
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(p0[k], p1[k]);
            hi[k] = fmaxf(p0[k], p1[k]);
        }
        rn_geom_box(b, lo, hi, 1.0f, 0);
        rn_sb_occluder_box(b, lo, hi); /* the ledge; the sills are too small to matter */
        for (int c = 0; c < cols; c++) {
            float ca = a0 + pitch * ((float)c + 0.5f), sy = fy + 0.85f;
            fpt(f, ca - 0.7f, sy - 0.08f, 0.08f, p0);
            fpt(f, ca + 0.7f, sy, -0.18f, p1);
            for (int k = 0; k < 3; k++) {
                lo[k] = fminf(p0[k], p1[k]);
                hi[k] = fmaxf(p0[k], p1[k]);
            }
            rn_geom_box(b, lo, hi, 1.0f, 0);
        }
    }
    {
        float lo[3], hi[3], p0[3], p1[3];
        fpt(f, a0 - 0.05f, Htop - 0.45f, 0.35f, p0);
        fpt(f, a1 + 0.05f, Htop, -0.01f, p1);
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(p0[k], p1[k]);
            hi[k] = fmaxf(p0[k], p1[k]);
        }
        rn_geom_box(b, lo, hi, 1.0f, 0);
        rn_sb_occluder_box(b, lo, hi);
    }
    snprintf(name, sizeof name, "trim_%c%d", f->side > 0 ? 'n' : 's', index);
    rn_sb_mesh_end(b, name, M->trim, true);

    /* glass and doors at the back of the openings: same layout, recomputed */
    for (int pass = 0; pass < 3; pass++) {
        rn_sb_mesh_begin(b);
        for (int fl = 0; fl < floors; fl++) {
            float fy = fl == 0 ? 0.15f : ground_h + (float)(fl - 1) * floor_h;
            for (int c = 0; c < cols; c++) {
                float ca = a0 + pitch * ((float)c + 0.5f);
                uint32_t h = rn_hash3i(index, fl, c + (int)seed);
                opening o;
                if (fl == 0) {
                    bool door = (c == (int)(rn_hash_u32(seed * 3u) % (uint32_t)cols));
                    if (door) o = (opening){ca - 0.6f, ca + 0.6f, 0.15f, 2.55f, 0.35f, 2};
                    else if (rn_hash01(h) < 0.6f)
                        o = (opening){ca - pitch * 0.5f + 0.3f,
                                      ca + pitch * 0.5f - 0.3f,
                                      0.65f,
                                      2.35f,
                                      0.22f,
                                      1};
                    else o = (opening){ca - 0.6f, ca + 0.6f, 0.95f, 2.35f, 0.2f, 0};
                } else {
                    o = (opening){ca - 0.6f, ca + 0.6f, fy + 0.85f, fy + 2.55f, 0.18f, 0};
                }
                if (o.kind != pass) continue;
                float p[3], eu[3], ev[3];
                fpt(f, o.a0, o.y0, -o.depth, p);
                fvec(f, o.a1 - o.a0, 0, 0, eu);
                fvec(f, 0, o.y1 - o.y0, 0, ev);
                if (o.kind == 2) {
                    rn_geom_quad(b, p, eu, ev, 1, 1, 1.0f, NULL);
                    continue;
                }
                /* atlas cell: ~40% of upper windows dark, shops always lit warm */
                uint32_t h2 = rn_hash_u32(h ^ 0x5bd1e995u);
                int cell;
                if (o.kind == 1) cell = (int)(h2 % 3u);
                else if (rn_hash01(h2) < 0.4f) cell = (int)((h2 >> 9) & 1u) ? 5 : 13;
                else {
                    static const int lit[10] = {0, 1, 2, 3, 4, 7, 8, 9, 10, 15};
                    cell = lit[(h2 >> 11) % 10u];
                }
                float u0 = (float)(cell % 4) * 0.25f, v0 = (float)(cell / 4) * 0.25f;
                rn_geom_quad_uv(b, p, eu, ev, u0 + 0.005f, v0 + 0.245f, u0 + 0.245f, v0 + 0.005f);
            }
        }
        snprintf(name, sizeof name, "%s_%c%d",
                 pass == 0   ? "windows"
                 : pass == 1 ? "shops"
                             : "doors",
                 f->side > 0 ? 'n' : 's', index);
        rn_sb_mesh_end(b, name, pass == 0 ? M->window : pass == 1 ? M->shop : M->door, pass == 2);
    }
}

static void facades(rn_sb *b, const street_mats *M) {
    for (int side = 0; side < 2; side++) {
        facade f = {side == 0 ? -7.0f : 7.0f, side == 0 ? 1.0f : -1.0f};
        /* along the facade's own +a axis: for the north row a = x, for the south a = -x */
        /* the row first (each building's width, height and seed), so each knows its
         * neighbours' roofs */
        float a = -40.0f, x0[32], w[32], H[32];
        uint32_t hs[32];
        int n = 0;
        while (a < 40.0f - 1e-3f && n < 32) {
            uint32_t h = rn_hash3i(side, n, 1234);
            float wi = 8.0f + 8.0f * rn_hash01(h);
            if (a + wi > 40.0f - 6.0f) wi = 40.0f - a; /* last one takes the rest */
            x0[n] = a;
            w[n] = wi;
            H[n] = 10.0f + 10.0f * rn_hash01(rn_hash_u32(h));
            hs[n] = h;
            a += wi;
            n++;
        }
        for (int i = 0; i < n; i++) {
            float s0 = i > 0 ? fminf(top_of(H[i]), top_of(H[i - 1])) : 0.0f;
            float s1 = i + 1 < n ? fminf(top_of(H[i]), top_of(H[i + 1])) : 0.0f;
            building(b, M, &f, x0[i], x0[i] + w[i], H[i], hs[i], i, s0, s1);
        }
    }
}

/* ---- neon sign on the north facade, behind and left of the bust from the close-up ---- */
static void neon_sign(rn_sb *b, const street_mats *M) {
    const float x0 = -6.2f, x1 = -2.2f, y0 = 2.55f, y1 = 3.55f, z = -6.84f;
    rn_sb_mesh_begin(b);
    rn_geom_quad_uv(b, (float[3]){x0, y0, z}, (float[3]){x1 - x0, 0, 0}, (float[3]){0, y1 - y0, 0},
                    0.0f, 1.0f, 1.0f, 0.0f);
    rn_sb_mesh_end(b, "neon_sign", M->neon, false);
    rn_sb_mesh_begin(b);
    /* the board's face stays 2 cm behind the sign so the two layers never compete for depth */
    rn_geom_box(b, (float[3]){x0 - 0.08f, y0 - 0.08f, -7.0f},
                (float[3]){x1 + 0.08f, y1 + 0.08f, z - 0.02f}, 1.0f, 0x10);
    /* two brackets */
    rn_geom_box(b, (float[3]){x0 + 0.3f, y1 + 0.08f, -7.0f},
                (float[3]){x0 + 0.36f, y1 + 0.4f, z - 0.01f}, 1.0f, 0x10);
    rn_geom_box(b, (float[3]){x1 - 0.36f, y1 + 0.08f, -7.0f},
                (float[3]){x1 - 0.3f, y1 + 0.4f, z - 0.01f}, 1.0f, 0x10);
    rn_sb_mesh_end(b, "neon_board", M->neon_board, true);
    rn_sb_occluder_box(b, (float[3]){x0 - 0.08f, y0 - 0.08f, -7.0f},
                       (float[3]){x1 + 0.08f, y1 + 0.08f, z - 0.02f});
    rn_light l = {.type = RN_LIGHT_POINT,
                  .pos = {-4.2f, 3.05f, -6.3f},
                  .dir = {0, 0, 1},
                  .color = {1.0f, 0.3f, 0.7f},
                  .intensity_cd = 90.0f,
                  .radius_m = 0.5f,
                  .range_m = 8.0f,
                  .cast_shadow = false};
    rn_sb_light(b, &l);
    l.pos[0] = -2.6f;
    rn_v3set(l.color, 0.2f, 0.85f, 1.0f);
    l.intensity_cd = 40.0f;
    rn_sb_light(b, &l);
}

/* ---- street lamps ---- */

/* A camera-facing sprite for pass_after_dof.c: all four corners sit at the centre c and uv holds
 * each corner's offset in metres (half extents rx, ry); the vertex shader turns them toward the
 * eye. A sprite much wider than tall is drawn as a horizontal streak, else as a round glow. */
static void flare_sprite(rn_sb *b, const float c[3], float rx, float ry) {
    uint32_t v[4];
    for (int k = 0; k < 4; k++) {
        rn_vertex x = {.pos = {c[0], c[1], c[2]},
                       .normal = {0, 0, 1},
                       .tangent = {1, 0, 0, 1},
                       .uv = {(k & 1) ? rx : -rx, (k & 2) ? ry : -ry}};
        v[k] = rn_sb_vertex(b, &x);
    }
    rn_sb_tri(b, v[0], v[1], v[3]);
    rn_sb_tri(b, v[0], v[3], v[2]);
}

typedef struct lamp_desc {
    float x, zside; /* pole on the sidewalk at z = zside * 5.7, arm toward the road */
    float aim[3];   /* where the cone points */
    bool sodium;
} lamp_desc;

static void lamps(rn_sb *b, const street_mats *M) {
    const lamp_desc L[5] = {
        {2.2f, 1.0f, {0.9f, 0.0f, 2.0f}, false},    /* key light of the close-up */
        {-3.0f, -1.0f, {-2.0f, 0.0f, -2.0f}, true}, /* rim from behind the bust */
        {-20.0f, 1.0f, {-20.0f, 0.0f, 2.5f}, true}, {17.0f, -1.0f, {17.0f, 0.0f, -2.5f}, true},
        {30.0f, 1.0f, {30.0f, 0.0f, 2.5f}, false},
    };
    const float pole_h = 4.9f, arm = 1.1f;
    rn_sb_mesh_begin(b);
    for (int i = 0; i < 5; i++) {
        float zp = L[i].zside * 5.7f, za = zp - L[i].zside * arm;
        rn_geom_cylinder(b, (float[3]){L[i].x, 0.15f, zp}, (float[3]){L[i].x, 0.6f, zp}, 0.12f, 16,
                         true);
        rn_geom_cylinder(b, (float[3]){L[i].x, 0.6f, zp}, (float[3]){L[i].x, pole_h, zp}, 0.06f, 12,
                         true);
        rn_geom_cylinder(b, (float[3]){L[i].x, pole_h - 0.05f, zp},
                         (float[3]){L[i].x, pole_h - 0.05f, za}, 0.035f, 10, true);
        float lo[3] = {L[i].x - 0.22f, pole_h - 0.2f, fminf(za - 0.15f, za + 0.15f)};
        float hi[3] = {L[i].x + 0.22f, pole_h + 0.02f, fmaxf(za - 0.15f, za + 0.15f)};
        rn_geom_box(b, lo, hi, 1.0f, 0x4);
        rn_sb_occluder_capsule(b, (float[3]){L[i].x, 0.15f, zp}, (float[3]){L[i].x, pole_h, zp},
                               0.08f);
        rn_sb_occluder_capsule(b, (float[3]){L[i].x, pole_h - 0.05f, zp},
                               (float[3]){L[i].x, pole_h - 0.05f, za}, 0.035f);
        rn_sb_occluder_box(b, lo, hi);
    }
    rn_sb_mesh_end(b, "lamp_posts", M->lamp_metal, true);
    for (int pass = 0; pass < 2; pass++) {
        rn_sb_mesh_begin(b);
        for (int i = 0; i < 5; i++) {
            if (L[i].sodium != (pass == 0)) continue;
            float za = L[i].zside * (5.7f - arm);
            /* downward-facing lens just under the head */
            rn_geom_quad(b, (float[3]){L[i].x - 0.18f, pole_h - 0.205f, za - 0.12f},
                         (float[3]){0.36f, 0, 0}, (float[3]){0, 0, 0.24f}, 1, 1, 1.0f, NULL);
        }
        rn_sb_mesh_end(b, pass == 0 ? "lamp_glass_sodium" : "lamp_glass_white",
                       pass == 0 ? M->lamp_glass_warm : M->lamp_glass_white, false);
    }
    for (int pass = 0; pass < 2; pass++) {
        rn_sb_mesh_begin(b);
        for (int i = 0; i < 5; i++) {
            if (L[i].sodium != (pass == 0)) continue;
            float c[3] = {L[i].x, pole_h - 0.21f, L[i].zside * (5.7f - arm)};
            flare_sprite(b, c, 1.1f, 1.1f);
            flare_sprite(b, c, 2.6f, 0.09f);
        }
        rn_sb_mesh_end(b, pass == 0 ? "lamp_flare_sodium" : "lamp_flare_white",
                       pass == 0 ? M->lamp_flare_warm : M->lamp_flare_white, false);
    }
    for (int i = 0; i < 5; i++) {
        float za = L[i].zside * (5.7f - arm);
        rn_light l = {.type = RN_LIGHT_SPOT,
                      .pos = {L[i].x, pole_h - 0.25f, za},
                      .intensity_cd = L[i].sodium ? 2200.0f : 2600.0f,
                      .inner_deg = 35.0f,
                      .outer_deg = 55.0f,
                      .radius_m = 0.12f,
                      .range_m = 25.0f,
                      .cast_shadow = true};
        for (int k = 0; k < 3; k++) l.dir[k] = L[i].aim[k] - l.pos[k];
        rn_norm3(l.dir);
        if (L[i].sodium) rn_v3set(l.color, 1.0f, 0.6f, 0.28f);
        else rn_v3set(l.color, 1.0f, 0.9f, 0.78f);
        rn_sb_light(b, &l);
    }
    /* warm spill from two shop fronts near the action */
    rn_light s = {.type = RN_LIGHT_POINT,
                  .pos = {1.5f, 1.6f, -6.2f},
                  .dir = {0, 0, 1},
                  .color = {1.0f, 0.7f, 0.4f},
                  .intensity_cd = 60.0f,
                  .radius_m = 0.8f,
                  .range_m = 7.0f,
                  .cast_shadow = false};
    rn_sb_light(b, &s);
    s.pos[0] = -8.0f;
    s.pos[2] = 6.2f;
    rn_sb_light(b, &s);
}

static void presets(rn_scene *s) {
    const float eye[3] = {0.0f, 1.63f, 0.075f};
    rn_camera_preset *p = s->presets;
    memset(p, 0, sizeof s->presets);
    p[NC_PRESET_CLOSEUP] = (rn_camera_preset){
        "closeup", {0.30f, 1.665f, 0.80f}, {0.0f, 1.64f, 0.05f}, 30.0f, 0.0f, 2.0f};
    float d[3] = {eye[0] - p[0].pos[0], eye[1] - p[0].pos[1], eye[2] - p[0].pos[2]};
    p[NC_PRESET_CLOSEUP].focus_m = rn_len3(d);
    p[NC_PRESET_STREET] =
        (rn_camera_preset){"street", {-17.0f, 1.7f, 2.2f}, {8.0f, 2.6f, -1.2f}, 55.0f, 10.0f, 2.0f};
    p[NC_PRESET_PUDDLE] =
        (rn_camera_preset){"puddle", {-1.0f, 0.3f, 3.4f}, {-4.5f, 1.2f, -7.0f}, 50.0f, 4.0f, 2.0f};
    p[NC_PRESET_OVERVIEW] = (rn_camera_preset){
        "overview", {-22.0f, 16.0f, 2.0f}, {4.0f, 0.0f, -0.5f}, 50.0f, 27.0f, 1.0f};
    s->preset_count = NC_PRESET_COUNT;
}

void rn_scene_street(rn_sb *b, const rn_tex_ids *t) {
    street_mats M;
    make_materials(b, t, &M);
    ground(b, &M);
    facades(b, &M);
    neon_sign(b, &M);
    lamps(b, &M);
    rn_scene *s = b->s;
    presets(s);
    s->has_sky = true;
    rn_v3set(s->sky_zenith, 0.010f, 0.014f, 0.032f);
    rn_v3set(s->sky_horizon, 0.36f, 0.28f, 0.20f);
    rn_v3set(s->ambient, 0.018f, 0.02f, 0.025f);
    /* Four reflection probes down the middle of the road at eye height, 14 m apart: the
     * street's camera presets (x = -17 .. 8), the bust at the origin and the puddle's neon sign
     * (x = -4) each have one within 7 m, and none sits inside a lamp post or the bust. Their
     * parallax box is the corridor between the facades, up to the lower roofs. */
    static const float probes[4] = {-21.0f, -7.0f, 7.0f, 21.0f};
    s->probe_count = 4;
    for (int i = 0; i < 4; i++) rn_v3set(s->probe_pos[i], probes[i], 1.5f, 0.0f);
    rn_v3set(s->probe_box_min, -40.0f, 0.0f, -7.0f);
    rn_v3set(s->probe_box_max, 40.0f, 14.0f, 7.0f);
}
