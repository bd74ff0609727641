/* srv_scale.c — the stream's adaptive resolution controller (srv_scale.h has the model and the
 * hysteresis rules). */
#include "srv_scale.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const double srv_scale_levels[SRV_SCALE_LEVELS] = {1.0, 0.75, 0.5, 0.35, 0.25};

#define EMA_ALPHA 0.3    /* smoothing of the render times: ±20% noise becomes about ±5% */
#define PHI_DEFAULT 0.25 /* until two scales were seen: a quarter of the cost is fixed */
#define CLIMB_WAIT_MIN 8
#define CLIMB_WAIT_MAX 128

static int level_of(double min_scale) {
    int l = 0;
    while (l + 1 < SRV_SCALE_LEVELS && srv_scale_levels[l + 1] >= min_scale - 1e-9) l++;
    return l;
}

void srv_scale_init(srv_scale *c, double min_scale) {
    *c = (srv_scale){.phi = PHI_DEFAULT, .prev_level = -1, .climb_wait = CLIMB_WAIT_MIN};
    c->min_level = level_of(min_scale);
}

static void move_to(srv_scale *c, int level) {
    c->prev_level = c->level;
    c->prev_ms = c->ema_ms;
    c->level = level;
    c->ema_ms = 0;
    c->samples = 0;
    c->over = c->room = 0;
}

void srv_scale_set_min(srv_scale *c, double min_scale) {
    c->min_level = level_of(min_scale);
    if (c->level > c->min_level) {
        move_to(c, c->min_level);
        c->prev_level = -1; /* not a measured move: teaches nothing */
    }
}

double srv_scale_get(const srv_scale *c) { return srv_scale_levels[c->level]; }

/* Predicted time at level to from the smoothed time at the current level. */
static double predict(const srv_scale *c, int to) {
    double r = srv_scale_levels[to] / srv_scale_levels[c->level];
    return c->ema_ms * (c->phi + (1.0 - c->phi) * r * r);
}

/* Learn phi from the times at two scales: t1 = t0 (phi + (1 - phi) r^2), r = s1 / s0. */
static void learn_phi(srv_scale *c) {
    if (c->prev_level < 0 || c->prev_ms <= 0 || c->ema_ms <= 0) return;
    double r = srv_scale_levels[c->level] / srv_scale_levels[c->prev_level];
    double r2 = r * r, q = c->ema_ms / c->prev_ms;
    if (fabs(1.0 - r2) < 1e-6) return;
    double phi = (q - r2) / (1.0 - r2);
    c->phi = phi < 0 ? 0 : phi > 0.9 ? 0.9 : phi;
}

bool srv_scale_update(srv_scale *c, double render_ms, double budget_ms) {
    if (!(render_ms >= 0) || !(budget_ms > 0)) return false;
    c->ema_ms = c->samples ? c->ema_ms + EMA_ALPHA * (render_ms - c->ema_ms) : render_ms;
    c->samples++;
    if (c->samples == SRV_SCALE_DOWN_PARTS) learn_phi(c); /* settled enough to compare */
    if (c->hold > 0) c->hold--;

    if (c->ema_ms > budget_ms * SRV_SCALE_SLACK_DOWN) {
        c->room = 0;
        if (++c->over >= SRV_SCALE_DOWN_PARTS && c->level < c->min_level) {
            /* one step down, or more while the next is predicted over budget for sure */
            int to = c->level + 1;
            while (to < c->min_level && predict(c, to) > budget_ms * SRV_SCALE_SLACK_DOWN) to++;
            bool failed_climb = c->prev_level == to && c->prev_level > c->level &&
                                c->samples <= 2 * SRV_SCALE_DOWN_PARTS;
            move_to(c, to);
            if (failed_climb) { /* the climb did not hold: back off before trying again */
                c->hold = c->climb_wait;
                c->climb_wait =
                    c->climb_wait * 2 > CLIMB_WAIT_MAX ? CLIMB_WAIT_MAX : c->climb_wait * 2;
            }
            return true;
        }
        return false;
    }
    c->over = 0;
    if (c->level > 0 && c->hold == 0 &&
        predict(c, c->level - 1) < budget_ms * SRV_SCALE_HEADROOM_UP) {
        if (++c->room >= SRV_SCALE_UP_PARTS) {
            move_to(c, c->level - 1);
            return true;
        }
    } else c->room = 0;
    return false;
}

