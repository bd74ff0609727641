/* api_json.c — JSON in and out: the JSON parameter set (the nested names of API.md), JSON merge
 * patch (RFC 7396) of a session's params, and the full parameter set as JSON. Values go through
 * the same typed stores as the query string (api_params.c), so the two cannot drift apart.
 * cJSON does the syntax; everything here is safe on any bytes. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api_int.h"

/* ---------------------------------------------------------------- values */

/* An object of booleans, one per effect name, applied onto the current mask. */
static void json_effects(api_pctx *c, api_fid f, const cJSON *obj) {
    const api_field *fd = &api_fields[f];
    if (cJSON_IsNull(obj)) {
        api_field_reset(c->p, f);
        return;
    }
    if (!cJSON_IsObject(obj)) {
        API_FAIL(c, f, "must be an object of booleans");
        return;
    }
    uint32_t m = api_get_u32(c->p, fd->off), seen = 0;
    char nm[96];
    for (const cJSON *it = obj->child; it; it = it->next) {
        api_join_name(nm, sizeof nm, api_fname(c, f), it->string ? it->string : "");
        int k = it->string ? api_effect_index(f, it->string, strlen(it->string)) : -1;
        if (k < 0) {
            api_errors_add(c->e, c->status, nm, "unknown effect");
            continue;
        }
        if (seen & (1u << k)) {
            api_errors_add(c->e, c->status, nm, "given twice");
            continue;
        }
        seen |= 1u << k;
        if (cJSON_IsNull(it) || cJSON_IsTrue(it)) m |= 1u << k; /* null: the default, on */
        else if (cJSON_IsFalse(it)) m &= ~(1u << k);
        else api_errors_add(c->e, c->status, nm, "must be true or false");
    }
    api_store_mask(c, f, m);
}

static void set_from_json(api_pctx *c, api_fid f, const cJSON *it) {
    if (api_fields[f].kind == K_EFFECTS) {
        json_effects(c, f, it);
        return;
    }
    if (cJSON_IsNull(it)) {
        api_field_reset(c->p, f);
        return;
    }
    switch (api_fields[f].kind) {
    case K_INT:
    case K_UINT: {
        if (!cJSON_IsNumber(it)) {
            API_FAIL(c, f, "must be an integer");
            break;
        }
        double d = it->valuedouble;
        if (!isfinite(d)) API_FAIL(c, f, "must be a finite number");
        else if (floor(d) != d) API_FAIL(c, f, "must be an integer");
        else api_store_int(c, f, d);
        break;
    }
    case K_NUM:
        if (cJSON_IsNumber(it)) api_store_num(c, f, it->valuedouble);
        else API_FAIL(c, f, "must be a number");
        break;
    case K_VEC3: {
        double x[3];
        bool ok = cJSON_IsArray(it) && cJSON_GetArraySize(it) == 3;
        int k = 0;
        for (const cJSON *el = ok ? it->child : NULL; el && k < 3; el = el->next, k++) {
            if (!cJSON_IsNumber(el)) ok = false;
            else x[k] = el->valuedouble;
        }
        if (ok && k == 3) api_store_vec3(c, f, x);
        else API_FAIL(c, f, "must be an array of three numbers");
        break;
    }
    case K_ENUM:
        if (cJSON_IsString(it)) api_store_enum(c, f, it->valuestring, strlen(it->valuestring));
        else API_FAIL(c, f, "must be a string");
        break;
    case K_BOKEH:
        if (cJSON_IsString(it)) api_store_bokeh(c, f, it->valuestring, strlen(it->valuestring));
        else API_FAIL(c, f, "must be a string");
        break;
    case K_EV100:
        if (cJSON_IsNumber(it)) api_store_num(c, f, it->valuedouble);
        else if (cJSON_IsString(it) && strcmp(it->valuestring, "auto") == 0)
            api_store_ev100_auto(c, f);
        else API_FAIL(c, f, "must be a number or \"auto\"");
        break;
    case K_LAYERS: {
        uint32_t m = 0;
        bool ok = cJSON_IsArray(it) && it->child != NULL;
        for (const cJSON *el = ok ? it->child : NULL; el; el = el->next) {
            int k =
                cJSON_IsString(el) ? api_layer_index(el->valuestring, strlen(el->valuestring)) : -1;
            if (k < 0) ok = false;
            else m |= 1u << k;
        }
        if (ok) api_store_mask(c, f, m);
        else API_FAIL(c, f, "must be a non-empty array of rgba, z, n, albedo, coc");
        break;
    }
    case K_BOOL:
        if (cJSON_IsBool(it)) api_store_bool(c, f, cJSON_IsTrue(it));
        else API_FAIL(c, f, "must be true or false");
        break;
    case K_EFFECTS: break;
    }
}

/* ---------------------------------------------------------------- names */

/* Top-level field named key (no section), or -1. */
static int json_top_field(const char *key) {
    for (int i = 0; i < F_COUNT; i++)
        if (!strchr(api_fields[i].json, '.') && strcmp(api_fields[i].json, key) == 0) return i;
    return -1;
}

