// scene.glsl — set 1: the scene's materials and texture arrays (bound once per frame).
#ifndef NC_SCENE_GLSL
#define NC_SCENE_GLSL

#include "gpu_shared.h"

// Material: gpu_shared.h (one definition with the C side, rn_gpu_material)
layout(std430, set = 1, binding = 0) readonly buffer Materials { Material materials[]; };
layout(set = 1, binding = 1) uniform sampler2DArray tex_srgb;
layout(set = 1, binding = 2) uniform sampler2DArray tex_linear;

#endif
