/* test_api.c — unit tests of the request model (api/): query and CLI parsing of every
 * parameter and its bounds, malformed input, error collection, JSON parsing, merge patch,
 * canonical form, JSON output, problem+json and the OpenAPI document; and the private parameter
 * table (api_int.h): every row's offsets and kind match nc_frame_params, every member belongs
 * to exactly one row, and the generic copy / compare / reset / format / validate see each. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api_int.h"
#include "api_limits.h"
#include "nc_params.h"
#include "nc_test.h"
#include "tests/fuzz/fuzz_common.h"

static nc_frame_params P;
static api_errors E;

/* Parse a NUL-terminated query from the defaults into P / E. */
static bool q(const char *s) {
    api_params_defaults(&P);
    api_errors_clear(&E);
    return api_params_parse_query(s, strlen(s), &P, &E);
}

static bool j(const char *s) {
    api_params_defaults(&P);
    api_errors_clear(&E);
    return api_params_parse_json(s, strlen(s), &P, &E);
}

/* E names `name` with a reason containing `why` (NULL: any reason). */
static bool named(const char *name, const char *why) {
    for (int i = 0; i < E.count; i++)
        if (strcmp(E.params[i].name, name) == 0 && (!why || strstr(E.params[i].reason, why)))
            return true;
    return false;
}

static void dump_errors(void) {
    for (int i = 0; i < E.count; i++)
        fprintf(stderr, "    [%s] %s\n", E.params[i].name, E.params[i].reason);
    if (E.detail[0]) fprintf(stderr, "    detail: %s\n", E.detail);
}

#define ACCEPT(s)                                                                                  \
    do {                                                                                           \
        bool ok_ = q(s);                                                                           \
        NC_CHECKF(ok_ &&E.status == 0, "query should be accepted: %s", s);                         \
        if (!ok_) dump_errors();                                                                   \
    } while (0)

/* Rejected with 400, exactly one error, on `name`, reason containing `why`. */
#define REJECT(s, name, why)                                                                       \
    do {                                                                                           \
        bool ok_ = q(s);                                                                           \
        NC_CHECKF(!ok_ && E.status == 400 && E.count == 1 && named(name, why),                     \
                  "query should be rejected on %s (%s): %s", name, why ? why : "*", s);            \
        if (ok_ || E.count != 1 || !named(name, why)) dump_errors();                               \
    } while (0)

#define JACCEPT(s)                                                                                 \
    do {                                                                                           \
        bool ok_ = j(s);                                                                           \
        NC_CHECKF(ok_ &&E.status == 0, "JSON should be accepted: %s", s);                          \
        if (!ok_) dump_errors();                                                                   \
    } while (0)

#define JREJECT(s, st, name, why)                                                                  \
    do {                                                                                           \
        bool ok_ = j(s);                                                                           \
        NC_CHECKF(!ok_ && E.status == (st) && (!(name) || named((name), (why))),                   \
                  "JSON should be rejected with %d on %s: %s", st, (name) ? (name) : "-", s);      \
        if (ok_ || E.status != (st) || ((name) && !named((name), (why)))) dump_errors();           \
    } while (0)

/* ---------------------------------------------------------------- defaults and names */

static void test_defaults(void) {
    nc_frame_params p;
    memset(&p, 0x5a, sizeof p);
    api_params_defaults(&p);
    NC_CHECK(p.width == 1280 && p.height == 720);
    NC_CHECK(p.scene == NC_SCENE_STREET && p.preset == NC_PRESET_CLOSEUP);
    NC_CHECK(!p.has_cam_pos && !p.has_cam_target && !p.has_fov && !p.has_focus);
    NC_CHECK(!p.has_focal_length && !p.has_ev100 && !p.ev100_auto);
    NC_CHECK(p.fstop == 2.8 && p.bokeh == NC_BOKEH_HEXAGON && p.bokeh_blades == 6);
    NC_CHECK(p.bokeh_rotation_deg == API_BOKEH_ROTATION_DEFAULT && p.bokeh_rotation_deg == 0);
    NC_CHECK(p.effects == NC_FX_ALL && p.effects == 0x1fff);
    NC_CHECK(p.time_s == 0 && p.seed == 0 && p.accumulate == 1);
    NC_CHECK(p.view == NC_VIEW_FINAL && p.format == NC_FORMAT_PNG && p.quality == 85);
    NC_CHECK(p.exr_compression == NC_EXR_ZIP && p.exr_layers == NC_LAYER_ALL);
    NC_CHECK(!p.animate && p.fps == 10);
    api_errors_clear(&E);
    NC_CHECK(api_params_validate(&p, &E) && E.status == 0);
    char buf[16];
    NC_CHECK(api_params_canonical(&p, buf, sizeof buf) == 0 && buf[0] == '\0');
    NC_CHECK(q("") && nc_params_same(&P, &p));
    NC_CHECK(q("&&&") && nc_params_same(&P, &p));
}

static void test_names(void) {
    NC_CHECK(strcmp(nc_scene_names[NC_SCENE_CALIBRATION], "calibration") == 0);
    NC_CHECK(strcmp(nc_preset_names[NC_PRESET_OVERVIEW], "overview") == 0);
    NC_CHECK(strcmp(nc_view_names[NC_VIEW_REFLECTIONS], "reflections") == 0);
    NC_CHECK(strcmp(nc_format_names[NC_FORMAT_EXR], "exr") == 0);
    NC_CHECK(strcmp(nc_exr_compression_names[NC_EXR_ZIPS], "zips") == 0);
    const char *fx[] = {"tessellation",
                        "hair",
                        "msaa",
                        "sss",
                        "shadows",
                        "ibl",
                        "planar_reflections",
                        "billboard_reflections",
                        "reflection_shadows",
                        "wet",
                        "rain",
                        "dof",
                        "tonemap"};
    for (int i = 0; i < NC_FX_COUNT; i++) {
        NC_CHECK(strcmp(nc_effect_names[i], fx[i]) == 0);
        NC_CHECK(nc_effect_descriptions[i] && strlen(nc_effect_descriptions[i]) > 10);
        NC_CHECK(!strchr(nc_effect_descriptions[i], '\n'));
    }
}

static void test_hash(void) {
    NC_CHECK(api_hash64("", 0, 0) == 0xcbf29ce484222325ull);
    NC_CHECK(api_hash64("a", 1, 0) == 0xaf63dc4c8601ec8cull);
    NC_CHECK(api_hash64("foobar", 6, 0) == 0x85944171f73967e8ull);
    NC_CHECK(api_hash64("bar", 3, api_hash64("foo", 3, 0)) == api_hash64("foobar", 6, 0));
    NC_CHECK(api_hash64("width=17", 8, 0) != api_hash64("width=18", 8, 0));
}

/* ---------------------------------------------------------------- every parameter */

static void test_each_param(void) {
    ACCEPT("width=640&height=480");
    NC_CHECK(P.width == 640 && P.height == 480);
    ACCEPT("scene=calibration");
    NC_CHECK(P.scene == NC_SCENE_CALIBRATION);
    for (int i = 0; i < NC_PRESET_COUNT; i++) {
        char b[64];
        snprintf(b, sizeof b, "preset=%s", nc_preset_names[i]);
        ACCEPT(b);
        NC_CHECK(P.preset == (nc_preset)i);
    }
    ACCEPT("cam_pos=1,-2.5,3e2&cam_target=0,0,-1");
    NC_CHECK(P.has_cam_pos && P.cam_pos[0] == 1 && P.cam_pos[1] == -2.5 && P.cam_pos[2] == 300);
    NC_CHECK(P.has_cam_target && P.cam_target[2] == -1);
    ACCEPT("fov=45.5");
    NC_CHECK(P.has_fov && P.fov_deg == 45.5);
    ACCEPT("focus=2.25&fstop=1.4");
    NC_CHECK(P.has_focus && P.focus_m == 2.25 && P.fstop == 1.4);
    ACCEPT("focal_length=50");
    NC_CHECK(P.has_focal_length && P.focal_length_mm == 50 && !P.has_fov);
    ACCEPT("ev100=12.5");
    NC_CHECK(P.has_ev100 && !P.ev100_auto && P.ev100 == 12.5);
    ACCEPT("ev100=auto");
    NC_CHECK(P.has_ev100 && P.ev100_auto);
    ACCEPT("time=12.5&seed=4294967295&accumulate=16");
    NC_CHECK(P.time_s == 12.5 && P.seed == 4294967295u && P.accumulate == 16);
    for (int i = 0; i < NC_VIEW_COUNT; i++) {
        char b[64];
        snprintf(b, sizeof b, "view=%s", nc_view_names[i]);
        ACCEPT(b);
        NC_CHECK(P.view == (nc_view)i);
    }
    for (int i = 0; i < NC_FORMAT_COUNT; i++) {
        char b[64];
        snprintf(b, sizeof b, "format=%s", nc_format_names[i]);
        ACCEPT(b);
        NC_CHECK(P.format == (nc_format)i);
    }
    for (int i = 0; i < NC_EXR_COMPRESSION_COUNT; i++) {
        char b[64];
        snprintf(b, sizeof b, "exr_compression=%s", nc_exr_compression_names[i]);
        ACCEPT(b);
        NC_CHECK(P.exr_compression == (nc_exr_compression)i);
    }
    ACCEPT("quality=1");
    NC_CHECK(P.quality == 1);
    ACCEPT("animate=true&fps=30");
    NC_CHECK(P.animate && P.fps == 30);
    ACCEPT("animate=1");
    NC_CHECK(P.animate);
    ACCEPT("animate=0");
    NC_CHECK(!P.animate);
    ACCEPT("animate=false");
    NC_CHECK(!P.animate);
    REJECT("animate=yes", "animate", "true");
    REJECT("animate=TRUE", "animate", NULL);
    REJECT("scene=Street", "scene", "one of");
    REJECT("preset=nope", "preset", "closeup");
    REJECT("view=x", "view", NULL);
    REJECT("format=gif", "format", NULL);
    REJECT("exr_compression=b44", "exr_compression", NULL);
    ACCEPT("scene=street&preset=puddle&view=coc&format=exr");
    NC_CHECK(P.preset == NC_PRESET_PUDDLE && P.view == NC_VIEW_COC && P.format == NC_FORMAT_EXR);
    /* Percent-encoding and '+' apply to names and values. */
    ACCEPT("%77idth=%31%30%30&sc%65ne=calibration");
    NC_CHECK(P.width == 100 && P.scene == NC_SCENE_CALIBRATION);
}

typedef struct bound {
    const char *name, *min, *max, *below, *above;
} bound;

