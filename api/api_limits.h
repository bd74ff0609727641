/* api_limits.h — every limit of the HTTP/CLI parameter contract (../shared/API.md) in one place.
 * Parsers, validators, the OpenAPI document and tests all read these; change a range here only. */
#ifndef API_LIMITS_H
#define API_LIMITS_H

#define API_WIDTH_MIN 16
#define API_WIDTH_MAX 4096
#define API_HEIGHT_MIN 16
#define API_HEIGHT_MAX 4096
#define API_PIXELS_MAX 8388608L
#define API_WIDTH_DEFAULT 1280
#define API_HEIGHT_DEFAULT 720

#define API_FOV_MIN 5.0
#define API_FOV_MAX 120.0
#define API_FOCUS_MIN 0.05
#define API_FOCUS_MAX 10000.0
#define API_FSTOP_MIN 0.7
#define API_FSTOP_MAX 64.0
#define API_FSTOP_DEFAULT 2.8
#define API_FOCAL_MIN 4.0
#define API_FOCAL_MAX 600.0
#define API_BLADES_MIN 3
#define API_BLADES_MAX 16
#define API_BOKEH_ROTATION_MIN 0.0 /* degrees, clockwise on the image */
#define API_BOKEH_ROTATION_MAX 360.0
#define API_BOKEH_ROTATION_DEFAULT 0.0
#define API_EV100_MIN (-10.0)
#define API_EV100_MAX 20.0
#define API_TIME_MIN 0.0
#define API_TIME_MAX 86400.0
#define API_ACCUM_MIN 1
#define API_ACCUM_MAX 256
#define API_QUALITY_MIN 1
#define API_QUALITY_MAX 100
#define API_QUALITY_DEFAULT 85
#define API_FPS_MIN 1
#define API_FPS_MAX 60
#define API_FPS_DEFAULT 10
#define API_REFINE_MIN 1
#define API_REFINE_MAX 256
#define API_REFINE_DEFAULT 16
#define API_MIN_SCALE_MIN 0.25
#define API_MIN_SCALE_MAX 1.0
#define API_MIN_SCALE_DEFAULT 0.25

#define API_BODY_MAX (64 * 1024) /* request body limit: 413 above */
#define API_VALUE_MAX 256        /* longest accepted single query value */
#define API_QUERY_MAX 8192       /* longest accepted query string */
#define API_NAME_MAX 32          /* preset / scene names */
#define API_MAX_INVALID 32       /* invalid_params entries kept per request */

#define API_SENSOR_W_MM 36.0
#define API_SENSOR_H_MM 24.0

#endif
