// msaa.glsl — the edge heuristic of Samaritan's deferred MSAA: a pixel is an edge when its
// samples do not all see the same surface: some see sky and some geometry, they belong to
// different meshes (the G-buffer's surface id, which catches intersections such as eyelids on
// eyeballs that are closer than any sane depth threshold), their diffuse
// normals diverge by more than 11.5 degrees (creases, or normal-mapped relief finer than a pixel:
// at 25 degrees, the lips' and eyelids' creases were shaded once and differed from per-sample
// shading by up to 55/255), or their view depths
// differ by more than a plane through sample 0 with that sample's normal can spread across one
// pixel (a thin frame 5 cm in front of glass at 7 m is an edge; a tilted wall is not).
#ifndef NC_MSAA_GLSL
#define NC_MSAA_GLSL

// One sample s against sample 0 (z0, n0, id0; allowed: the depth spread a plane through sample
// 0 may show across the pixel).
bool msaa_sample_differs(float d0, float z0, float id0, vec3 n0, float allowed, float d, float id, vec2 nc) {
    if ((d > 0.0) != (d0 > 0.0)) return true;
    if (d0 <= 0.0) return false;
    return id != id0 || abs(linear_depth(d) - z0) > allowed || dot(oct_decode(nc), n0) < 0.98;
}

// d: the 4 samples' depths, id: their surface ids (G-buffer albedo alpha), nc01/nc23: their
// diffuse normals' octahedral codes (xy: sample 0 or 2, zw: sample 1 or 3).
bool msaa_edge_test(vec4 d, vec4 id, vec4 nc01, vec4 nc23) {
    vec3 n0 = oct_decode(nc01.xy);
    float z0 = linear_depth(d.x);
    // depth spread a plane through sample 0 may show across the pixel: one pixel's footprint at
    // this distance times the slope tan(theta) of the surface to the view axis (view depths
    // change with it; from the normal, and bump-mapped normals only make it more generous),
    // capped for grazing angles. The world normal against the camera axis, not the normal
    // through mat3(frame.view): lavapipe specialised the shader on the view matrix's values and
    // compiled it again on every frame (2 MB of heap and ~10 ms each time).
    float px_angle = 2.0 / (abs(frame.proj[1][1]) * frame.resolution.y);
    float c = max(abs(dot(n0, frame.cam_axis.xyz)), 1e-3);
    float slope = min(sqrt(max(1.0 - c * c, 0.0)) / c, 8.0);
    float allowed = 0.001 + z0 * (0.002 + px_angle * (0.75 * slope + 0.25));
    return msaa_sample_differs(d.x, z0, id.x, n0, allowed, d.y, id.y, nc01.zw) ||
           msaa_sample_differs(d.x, z0, id.x, n0, allowed, d.z, id.z, nc23.xy) ||
           msaa_sample_differs(d.x, z0, id.x, n0, allowed, d.w, id.w, nc23.zw);
}

bool msaa_is_edge(sampler2DMS depth, sampler2DMS normal, sampler2DMS albedo, ivec2 pix) {
    vec4 d = vec4(texelFetch(depth, pix, 0).r, texelFetch(depth, pix, 1).r, texelFetch(depth, pix, 2).r,
                  texelFetch(depth, pix, 3).r);
    vec4 id = vec4(texelFetch(albedo, pix, 0).a, texelFetch(albedo, pix, 1).a, texelFetch(albedo, pix, 2).a,
                   texelFetch(albedo, pix, 3).a);
    vec4 nc01 = vec4(texelFetch(normal, pix, 0).xy, texelFetch(normal, pix, 1).xy);
    vec4 nc23 = vec4(texelFetch(normal, pix, 2).xy, texelFetch(normal, pix, 3).xy);
    return msaa_edge_test(d, id, nc01, nc23);
}

#endif
