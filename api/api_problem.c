/* api_problem.c — the error model: api_errors collects every bad parameter of one request, and
 * api_problem_json renders it as an RFC 9457 problem+json body. Names and reasons may carry
 * bytes from untrusted input, so both are sanitised to printable UTF-8 when recorded, and every
 * string is escaped by cJSON when the body is written. */
#include <cjson/cJSON.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nc_params.h"

/* Length of the valid UTF-8 sequence at s[0..n), or 0 if it is not one (overlong forms,
 * surrogates and code points above U+10FFFF are invalid). */
static size_t utf8_seq_len(const unsigned char *s, size_t n) {
    unsigned char c = s[0];
    if (c < 0x80) return 1;
    size_t need;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) need = 1;
    else if (c == 0xE0) need = 2, lo = 0xA0;
    else if (c == 0xED) need = 2, hi = 0x9F;
    else if (c >= 0xE1 && c <= 0xEF) need = 2;
    else if (c == 0xF0) need = 3, lo = 0x90;
    else if (c == 0xF4) need = 3, hi = 0x8F;
    else if (c >= 0xF1 && c <= 0xF3) need = 3;
    else return 0;
    if (n < need + 1) return 0;
    if (s[1] < lo || s[1] > hi) return 0;
    for (size_t i = 2; i <= need; i++)
        if (s[i] < 0x80 || s[i] > 0xBF) return 0;
    return need + 1;
}

/* Copy src[0..n) into dst (cap > 0), replacing control bytes and invalid UTF-8 with '?' and
 * truncating on a character boundary. Always NUL-terminates. */
static void sanitize_into(char *dst, size_t cap, const char *src, size_t n) {
    const unsigned char *s = (const unsigned char *)src;
    size_t o = 0, i = 0;
    while (i < n) {
        size_t k = utf8_seq_len(s + i, n - i);
        if (k == 0 || (k == 1 && (s[i] < 0x20 || s[i] == 0x7F))) {
            if (o + 1 >= cap) break;
            dst[o++] = '?';
            i++;
            continue;
        }
        if (o + k >= cap) break;
        memcpy(dst + o, s + i, k);
        o += k;
        i += k;
    }
    dst[o] = '\0';
}

static const char *status_title(int status) {
    switch (status) {
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 406: return "Not Acceptable";
    case 413: return "Content Too Large";
    case 415: return "Unsupported Media Type";
    case 422: return "Unprocessable Content";
    case 429: return "Too Many Requests";
    case 503: return "Service Unavailable";
    default: return "Internal Server Error";
    }
}

/* One problem type per status, so clients can switch on `type` alone. */
static const char *status_slug(int status) {
    switch (status) {
    case 400: return "bad-request";
    case 404: return "not-found";
    case 405: return "method-not-allowed";
    case 406: return "not-acceptable";
    case 413: return "content-too-large";
    case 414: return "uri-too-long";
    case 415: return "unsupported-media-type";
    case 422: return "invalid-params";
    case 429: return "too-many-requests";
    case 431: return "header-fields-too-large";
    case 503: return "unavailable";
    default: return "internal-error";
    }
}

void api_errors_clear(api_errors *e) {
    if (e) memset(e, 0, sizeof *e);
}

void api_errors_add(api_errors *e, int status, const char *name, const char *fmt, ...) {
    if (!e) return;
    if (e->status == 0) {
        e->status = status > 0 ? status : 400;
        if (!e->title[0])
            snprintf(e->title, sizeof e->title, "%s",
                     e->status == 422 ? "Invalid parameter values" : "Invalid request parameters");
    }
    if (e->count >= API_MAX_INVALID) {
        e->dropped++;
        return;
    }
    api_invalid_param *ip = &e->params[e->count++];
    if (!name) name = "";
    sanitize_into(ip->name, sizeof ip->name, name, strlen(name));
    char tmp[sizeof ip->reason];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0) tmp[0] = '\0';
    sanitize_into(ip->reason, sizeof ip->reason, tmp, strlen(tmp));
}