/* Whether JSON name j is in section s[0..sl): "s.x". */
static bool in_section(const char *j, const char *s, size_t sl) {
    return strncmp(j, s, sl) == 0 && j[sl] == '.';
}

/* Section key ("camera", "lens", ...) as the first field in it, or -1: sections are what the
 * dotted names of the table say they are. */
static int json_section(const char *key) {
    size_t kl = strlen(key);
    for (int i = 0; i < F_COUNT; i++)
        if (in_section(api_fields[i].json, key, kl)) return i;
    return -1;
}

/* Field section.key, or -1. */
static int json_section_field(const char *section, const char *key) {
    size_t sl = strlen(section);
    for (int i = 0; i < F_COUNT; i++) {
        const char *j = api_fields[i].json;
        if (in_section(j, section, sl) && strcmp(j + sl + 1, key) == 0) return i;
    }
    return -1;
}

static void json_field(api_pctx *c, api_fid f, const cJSON *it) {
    if (c->seen & (1u << f)) {
        API_FAIL(c, f, "given twice");
        return;
    }
    c->seen |= 1u << f;
    set_from_json(c, f, it);
}

static void apply_json_object(api_pctx *c, const cJSON *root) {
    uint32_t sections_seen = 0; /* bit: the section's first field */
    char nm[128];
    for (const cJSON *it = root->child; it; it = it->next) {
        const char *key = it->string ? it->string : "";
        int f = json_top_field(key);
        if (f >= 0) {
            json_field(c, (api_fid)f, it);
            continue;
        }
        int s = json_section(key);
        if (s < 0) {
            api_errors_add(c->e, c->status, key, "unknown parameter");
            continue;
        }
        if (sections_seen & (1u << s)) {
            api_errors_add(c->e, c->status, key, "given twice");
            continue;
        }
        sections_seen |= 1u << s;
        if (cJSON_IsNull(it)) { /* merge-patch null: the whole group back to defaults */
            size_t kl = strlen(key);
            for (int i = 0; i < F_COUNT; i++)
                if (in_section(api_fields[i].json, key, kl)) api_field_reset(c->p, (api_fid)i);
            continue;
        }
        if (!cJSON_IsObject(it)) {
            api_errors_add(c->e, c->status, key, "must be an object");
            continue;
        }
        for (const cJSON *ch = it->child; ch; ch = ch->next) {
            const char *ck = ch->string ? ch->string : "";
            int cf = json_section_field(key, ck);
            if (cf < 0) {
                api_join_name(nm, sizeof nm, key, ck);
                api_errors_add(c->e, c->status, nm, "unknown parameter");
                continue;
            }
            json_field(c, (api_fid)cf, ch);
        }
    }
}

/* ---------------------------------------------------------------- parse and merge patch */

/* Reject what cJSON would let through silently: raw NUL, invalid UTF-8 (cJSON copies bytes
 * as they are) and \u0000 escapes (which would cut a C string short and smuggle a suffix). */
static const char *json_prescan(const char *s, size_t n) {
    bool in_str = false;
    const unsigned char *u = (const unsigned char *)s;
    for (size_t i = 0; i < n;) {
        unsigned char ch = u[i];
        if (ch == 0) return "body contains a NUL byte";
        if (ch >= 0x80) {
            size_t k = api_utf8_seq_len(u + i, n - i);
            if (!k) return "body is not valid UTF-8";
            i += k;
            continue;
        }
        if (in_str && ch == '\\') {
            if (n - i >= 6 && u[i + 1] == 'u' && memcmp(u + i + 2, "0000", 4) == 0)
                return "\\u0000 is not accepted in strings";
            i += 2;
            continue;
        }
        if (ch == '"') in_str = !in_str;
        i++;
    }
    return NULL;
}

static void malformed(api_errors *e, const char *detail) {
    if (e->status == 0) {
        e->status = 400;
        snprintf(e->title, sizeof e->title, "%s", "Malformed JSON body");
    }
    snprintf(e->detail, sizeof e->detail, "%s", detail);
}

bool api_params_parse_json(const char *json, size_t len, nc_frame_params *p, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    if (len > API_BODY_MAX) {
        api_whole_request_error(e, "body longer than %ld bytes", (long)API_BODY_MAX);
        return false;
    }
    if (!json || len == 0) {
        malformed(e, "empty body");
        return false;
    }
    const char *why = json_prescan(json, len);
    if (why) {
        malformed(e, why);
        return false;
    }
    /* cJSON is given an exact length, but it lives outside our sanitizer builds; a private
     * NUL-terminated copy means no bug in it can read past the caller's buffer. */
    char *copy = malloc(len + 1);
    if (!copy) {
        api_whole_request_error(e, "out of memory parsing %ld bytes", (long)len);
        e->status = 500;
        return false;
    }
    memcpy(copy, json, len);
    copy[len] = '\0';
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(copy, len, &end, 0);
    if (!root) {
        char d[96];
        size_t at = end && end >= copy && end <= copy + len ? (size_t)(end - copy) : 0;
        snprintf(d, sizeof d, "not valid JSON (near byte %zu)", at);
        malformed(e, d);
        free(copy);
        return false;
    }
    size_t at = end && end >= copy && end <= copy + len ? (size_t)(end - copy) : len;
    while (at < len &&
           (copy[at] == ' ' || copy[at] == '\t' || copy[at] == '\n' || copy[at] == '\r'))
        at++;
    free(copy);
    if (at != len) {
        cJSON_Delete(root);
        malformed(e, "trailing data after the JSON value");
        return false;
    }
    if (!cJSON_IsObject(root)) {
        cJSON_Delete(root);
        malformed(e, "body must be a JSON object");
        return false;
    }
    api_pctx c = {p, e, 422, true, 0, 0};
    apply_json_object(&c, root);
    cJSON_Delete(root);
    api_validate_ctx(&c);
    return e->status == 0;
}

