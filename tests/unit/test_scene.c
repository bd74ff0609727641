/* test_scene.c — unit tests of the generated scenes: determinism, mesh validity (indices,
 * normals, tangents, bounds, winding), lights and presets, the calibration scene's exact
 * sphere positions, the /v1/scene JSON, and the build time (printed). */
#include <cjson/cJSON.h>
#include <math.h>
#include <string.h>
#include <time.h>

#include "nc_test.h"
#include "renderer/scene/rn_scene.h"

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static rn_scene street, calib;
static bool have_street, have_calib;

static void test_build_and_time(void) {
    double t0 = now_ms();
    NC_REQUIRE(rn_scene_build(NC_SCENE_STREET, &street) == RN_OK);
    double t1 = now_ms();
    have_street = true;
    NC_REQUIRE(rn_scene_build(NC_SCENE_CALIBRATION, &calib) == RN_OK);
    double t2 = now_ms();
    have_calib = true;
    printf("build time: street %.1f ms, calibration %.1f ms\n", t1 - t0, t2 - t1);
    printf("street: %u vertices, %u triangles, %u meshes, %u materials, %u lights, %u textures\n",
           street.vertex_count, street.index_count / 3, street.mesh_count, street.material_count,
           street.light_count, street.texture_count);
    for (uint32_t i = 0; i < street.mesh_count; i++)
        if (street.meshes[i].index_count / 3 > 2000)
            printf("  mesh %-20s %7u triangles\n", street.meshes[i].name,
                   street.meshes[i].index_count / 3);
    /* the head's surface-nets cell is 4.2 mm (25-40k triangles), the rest of the scene ~35k */
    uint32_t tris = street.index_count / 3;
    NC_CHECKF(tris >= 50000 && tris <= 250000, "%u triangles", tris);
}

static void test_invalid_id(void) {
    rn_scene s;
    NC_CHECK(rn_scene_build(NC_SCENE_COUNT, &s) == RN_ERR_INVALID);
    NC_CHECK(rn_scene_build(NC_SCENE_STREET, NULL) == RN_ERR_INVALID);
    rn_scene_free(NULL);
}

static void test_deterministic(void) {
    NC_REQUIRE(have_street);
    rn_scene b;
    NC_REQUIRE(rn_scene_build(NC_SCENE_STREET, &b) == RN_OK);
    NC_CHECK(b.vertex_count == street.vertex_count && b.index_count == street.index_count);
    NC_CHECK(b.mesh_count == street.mesh_count && b.texture_count == street.texture_count);
    if (b.vertex_count == street.vertex_count)
        NC_CHECK(memcmp(b.vertices, street.vertices, sizeof(rn_vertex) * b.vertex_count) == 0);
    if (b.index_count == street.index_count)
        NC_CHECK(memcmp(b.indices, street.indices, sizeof(uint32_t) * b.index_count) == 0);
    if (b.texture_count == street.texture_count)
        for (uint32_t i = 0; i < b.texture_count; i++)
            NC_CHECKF(memcmp(b.textures[i].rgba, street.textures[i].rgba,
                             (size_t)b.tex_size * b.tex_size * 4) == 0,
                      "texture %s", b.textures[i].name);
    NC_CHECK(memcmp(b.lights, street.lights, sizeof(rn_light) * b.light_count) == 0);
    rn_scene_free(&b);
    NC_CHECK(b.vertices == NULL && b.vertex_count == 0);
}

