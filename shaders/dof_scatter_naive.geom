// dof_scatter_naive.geom — the naive reference of the DoF bench: one quad per full-resolution
// pixel (dof_scatter.geom with DOF_NAIVE).
#version 450
#extension GL_GOOGLE_include_directive : require
#define DOF_NAIVE 1
#include "dof_scatter_body.glsl"
