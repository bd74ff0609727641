/* nc_params.h — the request model shared by server, CLI, clients and tests.
 * nc_frame_params is a plain C struct: no pointers, so it can be copied, hashed and queued
 * freely. Everything here is safe on untrusted input: parsers never read past the lengths they
 * are given, never allocate unboundedly, and report every bad parameter in an api_errors. */
#ifndef NC_PARAMS_H
#define NC_PARAMS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "api_limits.h"

typedef enum nc_scene_id {
    NC_SCENE_STREET = 0,
    NC_SCENE_CALIBRATION,
    NC_SCENE_MIRROR, /* the reflection test scene (rn_scene_mirror.c) */
    NC_SCENE_COUNT
} nc_scene_id;

/* Camera presets of the street scene, in /v1/scene order. The calibration scene ignores them. */
typedef enum nc_preset {
    NC_PRESET_CLOSEUP = 0,
    NC_PRESET_STREET,
    NC_PRESET_PUDDLE,
    NC_PRESET_OVERVIEW,
    NC_PRESET_COUNT
} nc_preset;

typedef enum nc_view {
    NC_VIEW_FINAL = 0,
    NC_VIEW_ALBEDO,
    NC_VIEW_NORMAL,
    NC_VIEW_DEPTH,
    NC_VIEW_EDGES,
    NC_VIEW_SSS,
    NC_VIEW_COC,
    NC_VIEW_SHADOW,
    NC_VIEW_REFLECTIONS,
    NC_VIEW_DISTANCE_FIELD,
    NC_VIEW_REFLECTION_SHADOWS,
    NC_VIEW_COUNT
} nc_view;

typedef enum nc_format {
    NC_FORMAT_PNG = 0,
    NC_FORMAT_JPEG,
    NC_FORMAT_EXR,
    NC_FORMAT_COUNT
} nc_format;

typedef enum nc_exr_compression {
    NC_EXR_ZIP = 0,
    NC_EXR_NONE,
    NC_EXR_PIZ,
    NC_EXR_RLE,
    NC_EXR_ZIPS,
    NC_EXR_COMPRESSION_COUNT
} nc_exr_compression;

/* EXR layer groups (bit mask); `layers=` picks a subset, default all. */
enum {
    NC_LAYER_RGBA = 1u << 0,   /* R,G,B,A half */
    NC_LAYER_Z = 1u << 1,      /* Z float */
    NC_LAYER_N = 1u << 2,      /* N.X,N.Y,N.Z */
    NC_LAYER_ALBEDO = 1u << 3, /* albedo.R,G,B */
    NC_LAYER_COC = 1u << 4,    /* coc.Y */
    NC_LAYER_ALL = 0x1f
};

typedef enum nc_bokeh_shape {
    NC_BOKEH_CIRCLE = 0,
    NC_BOKEH_HEXAGON,
    NC_BOKEH_OCTAGON,
    NC_BOKEH_BLADES
} nc_bokeh_shape;

/* Effect toggles: bit i is effect i of nc_effect_names[]. New effects append at the end. */
typedef enum nc_effect {
    NC_FX_TESSELLATION = 0,
    NC_FX_HAIR,
    NC_FX_MSAA,
    NC_FX_SSS,
    NC_FX_SHADOWS,
    NC_FX_IBL,
    NC_FX_PLANAR_REFLECTIONS,
    NC_FX_BILLBOARD_REFLECTIONS,
    NC_FX_REFLECTION_SHADOWS,
    NC_FX_WET,
    NC_FX_RAIN,
    NC_FX_DOF,
    NC_FX_TONEMAP,
    NC_FX_COUNT
} nc_effect;

#define NC_FX_BIT(e) (1u << (e))
#define NC_FX_ALL ((1u << NC_FX_COUNT) - 1u)

