/* api_params.c — the request model: defaults, the query-string / CLI / JSON parsers, validation,
 * canonical form and JSON output of nc_frame_params. Sits between the HTTP adapter (server/) or
 * the CLI and the render queue: whatever a client sends passes through here first.
 *
 * Every parameter is one row of `fields[]` (query name, dotted JSON name, kind, range from
 * api_limits.h). Both parsers turn their input into a typed value and hand it to the same
 * store_* function, which range-checks and writes it, so the query string and JSON cannot
 * drift apart. All parsers work on (pointer, length) input and never read past it. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nc_params.h"

typedef enum fid {
    F_WIDTH,
    F_HEIGHT,
    F_SCENE,
    F_PRESET,
    F_CAM_POS,
    F_CAM_TARGET,
    F_FOV,
    F_FOCUS,
    F_FSTOP,
    F_FOCAL,
    F_BOKEH,
    F_EV100,
    F_EFFECTS,
    F_TIME,
    F_SEED,
    F_ACCUM,
    F_VIEW,
    F_FORMAT,
    F_QUALITY,
    F_EXRC,
    F_LAYERS,
    F_ANIMATE,
    F_FPS,
    F_BOKEH_ROT,
    F_COUNT
} fid;

typedef enum kind {
    K_INT,
    K_NUM,
    K_VEC3,
    K_ENUM,
    K_BOKEH,
    K_EV100,
    K_EFFECTS,
    K_LAYERS,
    K_BOOL
} kind;

typedef struct field {
    const char *query; /* query-string and CLI name */
    const char *json;  /* dotted JSON name: "width", "camera.fov" */
    kind kind;
    double min, max; /* K_INT, K_NUM, K_EV100 */
    const char *const *names;
    int nnames; /* K_ENUM */
} field;

/* The order of this table is the order of the canonical form: never reorder, only append. */
static const field fields[F_COUNT] = {
    [F_WIDTH] = {"width", "width", K_INT, API_WIDTH_MIN, API_WIDTH_MAX, NULL, 0},
    [F_HEIGHT] = {"height", "height", K_INT, API_HEIGHT_MIN, API_HEIGHT_MAX, NULL, 0},
    [F_SCENE] = {"scene", "scene", K_ENUM, 0, 0, nc_scene_names, NC_SCENE_COUNT},
    [F_PRESET] = {"preset", "camera.preset", K_ENUM, 0, 0, nc_preset_names, NC_PRESET_COUNT},
    [F_CAM_POS] = {"cam_pos", "camera.position", K_VEC3, 0, 0, NULL, 0},
    [F_CAM_TARGET] = {"cam_target", "camera.target", K_VEC3, 0, 0, NULL, 0},
    [F_FOV] = {"fov", "camera.fov", K_NUM, API_FOV_MIN, API_FOV_MAX, NULL, 0},
    [F_FOCUS] = {"focus", "lens.focus_distance", K_NUM, API_FOCUS_MIN, API_FOCUS_MAX, NULL, 0},
    [F_FSTOP] = {"fstop", "lens.f_stop", K_NUM, API_FSTOP_MIN, API_FSTOP_MAX, NULL, 0},
    [F_FOCAL] = {"focal_length", "lens.focal_length_mm", K_NUM, API_FOCAL_MIN, API_FOCAL_MAX, NULL,
                 0},
    [F_BOKEH] = {"bokeh", "lens.bokeh", K_BOKEH, API_BLADES_MIN, API_BLADES_MAX, NULL, 0},
    [F_EV100] = {"ev100", "exposure.ev100", K_EV100, API_EV100_MIN, API_EV100_MAX, NULL, 0},
    [F_EFFECTS] = {"effects", "effects", K_EFFECTS, 0, 0, nc_effect_names, NC_FX_COUNT},
    [F_TIME] = {"time", "time", K_NUM, API_TIME_MIN, API_TIME_MAX, NULL, 0},
    [F_SEED] = {"seed", "seed", K_INT, 0, 4294967295.0, NULL, 0},
    [F_ACCUM] = {"accumulate", "accumulate", K_INT, API_ACCUM_MIN, API_ACCUM_MAX, NULL, 0},
    [F_VIEW] = {"view", "output.view", K_ENUM, 0, 0, nc_view_names, NC_VIEW_COUNT},
    [F_FORMAT] = {"format", "output.format", K_ENUM, 0, 0, nc_format_names, NC_FORMAT_COUNT},
    [F_QUALITY] = {"quality", "output.quality", K_INT, API_QUALITY_MIN, API_QUALITY_MAX, NULL, 0},
    [F_EXRC] = {"exr_compression", "output.exr_compression", K_ENUM, 0, 0, nc_exr_compression_names,
                NC_EXR_COMPRESSION_COUNT},
    [F_LAYERS] = {"layers", "output.layers", K_LAYERS, 0, 0, NULL, 0},
    [F_ANIMATE] = {"animate", "animate", K_BOOL, 0, 0, NULL, 0},
    [F_FPS] = {"fps", "fps", K_INT, API_FPS_MIN, API_FPS_MAX, NULL, 0},
    [F_BOKEH_ROT] = {"bokeh_rotation", "lens.bokeh_rotation", K_NUM, API_BOKEH_ROTATION_MIN,
                     API_BOKEH_ROTATION_MAX, NULL, 0},
};

static const char *const json_sections[] = {"camera", "lens", "exposure", "output"};
#define N_SECTIONS ((int)(sizeof json_sections / sizeof json_sections[0]))

/* EXR layer group names, in NC_LAYER_* bit order. */
static const char *const layer_names[] = {"rgba", "z", "n", "albedo", "coc"};
#define N_LAYERS 5

/* One parse in progress. */
typedef struct pctx {
    nc_frame_params *p;
    api_errors *e;
    int status;      /* 400 for query / CLI, 422 for JSON values */
    bool json;       /* name parameters by their dotted JSON names */
    uint32_t seen;   /* fields given so far, bit per fid */
    uint32_t dupped; /* fields already reported as given twice */
} pctx;

static const char *fname(const pctx *c, fid f) {
    return c->json ? fields[f].json : fields[f].query;
}

#define FAIL(c, f, ...) api_errors_add((c)->e, (c)->status, fname((c), (f)), __VA_ARGS__)

/* ---------------------------------------------------------------- small helpers */