static void test_bounds(void) {
    const bound b[] = {
        {"width", "16", "4096", "15", "4097"},
        {"height", "16", "4096", "15", "4097"},
        {"fov", "5", "120", "4.999", "120.0001"},
        {"focus", "0.05", "10000", "0.0499", "10000.01"},
        {"fstop", "0.7", "64", "0.69", "64.5"},
        {"bokeh_rotation", "0", "360", "-1", "361"},
        {"focal_length", "4", "600", "3.9", "601"},
        {"ev100", "-10", "20", "-10.5", "20.01"},
        {"time", "0", "86400", "-0.001", "86400.5"},
        {"seed", "0", "4294967295", "-1", "4294967296"},
        {"accumulate", "1", "256", "0", "257"},
        {"quality", "1", "100", "0", "101"},
        {"fps", "1", "60", "0", "61"},
        {"refine", "1", "256", "0", "257"},
        {"min_scale", "0.25", "1", "0.2", "1.01"},
    };
    char s[128];
    for (size_t i = 0; i < sizeof b / sizeof b[0]; i++) {
        snprintf(s, sizeof s, "%s=%s", b[i].name, b[i].min);
        ACCEPT(s);
        snprintf(s, sizeof s, "%s=%s", b[i].name, b[i].max);
        ACCEPT(s);
        snprintf(s, sizeof s, "%s=%s", b[i].name, b[i].below);
        REJECT(s, b[i].name, "between");
        snprintf(s, sizeof s, "%s=%s", b[i].name, b[i].above);
        REJECT(s, b[i].name, "between");
    }
    REJECT("width=15", "width", "must be between 16 and 4096");
    ACCEPT("fov=5&height=16&width=4096");
    NC_CHECK(P.fov_deg == API_FOV_MIN && P.height == API_HEIGHT_MIN && P.width == API_WIDTH_MAX);
    ACCEPT("seed=0");
    ACCEPT("time=-0");
    NC_CHECK(P.time_s == 0 && !signbit(P.time_s));
    /* Integers beyond long long are range errors, not wrap-arounds. */
    REJECT("width=99999999999999999999999", "width", "between");
    REJECT("seed=-99999999999999999999999", "seed", "between");
    REJECT("seed=18446744073709551617", "seed", "between");
}

static void test_numbers_strict(void) {
    const char *bad[] = {"NaN",  "nan",   "inf",  "-inf",  "+inf", "infinity", "-Infinity",
                         "0x10", "0x1p3", " 1",   "1 ",    "+ 1",  "1,",       "1e",
                         "e5",   "--1",   "1..2", "1e5e5", "abc",  "1f",       "٣"};
    char s[128];
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(s, sizeof s, "fov=%s", bad[i]);
        REJECT(s, "fov", NULL);
        snprintf(s, sizeof s, "width=%s", bad[i]);
        REJECT(s, "width", NULL);
    }
    REJECT("fov=nan", "fov", "not a number");
    REJECT("fov=1e999", "fov", "finite");
    REJECT("fov=-1e999", "fov", "finite");
    REJECT("ev100=1e999", "ev100", NULL);
    REJECT("fov=", "fov", "empty");
    REJECT("width=", "width", "empty");
    REJECT("fov=%2030", "fov", NULL); /* leading space */
    REJECT("fov=30+", "fov", NULL);   /* '+' decodes to a trailing space */
    REJECT("width=1.5", "width", "integer");
    REJECT("width=1e3", "width", "integer");
    REJECT("width=100.0", "width", "integer");
    REJECT("seed=0x10", "seed", "not a number");
    ACCEPT("width=%2B100&fov=.5e1&time=1.&focus=5E-2");
    NC_CHECK(P.width == 100 && P.fov_deg == 5 && P.time_s == 1 && P.focus_m == 0.05);
    ACCEPT("width=0000100");
    NC_CHECK(P.width == 100);
    ACCEPT("cam_pos=1e-320,0,0"); /* subnormal: finite, accepted */
    NC_CHECK(P.cam_pos[0] > 0 && P.cam_pos[0] < 1e-300);
    ACCEPT("cam_pos=-0,0,-0");
    NC_CHECK(!signbit(P.cam_pos[0]) && !signbit(P.cam_pos[2]));
}

static void test_vectors(void) {
    ACCEPT("cam_pos=1,2,3");
    REJECT("cam_pos=1,2", "cam_pos", "three");
    REJECT("cam_pos=1,2,3,4", "cam_pos", "three");
    REJECT("cam_pos=1,2,3,", "cam_pos", NULL);
    REJECT("cam_pos=,1,2", "cam_pos", NULL);
    REJECT("cam_pos=1,,2", "cam_pos", NULL);
    REJECT("cam_pos=1,2,nan", "cam_pos", NULL);
    REJECT("cam_pos=1,2,inf", "cam_pos", NULL);
    REJECT("cam_pos=1,2,1e999", "cam_pos", NULL);
    REJECT("cam_target=1;2;3", "cam_target", NULL);
    REJECT("cam_target=1, 2, 3", "cam_target", NULL);
    REJECT("cam_pos=1,2,3&cam_target=1,2,3", "cam_target", "differ");
    ACCEPT("cam_pos=1,2,3&cam_target=1,2,3.0000001");
    ACCEPT("cam_target=1,2,3"); /* alone: can't be compared with the preset's position here */
}

static void test_bokeh_ev_bool(void) {
    ACCEPT("bokeh=circle");
    NC_CHECK(P.bokeh == NC_BOKEH_CIRCLE && P.bokeh_blades == 0);
    ACCEPT("bokeh=hexagon");
    NC_CHECK(P.bokeh == NC_BOKEH_HEXAGON && P.bokeh_blades == 6);
    ACCEPT("bokeh=octagon");
    NC_CHECK(P.bokeh == NC_BOKEH_OCTAGON && P.bokeh_blades == 8);
    ACCEPT("bokeh=blades:3");
    NC_CHECK(P.bokeh == NC_BOKEH_BLADES && P.bokeh_blades == 3);
    ACCEPT("bokeh=blades%3A16");
    NC_CHECK(P.bokeh == NC_BOKEH_BLADES && P.bokeh_blades == 16);
    REJECT("bokeh=blades:2", "bokeh", "3 and 16");
    REJECT("bokeh=blades:17", "bokeh", "3 and 16");
    REJECT("bokeh=blades:", "bokeh", NULL);
    REJECT("bokeh=blades:5.5", "bokeh", "integer");
    REJECT("bokeh=blades:x", "bokeh", NULL);
    REJECT("bokeh=square", "bokeh", "circle");
    REJECT("bokeh=Circle", "bokeh", NULL);
    ACCEPT("bokeh_rotation=30");
    NC_CHECK(P.bokeh_rotation_deg == 30 &&
             P.bokeh == NC_BOKEH_HEXAGON); /* the shape is its own parameter */
    ACCEPT("bokeh=blades:5&bokeh_rotation=12.5");
    NC_CHECK(P.bokeh == NC_BOKEH_BLADES && P.bokeh_blades == 5 && P.bokeh_rotation_deg == 12.5);
    ACCEPT("bokeh_rotation=-0");
    NC_CHECK(P.bokeh_rotation_deg == 0 && !signbit(P.bokeh_rotation_deg));
    ACCEPT("bokeh=circle&bokeh_rotation=45"); /* accepted, though a circle looks the same */
    NC_CHECK(P.bokeh == NC_BOKEH_CIRCLE && P.bokeh_rotation_deg == 45);
    REJECT("bokeh_rotation=-1", "bokeh_rotation", "between 0 and 360");
    REJECT("bokeh_rotation=361", "bokeh_rotation", "between 0 and 360");
    REJECT("bokeh_rotation=360.00000000000006", "bokeh_rotation", "between");
    REJECT("bokeh_rotation=NaN", "bokeh_rotation", "not a number");
    REJECT("bokeh_rotation=nan", "bokeh_rotation", "not a number");
    REJECT("bokeh_rotation=inf", "bokeh_rotation", NULL);
    REJECT("bokeh_rotation=1e999", "bokeh_rotation", "finite");
    REJECT("bokeh_rotation=30deg", "bokeh_rotation", "not a number");
    REJECT("bokeh_rotation=", "bokeh_rotation", "empty");
    REJECT("bokeh_rotation=1&bokeh_rotation=2", "bokeh_rotation", "twice");
    REJECT("ev100=Auto", "ev100", "auto");
    REJECT("ev100=-10.01", "ev100", "between");
    ACCEPT("ev100=-10");
    NC_CHECK(P.ev100 == -10 && !P.ev100_auto);
}

static void test_effects(void) {
    ACCEPT("effects=none");
    NC_CHECK(P.effects == 0);
    ACCEPT("effects=all");
    NC_CHECK(P.effects == NC_FX_ALL);
    ACCEPT("effects=-dof");
    NC_CHECK(P.effects == (NC_FX_ALL & ~NC_FX_BIT(NC_FX_DOF)));
    ACCEPT("effects=none,dof,%2Bhair");
    NC_CHECK(P.effects == (NC_FX_BIT(NC_FX_DOF) | NC_FX_BIT(NC_FX_HAIR)));
    ACCEPT("effects=none,+sss"); /* a raw '+' decodes to a space and still means "on" */
    NC_CHECK(P.effects == NC_FX_BIT(NC_FX_SSS));
    ACCEPT("effects=-dof,dof");
    NC_CHECK(P.effects == NC_FX_ALL);
    ACCEPT("effects=-rain,all,-wet");
    NC_CHECK(P.effects == (NC_FX_ALL & ~NC_FX_BIT(NC_FX_WET)));
    ACCEPT("effects=-tessellation,-tonemap,none,tonemap");
    NC_CHECK(P.effects == NC_FX_BIT(NC_FX_TONEMAP));
    REJECT("effects=-bloom", "effects", "bloom");
    REJECT("effects=dof,,hair", "effects", "empty");
    REJECT("effects=dof,", "effects", "empty");
    REJECT("effects=DOF", "effects", NULL);
    REJECT("effects=-", "effects", NULL);
    /* One bad token leaves the mask as it was. */
    q("effects=none,bogus");
    NC_CHECK(P.effects == NC_FX_ALL);
}

static void test_layers(void) {
    ACCEPT("format=exr&layers=rgba");
    NC_CHECK(P.exr_layers == NC_LAYER_RGBA);
    ACCEPT("layers=Z,N,ALBEDO,coc");
    NC_CHECK(P.exr_layers == (NC_LAYER_Z | NC_LAYER_N | NC_LAYER_ALBEDO | NC_LAYER_COC));
    ACCEPT("layers=rgba,rgba");
    NC_CHECK(P.exr_layers == NC_LAYER_RGBA);
    REJECT("layers=rgb", "layers", NULL);
    REJECT("layers=rgba,,z", "layers", NULL);
    REJECT("layers=,", "layers", NULL);
}

/* ---------------------------------------------------------------- malformed queries */

static void test_query_structure(void) {
    ACCEPT("width=100&&height=100&");
    NC_CHECK(P.width == 100 && P.height == 100);
    REJECT("width", "width", "name=value");
    REJECT("width=100&fov", "fov", "name=value");
    REJECT("zoom=2", "zoom", "unknown parameter");
    REJECT("Width=100", "Width", "unknown");
    REJECT("=5", "", "unknown");
    REJECT("width=100&width=100", "width", "given twice");
    REJECT("fov=30&fov=31&fov=32", "fov", "given twice"); /* reported once */
    REJECT("width=100&wi%64th=200", "width", "twice");
    /* Value containing '=' is just the rest of the segment. */
    REJECT("scene=street=1", "scene", NULL);
}

static void test_query_escapes(void) {
    REJECT("scene=%", "scene", "percent");
    REJECT("scene=%4", "scene", "percent");
    REJECT("scene=%zz", "scene", "percent");
    REJECT("scene=%G0", "scene", "percent");
    REJECT("scene=street%", "scene", "percent");
    REJECT("sc%zzene=street", "", "percent");
    REJECT("scene=street%00", "scene", "NUL");
    REJECT("scene=str%00eet", "scene", "NUL");
    REJECT("width=1%000", "width", "NUL");
    q("wid%00th=100");
    NC_CHECK(E.count == 1 && E.params[0].reason[0] && strstr(E.params[0].reason, "unknown"));
    /* The recorded name is printable: the NUL became '?'. */
    NC_CHECK(E.count == 1 && strcmp(E.params[0].name, "wid?th") == 0);
}

