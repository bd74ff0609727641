// tonemap.frag — physical exposure (EV100, or metered by exposure.comp) and the filmic curve
// (the ACES reference rendering + output transform as fitted by Stephen Hill), then sRGB with
// a deterministic triangular dither so dark night gradients don't band in 8 bits.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(set = 0, binding = 1) uniform sampler2D u_hdr;
layout(std430, set = 0, binding = 2) readonly buffer Exposure { NC_GPU_MEMBERS(NC_GPU_EXPOSURE_FIELDS) } u_exp;

const mat3 ACES_IN = mat3(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383, 0.04823, 0.01566, 0.83777);
const mat3 ACES_OUT = mat3(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276, -0.07367, -0.00605, 1.07602);
vec3 rrt_odt_fit(vec3 v) {
    vec3 a = v * (v + 0.0245786) - 0.000090537;
    vec3 b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return a / b;
}

void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    vec3 c = texelFetch(u_hdr, pix, 0).rgb;
    float exposure = frame.exposure.z > 0.5 ? u_exp.exposure_auto : frame.exposure.x;
    c *= exposure;
    if (fx(NC_GPU_FX_TONEMAP)) {
        c = ACES_OUT * rrt_odt_fit(ACES_IN * c);
    }
    c = clamp(c, 0.0, 1.0);
    vec3 s = linear_to_srgb(c);
    uint h = hash_u(uint(pix.x) * 1973u + uint(pix.y) * 9277u + frame.flags.w * 26699u);
    float dither = (float(h & 0xffffu) + float(h >> 16)) / 65535.0 - 1.0;
    s += dither / 255.0;
    o_color = vec4(clamp(s, 0.0, 1.0), 1.0);
}
