/* api_openapi.c — the OpenAPI 3.1 document served at /openapi.json. It is built with cJSON the
 * first time it is asked for, so every range and name list comes from api_limits.h and the
 * name tables and can never disagree with the parsers. The built text is published once with
 * an atomic compare-and-swap and then lives (read-only) for the life of the process. */
#include <cjson/cJSON.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

#include "nc_params.h"

static cJSON *obj(void) { return cJSON_CreateObject(); }

static cJSON *str_enum(const char *const *names, int n) {
    cJSON *s = obj();
    cJSON_AddStringToObject(s, "type", "string");
    cJSON_AddItemToObject(s, "enum", cJSON_CreateStringArray(names, n));
    return s;
}

static cJSON *num_schema(const char *type, double min, double max, double def, bool has_def) {
    cJSON *s = obj();
    cJSON_AddStringToObject(s, "type", type);
    cJSON_AddNumberToObject(s, "minimum", min);
    cJSON_AddNumberToObject(s, "maximum", max);
    if (has_def) cJSON_AddNumberToObject(s, "default", def);
    return s;
}

static cJSON *typed(const char *type, const char *desc) {
    cJSON *s = obj();
    cJSON_AddStringToObject(s, "type", type);
    if (desc) cJSON_AddStringToObject(s, "description", desc);
    return s;
}

static cJSON *ref(const char *target) {
    cJSON *s = obj();
    cJSON_AddStringToObject(s, "$ref", target);
    return s;
}

static cJSON *vec3_schema(void) {
    cJSON *s = typed("array", "x, y, z in metres; finite");
    cJSON_AddItemToObject(s, "items", typed("number", NULL));
    cJSON_AddNumberToObject(s, "minItems", 3);
    cJSON_AddNumberToObject(s, "maxItems", 3);
    return s;
}

static cJSON *ev100_schema(void) {
    cJSON *s = obj();
    cJSON *one = cJSON_AddArrayToObject(s, "oneOf");
    cJSON_AddItemToArray(one, num_schema("number", API_EV100_MIN, API_EV100_MAX, 0, false));
    cJSON *a = obj();
    cJSON_AddStringToObject(a, "const", "auto");
    cJSON_AddItemToArray(one, a);
    cJSON_AddStringToObject(s, "description",
                            "exposure value; auto meters the frame; default: the preset's");
    return s;
}

static cJSON *bokeh_schema(void) {
    char pat[128];
    /* blades:N with N API_BLADES_MIN..API_BLADES_MAX is range-checked by the server; the
     * pattern only fixes the shape, the description carries the range. */
    snprintf(pat, sizeof pat, "^(circle|hexagon|octagon|blades:[0-9]+)$");
    char desc[128];
    snprintf(desc, sizeof desc, "circle, hexagon, octagon, or blades:N with N %d..%d",
             API_BLADES_MIN, API_BLADES_MAX);
    cJSON *s = typed("string", desc);
    cJSON_AddStringToObject(s, "pattern", pat);
    cJSON_AddStringToObject(s, "default", "hexagon");
    cJSON_AddNumberToObject(s, "x-blades-minimum", API_BLADES_MIN);
    cJSON_AddNumberToObject(s, "x-blades-maximum", API_BLADES_MAX);
    return s;
}

static const char *const layer_names[] = {"rgba", "z", "n", "albedo", "coc"};

/* One query parameter of /v1/frame. */
static void qparam(cJSON *list, const char *name, const char *desc, cJSON *schema) {
    cJSON *p = obj();
    cJSON_AddStringToObject(p, "name", name);
    cJSON_AddStringToObject(p, "in", "query");
    cJSON_AddBoolToObject(p, "required", 0);
    cJSON_AddStringToObject(p, "description", desc);
    cJSON_AddItemToObject(p, "schema", schema);
    cJSON_AddItemToArray(list, p);
}

