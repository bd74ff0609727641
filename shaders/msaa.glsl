// msaa.glsl — the edge heuristic of Samaritan's deferred MSAA: a pixel is an edge when its
// samples do not all see the same surface: some see sky and some geometry, or their view depths
// differ by more than 2% + 2 cm (loose enough that a plane seen at a grazing angle, whose
// samples span some depth, stays interior), or their diffuse normals diverge (creases).
#ifndef NC_MSAA_GLSL
#define NC_MSAA_GLSL

bool msaa_is_edge(sampler2DMS depth, sampler2DMS normal, ivec2 pix) {
    float d0 = texelFetch(depth, pix, 0).r;
    vec3 n0 = oct_decode(texelFetch(normal, pix, 0).xy);
    float z0 = linear_depth(d0);
    for (int s = 1; s < 4; s++) {
        float d = texelFetch(depth, pix, s).r;
        if ((d > 0.0) != (d0 > 0.0)) return true;
        if (d0 <= 0.0) continue;
        float z = linear_depth(d);
        if (abs(z - z0) > 0.02 * z0 + 0.02) return true;
        vec3 n = oct_decode(texelFetch(normal, pix, s).xy);
        if (dot(n, n0) < 0.9) return true;
    }
    return false;
}

#endif
