/* gpu_shared.h — everything the CPU and the shaders share, defined once: every shader includes
 * it (GLSL, through common.glsl) and so does the renderer (C). Constants are plain integer
 * #defines (valid in both languages). Structs (the frame uniform block and its lights, the
 * material record of the scene SSBO, the exposure buffer, the edge list's head, the DoF push
 * constants) are written once, as lists of (type, name) members that each language expands into
 * its own declaration: C gets float[4] where GLSL gets vec4. Checked three ways:
 * below, _Static_asserts prove every C member sits where std140 / std430 puts it; the C side's
 * enums (NC_FX_*, NC_VIEW_*, RN_MAT_*, RN_LIGHT_*) are asserted equal to these values in
 * renderer/core/rn_gpu_shared.c; and unit.gpu_shared compares the C offsets with glslang's own
 * (the Offset decorations of the compiled SPIR-V). */
#ifndef NC_GPU_SHARED_H
#define NC_GPU_SHARED_H

/* ---- limits ---- */

/* Lights in the frame block; a tile's light mask is one uint (light_cull.comp): the kept lights
 * in the low NC_GPU_MAX_LIGHTS bits, those of them that cast a shadow in the high ones. */
#define NC_GPU_MAX_LIGHTS 16
/* Shadow-map layers; a light's layer is its cone.z, NC_GPU_SHADOW_NONE for none. */
#define NC_GPU_MAX_SHADOWS 8
#define NC_GPU_SHADOW_NONE (-1)
/* The wet street's point-light reflections (lighting.glsl spec_lengthy): a light's reflection
 * in wet surfaces is attenuated by distance but not cut at its range; it fades out only at
 * NC_GPU_WET_REACH times the range (a light's `reach`, cone.w, which the tile culling uses with
 * wet on). The highlight is stretched toward the viewer by the frame's stretch (near_far.z). */
#define NC_GPU_WET_REACH 3.0
#define NC_GPU_WET_STRETCH 4.0
/* The G-buffer albedo's alpha (8 bits): 1 + the mesh's index mod NC_GPU_SURF_ID_MOD (the MSAA
 * edge test compares it), + NC_GPU_SURF_WET on wet materials with wet on, + NC_GPU_SURF_SKIN on
 * skin (the SSS pass); 0 where nothing was drawn. */
#define NC_GPU_SURF_ID_MOD 63
#define NC_GPU_SURF_WET 64
#define NC_GPU_SURF_SKIN 128

/* ---- frame.flags.x: effect bits (bit i = nc_effect i, api/nc_params.h) ---- */

#define NC_GPU_FX_TESSELLATION 0
#define NC_GPU_FX_HAIR 1
#define NC_GPU_FX_MSAA 2
#define NC_GPU_FX_SSS 3
#define NC_GPU_FX_SHADOWS 4
#define NC_GPU_FX_IBL 5
#define NC_GPU_FX_PLANAR_REFLECTIONS 6
#define NC_GPU_FX_BILLBOARD_REFLECTIONS 7
#define NC_GPU_FX_REFLECTION_SHADOWS 8
#define NC_GPU_FX_WET 9
#define NC_GPU_FX_RAIN 10
#define NC_GPU_FX_DOF 11
#define NC_GPU_FX_TONEMAP 12
#define NC_GPU_FX_COUNT 13

/* ---- frame.flags.y: the debug view (nc_view, api/nc_params.h) ---- */

#define NC_GPU_VIEW_FINAL 0u
#define NC_GPU_VIEW_ALBEDO 1u
#define NC_GPU_VIEW_NORMAL 2u
#define NC_GPU_VIEW_DEPTH 3u
#define NC_GPU_VIEW_EDGES 4u
#define NC_GPU_VIEW_SSS 5u
#define NC_GPU_VIEW_COC 6u
#define NC_GPU_VIEW_SHADOW 7u
#define NC_GPU_VIEW_REFLECTIONS 8u
#define NC_GPU_VIEW_DISTANCE_FIELD 9u
#define NC_GPU_VIEW_REFLECTION_SHADOWS 10u
#define NC_GPU_VIEW_COUNT 11u

/* ---- Material.tex.w: material flags (RN_MAT_*, renderer/scene/rn_scene.h) ---- */

