/* api_params.c — the request model's table: one row per parameter (names, kind, range, and
 * where it lives in nc_frame_params), the defaults, the generic copy / compare / reset of a
 * field, the typed stores both parsers write through, and validation. Sits between the HTTP
 * adapter (server/) or the CLI and the render queue: whatever a client sends passes through
 * here. The parsers are api_query.c and api_json.c, output api_canonical.c (see api_int.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api_int.h"

#define MEMBER(m) .off = offsetof(nc_frame_params, m), .size = sizeof(((nc_frame_params *)0)->m)
#define HAS(m) .has1 = offsetof(nc_frame_params, m) + 1
#define AUX(m)                                                                                     \
    .aux1 = offsetof(nc_frame_params, m) + 1, .aux_size = sizeof(((nc_frame_params *)0)->m)
#define RANGE(lo, hi) .min = (lo), .max = (hi)
#define NAMES(t, n) .names = (t), .nnames = (n)

const api_field api_fields[F_COUNT] = {
    [F_WIDTH] = {"width", "width", K_INT, RANGE(API_WIDTH_MIN, API_WIDTH_MAX), MEMBER(width)},
    [F_HEIGHT] = {"height", "height", K_INT, RANGE(API_HEIGHT_MIN, API_HEIGHT_MAX), MEMBER(height)},
    [F_SCENE] = {"scene", "scene", K_ENUM, NAMES(nc_scene_names, NC_SCENE_COUNT), MEMBER(scene)},
    [F_PRESET] = {"preset", "camera.preset", K_ENUM, NAMES(nc_preset_names, NC_PRESET_COUNT),
                  MEMBER(preset)},
    [F_CAM_POS] = {"cam_pos", "camera.position", K_VEC3, MEMBER(cam_pos), HAS(has_cam_pos)},
    [F_CAM_TARGET] = {"cam_target", "camera.target", K_VEC3, MEMBER(cam_target),
                      HAS(has_cam_target)},
    [F_FOV] = {"fov", "camera.fov", K_NUM, RANGE(API_FOV_MIN, API_FOV_MAX), MEMBER(fov_deg),
               HAS(has_fov)},
    [F_FOCUS] = {"focus", "lens.focus_distance", K_NUM, RANGE(API_FOCUS_MIN, API_FOCUS_MAX),
                 MEMBER(focus_m), HAS(has_focus)},
    [F_FSTOP] = {"fstop", "lens.f_stop", K_NUM, RANGE(API_FSTOP_MIN, API_FSTOP_MAX), MEMBER(fstop)},
    [F_FOCAL] = {"focal_length", "lens.focal_length_mm", K_NUM, RANGE(API_FOCAL_MIN, API_FOCAL_MAX),
                 MEMBER(focal_length_mm), HAS(has_focal_length)},
    [F_BOKEH] = {"bokeh", "lens.bokeh", K_BOKEH, RANGE(API_BLADES_MIN, API_BLADES_MAX),
                 MEMBER(bokeh), AUX(bokeh_blades)},
    [F_EV100] = {"ev100", "exposure.ev100", K_EV100, RANGE(API_EV100_MIN, API_EV100_MAX),
                 MEMBER(ev100), HAS(has_ev100), AUX(ev100_auto)},
    [F_EFFECTS] = {"effects", "effects", K_EFFECTS, NAMES(nc_effect_names, NC_FX_COUNT),
                   MEMBER(effects)},
    [F_TIME] = {"time", "time", K_NUM, RANGE(API_TIME_MIN, API_TIME_MAX), MEMBER(time_s)},
    [F_SEED] = {"seed", "seed", K_UINT, RANGE(0, 4294967295.0), MEMBER(seed)},
    [F_ACCUM] = {"accumulate", "accumulate", K_INT, RANGE(API_ACCUM_MIN, API_ACCUM_MAX),
                 MEMBER(accumulate)},
    [F_VIEW] = {"view", "output.view", K_ENUM, NAMES(nc_view_names, NC_VIEW_COUNT), MEMBER(view)},
    [F_FORMAT] = {"format", "output.format", K_ENUM, NAMES(nc_format_names, NC_FORMAT_COUNT),
                  MEMBER(format)},
    [F_QUALITY] = {"quality", "output.quality", K_INT, RANGE(API_QUALITY_MIN, API_QUALITY_MAX),
                   MEMBER(quality)},
    [F_EXRC] = {"exr_compression", "output.exr_compression", K_ENUM,
                NAMES(nc_exr_compression_names, NC_EXR_COMPRESSION_COUNT), MEMBER(exr_compression)},
    [F_LAYERS] = {"layers", "output.layers", K_LAYERS, MEMBER(exr_layers)},
    [F_ANIMATE] = {"animate", "animate", K_BOOL, MEMBER(animate)},
    [F_FPS] = {"fps", "fps", K_INT, RANGE(API_FPS_MIN, API_FPS_MAX), MEMBER(fps)},
    [F_BOKEH_ROT] = {"bokeh_rotation", "lens.bokeh_rotation", K_NUM,
                     RANGE(API_BOKEH_ROTATION_MIN, API_BOKEH_ROTATION_MAX),
                     MEMBER(bokeh_rotation_deg)},
    [F_REFINE] = {"refine", "stream.refine", K_INT, RANGE(API_REFINE_MIN, API_REFINE_MAX),
                  MEMBER(refine)},
    [F_MIN_SCALE] = {"min_scale", "stream.min_scale", K_NUM,
                     RANGE(API_MIN_SCALE_MIN, API_MIN_SCALE_MAX), MEMBER(min_scale)},
};

/* K_ENUM and K_BOKEH values are read and written as int32_t: the enums must be that size. */
_Static_assert(sizeof(nc_scene_id) == 4 && sizeof(nc_preset) == 4 && sizeof(nc_view) == 4 &&
                   sizeof(nc_format) == 4 && sizeof(nc_exr_compression) == 4 &&
                   sizeof(nc_bokeh_shape) == 4,
               "enums of nc_frame_params are accessed as 32-bit integers");
