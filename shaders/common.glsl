// common.glsl — declarations every nocturne shader shares: the per-frame uniform block
// (mirrors rn_gpu_frame in renderer/core/rn_internal.h; keep in sync), the material record,
// encodings of the G-buffer, colour helpers.
#ifndef NC_COMMON_GLSL
#define NC_COMMON_GLSL

#define MAX_LIGHTS 16
#define PI 3.14159265358979

struct Light {
    vec4 pos_radius;   // xyz, source radius
    vec4 dir_type;     // spot direction, type (0 spot, 1 point)
    vec4 color;        // rgb = colour * candela, w = range
    vec4 cone;         // cos outer, cos inner, shadow layer (-1 none), spare
    mat4 shadow_mat;   // world -> shadow clip
};

layout(std140, set = 0, binding = 0) uniform Frame {
    mat4 view, proj, view_proj, inv_view_proj;
    vec4 cam_pos;      // xyz, w = time
    vec4 resolution;   // w, h, 1/w, 1/h
    vec4 jitter;       // xy pixel jitter, z sub-frame, w sub-frames
    vec4 exposure;     // x scale, y ev100, z auto, w tonemap on
    vec4 sky_zenith, sky_horizon, ambient;
    vec4 lens;         // focus m, f-stop, focal mm, coc px per mm on the sensor
    uvec4 flags;       // x effects, y view, z light count, w seed
    vec4 near_far;     // near, shadow bias
    vec4 cam_axis;     // xyz: the camera's forward direction (world), w unused
    Light lights[MAX_LIGHTS];
} frame;

// effect bits (nc_effect order)
#define FX_TESSELLATION 0
#define FX_HAIR 1
#define FX_MSAA 2
#define FX_SSS 3
#define FX_SHADOWS 4
#define FX_IBL 5
#define FX_PLANAR 6
#define FX_BILLBOARD 7
#define FX_REFL_SHADOWS 8
#define FX_WET 9
#define FX_RAIN 10
#define FX_DOF 11
#define FX_TONEMAP 12
bool fx(int e) { return (frame.flags.x & (1u << uint(e))) != 0u; }

// material flags (rn_scene.h)
#define MAT_SKIN 1u
#define MAT_EMISSIVE 2u
#define MAT_WET 4u
#define MAT_AFTER_DOF 8u
#define MAT_EYE 16u
#define MAT_HAIR 32u
#define MAT_UNLIT 64u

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