#define NC_GPU_MAT_SKIN 1u
#define NC_GPU_MAT_EMISSIVE 2u
#define NC_GPU_MAT_WET 4u
#define NC_GPU_MAT_AFTER_DOF 8u
#define NC_GPU_MAT_EYE 16u
#define NC_GPU_MAT_HAIR 32u
#define NC_GPU_MAT_UNLIT 64u

/* ---- Light.dir_type.w: the light's type (rn_light_type), stored as a float ---- */

#define NC_GPU_LIGHT_SPOT 0
#define NC_GPU_LIGHT_POINT 1

/* ---- compute grids: the dispatch sizes C derives from the frame size ---- */

/* light_cull.comp: one invocation per NC_GPU_LIGHT_TILE^2-pixel tile, NC_GPU_LIGHT_CULL_GROUP^2
 * tiles a group; the tile mask buffer (one uint per tile: lights | shadowed lights << 16) is read
 * by the lighting shaders. */
#define NC_GPU_LIGHT_TILE 16
#define NC_GPU_LIGHT_CULL_GROUP 8
/* edge_list.comp: one invocation per NC_EDGE_LIST_ROW pixels of a row, NC_EDGE_LIST_GROUP^2
 * invocations a group. */
#define NC_EDGE_LIST_ROW 16
#define NC_EDGE_LIST_GROUP 8
/* accumulate.comp: one invocation per pixel, NC_GPU_ACCUM_GROUP^2 a group. */
#define NC_GPU_ACCUM_GROUP 8

/* ---- reflection billboards (pass_billboards.c, reflections.glsl) ----
 * The billboard buffer (std430, lighting binding 14): a head (count, tiles x, tiles y, unused),
 * the volume's placement, NC_GPU_MAX_BILLBOARDS records, then per light tile NC_GPU_BB_TILE_UINTS
 * uints: the split point of the tile's box of reflected directions (3 float bits, unused), then
 * for each of the NC_GPU_BB_DIR_BINS sub-boxes it splits the box into (bin bit k: direction
 * component k above the split) a mask of which of the NC_GPU_BB_WORDS words that follow have a
 * bit set, then the words (bit i of word w: billboard 32 w + i may be hit by a reflected ray of
 * the tile in that bin). billboard_cull.comp fills them, one invocation per tile. */
#define NC_GPU_MAX_BILLBOARDS 1024
#define NC_GPU_BB_WORDS (NC_GPU_MAX_BILLBOARDS / 32)
#define NC_GPU_BB_DIR_BINS 8
#define NC_GPU_BB_BIN_UINTS (NC_GPU_BB_WORDS + 1)
#define NC_GPU_BB_TILE_UINTS (4 + NC_GPU_BB_DIR_BINS * NC_GPU_BB_BIN_UINTS)
#define NC_GPU_BB_HITS 3 /* nearest hits composited per sample */
/* the texture array: NC_GPU_BB_TEX_LEVELS blur levels (array layers) per billboard layer, each
 * NC_GPU_BB_TEX_SIZE^2 (rn_scene.h RN_BILLBOARD_TEX_*) */
#define NC_GPU_BB_TEX_SIZE 64
#define NC_GPU_BB_TEX_LEVELS 7
#define NC_GPU_BB_TWO_SIDED 1u
/* Billboards reflect in surfaces of at least this specular power, fully from twice it (brick and
 * plaster reflect only the fill: a ray test per billboard there costs as much as on wet ground
 * for a reflection too blurred and faint to see) */
#define NC_GPU_BB_MIN_POWER 32.0
/* refl_shadow.comp: one invocation per half-resolution pixel, NC_GPU_REFL_SHADOW_GROUP^2 a
 * group. */
#define NC_GPU_REFL_SHADOW_GROUP 8

/* ---- the MSAA edge list ---- */

/* edge_list.comp, lighting_edges.comp: a 16-byte count, then NC_EDGE_WINDOWS dispatch commands
 * of 16 bytes (x, y, z, pad), one per window of NC_EDGE_WINDOW_GROUPS groups of
 * NC_EDGE_GROUP_PIXELS pixels (4 samples each), then the pixels (x | y << 16); 9 windows cover
 * the largest frame, 4096 x 2048. */
