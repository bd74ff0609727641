// dyn_refl_mask.frag — one occluding texel's quad in the dynamic reflection shadow mask
// (dyn_refl_mask.vert): a smooth disc, alpha-blended over the others (1 - prod(1 - a): the
// share of the reflection that some occluder blocks).
#version 450
layout(location = 0) in vec2 v_q;
layout(location = 0) out vec4 o_mask;

void main() {
    float d2 = dot(v_q, v_q);
    if (d2 >= 1.0) discard;
    float a = (1.0 - d2) * (1.0 - d2);
    o_mask = vec4(1.0, 1.0, 1.0, a);
}