bool api_params_merge_patch(nc_frame_params *p, const char *json, size_t len, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    /* Our parse already has merge-patch semantics (objects merge member-wise, arrays replace,
     * null restores the default); running it on a copy makes the patch all-or-nothing. */
    nc_frame_params tmp = *p;
    if (!api_params_parse_json(json, len, &tmp, e)) return false;
    *p = tmp;
    return true;
}

/* ---------------------------------------------------------------- output */

/* cJSON prints doubles with 15 digits and an approximate round-trip test, which loses the
 * last bit; numbers go in as raw text of api_fmt_num instead so to_json round-trips exactly. */
static cJSON *num(double v) {
    char b[40];
    if (!isfinite(v)) return cJSON_CreateNull();
    api_fmt_num(v, b, sizeof b);
    return cJSON_CreateRaw(b);
}

/* Field f of p as a JSON value: null for an optional field that is not set. */
static cJSON *field_json(const nc_frame_params *p, api_fid f) {
    const api_field *fd = &api_fields[f];
    char buf[320];
    bool has = api_field_has(p, f);
    switch (fd->kind) {
    case K_INT:
    case K_UINT: /* raw text: a cJSON number would lose a seed above INT_MAX */
        api_field_str(p, f, buf, sizeof buf);
        return cJSON_CreateRaw(buf);
    case K_NUM: return has ? num(api_get_num(p, fd->off)) : cJSON_CreateNull();
    case K_VEC3: {
        if (!has) return cJSON_CreateNull();
        cJSON *a = cJSON_CreateArray();
        for (size_t i = 0; a && i < 3; i++) {
            cJSON *x = num(api_get_num(p, fd->off + i * sizeof(double)));
            if (!cJSON_AddItemToArray(a, x)) {
                cJSON_Delete(x);
                cJSON_Delete(a);
                return NULL;
            }
        }
        return a;
    }
    case K_ENUM:
    case K_BOKEH: api_field_str(p, f, buf, sizeof buf); return cJSON_CreateString(buf);
    case K_EV100:
        if (has && api_get_bool(p, fd->aux1 - 1)) return cJSON_CreateString("auto");
        return has ? num(api_get_num(p, fd->off)) : cJSON_CreateNull();
    case K_EFFECTS: {
        cJSON *o = cJSON_CreateObject();
        uint32_t m = api_get_u32(p, fd->off);
        for (int i = 0; o && i < fd->nnames; i++)
            if (!cJSON_AddBoolToObject(o, fd->names[i], (m >> i) & 1)) {
                cJSON_Delete(o);
                return NULL;
            }
        return o;
    }
    case K_LAYERS: {
        cJSON *a = cJSON_CreateArray();
        uint32_t m = api_get_u32(p, fd->off);
        for (int i = 0; a && i < API_N_LAYERS; i++) {
            if (!(m & (1u << i))) continue;
            cJSON *s = cJSON_CreateString(api_layer_names[i]);
            if (!cJSON_AddItemToArray(a, s)) {
                cJSON_Delete(s);
                cJSON_Delete(a);
                return NULL;
            }
        }
        return a;
    }
    case K_BOOL: return cJSON_CreateBool(api_get_bool(p, fd->off));
    }
    return NULL;
}

/* Add item as name (dotted: into the section object, made when its first field comes). */
static bool add_field(cJSON *root, const char *name, cJSON *item) {
    const char *dot = strchr(name, '.');
    if (!item) return false;
    cJSON *parent = root;
    if (dot) {
        char sec[64];
        snprintf(sec, sizeof sec, "%.*s", (int)(dot - name), name);
        parent = cJSON_GetObjectItemCaseSensitive(root, sec);
        if (!parent) {
            parent = cJSON_CreateObject();
            if (!cJSON_AddItemToObject(root, sec, parent)) {
                cJSON_Delete(parent);
                cJSON_Delete(item);
                return false;
            }
        }
        name = dot + 1;
    }
    if (cJSON_AddItemToObject(parent, name, item)) return true;
    cJSON_Delete(item);
    return false;
}

/* Fields in table order, sections where their first field is: the shape of API.md. */
char *api_params_to_json(const nc_frame_params *p) {
    char *out = NULL;
    cJSON *root = cJSON_CreateObject();
    bool ok = root != NULL;
    for (int f = 0; ok && f < F_COUNT; f++)
        ok = add_field(root, api_fields[f].json, field_json(p, (api_fid)f));
    if (ok) out = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    return out;
}
