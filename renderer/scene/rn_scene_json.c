/* rn_scene_json.c — the /v1/scene body: what a client needs to frame shots and check lens
 * maths (presets, lights, materials; the calibration spheres' exact positions). */
#include <cjson/cJSON.h>
#include <stdlib.h>

#include "rn_scene_int.h"

static cJSON *vec3(const float v[3]) {
    const double d[3] = {v[0], v[1], v[2]};
    return cJSON_CreateDoubleArray(d, 3);
}

static cJSON *flag_names(uint32_t f) {
    static const char *const names[] = {"skin", "emissive", "wet",  "after_dof",
                                        "eye",  "hair",     "unlit"};
    cJSON *a = cJSON_CreateArray();
    for (unsigned i = 0; a && i < sizeof names / sizeof names[0]; i++)
        if (f & (1u << i)) cJSON_AddItemToArray(a, cJSON_CreateString(names[i]));
    return a;
}

char *rn_scene_to_json(const rn_scene *s) {
    if (!s) return NULL;
    static const char *const scene_names[NC_SCENE_COUNT] = {"street", "calibration", "mirror"};
    cJSON *root = cJSON_CreateObject();
    if (!root) return NULL;
    cJSON_AddStringToObject(
        root, "scene", (int)s->id >= 0 && s->id < NC_SCENE_COUNT ? scene_names[s->id] : "unknown");
    cJSON *bounds = cJSON_AddObjectToObject(root, "bounds");
    if (bounds) {
        cJSON_AddItemToObject(bounds, "min", vec3(s->bounds_min));
        cJSON_AddItemToObject(bounds, "max", vec3(s->bounds_max));
    }
    cJSON_AddNumberToObject(root, "triangles", (double)(s->index_count / 3));
    cJSON *pr = cJSON_AddArrayToObject(root, "presets");
    for (uint32_t i = 0; pr && i < s->preset_count && i < NC_PRESET_COUNT; i++) {
        const rn_camera_preset *p = &s->presets[i];
        cJSON *o = cJSON_CreateObject();
        if (!o) break;
        cJSON_AddStringToObject(o, "name", p->name);
        cJSON_AddItemToObject(o, "position", vec3(p->pos));
        cJSON_AddItemToObject(o, "target", vec3(p->target));
        cJSON_AddNumberToObject(o, "fov_deg", p->fov_deg);
        cJSON_AddNumberToObject(o, "focus_m", p->focus_m);
        cJSON_AddNumberToObject(o, "ev100", p->ev100);
        cJSON_AddItemToArray(pr, o);
    }
    cJSON *li = cJSON_AddArrayToObject(root, "lights");
    for (uint32_t i = 0; li && i < s->light_count; i++) {
        const rn_light *l = &s->lights[i];
        cJSON *o = cJSON_CreateObject();
        if (!o) break;
        cJSON_AddStringToObject(o, "type", l->type == RN_LIGHT_SPOT ? "spot" : "point");
        cJSON_AddItemToObject(o, "position", vec3(l->pos));
        if (l->type == RN_LIGHT_SPOT) cJSON_AddItemToObject(o, "direction", vec3(l->dir));
        cJSON_AddItemToObject(o, "color", vec3(l->color));
        cJSON_AddNumberToObject(o, "intensity_cd", l->intensity_cd);
        if (l->type == RN_LIGHT_SPOT) {
            cJSON_AddNumberToObject(o, "inner_deg", l->inner_deg);
            cJSON_AddNumberToObject(o, "outer_deg", l->outer_deg);
        }
        cJSON_AddNumberToObject(o, "range_m", l->range_m);
        cJSON_AddBoolToObject(o, "cast_shadow", l->cast_shadow);
        cJSON_AddItemToArray(li, o);
    }
    cJSON *ma = cJSON_AddArrayToObject(root, "materials");
    for (uint32_t i = 0; ma && i < s->material_count; i++) {
        cJSON *o = cJSON_CreateObject();
        if (!o) break;
        cJSON_AddStringToObject(o, "name", s->materials[i].name);
        cJSON_AddItemToObject(o, "flags", flag_names(s->materials[i].flags));
        cJSON_AddItemToArray(ma, o);
    }
    if (s->id == NC_SCENE_CALIBRATION) {
        cJSON *sp = cJSON_AddArrayToObject(root, "spheres");
        for (int i = 0; sp && i < RN_CALIB_SPHERES; i++) {
            float c[3], rad[3] = {RN_CALIB_RADIANCE, RN_CALIB_RADIANCE, RN_CALIB_RADIANCE};
            rn_calib_sphere_pos(i, c);
            cJSON *o = cJSON_CreateObject();
            if (!o) break;
            cJSON_AddItemToObject(o, "center", vec3(c));
            cJSON_AddNumberToObject(o, "radius_m", RN_CALIB_RADIUS_M);
            cJSON_AddItemToObject(o, "radiance", vec3(rad));
            cJSON_AddItemToArray(sp, o);
        }
    }
    char *out = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    return out;
}
