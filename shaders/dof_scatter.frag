// dof_scatter.frag — one bokeh quad's fragment: the aperture shape (generated texture, read at
// the one mip level the geometry shader picked from the quad's texel spacing, so that the sum
// over the pixels a small quad covers stays the texture's integral, i.e. energy-true) times the
// quad's light and coverage, added into its layer.
#version 450
layout(location = 0) in vec2 g_uv;
layout(location = 1) flat in vec4 g_weight;
layout(location = 2) flat in float g_lod;
layout(location = 0) out vec4 o_sum;
layout(set = 0, binding = 3) uniform sampler2D u_bokeh;
void main() {
    o_sum = g_weight * textureLod(u_bokeh, g_uv, g_lod).r;
}
