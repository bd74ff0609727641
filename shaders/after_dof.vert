// after_dof.vert — frame step 11: camera-facing sprites of after-DoF materials (lens glows and
// streaks), drawn by pass_after_dof.c onto the HDR colour after depth of field. Every corner of
// a sprite is stored at its centre with the corner's offset in metres in uv (rn_scene_street.c
// flare_sprite); here the offset is laid along the camera's right and up axes, so the sprite is
// screen-aligned (a streak stays horizontal on screen).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;   // the shared rn_vertex stream; unused by sprites
layout(location = 2) in vec4 a_tangent;
layout(location = 3) in vec2 a_uv;
layout(location = 0) out vec2 v_p;          // -1..1 across the sprite
layout(location = 1) flat out vec2 v_ext;   // half extents (m)

// Sprites sit inside their emitter (a lamp head about 0.45 m across). Drawn this much nearer
// the eye, the emitter's own geometry cannot cut the glow along its faces in the depth test,
// while anything further in front (the bust, a facade) still hides it.
const float PULL_M = 0.4;

void main() {
    vec3 to_eye = frame.cam_pos.xyz - a_pos;
    float d = length(to_eye);
    vec3 c = a_pos + to_eye * (min(PULL_M, 0.5 * d) / max(d, 1e-4));
    // world-space camera axes: the rows of the view rotation
    vec3 right = vec3(frame.view[0][0], frame.view[1][0], frame.view[2][0]);
    vec3 up = vec3(frame.view[0][1], frame.view[1][1], frame.view[2][1]);
    gl_Position = frame.view_proj * vec4(c + right * a_uv.x + up * a_uv.y, 1.0);
    v_p = sign(a_uv);
    v_ext = abs(a_uv);
}
