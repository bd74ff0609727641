// billboard_cull_ms.comp — billboard culling per light tile over every sample of the 4x G-buffer.
#version 450
#extension GL_GOOGLE_include_directive : require
#define MSAA 1
#include "billboard_cull_body.glsl"
