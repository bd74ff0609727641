// dof_scatter.vert — one point per 2x2 half-resolution block (per pixel in the naive bench
// mode); the geometry shader does the work.
#version 450
layout(location = 0) flat out int v_id;
void main() {
    v_id = gl_VertexIndex;
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
