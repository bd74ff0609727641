// gbuffer.vert — static world-space geometry into the G-buffer (Samaritan's fat layout), and the
// emissive forward pass.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_tangent;
layout(location = 3) in vec2 a_uv;
layout(location = 0) out vec3 v_pos;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec4 v_tangent;
layout(location = 3) out vec2 v_uv;
void main() {
    v_pos = a_pos;
    v_normal = a_normal;
    v_tangent = a_tangent;
    v_uv = a_uv;
    // precise (no contraction into fused multiply-adds, which compilers choose per pipeline): the
    // emissive forward pass draws emissive meshes again and tests them against this depth
    precise vec4 clip = frame.view_proj * vec4(a_pos, 1.0);
    // sub-pixel jitter for accumulate=N (in clip space, so it is exact for any depth)
    clip.xy += frame.jitter.xy * 2.0 * frame.resolution.zw * clip.w;
    gl_Position = clip;
}