_Static_assert(F_COUNT <= 32, "api_pctx keeps one bit per field in a uint32_t");

const char *const api_layer_names[API_N_LAYERS] = {"rgba", "z", "n", "albedo", "coc"};

const char *api_fname(const api_pctx *c, api_fid f) {
    return c->json ? api_fields[f].json : api_fields[f].query;
}

/* ---------------------------------------------------------------- typed member access */

/* Members are reached through the row's offsets with memcpy, which the compiler turns into
 * plain loads and stores and which never breaks the aliasing rules. */
static const void *at(const nc_frame_params *p, size_t off) { return (const char *)p + off; }
static void *at_w(nc_frame_params *p, size_t off) { return (char *)p + off; }

double api_get_num(const nc_frame_params *p, size_t off) {
    double v;
    memcpy(&v, at(p, off), sizeof v);
    return v;
}

int32_t api_get_i32(const nc_frame_params *p, size_t off) {
    int32_t v;
    memcpy(&v, at(p, off), sizeof v);
    return v;
}

uint32_t api_get_u32(const nc_frame_params *p, size_t off) {
    uint32_t v;
    memcpy(&v, at(p, off), sizeof v);
    return v;
}

bool api_get_bool(const nc_frame_params *p, size_t off) {
    bool v;
    memcpy(&v, at(p, off), sizeof v);
    return v;
}

static void set_num(nc_frame_params *p, size_t off, double v) {
    memcpy(at_w(p, off), &v, sizeof v);
}
static void set_i32(nc_frame_params *p, size_t off, int32_t v) {
    memcpy(at_w(p, off), &v, sizeof v);
}
static void set_u32(nc_frame_params *p, size_t off, uint32_t v) {
    memcpy(at_w(p, off), &v, sizeof v);
}
static void set_bool(nc_frame_params *p, size_t off, bool v) { memcpy(at_w(p, off), &v, sizeof v); }

