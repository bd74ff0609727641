// refl_shadow_ms.comp — static reflection shadows at half resolution over the 4x G-buffer (sample 0).
#version 450
#extension GL_GOOGLE_include_directive : require
#define MSAA 1
#include "refl_shadow_body.glsl"
