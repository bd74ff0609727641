/* srv_scale.h — the stream's adaptive resolution controller (issue 15): picks the internal render
 * scale of a stream from measured render times so that it keeps its fps while parameters change.
 * Pure C, no HTTP, no renderer, no clock: it sees only the render times it is fed, so a unit test
 * drives it with synthetic ones (tests/unit/test_srv_scale.c). Not thread-safe; the stream
 * scheduler owns one per stream group under its lock.
 *
 * Model: a frame at scale s costs t(s) = t(s0) * (phi + (1 - phi) * (s / s0)^2), phi the part of
 * the cost that does not shrink with the pixels (lavapipe's single-threaded vertex work), learnt
 * from the times seen at two scales. Hysteresis: it steps down only when the smoothed time stays
 * above the budget by SRV_SCALE_SLACK_DOWN for SRV_SCALE_DOWN_PARTS parts, and up only when the
 * next larger scale is predicted under SRV_SCALE_HEADROOM_UP of the budget for SRV_SCALE_UP_PARTS
 * parts; a climb that has to come back at once waits twice as long before the next try. */
#ifndef SRV_SCALE_H
#define SRV_SCALE_H

#include <stdbool.h>

#define SRV_SCALE_LEVELS 5
extern const double srv_scale_levels[SRV_SCALE_LEVELS]; /* 1, 0.75, 0.5, 0.35, 0.25 */

#define SRV_SCALE_DOWN_PARTS 3    /* parts over budget before stepping down */
#define SRV_SCALE_UP_PARTS 4      /* parts with room for the next scale before stepping up */
#define SRV_SCALE_SLACK_DOWN 1.15 /* over budget means smoothed time > budget x this */
#define SRV_SCALE_HEADROOM_UP 0.8 /* room means the next scale predicted < budget x this */

typedef struct srv_scale {
    int level;      /* index into srv_scale_levels */
    int min_level;  /* the deepest level min_scale allows */
    double ema_ms;  /* smoothed render time at the current level (0 = none yet) */
    int samples;    /* render times seen at the current level */
    int over, room; /* consecutive parts over budget / with room to climb */
    double phi;     /* fixed (scale-independent) fraction of the cost */
    int prev_level; /* the level before the last move (-1 = none) */
    double prev_ms; /* its smoothed time when we left it */
    int climb_wait; /* parts to hold after a failed climb before trying again */
    int hold;       /* parts left to hold */
} srv_scale;

/* Start at scale 1. min_scale: the session's (0.25..1). */
void srv_scale_init(srv_scale *c, double min_scale);
/* The session's min_scale changed: never below it from now on (steps up at once if needed). */
void srv_scale_set_min(srv_scale *c, double min_scale);
/* The current scale (one of srv_scale_levels). */
double srv_scale_get(const srv_scale *c);
/* Feed the render time of a part rendered at the current scale, budget_ms = 1000 / fps.
 * Returns true when the scale changed. */
bool srv_scale_update(srv_scale *c, double render_ms, double budget_ms);
/* Rendered size for a requested one at scale s: rounded to the nearest pixel, at least min_w x
 * min_h (the API's minimum) and never above the request. */
void srv_scale_size(double s, int w, int h, int min_w, int min_h, int *rw, int *rh);

/* Resample an sRGB RGBA8 image (sw x sh) to dw x dh with a separable Catmull-Rom filter (sharp,
 * no ringing worth the name at the controller's ratios); edges clamp. For the stream's parts
 * rendered under scale 1. */
void srv_upscale_rgba8(const unsigned char *src, int sw, int sh, unsigned char *dst, int dw,
                       int dh);

/* Resample to any size: srv_upscale_rgba8 where neither side shrinks, else the same Catmull-Rom
 * kernel with its footprint widened by the ratio on the shrinking side (an area-aware filter,
 * not point sampling), weights normalised. For one stream group's frame made into the parts of
 * its members' sizes. */
void srv_resample_rgba8(const unsigned char *src, int sw, int sh, unsigned char *dst, int dw,
                        int dh);
/* Start at this level (a new stream group of a session whose last group had converged there). */
void srv_scale_start_at(srv_scale *c, int level);
/* The frame size changed (members joined or left the group): keep the level and phi, forget the
 * times measured at the old size. */
void srv_scale_resized(srv_scale *c);
#endif