#define NC_EDGE_WINDOWS 9
#define NC_EDGE_WINDOW_GROUPS 65535
#define NC_EDGE_GROUP_PIXELS 16

/* ---- the DoF quad normalisation table ---- */

/* pass_dof.c bokeh_norm_table, dof.glsl dof_quad_side: quad sides 1 + i / NC_DOF_NORM_STEPS
 * texels up to NC_DOF_NORM_MAX_SIDE, rows = 4 x 4 quarter-texel phases of the centre, row
 * NC_DOF_NORM_ROW_CENTRED = phase (1/2, 1/2). */
#define NC_DOF_NORM_STEPS 16
#define NC_DOF_NORM_MAX_SIDE 32
#define NC_DOF_NORM_ROWS 16
#define NC_DOF_NORM_ROW_CENTRED 10
/* pass_dof.c, dof.glsl: the bokeh levels side by side in one NC_DOF_ATLAS-texel square texture
 * (a power of two, so that level texel coordinates convert to and from it exactly) */
#define NC_DOF_ATLAS 256

/* ---- reflection probes (ibl: pass_probes.c, reflections.glsl) ----
 * Each probe is a cube of NC_GPU_PROBE_FACE-texel faces with NC_GPU_PROBE_MIPS levels: level 0
 * is the capture, level l > 0 its convolution with a normalised Phong lobe of power
 * NC_GPU_PROBE_POWER0 / 4^l (512, 128, 32, 8, 2: each lobe about one texel of its level wide),
 * so the level for a Phong power p is log4(NC_GPU_PROBE_POWER0 / p); level 0 stands for the
 * base power, whose lobe is about one capture texel wide. */
#define NC_GPU_MAX_PROBES 8
#define NC_GPU_PROBE_FACE 64
#define NC_GPU_PROBE_MIPS 6
#define NC_GPU_PROBE_POWER0 2048
/* the level the lighting reads a probe's irradiance cube at (pass_probes.c): 8-texel faces */
#define NC_GPU_PROBE_IRR_LOD 3

/* ---- structs: F(S, type, name) per member, in layout order ----
 * Member types: float, uint, vec4, uvec4, ivec4, mat4 (column-major), light_array
 * (Light[NC_GPU_MAX_LIGHTS]) and edge_dispatches (uvec4[NC_EDGE_WINDOWS]). Each has the same
 * size in C as in std140 and std430 (which differ only for arrays of scalars and vec2, and in
 * rounding structs, none of which is here); where std140 would pad before a member, C does not,
 * and the alignment asserts below fail. A type not listed has no expansion, so it does not
 * compile until one is written, with its std140 size and alignment. */

/* One light of the frame block. */
#define NC_GPU_LIGHT_FIELDS(F, S)                                                                  \
    F(S, vec4, pos_radius) /* xyz position, w source radius (m) */                                 \
    F(S, vec4, dir_type)   /* xyz spot direction (unit), w NC_GPU_LIGHT_SPOT / _POINT */           \
    F(S, vec4, color)      /* rgb = colour * intensity (cd), w = range (m) */                      \
    F(S, vec4, cone)       /* cos outer, cos inner, shadow layer or NC_GPU_SHADOW_NONE, reach */   \
    F(S, mat4, shadow_mat) /* world -> shadow clip */

/* The per-frame uniform block (std140, set 0 binding 0): GLSL `frame`, C rn_gpu_frame. */
#define NC_GPU_FRAME_FIELDS(F, S)                                                                  \
    F(S, mat4, view)                                                                               \
    F(S, mat4, proj)                                                                               \
    F(S, mat4, view_proj)                                                                          \
    F(S, mat4, inv_view_proj)                                                                      \
    F(S, vec4, cam_pos)     /* xyz, w = time (s) */                                                \
    F(S, vec4, resolution)  /* w, h, 1/w, 1/h */                                                   \
    F(S, vec4, jitter)      /* xy pixel jitter, z sub-frame, w sub-frames */                       \
    F(S, vec4, exposure)    /* x scale, y ev100, z auto (1/0), w tonemap on */                     \
    F(S, vec4, sky_zenith)  /* rgb cd/m^2 */                                                       \
    F(S, vec4, sky_horizon) /* rgb cd/m^2 */                                                       \
    F(S, vec4, ambient)     /* rgb uniform fill */                                                 \
    F(S, vec4, lens)        /* focus m, f-stop, focal mm, coc px per mm on the sensor */           \
    F(S, uvec4, flags)      /* x effect bits, y view, z light count, w seed */                     \
    F(S, vec4, near_far)    /* near, shadow bias, wet highlight stretch (>= 1), unused */          \
    F(S, vec4, cam_axis)    /* xyz the camera's forward direction (world), w unused */             \
    F(S, light_array, lights)

