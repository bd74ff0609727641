// msaa.glsl — the edge heuristic of Samaritan's deferred MSAA: a pixel is an edge when its
// samples do not all see the same surface: some see sky and some geometry, they belong to
// different meshes (the G-buffer's surface id, which catches intersections such as eyelids on
// eyeballs that are closer than any sane depth threshold), their diffuse
// normals diverge (creases, or normal-mapped relief finer than a pixel), or their view depths
// differ by more than a plane through sample 0 with that sample's normal can spread across one
// pixel (a thin frame 5 cm in front of glass at 7 m is an edge; a tilted wall is not).
#ifndef NC_MSAA_GLSL
#define NC_MSAA_GLSL

// d: the 4 samples' depths, id: their surface ids (G-buffer albedo alpha), nc: their diffuse
// normals' octahedral codes
bool msaa_edge_test(float d[4], float id[4], vec2 nc[4]) {
    float d0 = d[0];
    vec3 n0 = oct_decode(nc[0]);
    float z0 = linear_depth(d0);
    // depth spread a plane through sample 0 may show across the pixel: one pixel's footprint at
    // this distance times the slope tan(theta) of the surface to the view ray (from the normal;
    // bump-mapped normals only make it more generous), capped for grazing angles
    float px_angle = 2.0 / (abs(frame.proj[1][1]) * frame.resolution.y);
    vec3 nv = mat3(frame.view) * n0;
    float slope = min(length(nv.xy) / max(abs(nv.z), 1e-3), 8.0);
    float allowed = 0.001 + z0 * (0.002 + px_angle * (0.75 * slope + 0.25));
    bool edge = false;
    for (int s = 1; s < 4; s++) {
        if ((d[s] > 0.0) != (d0 > 0.0)) edge = true;
        if (d0 <= 0.0) continue;
        if (id[s] != id[0]) edge = true;
        if (abs(linear_depth(d[s]) - z0) > allowed) edge = true;
        if (dot(oct_decode(nc[s]), n0) < 0.9) edge = true;
    }
    return edge;
}

bool msaa_is_edge(sampler2DMS depth, sampler2DMS normal, sampler2DMS albedo, ivec2 pix) {
    float d[4], id[4];
    vec2 nc[4];
    for (int s = 0; s < 4; s++) {
        d[s] = texelFetch(depth, pix, s).r;
        id[s] = texelFetch(albedo, pix, s).a;
        nc[s] = texelFetch(normal, pix, s).xy;
    }
    return msaa_edge_test(d, id, nc);
}

#endif
