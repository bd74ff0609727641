/* api_int.h — private to api/ (nothing outside it includes this but tests/unit/test_api.c):
 * the parameter table and what the api_*.c files share. The public contract is nc_params.h.
 *
 * Every parameter is one row of api_fields[]: its names, its kind, its range and where it lives
 * in nc_frame_params (offsets, so copy, compare, reset, format and validate are generic code
 * over the row's kind). Files, by concern:
 *   api_params.c     the table, defaults, generic copy/compare/reset, typed stores, validation
 *   api_query.c      query string and CLI arguments
 *   api_json.c       JSON parse, merge patch, to_json
 *   api_canonical.c  value formatting and the canonical form */
#ifndef API_INT_H
#define API_INT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "nc_params.h"

/* The order is the order of the canonical form and of to_json: never reorder, only append. */
typedef enum api_fid {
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
    F_REFINE,
    F_MIN_SCALE,
    F_COUNT
} api_fid;

/* A kind fixes the C type at the row's offset and how values are parsed and printed. */
typedef enum api_kind {
    K_INT,     /* int32_t in [min, max] */
    K_UINT,    /* uint32_t in [min, max] */
    K_NUM,     /* finite double in [min, max] */
    K_VEC3,    /* double[3], finite */
    K_ENUM,    /* an enum (int-sized) indexing names[0..nnames) */
    K_BOKEH,   /* nc_bokeh_shape, with the blade count (int32_t) as aux; blades in [min, max] */
    K_EV100,   /* double in [min, max] or "auto": the auto flag (bool) is aux */
    K_EFFECTS, /* uint32_t mask, bit i = names[i] */
    K_LAYERS,  /* uint32_t mask of NC_LAYER_* (api_layer_names) */
    K_BOOL     /* bool */
} api_kind;

typedef struct api_field {
    const char *query; /* query-string and CLI name */
    const char *json;  /* dotted JSON name: "width", "camera.fov" */
    api_kind kind;
    double min, max; /* K_INT, K_UINT, K_NUM, K_EV100, K_BOKEH (blades) */
    const char *const *names;
    int nnames;  /* K_ENUM, K_EFFECTS */
    size_t off;  /* the value's offsetof in nc_frame_params */
    size_t size; /* and its sizeof */
    /* offsetof + 1 (so 0, the default of an omitted initializer, means none) of the has_* flag
     * of an optional field, and of a second member the field owns (bokeh_blades, ev100_auto) */
    size_t has1, aux1;
    size_t aux_size;
} api_field;

extern const api_field api_fields[F_COUNT];

/* EXR layer group names, in NC_LAYER_* bit order. */
#define API_N_LAYERS 5
extern const char *const api_layer_names[API_N_LAYERS];

/* ---- generic field operations (api_params.c) ---- */

/* Copy every struct member field f owns from src to dst. */
void api_field_copy(nc_frame_params *dst, const nc_frame_params *src, api_fid f);
/* Whether field f means the same in a and b (values behind a cleared has_* flag are ignored). */
bool api_field_equal(const nc_frame_params *a, const nc_frame_params *b, api_fid f);
/* Field f back to its default. */
void api_field_reset(nc_frame_params *p, api_fid f);
/* Whether optional field f is set (true for a field without a has_* flag). */
bool api_field_has(const nc_frame_params *p, api_fid f);

/* Typed access to the row's members; the row's kind says which one applies. */
double api_get_num(const nc_frame_params *p, size_t off);
int32_t api_get_i32(const nc_frame_params *p, size_t off);
uint32_t api_get_u32(const nc_frame_params *p, size_t off);
bool api_get_bool(const nc_frame_params *p, size_t off);

/* ---- one parse in progress ---- */

typedef struct api_pctx {
    nc_frame_params *p;
    api_errors *e;
    int status;      /* 400 for query / CLI, 422 for JSON values */
    bool json;       /* name parameters by their dotted JSON names */
    uint32_t seen;   /* fields given so far, bit per api_fid */
    uint32_t dupped; /* fields already reported as given twice */
} api_pctx;

/* The name field f goes by in this parse. */
const char *api_fname(const api_pctx *c, api_fid f);

#define API_FAIL(c, f, ...) api_errors_add((c)->e, (c)->status, api_fname((c), (f)), __VA_ARGS__)

/* Typed stores (api_params.c): both parsers turn their input into a typed value and hand it
 * here, which range-checks it, writes it, or records the failure under the field's name. */
void api_store_int(api_pctx *c, api_fid f, double v); /* v integral, or +-inf on overflow */
void api_store_num(api_pctx *c, api_fid f, double v);
void api_store_vec3(api_pctx *c, api_fid f, const double v[3]);
void api_store_enum(api_pctx *c, api_fid f, const char *s, size_t n);
void api_store_bokeh(api_pctx *c, api_fid f, const char *s, size_t n);
void api_store_ev100_auto(api_pctx *c, api_fid f);
void api_store_bool(api_pctx *c, api_fid f, bool v);
void api_store_mask(api_pctx *c, api_fid f, uint32_t m); /* K_EFFECTS, K_LAYERS */
void api_store_effects_list(api_pctx *c, api_fid f, const char *s, size_t n);
void api_store_layers_list(api_pctx *c, api_fid f, const char *s, size_t n);
/* Index of the effect / layer group named s[0..n) (layers case-insensitive), or -1. */
int api_effect_index(api_fid f, const char *s, size_t n);
int api_layer_index(const char *s, size_t n);

/* Per-field and cross-field validation of c->p, run by every parser at the end. */
void api_validate_ctx(api_pctx *c);

/* An error about the request as a whole (no parameter named): status 400, detail fmt(arg). */
void api_whole_request_error(api_errors *e, const char *fmt, long arg);

/* ---- small helpers (api_params.c) ---- */

/* Length of the well-formed UTF-8 sequence at s[0..n), or 0 if it is not one. */
size_t api_utf8_seq_len(const unsigned char *s, size_t n);
bool api_utf8_valid(const char *s, size_t n);
bool api_eq_n(const char *s, size_t n, const char *lit);
/* Strict decimal number of the whole of s[0..n): 0 ok, 1 not a number, 2 overflows a double. */
int api_parse_double(const char *s, size_t n, double *out);
/* Strict decimal integer: 0 ok (saturated to +-inf beyond long long), 1 not an integer. */
int api_parse_int(const char *s, size_t n, double *out);
/* "a.b" into out, truncated to cap. */
void api_join_name(char *out, size_t cap, const char *a, const char *b);

/* ---- formatting (api_canonical.c) ---- */

/* Shortest round-trip decimal of v, valid both in a query and as a JSON number. */
void api_fmt_num(double v, char *buf, size_t cap);
/* names[i], or "invalid" when i is out of range. */
const char *api_name_of(const char *const *names, int n, int i);
/* Field f of p in query-value form. */
void api_field_str(const nc_frame_params *p, api_fid f, char *buf, size_t cap);

#endif
