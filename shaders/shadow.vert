// shadow.vert — depth-only rendering of shadow casters into one shadow-map layer.
#version 450
layout(location = 0) in vec3 a_pos;
layout(push_constant) uniform Push { mat4 light_view_proj; } pc;
void main() { gl_Position = pc.light_view_proj * vec4(a_pos, 1.0); }