static void test_query_utf8(void) {
    REJECT("scene=%C3%A9", "scene", "one of");      /* valid UTF-8, unknown name */
    REJECT("scene=%C0%AF", "scene", "UTF-8");       /* overlong '/' */
    REJECT("scene=%E0%80%AF", "scene", "UTF-8");    /* overlong 3-byte */
    REJECT("scene=%F0%80%80%AF", "scene", "UTF-8"); /* overlong 4-byte */
    REJECT("scene=%ED%A0%80", "scene", "UTF-8");    /* surrogate U+D800 */
    REJECT("scene=%ED%BF%BF", "scene", "UTF-8");    /* surrogate U+DFFF */
    REJECT("scene=%F4%90%80%80", "scene", "UTF-8"); /* above U+10FFFF */
    REJECT("scene=%FF", "scene", "UTF-8");
    REJECT("scene=%E2%82", "scene", "UTF-8");                    /* truncated */
    REJECT("scene=%80", "scene", "UTF-8");                       /* lone continuation */
    REJECT("scene=\xC3\x28", "scene", "UTF-8");                  /* raw invalid bytes */
    REJECT("effects=%F0%9F%98%80", "effects", "unknown effect"); /* 4-byte emoji is valid */
    q("%FF%FE=1");
    NC_CHECK(E.count == 1 && strcmp(E.params[0].name, "??") == 0);
}

static void test_query_lengths(void) {
    char s[API_VALUE_MAX + 64];
    /* API_VALUE_MAX bytes: not "too long" (but not a scene either). */
    int o = snprintf(s, sizeof s, "scene=");
    memset(s + o, 'a', API_VALUE_MAX);
    s[o + API_VALUE_MAX] = '\0';
    REJECT(s, "scene", "one of");
    s[o + API_VALUE_MAX] = 'a';
    s[o + API_VALUE_MAX + 1] = '\0';
    REJECT(s, "scene", "longer than 256");
    /* Decoded length counts: 86 x %41 = 86 bytes is fine, 257 encoded bytes decoding short too. */
    char t[4 * API_VALUE_MAX];
    o = snprintf(t, sizeof t, "scene=");
    for (int i = 0; i < API_VALUE_MAX + 1; i++) o += snprintf(t + o, sizeof t - (size_t)o, "%%41");
    REJECT(t, "scene", "longer");

    /* 1 MB query: refused as a whole, quickly, without touching params. */
    size_t big = 1u << 20;
    char *m = malloc(big);
    NC_REQUIRE(m);
    for (size_t i = 0; i < big; i += 10)
        memcpy(m + i, i + 10 <= big ? "width=100&" : "wwwwwwwwww", i + 10 <= big ? 10 : big - i);
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_query(m, big, &P, &E));
    NC_CHECK(E.status == 400 && strstr(E.detail, "8192"));
    NC_CHECK(P.width == 1280);
    /* A query at exactly the limit is parsed (and its errors capped, counting the rest). */
    memset(m, '&', API_QUERY_MAX);
    for (size_t i = 0; i + 6 <= API_QUERY_MAX; i += 6) memcpy(m + i, "zz=1&&", 6);
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_query(m, API_QUERY_MAX, &P, &E));
    NC_CHECK(E.count == API_MAX_INVALID && E.dropped > 0);
    NC_CHECK(E.count + E.dropped == API_QUERY_MAX / 6);
    /* The parser never reads past len: a query that continues beyond len is ignored. */
    const char *pre = "width=100&height=200";
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(api_params_parse_query(pre, 9, &P, &E) && P.width == 100 && P.height == 720);
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_query(pre, 8, &P, &E) && named("width", "between"));
    free(m);
}

static void test_all_errors_collected(void) {
    NC_CHECK(!q("width=5&fov=abc&seed=-1"));
    NC_CHECK(E.status == 400 && E.count == 3);
    NC_CHECK(named("width", "between 16 and 4096") && named("fov", "not a number") &&
             named("seed", NULL));
    NC_CHECK(!q("zoom=1&width=1&width=2&scene=moon&effects=-x&layers=q&quality=0&fps=100"));
    NC_CHECK(E.count == 8);
    NC_CHECK(named("zoom", "unknown") && named("width", "between") && named("scene", NULL));
    NC_CHECK(named("effects", NULL) && named("layers", NULL) && named("quality", NULL) &&
             named("fps", NULL));
    NC_CHECK(named("width", "twice"));
    /* Problem detail summarises them. */
    char *body = api_problem_json(&E, NULL, NULL);
    NC_REQUIRE(body);
    cJSON *doc = cJSON_Parse(body);
    NC_CHECK(doc && cJSON_GetArraySize(cJSON_GetObjectItem(doc, "invalid_params")) == 8);
    NC_CHECK(doc && strstr(cJSON_GetStringValue(cJSON_GetObjectItem(doc, "detail")),
                           "8 invalid parameters"));
    cJSON_Delete(doc);
    free(body);
}

static void test_cross_field(void) {
    ACCEPT("width=4096&height=2048"); /* exactly API_PIXELS_MAX */
    NC_CHECK((long)P.width * P.height == API_PIXELS_MAX);
    NC_CHECK(!q("width=4096&height=2049"));
    NC_CHECK(E.count == 2 && named("width", "8388608 pixels") && named("height", "8388608 pixels"));
    NC_CHECK(!q("fov=40&focal_length=50"));
    NC_CHECK(E.count == 2 && named("fov", "either") && named("focal_length", "either"));
    /* A field that failed to parse is not blamed again by validation. */
    NC_CHECK(!q("width=5000&height=4096"));
    NC_CHECK(E.count == 1 && named("width", "between"));
    /* Hand-built params. */
    nc_frame_params p;
    api_params_defaults(&p);
    p.bokeh = NC_BOKEH_BLADES, p.bokeh_blades = 2;
    api_errors_clear(&E);
    NC_CHECK(!api_params_validate(&p, &E) && named("bokeh", NULL) && E.status == 400);
    api_params_defaults(&p);
    p.bokeh = NC_BOKEH_OCTAGON; /* blades left at 6 */
    api_errors_clear(&E);
    NC_CHECK(!api_params_validate(&p, &E) && named("bokeh", NULL));
    const double bad_rot[] = {NAN, -NAN, INFINITY, -INFINITY, -1, 361, -1e-300};
    for (size_t i = 0; i < sizeof bad_rot / sizeof bad_rot[0]; i++) {
        api_params_defaults(&p);
        p.bokeh_rotation_deg = bad_rot[i];
        api_errors_clear(&E);
        NC_CHECKF(!api_params_validate(&p, &E) && E.count == 1 &&
                      named("bokeh_rotation", "between") && E.status == 400,
                  "bokeh_rotation %g validated", bad_rot[i]);
    }
    api_params_defaults(&p);
    p.view = (nc_view)NC_VIEW_COUNT, p.exr_layers = 0, p.fstop = NAN, p.effects = 1u << 20;
    p.has_fov = true, p.fov_deg = INFINITY, p.quality = 0, p.ev100_auto = true;
    api_errors_clear(&E);
    NC_CHECK(!api_params_validate(&p, &E));
    NC_CHECK(named("view", NULL) && named("layers", NULL) && named("fstop", NULL) &&
             named("effects", NULL));
    NC_CHECK(named("fov", NULL) && named("quality", NULL) && named("ev100", NULL) && E.count == 7);
    api_params_defaults(&p);
    p.has_cam_pos = p.has_cam_target = true;
    api_errors_clear(&E);
    NC_CHECK(!api_params_validate(&p, &E) && named("cam_target", "differ"));
}

static void test_args(void) {
    char *argv[] = {"width=320", "effects=+dof,-hair", "scene=calibration", "cam_pos=0,0,1"};
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(api_params_parse_args(4, argv, &P, &E));
    NC_CHECK(P.width == 320 && P.scene == NC_SCENE_CALIBRATION && P.has_cam_pos);
    NC_CHECK(P.effects == (NC_FX_ALL & ~NC_FX_BIT(NC_FX_HAIR)));
    /* No percent-decoding on the command line; same errors otherwise. */
    char *bad[] = {"width=%31", "verbose", "width=2", "fov=1e999", "scene=street"};
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_args(5, bad, &P, &E));
    NC_CHECK(E.count == 4 && named("width", "not a number") && named("verbose", "name=value"));
    NC_CHECK(named("width", "twice") && named("fov", "finite") && E.status == 400);
    char longv[API_VALUE_MAX + 16];
    memset(longv, '1', sizeof longv);
    memcpy(longv, "seed=", 5);
    longv[sizeof longv - 1] = '\0';
    char *lv[] = {longv};
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_args(1, lv, &P, &E) && named("seed", "longer"));
    char *rot[] = {"bokeh=octagon", "bokeh_rotation=22.5"};
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(api_params_parse_args(2, rot, &P, &E) && P.bokeh == NC_BOKEH_OCTAGON &&
             P.bokeh_rotation_deg == 22.5);
    char *badrot[] = {"bokeh_rotation=400"};
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_args(1, badrot, &P, &E) && E.count == 1 &&
             named("bokeh_rotation", "between"));
}

/* ---------------------------------------------------------------- JSON */

static void test_json_valid(void) {
    JACCEPT("{}");
    NC_CHECK(P.width == 1280);
    JACCEPT(" {\"width\": 640, \"height\": 360, \"scene\": \"calibration\",\n"
            " \"camera\": {\"preset\": \"street\", \"position\": [1, 2, 3], \"target\": [0, 0, "
            "-1], \"fov\": 30},\n"
            " \"lens\": {\"focus_distance\": 4, \"f_stop\": 1.8, \"bokeh\": \"blades:7\", "
            "\"bokeh_rotation\": 7.5},\n"
            " \"exposure\": {\"ev100\": \"auto\"}, \"effects\": {\"dof\": false, \"rain\": true},\n"
            " \"time\": 3.5, \"seed\": 4294967295, \"accumulate\": 8,\n"
            " \"output\": {\"view\": \"depth\", \"format\": \"exr\", \"quality\": 90, "
            "\"exr_compression\": \"piz\",\n"
            "   \"layers\": [\"RGBA\", \"z\"]}, \"animate\": true, \"fps\": 24} \r\n");
    NC_CHECK(P.width == 640 && P.height == 360 && P.scene == NC_SCENE_CALIBRATION);
    NC_CHECK(P.preset == NC_PRESET_STREET && P.has_cam_pos && P.cam_pos[1] == 2 &&
             P.cam_target[2] == -1);
    NC_CHECK(P.has_fov && P.fov_deg == 30 && P.has_focus && P.focus_m == 4 && P.fstop == 1.8);
    NC_CHECK(P.bokeh == NC_BOKEH_BLADES && P.bokeh_blades == 7 && P.has_ev100 && P.ev100_auto);
    NC_CHECK(P.bokeh_rotation_deg == 7.5);
    NC_CHECK(P.effects == (NC_FX_ALL & ~NC_FX_BIT(NC_FX_DOF)) && P.time_s == 3.5 &&
             P.seed == 4294967295u);
    NC_CHECK(P.accumulate == 8 && P.view == NC_VIEW_DEPTH && P.format == NC_FORMAT_EXR &&
             P.quality == 90);
    NC_CHECK(P.exr_compression == NC_EXR_PIZ && P.exr_layers == (NC_LAYER_RGBA | NC_LAYER_Z));
    NC_CHECK(P.animate && P.fps == 24);
    JACCEPT("{\"lens\": {\"focal_length_mm\": 85}, \"exposure\": {\"ev100\": -3.25}}");
    NC_CHECK(P.has_focal_length && P.focal_length_mm == 85 && P.ev100 == -3.25 && !P.ev100_auto);
    JACCEPT("{\"width\": 100.0, \"seed\": 0}"); /* integral doubles are integers */
    NC_CHECK(P.width == 100);
    JACCEPT("{\"camera\": {\"fov\": null}, \"effects\": null, \"exposure\": {}}");
    NC_CHECK(!P.has_fov && P.effects == NC_FX_ALL);
}

