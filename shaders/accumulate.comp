// accumulate.comp — adds one jittered sub-frame into the RGBA32F accumulation image, weighted
// 1/N, in a fixed order (sequential sub-frames): the mean of N frames, deterministically.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = NC_GPU_ACCUM_GROUP, local_size_y = NC_GPU_ACCUM_GROUP) in;
layout(set = 0, binding = 1) uniform sampler2D u_hdr;
layout(rgba32f, set = 0, binding = 2) uniform image2D u_accum;
// a progressive step that stops after k of N sub-frames: the mean so far (accumulation x N/k)
layout(rgba32f, set = 0, binding = 3) uniform writeonly image2D u_mean;
layout(push_constant) uniform Push { vec4 mean; } pc; // x: N / k, 0 = no mean image
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= int(frame.resolution.x) || p.y >= int(frame.resolution.y)) return;
    vec4 c = texelFetch(u_hdr, p, 0) / frame.jitter.w;
    if (frame.jitter.z > 0.5) c += imageLoad(u_accum, p);
    imageStore(u_accum, p, c);
    if (pc.mean.x > 0.0) imageStore(u_mean, p, c * pc.mean.x);
}
