// billboard_cull.comp — billboard culling per light tile over the 1x G-buffer.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "billboard_cull_body.glsl"
