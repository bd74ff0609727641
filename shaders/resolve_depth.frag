// resolve_depth.frag — single-sampled depth from the 4x depth buffer for the passes that work at
// 1x (depth of field, after-DoF depth tests, readback): the nearest sample (reverse Z: the
// largest value), so a silhouette pixel belongs to the foreground object.
#version 450
layout(set = 0, binding = 1) uniform sampler2DMS g_depth;
void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    gl_FragDepth = max(max(texelFetch(g_depth, pix, 0).r, texelFetch(g_depth, pix, 1).r),
                       max(texelFetch(g_depth, pix, 2).r, texelFetch(g_depth, pix, 3).r));
}