static void test_json_malformed(void) {
    JREJECT("", 400, NULL, NULL);
    JREJECT("   ", 400, NULL, NULL);
    JREJECT("{", 400, NULL, NULL);
    JREJECT("{\"width\": 100,}", 400, NULL, NULL);
    JREJECT("{\"width\": 100} x", 400, NULL, NULL);
    JREJECT("{\"width\": 100}{}", 400, NULL, NULL);
    JREJECT("[]", 400, NULL, NULL);
    JREJECT("[{\"width\": 100}]", 400, NULL, NULL);
    JREJECT("1", 400, NULL, NULL);
    JREJECT("null", 400, NULL, NULL);
    JREJECT("\"width\"", 400, NULL, NULL);
    JREJECT("{'width': 100}", 400, NULL, NULL);
    JREJECT("{\"scene\": \"\xC0\xAF\"}", 400, NULL, NULL);       /* overlong */
    JREJECT("{\"scene\": \"\xED\xA0\x80\"}", 400, NULL, NULL);   /* surrogate */
    JREJECT("{\"scene\": \"\\ud800\"}", 400, NULL, NULL);        /* lone escaped surrogate */
    JREJECT("{\"scene\": \"street\\u0000x\"}", 400, NULL, NULL); /* would truncate to "street" */
    NC_CHECK(strstr(E.detail, "u0000"));
    /* Raw NUL inside the given length. */
    const char nul[] = "{\"scene\": \"street\0\"}";
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_json(nul, sizeof nul - 1, &P, &E) && E.status == 400);
    /* Length is honoured: the object continues past len. */
    const char *cut = "{\"width\": 100}";
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_json(cut, 5, &P, &E) && E.status == 400);
    /* Over API_BODY_MAX. */
    size_t n = API_BODY_MAX + 1;
    char *big = malloc(n);
    NC_REQUIRE(big);
    memset(big, ' ', n);
    big[0] = '{', big[n - 1] = '}';
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(!api_params_parse_json(big, n, &P, &E) && E.status == 400);
    NC_CHECK(api_params_parse_json(big, n - 1 - 1, &P, &E) == false); /* "{   " unterminated */
    big[API_BODY_MAX - 1] = '}';
    api_params_defaults(&P);
    api_errors_clear(&E);
    NC_CHECK(api_params_parse_json(big, API_BODY_MAX, &P, &E)); /* exactly the limit */
    free(big);
    /* Deep nesting is refused, not a stack overflow. */
    char deep[4000];
    size_t o = 0;
    o += (size_t)snprintf(deep, sizeof deep, "{\"camera\":");
    while (o < 3000) deep[o++] = '[';
    deep[o] = '\0';
    JREJECT(deep, 400, NULL, NULL);
}

static void test_json_422(void) {
    JREJECT("{\"width\": \"100\"}", 422, "width", "integer");
    JREJECT("{\"width\": 100.5}", 422, "width", "integer");
    JREJECT("{\"width\": 1e999}", 422, "width", "finite");
    JREJECT("{\"width\": 15}", 422, "width", "between 16 and 4096");
    JREJECT("{\"width\": true}", 422, "width", NULL);
    JREJECT("{\"seed\": -1}", 422, "seed", NULL);
    JREJECT("{\"seed\": 4294967296}", 422, "seed", NULL);
    JREJECT("{\"scene\": 1}", 422, "scene", "string");
    JREJECT("{\"scene\": \"moon\"}", 422, "scene", "one of");
    JREJECT("{\"camera\": 5}", 422, "camera", "object");
    JREJECT("{\"camera\": {\"fov\": \"30\"}}", 422, "camera.fov", "number");
    JREJECT("{\"camera\": {\"fov\": 200}}", 422, "camera.fov", "between 5 and 120");
    JREJECT("{\"camera\": {\"fov\": -1e999}}", 422, "camera.fov", "finite");
    JREJECT("{\"camera\": {\"zoom\": 2}}", 422, "camera.zoom", "unknown");
    JREJECT("{\"camera\": {\"position\": [1, 2]}}", 422, "camera.position", "three");
    JREJECT("{\"camera\": {\"position\": [1, 2, \"3\"]}}", 422, "camera.position", NULL);
    JREJECT("{\"camera\": {\"position\": [1, 2, 3, 4]}}", 422, "camera.position", NULL);
    JREJECT("{\"camera\": {\"position\": {\"x\": 1}}}", 422, "camera.position", NULL);
    JREJECT("{\"camera\": {\"position\": [1, 2, 1e400]}}", 422, "camera.position", "finite");
    JREJECT("{\"camera\": {\"position\": [1, 2, 3], \"target\": [1, 2, 3]}}", 422, "camera.target",
            "differ");
    JREJECT("{\"camera\": {\"fov\": 30}, \"lens\": {\"focal_length_mm\": 50}}", 422,
            "lens.focal_length_mm", "either");
    NC_CHECK(named("camera.fov", "either"));
    JREJECT("{\"lens\": {\"f_stop\": 0.5}}", 422, "lens.f_stop", "between");
    JREJECT("{\"lens\": {\"f_stop\": null, \"fstop\": 2}}", 422, "lens.fstop", "unknown");
    JREJECT("{\"lens\": {\"bokeh\": 6}}", 422, "lens.bokeh", "string");
    JREJECT("{\"lens\": {\"bokeh\": \"blades:99\"}}", 422, "lens.bokeh", NULL);
    JREJECT("{\"lens\": {\"bokeh_rotation\": \"30\"}}", 422, "lens.bokeh_rotation", "number");
    JREJECT("{\"lens\": {\"bokeh_rotation\": true}}", 422, "lens.bokeh_rotation", "number");
    JREJECT("{\"lens\": {\"bokeh_rotation\": [30]}}", 422, "lens.bokeh_rotation", "number");
    JREJECT("{\"lens\": {\"bokeh_rotation\": -1}}", 422, "lens.bokeh_rotation",
            "between 0 and 360");
    JREJECT("{\"lens\": {\"bokeh_rotation\": 361}}", 422, "lens.bokeh_rotation",
            "between 0 and 360");
    JREJECT("{\"lens\": {\"bokeh_rotation\": 1e999}}", 422, "lens.bokeh_rotation", "finite");
    JREJECT("{\"lens\": {\"bokeh_rotation\": NaN}}", 400, NULL, NULL);     /* not JSON at all */
    JREJECT("{\"bokeh_rotation\": 30}", 422, "bokeh_rotation", "unknown"); /* it lives under lens */
    JREJECT("{\"exposure\": {\"ev100\": \"bright\"}}", 422, "exposure.ev100", "auto");
    JREJECT("{\"exposure\": {\"ev100\": 21}}", 422, "exposure.ev100", "between");
    JREJECT("{\"effects\": {\"foo\": true}}", 422, "effects.foo", "unknown");
    JREJECT("{\"effects\": {\"dof\": 1}}", 422, "effects.dof", "true or false");
    JREJECT("{\"effects\": {\"dof\": true, \"dof\": false}}", 422, "effects.dof", "twice");
    JREJECT("{\"effects\": [\"dof\"]}", 422, "effects", "object");
    JREJECT("{\"effects\": \"-dof\"}", 422, "effects", NULL);
    JREJECT("{\"output\": {\"layers\": []}}", 422, "output.layers", NULL);
    JREJECT("{\"output\": {\"layers\": [\"rgba\", 5]}}", 422, "output.layers", NULL);
    JREJECT("{\"output\": {\"layers\": \"rgba\"}}", 422, "output.layers", NULL);
    JREJECT("{\"output\": {\"quality\": 0}}", 422, "output.quality", NULL);
    JREJECT("{\"output\": {\"format\": \"gif\"}}", 422, "output.format", NULL);
    JREJECT("{\"animate\": \"true\"}", 422, "animate", "true or false");
    JREJECT("{\"animate\": 1}", 422, "animate", NULL);
    JREJECT("{\"fps\": 0}", 422, "fps", NULL);
    JREJECT("{\"stream\": {\"refine\": 0}}", 422, "stream.refine", NULL);
    JREJECT("{\"stream\": {\"min_scale\": 0.1}}", 422, "stream.min_scale", NULL);
    JREJECT("{\"stream\": {\"refine\": \"x\"}}", 422, "stream.refine", NULL);
    JREJECT("{\"fov\": 30}", 422, "fov", "unknown"); /* query names are not JSON names */
    JREJECT("{\"width\": 100, \"width\": 200}", 422, "width", "twice");
    JREJECT("{\"camera\": {}, \"camera\": {}}", 422, "camera", "twice");
    JREJECT("{\"width\": 4096, \"height\": 4096}", 422, "height", "pixels");
    NC_CHECK(named("width", "pixels"));
    /* All collected. */
    NC_CHECK(
        !j("{\"width\": 1, \"camera\": {\"fov\": \"x\", \"up\": 1}, \"seed\": 0.5, \"zz\": 0}"));
    NC_CHECK(E.status == 422 && E.count == 5);
    NC_CHECK(named("width", NULL) && named("camera.fov", NULL) && named("camera.up", NULL));
    NC_CHECK(named("seed", NULL) && named("zz", NULL));
}

