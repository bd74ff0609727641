// after_dof.frag — radiance of an after-DoF sprite, added onto the HDR colour after depth of
// field (pass_after_dof.c): the material's emissive radiance (cd/m^2 at the centre) times an
// analytic lens-glow profile, or times its emissive texture when it has one. Round sprites get
// a sharp core, a soft halo and a faint veil; sprites much wider than tall are horizontal
// streaks. Every profile reaches zero inside the quad, so no sprite edge ever shows.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "scene.glsl"
layout(location = 0) in vec2 v_p;
layout(location = 1) flat in vec2 v_ext;
layout(location = 2) flat in float v_vis;  // how much of the source the camera sees
layout(location = 0) out vec4 o_color;
layout(push_constant) uniform Push { uint material; } pc;

float glow(vec2 p) {
    float r2 = dot(p, p);
    if (r2 >= 1.0) return 0.0;
    float window = (1.0 - r2) * (1.0 - r2);
    // core ~5% of the radius, halo ~22%, veil over the whole disc
    return window * (exp(-r2 * 200.0) + 0.08 * exp(-r2 * 10.3) + 0.012);
}

float streak(vec2 p) {
    float x = abs(p.x), y = p.y;
    if (x >= 1.0 || abs(y) >= 1.0) return 0.0;
    float along = pow(1.0 - x, 3.0) * exp(-4.0 * x);
    float across = exp(-y * y * 9.0) * (1.0 - y * y);
    return 0.12 * along * across;
}

void main() {
    Material m = materials[pc.material];
    uint flags = uint(m.tex.w);
    vec3 e = (flags & NC_GPU_MAT_EMISSIVE) != 0u ? m.emissive.rgb : vec3(0.0);
    float k = v_ext.x > 4.0 * v_ext.y ? streak(v_p) : glow(v_p);
    vec3 c = e * k;
    if (m.tex.z >= 0) c = e * texture(tex_srgb, vec3(v_p * 0.5 + 0.5, float(m.tex.z))).rgb;
    // alpha 0: additive blending leaves the scene's alpha (coverage) as it is
    o_color = vec4(c * v_vis, 0.0);
}
