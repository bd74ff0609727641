// dyn_refl_mask.vert — the dynamic reflection shadow mask (pass_dyn_refl_shadow.c), as the
// Samaritan talk builds it: one quad per occluding texel of the image from the mirrored eye
// (dyn_refl_occluder.frag), its size computed from the stored depth: the farther the occluder is
// along the reflected ray from the ground, the wider (softer) the shadow it casts into the
// reflection (a fixed glossy spread, pc.k.x radians), never under one texel. Instance i is texel
// pc.rect.xy + (i % pc.rect.z, i / pc.rect.z) (the rectangle the dynamic objects project to);
// a texel with no occluder gives a degenerate quad.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(set = 0, binding = 1) uniform sampler2D u_occ;
layout(push_constant) uniform Push { ivec4 rect; vec4 k; } pc;
layout(location = 0) out vec2 v_q; // the quad's own coordinates, -1..1

void main() {
    const vec2 corners[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1),
                                    vec2(1, 1), vec2(-1, 1));
    int i = gl_InstanceIndex;
    ivec2 t = pc.rect.xy + ivec2(i % pc.rect.z, i / pc.rect.z);
    vec2 occ = texelFetch(u_occ, t, 0).rg;
    vec2 size = vec2(textureSize(u_occ, 0));
    vec2 c = (vec2(t) + 0.5) / size * 2.0 - 1.0;
    // the blur's radius at the occluder, as a share of the view's height at its distance
    float r = occ.x * pc.k.x * abs(frame.proj[1][1]) / max(occ.y, 1e-3);
    r = occ.x > 0.0 ? max(r, 2.0 / size.y) : 0.0;
    vec2 q = corners[gl_VertexIndex % 6];
    v_q = q;
    gl_Position = vec4(c + q * vec2(r * size.y / size.x, r), 0.0, 1.0);
}
