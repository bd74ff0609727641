// light_cull_ms.comp — tiled light culling over every sample of the 4x depth buffer, and the
// frame's 1x depth (each pixel's nearest sample).
#version 450
#extension GL_GOOGLE_include_directive : require
#define MSAA 1
#include "light_cull_body.glsl"