static cJSON *frame_query_params(void) {
    cJSON *l = cJSON_CreateArray();
    char d[160];
    qparam(l, "width", "output width in pixels",
           num_schema("integer", API_WIDTH_MIN, API_WIDTH_MAX, API_WIDTH_DEFAULT, true));
    snprintf(d, sizeof d, "output height in pixels; width x height at most %ld",
             (long)API_PIXELS_MAX);
    qparam(l, "height", d,
           num_schema("integer", API_HEIGHT_MIN, API_HEIGHT_MAX, API_HEIGHT_DEFAULT, true));
    qparam(l, "scene", "street (the demo), calibration (lens tests) or mirror (reflection tests)",
           str_enum(nc_scene_names, NC_SCENE_COUNT));
    qparam(l, "preset", "named camera from /v1/scene", str_enum(nc_preset_names, NC_PRESET_COUNT));
    cJSON *v = typed("string", "x,y,z: three finite comma-separated numbers");
    cJSON_AddStringToObject(v, "pattern", "^[^,]+,[^,]+,[^,]+$");
    qparam(l, "cam_pos", "camera position in metres; default: the preset's", v);
    v = cJSON_Duplicate(v, 1);
    qparam(l, "cam_target", "camera target x,y,z; must differ from the position", v);
    qparam(l, "fov", "vertical field of view, degrees; not together with focal_length",
           num_schema("number", API_FOV_MIN, API_FOV_MAX, 0, false));
    qparam(l, "focus", "focus distance, metres",
           num_schema("number", API_FOCUS_MIN, API_FOCUS_MAX, 0, false));
    qparam(l, "fstop", "aperture f-number",
           num_schema("number", API_FSTOP_MIN, API_FSTOP_MAX, API_FSTOP_DEFAULT, true));
    snprintf(d, sizeof d, "thin-lens focal length, mm (%gx%g mm sensor); not together with fov",
             API_SENSOR_W_MM, API_SENSOR_H_MM);
    qparam(l, "focal_length", d, num_schema("number", API_FOCAL_MIN, API_FOCAL_MAX, 0, false));
    qparam(l, "bokeh", "aperture shape", bokeh_schema());
    qparam(l, "bokeh_rotation", "aperture rotation, degrees clockwise; no effect on circle",
           num_schema("number", API_BOKEH_ROTATION_MIN, API_BOKEH_ROTATION_MAX,
                      API_BOKEH_ROTATION_DEFAULT, true));
    qparam(l, "ev100", "exposure value or auto", ev100_schema());
    qparam(
        l, "effects",
        "comma list of all, none, +name, -name (bare name = +name), applied in order from all on",
        typed("string", NULL));
    qparam(l, "time", "scene time, seconds",
           num_schema("number", API_TIME_MIN, API_TIME_MAX, 0, true));
    qparam(l, "seed", "randomisation seed (uint32)",
           num_schema("integer", 0, 4294967295.0, 0, true));
    qparam(l, "accumulate", "jittered sub-frames averaged",
           num_schema("integer", API_ACCUM_MIN, API_ACCUM_MAX, 1, true));
    qparam(l, "view", "final or a debug view", str_enum(nc_view_names, NC_VIEW_COUNT));
    qparam(l, "format", "image format (also chosen by Accept)",
           str_enum(nc_format_names, NC_FORMAT_COUNT));
    qparam(l, "quality", "JPEG quality",
           num_schema("integer", API_QUALITY_MIN, API_QUALITY_MAX, API_QUALITY_DEFAULT, true));
    qparam(l, "exr_compression", "EXR compression (lossless)",
           str_enum(nc_exr_compression_names, NC_EXR_COMPRESSION_COUNT));
    qparam(l, "layers",
           "EXR layers, comma list of rgba, z, n, albedo, coc (case-insensitive); default all",
           typed("string", NULL));
    qparam(l, "animate", "sessions: advance time in real time on the stream (true, false, 1, 0)",
           typed("boolean", NULL));
    qparam(l, "fps", "sessions: stream frame rate while animating",
           num_schema("integer", API_FPS_MIN, API_FPS_MAX, API_FPS_DEFAULT, true));
    qparam(l, "refine", "sessions: jittered sub-frames the stream converges to once still",
           num_schema("integer", API_REFINE_MIN, API_REFINE_MAX, API_REFINE_DEFAULT, true));
    qparam(l, "min_scale", "sessions: smallest internal render scale the stream may drop to",
           num_schema("number", API_MIN_SCALE_MIN, API_MIN_SCALE_MAX, API_MIN_SCALE_DEFAULT, true));
    return l;
}