typedef struct nc_frame_params {
    int32_t width, height;
    nc_scene_id scene;
    nc_preset preset;

    /* Camera overrides: has_* false means "take the preset's". */
    bool has_cam_pos, has_cam_target, has_fov, has_focus, has_focal_length, has_ev100;
    double cam_pos[3];
    double cam_target[3];
    double fov_deg;         /* vertical */
    double focus_m;         /* lens.focus_distance */
    double fstop;           /* lens.f_stop */
    double focal_length_mm; /* lens.focal_length_mm; when set it defines the fov */
    nc_bokeh_shape bokeh;
    int32_t bokeh_blades;      /* 3..16 for NC_BOKEH_BLADES; 6 hexagon, 8 octagon, 0 circle */
    double bokeh_rotation_deg; /* lens.bokeh_rotation: aperture turned clockwise; no effect on a
                                  circle */
    bool ev100_auto;
    double ev100;

    uint32_t effects; /* NC_FX_BIT mask */
    double time_s;
    uint32_t seed;
    int32_t accumulate;
    nc_view view;
    nc_format format;
    int32_t quality;
    nc_exr_compression exr_compression;
    uint32_t exr_layers; /* NC_LAYER_* mask */

    bool animate;     /* sessions only */
    int32_t fps;      /* sessions only */
    int32_t refine;   /* sessions only: sub-frames the stream converges to when still */
    double min_scale; /* sessions only: smallest internal stream render scale */
} nc_frame_params;

/* Names, indexed by the enums above. */
extern const char *const nc_scene_names[NC_SCENE_COUNT];
extern const char *const nc_preset_names[NC_PRESET_COUNT];
extern const char *const nc_view_names[NC_VIEW_COUNT];
extern const char *const nc_format_names[NC_FORMAT_COUNT];
extern const char *const nc_exr_compression_names[NC_EXR_COMPRESSION_COUNT];
extern const char *const nc_effect_names[NC_FX_COUNT];
extern const char *const nc_effect_descriptions[NC_FX_COUNT];

/* ---- errors (RFC 9457 problem details) ---- */

typedef struct api_invalid_param {
    char name[64];
    char reason[160];
} api_invalid_param;

typedef struct api_errors {
    int status; /* 0 = no error; else the HTTP status the first failure implies */
    char title[96];
    char detail[256];
    int count;   /* invalid_params recorded (capped at API_MAX_INVALID) */
    int dropped; /* further ones not recorded */
    api_invalid_param params[API_MAX_INVALID];
} api_errors;

/* Record a bad parameter. The first call fixes status (400 or 422) and title. */
void api_errors_add(api_errors *e, int status, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
void api_errors_clear(api_errors *e);

/* Write the problem+json body for e into a malloc'd NUL-terminated string (caller frees).
 * instance may be NULL; request_id may be NULL. Returns NULL only on allocation failure. */
char *api_problem_json(const api_errors *e, const char *instance, const char *request_id);

/* ---- parameters ---- */

/* The defaults of API.md (preset-dependent fields left unset via has_* = false). */
void api_params_defaults(nc_frame_params *p);

/* Parse a URL query string (`a=1&b=2`, percent-encoded, `+` = space) of length len, applying
 * each parameter onto *p (start from api_params_defaults). Unknown names, duplicates, malformed
 * or out-of-range values, bad UTF-8 and over-long values are all recorded in *e with status 400.
 * Returns true when e->status == 0. Never reads past query[len-1]. */
bool api_params_parse_query(const char *query, size_t len, nc_frame_params *p, api_errors *e);

/* Parse a JSON parameter set (the nested names of API.md) onto *p. Malformed JSON -> 400;
 * valid JSON with wrong types, unknown names or bad values -> 422. Safe on any bytes. */
bool api_params_parse_json(const char *json, size_t len, nc_frame_params *p, api_errors *e);

/* Parse CLI-style `name=value` arguments (same names and rules as the query string). */
bool api_params_parse_args(int argc, char *const argv[], nc_frame_params *p, api_errors *e);

/* Cross-field validation (pixel count, target != position, ...) run by all parsers at the end;
 * exposed for callers that build params by hand. */
bool api_params_validate(const nc_frame_params *p, api_errors *e);

/* Canonical query form: every parameter that differs from the defaults, fixed order, numbers in
 * shortest round-trip form. Equal params <=> equal strings. Returns bytes written (excluding
 * NUL) or -1 if cap is too small. */
int api_params_canonical(const nc_frame_params *p, char *out, size_t cap);

/* The full parameter set as a JSON object (nested names), malloc'd; caller frees. */
char *api_params_to_json(const nc_frame_params *p);

/* JSON merge patch (RFC 7396) of a session's params: apply patch onto *p (validated; on
 * failure *p is unchanged). */
bool api_params_merge_patch(nc_frame_params *p, const char *json, size_t len, api_errors *e);

/* 64-bit FNV-1a of a string, used for ETags. */
uint64_t api_hash64(const void *data, size_t len, uint64_t seed);

/* The OpenAPI 3.1 document (static, NUL-terminated). */
const char *api_openapi_json(void);

#endif
