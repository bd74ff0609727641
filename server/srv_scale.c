/* srv_scale.c — the stream's adaptive resolution controller (srv_scale.h has the model and the
 * hysteresis rules). */
#include "srv_scale.h"

#include <math.h>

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
                c->climb_wait = c->climb_wait * 2 > CLIMB_WAIT_MAX ? CLIMB_WAIT_MAX
                                                                   : c->climb_wait * 2;
            }
            return true;
        }
        return false;
    }
    c->over = 0;
    if (c->level > 0 && c->hold == 0 && predict(c, c->level - 1) < budget_ms * SRV_SCALE_HEADROOM_UP) {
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
