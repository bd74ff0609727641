// common.glsl — declarations every nocturne shader shares: the per-frame uniform block and the
// constants the CPU shares (both from gpu_shared.h, one definition with the C side), encodings of
// the G-buffer, colour helpers.
#ifndef NC_COMMON_GLSL
#define NC_COMMON_GLSL

#include "gpu_shared.h"

#define PI 3.14159265358979

layout(std140, set = 0, binding = 0) uniform Frame {
    NC_GPU_MEMBERS(NC_GPU_FRAME_FIELDS)
} frame;

// e: an NC_GPU_FX_* bit position
bool fx(int e) { return (frame.flags.x & (1u << uint(e))) != 0u; }

// Whether the planar reflection (planar_reflections, pass_planar.c) is the reflection of a
// surface point p of specular normal n: the point within a centimetre of the ground plane y = 0,
// facing up (the street's road: kerbs and sidewalks stand above it), and the camera above it
// (pass_planar.c renders nothing otherwise). The lighting reads the planar image there and
// nothing else (reflections.glsl); the billboard passes skip those points.
bool planar_takes(vec3 p, vec3 n) {
    return fx(NC_GPU_FX_PLANAR_REFLECTIONS) && frame.cam_pos.y > 1e-3 && abs(p.y) < 0.01 &&
           n.y > 0.7;
}

// Light.dir_type.w holds the light's type as a float: a spot below halfway between the two
#define LIGHT_TYPE_SPLIT (0.5 * float(NC_GPU_LIGHT_SPOT + NC_GPU_LIGHT_POINT))
#define LIGHT_IS_SPOT(L) ((L).dir_type.w < LIGHT_TYPE_SPLIT)
#define LIGHT_IS_POINT(L) ((L).dir_type.w >= LIGHT_TYPE_SPLIT)
// every light of the frame block (a tile's mask when none is culled)
#define LIGHT_MASK_ALL ((1u << uint(NC_GPU_MAX_LIGHTS)) - 1u)

// Octahedral normal encoding into [-1,1]^2.
vec2 oct_encode(vec3 n) {
    n /= (abs(n.x) + abs(n.y) + abs(n.z));
    vec2 p = n.xy;
    if (n.z < 0.0) p = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return p;
}
vec3 oct_decode(vec2 p) {
    vec3 n = vec3(p, 1.0 - abs(p.x) - abs(p.y));
    if (n.z < 0.0) n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return normalize(n);
}

// G-buffer albedo in an 8-bit UNORM target as sqrt(albedo) (gamma 2: finer than sRGB near black).
// Not an sRGB target: llvmpipe converts linear to sRGB on every sample it writes, which cost the
// 4x G-buffer more than any other target (-20..30 ms at 1280x720); a square root runs once per
// fragment, in the shader.
vec3 albedo_encode(vec3 a) { return sqrt(clamp(a, 0.0, 1.0)); }
vec3 albedo_decode(vec3 e) { return e * e; }

// Specular power <-> [0,1] (log scale, 1..8192).
float spec_power_encode(float p) { return clamp(log2(max(p, 1.0)) / 13.0, 0.0, 1.0); }
float spec_power_decode(float e) { return exp2(e * 13.0); }

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

vec3 linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// Reverse-Z, infinite far: depth = near / distance along the view axis.
float linear_depth(float d) { return d > 0.0 ? frame.near_far.x / d : 1e30; }

vec3 world_from_depth(vec2 uv, float d) {
    vec4 ndc = vec4(uv * 2.0 - 1.0, d, 1.0);
    vec4 w = frame.inv_view_proj * ndc;
    return w.xyz / w.w;
}

// Integer hash (PCG-ish) for deterministic per-pixel randomness.
uint hash_u(uint x) {
    x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
    return x;
}
float hash_f(uint x) { return float(hash_u(x) >> 8) * (1.0 / 16777216.0); }

#endif
