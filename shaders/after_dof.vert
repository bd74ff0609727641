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
layout(location = 2) flat out float v_vis;  // visible share of the source
layout(set = 0, binding = 1) uniform sampler2D u_depth;

// A lens flare is light scattered inside the lens: it shows over everything in the frame, but
// only as much as its source is visible. So no per-pixel depth test (that left a glowing ring
// around the bust when a lamp was behind the head); instead the sprite fades by the share of a
// 5x5 grid of depth taps around the source's projected centre that see at least as far as the
// source (minus the emitter's own size). A source outside the frame is not seen.
const float EMITTER_M = 0.35;
float source_visibility(vec3 centre) {
    vec4 clip = frame.view_proj * vec4(centre, 1.0);
    if (clip.w <= frame.near_far.x) return 0.0;
    vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
    float seen = 0.0;
    for (int y = -2; y <= 2; y++)
        for (int x = -2; x <= 2; x++) {
            vec2 t = uv + vec2(x, y) * 1.5 * frame.resolution.zw;
            if (any(lessThan(t, vec2(0.0))) || any(greaterThan(t, vec2(1.0)))) continue;
            float d = textureLod(u_depth, t, 0.0).r;
            seen += (d <= 0.0 || linear_depth(d) >= clip.w - EMITTER_M) ? 1.0 : 0.0;
        }
    return seen / 25.0;
}

// Sprites sit inside their emitter; drawn a little nearer the eye (kept from when the sprites
// were depth-tested per pixel: harmless, and it keeps their projected size stable).
const float PULL_M = 0.4;

void main() {
    vec3 to_eye = frame.cam_pos.xyz - a_pos;
    float d = length(to_eye);
    vec3 c = a_pos + to_eye * (min(PULL_M, 0.5 * d) / max(d, 1e-4));
    // world-space camera axes: the rows of the view rotation
    vec3 right = vec3(frame.view[0][0], frame.view[1][0], frame.view[2][0]);
    vec3 up = vec3(frame.view[0][1], frame.view[1][1], frame.view[2][1]);
    gl_Position = frame.view_proj * vec4(c + right * a_uv.x + up * a_uv.y, 1.0);
    v_vis = source_visibility(a_pos);
    v_p = sign(a_uv);
    v_ext = abs(a_uv);
}