static cJSON *closed_object(void) {
    cJSON *s = typed("object", NULL);
    cJSON_AddBoolToObject(s, "additionalProperties", 0);
    return s;
}

static cJSON *frame_params_schema(void) {
    cJSON *s = closed_object();
    cJSON_AddStringToObject(s, "description",
                            "frame parameters; every member optional; null restores the default");
    cJSON *pr = cJSON_AddObjectToObject(s, "properties");
    cJSON_AddItemToObject(
        pr, "width", num_schema("integer", API_WIDTH_MIN, API_WIDTH_MAX, API_WIDTH_DEFAULT, true));
    cJSON_AddItemToObject(
        pr, "height",
        num_schema("integer", API_HEIGHT_MIN, API_HEIGHT_MAX, API_HEIGHT_DEFAULT, true));
    cJSON_AddItemToObject(pr, "scene", str_enum(nc_scene_names, NC_SCENE_COUNT));
    cJSON *cam = closed_object(), *cp = cJSON_AddObjectToObject(cam, "properties");
    cJSON_AddItemToObject(cp, "preset", str_enum(nc_preset_names, NC_PRESET_COUNT));
    cJSON_AddItemToObject(cp, "position", vec3_schema());
    cJSON_AddItemToObject(cp, "target", vec3_schema());
    cJSON_AddItemToObject(cp, "fov", num_schema("number", API_FOV_MIN, API_FOV_MAX, 0, false));
    cJSON_AddItemToObject(pr, "camera", cam);
    cJSON *lens = closed_object(), *lp = cJSON_AddObjectToObject(lens, "properties");
    cJSON_AddItemToObject(lp, "focus_distance",
                          num_schema("number", API_FOCUS_MIN, API_FOCUS_MAX, 0, false));
    cJSON_AddItemToObject(
        lp, "f_stop", num_schema("number", API_FSTOP_MIN, API_FSTOP_MAX, API_FSTOP_DEFAULT, true));
    cJSON_AddItemToObject(lp, "focal_length_mm",
                          num_schema("number", API_FOCAL_MIN, API_FOCAL_MAX, 0, false));
    cJSON_AddItemToObject(lp, "bokeh", bokeh_schema());
    cJSON_AddItemToObject(lp, "bokeh_rotation",
                          num_schema("number", API_BOKEH_ROTATION_MIN, API_BOKEH_ROTATION_MAX,
                                     API_BOKEH_ROTATION_DEFAULT, true));
    cJSON_AddItemToObject(pr, "lens", lens);
    cJSON *ex = closed_object(), *ep = cJSON_AddObjectToObject(ex, "properties");
    cJSON_AddItemToObject(ep, "ev100", ev100_schema());
    cJSON_AddItemToObject(pr, "exposure", ex);
    cJSON *fx = closed_object(), *fp = cJSON_AddObjectToObject(fx, "properties");
    for (int i = 0; i < NC_FX_COUNT; i++) {
        cJSON *b = typed("boolean", nc_effect_descriptions[i]);
        cJSON_AddBoolToObject(b, "default", 1);
        cJSON_AddItemToObject(fp, nc_effect_names[i], b);
    }
    cJSON_AddItemToObject(pr, "effects", fx);
    cJSON_AddItemToObject(pr, "time", num_schema("number", API_TIME_MIN, API_TIME_MAX, 0, true));
    cJSON_AddItemToObject(pr, "seed", num_schema("integer", 0, 4294967295.0, 0, true));
    cJSON_AddItemToObject(pr, "accumulate",
                          num_schema("integer", API_ACCUM_MIN, API_ACCUM_MAX, 1, true));
    cJSON *out = closed_object(), *op = cJSON_AddObjectToObject(out, "properties");
    cJSON_AddItemToObject(op, "view", str_enum(nc_view_names, NC_VIEW_COUNT));
    cJSON_AddItemToObject(op, "format", str_enum(nc_format_names, NC_FORMAT_COUNT));
    cJSON_AddItemToObject(
        op, "quality",
        num_schema("integer", API_QUALITY_MIN, API_QUALITY_MAX, API_QUALITY_DEFAULT, true));
    cJSON_AddItemToObject(op, "exr_compression",
                          str_enum(nc_exr_compression_names, NC_EXR_COMPRESSION_COUNT));
    cJSON *ly = typed("array", NULL);
    cJSON_AddItemToObject(ly, "items", str_enum(layer_names, 5));
    cJSON_AddNumberToObject(ly, "minItems", 1);
    cJSON_AddItemToObject(op, "layers", ly);
    cJSON_AddItemToObject(pr, "output", out);
    cJSON_AddItemToObject(pr, "animate", typed("boolean", NULL));
    cJSON_AddItemToObject(pr, "fps",
                          num_schema("integer", API_FPS_MIN, API_FPS_MAX, API_FPS_DEFAULT, true));
    cJSON *sm = closed_object(), *sp = cJSON_AddObjectToObject(sm, "properties");
    cJSON_AddItemToObject(
        sp, "refine",
        num_schema("integer", API_REFINE_MIN, API_REFINE_MAX, API_REFINE_DEFAULT, true));
    cJSON_AddItemToObject(
        sp, "min_scale",
        num_schema("number", API_MIN_SCALE_MIN, API_MIN_SCALE_MAX, API_MIN_SCALE_DEFAULT, true));
    cJSON_AddItemToObject(pr, "stream", sm);
    return s;
}

