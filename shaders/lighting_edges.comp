// lighting_edges.comp — MSAA lighting pass 2: every sample of every edge pixel, one invocation
// per sample over the list of the pixels pass 1 discarded (Lauritzen 2010's compacted per-sample
// shading), each storing its sample's lighting into that sample of the 4x HDR target. A
// stencil-masked sample-rate draw would do the same work on a GPU; a software rasteriser pays
// for per-sample shading over every pixel it rasterises, edge or not, and for every primitive,
// so a pixel list shaded 4 samples to a lane quad keeps the SIMD lanes full. Samples sit at the
// standard 4x locations.
#version 450
#extension GL_GOOGLE_include_directive : require
#define MSAA 1
#define LIGHTING_COMPUTE 1
#include "gpu_shared.h"
// a group: NC_EDGE_GROUP_PIXELS pixels of the list, 4 samples each (the dispatch edge_list.comp
// counts)
layout(local_size_x = NC_EDGE_GROUP_PIXELS * 4) in;
#include "lighting_body.glsl"
layout(std430, set = 0, binding = 8) readonly buffer EdgeList {
    NC_GPU_MEMBERS(NC_GPU_EDGE_LIST_FIELDS) // count, pads, dispatch[]: gpu_shared.h
    uint pixels[];           // x | y << 16
};
layout(set = 0, binding = 9, rgba16f) uniform image2DMS u_hdr;
layout(push_constant) uniform Push { uint first; } pc;  // this dispatch's window: its first pixel

const vec2 SAMPLE_POS[4] = vec2[](vec2(0.375, 0.125), vec2(0.875, 0.375), vec2(0.125, 0.625), vec2(0.625, 0.875));

void main() {
    uint lane = gl_GlobalInvocationID.x, k = pc.first + (lane >> 2);
    if (k >= count) return;
    int sample_index = int(lane & 3u);
    {
        uint n = subgroupAdd(1u);
        if (subgroupElect()) atomicAdd(invocations[1], n);
    }
    uint packed = pixels[k];
    ivec2 pix = ivec2(int(packed & 0xffffu), int(packed >> 16));
    vec2 uv = (vec2(pix) + SAMPLE_POS[sample_index]) * frame.resolution.zw;
    vec4 gn = GB(g_normal);
    vec4 ga = GB(g_albedo);
    vec3 c = shade_gbuffer(pix, uv, GB(g_depth).r, albedo_decode(ga.rgb), GB(g_spec), oct_decode(gn.xy),
                           oct_decode(gn.zw), ga.a);
    imageStore(u_hdr, pix, sample_index, vec4(c, 1.0));
}
