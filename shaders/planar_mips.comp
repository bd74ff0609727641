// planar_mips.comp — the planar reflection's mip chain (pass_planar.c), one dispatch per level
// into the persistent image's level views. Level 0 (pc.dst.z == 0): the mirrored render with its
// sky (planar.frag, planar_sky.frag) as it is, alpha the hit distance from the mirrored eye.
// Every further level: the one above downsampled by two with a 6x6 binomial-like blur (nine
// bilinear taps, weights 1-2-1 per axis over texel pairs), so level k is the reflection blurred
// over about 2^k texels, what a rougher or farther reflection reads (reflections.glsl).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 1) uniform sampler2D u_src;
layout(rgba16f, set = 0, binding = 2) uniform writeonly image2D u_dst;
layout(push_constant) uniform Push { ivec4 dst; } pc; // dst w, h; z: level; w unused

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= pc.dst.x || p.y >= pc.dst.y) return;
    vec2 uv = (vec2(p) + 0.5) / vec2(pc.dst.xy);
    vec4 c;
    if (pc.dst.z == 0) {
        c = texelFetch(u_src, p, 0);
    } else {
        vec2 texel = 1.0 / vec2(textureSize(u_src, 0));
        c = vec4(0.0);
        for (int j = -1; j <= 1; j++)
            for (int i = -1; i <= 1; i++) {
                float w = (i == 0 ? 2.0 : 1.0) * (j == 0 ? 2.0 : 1.0);
                c += w * textureLod(u_src, uv + vec2(i, j) * 2.0 * texel, 0.0);
            }
        c *= 1.0 / 16.0;
    }
    imageStore(u_dst, p, c);
}
