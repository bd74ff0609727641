// dof_scatter.geom — DoF step 2b, the talk's scatter (dof_scatter_body.glsl): per 2x2 block,
// nothing, one merged quad or one quad per out-of-focus texel.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "dof_scatter_body.glsl"