/* Sanitised copy of an optional caller string, capped so a huge URL cannot bloat the body. */
static char *sanitized_dup(const char *s, size_t cap) {
    size_t n = strnlen(s, cap);
    char *d = malloc(n + 1);
    if (d) sanitize_into(d, n + 1, s, n);
    return d;
}

char *api_problem_json(const api_errors *e, const char *instance, const char *request_id) {
    int status = (e && e->status >= 400 && e->status <= 599) ? e->status : 500;
    char buf[512];
    char *result = NULL;
    cJSON *root = cJSON_CreateObject();
    if (!root) return NULL;

    snprintf(buf, sizeof buf, "https://nocturne.dev/problems/%s", status_slug(status));
    if (!cJSON_AddStringToObject(root, "type", buf)) goto fail;
    if (e && e->title[0])
        sanitize_into(buf, sizeof buf, e->title, strnlen(e->title, sizeof e->title));
    else snprintf(buf, sizeof buf, "%s", status_title(status));
    if (!cJSON_AddStringToObject(root, "title", buf)) goto fail;
    if (!cJSON_AddNumberToObject(root, "status", status)) goto fail;

    if (e && e->detail[0]) {
        sanitize_into(buf, sizeof buf, e->detail, strnlen(e->detail, sizeof e->detail));
    } else if (e && e->count > 0) {
        /* Summarise: "2 invalid parameters: width, fov". */
        int total = e->count + e->dropped;
        int o = snprintf(buf, sizeof buf, "%d invalid parameter%s: ", total, total == 1 ? "" : "s");
        for (int i = 0; i < e->count && o < (int)sizeof buf; i++)
            o +=
                snprintf(buf + o, sizeof buf - (size_t)o, "%s%s", i ? ", " : "", e->params[i].name);
        if (e->dropped && o < (int)sizeof buf)
            snprintf(buf + o, sizeof buf - (size_t)o, " and %d more", e->dropped);
        /* snprintf may have cut a multi-byte name; re-sanitise in place. */
        char tmp[sizeof buf];
        memcpy(tmp, buf, sizeof tmp);
        sanitize_into(buf, sizeof buf, tmp, strnlen(tmp, sizeof tmp));
    } else {
        snprintf(buf, sizeof buf, "%s", status_title(status));
    }
    if (!cJSON_AddStringToObject(root, "detail", buf)) goto fail;

    if (instance) {
        char *s = sanitized_dup(instance, 2048);
        if (!s || !cJSON_AddStringToObject(root, "instance", s)) {
            free(s);
            goto fail;
        }
        free(s);
    }
    if (request_id) {
        char *s = sanitized_dup(request_id, 256);
        if (!s || !cJSON_AddStringToObject(root, "request_id", s)) {
            free(s);
            goto fail;
        }
        free(s);
    }

    cJSON *arr = cJSON_AddArrayToObject(root, "invalid_params");
    if (!arr) goto fail;
    for (int i = 0; e && i < e->count && i < API_MAX_INVALID; i++) {
        cJSON *o = cJSON_CreateObject();
        if (!o) goto fail;
        cJSON_AddItemToArray(arr, o);
        /* Recorded entries are sanitised already; bound them anyway in case a caller filled
         * the struct by hand without NUL terminators. */
        char nm[sizeof e->params[i].name], rs[sizeof e->params[i].reason];
        sanitize_into(nm, sizeof nm, e->params[i].name, strnlen(e->params[i].name, sizeof nm));
        sanitize_into(rs, sizeof rs, e->params[i].reason, strnlen(e->params[i].reason, sizeof rs));
        if (!cJSON_AddStringToObject(o, "name", nm) || !cJSON_AddStringToObject(o, "reason", rs))
            goto fail;
    }
    if (e && e->dropped > 0 && !cJSON_AddNumberToObject(root, "invalid_params_dropped", e->dropped))
        goto fail;

    result = cJSON_PrintUnformatted(root);
fail:
    cJSON_Delete(root);
    return result;
}
