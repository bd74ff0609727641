/* api_query.c — the query-string and CLI parsers: split `name=value` pairs, percent-decode,
 * check each value's bytes, and turn it into a typed value by the field's kind for the stores
 * of api_params.c. Both work on (pointer, length) input and never read past it. */
#include <stdio.h>
#include <string.h>

#include "api_int.h"

/* Value v[0..n) (decoded, no NUL, valid UTF-8, not empty) of field f. */
static void set_from_string(api_pctx *c, api_fid f, const char *v, size_t n) {
    double d;
    switch (api_fields[f].kind) {
    case K_INT:
    case K_UINT:
        if (api_parse_int(v, n, &d) == 0) api_store_int(c, f, d);
        else if (api_parse_double(v, n, &d) == 0) API_FAIL(c, f, "must be an integer");
        else API_FAIL(c, f, "not a number");
        break;
    case K_NUM: {
        int r = api_parse_double(v, n, &d);
        if (r == 0) api_store_num(c, f, d);
        else API_FAIL(c, f, r == 2 ? "must be a finite number" : "not a number");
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
            if ((k < 2) != (comma != NULL) || api_parse_double(v + i, end - i, &x[k]) != 0) {
                ok = false;
                break;
            }
            i = end + 1;
        }
        if (ok) api_store_vec3(c, f, x);
        else API_FAIL(c, f, "must be three finite numbers x,y,z");
        break;
    }
    case K_ENUM: api_store_enum(c, f, v, n); break;
    case K_BOKEH: api_store_bokeh(c, f, v, n); break;
    case K_EV100: {
        if (api_eq_n(v, n, "auto")) {
            api_store_ev100_auto(c, f);
            break;
        }
        int r = api_parse_double(v, n, &d);
        if (r == 0) api_store_num(c, f, d);
        else API_FAIL(c, f, "must be a number or auto");
        break;
    }
    case K_EFFECTS: api_store_effects_list(c, f, v, n); break;
    case K_LAYERS: api_store_layers_list(c, f, v, n); break;
    case K_BOOL:
        if (api_eq_n(v, n, "true") || api_eq_n(v, n, "1")) api_store_bool(c, f, true);
        else if (api_eq_n(v, n, "false") || api_eq_n(v, n, "0")) api_store_bool(c, f, false);
        else API_FAIL(c, f, "must be true, false, 1 or 0");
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
static void apply_pair(api_pctx *c, const char *name, size_t nlen, int nstatus, const char *value,
                       size_t vlen, int vstatus) {
    char shown[64];
    if (nstatus == DEC_BAD_ESCAPE) {
        api_errors_add(c->e, c->status, "", "bad percent escape in a parameter name");
        return;
    }
    int f = -1;
    for (int i = 0; nstatus == DEC_OK && i < F_COUNT; i++)
        if (api_eq_n(name, nlen, api_fields[i].query)) f = i;
    if (f < 0) {
        size_t k = nlen < sizeof shown - 1 ? nlen : sizeof shown - 1;
        for (size_t i = 0; i < k; i++) shown[i] = name[i] ? name[i] : '?';
        shown[k] = '\0'; /* api_errors_add sanitises control and non-UTF-8 bytes */
        api_errors_add(c->e, c->status, shown, "unknown parameter");
        return;
    }
    if (c->seen & (1u << f)) {
        if (!(c->dupped & (1u << f))) API_FAIL(c, (api_fid)f, "given twice");
        c->dupped |= 1u << f;
        return;
    }
    c->seen |= 1u << f;
    if (vstatus == DEC_BAD_ESCAPE) API_FAIL(c, (api_fid)f, "bad percent escape");
    else if (vstatus == DEC_TOO_LONG)
        API_FAIL(c, (api_fid)f, "longer than %d bytes", API_VALUE_MAX);
    else if (vlen == 0) API_FAIL(c, (api_fid)f, "empty value");
    else if (memchr(value, '\0', vlen)) API_FAIL(c, (api_fid)f, "contains a NUL byte");
    else if (!api_utf8_valid(value, vlen)) API_FAIL(c, (api_fid)f, "not valid UTF-8");
    else set_from_string(c, (api_fid)f, value, vlen);
}

bool api_params_parse_query(const char *query, size_t len, nc_frame_params *p, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    if (len > API_QUERY_MAX) {
        api_whole_request_error(e, "query string longer than %ld bytes", (long)API_QUERY_MAX);
        return false;
    }
    api_pctx c = {p, e, 400, false, 0, 0};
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
    api_validate_ctx(&c);
    return e->status == 0;
}

bool api_params_parse_args(int argc, char *const argv[], nc_frame_params *p, api_errors *e) {
    api_errors local;
    if (!e) {
        api_errors_clear(&local);
        e = &local;
    }
    api_pctx c = {p, e, 400, false, 0, 0};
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
    api_validate_ctx(&c);
    return e->status == 0;
}