/* ---------------------------------------------------------------- generic field operations */

bool api_field_has(const nc_frame_params *p, api_fid f) {
    return !api_fields[f].has1 || api_get_bool(p, api_fields[f].has1 - 1);
}

void api_field_copy(nc_frame_params *dst, const nc_frame_params *src, api_fid f) {
    const api_field *fd = &api_fields[f];
    memcpy(at_w(dst, fd->off), at(src, fd->off), fd->size);
    if (fd->has1) memcpy(at_w(dst, fd->has1 - 1), at(src, fd->has1 - 1), sizeof(bool));
    if (fd->aux1) memcpy(at_w(dst, fd->aux1 - 1), at(src, fd->aux1 - 1), fd->aux_size);
}

bool api_field_equal(const nc_frame_params *a, const nc_frame_params *b, api_fid f) {
    const api_field *fd = &api_fields[f];
    bool has = api_field_has(a, f);
    if (has != api_field_has(b, f)) return false;
    if (!has) return true;
    switch (fd->kind) {
    case K_NUM: return api_get_num(a, fd->off) == api_get_num(b, fd->off);
    case K_VEC3:
        for (size_t i = 0; i < 3; i++)
            if (api_get_num(a, fd->off + i * sizeof(double)) !=
                api_get_num(b, fd->off + i * sizeof(double)))
                return false;
        return true;
    case K_EV100: {
        bool au = api_get_bool(a, fd->aux1 - 1);
        if (au != api_get_bool(b, fd->aux1 - 1)) return false;
        return au || api_get_num(a, fd->off) == api_get_num(b, fd->off);
    }
    case K_BOKEH:
        return api_get_i32(a, fd->off) == api_get_i32(b, fd->off) &&
               api_get_i32(a, fd->aux1 - 1) == api_get_i32(b, fd->aux1 - 1);
    case K_BOOL: return api_get_bool(a, fd->off) == api_get_bool(b, fd->off);
    case K_INT:
    case K_UINT:
    case K_ENUM:
    case K_EFFECTS:
    case K_LAYERS: return api_get_u32(a, fd->off) == api_get_u32(b, fd->off);
    }
    return true;
}

void api_field_reset(nc_frame_params *p, api_fid f) {
    nc_frame_params d;
    api_params_defaults(&d);
    api_field_copy(p, &d, f);
}

void api_params_defaults(nc_frame_params *p) {
    memset(p, 0, sizeof *p);
    p->width = API_WIDTH_DEFAULT;
    p->height = API_HEIGHT_DEFAULT;
    p->scene = NC_SCENE_STREET;
    p->preset = NC_PRESET_CLOSEUP;
    p->fstop = API_FSTOP_DEFAULT;
    p->bokeh = NC_BOKEH_HEXAGON;
    p->bokeh_blades = 6;
    p->bokeh_rotation_deg = API_BOKEH_ROTATION_DEFAULT;
    p->effects = NC_FX_ALL;
    p->time_s = 0;
    p->seed = 0;
    p->accumulate = 1;
    p->view = NC_VIEW_FINAL;
    p->format = NC_FORMAT_PNG;
    p->quality = API_QUALITY_DEFAULT;
    p->exr_compression = NC_EXR_ZIP;
    p->exr_layers = NC_LAYER_ALL;
    p->animate = false;
    p->fps = API_FPS_DEFAULT;
    p->refine = API_REFINE_DEFAULT;
    p->min_scale = API_MIN_SCALE_DEFAULT;
}

/* ---------------------------------------------------------------- small helpers */