/* One material of the scene SSBO (std430, set 1 binding 0, `materials[]`). */
#define NC_GPU_MATERIAL_FIELDS(F, S)                                                               \
    F(S, vec4, albedo)   /* rgb linear tint, a = base wetness */                                   \
    F(S, vec4, spec)     /* rgb F0, a = specular power */                                          \
    F(S, vec4, emissive) /* rgb cd/m^2, a = uv scale */                                            \
    F(S, vec4, sss)      /* rgb scatter colour, a = radius (m) */                                  \
    F(S, ivec4, tex)     /* albedo layer, normal layer, emissive layer, NC_GPU_MAT_* flags */

/* The exposure buffer (std430, `u_exp`): exposure.comp meters into it, tonemap.frag and the CPU
 * (the EV100 a frame reports) read it. */
#define NC_GPU_EXPOSURE_FIELDS(F, S)                                                               \
    F(S, float, avg_log2_lum)  /* mean log2 luminance of the metering grid */                      \
    F(S, float, ev100_auto)    /* the metered EV100 */                                             \
    F(S, float, exposure_auto) /* its exposure scale, 1 / (1.2 * 2^ev100_auto) */                  \
    F(S, float, pad)

/* The head of the MSAA edge list (std430, layout above; the pixels, uint pixels[], follow it):
 * edge_list.comp fills it, lighting_edges.comp reads it, the CPU resets it each frame. */
#define NC_GPU_EDGE_LIST_FIELDS(F, S)                                                              \
    F(S, uint, count) /* edge pixels */                                                            \
    F(S, uint, pad0)                                                                               \
    F(S, uint, pad1)                                                                               \
    F(S, uint, pad2)                                                                               \
    F(S, edge_dispatches, dispatch) /* per window: VkDispatchIndirectCommand (x, 1, 1) + pad */

/* One reflection billboard of the billboard buffer (rn_billboard, made for the ray test). */
#define NC_GPU_BILLBOARD_FIELDS(F, S)                                                              \
    F(S, vec4, center)   /* xyz centre, w texture layer */                                         \
    F(S, vec4, axis_u)   /* xyz half_u / |half_u|^2 (local coordinate -1..1), w |half_u| (m) */    \
    F(S, vec4, axis_v)   /* the same for half_v */                                                 \
    F(S, vec4, normal)   /* xyz unit normal (emitting side), w NC_GPU_BB_* flags */                \
    F(S, vec4, radiance) /* rgb cd/m^2 (times the layer's colour), a opacity (times its alpha) */

/* The push constants of every depth-of-field shader (pass_dof.c dof_push). */
#define NC_GPU_DOF_PUSH_FIELDS(F, S)                                                               \
    F(S, ivec4, size) /* texels x, y; full-res pixels per texel; mode flag */                      \
    F(S, vec4, misc)  /* 1 / mean bokeh texel, shape share of the texture width, its width */

/* The reflection probes (std430, set 0 binding 13 of the lighting, `probes`): positions, the
 * parallax box and per probe 9 spherical-harmonic coefficients of its irradiance. */
#define NC_GPU_PROBE_FIELDS(F, S)                                                                  \
    F(S, uvec4, info)   /* x probes (0: the sky fill), y levels, z face texels, w unused */        \
    F(S, vec4, box_min) /* the parallax box: the street's corridor */                              \
    F(S, vec4, box_max)                                                                            \
    F(S, probe_vec4s, pos) /* xyz position, w unused */                                            \
    F(S, probe_sh, sh)     /* [probe * 9 + k]: rgb coefficient k of E(n) / pi, w unused */

