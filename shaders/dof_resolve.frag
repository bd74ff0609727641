// dof_resolve.frag — DoF step 3 at full resolution: reconstruct each layer (rgb / a, opacity
// min(a, 1)) from the half-resolution sums, then composite back to front: the background
// layer where the pixel itself is behind the focus range (falling back to the sharp pixel where
// few bokehs landed) or in front of it (its own light is in the foreground layer), the sharp
// pixel where it is in focus — so blurred background never covers a sharp object — and the
// foreground layer over everything, so foreground blur spills over sharp background. Where a layer has a < 1 the composite adds exactly the scattered light.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "dof.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(set = 0, binding = 1) uniform sampler2D u_hdr;
layout(set = 0, binding = 2) uniform sampler2D u_depth;
layout(set = 0, binding = 3) uniform sampler2D u_layers;  // fg | bg, side by side
// size.xy = one layer's texels, z = scale (gpu_shared.h)
layout(push_constant) uniform Push { NC_GPU_MEMBERS(NC_GPU_DOF_PUSH_FIELDS) } pc;

vec4 layer(vec2 t, int index) {
    vec2 n = vec2(pc.size.xy);
    t = clamp(t, vec2(0.5), n - 0.5);   // never filter across into the other layer
    return textureLod(u_layers, vec2((t.x + float(index) * n.x) / (2.0 * n.x), t.y / n.y), 0.0);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 sharp = texelFetch(u_hdr, p, 0).rgb;
    float coc = dof_coc_px(linear_depth(texelFetch(u_depth, p, 0).r));
    vec2 t = (vec2(p) + 0.5) / float(pc.size.z);
    vec4 f = layer(t, DOF_LAYER_FG);
    // Both non-sharp cases read the background layer here (one tap, not one per branch: a
    // software rasteriser runs both branches of an `if` for every pixel, masked).
    vec4 b = layer(t, DOF_LAYER_BG);
    vec3 c = sharp;
    if (coc >= DOF_IN_FOCUS_PX) {
        // this pixel's own light is in the layer: the layer's normalised colour, falling back
        // to the sharp pixel only where almost no bokeh landed (adding sharp * (1 - a) where
        // the coverage is a little under 1 would count the pixel's light twice)
        c = mix(sharp, b.rgb / max(b.a, 1e-6), smoothstep(0.0, 0.25, b.a));
    }
    // In front of the focus range the pixel's own light is all in the foreground layer; behind
    // it is what the background layer has here or, where the object itself hid it, on a ring as
    // wide as the object's own blur (for an object smaller than its CoC that is what shows
    // through); the sharp pixel only where neither has anything. The ring's four diagonal taps
    // are a loop, not an `if`: a loop stops once no pixel of the vector needs another trip, so
    // the many pixels that need none pay one idle trip, where an `if` would pay all four taps
    // for every pixel (the resolve's biggest cost). The taps sum in the order they always did.
    bool fg = coc <= -DOF_IN_FOCUS_PX;
    int ring = fg && b.a < 0.5 ? 4 : 0;
    float r = 0.5 * 0.70710678 * abs(coc) / float(pc.size.z);
    vec4 sum = vec4(0.0);
    for (int i = 0; i < ring; i++)
        sum += layer(t + r * vec2((i & 1) == 0 ? 1.0 : -1.0, i < 2 ? 1.0 : -1.0), DOF_LAYER_BG);
    if (ring > 0) b += sum;
    if (fg) c = b.a > 1e-3 ? b.rgb / b.a : sharp;
    float af = min(f.a, 1.0);
    c = c * (1.0 - af) + f.rgb * (af / max(f.a, 1e-6));
    o_color = vec4(c, 1.0);
}
