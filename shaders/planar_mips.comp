// planar_mips.comp — the planar reflection's mip chain (pass_planar.c), one dispatch per level
// into the persistent image's level views. Level 0 (pc.size.z == 0): the mirrored render as it
// is, the sky (seen through the mirror: the main view's ray at that texel, reflected) where
// nothing was hit, alpha the hit distance from the mirrored eye. Every further level: the one
// above downsampled by two with a 6x6 binomial-like blur (nine bilinear taps, weights 1-2-1 per
// axis over texel pairs), so level k is the reflection blurred over about 2^k texels, what a
// rougher or farther reflection reads (reflections.glsl).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "lighting.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 1) uniform sampler2D u_src;
layout(rgba16f, set = 0, binding = 2) uniform writeonly image2D u_dst;
layout(push_constant) uniform Push { ivec4 size; } pc; // dst w, h; z: level; w unused

// what the hit distance of a texel that sees the sky is (beyond anything in the scenes)
#define PLANAR_SKY_DIST 1000.0

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= pc.size.x || p.y >= pc.size.y) return;
    vec2 uv = (vec2(p) + 0.5) / vec2(pc.size.xy);
    vec4 c;
    if (pc.size.z == 0) {
        c = texelFetch(u_src, p, 0);
        if (!(c.a > 0.0)) {
            vec3 dir = normalize(world_from_depth(uv, 1e-7) - frame.cam_pos.xyz);
            c = vec4(sky_radiance(dir * vec3(1.0, -1.0, 1.0), true), PLANAR_SKY_DIST);
        }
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
