// light_cull.comp — tiled light culling over the single-sampled depth buffer.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "light_cull_body.glsl"