static cJSON *problem_schema(void) {
    cJSON *s = typed("object", "RFC 9457 problem details");
    cJSON_AddItemToObject(
        s, "required",
        cJSON_CreateStringArray((const char *const[]){"type", "title", "status"}, 3));
    cJSON *pr = cJSON_AddObjectToObject(s, "properties");
    cJSON *t = typed("string", NULL);
    cJSON_AddStringToObject(t, "format", "uri");
    cJSON_AddItemToObject(pr, "type", t);
    cJSON_AddItemToObject(pr, "title", typed("string", NULL));
    cJSON_AddItemToObject(pr, "status", typed("integer", NULL));
    cJSON_AddItemToObject(pr, "detail", typed("string", NULL));
    cJSON_AddItemToObject(pr, "instance", typed("string", NULL));
    cJSON_AddItemToObject(pr, "request_id", typed("string", NULL));
    cJSON *ip = typed("array", "every bad parameter, by query name or dotted JSON name");
    cJSON *it = typed("object", NULL);
    cJSON_AddItemToObject(it, "required",
                          cJSON_CreateStringArray((const char *const[]){"name", "reason"}, 2));
    cJSON *ipp = cJSON_AddObjectToObject(it, "properties");
    cJSON_AddItemToObject(ipp, "name", typed("string", NULL));
    cJSON_AddItemToObject(ipp, "reason", typed("string", NULL));
    cJSON_AddItemToObject(ip, "items", it);
    cJSON_AddNumberToObject(ip, "maxItems", API_MAX_INVALID);
    cJSON_AddItemToObject(pr, "invalid_params", ip);
    cJSON_AddItemToObject(pr, "invalid_params_dropped", typed("integer", NULL));
    return s;
}

/* {"<media>": {"schema": schema}} */
static cJSON *content(const char *media, cJSON *schema) {
    cJSON *c = obj(), *m = cJSON_AddObjectToObject(c, media);
    if (schema) cJSON_AddItemToObject(m, "schema", schema);
    return c;
}