static void test_merge_patch(void) {
    nc_frame_params p, before;
    api_params_defaults(&p);
    const char *s =
        "{\"camera\": {\"fov\": 30, \"position\": [1, 2, 3]}, \"effects\": {\"dof\": false}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(p.has_fov && p.fov_deg == 30 && p.has_cam_pos && !(p.effects & NC_FX_BIT(NC_FX_DOF)));
    /* Members merge; others are kept. */
    s = "{\"camera\": {\"preset\": \"puddle\"}, \"effects\": {\"rain\": false}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(p.preset == NC_PRESET_PUDDLE && p.has_fov && p.fov_deg == 30 && p.has_cam_pos);
    NC_CHECK(!(p.effects & NC_FX_BIT(NC_FX_DOF)) && !(p.effects & NC_FX_BIT(NC_FX_RAIN)));
    /* null resets to the default. */
    s = "{\"camera\": {\"fov\": null}, \"effects\": {\"dof\": null}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(!p.has_fov && p.fov_deg == 0 && p.has_cam_pos && p.preset == NC_PRESET_PUDDLE);
    NC_CHECK((p.effects & NC_FX_BIT(NC_FX_DOF)) && !(p.effects & NC_FX_BIT(NC_FX_RAIN)));
    s = "{\"camera\": null, \"effects\": null, \"width\": 800}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(!p.has_cam_pos && p.preset == NC_PRESET_CLOSEUP && p.effects == NC_FX_ALL &&
             p.width == 800);
    s = "{\"width\": null}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    nc_frame_params d;
    api_params_defaults(&d);
    NC_CHECK(nc_params_same(&p, &d));
    /* Failure leaves *p unchanged, even when earlier members were good. */
    s = "{\"width\": 640, \"lens\": {\"f_stop\": 8}, \"height\": 1}";
    before = p;
    api_errors_clear(&E);
    NC_CHECK(!api_params_merge_patch(&p, s, strlen(s), &E) && E.status == 422 &&
             named("height", NULL));
    NC_CHECK(nc_params_same(&p, &before));
    s = "{\"width\": 640";
    api_errors_clear(&E);
    NC_CHECK(!api_params_merge_patch(&p, s, strlen(s), &E) && E.status == 400);
    NC_CHECK(nc_params_same(&p, &before));
    /* Patch that conflicts with existing state: fov set, then focal_length without clearing fov. */
    s = "{\"camera\": {\"fov\": 50}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    before = p;
    s = "{\"lens\": {\"focal_length_mm\": 35}}";
    api_errors_clear(&E);
    NC_CHECK(!api_params_merge_patch(&p, s, strlen(s), &E) &&
             named("lens.focal_length_mm", "either"));
    NC_CHECK(nc_params_same(&p, &before));
    s = "{\"lens\": {\"focal_length_mm\": 35}, \"camera\": {\"fov\": null}}";
    api_errors_clear(&E);
    NC_CHECK(api_params_merge_patch(&p, s, strlen(s), &E) && p.has_focal_length && !p.has_fov);
    /* Arrays replace wholesale. */
    s = "{\"output\": {\"layers\": [\"coc\"]}}";
    api_errors_clear(&E);
    NC_CHECK(api_params_merge_patch(&p, s, strlen(s), &E) && p.exr_layers == NC_LAYER_COC);
    s = "{}";
    before = p;
    api_errors_clear(&E);
    NC_CHECK(api_params_merge_patch(&p, s, strlen(s), &E) && nc_params_same(&p, &before));
    /* lens.bokeh_rotation merges into the lens like f_stop, null restores 0. */
    s = "{\"lens\": {\"bokeh\": \"octagon\", \"f_stop\": 4}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    s = "{\"lens\": {\"bokeh_rotation\": 22.5}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(p.bokeh_rotation_deg == 22.5 && p.bokeh == NC_BOKEH_OCTAGON && p.fstop == 4);
    s = "{\"lens\": {\"bokeh\": \"blades:5\"}}"; /* a new shape keeps the rotation */
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(p.bokeh_rotation_deg == 22.5 && p.bokeh_blades == 5);
    before = p;
    s = "{\"lens\": {\"bokeh_rotation\": 90, \"f_stop\": \"wide\"}}";
    api_errors_clear(&E);
    NC_CHECK(!api_params_merge_patch(&p, s, strlen(s), &E) && named("lens.f_stop", NULL));
    NC_CHECK(nc_params_same(&p, &before)); /* all or nothing */
    s = "{\"lens\": {\"bokeh_rotation\": 400}}";
    api_errors_clear(&E);
    NC_CHECK(!api_params_merge_patch(&p, s, strlen(s), &E) && E.status == 422 &&
             named("lens.bokeh_rotation", "between") && nc_params_same(&p, &before));
    s = "{\"lens\": {\"bokeh_rotation\": null}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(p.bokeh_rotation_deg == 0 && !signbit(p.bokeh_rotation_deg) && p.bokeh_blades == 5 &&
             p.fstop == 4);
    s = "{\"lens\": {\"bokeh_rotation\": 45}}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E) && p.bokeh_rotation_deg == 45);
    s = "{\"lens\": null}";
    api_errors_clear(&E);
    NC_REQUIRE(api_params_merge_patch(&p, s, strlen(s), &E));
    NC_CHECK(p.bokeh_rotation_deg == 0 && p.bokeh == NC_BOKEH_HEXAGON &&
             p.fstop == API_FSTOP_DEFAULT);
}

/* ---------------------------------------------------------------- canonical and to_json */

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static uint32_t rnd(void) {
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state >> 16);
}
static double rnd_in(double lo, double hi) {
    switch (rnd() % 4) {
    case 0: return lo;
    case 1: return hi;
    default: return lo + (hi - lo) * (rnd() / 4294967295.0);
    }
}

/* Random valid params, drawn field by field with a 50% chance of touching each. */
static void random_params(nc_frame_params *p) {
    api_params_defaults(p);
    if (rnd() & 1) p->width = API_WIDTH_MIN + (int32_t)(rnd() % 2000);
    if (rnd() & 1) p->height = API_HEIGHT_MIN + (int32_t)(rnd() % 2000);
    if (rnd() & 1) p->scene = (nc_scene_id)(rnd() % NC_SCENE_COUNT);
    if (rnd() & 1) p->preset = (nc_preset)(rnd() % NC_PRESET_COUNT);
    if (rnd() & 1) {
        p->has_cam_pos = true;
        for (int i = 0; i < 3; i++) p->cam_pos[i] = rnd_in(-1e6, 1e6);
    }
    if (rnd() & 1) {
        p->has_cam_target = true;
        for (int i = 0; i < 3; i++) p->cam_target[i] = rnd_in(-1e-3, 1e-3) + 7;
    }
    if (rnd() & 1) p->has_fov = true, p->fov_deg = rnd_in(API_FOV_MIN, API_FOV_MAX);
    else if (rnd() & 1)
        p->has_focal_length = true, p->focal_length_mm = rnd_in(API_FOCAL_MIN, API_FOCAL_MAX);
    if (rnd() & 1) p->has_focus = true, p->focus_m = rnd_in(API_FOCUS_MIN, API_FOCUS_MAX);
    if (rnd() & 1) p->fstop = rnd_in(API_FSTOP_MIN, API_FSTOP_MAX);
    switch (rnd() % 5) {
    case 0: p->bokeh = NC_BOKEH_CIRCLE, p->bokeh_blades = 0; break;
    case 1: p->bokeh = NC_BOKEH_OCTAGON, p->bokeh_blades = 8; break;
    case 2:
        p->bokeh = NC_BOKEH_BLADES, p->bokeh_blades = API_BLADES_MIN + (int32_t)(rnd() % 14);
        break;
    default: break;
    }
    if (rnd() & 1) p->bokeh_rotation_deg = rnd_in(API_BOKEH_ROTATION_MIN, API_BOKEH_ROTATION_MAX);
    switch (rnd() % 3) {
    case 0: p->has_ev100 = true, p->ev100_auto = true; break;
    case 1: p->has_ev100 = true, p->ev100 = rnd_in(API_EV100_MIN, API_EV100_MAX); break;
    default: break;
    }
    if (rnd() & 1) p->effects = rnd() & NC_FX_ALL;
    if (rnd() & 1) p->time_s = rnd_in(API_TIME_MIN, API_TIME_MAX);
    if (rnd() & 1) p->seed = rnd() ^ (rnd() << 16);
    if (rnd() & 1) p->accumulate = API_ACCUM_MIN + (int32_t)(rnd() % 256);
    if (rnd() & 1) p->view = (nc_view)(rnd() % NC_VIEW_COUNT);
    if (rnd() & 1) p->format = (nc_format)(rnd() % NC_FORMAT_COUNT);
    if (rnd() & 1) p->quality = API_QUALITY_MIN + (int32_t)(rnd() % 100);
    if (rnd() & 1) p->exr_compression = (nc_exr_compression)(rnd() % NC_EXR_COMPRESSION_COUNT);
    if (rnd() & 1) p->exr_layers = 1 + rnd() % NC_LAYER_ALL;
    if (rnd() & 1) p->animate = true;
    if (rnd() & 1) p->fps = API_FPS_MIN + (int32_t)(rnd() % 60);
    if (rnd() & 1) p->refine = API_REFINE_MIN + (int32_t)(rnd() % 256);
    if (rnd() & 1) p->min_scale = rnd_in(API_MIN_SCALE_MIN, API_MIN_SCALE_MAX);
}

static void test_canonical_examples(void) {
    char c[1024];
    ACCEPT("fstop=8&width=640");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) > 0 && strcmp(c, "width=640&fstop=8") == 0);
    ACCEPT("fov=0.1e2&time=1e4&cam_pos=0.1,-0,1e21&effects=-dof,-hair");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) > 0);
    NC_CHECKF(strcmp(c, "cam_pos=0.1,0,1e21&fov=10&effects=-hair,-dof&time=10000") == 0, "got %s",
              c);
    ACCEPT("effects=none,dof");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) > 0 && strcmp(c, "effects=none,dof") == 0);
    ACCEPT("effects=none,all");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) == 0);
    ACCEPT("ev100=auto&bokeh=blades:5&layers=Z,rgba&animate=0&seed=7");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) > 0);
    NC_CHECKF(strcmp(c, "bokeh=blades:5&ev100=auto&seed=7&layers=rgba,z") == 0, "got %s", c);
    ACCEPT("fstop=2.8&width=1280&bokeh=hexagon&bokeh_rotation=0"); /* explicit defaults vanish */
    NC_CHECK(api_params_canonical(&P, c, sizeof c) == 0);
    ACCEPT("bokeh_rotation=30&bokeh=octagon&fstop=2");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) > 0);
    NC_CHECKF(strcmp(c, "fstop=2&bokeh=octagon&bokeh_rotation=30") == 0, "got %s", c);
    ACCEPT("bokeh_rotation=-0.0");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) == 0);
    ACCEPT("bokeh_rotation=360");
    NC_CHECK(api_params_canonical(&P, c, sizeof c) > 0 && strcmp(c, "bokeh_rotation=360") == 0);
    /* Order and spelling of the request don't matter. */
    char c2[1024];
    ACCEPT("height=100&width=200&fov=30.0&effects=-dof");
    api_params_canonical(&P, c, sizeof c);
    ACCEPT("effects=all,-dof&fov=3e1&width=0200&height=100");
    api_params_canonical(&P, c2, sizeof c2);
    NC_CHECKF(strcmp(c, c2) == 0, "%s vs %s", c, c2);
    /* The canonical form feeds the ETag: the same rotation however spelled (query, CLI, JSON)
     * gives the same string, a different one a different string. */
    ACCEPT("bokeh_rotation=15&bokeh=blades:5");
    api_params_canonical(&P, c, sizeof c);
    ACCEPT("bokeh=blades:5&bokeh_rotation=1.5e1");
    api_params_canonical(&P, c2, sizeof c2);
    NC_CHECKF(strcmp(c, c2) == 0, "%s vs %s", c, c2);
    JACCEPT("{\"lens\": {\"bokeh_rotation\": 15.0, \"bokeh\": \"blades:5\"}}");
    api_params_canonical(&P, c2, sizeof c2);
    NC_CHECKF(strcmp(c, c2) == 0, "%s vs %s", c, c2);
    ACCEPT("bokeh=blades:5&bokeh_rotation=15.000001");
    api_params_canonical(&P, c2, sizeof c2);
    NC_CHECKF(strcmp(c, c2) != 0 && api_hash64(c, strlen(c), 0) != api_hash64(c2, strlen(c2), 0),
              "%s vs %s", c, c2);
    /* Too small a buffer. */
    ACCEPT("width=640");
    NC_CHECK(api_params_canonical(&P, c, 9) == -1);
    NC_CHECK(api_params_canonical(&P, c, 10) == 9);
    NC_CHECK(api_params_canonical(&P, NULL, 0) == -1);
}

