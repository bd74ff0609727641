// lighting_tiles.vert — MSAA lighting pass 2 draws one quad per 8x8 block that holds edge
// pixels (bits 28..31 of its 16x16 tile's mask, set by light_cull_ms.comp) instead of a full-screen
// triangle: a software rasteriser pays for per-sample shading over every pixel it rasterises,
// edge or not, so only edge tiles are rasterised and the stencil picks the edge pixels in them.
// Tiles without edges collapse to a degenerate quad outside the viewport.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(std430, set = 0, binding = 6) readonly buffer Tiles { uint tile_mask[]; };
layout(location = 0) out vec2 v_uv;
void main() {
    uint tiles_x = (uint(frame.resolution.x) + 15u) / 16u;
    uint blocks_x = (uint(frame.resolution.x) + 7u) / 8u;
    uint block = uint(gl_InstanceIndex);
    uvec2 b = uvec2(block % blocks_x, block / blocks_x);
    const vec2 corners[6] = vec2[](vec2(0, 0), vec2(1, 0), vec2(0, 1), vec2(1, 0), vec2(1, 1), vec2(0, 1));
    vec2 px = (vec2(b) + corners[gl_VertexIndex]) * 8.0;
    px = min(px, frame.resolution.xy);
    v_uv = px * frame.resolution.zw;
    uint mask = tile_mask[(b.y / 2u) * tiles_x + b.x / 2u];
    bool edge = (mask & (1u << (28u + (b.x & 1u) + 2u * (b.y & 1u)))) != 0u;
    gl_Position = edge ? vec4(v_uv * 2.0 - 1.0, 0.0, 1.0) : vec4(2.0, 2.0, 0.0, 1.0);
}
