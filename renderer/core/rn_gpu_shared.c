/* rn_gpu_shared.c — compile-time proof that the C side's enums say what the shaders read:
 * every value shaders/gpu_shared.h gives the shaders (effect bits, debug views, material flags,
 * light types, limits) equals the C constant it stands for. Nothing here runs; a drift on
 * either side fails the build, naming the value. (The struct layouts are checked in
 * gpu_shared.h itself, against std140.) */
#include "gpu_shared.h"

#include "../../api/nc_params.h"
#include "../scene/rn_scene.h"

#define RN_SAME(gpu, c) _Static_assert((gpu) == (c), #gpu " != " #c);

/* effect bits: frame.flags.x, bit i = nc_effect i */
RN_SAME(NC_GPU_FX_TESSELLATION, NC_FX_TESSELLATION)
RN_SAME(NC_GPU_FX_HAIR, NC_FX_HAIR)
RN_SAME(NC_GPU_FX_MSAA, NC_FX_MSAA)
RN_SAME(NC_GPU_FX_SSS, NC_FX_SSS)
RN_SAME(NC_GPU_FX_SHADOWS, NC_FX_SHADOWS)
RN_SAME(NC_GPU_FX_IBL, NC_FX_IBL)
RN_SAME(NC_GPU_FX_PLANAR_REFLECTIONS, NC_FX_PLANAR_REFLECTIONS)
RN_SAME(NC_GPU_FX_BILLBOARD_REFLECTIONS, NC_FX_BILLBOARD_REFLECTIONS)
RN_SAME(NC_GPU_FX_REFLECTION_SHADOWS, NC_FX_REFLECTION_SHADOWS)
RN_SAME(NC_GPU_FX_WET, NC_FX_WET)
RN_SAME(NC_GPU_FX_RAIN, NC_FX_RAIN)
RN_SAME(NC_GPU_FX_DOF, NC_FX_DOF)
RN_SAME(NC_GPU_FX_TONEMAP, NC_FX_TONEMAP)
/* a new effect needs its bit in gpu_shared.h too */
RN_SAME(NC_GPU_FX_COUNT, NC_FX_COUNT)

/* debug views: frame.flags.y */
RN_SAME(NC_GPU_VIEW_FINAL, NC_VIEW_FINAL)
RN_SAME(NC_GPU_VIEW_ALBEDO, NC_VIEW_ALBEDO)
RN_SAME(NC_GPU_VIEW_NORMAL, NC_VIEW_NORMAL)
RN_SAME(NC_GPU_VIEW_DEPTH, NC_VIEW_DEPTH)
RN_SAME(NC_GPU_VIEW_EDGES, NC_VIEW_EDGES)
RN_SAME(NC_GPU_VIEW_SSS, NC_VIEW_SSS)
RN_SAME(NC_GPU_VIEW_COC, NC_VIEW_COC)
RN_SAME(NC_GPU_VIEW_SHADOW, NC_VIEW_SHADOW)
RN_SAME(NC_GPU_VIEW_REFLECTIONS, NC_VIEW_REFLECTIONS)
RN_SAME(NC_GPU_VIEW_DISTANCE_FIELD, NC_VIEW_DISTANCE_FIELD)
RN_SAME(NC_GPU_VIEW_REFLECTION_SHADOWS, NC_VIEW_REFLECTION_SHADOWS)
RN_SAME(NC_GPU_VIEW_COUNT, NC_VIEW_COUNT)

/* material flags: Material.tex.w = rn_material.flags */
RN_SAME(NC_GPU_MAT_SKIN, RN_MAT_SKIN)
RN_SAME(NC_GPU_MAT_EMISSIVE, RN_MAT_EMISSIVE)
RN_SAME(NC_GPU_MAT_WET, RN_MAT_WET)
RN_SAME(NC_GPU_MAT_AFTER_DOF, RN_MAT_AFTER_DOF)
RN_SAME(NC_GPU_MAT_EYE, RN_MAT_EYE)
RN_SAME(NC_GPU_MAT_HAIR, RN_MAT_HAIR)
RN_SAME(NC_GPU_MAT_UNLIT, RN_MAT_UNLIT)

/* light types: Light.dir_type.w (shaders split the two at their midpoint) */
RN_SAME(NC_GPU_LIGHT_SPOT, RN_LIGHT_SPOT)
RN_SAME(NC_GPU_LIGHT_POINT, RN_LIGHT_POINT)

/* no texture layer: the shaders test Material.tex.xyz >= 0 */
_Static_assert(RN_TEX_NONE < 0, "RN_TEX_NONE reads as 'no layer' in the shaders");
/* a shadow layer is one light's (Light.cone.z) */
_Static_assert(NC_GPU_MAX_SHADOWS <= NC_GPU_MAX_LIGHTS, "more shadow layers than lights");
/* the scene's probes fill the probe buffer (rn_scene.probe_pos, rn_gpu_probes.pos) */
RN_SAME(NC_GPU_MAX_PROBES, RN_MAX_PROBES)
