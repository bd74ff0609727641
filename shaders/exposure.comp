// exposure.comp — meters the frame for ev100=auto: the mean of log2 luminance over a 64x36
// grid of the HDR image (one workgroup, fixed reduction order, so it is deterministic), mapped to
// EV100 with the standard reflected-light calibration (K = 12.5) and to the exposure scale
// 1 / (1.2 * 2^EV100), aiming the mean at middle grey.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 256) in;
layout(set = 0, binding = 1) uniform sampler2D u_hdr;
layout(std430, set = 0, binding = 2) buffer Exposure { NC_GPU_MEMBERS(NC_GPU_EXPOSURE_FIELDS) } u_exp;
shared float partial[256];
void main() {
    uint t = gl_LocalInvocationID.x;
    float sum = 0.0;
    for (uint i = t; i < 64u * 36u; i += 256u) {
        vec2 uv = (vec2(i % 64u, i / 64u) + 0.5) / vec2(64.0, 36.0);
        vec3 c = textureLod(u_hdr, uv, 0.0).rgb;
        sum += log2(max(luminance(c), 1e-4));
    }
    partial[t] = sum;
    barrier();
    for (uint s = 128u; s > 0u; s >>= 1u) {
        if (t < s) partial[t] += partial[t + s];
        barrier();
    }
    if (t == 0u) {
        float avg = partial[0] / (64.0 * 36.0);
        float ev = clamp(avg + log2(100.0 / 12.5), -10.0, 20.0);
        u_exp.avg_log2_lum = avg;
        u_exp.ev100_auto = ev;
        u_exp.exposure_auto = 1.0 / (1.2 * exp2(ev));
    }
}
