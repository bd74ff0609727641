// edge_list.comp — compacts the MSAA edge pixels (those lighting pass 1 discarded, so their
// stencil is still clear) into a list for the per-sample lighting pass: its length, the
// VkDispatchIndirectCommand of that pass (one 64-wide group per 16 pixels, 4 samples each) and
// the pixels (x | y << 16). One atomic per subgroup;
// the order of the list varies between runs, the image does not (each pixel appears once and
// shades only its own samples). Built here, not by atomics in pass 1: the fragment shader of
// a pixel may run more than once (llvmpipe appended pixels twice along the diagonal where it
// splits the full-screen triangle); a compute invocation is one pixel by construction.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
layout(local_size_x = NC_EDGE_LIST_GROUP, local_size_y = NC_EDGE_LIST_GROUP) in;
// a dispatch covers at most 65535 groups of 16 pixels: the list is split into windows of that
// many pixels, each with its own dispatch (layout in gpu_shared.h)
const uint WINDOW = uint(NC_EDGE_WINDOW_GROUPS) * uint(NC_EDGE_GROUP_PIXELS);
layout(set = 0, binding = 1) uniform usampler2DMS u_stencil;
layout(std430, set = 0, binding = 2) buffer EdgeList {
    NC_GPU_MEMBERS(NC_GPU_EDGE_LIST_FIELDS) // count, pads, dispatch[NC_EDGE_WINDOWS]
    uint pixels[];
};
void main() {
    // NC_EDGE_LIST_ROW (sixteen) pixels in a row per invocation: a sixteenth of the invocations,
    // each subgroup's atomic covering 128 pixels
    ivec2 pix0 = ivec2(gl_GlobalInvocationID.x * uint(NC_EDGE_LIST_ROW), gl_GlobalInvocationID.y);
    bool in_y = pix0.y < int(frame.resolution.y);
    uint edges = 0u, local = 0u; // bit i: pixel pix0 + (i, 0) is an edge
    for (int i = 0; i < NC_EDGE_LIST_ROW; i++) {
        ivec2 pix = pix0 + ivec2(i, 0);
        if (in_y && pix.x < int(frame.resolution.x) && texelFetch(u_stencil, pix, 0).r == 0u) {
            edges |= 1u << uint(i);
            local++;
        }
    }
    uint n = subgroupAdd(local);
    if (n == 0u) return;
    uint base = 0u;
    if (subgroupElect()) {
        base = atomicAdd(count, n);
        // this subgroup's entries [base, base + n) hold, in each window they touch, these
        // multiples of NC_EDGE_GROUP_PIXELS (from the window's start): summed over all
        // subgroups, each window's dispatch is ceil(its pixels / NC_EDGE_GROUP_PIXELS) groups
        for (uint w = base / WINDOW; w <= (base + n - 1u) / WINDOW && w < uint(NC_EDGE_WINDOWS); w++) {
            uint lo = max(base, w * WINDOW) - w * WINDOW, hi = min(base + n, (w + 1u) * WINDOW) - w * WINDOW;
            const uint P = uint(NC_EDGE_GROUP_PIXELS);
            uint groups = (hi + P - 1u) / P - (lo + P - 1u) / P;
            if (groups != 0u) atomicAdd(dispatch[w].x, groups);
        }
    }
    uint k = subgroupBroadcastFirst(base) + subgroupExclusiveAdd(local);
    for (int i = 0; i < NC_EDGE_LIST_ROW; i++)
        if ((edges & (1u << uint(i))) != 0u) pixels[k++] = uint(pix0.x + i) | (uint(pix0.y) << 16);
}
