// edge_list.comp — compacts the MSAA edge pixels (stencil set by edges.frag) into a list for the
// per-sample lighting pass: its length, the VkDispatchIndirectCommand of that pass (one 64-wide
// group per 16 pixels, 4 samples each) and the pixels (x | y << 16). One atomic per subgroup;
// the order of the list varies between runs, the image does not (each pixel appears once and
// shades only its own samples). Built here, not by atomics in edges.frag: the fragment shader of
// a pixel may run more than once (llvmpipe appended pixels twice along the diagonal where it
// splits the full-screen triangle); a compute invocation is one pixel by construction.
#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
const uint DISPATCH_MAX = 65535u;
layout(set = 0, binding = 1) uniform usampler2DMS u_stencil;
layout(std430, set = 0, binding = 2) buffer EdgeList {
    uint count;
    uint groups_x, groups_y, groups_z;
    uint pixels[];
};
void main() {
    ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
    bool edge = all(lessThan(pix, ivec2(frame.resolution.xy))) && texelFetch(u_stencil, pix, 0).r != 0u;
    uvec4 ballot = subgroupBallot(edge);
    uint n = subgroupBallotBitCount(ballot);
    if (n == 0u) return;
    uint base = 0u;
    if (subgroupElect()) {
        base = atomicAdd(count, n);
        // this subgroup's entries [base, base + n) hold these multiples of 16: summed over all
        // subgroups that is ceil(count / 16)
        uint groups = (base + n + 15u) / 16u - (base + 15u) / 16u;
        // capped at the 65535 groups every device dispatches (more than 1,048,560 edge pixels
        // are shaded by the groups looping): each subgroup that lifts the sum past the cap
        // brings it back after its own add, so the last word is min(sum, cap)
        if (groups != 0u && atomicAdd(groups_x, groups) + groups > DISPATCH_MAX) atomicMin(groups_x, DISPATCH_MAX);
    }
    base = subgroupBroadcastFirst(base);
    if (edge) pixels[base + subgroupBallotExclusiveBitCount(ballot)] = uint(pix.x) | (uint(pix.y) << 16);
}
