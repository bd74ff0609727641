// dof_scatter.frag — one bokeh quad's fragment: the aperture shape (generated texture, read at
// the one level the geometry shader picked from the quad's texel spacing, out of the atlas of
// levels (pass_dof.c), so that the sum
// over the pixels a small quad covers stays the texture's integral, i.e. energy-true) times the
// quad's light and coverage, added into its layer.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "gpu_shared.h"
layout(location = 0) in vec2 g_uv;
layout(location = 1) flat in vec4 g_weight;
layout(location = 2) flat in vec3 g_level;  // the level's width and origin in the atlas
layout(location = 0) out vec4 o_sum;
layout(set = 0, binding = 3) uniform sampler2D u_bokeh;
void main() {
    // level texels to atlas uv: exact but for the offset's rounding (the sizes are powers of
    // two), far below the filter's 8-bit weights
    vec2 uv = (g_uv * g_level.x + g_level.yz) * (1.0 / float(NC_DOF_ATLAS));
    o_sum = g_weight * textureLod(u_bokeh, uv, 0.0).r;
}
