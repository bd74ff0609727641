/* nc_image.h — image helpers for render tests: PNG files to and from RGBA8, comparison with a
 * per-channel tolerance, luminance measurements, and golden-image checks. Built on the capture
 * encoders (renderer/capture), so a test reads exactly what the server would send. */
#ifndef NC_IMAGE_H
#define NC_IMAGE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Load a PNG file as RGBA8 (*rgba malloc'd, caller frees). False on I/O or decode failure. */
bool nc_png_load(const char *path, uint8_t **rgba, int *w, int *h);

/* Write RGBA8 (stride w*4) as a PNG file (level 6: goldens are committed, size matters). */
bool nc_png_save(const char *path, const uint8_t *rgba, int w, int h);

typedef struct nc_img_diff {
    int max_diff;         /* largest per-channel absolute difference, 0..255 */
    long failing;         /* pixels with any channel differing by more than tol */
    double fail_fraction; /* failing / (w*h) */
    double psnr;          /* over all four channels, dB; INFINITY when identical */
} nc_img_diff;

/* Compare two RGBA8 images of the same size. */
nc_img_diff nc_image_compare(const uint8_t *a, const uint8_t *b, int w, int h, int tol);

/* sRGB transfer function: encoded value 0..1 to linear 0..1. */
double nc_srgb_to_linear(double c);

/* Rec.709 relative luminance of linear RGB. */
double nc_luminance(double r, double g, double b);

/* Mean linear luminance of the sRGB-encoded pixels in the rectangle (clipped to the image);
 * -1 when the clipped rectangle is empty. */
double nc_mean_luminance(const uint8_t *rgba, int w, int h, int x, int y, int rw, int rh);

/* Compare rgba against the golden PNG. With NC_UPDATE_GOLDENS=1 in the environment, write the
 * golden instead and return true. On a missing golden, a size mismatch, or more than
 * max_fail_fraction of pixels beyond tol, write <out_dir>/<golden name>.actual.png and
 * (for a size match) .diff.png, print why to stderr, and return false. out_dir may be NULL
 * (nothing written); it is created if missing. */
bool nc_golden_check(const char *golden_path, const uint8_t *rgba, int w, int h, int tol,
                     double max_fail_fraction, const char *out_dir);

#endif
