/* rn_cubemap.c — CPU cubemap math for the reflection probes (rn_cubemap.h): face directions and
 * solid angles, the Phong-prefiltered levels, SH9 irradiance. pass_probes.c runs it once per
 * capture; render.ibl checks it against a brute-force convolution. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gpu_shared.h"
#include "rn_cubemap.h"
#include "../rn_fault.h"

void rn_cube_dir(uint32_t face, float s, float t, float out[3]) {
    float d[3];
    switch (face) {
    case 0: d[0] = 1, d[1] = -t, d[2] = -s; break;
    case 1: d[0] = -1, d[1] = -t, d[2] = s; break;
    case 2: d[0] = s, d[1] = 1, d[2] = t; break;
    case 3: d[0] = s, d[1] = -1, d[2] = -t; break;
    case 4: d[0] = s, d[1] = -t, d[2] = 1; break;
    default: d[0] = -s, d[1] = -t, d[2] = -1; break;
    }
    float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int k = 0; k < 3; k++) out[k] = d[k] / l;
}

void rn_cube_texel_dir(uint32_t face, uint32_t x, uint32_t y, uint32_t n, float out[3]) {
    rn_cube_dir(face, 2.f * ((float)x + 0.5f) / (float)n - 1.f,
                2.f * ((float)y + 0.5f) / (float)n - 1.f, out);
}

/* The solid angle of the face rectangle from (0, 0) to (s, t): atan2(s t, sqrt(s^2 + t^2 + 1)). */
static double area_to(double s, double t) { return atan2(s * t, sqrt(s * s + t * t + 1.0)); }

float rn_cube_texel_solid_angle(uint32_t x, uint32_t y, uint32_t n) {
    double s0 = 2.0 * x / n - 1.0, s1 = 2.0 * (x + 1) / n - 1.0;
    double t0 = 2.0 * y / n - 1.0, t1 = 2.0 * (y + 1) / n - 1.0;
    return (float)(area_to(s0, t0) - area_to(s0, t1) - area_to(s1, t0) + area_to(s1, t1));
}

void rn_cube_texel_of(const float d[3], uint32_t n, uint32_t *face, float *x, float *y) {
    float ax = fabsf(d[0]), ay = fabsf(d[1]), az = fabsf(d[2]), ma, sc, tc;
    if (ax >= ay && ax >= az) {
        *face = d[0] >= 0 ? 0 : 1;
        ma = ax, sc = d[0] >= 0 ? -d[2] : d[2], tc = -d[1];
    } else if (ay >= az) {
        *face = d[1] >= 0 ? 2 : 3;
        ma = ay, sc = d[0], tc = d[1] >= 0 ? d[2] : -d[2];
    } else {
        *face = d[2] >= 0 ? 4 : 5;
        ma = az, sc = d[2] >= 0 ? d[0] : -d[0], tc = -d[1];
    }
    *x = (sc / ma + 1.f) * 0.5f * (float)n;
    *y = (tc / ma + 1.f) * 0.5f * (float)n;
}

size_t rn_cube_level_offset(uint32_t n, uint32_t level) {
    size_t off = 0;
    for (uint32_t l = 0; l < level; l++) off += (size_t)6 * (n >> l) * (n >> l) * 4;
    return off;
}

size_t rn_cube_chain_floats(uint32_t n, uint32_t levels) { return rn_cube_level_offset(n, levels); }

float rn_cube_level_power(uint32_t level) {
    return (float)NC_GPU_PROBE_POWER0 / (float)(1u << (2 * level));
}

/* Every texel's direction (xyz) and solid angle (w) of an n x n level, in the level's order. */
static void texel_table(uint32_t n, float *t) {
    for (uint32_t f = 0; f < 6; f++)
        for (uint32_t y = 0; y < n; y++)
            for (uint32_t x = 0; x < n; x++, t += 4) {
                rn_cube_texel_dir(f, x, y, n, t);
                t[3] = rn_cube_texel_solid_angle(x, y, n);
            }
}

static float angle_between(const float a[3], const float b[3]) {
    float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    return acosf(fmaxf(-1.f, fminf(1.f, d)));
}

/* x^(2^k) by k squarings (every level's power is a power of two). */
static double pow2k(double x, uint32_t k) {
    while (k--) x *= x;
    return x;
}

