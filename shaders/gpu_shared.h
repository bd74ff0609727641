/* gpu_shared.h — constants shared by shaders (GLSL, #include) and the passes that size their
 * buffers and images (C): one definition, so the two cannot disagree. Plain integer #defines
 * only (valid in both languages). */
#ifndef NC_GPU_SHARED_H
#define NC_GPU_SHARED_H

/* The MSAA edge list (edge_list.comp, lighting_edges.comp): a 16-byte count, then
 * NC_EDGE_WINDOWS dispatch commands of 16 bytes (x, y, z, pad), one per window of
 * NC_EDGE_WINDOW_GROUPS groups of NC_EDGE_GROUP_PIXELS pixels (4 samples each), then the pixels
 * (x | y << 16); 9 windows cover the largest frame, 4096 x 2048. */
#define NC_EDGE_WINDOWS 9
#define NC_EDGE_WINDOW_GROUPS 65535
#define NC_EDGE_GROUP_PIXELS 16

/* The DoF quad normalisation table (pass_dof.c bokeh_norm_table, dof.glsl dof_quad_side):
 * quad sides 1 + i / NC_DOF_NORM_STEPS texels up to NC_DOF_NORM_MAX_SIDE, rows = 4 x 4
 * quarter-texel phases of the centre, row NC_DOF_NORM_ROW_CENTRED = phase (1/2, 1/2). */
#define NC_DOF_NORM_STEPS 16
#define NC_DOF_NORM_MAX_SIDE 32
#define NC_DOF_NORM_ROWS 16
#define NC_DOF_NORM_ROW_CENTRED 10

#endif