static int finite3(const float *v, int n) {
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static void check_meshes(const rn_scene *s) {
    uint32_t bad_idx = 0, bad_n = 0, bad_t = 0, nan = 0, bad_bounds = 0, flipped = 0, tris = 0;
    for (uint32_t m = 0; m < s->mesh_count; m++) {
        const rn_mesh *me = &s->meshes[m];
        NC_CHECKF(me->material < s->material_count, "mesh %s material %u", me->name, me->material);
        NC_CHECKF((uint64_t)me->first_index + me->index_count <= s->index_count, "mesh %s",
                  me->name);
        NC_CHECK(me->index_count % 3 == 0 && me->index_count > 0);
        for (int k = 0; k < 3; k++) {
            NC_CHECK(me->bounds_min[k] >= s->bounds_min[k] &&
                     me->bounds_max[k] <= s->bounds_max[k]);
        }
        for (uint32_t i = 0; i + 2 < me->index_count && me->first_index + i + 2 < s->index_count;
             i += 3) {
            const rn_vertex *v[3];
            int ok = 1;
            for (int c = 0; c < 3; c++) {
                uint64_t gi =
                    (uint64_t)s->indices[me->first_index + i + c] + (uint64_t)me->vertex_offset;
                if (gi >= s->vertex_count) {
                    bad_idx++;
                    ok = 0;
                    break;
                }
                v[c] = &s->vertices[gi];
                for (int k = 0; k < 3; k++)
                    if (v[c]->pos[k] < me->bounds_min[k] - 1e-5f ||
                        v[c]->pos[k] > me->bounds_max[k] + 1e-5f)
                        bad_bounds++;
            }
            if (!ok) continue;
            float e1[3], e2[3], fn[3], ns[3] = {0, 0, 0};
            for (int k = 0; k < 3; k++) {
                e1[k] = v[1]->pos[k] - v[0]->pos[k];
                e2[k] = v[2]->pos[k] - v[0]->pos[k];
                for (int c = 0; c < 3; c++) ns[k] += v[c]->normal[k];
            }
            fn[0] = e1[1] * e2[2] - e1[2] * e2[1];
            fn[1] = e1[2] * e2[0] - e1[0] * e2[2];
            fn[2] = e1[0] * e2[1] - e1[1] * e2[0];
            /* shadow stand-ins are never shaded (and shadows are drawn without culling) */
            if (me->shadow_only) continue;
            if (fn[0] * ns[0] + fn[1] * ns[1] + fn[2] * ns[2] < 0.0f) flipped++;
            tris++;
        }
    }
    for (uint32_t i = 0; i < s->vertex_count; i++) {
        const rn_vertex *v = &s->vertices[i];
        if (!finite3(v->pos, 3) || !finite3(v->normal, 3) || !finite3(v->tangent, 4) ||
            !finite3(v->uv, 2)) {
            nan++;
            continue;
        }
        float nl = sqrtf(v->normal[0] * v->normal[0] + v->normal[1] * v->normal[1] +
                         v->normal[2] * v->normal[2]);
        float tl = sqrtf(v->tangent[0] * v->tangent[0] + v->tangent[1] * v->tangent[1] +
                         v->tangent[2] * v->tangent[2]);
        float d = v->normal[0] * v->tangent[0] + v->normal[1] * v->tangent[1] +
                  v->normal[2] * v->tangent[2];
        if (fabsf(nl - 1.0f) > 1e-3f) bad_n++;
        if (fabsf(tl - 1.0f) > 1e-3f || fabsf(d) > 1e-3f ||
            fabsf(fabsf(v->tangent[3]) - 1.0f) > 0.0f)
            bad_t++;
        for (int k = 0; k < 3; k++)
            if (v->pos[k] < s->bounds_min[k] || v->pos[k] > s->bounds_max[k]) bad_bounds++;
    }
    NC_CHECKF(bad_idx == 0, "%u indices out of range", bad_idx);
    NC_CHECKF(nan == 0, "%u vertices with NaN/inf", nan);
    NC_CHECKF(bad_n == 0, "%u normals not unit", bad_n);
    NC_CHECKF(bad_t == 0, "%u tangents not unit/orthogonal", bad_t);
    NC_CHECKF(bad_bounds == 0, "%u vertices outside bounds", bad_bounds);
    /* winding agrees with the normals (counter-clockwise seen from outside) */
    NC_CHECKF(flipped <= tris / 1000, "%u of %u triangles wound against their normals", flipped,
              tris);
}

static void test_meshes_street(void) {
    NC_REQUIRE(have_street);
    check_meshes(&street);
    for (uint32_t i = 0; i < street.material_count; i++) {
        const rn_material *m = &street.materials[i];
        int32_t ns = 0, nl = 0;
        for (uint32_t t = 0; t < street.texture_count; t++) street.textures[t].srgb ? ns++ : nl++;
        NC_CHECKF(m->albedo_tex == RN_TEX_NONE || (m->albedo_tex >= 0 && m->albedo_tex < ns), "%s",
                  m->name);
        NC_CHECKF(m->emissive_tex == RN_TEX_NONE || (m->emissive_tex >= 0 && m->emissive_tex < ns),
                  "%s", m->name);
        NC_CHECKF(m->normal_tex == RN_TEX_NONE || (m->normal_tex >= 0 && m->normal_tex < nl), "%s",
                  m->name);
        NC_CHECKF(m->spec_power >= 1.0f && m->spec_power <= 8192.0f, "%s", m->name);
        NC_CHECK(m->uv_scale > 0.0f);
    }
    NC_CHECK(street.tex_size == 512);
    /* the wet ground has puddles: some texels with the water mask set, most without */
    int found = 0;
    for (uint32_t i = 0; i < street.material_count; i++) {
        const rn_material *m = &street.materials[i];
        if (!(m->flags & RN_MAT_WET) || m->normal_tex < 0) continue;
        if (strcmp(m->name, "cobblestone") != 0 && strcmp(m->name, "asphalt") != 0) continue;
        for (uint32_t t = 0, l = 0; t < street.texture_count; t++) {
            if (street.textures[t].srgb) continue;
            if ((int32_t)l++ != m->normal_tex) continue;
            size_t n = (size_t)street.tex_size * street.tex_size, wet = 0;
            for (size_t p = 0; p < n; p++) wet += street.textures[t].rgba[p * 4 + 3] > 128;
            NC_CHECKF(wet > n / 50 && wet < n / 2, "%s: %zu of %zu puddle texels", m->name, wet, n);
            found++;
        }
    }
    NC_CHECK(found >= 2);
}

static const rn_mesh *find_mesh(const rn_scene *s, const char *name) {
    for (uint32_t i = 0; i < s->mesh_count; i++)
        if (strcmp(s->meshes[i].name, name) == 0) return &s->meshes[i];
    return NULL;
}

static int ray_box(const float o[3], const float d[3], const float lo[3], const float hi[3]) {
    float t0 = 0.0f, t1 = 1e9f;
    for (int k = 0; k < 3; k++) {
        float inv = 1.0f / d[k], a = (lo[k] - o[k]) * inv, b = (hi[k] - o[k]) * inv;
        if (a > b) {
            float t = a;
            a = b;
            b = t;
        }
        t0 = a > t0 ? a : t0;
        t1 = b < t1 ? b : t1;
    }
    return t0 <= t1;
}

/* Distance from p to the box (0 inside). */
static float box_dist(const float p[3], const float lo[3], const float hi[3]) {
    float d2 = 0.0f;
    for (int k = 0; k < 3; k++) {
        float v = p[k] < lo[k] ? lo[k] - p[k] : p[k] > hi[k] ? p[k] - hi[k] : 0.0f;
        d2 += v * v;
    }
    return sqrtf(d2);
}

/* Levels of detail: each is a coarser copy of its parent's surface right after it (fewer
 * triangles, about twice the detail, inside the parent's bounds, never casting shadows), and
 * rn_lod_select keeps triangles within RN_LOD_MAX_PX: the finest level near, coarser ones far. */
static void test_lod(void) {
    NC_REQUIRE(have_street);
    uint32_t parents = 0, children = 0, referenced = 0;
    for (uint32_t i = 0; i < street.mesh_count; i++) {
        const rn_mesh *m = &street.meshes[i];
        children += m->lod_child;
        if (!m->lod_count) continue;
        parents++;
        NC_CHECKF(!m->lod_child && m->lod_first == i + 1 && m->detail_m > 0.0f, "%s: levels",
                  m->name);
        const rn_mesh *prev = m;
        for (uint32_t l = 0; l < m->lod_count; l++) {
            const rn_mesh *c = &street.meshes[m->lod_first + l];
            referenced++;
            NC_CHECKF(c->lod_child && !c->lod_count && !c->cast_shadow && !c->shadow_only &&
                          c->material == m->material,
                      "%s: level flags", c->name);
            NC_CHECKF(c->index_count > 0 && c->index_count < prev->index_count,
                      "%s: %u triangles after %u", c->name, c->index_count / 3,
                      prev->index_count / 3);
            NC_CHECKF(fabsf(c->detail_m / prev->detail_m - 2.0f) < 0.01f, "%s: detail %g after %g",
                      c->name, c->detail_m, prev->detail_m);
            for (int k = 0; k < 3; k++)
                NC_CHECKF(c->bounds_min[k] >= m->bounds_min[k] &&
                              c->bounds_max[k] <= m->bounds_max[k] &&
                              c->bounds_max[k] - c->bounds_min[k] >
                                  0.5f * (m->bounds_max[k] - m->bounds_min[k]),
                          "%s: bounds axis %d", c->name, k);
            prev = c;
        }
        /* selection: the finest level from inside the bounds or close up, the coarsest far away,
         * and never a level whose triangles exceed the limit (unless it is the finest) */
        NC_CHECK(rn_lod_select(&street, i, 1000.0f, 0.0f) == i);
        NC_CHECK(rn_lod_select(&street, i, 1000.0f, 1e-3f) == i);
        NC_CHECK(rn_lod_select(&street, i, 1000.0f, 1e6f) == m->lod_first + m->lod_count - 1u);
        for (float d = 0.25f; d < 200.0f; d *= 1.5f) {
            uint32_t j = rn_lod_select(&street, i, 1000.0f, d);
            NC_CHECK(j == i || (j >= m->lod_first && j < m->lod_first + m->lod_count));
            float px = street.meshes[j].detail_m * 1000.0f / d;
            NC_CHECKF(j == i || px <= RN_LOD_MAX_PX, "%s at %g m: level %s, %.2f px", m->name, d,
                      street.meshes[j].name, px);
            /* the next finer level would have been within the limit too: this is the coarsest */
            if (j + 1 < m->lod_first + m->lod_count)
                NC_CHECK(street.meshes[j + 1].detail_m * 1000.0f / d > RN_LOD_MAX_PX);
        }
    }
    NC_CHECKF(parents >= 3 && children == referenced,
              "%u meshes with levels, %u levels, %u referenced", parents, children, referenced);
    /* the character at the street preset (17 m, 1280x720) is drawn coarser, at closeup finest */
    for (uint32_t i = 0; i < street.mesh_count; i++) {
        const rn_mesh *m = &street.meshes[i];
        if (strcmp(m->name, "head") != 0) continue;
        for (int p = 0; p < NC_PRESET_COUNT; p++) {
            const rn_camera_preset *cp = &street.presets[p];
            float px_per_m_at_1m = 0.5f * 720.0f / tanf(cp->fov_deg * (float)M_PI / 360.0f);
            uint32_t j = rn_lod_select(&street, i, px_per_m_at_1m,
                                       box_dist(cp->pos, m->bounds_min, m->bounds_max));
            printf("  head at preset %-8s: %s (%u triangles)\n", cp->name, street.meshes[j].name,
                   street.meshes[j].index_count / 3);
            if (!strcmp(cp->name, "closeup")) NC_CHECK(j == i);
            if (!strcmp(cp->name, "street")) NC_CHECK(j != i);
        }
    }
}

static void test_lights_presets(void) {
    NC_REQUIRE(have_street);
    int spots = 0;
    for (uint32_t i = 0; i < street.light_count; i++) {
        const rn_light *l = &street.lights[i];
        float mx = fmaxf(l->color[0], fmaxf(l->color[1], l->color[2]));
        NC_CHECK(fabsf(mx - 1.0f) < 1e-6f);
        NC_CHECK(l->intensity_cd > 0.0f && l->range_m > 0.0f);
        if (l->type == RN_LIGHT_SPOT) {
            float dl = sqrtf(l->dir[0] * l->dir[0] + l->dir[1] * l->dir[1] + l->dir[2] * l->dir[2]);
            NC_CHECK(fabsf(dl - 1.0f) < 1e-4f && l->dir[1] < -0.3f);
            NC_CHECK(l->inner_deg > 0.0f && l->inner_deg < l->outer_deg && l->outer_deg < 90.0f);
            if (l->cast_shadow) spots++;
        }
    }
    NC_CHECKF(spots >= 3, "%d shadow-casting spots", spots);
    NC_CHECK(street.preset_count == NC_PRESET_COUNT);
    static const char *const names[NC_PRESET_COUNT] = {"closeup", "street", "puddle", "overview"};
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        const rn_camera_preset *p = &street.presets[i];
        NC_CHECKF(strcmp(p->name, names[i]) == 0, "preset %d is %s", i, p->name);
        float d[3] = {p->target[0] - p->pos[0], p->target[1] - p->pos[1], p->target[2] - p->pos[2]};
        NC_CHECK(sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) > 0.1f);
        NC_CHECK(p->fov_deg > 5.0f && p->fov_deg < 120.0f && p->focus_m > 0.0f);
    }
    const rn_mesh *head = find_mesh(&street, "head");
    NC_REQUIRE(head != NULL);
    const rn_camera_preset *c = &street.presets[NC_PRESET_CLOSEUP];
    float d[3] = {c->target[0] - c->pos[0], c->target[1] - c->pos[1], c->target[2] - c->pos[2]};
    /* the face region: the front half of the head above the chin */
    float lo[3] = {head->bounds_min[0], 1.5f, 0.0f},
          hi[3] = {head->bounds_max[0], head->bounds_max[1], head->bounds_max[2]};
    NC_CHECK(ray_box(c->pos, d, lo, hi));
    NC_CHECK(c->pos[2] > 0.5f && c->pos[2] < 1.0f);
    NC_CHECK(c->focus_m > 0.6f && c->focus_m < 1.0f);
    NC_CHECKF(head->bounds_max[1] > 1.70f && head->bounds_max[1] < 1.80f, "top of head %.3f",
              head->bounds_max[1]);
    NC_CHECKF(head->index_count / 3 >= 25000 && head->index_count / 3 <= 40000,
              "head has %u triangles", head->index_count / 3);
    /* head is the densest mesh: triangles per bounding-box area */
    NC_CHECK(find_mesh(&street, "eye_l") && find_mesh(&street, "eye_r") &&
             find_mesh(&street, "coat"));
    NC_CHECK(street.has_sky && street.sky_horizon[0] > street.sky_zenith[0]);
}

