// dof_coc_view.frag — `view=coc`: red = foreground CoC, blue = background CoC (the full-res
// signed thin-lens diameter, 64 px = full scale; black = in focus), green = what the scatter
// does with the pixel's half-resolution texel: 0 nothing, 128 part of a merged 1-quad block,
// 255 its own quad (the talk's green/red 1-or-4 picture, read from the same decision the
// geometry shader reads).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "dof.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(set = 0, binding = 1) uniform sampler2D u_depth;
layout(set = 0, binding = 2) uniform sampler2D u_colour;
layout(set = 0, binding = 3) uniform sampler2D u_cocz;
layout(set = 0, binding = 4) uniform sampler2D u_block;
// size.xy = half-res texels, z = scale, w = 0 dof off / 1 heuristic / 2 naive (gpu_shared.h)
layout(push_constant) uniform Push { NC_GPU_MEMBERS(NC_GPU_DOF_PUSH_FIELDS) } pc;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    float coc = dof_coc_px(linear_depth(texelFetch(u_depth, p, 0).r));
    float mag = clamp(abs(coc) / 64.0, 0.0, 1.0);
    bool focus = abs(coc) < DOF_IN_FOCUS_PX;
    float g = 0.0;
    if (pc.size.w == 2) {
        g = 1.0;
    } else if (pc.size.w == 1) {
        ivec2 hp = p / pc.size.z;
        int mode = int(texelFetch(u_block, hp / 2, 0).x + 0.5);
        bool own = all(lessThan(hp, pc.size.xy)) && dof_texel(u_colour, u_cocz, hp).layer != DOF_LAYER_NONE;
        g = mode == DOF_MODE_ONE ? 128.0 / 255.0 : mode == DOF_MODE_FOUR && own ? 1.0 : 0.0;
    }
    o_color = vec4(!focus && coc < 0.0 ? mag : 0.0, g, !focus && coc > 0.0 ? mag : 0.0, 1.0);
}