void srv_scale_size(double s, int w, int h, int min_w, int min_h, int *rw, int *rh) {
    int a = (int)lround(w * s), b = (int)lround(h * s);
    if (a < min_w) a = min_w;
    if (b < min_h) b = min_h;
    *rw = a > w ? w : a;
    *rh = b > h ? h : b;
}

/* Catmull-Rom (B = 0, C = 0.5) weights of the 4 taps around t in [0, 1). */
static void cr_weights(double t, float w[4]) {
    double t2 = t * t, t3 = t2 * t;
    w[0] = (float)(-0.5 * t3 + t2 - 0.5 * t);
    w[1] = (float)(1.5 * t3 - 2.5 * t2 + 1.0);
    w[2] = (float)(-1.5 * t3 + 2.0 * t2 + 0.5 * t);
    w[3] = (float)(0.5 * t3 - 0.5 * t2);
}

/* For each of n outputs over m inputs: the first tap's index (clamped per tap below) and weights.
 */
static void taps(int n, int m, int *first, float *w) {
    for (int i = 0; i < n; i++) {
        double c = (i + 0.5) * (double)m / n - 0.5;
        double f = floor(c);
        first[i] = (int)f - 1;
        cr_weights(c - f, w + 4 * i);
    }
}

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

void srv_upscale_rgba8(const unsigned char *src, int sw, int sh, unsigned char *dst, int dw,
                       int dh) {
    int *fx = malloc(sizeof(int) * (size_t)dw), *fy = malloc(sizeof(int) * (size_t)dh);
    float *wx = malloc(sizeof(float) * 4 * (size_t)dw),
          *wy = malloc(sizeof(float) * 4 * (size_t)dh);
    float *rows = malloc(sizeof(float) * 4 * (size_t)dw * (size_t)sh); /* horizontal pass */
    if (!fx || !fy || !wx || !wy || !rows) {
        /* no memory for the filter: nearest, still the right size */
        for (int y = 0; y < dh; y++)
            for (int x = 0; x < dw; x++)
                memcpy(dst + ((size_t)y * dw + x) * 4,
                       src + ((size_t)(y * sh / dh) * sw + (size_t)(x * sw / dw)) * 4, 4);
        goto done;
    }
    taps(dw, sw, fx, wx);
    taps(dh, sh, fy, wy);
    for (int y = 0; y < sh; y++) {
        const unsigned char *s = src + (size_t)y * sw * 4;
        float *o = rows + (size_t)y * dw * 4;
        for (int x = 0; x < dw; x++) {
            float acc[4] = {0, 0, 0, 0};
            for (int k = 0; k < 4; k++) {
                const unsigned char *px = s + (size_t)clampi(fx[x] + k, 0, sw - 1) * 4;
                float wk = wx[4 * x + k];
                for (int c = 0; c < 4; c++) acc[c] += wk * px[c];
            }
            memcpy(o + (size_t)x * 4, acc, sizeof acc);
        }
    }
    for (int y = 0; y < dh; y++) {
        const float *r[4];
        for (int k = 0; k < 4; k++) r[k] = rows + (size_t)clampi(fy[y] + k, 0, sh - 1) * dw * 4;
        const float *w = wy + 4 * y;
        unsigned char *o = dst + (size_t)y * dw * 4;
        for (int i = 0; i < dw * 4; i++) {
            float v = w[0] * r[0][i] + w[1] * r[1][i] + w[2] * r[2][i] + w[3] * r[3][i];
            o[i] = (unsigned char)(v <= 0 ? 0 : v >= 255 ? 255 : v + 0.5f);
        }
    }
done:
    free(fx);
    free(fy);
    free(wx);
    free(wy);
    free(rows);
}

void srv_scale_start_at(srv_scale *c, int level) {
    c->level = level < 0 ? 0 : level > c->min_level ? c->min_level : level;
}