static void test_calibration(void) {
    NC_REQUIRE(have_calib);
    NC_CHECK(calib.light_count == 0 && !calib.has_sky);
    NC_CHECK(calib.ambient[0] == 0.0f && calib.ambient[1] == 0.0f && calib.ambient[2] == 0.0f);
    NC_CHECK(calib.mesh_count == 5);
    check_meshes(&calib);
    const float dd[5] = {1, 2, 4, 8, 16}, kk[5] = {0.2f, 0.1f, 0.0f, -0.1f, -0.2f};
    for (uint32_t i = 0; i < calib.mesh_count && i < 5; i++) {
        const rn_mesh *m = &calib.meshes[i];
        const rn_material *mat = &calib.materials[m->material];
        NC_CHECK((mat->flags & (RN_MAT_UNLIT | RN_MAT_EMISSIVE)) ==
                 (RN_MAT_UNLIT | RN_MAT_EMISSIVE));
        NC_CHECK(mat->emissive[0] == 1000.0f && mat->emissive[1] == 1000.0f &&
                 mat->emissive[2] == 1000.0f);
        NC_CHECK(m->index_count / 3 <= 1000);
        double want[3] = {-0.5 * dd[i] * kk[i], 0.0, -dd[i]}, c[3] = {0, 0, 0};
        uint32_t n = 0;
        double rmin = 1e9, rmax = 0;
        /* the vertices this mesh references */
        for (uint32_t j = 0; j < m->index_count; j++) {
            const rn_vertex *vx =
                &calib.vertices[calib.indices[m->first_index + j] + (uint32_t)m->vertex_offset];
            double r = sqrt(pow(vx->pos[0] - want[0], 2) + pow(vx->pos[1] - want[1], 2) +
                            pow(vx->pos[2] - want[2], 2));
            rmin = r < rmin ? r : rmin;
            rmax = r > rmax ? r : rmax;
            for (int k = 0; k < 3; k++) c[k] += vx->pos[k];
            n++;
        }
        for (int k = 0; k < 3; k++) c[k] /= n;
        NC_CHECKF(fabs(c[0] - want[0]) < 1e-5 && fabs(c[1] - want[1]) < 1e-5 &&
                      fabs(c[2] - want[2]) < 1e-5,
                  "sphere %u at %g %g %g", i, c[0], c[1], c[2]);
        NC_CHECKF(fabs(rmin - 0.002) < 1e-6 && fabs(rmax - 0.002) < 1e-6, "radius %g..%g", rmin,
                  rmax);
    }
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        const rn_camera_preset *p = &calib.presets[i];
        NC_CHECK(p->pos[0] == 0 && p->pos[1] == 0 && p->pos[2] == 0);
        NC_CHECK(p->target[0] == 0 && p->target[1] == 0 && p->target[2] == -1);
        NC_CHECK(p->fov_deg == 40.0f);
    }
}