static void response(cJSON *responses, const char *code, const char *desc, cJSON *cont) {
    cJSON *r = obj();
    cJSON_AddStringToObject(r, "description", desc);
    if (cont) cJSON_AddItemToObject(r, "content", cont);
    cJSON_AddItemToObject(responses, code, r);
}

static void problem(cJSON *responses, const char *code, const char *desc) {
    cJSON *r = obj();
    cJSON_AddStringToObject(r, "description", desc);
    cJSON_AddItemToObject(r, "content",
                          content("application/problem+json", ref("#/components/schemas/Problem")));
    cJSON_AddItemToObject(responses, code, r);
}

static cJSON *image_content(void) {
    cJSON *c = obj();
    const char *types[] = {"image/png", "image/jpeg", "image/x-exr"};
    for (int i = 0; i < 3; i++) {
        cJSON *s = typed("string", NULL);
        cJSON_AddStringToObject(s, "format", "binary");
        cJSON_AddItemToObject(cJSON_AddObjectToObject(c, types[i]), "schema", s);
    }
    return c;
}

static void frame_responses(cJSON *r, bool body) {
    cJSON *ok = obj();
    cJSON_AddStringToObject(ok, "description",
                            "the frame; ETag, Cache-Control, Server-Timing, X-Nocturne-Device");
    cJSON_AddItemToObject(ok, "content", image_content());
    cJSON *h = cJSON_AddObjectToObject(ok, "headers");
    const char *hn[] = {"ETag", "Cache-Control", "Server-Timing", "X-Nocturne-Device"};
    for (int i = 0; i < 4; i++) {
        cJSON *hh = obj();
        cJSON_AddItemToObject(hh, "schema", typed("string", NULL));
        cJSON_AddItemToObject(h, hn[i], hh);
    }
    cJSON_AddItemToObject(r, "200", ok);
    response(r, "304", "not modified (If-None-Match matched the ETag)", NULL);
    problem(r, "400", "malformed or out-of-range parameters");
    problem(r, "406", "no acceptable image type");
    if (body) {
        char d[64];
        snprintf(d, sizeof d, "body over %d bytes", API_BODY_MAX);
        problem(r, "413", d);
        problem(r, "415", "body is not JSON");
        problem(r, "422", "valid JSON with bad values");
    }
    problem(r, "429", "render queue full (Retry-After)");
    problem(r, "500", "internal fault");
    problem(r, "503", "device unavailable or queue full (Retry-After)");
}

static cJSON *op(cJSON *path, const char *method, const char *id, const char *summary) {
    cJSON *o = obj();
    cJSON_AddStringToObject(o, "operationId", id);
    cJSON_AddStringToObject(o, "summary", summary);
    cJSON_AddItemToObject(path, method, o);
    return o;
}

static cJSON *id_param(void) {
    cJSON *l = cJSON_CreateArray(), *p = obj();
    cJSON_AddStringToObject(p, "name", "id");
    cJSON_AddStringToObject(p, "in", "path");
    cJSON_AddBoolToObject(p, "required", 1);
    cJSON_AddItemToObject(p, "schema", typed("string", NULL));
    cJSON_AddItemToArray(l, p);
    return l;
}

static cJSON *json_body(const char *media, const char *schema_ref) {
    cJSON *b = obj();
    cJSON_AddBoolToObject(b, "required", 1);
    cJSON_AddItemToObject(b, "content", content(media, ref(schema_ref)));
    return b;
}