static void test_roundtrip_random(void) {
    static nc_frame_params ps[400];
    static char cs[400][1024];
    int n = (int)(sizeof ps / sizeof ps[0]);
    for (int i = 0; i < n; i++) {
        nc_frame_params *p = &ps[i];
        random_params(p);
        api_errors_clear(&E);
        NC_REQUIRE(api_params_validate(p, &E));
        int len = api_params_canonical(p, cs[i], sizeof cs[i]);
        NC_REQUIRE(len >= 0);
        NC_CHECK(!strchr(cs[i], '+') && !strchr(cs[i], ' '));
        nc_frame_params r;
        api_params_defaults(&r);
        api_errors_clear(&E);
        NC_CHECKF(api_params_parse_query(cs[i], (size_t)len, &r, &E), "canonical rejected: %s",
                  cs[i]);
        NC_CHECKF(nc_params_same(p, &r), "canonical round trip differs: %s", cs[i]);
        char *js = api_params_to_json(p);
        NC_REQUIRE(js);
        api_params_defaults(&r);
        api_errors_clear(&E);
        NC_CHECKF(api_params_parse_json(js, strlen(js), &r, &E), "to_json rejected: %s", js);
        if (!nc_params_same(p, &r)) {
            char c2[1024];
            api_params_canonical(&r, c2, sizeof c2);
            NC_CHECKF(0, "to_json round trip differs: %s\n  want %s\n  got  %s", js, cs[i], c2);
        }
        /* Also through merge patch onto different params. */
        nc_frame_params other;
        random_params(&other);
        api_errors_clear(&E);
        NC_CHECK(api_params_merge_patch(&other, js, strlen(js), &E) && nc_params_same(p, &other));
        free(js);
    }
    /* equal params <=> equal strings */
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++)
            NC_CHECK(nc_params_same(&ps[a], &ps[b]) == (strcmp(cs[a], cs[b]) == 0));
    /* Every single-field change shows in the canonical form. */
    nc_frame_params d, x;
    api_params_defaults(&d);
    char c[256];
    x = d, x.fstop = nextafter(2.8, 3);
    NC_CHECK(api_params_canonical(&x, c, sizeof c) > 0 &&
             strcmp(c, "fstop=2.8000000000000003") == 0);
    x = d, x.bokeh_rotation_deg = nextafter(0, 1);
    NC_CHECK(api_params_canonical(&x, c, sizeof c) > 0 && strcmp(c, "bokeh_rotation=5e-324") == 0);
    x = d, x.bokeh_rotation_deg = nextafter(360, 0);
    NC_CHECK(api_params_canonical(&x, c, sizeof c) > 0 &&
             strcmp(c, "bokeh_rotation=359.99999999999994") == 0);
    x = d, x.effects = NC_FX_ALL & ~1u;
    NC_CHECK(api_params_canonical(&x, c, sizeof c) > 0 && strcmp(c, "effects=-tessellation") == 0);
    /* The longest canonical form stays far below what servers allocate (4096) for it. */
    x = d;
    x.width = x.height = 2047, x.scene = NC_SCENE_CALIBRATION, x.preset = NC_PRESET_OVERVIEW;
    x.has_cam_pos = x.has_cam_target = x.has_focus = x.has_fov = x.has_ev100 = true;
    for (int i = 0; i < 3; i++)
        x.cam_pos[i] = -1.2345678901234567e-300, x.cam_target[i] = -2.2250738585072014e-308;
    x.fov_deg = 5.000000000000001, x.focus_m = 0.050000000000000003, x.fstop = 0.70000000000000007;
    x.bokeh = NC_BOKEH_BLADES, x.bokeh_blades = 16, x.ev100 = -9.9999999999999982;
    x.bokeh_rotation_deg = 359.99999999999994;
    x.effects = 0x0aaa, x.time_s = 86399.999999999985, x.seed = 4294967295u, x.accumulate = 256;
    x.view = NC_VIEW_REFLECTIONS, x.format = NC_FORMAT_JPEG, x.quality = 100,
    x.exr_compression = NC_EXR_ZIPS;
    x.exr_layers = NC_LAYER_RGBA | NC_LAYER_Z | NC_LAYER_N | NC_LAYER_ALBEDO, x.animate = true,
    x.fps = 60;
    char longc[2048];
    int ln = api_params_canonical(&x, longc, sizeof longc);
    NC_CHECKF(ln > 0 && ln < 1024, "%d: %s", ln, longc);
    nc_frame_params y;
    api_params_defaults(&y);
    api_errors_clear(&E);
    NC_CHECK(api_params_parse_query(longc, (size_t)ln, &y, &E) && nc_params_same(&x, &y));
    x = d, x.bokeh = NC_BOKEH_BLADES; /* blades 6 but explicit blades: differs from hexagon */
    NC_CHECK(api_params_canonical(&x, c, sizeof c) > 0 && strcmp(c, "bokeh=blades:6") == 0);
}

static void test_to_json_shape(void) {
    nc_frame_params p;
    api_params_defaults(&p);
    char *js = api_params_to_json(&p);
    NC_REQUIRE(js);
    cJSON *d = cJSON_Parse(js);
    NC_REQUIRE(d);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(d, "width")) == 1280);
    cJSON *cam = cJSON_GetObjectItem(d, "camera");
    NC_CHECK(cJSON_IsNull(cJSON_GetObjectItem(cam, "fov")) &&
             cJSON_IsNull(cJSON_GetObjectItem(cam, "position")));
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(cam, "preset")), "closeup") == 0);
    cJSON *lens = cJSON_GetObjectItem(d, "lens");
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(lens, "f_stop")) == 2.8);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(lens, "bokeh")), "hexagon") == 0);
    NC_CHECK(cJSON_IsNumber(cJSON_GetObjectItem(lens, "bokeh_rotation")) &&
             cJSON_GetNumberValue(cJSON_GetObjectItem(lens, "bokeh_rotation")) == 0);
    NC_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(d, "effects")) == NC_FX_COUNT);
    NC_CHECK(cJSON_IsTrue(cJSON_GetObjectItem(cJSON_GetObjectItem(d, "effects"), "dof")));
    NC_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(cJSON_GetObjectItem(d, "output"), "layers")) ==
             5);
    NC_CHECK(cJSON_IsNull(cJSON_GetObjectItem(cJSON_GetObjectItem(d, "exposure"), "ev100")));
    cJSON_Delete(d);
    free(js);
    p.seed = 4294967295u, p.has_ev100 = p.ev100_auto = true;
    js = api_params_to_json(&p);
    NC_REQUIRE(js);
    NC_CHECK(strstr(js, "\"seed\":4294967295") && strstr(js, "\"ev100\":\"auto\""));
    free(js);
    p.bokeh_rotation_deg = 22.5;
    js = api_params_to_json(&p);
    NC_REQUIRE(js);
    NC_CHECK(strstr(js, "\"bokeh\":\"hexagon\",\"bokeh_rotation\":22.5"));
    free(js);
}

/* ---------------------------------------------------------------- problem+json */

static void test_problem_json(void) {
    api_errors e;
    api_errors_clear(&e);
    api_errors_add(&e, 422, "camera.\"fov\"\\", "bad \"%s\" \x01\n", "x\ty");
    api_errors_add(&e, 400, "\xFF\xC0\xAFname", "%s", "\xE2\x82"); /* status stays 422 */
    NC_CHECK(e.status == 422 && e.count == 2);
    char *b = api_problem_json(&e, "/v1/frame?x=\"</script>\xFF", "req\"1");
    NC_REQUIRE(b);
    NC_CHECK(nc_utf8_ok(b));
    cJSON *d = cJSON_Parse(b);
    NC_REQUIRE(d);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(d, "status")) == 422);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(d, "type")),
                    "https://nocturne.dev/problems/invalid-params") == 0);
    NC_CHECK(cJSON_GetStringValue(cJSON_GetObjectItem(d, "title")) != NULL);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(d, "instance")),
                    "/v1/frame?x=\"</script>?") == 0);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(d, "request_id")), "req\"1") == 0);
    cJSON *ip = cJSON_GetObjectItem(d, "invalid_params");
    NC_REQUIRE(cJSON_GetArraySize(ip) == 2);
    cJSON *p0 = cJSON_GetArrayItem(ip, 0), *p1 = cJSON_GetArrayItem(ip, 1);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(p0, "name")), "camera.\"fov\"\\") ==
             0);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(p0, "reason")), "bad \"x?y\" ??") ==
             0);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(p1, "name")), "???name") == 0);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(p1, "reason")), "??") == 0);
    cJSON_Delete(d);
    free(b);

    /* Capping: API_MAX_INVALID kept, the rest counted. */
    api_errors_clear(&e);
    for (int i = 0; i < API_MAX_INVALID + 5; i++) api_errors_add(&e, 400, "w", "r%d", i);
    NC_CHECK(e.count == API_MAX_INVALID && e.dropped == 5 && e.status == 400);
    b = api_problem_json(&e, NULL, NULL);
    NC_REQUIRE(b);
    d = cJSON_Parse(b);
    NC_REQUIRE(d);
    NC_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(d, "invalid_params")) == API_MAX_INVALID);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(d, "invalid_params_dropped")) == 5);
    NC_CHECK(!cJSON_GetObjectItem(d, "instance") && !cJSON_GetObjectItem(d, "request_id"));
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(d, "type")),
                    "https://nocturne.dev/problems/bad-request") == 0);
    cJSON_Delete(d);
    free(b);

    /* A server-side error filled by hand (no invalid params), and a long multi-byte name that
     * must be cut on a character boundary. */
    api_errors_clear(&e);
    e.status = 404;
    snprintf(e.detail, sizeof e.detail, "no session \"abc\"");
    b = api_problem_json(&e, "/v1/sessions/abc", NULL);
    NC_REQUIRE(b);
    d = cJSON_Parse(b);
    NC_REQUIRE(d);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(d, "status")) == 404);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(d, "title")), "Not Found") == 0);
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(d, "detail")), "no session \"abc\"") ==
             0);
    NC_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(d, "invalid_params")) == 0);
    cJSON_Delete(d);
    free(b);
    api_errors_clear(&e);
    char longname[200] = "";
    for (int i = 0; i < 60; i++) strcat(longname, "\xC3\xA9"); /* 120 bytes of é */
    api_errors_add(&e, 400, longname, "x");
    NC_CHECK(strlen(e.params[0].name) == 62 && nc_utf8_ok(e.params[0].name));
    /* NULL is tolerated. */
    api_errors_add(NULL, 400, "x", "y");
    api_errors_clear(NULL);
}

/* ---------------------------------------------------------------- OpenAPI */

static cJSON *find_param(cJSON *params, const char *name) {
    cJSON *it;
    cJSON_ArrayForEach(it, params) {
        const char *n = cJSON_GetStringValue(cJSON_GetObjectItem(it, "name"));
        if (n && strcmp(n, name) == 0) return it;
    }
    return NULL;
}

