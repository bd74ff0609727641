// lighting_tiles.vert — MSAA lighting pass 2 draws one quad per 16x16 tile that holds edge
// pixels (bit 31 of the tile's mask, set by light_cull_ms.comp) instead of a full-screen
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
    uint tile = uint(gl_InstanceIndex);
    const vec2 corners[6] = vec2[](vec2(0, 0), vec2(1, 0), vec2(0, 1), vec2(1, 0), vec2(1, 1), vec2(0, 1));
    vec2 px = (vec2(tile % tiles_x, tile / tiles_x) + corners[gl_VertexIndex]) * 16.0;
    px = min(px, frame.resolution.xy);
    v_uv = px * frame.resolution.zw;
    bool edge = (tile_mask[tile] & 0x80000000u) != 0u;
    gl_Position = edge ? vec4(v_uv * 2.0 - 1.0, 0.0, 1.0) : vec4(2.0, 2.0, 0.0, 1.0);
}