size_t api_utf8_seq_len(const unsigned char *s, size_t n) {
    unsigned char c = s[0];
    if (c < 0x80) return 1;
    size_t need;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) need = 1;
    else if (c == 0xE0) need = 2, lo = 0xA0; /* no overlong 3-byte forms */
    else if (c == 0xED) need = 2, hi = 0x9F; /* no UTF-16 surrogates */
    else if (c >= 0xE1 && c <= 0xEF) need = 2;
    else if (c == 0xF0) need = 3, lo = 0x90; /* no overlong 4-byte forms */
    else if (c == 0xF4) need = 3, hi = 0x8F; /* nothing above U+10FFFF */
    else if (c >= 0xF1 && c <= 0xF3) need = 3;
    else return 0;
    if (n < need + 1) return 0;
    if (s[1] < lo || s[1] > hi) return 0;
    for (size_t i = 2; i <= need; i++)
        if (s[i] < 0x80 || s[i] > 0xBF) return 0;
    return need + 1;
}

bool api_utf8_valid(const char *s, size_t n) {
    const unsigned char *u = (const unsigned char *)s;
    for (size_t i = 0; i < n;) {
        size_t k = api_utf8_seq_len(u + i, n - i);
        if (!k) return false;
        i += k;
    }
    return true;
}

bool api_eq_n(const char *s, size_t n, const char *lit) {
    size_t m = strlen(lit);
    return n == m && memcmp(s, lit, n) == 0;
}

static bool eq_n_nocase(const char *s, size_t n, const char *lit) {
    if (strlen(lit) != n) return false;
    for (size_t i = 0; i < n; i++) {
        char a = s[i], b = lit[i];
        if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
        if (a != b) return false;
    }
    return true;
}

static double nz(double v) { return v == 0 ? 0.0 : v; } /* drop the sign of zero */

/* No whitespace, no nan/inf/hex; s[0..n) need not be NUL-terminated. */
int api_parse_double(const char *s, size_t n, double *out) {
    if (n == 0 || n > API_VALUE_MAX) return 1;
    bool digit = false;
    for (size_t i = 0; i < n; i++) {
        char ch = s[i];
        if (ch >= '0' && ch <= '9') digit = true;
        else if (ch != '+' && ch != '-' && ch != '.' && ch != 'e' && ch != 'E') return 1;
    }
    if (!digit || s[0] == 'e' || s[0] == 'E') return 1;
    char buf[API_VALUE_MAX + 1];
    memcpy(buf, s, n);
    buf[n] = '\0';
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (end != buf + n) return 1;
    /* Underflow (ERANGE with a tiny result) is fine: the value is representable enough and
     * printing it back must re-parse. Overflow is not. */
    if (!isfinite(v)) return 2;
    *out = v;
    return 0;
}

/* Saturating beyond long long lets the range check reject the value with its usual message. */
int api_parse_int(const char *s, size_t n, double *out) {
    if (n == 0 || n > API_VALUE_MAX) return 1;
    size_t i = (s[0] == '+' || s[0] == '-') ? 1 : 0;
    if (i == n) return 1;
    for (size_t j = i; j < n; j++)
        if (s[j] < '0' || s[j] > '9') return 1;
    char buf[API_VALUE_MAX + 1];
    memcpy(buf, s, n);
    buf[n] = '\0';
    errno = 0;
    long long v = strtoll(buf, NULL, 10);
    if (errno == ERANGE) *out = s[0] == '-' ? -HUGE_VAL : HUGE_VAL;
    else *out = (double)v;
    return 0;
}

void api_join_name(char *out, size_t cap, const char *a, const char *b) {
    size_t la = strnlen(a, cap - 1);
    memcpy(out, a, la);
    size_t o = la;
    if (o + 1 < cap) out[o++] = '.';
    size_t lb = strnlen(b, cap - 1 - o);
    memcpy(out + o, b, lb);
    out[o + lb] = '\0';
}

void api_whole_request_error(api_errors *e, const char *fmt, long arg) {
    if (e->status == 0) {
        e->status = 400;
        snprintf(e->title, sizeof e->title, "%s", "Invalid request parameters");
    }
    snprintf(e->detail, sizeof e->detail, fmt, arg);
}

/* ---------------------------------------------------------------- typed stores */

static bool range_ok(api_fid f, double v) {
    return v >= api_fields[f].min && v <= api_fields[f].max;
}