/* The members of one of the lists above, declared in the including language. */
#define NC_GPU_MEMBERS(FIELDS) FIELDS(NC_GPU_DECLARE, _)
#define NC_GPU_DECLARE(S, type, name) NC_GPU_TYPE_##type(name);

#ifdef __STDC_VERSION__ /* C */
#include <stddef.h>
#include <stdint.h>

#define NC_GPU_TYPE_float(n) float n
#define NC_GPU_TYPE_uint(n) uint32_t n
#define NC_GPU_TYPE_vec4(n) float n[4]
#define NC_GPU_TYPE_uvec4(n) uint32_t n[4]
#define NC_GPU_TYPE_ivec4(n) int32_t n[4]
#define NC_GPU_TYPE_mat4(n) float n[16] /* column-major */
#define NC_GPU_TYPE_light_array(n) rn_gpu_light n[NC_GPU_MAX_LIGHTS]
#define NC_GPU_TYPE_edge_dispatches(n) uint32_t n[NC_EDGE_WINDOWS][4]
#define NC_GPU_TYPE_probe_vec4s(n) float n[NC_GPU_MAX_PROBES][4]
#define NC_GPU_TYPE_probe_sh(n) float n[NC_GPU_MAX_PROBES * 9][4]

typedef struct rn_gpu_light {
    NC_GPU_MEMBERS(NC_GPU_LIGHT_FIELDS)
} rn_gpu_light;

typedef struct rn_gpu_frame {
    NC_GPU_MEMBERS(NC_GPU_FRAME_FIELDS)
} rn_gpu_frame;

typedef struct rn_gpu_material {
    NC_GPU_MEMBERS(NC_GPU_MATERIAL_FIELDS)
} rn_gpu_material;

typedef struct rn_gpu_exposure {
    NC_GPU_MEMBERS(NC_GPU_EXPOSURE_FIELDS)
} rn_gpu_exposure;

typedef struct rn_gpu_edge_list {
    NC_GPU_MEMBERS(NC_GPU_EDGE_LIST_FIELDS)
} rn_gpu_edge_list;

typedef struct rn_gpu_dof_push {
    NC_GPU_MEMBERS(NC_GPU_DOF_PUSH_FIELDS)
} rn_gpu_dof_push;

typedef struct rn_gpu_probes {
    NC_GPU_MEMBERS(NC_GPU_PROBE_FIELDS)
} rn_gpu_probes;
typedef struct rn_gpu_billboard {
    NC_GPU_MEMBERS(NC_GPU_BILLBOARD_FIELDS)
} rn_gpu_billboard;

/* std140 (and, for these types, std430) size and base alignment of each member type; a struct
 * is its members' sizes rounded up to 16 (its alignment, and its stride in an array). */
#define NC_STD140_SIZE_float 4
#define NC_STD140_ALIGN_float 4
#define NC_STD140_SIZE_uint 4
#define NC_STD140_ALIGN_uint 4
#define NC_STD140_SIZE_vec4 16
#define NC_STD140_ALIGN_vec4 16
#define NC_STD140_SIZE_uvec4 16
#define NC_STD140_ALIGN_uvec4 16
#define NC_STD140_SIZE_ivec4 16
#define NC_STD140_ALIGN_ivec4 16
#define NC_STD140_SIZE_mat4 64 /* four vec4 columns */
#define NC_STD140_ALIGN_mat4 16
#define NC_STD140_SIZE_light_array (NC_GPU_MAX_LIGHTS * NC_STD140_SIZE_light)
#define NC_STD140_ALIGN_light_array 16
#define NC_STD140_SIZE_edge_dispatches (NC_EDGE_WINDOWS * 16)
#define NC_STD140_ALIGN_edge_dispatches 16
#define NC_STD140_SIZE_probe_vec4s (NC_GPU_MAX_PROBES * 16)
#define NC_STD140_ALIGN_probe_vec4s 16
#define NC_STD140_SIZE_probe_sh (NC_GPU_MAX_PROBES * 9 * 16)
#define NC_STD140_ALIGN_probe_sh 16
#define NC_STD140_PLUS_SIZE(S, type, name) +NC_STD140_SIZE_##type
#define NC_STD140_STRUCT_SIZE(FIELDS) (((0 FIELDS(NC_STD140_PLUS_SIZE, _)) + 15) / 16 * 16)
/* a struct nested in another: its own summing macro (a macro does not expand inside itself) */
#define NC_STD140_PLUS_MEMBER_SIZE(S, type, name) +NC_STD140_SIZE_##type
#define NC_STD140_SIZE_light                                                                       \
    (((0 NC_GPU_LIGHT_FIELDS(NC_STD140_PLUS_MEMBER_SIZE, _)) + 15) / 16 * 16)

