// lighting.frag — deferred lighting of a single-sampled G-buffer (msaa off).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "lighting_body.glsl"
