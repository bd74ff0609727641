// lighting.glsl — light evaluation shared by the deferred lighting pass and the shadow debug
// view: spot/point attenuation, filtered shadow lookups, the normalised Blinn-Phong specular,
// and the night sky that doubles as the image-based environment.
#ifndef NC_LIGHTING_GLSL
#define NC_LIGHTING_GLSL

// 3x3 tent-filtered PCF from four hardware-compare bilinear taps (each tap already filters a
// 2x2 texel footprint): smooth, deterministic, and cheap enough for five shadowed lamps per pixel
// on a software rasteriser (called once per shadowed light of the tile, before the light loop).
// The normal offset scales with the texel footprint at this distance.
float shadow_factor(sampler2DArrayShadow smap, int layer, mat4 m, vec3 p, vec3 n, uvec2 pix) {
    vec4 c0 = m * vec4(p, 1.0);
    float texel = 1.0 / float(textureSize(smap, 0).x);
    float footprint = max(c0.w, 0.05) * texel * 2.0;
    vec4 c = m * vec4(p + n * footprint * 1.5, 1.0);
    if (c.w <= 0.0) return 1.0;
    vec3 s = c.xyz / c.w;
    vec2 uv = s.xy * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || s.z >= 1.0) return 1.0;
    float ref = s.z - frame.near_far.y;
    float sum = texture(smap, vec4(uv + vec2(-0.5, -0.5) * texel, float(layer), ref));
    sum += texture(smap, vec4(uv + vec2(0.5, -0.5) * texel, float(layer), ref));
    sum += texture(smap, vec4(uv + vec2(-0.5, 0.5) * texel, float(layer), ref));
    sum += texture(smap, vec4(uv + vec2(0.5, 0.5) * texel, float(layer), ref));
    return sum * 0.25;
}

// Smooth window so lights end at their range without a visible edge.
float distance_window(float d, float range) {
    float x = d / range;
    float w = clamp(1.0 - x * x * x * x, 0.0, 1.0);
    return w * w;
}

// Illuminance (lux) arriving from light i at p along unit l, before shadows, faded out at the
// light's range; e_reach: the same faded out only at its reach (cone.w: the range, or with wet
// on NC_GPU_WET_REACH times it), which the wet surfaces' reflections of the light use ("distance
// attenuated but not distance bound").
float light_illuminance2(Light L, vec3 p, out vec3 l, out float e_reach) {
    vec3 d = L.pos_radius.xyz - p;
    float dist2 = dot(d, d);
    float dist = sqrt(dist2);
    l = d / max(dist, 1e-4);
    float r = L.pos_radius.w;
    float e = 1.0 / max(dist2 + r * r, 1e-4);
    if (LIGHT_IS_SPOT(L)) {
        float cd = dot(-l, L.dir_type.xyz);
        e *= smoothstep(L.cone.x, L.cone.y, cd);
    }
    e_reach = e * distance_window(dist, L.cone.w);
    return e * distance_window(dist, L.color.w);
}

float light_illuminance(Light L, vec3 p, out vec3 l) {
    float e_reach;
    return light_illuminance2(L, p, l, e_reach);
}

// Normalised Blinn-Phong (energy preserving: (n+8)/(8 pi)) with Schlick Fresnel.
vec3 spec_blinn(vec3 n, vec3 v, vec3 l, vec3 f0, float power) {
    vec3 h = normalize(v + l);
    float nh = max(dot(n, h), 0.0);
    float vh = max(dot(v, h), 0.0);
    vec3 F = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
    return F * ((power + 8.0) / (8.0 * PI)) * pow(nh, power);
}

// The wet street's point-light specular, the talk's "more lengthy" type: the normalised
// Blinn-Phong lobe stretched by `stretch` along the direction toward the viewer in the surface's
// plane, so a lamp's highlight on wet asphalt or water becomes a streak running toward the
// camera. An anisotropic lobe nh^(px ht^2 + py hb^2)/(1 - nh^2) (Ashikhmin-Shirley's form) with
// py = power across the streak and px = power / stretch^2 along it; for large exponents its
// integral is 2 pi / sqrt(px py), so scaling the isotropic normalisation (power + 8) / (8 pi) by
// 1 / stretch keeps the reflected energy of every stretch (render.wet measures it). The stretch
// is capped so px stays >= 32, where that approximation holds (within 2%). stretch 1 is
// spec_blinn exactly.
vec3 spec_lengthy(vec3 n, vec3 v, vec3 l, vec3 f0, float power, float stretch) {
    vec3 h = normalize(v + l);
    float nh = max(dot(n, h), 0.0);
    float vh = max(dot(v, h), 0.0);
    vec3 F = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
    // the streak's axis: the view direction in the tangent plane (none looking straight down)
    vec3 tv = v - n * dot(n, v);
    float tl2 = dot(tv, tv);
    float s = tl2 > 1e-8 ? clamp(stretch, 1.0, max(sqrt(power / 32.0), 1.0)) : 1.0;
    float ht = tl2 > 1e-8 ? dot(h, tv) * inversesqrt(tl2) : 0.0;
    float sin2 = max(1.0 - nh * nh, 1e-8);
    float e = power * (1.0 - (1.0 - 1.0 / (s * s)) * min(ht * ht / sin2, 1.0));
    return F * ((power + 8.0) / (8.0 * PI * s)) * pow(nh, e);
}

// Overcast night sky lit from below by the city: horizon glow, darker zenith, slow clouds.
float vnoise(vec2 p) {
    vec2 i = floor(p), f = fract(p);
    f = f * f * (3.0 - 2.0 * f);
    uvec2 u = uvec2(ivec2(i) + 4096);
    float a = hash_f(u.x * 73856093u ^ u.y * 19349663u);
    float b = hash_f((u.x + 1u) * 73856093u ^ u.y * 19349663u);
    float c = hash_f(u.x * 73856093u ^ (u.y + 1u) * 19349663u);
    float d = hash_f((u.x + 1u) * 73856093u ^ (u.y + 1u) * 19349663u);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}
vec3 sky_radiance(vec3 dir, bool clouds) {
    float up = clamp(dir.y, -1.0, 1.0);
    float t = pow(clamp(up, 0.0, 1.0), 0.45);
    vec3 c = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, t);
    if (up > 0.0 && clouds) {
        vec2 q = dir.xz / (up + 0.15) * 1.5 + vec2(frame.cam_pos.w * 0.01, 0.0);
        float cl = vnoise(q) * 0.6 + vnoise(q * 2.7) * 0.3 + vnoise(q * 7.1) * 0.1;
        c *= mix(0.7, 1.35, smoothstep(0.35, 0.75, cl));
    } else if (up <= 0.0) {
        c = frame.sky_horizon.rgb * 0.5;
    }
    return c;
}

#endif