static size_t utf8_seq_len(const unsigned char *s, size_t n) {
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

static bool utf8_valid(const char *s, size_t n) {
    const unsigned char *u = (const unsigned char *)s;
    for (size_t i = 0; i < n;) {
        size_t k = utf8_seq_len(u + i, n - i);
        if (!k) return false;
        i += k;
    }
    return true;
}

static bool eq_n(const char *s, size_t n, const char *lit) {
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

/* Strict decimal number: the whole of s[0..n) (NUL-terminated at n), no whitespace, no
 * nan/inf/hex. Returns 0 ok, 1 not a number, 2 overflows a double. */
static int parse_double(const char *s, size_t n, double *out) {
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

/* Strict decimal integer, optional sign. 0 ok (value in *out, saturated to +-inf beyond
 * long long so the range check rejects it), 1 not an integer. */
static int parse_int(const char *s, size_t n, double *out) {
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

static void join_name(char *out, size_t cap, const char *a, const char *b) {
    size_t la = strnlen(a, cap - 1);
    memcpy(out, a, la);
    size_t o = la;
    if (o + 1 < cap) out[o++] = '.';
    size_t lb = strnlen(b, cap - 1 - o);
    memcpy(out + o, b, lb);
    out[o + lb] = '\0';
}

/* ---------------------------------------------------------------- per-field copy / compare */

/* Copy field f from src to dst (all struct members the field owns). */
static void copy_field(nc_frame_params *dst, const nc_frame_params *src, fid f) {
    switch (f) {
    case F_WIDTH: dst->width = src->width; break;
    case F_HEIGHT: dst->height = src->height; break;
    case F_SCENE: dst->scene = src->scene; break;
    case F_PRESET: dst->preset = src->preset; break;
    case F_CAM_POS:
        dst->has_cam_pos = src->has_cam_pos;
        memcpy(dst->cam_pos, src->cam_pos, sizeof dst->cam_pos);
        break;
    case F_CAM_TARGET:
        dst->has_cam_target = src->has_cam_target;
        memcpy(dst->cam_target, src->cam_target, sizeof dst->cam_target);
        break;
    case F_FOV: dst->has_fov = src->has_fov, dst->fov_deg = src->fov_deg; break;
    case F_FOCUS: dst->has_focus = src->has_focus, dst->focus_m = src->focus_m; break;
    case F_FSTOP: dst->fstop = src->fstop; break;
    case F_FOCAL:
        dst->has_focal_length = src->has_focal_length, dst->focal_length_mm = src->focal_length_mm;
        break;
    case F_BOKEH: dst->bokeh = src->bokeh, dst->bokeh_blades = src->bokeh_blades; break;
    case F_EV100:
        dst->has_ev100 = src->has_ev100, dst->ev100_auto = src->ev100_auto, dst->ev100 = src->ev100;
        break;
    case F_EFFECTS: dst->effects = src->effects; break;
    case F_TIME: dst->time_s = src->time_s; break;
    case F_SEED: dst->seed = src->seed; break;
    case F_ACCUM: dst->accumulate = src->accumulate; break;
    case F_VIEW: dst->view = src->view; break;
    case F_FORMAT: dst->format = src->format; break;
    case F_QUALITY: dst->quality = src->quality; break;
    case F_EXRC: dst->exr_compression = src->exr_compression; break;
    case F_LAYERS: dst->exr_layers = src->exr_layers; break;
    case F_ANIMATE: dst->animate = src->animate; break;
    case F_FPS: dst->fps = src->fps; break;
    case F_BOKEH_ROT: dst->bokeh_rotation_deg = src->bokeh_rotation_deg; break;
    case F_COUNT: break;
    }
}

/* Whether field f means the same in a and b (values behind a cleared has_* flag are ignored). */
static bool field_equal(const nc_frame_params *a, const nc_frame_params *b, fid f) {
    switch (f) {
    case F_WIDTH: return a->width == b->width;
    case F_HEIGHT: return a->height == b->height;
    case F_SCENE: return a->scene == b->scene;
    case F_PRESET: return a->preset == b->preset;
    case F_CAM_POS:
        return a->has_cam_pos == b->has_cam_pos &&
               (!a->has_cam_pos ||
                (a->cam_pos[0] == b->cam_pos[0] && a->cam_pos[1] == b->cam_pos[1] &&
                 a->cam_pos[2] == b->cam_pos[2]));
    case F_CAM_TARGET:
        return a->has_cam_target == b->has_cam_target &&
               (!a->has_cam_target ||
                (a->cam_target[0] == b->cam_target[0] && a->cam_target[1] == b->cam_target[1] &&
                 a->cam_target[2] == b->cam_target[2]));
    case F_FOV: return a->has_fov == b->has_fov && (!a->has_fov || a->fov_deg == b->fov_deg);
    case F_FOCUS:
        return a->has_focus == b->has_focus && (!a->has_focus || a->focus_m == b->focus_m);
    case F_FSTOP: return a->fstop == b->fstop;
    case F_FOCAL:
        return a->has_focal_length == b->has_focal_length &&
               (!a->has_focal_length || a->focal_length_mm == b->focal_length_mm);
    case F_BOKEH: return a->bokeh == b->bokeh && a->bokeh_blades == b->bokeh_blades;
    case F_EV100:
        return a->has_ev100 == b->has_ev100 &&
               (!a->has_ev100 ||
                (a->ev100_auto == b->ev100_auto && (a->ev100_auto || a->ev100 == b->ev100)));
    case F_EFFECTS: return a->effects == b->effects;
    case F_TIME: return a->time_s == b->time_s;
    case F_SEED: return a->seed == b->seed;
    case F_ACCUM: return a->accumulate == b->accumulate;
    case F_VIEW: return a->view == b->view;
    case F_FORMAT: return a->format == b->format;
    case F_QUALITY: return a->quality == b->quality;
    case F_EXRC: return a->exr_compression == b->exr_compression;
    case F_LAYERS: return a->exr_layers == b->exr_layers;
    case F_ANIMATE: return a->animate == b->animate;
    case F_FPS: return a->fps == b->fps;
    case F_BOKEH_ROT: return a->bokeh_rotation_deg == b->bokeh_rotation_deg;
    case F_COUNT: break;
    }
    return true;
}

static void reset_field(nc_frame_params *p, fid f) {
    nc_frame_params d;
    api_params_defaults(&d);
    copy_field(p, &d, f);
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
}

/* ---------------------------------------------------------------- typed stores */

static bool range_ok(fid f, double v) { return v >= fields[f].min && v <= fields[f].max; }

/* v is integral (or +-inf for overflowed input). */
static void store_int(pctx *c, fid f, double v) {
    if (!range_ok(f, v)) {
        FAIL(c, f, "must be between %.0f and %.0f", fields[f].min, fields[f].max);
        return;
    }
    nc_frame_params *p = c->p;
    switch (f) {
    case F_WIDTH: p->width = (int32_t)v; break;
    case F_HEIGHT: p->height = (int32_t)v; break;
    case F_SEED: p->seed = (uint32_t)v; break;
    case F_ACCUM: p->accumulate = (int32_t)v; break;
    case F_QUALITY: p->quality = (int32_t)v; break;
    case F_FPS: p->fps = (int32_t)v; break;
    default: break;
    }
}

static void store_num(pctx *c, fid f, double v) {
    if (!isfinite(v)) {
        FAIL(c, f, "must be a finite number");
        return;
    }
    if (!range_ok(f, v)) {
        FAIL(c, f, "must be between %g and %g", fields[f].min, fields[f].max);
        return;
    }
    v = nz(v);
    nc_frame_params *p = c->p;
    switch (f) {
    case F_FOV: p->has_fov = true, p->fov_deg = v; break;
    case F_FOCUS: p->has_focus = true, p->focus_m = v; break;
    case F_FSTOP: p->fstop = v; break;
    case F_FOCAL: p->has_focal_length = true, p->focal_length_mm = v; break;
    case F_BOKEH_ROT: p->bokeh_rotation_deg = v; break;
    case F_EV100: p->has_ev100 = true, p->ev100_auto = false, p->ev100 = v; break;
    case F_TIME: p->time_s = v; break;
    default: break;
    }
}

static void store_vec3(pctx *c, fid f, const double v[3]) {
    for (int i = 0; i < 3; i++)
        if (!isfinite(v[i])) {
            FAIL(c, f, "must be three finite numbers");
            return;
        }
    double *dst = f == F_CAM_POS ? c->p->cam_pos : c->p->cam_target;
    for (int i = 0; i < 3; i++) dst[i] = nz(v[i]);
    if (f == F_CAM_POS) c->p->has_cam_pos = true;
    else c->p->has_cam_target = true;
}

static void store_enum(pctx *c, fid f, const char *s, size_t n) {
    const field *fd = &fields[f];
    for (int i = 0; i < fd->nnames; i++) {
        if (!eq_n(s, n, fd->names[i])) continue;
        switch (f) {
        case F_SCENE: c->p->scene = (nc_scene_id)i; break;
        case F_PRESET: c->p->preset = (nc_preset)i; break;
        case F_VIEW: c->p->view = (nc_view)i; break;
        case F_FORMAT: c->p->format = (nc_format)i; break;
        case F_EXRC: c->p->exr_compression = (nc_exr_compression)i; break;
        default: break;
        }
        return;
    }
    char list[160];
    size_t o = 0;
    list[0] = '\0';
    for (int i = 0; i < fd->nnames && o < sizeof list; i++)
        o += (size_t)snprintf(list + o, sizeof list - o, "%s%s", i ? ", " : "", fd->names[i]);
    FAIL(c, f, "must be one of %s", list);
}

static void store_bokeh(pctx *c, const char *s, size_t n) {
    nc_frame_params *p = c->p;
    if (eq_n(s, n, "circle")) p->bokeh = NC_BOKEH_CIRCLE, p->bokeh_blades = 0;
    else if (eq_n(s, n, "hexagon")) p->bokeh = NC_BOKEH_HEXAGON, p->bokeh_blades = 6;
    else if (eq_n(s, n, "octagon")) p->bokeh = NC_BOKEH_OCTAGON, p->bokeh_blades = 8;
    else if (n > 7 && memcmp(s, "blades:", 7) == 0) {
        double v;
        if (parse_int(s + 7, n - 7, &v) != 0) {
            FAIL(c, F_BOKEH, "blades:N needs an integer N");
        } else if (!range_ok(F_BOKEH, v)) {
            FAIL(c, F_BOKEH, "blades:N needs N between %d and %d", API_BLADES_MIN, API_BLADES_MAX);
        } else {
            p->bokeh = NC_BOKEH_BLADES, p->bokeh_blades = (int32_t)v;
        }
    } else {
        FAIL(c, F_BOKEH, "must be circle, hexagon, octagon or blades:N (N %d..%d)", API_BLADES_MIN,
             API_BLADES_MAX);
    }
}

static void store_ev100_auto(pctx *c) {
    c->p->has_ev100 = true, c->p->ev100_auto = true, c->p->ev100 = 0;
}

static int effect_index(const char *s, size_t n) {
    for (int i = 0; i < NC_FX_COUNT; i++)
        if (eq_n(s, n, nc_effect_names[i])) return i;
    return -1;
}

/* `all`, `none`, `+name`, `-name`, `name`, applied in order onto the current mask. A leading
 * space counts as `+`: a literal `+` in a query string decodes to a space, and no effect name
 * starts with one. */
static void store_effects_list(pctx *c, const char *s, size_t n) {
    uint32_t m = c->p->effects;
    bool bad = false;
    size_t i = 0;
    for (;;) {
        const char *comma = memchr(s + i, ',', n - i);
        size_t end = comma ? (size_t)(comma - s) : n;
        const char *t = s + i;
        size_t tn = end - i;
        if (tn == 0) {
            FAIL(c, F_EFFECTS, "empty effect name in list");
            bad = true;
        } else if (eq_n(t, tn, "all")) {
            m = NC_FX_ALL;
        } else if (eq_n(t, tn, "none")) {
            m = 0;
        } else {
            bool on = true;
            if (t[0] == '+' || t[0] == ' ' || t[0] == '-') {
                on = t[0] != '-';
                t++, tn--;
            }
            int k = effect_index(t, tn);
            if (k < 0) {
                FAIL(c, F_EFFECTS, "unknown effect \"%.*s\"", (int)(tn > 48 ? 48 : tn), t);
                bad = true;
            } else if (on) {
                m |= NC_FX_BIT(k);
            } else {
                m &= ~NC_FX_BIT(k);
            }
        }
        if (!comma) break;
        i = end + 1;
    }
    if (!bad) c->p->effects = m;
}

static int layer_index(const char *s, size_t n) {
    for (int i = 0; i < N_LAYERS; i++)
        if (eq_n_nocase(s, n, layer_names[i])) return i;
    return -1;
}

static void store_layers_list(pctx *c, const char *s, size_t n) {
    uint32_t m = 0;
    bool bad = false;
    size_t i = 0;
    for (;;) {
        const char *comma = memchr(s + i, ',', n - i);
        size_t end = comma ? (size_t)(comma - s) : n;
        int k = layer_index(s + i, end - i);
        if (k < 0) {
            FAIL(c, F_LAYERS, "must be a comma list of rgba, z, n, albedo, coc");
            bad = true;
            break;
        }
        m |= 1u << k;
        if (!comma) break;
        i = end + 1;
    }
    if (!bad) c->p->exr_layers = m;
}

/* ---------------------------------------------------------------- from strings (query, CLI) */

static void set_from_string(pctx *c, fid f, const char *v, size_t n) {
    double d;
    switch (fields[f].kind) {
    case K_INT:
        if (parse_int(v, n, &d) == 0) store_int(c, f, d);
        else if (parse_double(v, n, &d) == 0) FAIL(c, f, "must be an integer");
        else FAIL(c, f, "not a number");
        break;
    case K_NUM: {
        int r = parse_double(v, n, &d);
        if (r == 0) store_num(c, f, d);
        else FAIL(c, f, r == 2 ? "must be a finite number" : "not a number");
        break;
    }
    case K_VEC3: {
        double x[3];
        size_t i = 0;
        int k = 0;
        bool ok = true;
        for (; k < 3; k++) {
            const char *comma = memchr(v + i, ',', n - i);
            size_t end = comma ? (size_t)(comma - v) : n;
            if ((k < 2) != (comma != NULL) || parse_double(v + i, end - i, &x[k]) != 0) {
                ok = false;
                break;
            }
            i = end + 1;
        }
        if (ok) store_vec3(c, f, x);
        else FAIL(c, f, "must be three finite numbers x,y,z");
        break;
    }
    case K_ENUM: store_enum(c, f, v, n); break;
    case K_BOKEH: store_bokeh(c, v, n); break;
    case K_EV100: {
        if (eq_n(v, n, "auto")) {
            store_ev100_auto(c);
            break;
        }
        int r = parse_double(v, n, &d);
        if (r == 0) store_num(c, f, d);
        else FAIL(c, f, "must be a number or auto");
        break;
    }
    case K_EFFECTS: store_effects_list(c, v, n); break;
    case K_LAYERS: store_layers_list(c, v, n); break;
    case K_BOOL:
        if (eq_n(v, n, "true") || eq_n(v, n, "1")) c->p->animate = true;
        else if (eq_n(v, n, "false") || eq_n(v, n, "0")) c->p->animate = false;
        else FAIL(c, f, "must be true, false, 1 or 0");
        break;
    }
}

enum { DEC_OK = 0, DEC_BAD_ESCAPE, DEC_TOO_LONG };

/* Percent-decode s[0..n) into out (cap bytes incl. the NUL), '+' = space when plus is set. */
static int pct_decode(const char *s, size_t n, bool plus, char *out, size_t cap, size_t *olen) {
    size_t o = 0;
    *olen = 0;
    out[0] = '\0';
    for (size_t i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)s[i];
        if (ch == '%') {
            int hv[2];
            if (n - i < 3) return DEC_BAD_ESCAPE;
            for (int k = 0; k < 2; k++) {
                unsigned char h = (unsigned char)s[i + 1 + k];
                hv[k] = h >= '0' && h <= '9'   ? h - '0'
                        : h >= 'a' && h <= 'f' ? h - 'a' + 10
                        : h >= 'A' && h <= 'F' ? h - 'A' + 10
                                               : -1;
                if (hv[k] < 0) return DEC_BAD_ESCAPE;
            }
            ch = (unsigned char)(hv[0] * 16 + hv[1]);
            i += 2;
        } else if (ch == '+' && plus) {
            ch = ' ';
        }
        if (o + 1 >= cap) return DEC_TOO_LONG;
        out[o++] = (char)ch;
    }
    out[o] = '\0';
    *olen = o;
    return DEC_OK;
}

/* name/value are decoded bytes (may contain NUL or bad UTF-8); vstatus is the value's DEC_*. */
static void apply_pair(pctx *c, const char *name, size_t nlen, int nstatus, const char *value,
                       size_t vlen, int vstatus) {
    char shown[64];
    if (nstatus == DEC_BAD_ESCAPE) {
        api_errors_add(c->e, c->status, "", "bad percent escape in a parameter name");
        return;
    }
    int f = -1;
    for (int i = 0; nstatus == DEC_OK && i < F_COUNT; i++)
        if (eq_n(name, nlen, fields[i].query)) f = i;
    if (f < 0) {
        size_t k = nlen < sizeof shown - 1 ? nlen : sizeof shown - 1;
        for (size_t i = 0; i < k; i++) shown[i] = name[i] ? name[i] : '?';
        shown[k] = '\0'; /* api_errors_add sanitises control and non-UTF-8 bytes */
        api_errors_add(c->e, c->status, shown, "unknown parameter");
        return;
    }
    if (c->seen & (1u << f)) {
        if (!(c->dupped & (1u << f))) FAIL(c, (fid)f, "given twice");
        c->dupped |= 1u << f;
        return;
    }
    c->seen |= 1u << f;
    if (vstatus == DEC_BAD_ESCAPE) FAIL(c, (fid)f, "bad percent escape");
    else if (vstatus == DEC_TOO_LONG) FAIL(c, (fid)f, "longer than %d bytes", API_VALUE_MAX);
    else if (vlen == 0) FAIL(c, (fid)f, "empty value");
    else if (memchr(value, '\0', vlen)) FAIL(c, (fid)f, "contains a NUL byte");
    else if (!utf8_valid(value, vlen)) FAIL(c, (fid)f, "not valid UTF-8");
    else set_from_string(c, (fid)f, value, vlen);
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
        if (!has_error((c)->e, fname((c), (f)))) FAIL((c), (f), __VA_ARGS__);                      \
    } while (0)

static void check_num(pctx *c, fid f, bool has, double v) {
    if (has && !(isfinite(v) && range_ok(f, v)))
        VFAIL(c, f, "must be between %g and %g", fields[f].min, fields[f].max);
}

static void check_int(pctx *c, fid f, double v) {
    if (!range_ok(f, v)) VFAIL(c, f, "must be between %.0f and %.0f", fields[f].min, fields[f].max);
}

static void check_enum(pctx *c, fid f, int v) {
    if (v < 0 || v >= fields[f].nnames) VFAIL(c, f, "not a listed name");
}

static void validate_ctx(pctx *c) {
    const nc_frame_params *p = c->p;
    check_int(c, F_WIDTH, p->width);
    check_int(c, F_HEIGHT, p->height);
    check_enum(c, F_SCENE, (int)p->scene);
    check_enum(c, F_PRESET, (int)p->preset);
    for (int i = 0; i < 3; i++) {
        if (p->has_cam_pos && !isfinite(p->cam_pos[i])) VFAIL(c, F_CAM_POS, "must be finite");
        if (p->has_cam_target && !isfinite(p->cam_target[i]))
            VFAIL(c, F_CAM_TARGET, "must be finite");
    }
    check_num(c, F_FOV, p->has_fov, p->fov_deg);
    check_num(c, F_FOCUS, p->has_focus, p->focus_m);
    check_num(c, F_FSTOP, true, p->fstop);
    check_num(c, F_FOCAL, p->has_focal_length, p->focal_length_mm);
    switch (p->bokeh) {
    case NC_BOKEH_CIRCLE:
        if (p->bokeh_blades != 0) VFAIL(c, F_BOKEH, "circle has 0 blades");
        break;
    case NC_BOKEH_HEXAGON:
        if (p->bokeh_blades != 6) VFAIL(c, F_BOKEH, "hexagon has 6 blades");
        break;
    case NC_BOKEH_OCTAGON:
        if (p->bokeh_blades != 8) VFAIL(c, F_BOKEH, "octagon has 8 blades");
        break;
    case NC_BOKEH_BLADES:
        if (p->bokeh_blades < API_BLADES_MIN || p->bokeh_blades > API_BLADES_MAX)
            VFAIL(c, F_BOKEH, "blades:N needs N between %d and %d", API_BLADES_MIN, API_BLADES_MAX);
        break;
    default: VFAIL(c, F_BOKEH, "not a bokeh shape"); break;
    }
    check_num(c, F_BOKEH_ROT, true, p->bokeh_rotation_deg);
    if (p->ev100_auto && !p->has_ev100) VFAIL(c, F_EV100, "auto is set but has_ev100 is not");
    check_num(c, F_EV100, p->has_ev100 && !p->ev100_auto, p->ev100);
    if (p->effects & ~NC_FX_ALL) VFAIL(c, F_EFFECTS, "unknown effect bits");
    check_num(c, F_TIME, true, p->time_s);
    check_int(c, F_ACCUM, p->accumulate);
    check_enum(c, F_VIEW, (int)p->view);
    check_enum(c, F_FORMAT, (int)p->format);
    check_int(c, F_QUALITY, p->quality);
    check_enum(c, F_EXRC, (int)p->exr_compression);
    if (p->exr_layers == 0 || (p->exr_layers & ~(uint32_t)NC_LAYER_ALL))
        VFAIL(c, F_LAYERS, "must name at least one of rgba, z, n, albedo, coc");
    check_int(c, F_FPS, p->fps);

    /* Cross-field rules. */
    if ((long long)p->width * p->height > API_PIXELS_MAX) {
        VFAIL(c, F_WIDTH, "width x height must be at most %ld pixels", (long)API_PIXELS_MAX);
        VFAIL(c, F_HEIGHT, "width x height must be at most %ld pixels", (long)API_PIXELS_MAX);
    }
    if (p->has_cam_pos && p->has_cam_target && p->cam_pos[0] == p->cam_target[0] &&
        p->cam_pos[1] == p->cam_target[1] && p->cam_pos[2] == p->cam_target[2])
        VFAIL(c, F_CAM_TARGET, "must differ from %s", fname(c, F_CAM_POS));
    if (p->has_fov && p->has_focal_length) {
        VFAIL(c, F_FOV, "give either %s or %s", fname(c, F_FOV), fname(c, F_FOCAL));
        VFAIL(c, F_FOCAL, "give either %s or %s", fname(c, F_FOV), fname(c, F_FOCAL));
    }
}

bool api_params_validate(const nc_frame_params *p, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    int before = e->count + e->dropped;
    pctx c = {(nc_frame_params *)p, e, 400, false, 0, 0}; /* validate_ctx only reads c.p */
    validate_ctx(&c);
    return e->count + e->dropped == before && e->status == 0;
}

/* ---------------------------------------------------------------- query string and CLI */

static void whole_request_error(api_errors *e, const char *fmt, long arg) {
    if (e->status == 0) {
        e->status = 400;
        snprintf(e->title, sizeof e->title, "%s", "Invalid request parameters");
    }
    snprintf(e->detail, sizeof e->detail, fmt, arg);
}

bool api_params_parse_query(const char *query, size_t len, nc_frame_params *p, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    if (len > API_QUERY_MAX) {
        whole_request_error(e, "query string longer than %ld bytes", (long)API_QUERY_MAX);
        return false;
    }
    pctx c = {p, e, 400, false, 0, 0};
    char name[API_VALUE_MAX + 1], value[API_VALUE_MAX + 1];
    size_t i = 0;
    while (query && i < len) {
        const char *seg = query + i;
        const char *amp = memchr(seg, '&', len - i);
        size_t sn = amp ? (size_t)(amp - seg) : len - i;
        i += sn + 1;
        if (sn == 0) continue;
        const char *eq = memchr(seg, '=', sn);
        size_t nn = eq ? (size_t)(eq - seg) : sn, nl, vl = 0;
        int ns = pct_decode(seg, nn, true, name, sizeof name, &nl);
        if (!eq) {
            char shown[64];
            size_t k = nl < sizeof shown - 1 ? nl : sizeof shown - 1;
            for (size_t j = 0; j < k; j++) shown[j] = name[j] ? name[j] : '?';
            shown[k] = '\0';
            api_errors_add(e, 400, shown, "needs name=value");
            continue;
        }
        int vs = pct_decode(eq + 1, sn - nn - 1, true, value, sizeof value, &vl);
        apply_pair(&c, name, nl, ns, value, vl, vs);
    }
    validate_ctx(&c);
    return e->status == 0;
}

bool api_params_parse_args(int argc, char *const argv[], nc_frame_params *p, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    pctx c = {p, e, 400, false, 0, 0};
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!a) continue;
        size_t n = strlen(a);
        const char *eq = memchr(a, '=', n);
        if (!eq) {
            char shown[64];
            snprintf(shown, sizeof shown, "%s", a);
            api_errors_add(e, 400, shown, "needs name=value");
            continue;
        }
        size_t nn = (size_t)(eq - a), vn = n - nn - 1;
        apply_pair(&c, a, nn, nn > API_VALUE_MAX ? DEC_TOO_LONG : DEC_OK, eq + 1,
                   vn > API_VALUE_MAX ? 0 : vn, vn > API_VALUE_MAX ? DEC_TOO_LONG : DEC_OK);
    }
    validate_ctx(&c);
    return e->status == 0;
}

/* ---------------------------------------------------------------- JSON */

static void set_from_json(pctx *c, fid f, const cJSON *it);

static void json_effects(pctx *c, const cJSON *obj) {
    if (cJSON_IsNull(obj)) {
        reset_field(c->p, F_EFFECTS);
        return;
    }
    if (!cJSON_IsObject(obj)) {
        FAIL(c, F_EFFECTS, "must be an object of booleans");
        return;
    }
    uint32_t m = c->p->effects, seen = 0;
    char nm[96];
    for (const cJSON *it = obj->child; it; it = it->next) {
        join_name(nm, sizeof nm, "effects", it->string ? it->string : "");
        int k = it->string ? effect_index(it->string, strlen(it->string)) : -1;
        if (k < 0) {
            api_errors_add(c->e, c->status, nm, "unknown effect");
            continue;
        }
        if (seen & NC_FX_BIT(k)) {
            api_errors_add(c->e, c->status, nm, "given twice");
            continue;
        }
        seen |= NC_FX_BIT(k);
        if (cJSON_IsNull(it) || cJSON_IsTrue(it)) m |= NC_FX_BIT(k); /* null: the default, on */
        else if (cJSON_IsFalse(it)) m &= ~NC_FX_BIT(k);
        else api_errors_add(c->e, c->status, nm, "must be true or false");
    }
    c->p->effects = m;
}

static void set_from_json(pctx *c, fid f, const cJSON *it) {
    if (f == F_EFFECTS) {
        json_effects(c, it);
        return;
    }
    if (cJSON_IsNull(it)) {
        reset_field(c->p, f);
        return;
    }
    switch (fields[f].kind) {
    case K_INT: {
        if (!cJSON_IsNumber(it)) {
            FAIL(c, f, "must be an integer");
            break;
        }
        double d = it->valuedouble;
        if (!isfinite(d)) FAIL(c, f, "must be a finite number");
        else if (floor(d) != d) FAIL(c, f, "must be an integer");
        else store_int(c, f, d);
        break;
    }
    case K_NUM:
        if (cJSON_IsNumber(it)) store_num(c, f, it->valuedouble);
        else FAIL(c, f, "must be a number");
        break;
    case K_VEC3: {
        double x[3];
        bool ok = cJSON_IsArray(it) && cJSON_GetArraySize(it) == 3;
        int k = 0;
        for (const cJSON *el = ok ? it->child : NULL; el && k < 3; el = el->next, k++) {
            if (!cJSON_IsNumber(el)) ok = false;
            else x[k] = el->valuedouble;
        }
        if (ok && k == 3) store_vec3(c, f, x);
        else FAIL(c, f, "must be an array of three numbers");
        break;
    }
    case K_ENUM:
        if (cJSON_IsString(it)) store_enum(c, f, it->valuestring, strlen(it->valuestring));
        else FAIL(c, f, "must be a string");
        break;
    case K_BOKEH:
        if (cJSON_IsString(it)) store_bokeh(c, it->valuestring, strlen(it->valuestring));
        else FAIL(c, f, "must be a string");
        break;
    case K_EV100:
        if (cJSON_IsNumber(it)) store_num(c, f, it->valuedouble);
        else if (cJSON_IsString(it) && strcmp(it->valuestring, "auto") == 0) store_ev100_auto(c);
        else FAIL(c, f, "must be a number or \"auto\"");
        break;
    case K_LAYERS: {
        uint32_t m = 0;
        bool ok = cJSON_IsArray(it) && it->child != NULL;
        for (const cJSON *el = ok ? it->child : NULL; el; el = el->next) {
            int k = cJSON_IsString(el) ? layer_index(el->valuestring, strlen(el->valuestring)) : -1;
            if (k < 0) ok = false;
            else m |= 1u << k;
        }
        if (ok) c->p->exr_layers = m;
        else FAIL(c, f, "must be a non-empty array of rgba, z, n, albedo, coc");
        break;
    }
    case K_BOOL:
        if (cJSON_IsBool(it)) c->p->animate = cJSON_IsTrue(it);
        else FAIL(c, f, "must be true or false");
        break;
    case K_EFFECTS: break;
    }
}

/* Top-level field named key (no section), or -1. */
static int json_top_field(const char *key) {
    for (int i = 0; i < F_COUNT; i++)
        if (!strchr(fields[i].json, '.') && strcmp(fields[i].json, key) == 0) return i;
    return -1;
}

/* Field section.key, or -1. */
static int json_section_field(const char *section, const char *key) {
    size_t sl = strlen(section);
    for (int i = 0; i < F_COUNT; i++) {
        const char *j = fields[i].json;
        if (strncmp(j, section, sl) == 0 && j[sl] == '.' && strcmp(j + sl + 1, key) == 0) return i;
    }
    return -1;
}

static void json_field(pctx *c, fid f, const cJSON *it) {
    if (c->seen & (1u << f)) {
        FAIL(c, f, "given twice");
        return;
    }
    c->seen |= 1u << f;
    set_from_json(c, f, it);
}

static void apply_json_object(pctx *c, const cJSON *root) {
    uint32_t sections_seen = 0;
    char nm[128];
    for (const cJSON *it = root->child; it; it = it->next) {
        const char *key = it->string ? it->string : "";
        int f = json_top_field(key);
        if (f >= 0) {
            json_field(c, (fid)f, it);
            continue;
        }
        int s = -1;
        for (int k = 0; k < N_SECTIONS; k++)
            if (strcmp(key, json_sections[k]) == 0) s = k;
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
                if (strncmp(fields[i].json, key, kl) == 0 && fields[i].json[kl] == '.')
                    reset_field(c->p, (fid)i);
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
                join_name(nm, sizeof nm, key, ck);
                api_errors_add(c->e, c->status, nm, "unknown parameter");
                continue;
            }
            json_field(c, (fid)cf, ch);
        }
    }
}

