// gbuffer.frag — writes the G-buffer: albedo + SSS mask, specular colour + power, the diffuse
// normal and the separate specular normal of the two-layer wet material. Emissive radiance is not
// here: emissive surfaces add it in a forward pass after lighting (emissive.frag), so the 4x
// G-buffer has one target less to write for every surface that has none. The wet model: a porous base darkens and gets glossier with wetness; standing water
// (the puddle mask in the normal texture's alpha, deepened where the height map is low) replaces
// the base's specular with a flat water layer (F0 0.02, very high power) while the diffuse
// normal keeps the surface's relief.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "scene.glsl"
layout(location = 0) in vec3 v_pos;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec4 v_tangent;
layout(location = 3) in vec2 v_uv;
layout(location = 0) out vec4 o_albedo;   // RGBA8: albedo_encode(albedo), a = surface id (6 bits) + wet and SSS bits
layout(location = 1) out vec4 o_spec;     // RGBA8: sqrt(F0), a = encoded power
layout(location = 2) out vec4 o_normal;   // RGBA16 SNORM: oct(diffuse N), oct(specular N)
layout(push_constant) uniform Push { uint material; uint surface; } pc;

void main() {
    Material m = materials[pc.material];
    uint flags = uint(m.tex.w);
    vec2 uv = v_uv * m.emissive.a;
    // Derivatives of the interpolant itself, scaled afterwards: helper invocations (the 2x2 quad
    // lanes outside the triangle) need not see the material buffer's values (llvmpipe's masked
    // loads give them zeros), so dFdx(uv) with the scale folded in was garbage along every
    // triangle edge (wrong mips: speckled skin, dotted diagonals on emissive quads). The lookups
    // below also sit in branches on material data, where implicit derivatives are undefined.
    float uv_scale = m.emissive.a;
    vec2 duv_dx = dFdx(v_uv) * uv_scale, duv_dy = dFdy(v_uv) * uv_scale;
    vec3 albedo = m.albedo.rgb;
    if (m.tex.x >= 0) albedo *= textureGrad(tex_srgb, vec3(uv, float(m.tex.x)), duv_dx, duv_dy).rgb;
    vec3 n_geo = normalize(v_normal);
    if (!gl_FrontFacing) n_geo = -n_geo;
    vec3 n = n_geo;
    float height = 0.5, puddle = 0.0;
    if (m.tex.y >= 0) {
        vec4 t = textureGrad(tex_linear, vec3(uv, float(m.tex.y)), duv_dx, duv_dy);
        vec2 nxy = t.rg * 2.0 - 1.0;
        vec3 nt = vec3(nxy, sqrt(max(1.0 - dot(nxy, nxy), 0.0)));
        vec3 T = normalize(v_tangent.xyz - n_geo * dot(n_geo, v_tangent.xyz));
        vec3 B = cross(n_geo, T) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
        n = normalize(T * nt.x + B * nt.y + n_geo * nt.z);
        height = t.b;
        puddle = t.a;
    }
    vec3 f0 = m.spec.rgb;
    float power = m.spec.a;
    vec3 n_spec = n;
    float water = 0.0;
    if ((flags & NC_GPU_MAT_WET) != 0u && fx(NC_GPU_FX_WET)) {
        float wet = clamp(m.albedo.a + puddle, 0.0, 1.0);
        // standing water where the puddle mask is set, thicker in low areas
        water = smoothstep(0.15, 0.6, puddle * (1.2 - height));
        // porous darkening (wet surfaces absorb more: multiple scattering in the water film)
        albedo *= mix(1.0, 0.35, wet);
        power = mix(power, max(power, 256.0), wet);
        f0 = mix(f0, max(f0, vec3(0.02)), wet);
        // water layer: flat surface, sharp highlight
        n_spec = normalize(mix(n, n_geo, max(water, 0.5 * wet)));
        power = mix(power, 3000.0, water);
        f0 = mix(f0, vec3(0.02), water);
        albedo *= mix(1.0, 0.6, water);
    }
    if ((flags & NC_GPU_MAT_UNLIT) != 0u) { albedo = vec3(0.0); f0 = vec3(0.0); }
    // alpha: which mesh this sample belongs to, so MSAA edge
    // detection also finds intersections closer than any depth threshold (eyelid over eyeball),
    // the wet bit (the lighting's lengthy point-light reflections) and the SSS bit for the skin
    // pass
    bool wet_surf = (flags & NC_GPU_MAT_WET) != 0u && fx(NC_GPU_FX_WET);
    uint id = (pc.surface % uint(NC_GPU_SURF_ID_MOD)) + 1u + (wet_surf ? uint(NC_GPU_SURF_WET) : 0u) +
              ((flags & NC_GPU_MAT_SKIN) != 0u ? uint(NC_GPU_SURF_SKIN) : 0u);
    o_albedo = vec4(albedo_encode(albedo), float(id) / 255.0);
    o_spec = vec4(sqrt(clamp(f0, 0.0, 1.0)), spec_power_encode(power));
    o_normal = vec4(oct_encode(n), oct_encode(n_spec));
}