void srv_scale_resized(srv_scale *c) {
    /* times measured at another frame size predict nothing here, and neither does their ratio */
    c->ema_ms = 0;
    c->samples = 0;
    c->over = c->room = 0;
    c->prev_level = -1;
}

/* Catmull-Rom kernel at distance x (support 2). */
static double cr_kernel(double x) {
    x = fabs(x);
    if (x < 1) return (1.5 * x - 2.5) * x * x + 1.0;
    if (x < 2) return ((-0.5 * x + 2.5) * x - 4.0) * x + 2.0;
    return 0;
}

/* n outputs over m inputs, k taps each: first tap and normalised weights. Where n < m the
 * kernel's footprint is stretched by m / n, so every input pixel contributes (no aliasing). */
static void taps_general(int n, int m, int k, int *first, float *w) {
    double r = (double)m / n, f = r > 1 ? r : 1;
    for (int i = 0; i < n; i++) {
        double c = (i + 0.5) * r - 0.5;
        int j0 = (int)floor(c - 2 * f) + 1;
        double sum = 0;
        for (int t = 0; t < k; t++) sum += w[k * i + t] = (float)cr_kernel((j0 + t - c) / f);
        for (int t = 0; t < k; t++) w[k * i + t] = (float)(w[k * i + t] / sum);
        first[i] = j0;
    }
}

void srv_resample_rgba8(const unsigned char *src, int sw, int sh, unsigned char *dst, int dw,
                        int dh) {
    if (dw >= sw && dh >= sh) {
        srv_upscale_rgba8(src, sw, sh, dst, dw, dh);
        return;
    }
    int kx = dw < sw ? (int)ceil(4.0 * sw / dw) + 1 : 4,
        ky = dh < sh ? (int)ceil(4.0 * sh / dh) + 1 : 4;
    int *fx = malloc(sizeof(int) * (size_t)dw), *fy = malloc(sizeof(int) * (size_t)dh);
    float *wx = malloc(sizeof(float) * (size_t)kx * (size_t)dw),
          *wy = malloc(sizeof(float) * (size_t)ky * (size_t)dh);
    float *rows = malloc(sizeof(float) * 4 * (size_t)dw * (size_t)sh),
          *col = malloc(sizeof(float) * 4 * (size_t)dw);
    if (!fx || !fy || !wx || !wy || !rows || !col) {
        for (int y = 0; y < dh; y++) /* no memory for the filter: nearest, the right size */
            for (int x = 0; x < dw; x++)
                memcpy(dst + ((size_t)y * dw + x) * 4,
                       src + ((size_t)(y * sh / dh) * sw + (size_t)(x * sw / dw)) * 4, 4);
        goto done;
    }
    taps_general(dw, sw, kx, fx, wx);
    taps_general(dh, sh, ky, fy, wy);
    for (int y = 0; y < sh; y++) {
        const unsigned char *s = src + (size_t)y * sw * 4;
        float *o = rows + (size_t)y * dw * 4;
        for (int x = 0; x < dw; x++) {
            float acc[4] = {0, 0, 0, 0};
            for (int t = 0; t < kx; t++) {
                const unsigned char *px = s + (size_t)clampi(fx[x] + t, 0, sw - 1) * 4;
                float wt = wx[kx * x + t];
                for (int c = 0; c < 4; c++) acc[c] += wt * px[c];
            }
            memcpy(o + (size_t)x * 4, acc, sizeof acc);
        }
    }
    for (int y = 0; y < dh; y++) {
        unsigned char *o = dst + (size_t)y * dw * 4;
        const float *w = wy + (size_t)ky * y;
        memset(col, 0, sizeof(float) * 4 * (size_t)dw);
        for (int t = 0; t < ky; t++) { /* row by row: each source row is read in order */
            const float *r = rows + (size_t)clampi(fy[y] + t, 0, sh - 1) * dw * 4;
            for (int i = 0; i < dw * 4; i++) col[i] += w[t] * r[i];
        }
        for (int i = 0; i < dw * 4; i++) {
            float v = col[i];
            o[i] = (unsigned char)(v <= 0 ? 0 : v >= 255 ? 255 : v + 0.5f);
        }
    }
done:
    free(fx);
    free(fy);
    free(wx);
    free(wy);
    free(rows);
    free(col);
}
