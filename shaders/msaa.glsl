// msaa.glsl — the edge heuristic of Samaritan's deferred MSAA: a pixel is an edge when its
// samples do not all see the same surface: some see sky and some geometry, they belong to
// different meshes (the G-buffer's surface id, which catches intersections such as eyelids on
// eyeballs that are closer than any sane depth threshold), their diffuse
// normals diverge (creases, or normal-mapped relief finer than a pixel), or their view depths
// differ by more than a plane through sample 0 with that sample's normal can spread across one
// pixel (a thin frame 5 cm in front of glass at 7 m is an edge; a tilted wall is not).
#ifndef NC_MSAA_GLSL
#define NC_MSAA_GLSL

bool msaa_is_edge(sampler2DMS depth, sampler2DMS normal, sampler2DMS albedo, ivec2 pix) {
    float d0 = texelFetch(depth, pix, 0).r;
    float id0 = texelFetch(albedo, pix, 0).a;
    vec3 n0 = oct_decode(texelFetch(normal, pix, 0).xy);
    float z0 = linear_depth(d0);
    // depth spread a plane through sample 0 may show across the pixel: one pixel's footprint at
    // this distance times the slope tan(theta) of the surface to the view ray (from the normal;
    // bump-mapped normals only make it more generous), capped for grazing angles
    float px_angle = 2.0 / (abs(frame.proj[1][1]) * frame.resolution.y);
    vec3 nv = mat3(frame.view) * n0;
    float slope = min(length(nv.xy) / max(abs(nv.z), 1e-3), 8.0);
    float allowed = 0.001 + z0 * (0.002 + px_angle * (0.75 * slope + 0.25));
    for (int s = 1; s < 4; s++) {
        float d = texelFetch(depth, pix, s).r;
        if ((d > 0.0) != (d0 > 0.0)) return true;
        if (d0 <= 0.0) continue;
        if (texelFetch(albedo, pix, s).a != id0) return true;
        float z = linear_depth(d);
        if (abs(z - z0) > allowed) return true;
        vec3 n = oct_decode(texelFetch(normal, pix, s).xy);
        if (dot(n, n0) < 0.9) return true;
    }
    return false;
}

#endif
