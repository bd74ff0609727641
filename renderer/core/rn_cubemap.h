/* rn_cubemap.h — CPU cubemap math for the reflection probes (pass_probes.c): Vulkan's face
 * layout, texel directions and solid angles, the prefiltered levels (normalised Phong lobes,
 * shaders/gpu_shared.h's NC_GPU_PROBE_* powers) and 9-coefficient spherical-harmonic
 * irradiance. Pure functions on host memory, no device. Private to renderer/ and its tests.
 *
 * A level of n x n faces is 6 * n * n RGBA floats: face-major in Vulkan's layer order (+x, -x,
 * +y, -y, +z, -z), each face's rows top (t = 0) first, as vkCmdCopyBufferToImage takes the
 * layers of a cube. */
#ifndef RN_CUBEMAP_H
#define RN_CUBEMAP_H

#include <stddef.h>
#include <stdint.h>

#include "../rn_status.h"

/* The unit direction through face coordinates (s, t) in [-1, 1] of face f (s grows to the
 * right of the texel grid, t downward): the inverse of Vulkan's cube face selection. */
void rn_cube_dir(uint32_t face, float s, float t, float out[3]);
/* The direction through the centre of texel (x, y) of an n x n face. */
void rn_cube_texel_dir(uint32_t face, uint32_t x, uint32_t y, uint32_t n, float out[3]);
/* The solid angle of texel (x, y) of an n x n face (exact; all 6 n^2 of them sum to 4 pi). */
float rn_cube_texel_solid_angle(uint32_t x, uint32_t y, uint32_t n);
/* Face and texel coordinates (in [0, n)) of direction d (need not be unit): Vulkan's selection. */
void rn_cube_texel_of(const float d[3], uint32_t n, uint32_t *face, float *x, float *y);

/* Floats in levels 0 .. levels-1 of a chain starting at n x n faces (each level half the
 * previous), and the offset of level l in it. */
size_t rn_cube_chain_floats(uint32_t n, uint32_t levels);
size_t rn_cube_level_offset(uint32_t n, uint32_t level);

/* The Phong power of prefiltered level l >= 1: NC_GPU_PROBE_POWER0 / 4^l. */
float rn_cube_level_power(uint32_t level);

/* Fill levels 1 .. levels-1 of chain (level 0, the capture, already in it): each texel of level l
 * the normalised Phong lobe of rn_cube_level_power(l) around its direction r over level 0,
 * sum(L(w) max(r.w, 0)^p dw) / sum(max(r.w, 0)^p dw) over level 0's texels w. Every level sums
 * level 0 itself, not a reduced copy: a lamp's glass is 1e5 times the sky, and moving it by half
 * a coarser texel would change a glossy level by tens of percent. The sum skips what lies
 * outside the cone where the lobe falls below 1e-7 of its peak, found per 8 x 8-texel tile (the
 * cost: about 10^7 texel weights a probe). RN_ERR_NO_MEMORY on allocation failure, RN_ERR_INVALID
 * for a chain the powers do not fit (chain untouched then). render.ibl checks the levels against
 * a brute-force convolution. */
rn_status rn_cube_prefilter(float *chain, uint32_t n, uint32_t levels);

/* The 9 spherical-harmonic coefficients (rgb, stride 3) of E(n) / pi, the irradiance over pi
 * (so that a surface of albedo a reflects a times it), from an n x n level: projected with each
 * texel's solid angle, then the clamped-cosine convolution (1, 2/3, 1/4 per band). Texels
 * brighter than max_lum (luminance; 0 = no limit) count with their colour scaled down to it. A
 * constant environment of radiance c (below max_lum) gives c at every normal. */
void rn_cube_sh9_irradiance(const float *level, uint32_t n, float max_lum, float sh[9][3]);
/* The real SH basis (bands 0..2) at unit direction d, in the order the shaders use. */
void rn_sh9_basis(const float d[3], float y[9]);
/* Irradiance over pi at unit normal d from sh (unclamped). */
void rn_sh9_eval(const float sh[9][3], const float d[3], float out[3]);

#endif
