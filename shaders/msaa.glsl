// msaa.glsl — the edge heuristic of Samaritan's deferred MSAA: a pixel is an edge when its
// samples do not all see the same surface: some see sky and some geometry, they belong to
// different meshes (the G-buffer's surface id, which catches intersections such as eyelids on
// eyeballs that are closer than any sane depth threshold), their normals diverge by more than
// 5.7 degrees or by more than the material's highlight can take (creases, curved silhouettes,
// normal-mapped relief finer than a pixel: pass 1 shades the samples' mean, and near a bright
// light's terminator or inside a highlight that differs from the mean of shading each one — at
// 11.5 degrees a lamp post's rim lit by the neon sign was 23/255 darker than the all-samples
// reference, and 14 closeup pixels in 230k beyond 16/255, now 1), or their view depths differ
// by more than a plane through sample 0 with that sample's normal can spread across one pixel
// (a thin frame 5 cm in front of glass at 7 m is an edge; a tilted wall is not).
#ifndef NC_MSAA_GLSL
#define NC_MSAA_GLSL

// One sample against sample 0 (z0, n0 its diffuse normal, id0; allowed: the depth spread a
// plane through sample 0 may show across the pixel; cos_n: how far the normals may diverge).
bool msaa_sample_differs(float d0, float z0, float id0, vec3 n0, float allowed, float cos_n, float d,
                         float id, vec4 nc) {
    if ((d > 0.0) != (d0 > 0.0)) return true;
    if (d0 <= 0.0) return false;
    return id != id0 || abs(linear_depth(d) - z0) > allowed || dot(oct_decode(nc.xy), n0) < cos_n;
}

// d: the 4 samples' depths, id: their surface ids (G-buffer albedo alpha), n0c..n3c: their
// normals' octahedral codes (xy diffuse, zw specular), power: sample 0's specular power.
bool msaa_edge_test(vec4 d, vec4 id, vec4 n0c, vec4 n1c, vec4 n2c, vec4 n3c, float power) {
    vec3 n0 = oct_decode(n0c.xy);
    float z0 = linear_depth(d.x);
    // depth spread a plane through sample 0 may show across the pixel: one pixel's footprint at
    // this distance times the slope tan(theta) of the surface to the view axis (view depths
    // change with it), capped for grazing angles. The slope is the steeper of the two normals':
    // a bump that tilts the diffuse normal toward the camera understates the surface's slope at
    // grazing angles (a wet pavement's cobbles flagged rows of false edges), and a wet
    // surface's specular normal is flattened toward the geometry's. The world normal against
    // the camera axis, not the normal through mat3(frame.view): lavapipe specialised the shader
    // on the view matrix's values and compiled it again on every frame (2 MB of heap and ~10 ms
    // each time).
    float px_angle = 2.0 / (abs(frame.proj[1][1]) * frame.resolution.y);
    vec3 axis = frame.cam_axis.xyz;
    float c = max(min(abs(dot(n0, axis)), abs(dot(oct_decode(n0c.zw), axis))), 1e-3);
    float slope = min(sqrt(max(1.0 - c * c, 0.0)) / c, 8.0);
    float allowed = 0.001 + z0 * (0.002 + px_angle * (0.75 * slope + 0.25));
    // Normals: 5.7 degrees, tighter for glossy materials: a specular lobe cos^p is about
    // 1/sqrt(p) radians wide, and normals spread over more than a fraction of it do not shade
    // as their mean does (1.6 degrees at the eyes' p = 2048). The specular normal is the diffuse
    // one or flattened toward the geometry's (water), so it spreads no more.
    float cos_n = max(0.995, cos(1.26 / sqrt(max(power, 1.0))));
    return msaa_sample_differs(d.x, z0, id.x, n0, allowed, cos_n, d.y, id.y, n1c) ||
           msaa_sample_differs(d.x, z0, id.x, n0, allowed, cos_n, d.z, id.z, n2c) ||
           msaa_sample_differs(d.x, z0, id.x, n0, allowed, cos_n, d.w, id.w, n3c);
}

// One 4x pixel of the G-buffer as the heuristic and lighting pass 1 read it: every sample's
// depth, albedo (its alpha the surface id) and normals, and sample 0's specular.
struct MsaaPixel {
    vec4 depth;
    vec4 a0, a1, a2, a3;
    vec4 n0, n1, n2, n3;
    vec4 spec0;
};

MsaaPixel msaa_fetch(sampler2DMS depth, sampler2DMS normal, sampler2DMS albedo, sampler2DMS spec,
                     ivec2 pix) {
    MsaaPixel p;
    p.depth = vec4(texelFetch(depth, pix, 0).r, texelFetch(depth, pix, 1).r,
                   texelFetch(depth, pix, 2).r, texelFetch(depth, pix, 3).r);
    p.a0 = texelFetch(albedo, pix, 0), p.a1 = texelFetch(albedo, pix, 1);
    p.a2 = texelFetch(albedo, pix, 2), p.a3 = texelFetch(albedo, pix, 3);
    p.n0 = texelFetch(normal, pix, 0), p.n1 = texelFetch(normal, pix, 1);
    p.n2 = texelFetch(normal, pix, 2), p.n3 = texelFetch(normal, pix, 3);
    p.spec0 = texelFetch(spec, pix, 0);
    return p;
}

bool msaa_pixel_is_edge(MsaaPixel p) {
    return msaa_edge_test(p.depth, vec4(p.a0.a, p.a1.a, p.a2.a, p.a3.a), p.n0, p.n1, p.n2, p.n3,
                          spec_power_decode(p.spec0.a));
}

#endif