static cJSON *build(void) {
    cJSON *doc = obj();
    cJSON_AddStringToObject(doc, "openapi", "3.1.0");
    cJSON *info = cJSON_AddObjectToObject(doc, "info");
    cJSON_AddStringToObject(info, "title", "nocturne");
    cJSON_AddStringToObject(info, "version", "1");
    cJSON_AddStringToObject(info, "description",
                            "headless Vulkan render server: frames, sessions and streams");
    cJSON *paths = cJSON_AddObjectToObject(doc, "paths"), *p, *o, *r;

    p = cJSON_AddObjectToObject(paths, "/v1/frame");
    o = op(p, "get", "getFrame", "render one frame; parameters in the query string");
    cJSON_AddItemToObject(o, "parameters", frame_query_params());
    frame_responses(cJSON_AddObjectToObject(o, "responses"), false);
    o = op(p, "post", "postFrame", "render one frame; parameters as a JSON body");
    cJSON_AddItemToObject(o, "requestBody",
                          json_body("application/json", "#/components/schemas/FrameParams"));
    frame_responses(cJSON_AddObjectToObject(o, "responses"), true);

    p = cJSON_AddObjectToObject(paths, "/v1/scene");
    o = op(p, "get", "getScene", "scene bounds, camera presets, lights, materials");
    cJSON *sl = cJSON_AddArrayToObject(o, "parameters"), *sp = obj();
    cJSON_AddStringToObject(sp, "name", "scene");
    cJSON_AddStringToObject(sp, "in", "query");
    cJSON_AddItemToObject(sp, "schema", str_enum(nc_scene_names, NC_SCENE_COUNT));
    cJSON_AddItemToArray(sl, sp);
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "scene description", content("application/json", typed("object", NULL)));
    problem(r, "400", "unknown scene");

    p = cJSON_AddObjectToObject(paths, "/v1/effects");
    o = op(p, "get", "getEffects", "every effect toggle with its default and a description");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "effect list", content("application/json", typed("object", NULL)));

    p = cJSON_AddObjectToObject(paths, "/v1/sessions");
    o = op(p, "post", "createSession", "create a session from a parameter set");
    cJSON_AddItemToObject(o, "requestBody",
                          json_body("application/json", "#/components/schemas/FrameParams"));
    r = cJSON_AddObjectToObject(o, "responses");
    cJSON *created = obj();
    cJSON_AddStringToObject(created, "description", "created; Location names the session");
    cJSON *loc = obj();
    cJSON_AddItemToObject(loc, "schema", typed("string", NULL));
    cJSON_AddItemToObject(cJSON_AddObjectToObject(created, "headers"), "Location", loc);
    cJSON *cs = typed("object", NULL);
    cJSON_AddItemToObject(cJSON_AddObjectToObject(cs, "properties"), "id", typed("string", NULL));
    cJSON_AddItemToObject(created, "content", content("application/json", cs));
    cJSON_AddItemToObject(r, "201", created);
    problem(r, "400", "malformed JSON");
    problem(r, "413", "body too large");
    problem(r, "415", "body is not JSON");
    problem(r, "422", "bad values");

    p = cJSON_AddObjectToObject(paths, "/v1/sessions/{id}");
    cJSON_AddItemToObject(p, "parameters", id_param());
    o = op(p, "get", "getSession", "the session's current parameters and version");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "session", content("application/json", ref("#/components/schemas/Session")));
    problem(r, "404", "no such session");
    o = op(p, "patch", "patchSession",
           "JSON merge patch (RFC 7396) of the parameters; bumps version");
    cJSON *pb = obj();
    cJSON_AddBoolToObject(pb, "required", 1);
    cJSON *pc = content("application/merge-patch+json", ref("#/components/schemas/FrameParams"));
    cJSON_AddItemToObject(cJSON_AddObjectToObject(pc, "application/json"), "schema",
                          ref("#/components/schemas/FrameParams"));
    cJSON_AddItemToObject(pb, "content", pc);
    cJSON_AddItemToObject(o, "requestBody", pb);
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "patched session",
             content("application/json", ref("#/components/schemas/Session")));
    problem(r, "400", "malformed JSON");
    problem(r, "404", "no such session");
    problem(r, "413", "body too large");
    problem(r, "415", "body is not JSON");
    problem(r, "422", "bad values; the session is unchanged");
    o = op(p, "delete", "deleteSession", "end the session");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "204", "deleted", NULL);
    problem(r, "404", "no such session");

    p = cJSON_AddObjectToObject(paths, "/v1/sessions/{id}/frame");
    cJSON_AddItemToObject(p, "parameters", id_param());
    o = op(p, "get", "getSessionFrame", "the session's current frame (any format)");
    r = cJSON_AddObjectToObject(o, "responses");
    frame_responses(r, false);
    problem(r, "404", "no such session");

    p = cJSON_AddObjectToObject(paths, "/v1/sessions/{id}/stream");
    cJSON_AddItemToObject(p, "parameters", id_param());
    o = op(p, "get", "getSessionStream",
           "MJPEG stream: parts at an adaptive scale while parameters change (at fps while "
           "animating), then refined up to refine sub-frames once they are still");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "JPEG parts", content("multipart/x-mixed-replace", typed("string", NULL)));
    problem(r, "404", "no such session");

    p = cJSON_AddObjectToObject(paths, "/");
    o = op(p, "get", "getViewer", "the web viewer");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "HTML page", content("text/html", typed("string", NULL)));

    p = cJSON_AddObjectToObject(paths, "/livez");
    o = op(p, "get", "getLivez", "liveness");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "alive", content("text/plain", typed("string", NULL)));

    p = cJSON_AddObjectToObject(paths, "/readyz");
    o = op(p, "get", "getReadyz", "readiness: device up and a tiny test render succeeded");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "ready", content("text/plain", typed("string", NULL)));
    response(r, "503", "not ready", content("text/plain", typed("string", NULL)));

    p = cJSON_AddObjectToObject(paths, "/metrics");
    o = op(p, "get", "getMetrics", "Prometheus metrics");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "Prometheus text exposition",
             content("text/plain; version=0.0.4", typed("string", NULL)));

    p = cJSON_AddObjectToObject(paths, "/openapi.json");
    o = op(p, "get", "getOpenapi", "this document");
    r = cJSON_AddObjectToObject(o, "responses");
    response(r, "200", "OpenAPI 3.1 document", content("application/json", typed("object", NULL)));

    cJSON *schemas = cJSON_AddObjectToObject(cJSON_AddObjectToObject(doc, "components"), "schemas");
    cJSON_AddItemToObject(schemas, "FrameParams", frame_params_schema());
    cJSON_AddItemToObject(schemas, "Problem", problem_schema());
    cJSON *sess = typed("object", NULL), *ssp = cJSON_AddObjectToObject(sess, "properties");
    cJSON_AddItemToObject(ssp, "id", typed("string", NULL));
    cJSON_AddItemToObject(ssp, "version", typed("integer", NULL));
    cJSON_AddItemToObject(ssp, "params", ref("#/components/schemas/FrameParams"));
    static const char *const num_or_null[] = {"number", "null"};
    cJSON *ttl = obj(), *left = obj();
    cJSON_AddItemToObject(ttl, "type", cJSON_CreateStringArray(num_or_null, 2));
    cJSON_AddStringToObject(ttl, "description",
                            "idle seconds after which the session expires (--session-ttl; any use "
                            "and an open stream refresh it); null: sessions never expire");
    cJSON_AddItemToObject(left, "type", cJSON_CreateStringArray(num_or_null, 2));
    cJSON_AddStringToObject(left, "description",
                            "seconds left once this answer is sent, if nothing uses the session");
    cJSON_AddItemToObject(ssp, "ttl_s", ttl);
    cJSON_AddItemToObject(ssp, "expires_in_s", left);
    cJSON_AddItemToObject(schemas, "Session", sess);
    return doc;
}

static _Atomic(char *) openapi_text;

const char *api_openapi_json(void) {
    char *t = atomic_load(&openapi_text);
    if (t) return t;
    cJSON *doc = build();
    char *mine = doc ? cJSON_Print(doc) : NULL;
    cJSON_Delete(doc);
    if (!mine) return "{}"; /* allocation failure: still valid JSON; the next call retries */
    char *expected = NULL;
    if (!atomic_compare_exchange_strong(&openapi_text, &expected, mine)) {
        free(mine); /* another thread published first */
        return expected;
    }
    return mine;
}