void api_store_int(api_pctx *c, api_fid f, double v) {
    const api_field *fd = &api_fields[f];
    if (!range_ok(f, v)) {
        API_FAIL(c, f, "must be between %.0f and %.0f", fd->min, fd->max);
        return;
    }
    if (fd->kind == K_UINT) set_u32(c->p, fd->off, (uint32_t)v);
    else set_i32(c->p, fd->off, (int32_t)v);
}

/* Also the number form of K_EV100, which clears its auto flag. */
void api_store_num(api_pctx *c, api_fid f, double v) {
    const api_field *fd = &api_fields[f];
    if (!isfinite(v)) {
        API_FAIL(c, f, "must be a finite number");
        return;
    }
    if (!range_ok(f, v)) {
        API_FAIL(c, f, "must be between %g and %g", fd->min, fd->max);
        return;
    }
    if (fd->has1) set_bool(c->p, fd->has1 - 1, true);
    if (fd->kind == K_EV100) set_bool(c->p, fd->aux1 - 1, false);
    set_num(c->p, fd->off, nz(v));
}

void api_store_vec3(api_pctx *c, api_fid f, const double v[3]) {
    const api_field *fd = &api_fields[f];
    for (int i = 0; i < 3; i++)
        if (!isfinite(v[i])) {
            API_FAIL(c, f, "must be three finite numbers");
            return;
        }
    for (size_t i = 0; i < 3; i++) set_num(c->p, fd->off + i * sizeof(double), nz(v[i]));
    set_bool(c->p, fd->has1 - 1, true);
}

void api_store_enum(api_pctx *c, api_fid f, const char *s, size_t n) {
    const api_field *fd = &api_fields[f];
    for (int i = 0; i < fd->nnames; i++) {
        if (!api_eq_n(s, n, fd->names[i])) continue;
        set_i32(c->p, fd->off, i);
        return;
    }
    char list[160];
    size_t o = 0;
    list[0] = '\0';
    for (int i = 0; i < fd->nnames && o < sizeof list; i++)
        o += (size_t)snprintf(list + o, sizeof list - o, "%s%s", i ? ", " : "", fd->names[i]);
    API_FAIL(c, f, "must be one of %s", list);
}

void api_store_bokeh(api_pctx *c, api_fid f, const char *s, size_t n) {
    const api_field *fd = &api_fields[f];
    int shape = -1, blades = 0;
    if (api_eq_n(s, n, "circle")) shape = NC_BOKEH_CIRCLE, blades = 0;
    else if (api_eq_n(s, n, "hexagon")) shape = NC_BOKEH_HEXAGON, blades = 6;
    else if (api_eq_n(s, n, "octagon")) shape = NC_BOKEH_OCTAGON, blades = 8;
    else if (n > 7 && memcmp(s, "blades:", 7) == 0) {
        double v;
        if (api_parse_int(s + 7, n - 7, &v) != 0) {
            API_FAIL(c, f, "blades:N needs an integer N");
        } else if (!range_ok(f, v)) {
            API_FAIL(c, f, "blades:N needs N between %d and %d", API_BLADES_MIN, API_BLADES_MAX);
        } else {
            shape = NC_BOKEH_BLADES, blades = (int)v;
        }
    } else {
        API_FAIL(c, f, "must be circle, hexagon, octagon or blades:N (N %d..%d)", API_BLADES_MIN,
                 API_BLADES_MAX);
    }
    if (shape < 0) return;
    set_i32(c->p, fd->off, shape);
    set_i32(c->p, fd->aux1 - 1, blades);
}

void api_store_ev100_auto(api_pctx *c, api_fid f) {
    const api_field *fd = &api_fields[f];
    set_bool(c->p, fd->has1 - 1, true);
    set_bool(c->p, fd->aux1 - 1, true);
    set_num(c->p, fd->off, 0);
}

void api_store_bool(api_pctx *c, api_fid f, bool v) { set_bool(c->p, api_fields[f].off, v); }