/* Reject what cJSON would let through silently: raw NUL, invalid UTF-8 (cJSON copies bytes
 * as they are) and \u0000 escapes (which would cut a C string short and smuggle a suffix). */
static const char *json_prescan(const char *s, size_t n) {
    bool in_str = false;
    const unsigned char *u = (const unsigned char *)s;
    for (size_t i = 0; i < n;) {
        unsigned char ch = u[i];
        if (ch == 0) return "body contains a NUL byte";
        if (ch >= 0x80) {
            size_t k = utf8_seq_len(u + i, n - i);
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
        whole_request_error(e, "body longer than %ld bytes", (long)API_BODY_MAX);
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
        whole_request_error(e, "out of memory parsing %ld bytes", (long)len);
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
    pctx c = {p, e, 422, true, 0, 0};
    apply_json_object(&c, root);
    cJSON_Delete(root);
    validate_ctx(&c);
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

/* Shortest decimal that strtod reads back as exactly v: the fewest significant digits that
 * round-trip, written like %g would (plain for exponents -5..16, else d.ddde-N) but never with
 * a '+' (it means space in a query) or exponent zero padding. Also a valid JSON number. */
static void fmt_num(double v, char *buf, size_t cap) {
    if (!isfinite(v)) {
        snprintf(buf, cap, "%s", isnan(v) ? "nan" : v < 0 ? "-inf" : "inf");
        return;
    }
    char e[40];
    int prec = 1;
    for (; prec < 17; prec++) {
        snprintf(e, sizeof e, "%.*e", prec - 1, v);
        if (strtod(e, NULL) == v) break;
    }
    snprintf(e, sizeof e, "%.*e", prec - 1, v);
    const char *ep = strchr(e, 'e');
    int exp10 = ep ? atoi(ep + 1) : 0;
    if (exp10 >= -5 && exp10 < 17) {
        int decimals = prec - 1 - exp10;
        snprintf(buf, cap, "%.*f", decimals > 0 ? decimals : 0, v);
    } else {
        int ml = (int)(ep - e);
        snprintf(buf, cap, "%.*se%d", ml, e, exp10);
    }
}

static const char *name_of(const char *const *names, int n, int i) {
    return i >= 0 && i < n ? names[i] : "invalid";
}

static void bokeh_str(const nc_frame_params *p, char *buf, size_t cap) {
    switch (p->bokeh) {
    case NC_BOKEH_CIRCLE: snprintf(buf, cap, "circle"); break;
    case NC_BOKEH_HEXAGON: snprintf(buf, cap, "hexagon"); break;
    case NC_BOKEH_OCTAGON: snprintf(buf, cap, "octagon"); break;
    default: snprintf(buf, cap, "blades:%d", (int)p->bokeh_blades); break;
    }
}

/* Field f of p in query-value form. */
static void value_str(const nc_frame_params *p, fid f, char *buf, size_t cap) {
    char a[32], b[32], d[32];
    switch (f) {
    case F_WIDTH: snprintf(buf, cap, "%d", (int)p->width); break;
    case F_HEIGHT: snprintf(buf, cap, "%d", (int)p->height); break;
    case F_SCENE:
        snprintf(buf, cap, "%s", name_of(nc_scene_names, NC_SCENE_COUNT, (int)p->scene));
        break;
    case F_PRESET:
        snprintf(buf, cap, "%s", name_of(nc_preset_names, NC_PRESET_COUNT, (int)p->preset));
        break;
    case F_CAM_POS:
    case F_CAM_TARGET: {
        const double *v = f == F_CAM_POS ? p->cam_pos : p->cam_target;
        fmt_num(v[0], a, sizeof a), fmt_num(v[1], b, sizeof b), fmt_num(v[2], d, sizeof d);
        snprintf(buf, cap, "%s,%s,%s", a, b, d);
        break;
    }
    case F_FOV: fmt_num(p->fov_deg, buf, cap); break;
    case F_FOCUS: fmt_num(p->focus_m, buf, cap); break;
    case F_FSTOP: fmt_num(p->fstop, buf, cap); break;
    case F_FOCAL: fmt_num(p->focal_length_mm, buf, cap); break;
    case F_BOKEH: bokeh_str(p, buf, cap); break;
    case F_EV100:
        if (p->ev100_auto) snprintf(buf, cap, "auto");
        else fmt_num(p->ev100, buf, cap);
        break;
    case F_EFFECTS: {
        /* Whichever of "none,+on..." or "-off..." is shorter; bare names mean "+". */
        uint32_t m = p->effects & NC_FX_ALL;
        int on = 0;
        for (int i = 0; i < NC_FX_COUNT; i++) on += (m >> i) & 1;
        size_t o = 0;
        buf[0] = '\0';
        bool from_none = on * 2 < NC_FX_COUNT;
        if (from_none) o += (size_t)snprintf(buf + o, cap - o, "none");
        for (int i = 0; i < NC_FX_COUNT && o < cap; i++) {
            bool bit = (m >> i) & 1;
            if (from_none && bit)
                o += (size_t)snprintf(buf + o, cap - o, ",%s", nc_effect_names[i]);
            else if (!from_none && !bit)
                o += (size_t)snprintf(buf + o, cap - o, "%s-%s", o ? "," : "", nc_effect_names[i]);
        }
        break;
    }
    case F_TIME: fmt_num(p->time_s, buf, cap); break;
    case F_SEED: snprintf(buf, cap, "%lu", (unsigned long)p->seed); break;
    case F_ACCUM: snprintf(buf, cap, "%d", (int)p->accumulate); break;
    case F_VIEW:
        snprintf(buf, cap, "%s", name_of(nc_view_names, NC_VIEW_COUNT, (int)p->view));
        break;
    case F_FORMAT:
        snprintf(buf, cap, "%s", name_of(nc_format_names, NC_FORMAT_COUNT, (int)p->format));
        break;
    case F_QUALITY: snprintf(buf, cap, "%d", (int)p->quality); break;
    case F_EXRC:
        snprintf(
            buf, cap, "%s",
            name_of(nc_exr_compression_names, NC_EXR_COMPRESSION_COUNT, (int)p->exr_compression));
        break;
    case F_LAYERS: {
        size_t o = 0;
        buf[0] = '\0';
        for (int i = 0; i < N_LAYERS && o < cap; i++)
            if (p->exr_layers & (1u << i))
                o += (size_t)snprintf(buf + o, cap - o, "%s%s", o ? "," : "", layer_names[i]);
        break;
    }
    case F_ANIMATE: snprintf(buf, cap, "%s", p->animate ? "true" : "false"); break;
    case F_FPS: snprintf(buf, cap, "%d", (int)p->fps); break;
    case F_BOKEH_ROT: fmt_num(p->bokeh_rotation_deg, buf, cap); break;
    case F_COUNT: buf[0] = '\0'; break;
    }
}

int api_params_canonical(const nc_frame_params *p, char *out, size_t cap) {
    if (!out || cap == 0) return -1;
    nc_frame_params d;
    api_params_defaults(&d);
    size_t o = 0;
    char v[320];
    for (int f = 0; f < F_COUNT; f++) {
        if (field_equal(p, &d, (fid)f)) continue;
        value_str(p, (fid)f, v, sizeof v);
        int n = snprintf(out + o, cap - o, "%s%s=%s", o ? "&" : "", fields[f].query, v);
        if (n < 0 || (size_t)n >= cap - o) {
            out[0] = '\0';
            return -1;
        }
        o += (size_t)n;
    }
    out[o] = '\0';
    return (int)o;
}

/* cJSON prints doubles with 15 digits and an approximate round-trip test, which loses the
 * last bit; numbers go in as raw text of fmt_num instead so to_json round-trips exactly. */
static cJSON *num(double v) {
    char b[40];
    if (!isfinite(v)) return cJSON_CreateNull();
    fmt_num(v, b, sizeof b);
    return cJSON_CreateRaw(b);
}

static cJSON *num_or_null(bool has, double v) { return has ? num(v) : cJSON_CreateNull(); }

static cJSON *vec_or_null(bool has, const double v[3]) {
    if (!has) return cJSON_CreateNull();
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; a && i < 3; i++) cJSON_AddItemToArray(a, num(v[i]));
    return a;
}

char *api_params_to_json(const nc_frame_params *p) {
    char buf[64];
    char *out = NULL;
    cJSON *root = cJSON_CreateObject();
    cJSON *cam = cJSON_CreateObject(), *lens = cJSON_CreateObject(), *expo = cJSON_CreateObject();
    cJSON *fx = cJSON_CreateObject(), *outp = cJSON_CreateObject(), *layers = cJSON_CreateArray();
    if (!root || !cam || !lens || !expo || !fx || !outp || !layers) {
        cJSON_Delete(cam), cJSON_Delete(lens), cJSON_Delete(expo);
        cJSON_Delete(fx), cJSON_Delete(outp), cJSON_Delete(layers);
        goto done;
    }
    cJSON_AddNumberToObject(root, "width", p->width);
    cJSON_AddNumberToObject(root, "height", p->height);
    cJSON_AddStringToObject(root, "scene", name_of(nc_scene_names, NC_SCENE_COUNT, (int)p->scene));
    cJSON_AddItemToObject(root, "camera", cam);
    cJSON_AddStringToObject(cam, "preset",
                            name_of(nc_preset_names, NC_PRESET_COUNT, (int)p->preset));
    cJSON_AddItemToObject(cam, "position", vec_or_null(p->has_cam_pos, p->cam_pos));
    cJSON_AddItemToObject(cam, "target", vec_or_null(p->has_cam_target, p->cam_target));
    cJSON_AddItemToObject(cam, "fov", num_or_null(p->has_fov, p->fov_deg));
    cJSON_AddItemToObject(root, "lens", lens);
    cJSON_AddItemToObject(lens, "focus_distance", num_or_null(p->has_focus, p->focus_m));
    cJSON_AddItemToObject(lens, "f_stop", num(p->fstop));
    cJSON_AddItemToObject(lens, "focal_length_mm",
                          num_or_null(p->has_focal_length, p->focal_length_mm));
    bokeh_str(p, buf, sizeof buf);
    cJSON_AddStringToObject(lens, "bokeh", buf);
    cJSON_AddItemToObject(lens, "bokeh_rotation", num(p->bokeh_rotation_deg));
    cJSON_AddItemToObject(root, "exposure", expo);
    if (p->has_ev100 && p->ev100_auto) cJSON_AddStringToObject(expo, "ev100", "auto");
    else cJSON_AddItemToObject(expo, "ev100", num_or_null(p->has_ev100, p->ev100));
    cJSON_AddItemToObject(root, "effects", fx);
    for (int i = 0; i < NC_FX_COUNT; i++)
        cJSON_AddBoolToObject(fx, nc_effect_names[i], (p->effects >> i) & 1);
    cJSON_AddItemToObject(root, "time", num(p->time_s));
    snprintf(buf, sizeof buf, "%lu", (unsigned long)p->seed);
    cJSON_AddItemToObject(root, "seed", cJSON_CreateRaw(buf));
    cJSON_AddNumberToObject(root, "accumulate", p->accumulate);
    cJSON_AddItemToObject(root, "output", outp);
    cJSON_AddStringToObject(outp, "view", name_of(nc_view_names, NC_VIEW_COUNT, (int)p->view));
    cJSON_AddStringToObject(outp, "format",
                            name_of(nc_format_names, NC_FORMAT_COUNT, (int)p->format));
    cJSON_AddNumberToObject(outp, "quality", p->quality);
    cJSON_AddStringToObject(
        outp, "exr_compression",
        name_of(nc_exr_compression_names, NC_EXR_COMPRESSION_COUNT, (int)p->exr_compression));
    cJSON_AddItemToObject(outp, "layers", layers);
    for (int i = 0; i < N_LAYERS; i++)
        if (p->exr_layers & (1u << i))
            cJSON_AddItemToArray(layers, cJSON_CreateString(layer_names[i]));
    cJSON_AddBoolToObject(root, "animate", p->animate);
    cJSON_AddNumberToObject(root, "fps", p->fps);
    out = cJSON_PrintUnformatted(root);
done:
    cJSON_Delete(root);
    return out;
}
