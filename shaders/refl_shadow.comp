// refl_shadow.comp — static reflection shadows at half resolution over the 1x G-buffer.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "refl_shadow_body.glsl"