void api_store_mask(api_pctx *c, api_fid f, uint32_t m) { set_u32(c->p, api_fields[f].off, m); }

int api_effect_index(api_fid f, const char *s, size_t n) {
    for (int i = 0; i < api_fields[f].nnames; i++)
        if (api_eq_n(s, n, api_fields[f].names[i])) return i;
    return -1;
}

/* `all`, `none`, `+name`, `-name`, `name`, applied in order onto the current mask. A leading
 * space counts as `+`: a literal `+` in a query string decodes to a space, and no effect name
 * starts with one. */
void api_store_effects_list(api_pctx *c, api_fid f, const char *s, size_t n) {
    const api_field *fd = &api_fields[f];
    uint32_t all = (uint32_t)((1ull << fd->nnames) - 1u);
    uint32_t m = api_get_u32(c->p, fd->off);
    bool bad = false;
    size_t i = 0;
    for (;;) {
        const char *comma = memchr(s + i, ',', n - i);
        size_t end = comma ? (size_t)(comma - s) : n;
        const char *t = s + i;
        size_t tn = end - i;
        if (tn == 0) {
            API_FAIL(c, f, "empty effect name in list");
            bad = true;
        } else if (api_eq_n(t, tn, "all")) {
            m = all;
        } else if (api_eq_n(t, tn, "none")) {
            m = 0;
        } else {
            bool on = true;
            if (t[0] == '+' || t[0] == ' ' || t[0] == '-') {
                on = t[0] != '-';
                t++, tn--;
            }
            int k = api_effect_index(f, t, tn);
            if (k < 0) {
                API_FAIL(c, f, "unknown effect \"%.*s\"", (int)(tn > 48 ? 48 : tn), t);
                bad = true;
            } else if (on) {
                m |= 1u << k;
            } else {
                m &= ~(1u << k);
            }
        }
        if (!comma) break;
        i = end + 1;
    }
    if (!bad) api_store_mask(c, f, m);
}

int api_layer_index(const char *s, size_t n) {
    for (int i = 0; i < API_N_LAYERS; i++)
        if (eq_n_nocase(s, n, api_layer_names[i])) return i;
    return -1;
}

void api_store_layers_list(api_pctx *c, api_fid f, const char *s, size_t n) {
    uint32_t m = 0;
    size_t i = 0;
    for (;;) {
        const char *comma = memchr(s + i, ',', n - i);
        size_t end = comma ? (size_t)(comma - s) : n;
        int k = api_layer_index(s + i, end - i);
        if (k < 0) {
            API_FAIL(c, f, "must be a comma list of rgba, z, n, albedo, coc");
            return;
        }
        m |= 1u << k;
        if (!comma) break;
        i = end + 1;
    }
    api_store_mask(c, f, m);
}

/* ---------------------------------------------------------------- validation */

static bool has_error(const api_errors *e, const char *name) {
    for (int i = 0; i < e->count; i++)
        if (strcmp(e->params[i].name, name) == 0) return true;
    return false;
}

/* Report once per name: a field that already failed to parse is not blamed again. */
#define VFAIL(c, f, ...)                                                                           \
    do {                                                                                           \
        if (!has_error((c)->e, api_fname((c), (f)))) API_FAIL((c), (f), __VA_ARGS__);              \
    } while (0)

static void check_num(api_pctx *c, api_fid f, bool has, double v) {
    if (has && !(isfinite(v) && range_ok(f, v)))
        VFAIL(c, f, "must be between %g and %g", api_fields[f].min, api_fields[f].max);
}

