// planar.vert — the scene's meshes seen in the ground plane (pass_planar.c): each vertex through
// the mirrored camera (the frame's view-projection times the reflection y -> -y, in the push
// constants), with a clip plane at the ground so nothing below it (nothing that the mirror could
// not show) reaches the reflection image.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_tangent;
layout(location = 3) in vec2 a_uv;
layout(location = 0) out vec3 v_pos;
layout(location = 1) out vec3 v_normal;
layout(location = 3) out vec2 v_uv;
layout(push_constant) uniform Push { uint material; uint surface; uint pad0, pad1; mat4 mirror_vp; } pc;
out gl_PerVertex {
    vec4 gl_Position;
    float gl_ClipDistance[1];
};
void main() {
    v_pos = a_pos;
    v_normal = a_normal;
    v_uv = a_uv;
    gl_Position = pc.mirror_vp * vec4(a_pos, 1.0);
    // the ground plane is y = 0 (rn_scene_street.c): keep what lies above it
    gl_ClipDistance[0] = a_pos.y;
}
