// debug_view.frag — the `view=` debug outputs of the G-buffer stage: albedo, normal (world,
// n*0.5+0.5 of the diffuse normal), depth (log scale, near white), shadow (the illuminance-
// weighted share of the shadowed lamps' light that is not blocked).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "lighting.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(set = 0, binding = 1) uniform sampler2D g_albedo;
layout(set = 0, binding = 2) uniform sampler2D g_normal;
layout(set = 0, binding = 3) uniform sampler2D g_depth;
layout(set = 0, binding = 4) uniform sampler2DArrayShadow g_shadow;
void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    float d = texelFetch(g_depth, pix, 0).r;
    uint view = frame.flags.y;
    vec3 c = vec3(0.0);
    if (view == NC_GPU_VIEW_ALBEDO) {
        c = linear_to_srgb(albedo_decode(texelFetch(g_albedo, pix, 0).rgb));
    } else if (view == NC_GPU_VIEW_NORMAL) {
        c = d > 0.0 ? oct_decode(texelFetch(g_normal, pix, 0).xy) * 0.5 + 0.5 : vec3(0.0);
    } else if (view == NC_GPU_VIEW_DEPTH) {
        float z = linear_depth(d);
        c = vec3(d > 0.0 ? clamp(1.0 - log2(z / frame.near_far.x) / 16.0, 0.0, 1.0) : 0.0);
    } else if (view == NC_GPU_VIEW_SHADOW) {
        if (d > 0.0) {
            vec2 uv = (vec2(pix) + 0.5) * frame.resolution.zw;
            vec3 p = world_from_depth(uv, d);
            vec3 n = oct_decode(texelFetch(g_normal, pix, 0).xy);
            float lit = 0.0, total = 0.0;
            for (uint i = 0u; i < frame.flags.z; i++) {
                Light L = frame.lights[i];
                if (L.cone.z < 0.0) continue;
                vec3 l;
                float e = light_illuminance(L, p, l);
                if (e <= 0.0 || dot(n, l) <= 0.0) continue;
                int layer = int(L.cone.z);
                float sh = fx(NC_GPU_FX_SHADOWS)
                               ? shadow_factor(g_shadow, layer, L.shadow_mat, p, n, uvec2(pix))
                               : 1.0;
                float cone =
                    LIGHT_IS_SPOT(L) ? smoothstep(L.cone.x, L.cone.y, dot(-l, L.dir_type.xyz)) : 1.0;
                lit += sh * cone * e;
                total += cone * e;
            }
            // the share of the shadowed lamps' light that arrives: 1 fully lit, 0 in every
            // lamp's shadow (weighted by illuminance, so the key light's shadow shows even where
            // a weaker rim light still reaches)
            c = vec3(total > 0.0 ? lit / total : 1.0);
        }
    }
    o_color = vec4(c, 1.0);
}