static void test_openapi(void) {
    const char *t = api_openapi_json();
    NC_REQUIRE(t);
    NC_CHECK(api_openapi_json() == t); /* built once */
    cJSON *d = cJSON_Parse(t);
    NC_REQUIRE(d);
    NC_CHECK(strncmp(cJSON_GetStringValue(cJSON_GetObjectItem(d, "openapi")), "3.1", 3) == 0);
    cJSON *paths = cJSON_GetObjectItem(d, "paths");
    struct {
        const char *path, *method;
    } eps[] = {{"/v1/frame", "get"},
               {"/v1/frame", "post"},
               {"/v1/scene", "get"},
               {"/v1/effects", "get"},
               {"/v1/sessions", "post"},
               {"/v1/sessions/{id}", "get"},
               {"/v1/sessions/{id}", "patch"},
               {"/v1/sessions/{id}", "delete"},
               {"/v1/sessions/{id}/frame", "get"},
               {"/v1/sessions/{id}/stream", "get"},
               {"/", "get"},
               {"/livez", "get"},
               {"/readyz", "get"},
               {"/metrics", "get"},
               {"/openapi.json", "get"}};
    for (size_t i = 0; i < sizeof eps / sizeof eps[0]; i++)
        NC_CHECKF(cJSON_GetObjectItem(cJSON_GetObjectItem(paths, eps[i].path), eps[i].method),
                  "%s %s", eps[i].method, eps[i].path);
    cJSON *params = cJSON_GetObjectItem(
        cJSON_GetObjectItem(cJSON_GetObjectItem(paths, "/v1/frame"), "get"), "parameters");
    const char *names[] = {
        "width",  "height",   "scene",   "preset",       "cam_pos",         "cam_target",
        "fov",    "focus",    "fstop",   "focal_length", "bokeh",           "bokeh_rotation",
        "ev100",  "effects",  "time",    "seed",         "accumulate",      "view",
        "format", "quality",  "animate", "fps",          "exr_compression", "layers",
        "refine", "min_scale"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        cJSON *p = find_param(params, names[i]);
        NC_CHECKF(p && cJSON_GetObjectItem(p, "schema"), "parameter %s", names[i]);
        /* ...and every one of them is accepted by the parser as a query name. */
        char qs[64];
        snprintf(qs, sizeof qs, "%s=", names[i]);
        q(qs);
        NC_CHECKF(named(names[i], "empty"), "%s is not a parser name", names[i]);
    }
    NC_CHECK(cJSON_GetArraySize(params) == (int)(sizeof names / sizeof names[0]));
    cJSON *w = cJSON_GetObjectItem(find_param(params, "width"), "schema");
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(w, "minimum")) == API_WIDTH_MIN);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(w, "maximum")) == API_WIDTH_MAX);
    cJSON *fs = cJSON_GetObjectItem(find_param(params, "fstop"), "schema");
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(fs, "minimum")) == API_FSTOP_MIN);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(fs, "maximum")) == API_FSTOP_MAX);
    cJSON *br = cJSON_GetObjectItem(find_param(params, "bokeh_rotation"), "schema");
    NC_CHECK(strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(br, "type")), "number") == 0);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(br, "minimum")) == API_BOKEH_ROTATION_MIN);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(br, "maximum")) == API_BOKEH_ROTATION_MAX);
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(br, "default")) ==
             API_BOKEH_ROTATION_DEFAULT);
    cJSON *sd = cJSON_GetObjectItem(find_param(params, "seed"), "schema");
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(sd, "maximum")) == 4294967295.0);
    cJSON *sc =
        cJSON_GetObjectItem(cJSON_GetObjectItem(find_param(params, "scene"), "schema"), "enum");
    NC_CHECK(cJSON_GetArraySize(sc) == NC_SCENE_COUNT);
    cJSON *schemas = cJSON_GetObjectItem(cJSON_GetObjectItem(d, "components"), "schemas");
    NC_CHECK(cJSON_GetObjectItem(schemas, "Problem") &&
             cJSON_GetObjectItem(schemas, "FrameParams"));
    cJSON *fx = cJSON_GetObjectItem(
        cJSON_GetObjectItem(
            cJSON_GetObjectItem(cJSON_GetObjectItem(schemas, "FrameParams"), "properties"),
            "effects"),
        "properties");
    for (int i = 0; i < NC_FX_COUNT; i++) NC_CHECK(cJSON_GetObjectItem(fx, nc_effect_names[i]));
    cJSON *lr = cJSON_GetObjectItem(
        cJSON_GetObjectItem(
            cJSON_GetObjectItem(
                cJSON_GetObjectItem(cJSON_GetObjectItem(schemas, "FrameParams"), "properties"),
                "lens"),
            "properties"),
        "bokeh_rotation");
    NC_CHECK(cJSON_GetNumberValue(cJSON_GetObjectItem(lr, "maximum")) == API_BOKEH_ROTATION_MAX);
    /* Every $ref resolves. */
    const char *r = t;
    int refs = 0;
    while ((r = strstr(r, "\"$ref\""))) {
        const char *v = strstr(r, "#/components/schemas/");
        NC_REQUIRE(v);
        v += strlen("#/components/schemas/");
        char nm[64];
        size_t k = strcspn(v, "\"");
        NC_REQUIRE(k < sizeof nm);
        memcpy(nm, v, k), nm[k] = '\0';
        NC_CHECKF(cJSON_GetObjectItem(schemas, nm), "$ref %s", nm);
        refs++, r = v;
    }
    NC_CHECK(refs > 10);
    cJSON *resp = cJSON_GetObjectItem(
        cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(paths, "/v1/frame"), "get"),
                            "responses"),
        "200");
    cJSON *ct = cJSON_GetObjectItem(resp, "content");
    NC_CHECK(cJSON_GetObjectItem(ct, "image/png") && cJSON_GetObjectItem(ct, "image/jpeg") &&
             cJSON_GetObjectItem(ct, "image/x-exr"));
    cJSON_Delete(d);
}

/* ---------------------------------------------------------------- the parameter table */