static void check_bokeh(api_pctx *c, api_fid f, int shape, int32_t blades) {
    switch (shape) {
    case NC_BOKEH_CIRCLE:
        if (blades != 0) VFAIL(c, f, "circle has 0 blades");
        break;
    case NC_BOKEH_HEXAGON:
        if (blades != 6) VFAIL(c, f, "hexagon has 6 blades");
        break;
    case NC_BOKEH_OCTAGON:
        if (blades != 8) VFAIL(c, f, "octagon has 8 blades");
        break;
    case NC_BOKEH_BLADES:
        if (!range_ok(f, blades))
            VFAIL(c, f, "blades:N needs N between %d and %d", API_BLADES_MIN, API_BLADES_MAX);
        break;
    default: VFAIL(c, f, "not a bokeh shape"); break;
    }
}

/* Field f of c->p on its own: range, listed name, finite numbers. */
static void check_field(api_pctx *c, api_fid f) {
    const api_field *fd = &api_fields[f];
    const nc_frame_params *p = c->p;
    bool has = api_field_has(p, f);
    switch (fd->kind) {
    case K_INT:
    case K_UINT: {
        double v = fd->kind == K_INT ? (double)api_get_i32(p, fd->off) : api_get_u32(p, fd->off);
        if (!range_ok(f, v)) VFAIL(c, f, "must be between %.0f and %.0f", fd->min, fd->max);
        break;
    }
    case K_NUM: check_num(c, f, has, api_get_num(p, fd->off)); break;
    case K_VEC3:
        for (size_t i = 0; has && i < 3; i++)
            if (!isfinite(api_get_num(p, fd->off + i * sizeof(double))))
                VFAIL(c, f, "must be finite");
        break;
    case K_ENUM: {
        int32_t v = api_get_i32(p, fd->off);
        if (v < 0 || v >= fd->nnames) VFAIL(c, f, "not a listed name");
        break;
    }
    case K_BOKEH: check_bokeh(c, f, api_get_i32(p, fd->off), api_get_i32(p, fd->aux1 - 1)); break;
    case K_EV100: {
        bool au = api_get_bool(p, fd->aux1 - 1);
        if (au && !has) VFAIL(c, f, "auto is set but has_ev100 is not");
        check_num(c, f, has && !au, api_get_num(p, fd->off));
        break;
    }
    case K_EFFECTS:
        if (api_get_u32(p, fd->off) & ~(uint32_t)((1ull << fd->nnames) - 1u))
            VFAIL(c, f, "unknown effect bits");
        break;
    case K_LAYERS: {
        uint32_t m = api_get_u32(p, fd->off);
        if (m == 0 || (m & ~(uint32_t)NC_LAYER_ALL))
            VFAIL(c, f, "must name at least one of rgba, z, n, albedo, coc");
        break;
    }
    case K_BOOL: break;
    }
}

void api_validate_ctx(api_pctx *c) {
    const nc_frame_params *p = c->p;
    for (int f = 0; f < F_COUNT; f++) check_field(c, (api_fid)f);

    /* Cross-field rules. */
    if ((long long)p->width * p->height > API_PIXELS_MAX) {
        VFAIL(c, F_WIDTH, "width x height must be at most %ld pixels", (long)API_PIXELS_MAX);
        VFAIL(c, F_HEIGHT, "width x height must be at most %ld pixels", (long)API_PIXELS_MAX);
    }
    if (p->has_cam_pos && p->has_cam_target && p->cam_pos[0] == p->cam_target[0] &&
        p->cam_pos[1] == p->cam_target[1] && p->cam_pos[2] == p->cam_target[2])
        VFAIL(c, F_CAM_TARGET, "must differ from %s", api_fname(c, F_CAM_POS));
    if (p->has_fov && p->has_focal_length) {
        VFAIL(c, F_FOV, "give either %s or %s", api_fname(c, F_FOV), api_fname(c, F_FOCAL));
        VFAIL(c, F_FOCAL, "give either %s or %s", api_fname(c, F_FOV), api_fname(c, F_FOCAL));
    }
}

bool api_params_validate(const nc_frame_params *p, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    int before = e->count + e->dropped;
    api_pctx c = {(nc_frame_params *)p, e, 400, false, 0, 0}; /* validation only reads c.p */
    api_validate_ctx(&c);
    return e->count + e->dropped == before && e->status == 0;
}
