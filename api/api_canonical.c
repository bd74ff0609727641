/* api_canonical.c — values as text and the canonical query form: every parameter that differs
 * from the defaults, in table order, numbers in shortest round-trip form. The canonical form
 * keys the frame cache and the ETag, so equal params must give equal strings and different
 * params different ones. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api_int.h"

/* Shortest decimal that strtod reads back as exactly v: the fewest significant digits that
 * round-trip, written like %g would (plain for exponents -5..16, else d.ddde-N) but never with
 * a '+' (it means space in a query) or exponent zero padding. Also a valid JSON number. */
void api_fmt_num(double v, char *buf, size_t cap) {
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

const char *api_name_of(const char *const *names, int n, int i) {
    return i >= 0 && i < n ? names[i] : "invalid";
}

/* Whichever of "none,+on..." or "-off..." is shorter; bare names mean "+". */
static void effects_str(const api_field *fd, uint32_t mask, char *buf, size_t cap) {
    uint32_t m = mask & (uint32_t)((1ull << fd->nnames) - 1u);
    int on = 0;
    for (int i = 0; i < fd->nnames; i++) on += (m >> i) & 1;
    size_t o = 0;
    buf[0] = '\0';
    bool from_none = on * 2 < fd->nnames;
    if (from_none) o += (size_t)snprintf(buf + o, cap - o, "none");
    for (int i = 0; i < fd->nnames && o < cap; i++) {
        bool bit = (m >> i) & 1;
        if (from_none && bit) o += (size_t)snprintf(buf + o, cap - o, ",%s", fd->names[i]);
        else if (!from_none && !bit)
            o += (size_t)snprintf(buf + o, cap - o, "%s-%s", o ? "," : "", fd->names[i]);
    }
}

void api_field_str(const nc_frame_params *p, api_fid f, char *buf, size_t cap) {
    const api_field *fd = &api_fields[f];
    char a[32], b[32], d[32];
    switch (fd->kind) {
    case K_INT: snprintf(buf, cap, "%d", (int)api_get_i32(p, fd->off)); break;
    case K_UINT: snprintf(buf, cap, "%lu", (unsigned long)api_get_u32(p, fd->off)); break;
    case K_NUM: api_fmt_num(api_get_num(p, fd->off), buf, cap); break;
    case K_VEC3:
        api_fmt_num(api_get_num(p, fd->off), a, sizeof a);
        api_fmt_num(api_get_num(p, fd->off + sizeof(double)), b, sizeof b);
        api_fmt_num(api_get_num(p, fd->off + 2 * sizeof(double)), d, sizeof d);
        snprintf(buf, cap, "%s,%s,%s", a, b, d);
        break;
    case K_ENUM:
        snprintf(buf, cap, "%s", api_name_of(fd->names, fd->nnames, api_get_i32(p, fd->off)));
        break;
    case K_BOKEH:
        switch (api_get_i32(p, fd->off)) {
        case NC_BOKEH_CIRCLE: snprintf(buf, cap, "circle"); break;
        case NC_BOKEH_HEXAGON: snprintf(buf, cap, "hexagon"); break;
        case NC_BOKEH_OCTAGON: snprintf(buf, cap, "octagon"); break;
        default: snprintf(buf, cap, "blades:%d", (int)api_get_i32(p, fd->aux1 - 1)); break;
        }
        break;
    case K_EV100:
        if (api_get_bool(p, fd->aux1 - 1)) snprintf(buf, cap, "auto");
        else api_fmt_num(api_get_num(p, fd->off), buf, cap);
        break;
    case K_EFFECTS: effects_str(fd, api_get_u32(p, fd->off), buf, cap); break;
    case K_LAYERS: {
        uint32_t m = api_get_u32(p, fd->off);
        size_t o = 0;
        buf[0] = '\0';
        for (int i = 0; i < API_N_LAYERS && o < cap; i++)
            if (m & (1u << i))
                o += (size_t)snprintf(buf + o, cap - o, "%s%s", o ? "," : "", api_layer_names[i]);
        break;
    }
    case K_BOOL: snprintf(buf, cap, "%s", api_get_bool(p, fd->off) ? "true" : "false"); break;
    }
}

int api_params_canonical(const nc_frame_params *p, char *out, size_t cap) {
    if (!out || cap == 0) return -1;
    nc_frame_params d;
    api_params_defaults(&d);
    size_t o = 0;
    char v[320];
    for (int f = 0; f < F_COUNT; f++) {
        if (api_field_equal(p, &d, (api_fid)f)) continue;
        api_field_str(p, (api_fid)f, v, sizeof v);
        int n = snprintf(out + o, cap - o, "%s%s=%s", o ? "&" : "", api_fields[f].query, v);
        if (n < 0 || (size_t)n >= cap - o) {
            out[0] = '\0';
            return -1;
        }
        o += (size_t)n;
    }
    out[o] = '\0';
    return (int)o;
}