/* Every member of nc_frame_params: what the table's rows must cover, each exactly once. */
#define MEM(m)                                                                                     \
    { offsetof(nc_frame_params, m), sizeof(((nc_frame_params *)0)->m), #m }
static const struct member {
    size_t off, size;
    const char *name;
} members[] = {
    MEM(width),
    MEM(height),
    MEM(scene),
    MEM(preset),
    MEM(has_cam_pos),
    MEM(has_cam_target),
    MEM(has_fov),
    MEM(has_focus),
    MEM(has_focal_length),
    MEM(has_ev100),
    MEM(cam_pos),
    MEM(cam_target),
    MEM(fov_deg),
    MEM(focus_m),
    MEM(fstop),
    MEM(focal_length_mm),
    MEM(bokeh),
    MEM(bokeh_blades),
    MEM(bokeh_rotation_deg),
    MEM(ev100_auto),
    MEM(ev100),
    MEM(effects),
    MEM(time_s),
    MEM(seed),
    MEM(accumulate),
    MEM(view),
    MEM(format),
    MEM(quality),
    MEM(exr_compression),
    MEM(exr_layers),
    MEM(animate),
    MEM(fps),
    MEM(refine),
    MEM(min_scale),
};
#define N_MEMBERS ((int)(sizeof members / sizeof members[0]))

/* The member at exactly (off, size), or -1. */
static int member_at(size_t off, size_t size) {
    for (int i = 0; i < N_MEMBERS; i++)
        if (members[i].off == off && members[i].size == size) return i;
    return -1;
}

/* Whether member i is one field f owns (its value, has_* flag or aux member). */
static bool owns(api_fid f, int i) {
    const api_field *fd = &api_fields[f];
    return member_at(fd->off, fd->size) == i ||
           (fd->has1 && member_at(fd->has1 - 1, sizeof(bool)) == i) ||
           (fd->aux1 && member_at(fd->aux1 - 1, fd->aux_size) == i);
}

/* Valid params where every member differs from its default (set by hand, not via the table). */
static void all_changed(nc_frame_params *p) {
    api_params_defaults(p);
    p->width = 640, p->height = 480;
    p->scene = NC_SCENE_CALIBRATION, p->preset = NC_PRESET_PUDDLE;
    p->has_cam_pos = true, p->cam_pos[0] = 1, p->cam_pos[1] = 2, p->cam_pos[2] = 3;
    p->has_cam_target = true, p->cam_target[0] = 4, p->cam_target[1] = 5, p->cam_target[2] = 6;
    p->has_fov = true, p->fov_deg = 40;
    p->has_focus = true, p->focus_m = 3;
    p->fstop = 8;
    p->has_focal_length = true, p->focal_length_mm = 50;
    p->bokeh = NC_BOKEH_BLADES, p->bokeh_blades = 7;
    p->bokeh_rotation_deg = 45;
    p->has_ev100 = true, p->ev100_auto = true, p->ev100 = 0;
    p->effects = NC_FX_ALL & ~NC_FX_BIT(NC_FX_DOF);
    p->time_s = 5.5;
    p->seed = 4000000000u; /* above INT32_MAX: the unsigned path */
    p->accumulate = 4;
    p->view = NC_VIEW_DEPTH, p->format = NC_FORMAT_EXR, p->quality = 50;
    p->exr_compression = NC_EXR_PIZ, p->exr_layers = NC_LAYER_Z | NC_LAYER_N;
    p->animate = true, p->fps = 30;
    p->refine = 4, p->min_scale = 0.5;
}

/* Field f's members equal in a and b, byte for byte. */
static bool owned_same(api_fid f, const nc_frame_params *a, const nc_frame_params *b) {
    for (int i = 0; i < N_MEMBERS; i++)
        if (owns(f, i) && memcmp((const char *)a + members[i].off, (const char *)b + members[i].off,
                                 members[i].size) != 0)
            return false;
    return true;
}

static void test_table_rows(void) {
    int owner[N_MEMBERS];
    for (int i = 0; i < N_MEMBERS; i++) owner[i] = -1;
    /* members[] is in declaration order and leaves no gap but alignment padding, so a member
     * added to the struct and not here fails (short of one hiding in the tail padding) */
    size_t end = 0;
    for (int i = 0; i < N_MEMBERS; i++) {
        size_t align = members[i].size >= 8 ? 8 : members[i].size;
        size_t want = (end + align - 1) / align * align;
        NC_CHECKF(members[i].off == want, "members[]: %s at %zu, not %zu: a member is missing",
                  members[i].name, members[i].off, want);
        end = members[i].off + members[i].size;
    }
    NC_CHECKF((end + 7) / 8 * 8 == sizeof(nc_frame_params),
              "members[] ends at %zu of %zu bytes: a member is missing", end,
              sizeof(nc_frame_params));
    for (int f = 0; f < F_COUNT; f++) {
        const api_field *fd = &api_fields[f];
        NC_REQUIRE(fd->query && fd->json);
        size_t want = 0;
        switch (fd->kind) {
        case K_INT:
        case K_UINT:
        case K_ENUM:
        case K_BOKEH:
        case K_EFFECTS:
        case K_LAYERS: want = 4; break;
        case K_NUM:
        case K_EV100: want = sizeof(double); break;
        case K_VEC3: want = 3 * sizeof(double); break;
        case K_BOOL: want = sizeof(bool); break;
        }
        NC_CHECKF(fd->size == want, "%s: %zu bytes for its kind, not %zu", fd->query, want,
                  fd->size);
        NC_CHECKF((fd->aux1 != 0) == (fd->kind == K_BOKEH || fd->kind == K_EV100),
                  "%s: an aux member exactly for bokeh (blades) and ev100 (auto)", fd->query);
        if (fd->kind == K_BOKEH) NC_CHECK(fd->aux_size == sizeof(int32_t));
        if (fd->kind == K_EV100) NC_CHECK(fd->aux_size == sizeof(bool) && fd->has1);
        if (fd->kind == K_VEC3) NC_CHECKF(fd->has1, "%s: vectors are optional", fd->query);
        if (fd->kind == K_ENUM || fd->kind == K_EFFECTS)
            NC_CHECKF(fd->names && fd->nnames > 0, "%s: a name table", fd->query);
        if (fd->kind == K_INT || fd->kind == K_UINT || fd->kind == K_NUM || fd->kind == K_EV100 ||
            fd->kind == K_BOKEH)
            NC_CHECKF(fd->min < fd->max, "%s: a range", fd->query);
        /* each member the row names is a whole member of the struct, owned by no other row */
        size_t offs[3] = {fd->off, fd->has1 ? fd->has1 - 1 : 0, fd->aux1 ? fd->aux1 - 1 : 0};
        size_t sizes[3] = {fd->size, sizeof(bool), fd->aux_size};
        bool used[3] = {true, fd->has1 != 0, fd->aux1 != 0};
        for (int k = 0; k < 3; k++) {
            if (!used[k]) continue;
            int m = member_at(offs[k], sizes[k]);
            NC_CHECKF(m >= 0, "%s: offset %zu size %zu is a member", fd->query, offs[k], sizes[k]);
            if (m < 0) continue;
            NC_CHECKF(owner[m] < 0, "%s: %s is also %s's", fd->query, members[m].name,
                      owner[m] >= 0 ? api_fields[owner[m]].query : "");
            owner[m] = f;
        }
        for (int g = 0; g < f; g++) {
            NC_CHECKF(strcmp(api_fields[g].query, fd->query) != 0, "%s twice", fd->query);
            NC_CHECKF(strcmp(api_fields[g].json, fd->json) != 0, "%s twice", fd->json);
        }
    }
    for (int i = 0; i < N_MEMBERS; i++)
        NC_CHECKF(owner[i] >= 0, "member %s belongs to no row of api_fields", members[i].name);
}

/* One field changed at a time: copy moves exactly its members, compare, canonical form and
 * to_json notice it and no other field, both round trips keep it, reset undoes it. */
static void table_ops_with(const nc_frame_params *x, int skip_member) {
    nc_frame_params d;
    api_params_defaults(&d);
    for (int i = 0; i < N_MEMBERS; i++)
        if (i != skip_member)
            NC_CHECKF(memcmp((char *)&d + members[i].off, (char *)x + members[i].off,
                             members[i].size) != 0,
                      "all_changed changes %s", members[i].name);
    char *dj = api_params_to_json(&d);
    NC_REQUIRE(dj);
    for (int fi = 0; fi < F_COUNT; fi++) {
        api_fid f = (api_fid)fi;
        const char *nm = api_fields[f].query;
        nc_frame_params b = d;
        api_field_copy(&b, x, f);
        NC_CHECKF(owned_same(f, &b, x), "%s: copy moves every member it owns", nm);
        for (int i = 0; i < N_MEMBERS; i++)
            if (!owns(f, i))
                NC_CHECKF(memcmp((char *)&b + members[i].off, (char *)&d + members[i].off,
                                 members[i].size) == 0,
                          "%s: copy leaves %s alone", nm, members[i].name);
        NC_CHECKF(!api_field_equal(&d, &b, f), "%s: compare notices a change", nm);
        for (int g = 0; g < F_COUNT; g++)
            if (g != fi)
                NC_CHECKF(api_field_equal(&d, &b, (api_fid)g), "%s: %s unchanged", nm,
                          api_fields[g].query);

        char canon[API_QUERY_MAX + 1];
        int n = api_params_canonical(&b, canon, sizeof canon);
        size_t nl = strlen(nm);
        NC_CHECKF(n > (int)nl && strncmp(canon, nm, nl) == 0 && canon[nl] == '=' &&
                      !strchr(canon, '&'),
                  "%s: canonical form is that field alone: %s", nm, n >= 0 ? canon : "-");
        nc_frame_params r;
        api_params_defaults(&r);
        api_errors_clear(&E);
        NC_CHECKF(api_params_parse_query(canon, (size_t)n, &r, &E) && nc_params_same(&r, &b),
                  "%s: canonical form parses back: %s", nm, canon);

        char *js = api_params_to_json(&b);
        NC_REQUIRE(js);
        NC_CHECKF(strcmp(js, dj) != 0, "%s: to_json shows the change", nm);
        api_params_defaults(&r);
        api_errors_clear(&E);
        NC_CHECKF(api_params_parse_json(js, strlen(js), &r, &E) && nc_params_same(&r, &b),
                  "%s: to_json parses back", nm);
        free(js);

        api_field_reset(&b, f);
        NC_CHECKF(nc_params_same(&b, &d), "%s: reset restores the default", nm);
    }
    free(dj);
}

static void test_table_generic_ops(void) {
    nc_frame_params x;
    all_changed(&x); /* ev100 auto: the number stays 0, as a parse leaves it */
    table_ops_with(&x, member_at(offsetof(nc_frame_params, ev100), sizeof x.ev100));
    x.ev100_auto = false, x.ev100 = 12;
    table_ops_with(&x, member_at(offsetof(nc_frame_params, ev100_auto), sizeof x.ev100_auto));
}

/* Validation sees every field: a bad value written through the row's offset, on otherwise
 * valid params, fails under that field's name. */
static void test_table_validation(void) {
    nc_frame_params x;
    all_changed(&x);
    x.has_focal_length = false; /* fov and focal length together are a cross-field error */
    api_errors_clear(&E);
    NC_REQUIRE(api_params_validate(&x, &E));
    for (int fi = 0; fi < F_COUNT; fi++) {
        const api_field *fd = &api_fields[fi];
        nc_frame_params b = x;
        char *v = (char *)&b + fd->off;
        double big = fd->max + 1, nan = NAN;
        int32_t bad32 = (int32_t)fd->max + 1;
        uint32_t bits;
        switch (fd->kind) {
        case K_INT: memcpy(v, &bad32, 4); break;
        case K_UINT: continue; /* every uint32_t is in 0..UINT32_MAX */
        case K_NUM: memcpy(v, &big, sizeof big); break;
        case K_EV100:
            b.ev100_auto = false;
            memcpy(v, &big, sizeof big);
            break;
        case K_VEC3: memcpy(v + sizeof(double), &nan, sizeof nan); break;
        case K_ENUM: memcpy(v, &fd->nnames, 4); break;
        case K_BOKEH: memcpy((char *)&b + fd->aux1 - 1, &bad32, 4); break;
        case K_EFFECTS: bits = 1u << fd->nnames, memcpy(v, &bits, 4); break;
        case K_LAYERS: bits = 0, memcpy(v, &bits, 4); break;
        case K_BOOL: continue; /* a bool has no bad value */
        }
        if (fd->has1) memcpy((char *)&b + fd->has1 - 1, &(bool){true}, sizeof(bool));
        api_errors_clear(&E);
        /* fields are checked before the cross-field rules (focal_length set brings one) */
        NC_CHECKF(!api_params_validate(&b, &E) && E.count >= 1 &&
                      strcmp(E.params[0].name, fd->query) == 0,
                  "%s: a bad value fails validation under its name", fd->query);
    }
}

/* The exact bytes of to_json for the defaults: key order and number forms are part of the
 * contract (the table's order decides both). */
static void test_to_json_bytes(void) {
    nc_frame_params p;
    api_params_defaults(&p);
    char *js = api_params_to_json(&p);
    NC_REQUIRE(js);
    NC_CHECKF(
        strcmp(js,
               "{\"width\":1280,\"height\":720,\"scene\":\"street\",\"camera\":{\"preset\":"
               "\"closeup\",\"position\":null,\"target\":null,\"fov\":null},\"lens\":{"
               "\"focus_distance\":null,\"f_stop\":2.8,\"focal_length_mm\":null,\"bokeh\":"
               "\"hexagon\",\"bokeh_rotation\":0},\"exposure\":{\"ev100\":null},\"effects\":{"
               "\"tessellation\":true,\"hair\":true,\"msaa\":true,\"sss\":true,\"shadows\":"
               "true,\"ibl\":true,\"planar_reflections\":true,\"billboard_reflections\":true,"
               "\"reflection_shadows\":true,\"wet\":true,\"rain\":true,\"dof\":true,"
               "\"tonemap\":true},\"time\":0,\"seed\":0,\"accumulate\":1,\"output\":{"
               "\"view\":\"final\",\"format\":\"png\",\"quality\":85,\"exr_compression\":"
               "\"zip\",\"layers\":[\"rgba\",\"z\",\"n\",\"albedo\",\"coc\"]},"
               "\"animate\":false,\"fps\":10,\"stream\":{\"refine\":16,\"min_scale\":0.25}}") == 0,
        "to_json of the defaults: %s", js);
    free(js);
    all_changed(&p);
    js = api_params_to_json(&p);
    NC_REQUIRE(js);
    NC_CHECKF(
        strstr(js, "\"camera\":{\"preset\":\"puddle\",\"position\":[1,2,3],\"target\":"
                   "[4,5,6],\"fov\":40}") &&
            strstr(js, "\"bokeh\":\"blades:7\",\"bokeh_rotation\":45}") &&
            strstr(js, "\"exposure\":{\"ev100\":\"auto\"}") && strstr(js, "\"seed\":4000000000") &&
            strstr(js, "\"layers\":[\"z\",\"n\"]") &&
            strstr(js, "\"animate\":true,\"fps\":30,\"stream\":{\"refine\":4,\"min_scale\":0.5}}"),
        "to_json of all_changed: %s", js);
    free(js);
}

int main(void) {
    NC_RUN(test_defaults);
    NC_RUN(test_names);
    NC_RUN(test_hash);
    NC_RUN(test_each_param);
    NC_RUN(test_bounds);
    NC_RUN(test_numbers_strict);
    NC_RUN(test_vectors);
    NC_RUN(test_bokeh_ev_bool);
    NC_RUN(test_effects);
    NC_RUN(test_layers);
    NC_RUN(test_query_structure);
    NC_RUN(test_query_escapes);
    NC_RUN(test_query_utf8);
    NC_RUN(test_query_lengths);
    NC_RUN(test_all_errors_collected);
    NC_RUN(test_cross_field);
    NC_RUN(test_args);
    NC_RUN(test_json_valid);
    NC_RUN(test_json_malformed);
    NC_RUN(test_json_422);
    NC_RUN(test_merge_patch);
    NC_RUN(test_canonical_examples);
    NC_RUN(test_roundtrip_random);
    NC_RUN(test_to_json_shape);
    NC_RUN(test_problem_json);
    NC_RUN(test_openapi);
    NC_RUN(test_table_rows);
    NC_RUN(test_table_generic_ops);
    NC_RUN(test_table_validation);
    NC_RUN(test_to_json_bytes);
    return nc_test_finish();
}
