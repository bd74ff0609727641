/* fuzz_common.h — helpers shared by the api fuzz targets and tests/unit/test_api*.c: strict
 * member-wise equality of nc_frame_params (bit-exact doubles, so a lost sign of zero or a
 * rounding in a round trip is caught), and an invariant check that aborts on violation. */
#ifndef NC_FUZZ_COMMON_H
#define NC_FUZZ_COMMON_H

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nc_params.h"

static inline bool nc_dbl_same(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static inline bool nc_params_same(const nc_frame_params *a, const nc_frame_params *b) {
    bool ok = a->width == b->width && a->height == b->height && a->scene == b->scene &&
              a->preset == b->preset && a->has_cam_pos == b->has_cam_pos &&
              a->has_cam_target == b->has_cam_target && a->has_fov == b->has_fov &&
              a->has_focus == b->has_focus && a->has_focal_length == b->has_focal_length &&
              a->has_ev100 == b->has_ev100 && nc_dbl_same(a->fov_deg, b->fov_deg) &&
              nc_dbl_same(a->focus_m, b->focus_m) && nc_dbl_same(a->fstop, b->fstop) &&
              nc_dbl_same(a->focal_length_mm, b->focal_length_mm) && a->bokeh == b->bokeh &&
              a->bokeh_blades == b->bokeh_blades &&
              nc_dbl_same(a->bokeh_rotation_deg, b->bokeh_rotation_deg) &&
              a->ev100_auto == b->ev100_auto && nc_dbl_same(a->ev100, b->ev100) &&
              a->effects == b->effects && nc_dbl_same(a->time_s, b->time_s) && a->seed == b->seed &&
              a->accumulate == b->accumulate && a->view == b->view && a->format == b->format &&
              a->quality == b->quality && a->exr_compression == b->exr_compression &&
              a->exr_layers == b->exr_layers && a->animate == b->animate && a->fps == b->fps;
    for (int i = 0; i < 3 && ok; i++)
        ok = nc_dbl_same(a->cam_pos[i], b->cam_pos[i]) &&
             nc_dbl_same(a->cam_target[i], b->cam_target[i]);
    return ok;
}

#define NC_FUZZ_ASSERT(cond)                                                                       \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond);           \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

/* Invariants of any params a parser accepted: it validates, its canonical form re-parses to
 * the same params and prints the same again, and its JSON form parses back to it too. */
static inline void nc_fuzz_check_accepted(const nc_frame_params *p) {
    api_errors e;
    api_errors_clear(&e);
    NC_FUZZ_ASSERT(api_params_validate(p, &e));

    char canon[API_QUERY_MAX + 1], canon2[API_QUERY_MAX + 1];
    int n = api_params_canonical(p, canon, sizeof canon);
    NC_FUZZ_ASSERT(n >= 0 && (size_t)n == strlen(canon));
    nc_frame_params q;
    api_params_defaults(&q);
    api_errors_clear(&e);
    NC_FUZZ_ASSERT(api_params_parse_query(canon, (size_t)n, &q, &e));
    NC_FUZZ_ASSERT(nc_params_same(p, &q));
    NC_FUZZ_ASSERT(api_params_canonical(&q, canon2, sizeof canon2) == n);
    NC_FUZZ_ASSERT(strcmp(canon, canon2) == 0);

    char *js = api_params_to_json(p);
    NC_FUZZ_ASSERT(js != NULL);
    nc_frame_params r;
    api_params_defaults(&r);
    api_errors_clear(&e);
    NC_FUZZ_ASSERT(api_params_parse_json(js, strlen(js), &r, &e));
    NC_FUZZ_ASSERT(nc_params_same(p, &r));
    free(js);
}

/* Invariants of a rejection: a status and a problem body that is valid JSON. */
static inline bool nc_utf8_ok(const char *s) {
    const unsigned char *u = (const unsigned char *)s;
    while (*u) {
        int n = *u < 0x80                    ? 0
                : (*u >= 0xC2 && *u <= 0xDF) ? 1
                : (*u >= 0xE0 && *u <= 0xEF) ? 2
                : (*u >= 0xF0 && *u <= 0xF4) ? 3
                                             : -1;
        if (n < 0) return false;
        unsigned cp = n == 0 ? *u : *u & (0x3F >> n);
        for (int i = 1; i <= n; i++) {
            if ((u[i] & 0xC0) != 0x80) return false;
            cp = (cp << 6) | (u[i] & 0x3F);
        }
        if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10FFFF)) ||
            (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
        u += n + 1;
    }
    return true;
}

/* Invariants of a rejection: a status, something named, and a problem body that is valid
 * UTF-8 JSON carrying the same status and every recorded parameter. */
static inline void nc_fuzz_check_rejected(const api_errors *e) {
    NC_FUZZ_ASSERT(e->status == 400 || e->status == 422);
    NC_FUZZ_ASSERT(e->count > 0 || e->detail[0]);
    char *body = api_problem_json(e, "/v1/frame", "req-1");
    NC_FUZZ_ASSERT(body != NULL);
    NC_FUZZ_ASSERT(nc_utf8_ok(body));
    cJSON *j = cJSON_Parse(body);
    NC_FUZZ_ASSERT(j != NULL);
    NC_FUZZ_ASSERT(cJSON_GetNumberValue(cJSON_GetObjectItem(j, "status")) == e->status);
    NC_FUZZ_ASSERT(cJSON_GetArraySize(cJSON_GetObjectItem(j, "invalid_params")) == e->count);
    cJSON_Delete(j);
    free(body);
}

#endif
