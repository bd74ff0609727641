// billboard_view.frag — the debug views of the reflection shadows (pass_billboards.c):
//   distance_field      a horizontal slice of the distance-field volume at the camera's height,
//                       seen from above (x to the right, z down, the volume's whole extent):
//                       grey = distance / 16 m outside the static scene, red = depth inside it
//   reflection_shadows  the half-resolution billboard reflections' shadow as the lighting
//                       upsamples them: grey = the visibility of the nearest billboard hit,
//                       dark blue where the reflected ray hits no billboard (or the surface is
//                       too rough to reflect them), black where there is no surface
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
#define BB_BUFFER_BINDING 3
#define BB_SDF_BINDING 4
#include "billboards.glsl"
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;
layout(set = 0, binding = 1) uniform sampler2D g_depth;
layout(set = 0, binding = 2) uniform sampler2D g_normal;
layout(set = 0, binding = 5) uniform usampler2D u_mask;

void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    vec3 c = vec3(0.0);
    if (frame.flags.y == NC_GPU_VIEW_DISTANCE_FIELD) {
        vec2 f = (vec2(pix) + 0.5) * frame.resolution.zw;
        vec3 ext = 1.0 / sdf_scale.xyz;
        vec3 p = vec3(sdf_lo.x + f.x * ext.x, frame.cam_pos.y, sdf_lo.z + f.y * ext.z);
        float d = sdf_at(p);
        c = d >= 0.0 ? vec3(clamp(d / 16.0, 0.0, 1.0)) : vec3(clamp(-d / 16.0, 0.0, 1.0), 0.0, 0.0);
    } else {
        float d = texelFetch(g_depth, pix, 0).r;
        if (d > 0.0) {
            vec3 n = oct_decode(texelFetch(g_normal, pix, 0).zw);
            float vis0;
            bb_refl_upsample(u_mask, pix, linear_depth(d), n, vis0);
            c = vis0 >= 0.0 ? vec3(vis0) : vec3(0.0, 0.0, 0.25);
        }
    }
    o_color = vec4(c, 1.0);
}
