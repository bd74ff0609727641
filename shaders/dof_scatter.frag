// dof_scatter.frag — one bokeh quad's fragment: the aperture shape (generated texture with
// mips, so small quads stay energy-true) times the quad's light and coverage, added into its
// layer.
#version 450
layout(location = 0) in vec2 g_uv;
layout(location = 1) flat in vec4 g_weight;
layout(location = 0) out vec4 o_sum;
layout(set = 0, binding = 3) uniform sampler2D u_bokeh;
void main() {
    o_sum = g_weight * texture(u_bokeh, g_uv).r;
}