/* One level (m x m faces) as the lobe of power p = 2^k over src (ns x ns, its texel table). */
static void convolve_level(const float *src, const float *table, uint32_t ns, uint32_t pk,
                           float *dst, uint32_t m) {
    enum { TILE = 8 };
    const float p = (float)(1u << pk);
    /* the cone outside which the lobe is below 1e-7 of its peak: far below what a texel of the
     * brightest emitter (a lamp's glass, 1e5 times the sky) could add there */
    const float cut = powf(1e-7f, 1.f / p);
    const float cut_angle = acosf(cut);
    uint32_t T = ns < TILE ? ns : TILE, tn = ns / T, tiles = 6 * tn * tn;
    /* per tile: its centre direction and the cosine within which it may hold a texel of the
     * cone of an r whose angle to the centre is below cut_angle + the tile's radius */
    float tc[6 * 64 * 4];
    for (uint32_t f = 0; f < 6; f++)
        for (uint32_t ty = 0; ty < tn; ty++)
            for (uint32_t tx = 0; tx < tn; tx++) {
                float *c = &tc[((f * tn + ty) * tn + tx) * 4];
                float s0 = 2.f * (float)(tx * T) / (float)ns - 1.f;
                float s1 = 2.f * (float)((tx + 1) * T) / (float)ns - 1.f;
                float t0 = 2.f * (float)(ty * T) / (float)ns - 1.f;
                float t1 = 2.f * (float)((ty + 1) * T) / (float)ns - 1.f;
                rn_cube_dir(f, 0.5f * (s0 + s1), 0.5f * (t0 + t1), c);
                float radius = 0.f, corner[3];
                for (int k = 0; k < 4; k++) {
                    rn_cube_dir(f, k & 1 ? s1 : s0, k & 2 ? t1 : t0, corner);
                    radius = fmaxf(radius, angle_between(c, corner));
                }
                float lim = cut_angle + radius * 1.05f + 1e-3f;
                c[3] = lim >= (float)M_PI ? -2.f : cosf(lim);
            }
    for (uint32_t f = 0; f < 6; f++)
        for (uint32_t y = 0; y < m; y++)
            for (uint32_t x = 0; x < m; x++) {
                float r[3];
                rn_cube_texel_dir(f, x, y, m, r);
                double c[3] = {0, 0, 0}, wsum = 0;
                for (uint32_t t = 0; t < tiles; t++) {
                    const float *tcent = &tc[t * 4];
                    if (r[0] * tcent[0] + r[1] * tcent[1] + r[2] * tcent[2] < tcent[3]) continue;
                    uint32_t tf = t / (tn * tn), ty = t / tn % tn, tx = t % tn;
                    for (uint32_t yy = ty * T; yy < (ty + 1) * T; yy++) {
                        size_t i = ((size_t)tf * ns + yy) * ns + tx * T;
                        for (uint32_t xx = 0; xx < T; xx++, i++) {
                            const float *w = &table[i * 4];
                            float d = r[0] * w[0] + r[1] * w[1] + r[2] * w[2];
                            if (d <= cut) continue;
                            double wt = (double)w[3] * pow2k(d, pk);
                            for (int j = 0; j < 3; j++) c[j] += wt * src[i * 4 + j];
                            wsum += wt;
                        }
                    }
                }
                float *o = dst + (((size_t)f * m + y) * m + x) * 4;
                for (int j = 0; j < 3; j++) o[j] = wsum > 0 ? (float)(c[j] / wsum) : 0.f;
                o[3] = 1.f;
            }
}

rn_status rn_cube_prefilter(float *chain, uint32_t n, uint32_t levels) {
    if (levels < 2) return RN_OK;
    uint32_t k0 = 0; /* NC_GPU_PROBE_POWER0 = 2^k0 */
    while ((1u << k0) < (uint32_t)NC_GPU_PROBE_POWER0) k0++;
    if ((n >> (levels - 1)) == 0 || 2 * (levels - 1) > k0) return RN_ERR_INVALID;
    float *table = rn_malloc((size_t)6 * n * n * 4 * sizeof(float));
    if (!table) return RN_ERR_NO_MEMORY;
    texel_table(n, table);
    for (uint32_t l = 1; l < levels; l++)
        convolve_level(chain, table, n, k0 - 2 * l, chain + rn_cube_level_offset(n, l), n >> l);
    free(table);
    return RN_OK;
}

void rn_sh9_basis(const float d[3], float y[9]) {
    float x = d[0], yy = d[1], z = d[2];
    y[0] = 0.282095f;
    y[1] = 0.488603f * yy;
    y[2] = 0.488603f * z;
    y[3] = 0.488603f * x;
    y[4] = 1.092548f * x * yy;
    y[5] = 1.092548f * yy * z;
    y[6] = 0.315392f * (3.f * z * z - 1.f);
    y[7] = 1.092548f * x * z;
    y[8] = 0.546274f * (x * x - yy * yy);
}

void rn_cube_sh9_irradiance(const float *level, uint32_t n, float max_lum, float sh[9][3]) {
    double acc[9][3] = {{0}};
    for (uint32_t f = 0; f < 6; f++)
        for (uint32_t y = 0; y < n; y++)
            for (uint32_t x = 0; x < n; x++) {
                float d[3], b[9];
                rn_cube_texel_dir(f, x, y, n, d);
                rn_sh9_basis(d, b);
                double a = rn_cube_texel_solid_angle(x, y, n);
                const float *L = level + (((size_t)f * n + y) * n + x) * 4;
                float lum = 0.2126f * L[0] + 0.7152f * L[1] + 0.0722f * L[2];
                if (max_lum > 0 && lum > max_lum) a *= max_lum / lum;
                for (int k = 0; k < 9; k++)
                    for (int j = 0; j < 3; j++) acc[k][j] += a * b[k] * L[j];
            }
    /* E = sum A_l L_lm Y_lm with A = pi, 2 pi / 3, pi / 4 per band (Ramamoorthi & Hanrahan
     * 2001); stored over pi */
    static const double band[9] = {1.0,  2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25,
                                   0.25, 0.25,      0.25,      0.25};
    for (int k = 0; k < 9; k++)
        for (int j = 0; j < 3; j++) sh[k][j] = (float)(acc[k][j] * band[k]);
}

void rn_sh9_eval(const float sh[9][3], const float d[3], float out[3]) {
    float b[9];
    rn_sh9_basis(d, b);
    for (int j = 0; j < 3; j++) {
        out[j] = 0.f;
        for (int k = 0; k < 9; k++) out[j] += sh[k][j] * b[k];
    }
}
