// planar.frag — forward shading of the mirrored scene into the planar reflection image
// (pass_planar.c), at half the frame's width and height. A simple model of what the deferred
// lighting does: every light of the frame (the tile light lists belong to the main view) with
// Lambert diffuse and the normalised Blinn-Phong specular on the geometric normal, the ambient
// fill, emissive surfaces' radiance; no shadows, normal maps or wet layer. Emissive surfaces
// brighter than PLANAR_FIXTURE_NITS are the lamps' own glass (rn_scene_street.c: 24000 cd/m^2,
// against 30..650 for windows and the neon sign): the lights' specular already reflects them
// (lighting_body.glsl), so the mirror leaves them out rather than count them twice; blurred into
// the rough levels they lit the whole road. Alpha: the distance from the mirrored eye to the
// surface, which the lighting uses as the reflection's hit distance (where nothing is hit,
// planar_sky.frag draws the sky).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "scene.glsl"
#include "lighting.glsl"
layout(location = 0) in vec3 v_pos;
layout(location = 1) in vec3 v_normal;
layout(location = 3) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(push_constant) uniform Push { uint material; uint surface; uint pad0, pad1; mat4 mirror_vp; } pc;

#define PLANAR_FIXTURE_NITS 5000.0

void main() {
    Material m = materials[pc.material];
    uint flags = uint(m.tex.w);
    float s = m.emissive.a;
    // derivatives of the interpolant itself, scaled afterwards (see gbuffer.frag)
    vec2 uv = v_uv * s, duv_dx = dFdx(v_uv) * s, duv_dy = dFdy(v_uv) * s;
    vec3 albedo = m.albedo.rgb;
    if (m.tex.x >= 0) albedo *= textureGrad(tex_srgb, vec3(uv, float(m.tex.x)), duv_dx, duv_dy).rgb;
    vec3 f0 = m.spec.rgb;
    float power = m.spec.a;
    if ((flags & NC_GPU_MAT_UNLIT) != 0u) { albedo = vec3(0.0); f0 = vec3(0.0); }
    vec3 eye = frame.cam_pos.xyz * vec3(1.0, -1.0, 1.0); // the mirrored eye
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(eye - v_pos);
    vec3 diffuse = vec3(0.0), specular = vec3(0.0);
    uint count = frame.flags.z;
    // the loop tests at the bottom (lighting_body.glsl says why); no light: one idle trip
    for (uint i = 0u;; i++) {
        Light L = frame.lights[min(i, uint(NC_GPU_MAX_LIGHTS - 1))];
        vec3 l;
        float e = i < count ? light_illuminance(L, v_pos, l) : 0.0;
        float ndl = max(dot(n, l), 0.0);
        vec3 E = L.color.rgb * e * ndl;
        diffuse += E;
        specular += E * spec_blinn(n, v, l, f0, power);
        if (i + 1u >= count) break;
    }
    vec3 amb = frame.ambient.rgb;
    if (fx(NC_GPU_FX_IBL))
        amb += mix(frame.sky_horizon.rgb * 0.6, frame.sky_zenith.rgb, clamp(n.y * 0.5 + 0.5, 0.0, 1.0));
    vec3 c = albedo / PI * diffuse + specular + albedo * amb;
    if ((flags & NC_GPU_MAT_EMISSIVE) != 0u) {
        vec3 em = m.emissive.rgb;
        if (m.tex.z >= 0) em *= textureGrad(tex_srgb, vec3(uv, float(m.tex.z)), duv_dx, duv_dy).rgb;
        if (max(em.r, max(em.g, em.b)) < PLANAR_FIXTURE_NITS) c += em;
    }
    o_color = vec4(c, max(length(v_pos - eye), 1e-3));
}