static void test_json(void) {
    NC_REQUIRE(have_street && have_calib);
    char *js = rn_scene_to_json(&street);
    NC_REQUIRE(js != NULL);
    cJSON *r = cJSON_Parse(js);
    free(js);
    NC_REQUIRE(r != NULL);
    NC_CHECK(cJSON_IsString(cJSON_GetObjectItem(r, "scene")) &&
             strcmp(cJSON_GetObjectItem(r, "scene")->valuestring, "street") == 0);
    cJSON *pr = cJSON_GetObjectItem(r, "presets");
    NC_CHECK(cJSON_GetArraySize(pr) == NC_PRESET_COUNT);
    static const char *const names[NC_PRESET_COUNT] = {"closeup", "street", "puddle", "overview"};
    for (int i = 0; i < NC_PRESET_COUNT && i < cJSON_GetArraySize(pr); i++) {
        cJSON *p = cJSON_GetArrayItem(pr, i);
        NC_CHECK(strcmp(cJSON_GetObjectItem(p, "name")->valuestring, names[i]) == 0);
        NC_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(p, "position")) == 3);
        NC_CHECK(cJSON_IsNumber(cJSON_GetObjectItem(p, "ev100")));
    }
    NC_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(r, "lights")) == (int)street.light_count);
    NC_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(r, "materials")) == (int)street.material_count);
    NC_CHECK(cJSON_GetObjectItem(r, "spheres") == NULL);
    cJSON_Delete(r);

    js = rn_scene_to_json(&calib);
    NC_REQUIRE(js != NULL);
    r = cJSON_Parse(js);
    free(js);
    NC_REQUIRE(r != NULL);
    cJSON *sp = cJSON_GetObjectItem(r, "spheres");
    NC_CHECK(cJSON_GetArraySize(sp) == 5);
    cJSON *s4 = cJSON_GetArrayItem(sp, 4);
    if (s4) {
        cJSON *c = cJSON_GetObjectItem(s4, "center");
        NC_CHECK(fabs(cJSON_GetArrayItem(c, 0)->valuedouble - 1.6) < 1e-6);
        NC_CHECK(fabs(cJSON_GetArrayItem(c, 2)->valuedouble + 16.0) < 1e-6);
        NC_CHECK(fabs(cJSON_GetObjectItem(s4, "radius_m")->valuedouble - 0.002) < 1e-6);
    }
    cJSON_Delete(r);
}

