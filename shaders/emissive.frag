// emissive.frag — frame step 6, the first forward pass: emissive surfaces (lit windows, the neon
// sign, lamp glass, the calibration spheres) add their radiance onto the lit HDR target, on the
// samples where the G-buffer's depth shows them (the same vertex shader's depth, tested against
// it with a bias of a few units, pass_emissive.c), at the frame's sample count. Their lighting
// (lit windows reflect the lamps) came from the deferred passes through the G-buffer like every
// other surface's.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "scene.glsl"
layout(location = 3) in vec2 v_uv;
layout(location = 0) out vec4 o_color;  // added (ONE, ONE); alpha 0 keeps the target's
layout(push_constant) uniform Push { uint material; uint surface; } pc;

void main() {
    Material m = materials[pc.material];
    vec3 e = m.emissive.rgb;
    if (m.tex.z >= 0) {
        // derivatives of the interpolant itself, scaled afterwards (see gbuffer.frag)
        float s = m.emissive.a;
        e *= textureGrad(tex_srgb, vec3(v_uv * s, float(m.tex.z)), dFdx(v_uv) * s, dFdy(v_uv) * s).rgb;
    }
    o_color = vec4(e, 0.0);
}
