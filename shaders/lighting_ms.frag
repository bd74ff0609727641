// lighting_ms.frag — MSAA pass 1: shades once per pixel from sample 0, where the edge stencil is
// clear (all samples of the pixel see the same surface), writing every sample.
#version 450
#extension GL_GOOGLE_include_directive : require
#define MSAA 1
#include "lighting_body.glsl"
