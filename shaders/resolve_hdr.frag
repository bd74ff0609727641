// resolve_hdr.frag — box resolve of the 4x HDR scene colour to 1x (what a hardware resolve does,
// done in a shader so it sits in the frame graph like any pass).
#version 450
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(set = 0, binding = 1) uniform sampler2DMS u_hdr;
void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    vec4 c = texelFetch(u_hdr, pix, 0) + texelFetch(u_hdr, pix, 1) + texelFetch(u_hdr, pix, 2) + texelFetch(u_hdr, pix, 3);
    o_color = c * 0.25;
}