/* Every member: the std140 size, at an offset that is a multiple of its std140 alignment; and
 * the struct: the sum of its members (no C padding) rounded to 16. Together: member k's C offset
 * is the sum of the sizes before it, which std140 rounds up to k's alignment, a no-op since that
 * sum is a multiple of it. So every C offset equals the std140 offset. */
#define NC_GPU_CHECK_MEMBER(S, type, name)                                                         \
    _Static_assert(sizeof(((S *)0)->name) == NC_STD140_SIZE_##type,                                \
                   #S "." #name ": not its std140 size");                                          \
    _Static_assert(offsetof(S, name) % NC_STD140_ALIGN_##type == 0,                                \
                   #S "." #name ": not at its std140 alignment");
#define NC_GPU_CHECK_STRUCT(S, FIELDS)                                                             \
    FIELDS(NC_GPU_CHECK_MEMBER, S)                                                                 \
    _Static_assert(sizeof(S) == (0 FIELDS(NC_STD140_PLUS_SIZE, S)),                                \
                   #S ": C size is not its listed members' (padding, or a member off the list)");  \
    _Static_assert(sizeof(S) == NC_STD140_STRUCT_SIZE(FIELDS), #S ": not its std140 size");

NC_GPU_CHECK_STRUCT(rn_gpu_light, NC_GPU_LIGHT_FIELDS)
NC_GPU_CHECK_STRUCT(rn_gpu_frame, NC_GPU_FRAME_FIELDS)
NC_GPU_CHECK_STRUCT(rn_gpu_material, NC_GPU_MATERIAL_FIELDS)
NC_GPU_CHECK_STRUCT(rn_gpu_exposure, NC_GPU_EXPOSURE_FIELDS)
NC_GPU_CHECK_STRUCT(rn_gpu_edge_list, NC_GPU_EDGE_LIST_FIELDS)
NC_GPU_CHECK_STRUCT(rn_gpu_dof_push, NC_GPU_DOF_PUSH_FIELDS)
NC_GPU_CHECK_STRUCT(rn_gpu_probes, NC_GPU_PROBE_FIELDS)
NC_GPU_CHECK_STRUCT(rn_gpu_billboard, NC_GPU_BILLBOARD_FIELDS)
_Static_assert(2 * NC_GPU_MAX_LIGHTS <= 32, "a tile's mask is one uint: lights, shadowed lights");
_Static_assert(NC_GPU_MAX_SHADOWS <= 8, "lighting_body.glsl keeps the shadow factors in 2 vec4s");
_Static_assert(NC_GPU_FX_COUNT <= 32, "frame.flags.x holds every effect bit");

#else /* GLSL */

#define NC_GPU_TYPE_float(n) float n
#define NC_GPU_TYPE_uint(n) uint n
#define NC_GPU_TYPE_vec4(n) vec4 n
#define NC_GPU_TYPE_uvec4(n) uvec4 n
#define NC_GPU_TYPE_ivec4(n) ivec4 n
#define NC_GPU_TYPE_mat4(n) mat4 n
#define NC_GPU_TYPE_light_array(n) Light n[NC_GPU_MAX_LIGHTS]
#define NC_GPU_TYPE_edge_dispatches(n) uvec4 n[NC_EDGE_WINDOWS]
#define NC_GPU_TYPE_probe_vec4s(n) vec4 n[NC_GPU_MAX_PROBES]
#define NC_GPU_TYPE_probe_sh(n) vec4 n[NC_GPU_MAX_PROBES * 9]

struct Light {
    NC_GPU_MEMBERS(NC_GPU_LIGHT_FIELDS)
};

struct Material {
    NC_GPU_MEMBERS(NC_GPU_MATERIAL_FIELDS)
};

struct Billboard {
    NC_GPU_MEMBERS(NC_GPU_BILLBOARD_FIELDS)
};

#endif

#endif