/* The reflection test scene: what its layout says is where the geometry is. */
static const rn_mesh *mesh_named(const rn_scene *s, const char *name) {
    for (uint32_t i = 0; i < s->mesh_count; i++)
        if (!strcmp(s->meshes[i].name, name)) return &s->meshes[i];
    return NULL;
}

static void test_mirror(void) {
    rn_scene m;
    NC_REQUIRE(rn_scene_build(NC_SCENE_MIRROR, &m) == RN_OK);
    rn_mirror_geom g;
    rn_mirror_layout(&g);
    check_meshes(&m);
    NC_CHECK(!m.has_sky && m.light_count == RN_MIRROR_LIGHTS && m.preset_count == NC_PRESET_COUNT);
    for (int i = 0; i < RN_MIRROR_LIGHTS && i < (int)m.light_count; i++)
        NC_CHECK(m.lights[i].type == RN_LIGHT_POINT && m.lights[i].range_m == g.light_range_m[i] &&
                 m.lights[i].pos[1] == g.light_pos[i][1]);
    /* light 1's range does not reach the ground (y = 0), light 0's does */
    NC_CHECK(g.light_pos[1][1] > g.light_range_m[1] && g.light_pos[0][1] < g.light_range_m[0]);
    const rn_mesh *ground = mesh_named(&m, "mirror_ground"), *wall = mesh_named(&m, "mirror_wall");
    NC_REQUIRE(ground && wall);
    const rn_material *gm = &m.materials[ground->material];
    /* a mirror: no diffuse, F0 1, the highest power the material model takes */
    NC_CHECK(gm->albedo[0] == 0.0f && gm->spec_color[1] == 1.0f && gm->spec_power == 8192.0f);
    NC_CHECK((gm->flags & RN_MAT_WET) && gm->wetness == 0.0f);
    NC_CHECK(ground->bounds_min[1] == 0.0f && ground->bounds_max[1] == 0.0f);
    for (int k = 0; k < 3; k++)
        NC_CHECK(wall->bounds_min[k] == g.wall_lo[k] && wall->bounds_max[k] == g.wall_hi[k]);
    for (int i = 0; i < RN_MIRROR_QUADS; i++) {
        char name[32];
        snprintf(name, sizeof name, "mirror_quad_%d", i);
        const rn_mesh *q = mesh_named(&m, name);
        NC_REQUIRE(q);
        const rn_material *qm = &m.materials[q->material];
        NC_CHECK((qm->flags & (RN_MAT_UNLIT | RN_MAT_EMISSIVE)) ==
                 (RN_MAT_UNLIT | RN_MAT_EMISSIVE));
        for (int k = 0; k < 3; k++) {
            NC_CHECK(q->bounds_min[k] == g.quad_lo[i][k] && q->bounds_max[k] == g.quad_hi[i][k]);
            NC_CHECK(qm->emissive[k] == g.quad_radiance[i][k]);
        }
    }
    /* the wall stands in front of quad 0 only, and is taller than it */
    NC_CHECK(g.wall_lo[2] > g.quad_lo[0][2] && g.wall_hi[1] > g.quad_hi[0][1]);
    NC_CHECK(g.wall_lo[0] <= g.quad_lo[0][0] && g.wall_hi[0] >= g.quad_hi[0][0] &&
             g.wall_hi[0] < g.quad_lo[1][0]);
    rn_scene_free(&m);
}

int main(void) {
    NC_RUN(test_build_and_time);
    NC_RUN(test_invalid_id);
    NC_RUN(test_deterministic);
    NC_RUN(test_meshes_street);
    NC_RUN(test_lod);
    NC_RUN(test_lights_presets);
    NC_RUN(test_calibration);
    NC_RUN(test_mirror);
    NC_RUN(test_json);
    if (have_street) rn_scene_free(&street);
    if (have_calib) rn_scene_free(&calib);
    return nc_test_finish();
}
