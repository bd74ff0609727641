/* pass_dof.c — frame step 10: bokeh depth of field as the Samaritan talk builds it, on the HDR
 * image before exposure and tonemap (after accumulate, on the last sub-frame only).
 *
 *   dof prepare  half-resolution colour + signed thin-lens CoC/depth from bb.hdr and
 *                bb.depth_resolved (dof_prepare.frag)
 *   dof scatter  one point per 2x2 half-res block; the geometry shader emits nothing, one merged
 *                quad or one quad per texel (dof.glsl heuristic), bokeh-textured, additively
 *                into a double-width target whose halves are the two layers' viewports:
 *                foreground (left) and background (right); one Vulkan viewport spans both and
 *                the geometry shader offsets and clips each quad to its half (cheaper on a
 *                software rasteriser than routing by gl_ViewportIndex)
 *   dof resolve  full resolution: each layer's rgb/a, composited background / sharp in-focus
 *                pixel / foreground by accumulated opacity into a new bb.hdr
 *   dof coc view `view=coc` (dof_coc_view.frag) instead of the tonemapped frame
 *
 * The bokeh texture (circle, hexagon, octagon, blades:N; optional rotation, lens.bokeh_rotation
 * degrees clockwise) is generated on the CPU with 4x4 supersampling and a full mip chain, laid
 * out side by side in one atlas (DOF_ATLAS below), whenever the requested shape or rotation
 * changes (a circle's rotation is ignored).
 * NOCTURNE_DOF_NAIVE=1 (read once at create) selects the bench reference: the prepare pass at
 * full resolution and one quad per pixel, no heuristic. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rn_pass_util.h"
#include "nc_shaders_all.h"

#define DOF_LAYER_FORMAT VK_FORMAT_R32G32B32A32_SFLOAT
#define DOF_HALF_COLOUR_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT
#define DOF_HALF_COCZ_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT /* coc, z, quad normalisation */
#define DOF_BLOCK_FORMAT VK_FORMAT_R32G32B32A32_SFLOAT
#define DOF_BLOCK_SUM_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT
#define DOF_BOKEH_SIZE 128
#define DOF_BOKEH_MIPS 8
#define DOF_BOKEH_MARGIN 2 /* texels of black around the shape, each side */
/* The levels are not uploaded as a mip chain but side by side in one single-level atlas
 * (NC_DOF_ATLAS texels square), each with a one-texel border repeating its edge, so that bilinear
 * taps at any uv of [0, 1] of a level read exactly what CLAMP_TO_EDGE on that level would. The
 * scatter then samples at an explicit level 0 that is the same for every fragment: llvmpipe
 * filters that in its 8-bit path, where a level chosen per fragment (even a flat one) takes
 * its per-element path, about a fifth of the scatter's time. The atlas is RGBA8 with the value
 * in every channel: llvmpipe's 8-bit filter is built for four channels and takes a tenth less
 * time there than on R8. dof.glsl dof_bokeh_origin places the levels; bokeh_origin below is
 * the same. */
#define DOF_ATLAS NC_DOF_ATLAS
/* The quad normalisation table (gpu_shared.h NC_DOF_NORM_*, bokeh_norm_table): for a quad of side
 * 1 + i / DOF_NORM_STEPS texels, i < DOF_NORM_COUNT, and a quarter-texel phase of its centre,
 * the factor that makes the texels it rasterises, each sampling the shape once at the geometry
 * shader's mip level, sum to exactly its light. */
#define DOF_NORM_STEPS NC_DOF_NORM_STEPS
#define DOF_NORM_COUNT ((NC_DOF_NORM_MAX_SIDE - 1) * DOF_NORM_STEPS + 1)
#define DOF_NORM_ROWS NC_DOF_NORM_ROWS

typedef rn_gpu_dof_push dof_push; /* gpu_shared.h: the one layout the shaders share */

typedef struct dof_state {
    rn_pipeline prepare, classify, scatter, resolve, coc_view;
    VkSampler samp_bokeh;
    rn_image bokeh;
    rn_image bokeh_norm; /* DOF_NORM_COUNT x DOF_NORM_ROWS R32F: the quad normalisation table */
    int bokeh_blades;    /* shape of the current texture; -1 = none yet */
    float bokeh_rotation_deg; /* its rotation, degrees clockwise (0 for the circle) */
    float bokeh_mean;         /* mean texel value of level 0 (the shape's share of the area) */
    int naive; /* bench references: 1 = one full-res quad per pixel, 4 = never merge */
} dof_state;

/* What the DoF passes of a frame record from. */
typedef struct dof_data {
    uint32_t scale, hw, hh; /* full-res pixels per texel, texels of one layer */
    bool on;                /* the effect (else only the coc view) */
    rn_res in_hdr, in_depth, half_colour, half_cocz, block, block_sum, layers, out;
    rn_res view_out;
} dof_data;

/* ---- the aperture ---- */

/* Inside test of the aperture with circumradius 1 at (x, y), y pointing down the image: a
 * regular polygon of `blades` sides with its first vertex straight up, rotated clockwise by
 * rot (radians); blades = 0 is the circle. */
static bool aperture_inside(int blades, float rot, float x, float y) {
    if (blades < 3) return x * x + y * y <= 1.f;
    float apothem = cosf((float)M_PI / (float)blades);
    for (int k = 0; k < blades; k++) {
        float a = rot + (2.f * (float)k + 1.f) * (float)M_PI / (float)blades; /* edge normal */
        if (x * sinf(a) - y * cosf(a) > apothem) return false;
    }
    return true;
}

/* The quad normalisation table. A quad of side s (texels) whose centre lies a fraction phi of
 * a texel past a texel corner on an axis rasterises the texels whose centres are offset
 * o = k + 1/2 - phi from it with -s/2 <= o < s/2 (top-left rule), and each reads the shape
 * bilinearly at uv = (o + s/2) / s at the level the geometry shader picks,
 * max(floor(log2(N / s)), 0), weighted by 1 / (mean * s^2). Under ~20 texels that sum drifts
 * from the shape's integral by 10 % and more with s and phi (few taps of a level up to twice as
 * wide as the quad), so entry (i, row) — side 1 + i / DOF_NORM_STEPS, row = 4 * phi_y index +
 * phi_x index for phi in {0, 1/4, 1/2, 3/4} — holds mean * s^2 / (the actual sum), computed
 * here for exactly those taps: the sum is wx^T M wy, with M the level and w the per-texel
 * bilinear weights the taps put on one axis. Texel-centred quads (one per texel) use
 * phi = 1/2; merged blocks' quads snap their centre to the nearest quarter texel. */
static void bokeh_norm_table(const uint8_t *levels, float mean, float *out) {
    const int n = DOF_BOKEH_SIZE;
    float wgt[4][DOF_BOKEH_SIZE], rowsum[4][DOF_BOKEH_SIZE];
    for (int i = 0; i < DOF_NORM_COUNT; i++) {
        float side = 1.f + (float)i / (float)DOF_NORM_STEPS;
        int lod = (int)fmaxf(floorf(log2f((float)n / side)), 0.f);
        if (lod >= DOF_BOKEH_MIPS) lod = DOF_BOKEH_MIPS - 1;
        int w = n >> lod;
        const uint8_t *m = levels;
        for (int l = 0; l < lod; l++) m += (size_t)(n >> l) * (n >> l);
        memset(wgt, 0, sizeof wgt);
        for (int ph = 0; ph < 4; ph++) {
            float phi = 0.25f * (float)ph;
            for (int k = (int)ceilf(-0.5f * side - 0.5f + phi); (float)k + 0.5f - phi < 0.5f * side;
                 k++) {
                float o = (float)k + 0.5f - phi;
                float t = (o + 0.5f * side) / side * (float)w - 0.5f;
                float t0 = floorf(t), f = t - t0;
                int a = (int)t0, b = a + 1;
                a = a < 0 ? 0 : a >= w ? w - 1 : a;
                b = b < 0 ? 0 : b >= w ? w - 1 : b;
                wgt[ph][a] += 1.f - f;
                wgt[ph][b] += f;
            }
            for (int y = 0; y < w; y++) {
                double r = 0;
                for (int x = 0; x < w; x++) r += (double)wgt[ph][x] * m[y * w + x];
                rowsum[ph][y] = (float)(r / 255.0);
            }
        }
        for (int py = 0; py < 4; py++)
            for (int px = 0; px < 4; px++) {
                double sum = 0;
                for (int y = 0; y < w; y++) sum += (double)wgt[py][y] * rowsum[px][y];
                out[(py * 4 + px) * DOF_NORM_COUNT + i] =
                    sum > 0 ? (float)((double)mean * side * side / sum) : 1.f;
            }
    }
}

/* Where level m (DOF_BOKEH_SIZE >> m texels) starts in the atlas: level 0 at (1, 1), the others
 * stacked in a column right of it, each with its border (dof.glsl dof_bokeh_origin). */
static void bokeh_origin(int m, int *x, int *y) {
    *x = m ? DOF_BOKEH_SIZE + 3 : 1;
    *y = m ? 1 + DOF_BOKEH_SIZE - ((2 * DOF_BOKEH_SIZE) >> m) + 2 * (m - 1) : 1;
}

/* (Re)generate the bokeh texture for blades/rotation: level 0 by 4x4 supersampling, then box
 * mips, uploaded once and left in SHADER_READ_ONLY_OPTIMAL. Called from declare, before the
 * frame is recorded; the one-shot submit waits for completion. */
static rn_status bokeh_make(rn_renderer *r, dof_state *s, int blades, float rot_deg) {
    rn_ctx *ctx = &r->ctx;
    size_t total = 0;
    for (int m = 0; m < DOF_BOKEH_MIPS; m++)
        total += (size_t)(DOF_BOKEH_SIZE >> m) * (DOF_BOKEH_SIZE >> m);
    const size_t atlas_off = (total + 15) & ~(size_t)15; /* copies start on a texel */
    total = atlas_off + (size_t)DOF_ATLAS * DOF_ATLAS * 4;
    const size_t norm_off = (total + 15) & ~(size_t)15;
    total = norm_off + DOF_NORM_COUNT * DOF_NORM_ROWS * sizeof(float);
    rn_buffer staging = {0};
    rn_image img = {0}, norm = {0};
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    rn_status st =
        rn_buffer_create(ctx, total, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                         "dof bokeh staging", &staging);
    if (st != RN_OK) return st;
    uint8_t *px = staging.mem.mapped;
    const int n = DOF_BOKEH_SIZE;
    const float rot = rot_deg * (float)M_PI / 180.f;
    const float radius_tex = 0.5f * (float)(n - 2 * DOF_BOKEH_MARGIN); /* circumradius in texels */
    double sum = 0;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            int hit = 0;
            for (int j = 0; j < 4; j++)
                for (int i = 0; i < 4; i++) {
                    float sx = ((float)x + ((float)i + 0.5f) / 4.f - 0.5f * (float)n) / radius_tex;
                    float sy = ((float)y + ((float)j + 0.5f) / 4.f - 0.5f * (float)n) / radius_tex;
                    hit += aperture_inside(blades, rot, sx, sy);
                }
            px[y * n + x] = (uint8_t)((hit * 255 + 8) / 16);
            sum += px[y * n + x] / 255.0;
        }
    size_t off = 0;
    uint8_t *atlas = px + atlas_off;
    memset(atlas, 0, (size_t)DOF_ATLAS * DOF_ATLAS * 4);
    for (int m = 0; m < DOF_BOKEH_MIPS; m++) {
        int w = n >> m;
        if (m) {
            const uint8_t *src = px + off - (size_t)(2 * w) * (2 * w);
            for (int y = 0; y < w; y++)
                for (int x = 0; x < w; x++) {
                    int v = src[(2 * y) * 2 * w + 2 * x] + src[(2 * y) * 2 * w + 2 * x + 1] +
                            src[(2 * y + 1) * 2 * w + 2 * x] + src[(2 * y + 1) * 2 * w + 2 * x + 1];
                    px[off + (size_t)y * w + x] = (uint8_t)((v + 2) / 4);
                }
        }
        /* the level and its border: texel (x, y) of the border-extended level is the level's
         * texel clamped to it */
        int ox, oy;
        bokeh_origin(m, &ox, &oy);
        for (int y = -1; y <= w; y++)
            for (int x = -1; x <= w; x++) {
                int cx = x < 0 ? 0 : x >= w ? w - 1 : x, cy = y < 0 ? 0 : y >= w ? w - 1 : y;
                memset(atlas + 4 * ((size_t)(oy + y) * DOF_ATLAS + (size_t)(ox + x)),
                       px[off + (size_t)cy * w + cx], 4);
            }
        off += (size_t)w * w;
    }
    bokeh_norm_table(px, (float)(sum / ((double)n * n)),
                     (float *)((uint8_t *)staging.mem.mapped + norm_off));
    rn_image_desc d = {
        .format = VK_FORMAT_R8G8B8A8_UNORM, .width = DOF_ATLAS, .height = DOF_ATLAS, .mips = 1};
    if ((st = rn_image_create(ctx, &d, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                              "dof bokeh", &img)) != RN_OK)
        goto fail;
    rn_image_desc nd = {
        .format = VK_FORMAT_R32_SFLOAT, .width = DOF_NORM_COUNT, .height = DOF_NORM_ROWS};
    if ((st =
             rn_image_create(ctx, &nd, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                             "dof quad normalisation", &norm)) != RN_OK)
        goto fail;
    if ((st = rn_cmd_begin_once(ctx, &cmd)) != RN_OK) goto fail;
    rn_cmd_image_barrier(cmd, &img, VK_PIPELINE_STAGE_2_NONE, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkBufferImageCopy ac = {.bufferOffset = atlas_off,
                            .imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                            .imageExtent = {DOF_ATLAS, DOF_ATLAS, 1}};
    vkCmdCopyBufferToImage(cmd, staging.buffer, img.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &ac);
    rn_cmd_image_barrier(
        cmd, &img, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
        VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
        VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    VkBufferImageCopy nc = {.bufferOffset = norm_off,
                            .imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                            .imageExtent = {DOF_NORM_COUNT, DOF_NORM_ROWS, 1}};
    rn_cmd_image_barrier(cmd, &norm, VK_PIPELINE_STAGE_2_NONE, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    vkCmdCopyBufferToImage(cmd, staging.buffer, norm.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &nc);
    rn_cmd_image_barrier(
        cmd, &norm, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
        VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
        VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    st = rn_cmd_end_once(ctx, cmd);
    if (st != RN_OK) goto fail;
    rn_image_destroy(ctx, &s->bokeh);
    rn_image_destroy(ctx, &s->bokeh_norm);
    s->bokeh = img;
    s->bokeh_norm = norm;
    s->bokeh_blades = blades;
    s->bokeh_rotation_deg = rot_deg;
    s->bokeh_mean = (float)(sum / ((double)n * n));
    rn_buffer_destroy(ctx, &staging);
    return RN_OK;
fail:
    rn_image_destroy(ctx, &img);
    rn_image_destroy(ctx, &norm);
    rn_buffer_destroy(ctx, &staging);
    return st;
}

/* ---- the scatter pipeline: one point per 2x2 block in, the geometry shader emits 0, 1 or 4
 * bokeh quads, additive into the layer target ---- */

static rn_status scatter_pipeline(rn_renderer *r, bool naive, rn_pipeline *out) {
    rn_pipeline_desc d = {
        .name = naive ? "dof scatter naive" : "dof scatter",
        .vs = RN_SPV(spv_dof_scatter_vert),
        .gs = naive ? RN_SPV(spv_dof_scatter_naive_geom) : RN_SPV(spv_dof_scatter_geom),
        .fs = RN_SPV(spv_dof_scatter_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_GEOMETRY_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_GEOMETRY_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_GEOMETRY_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_GEOMETRY_BIT)},
        .binding_count = 6,
        .push_size = sizeof(dof_push),
        .topology_given = true,
        .topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST,
        .cull = VK_CULL_MODE_NONE,
        .color_formats = {DOF_LAYER_FORMAT},
        .color_count = 1,
        .blend = RN_BLEND_ADD,
    };
    return rn_pipeline_create(r, &d, out);
}

static void destroy(rn_renderer *r, void *state);

static rn_status create(rn_renderer *r, void **state) {
    dof_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    s->bokeh_blades = -1;
    const char *e = getenv("NOCTURNE_DOF_NAIVE");
    s->naive = !e || !*e ? 0 : atoi(e) == 4 ? 4 : atoi(e) != 0 ? 1 : 0;
    rn_status st;
    rn_pipeline_desc pd = {
        .name = "dof prepare",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_dof_prepare_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 4,
        .push_size = sizeof(dof_push),
        .color_formats = {DOF_HALF_COLOUR_FORMAT, DOF_HALF_COCZ_FORMAT},
        .color_count = 2,
    };
    if ((st = rn_pipeline_create(r, &pd, &s->prepare)) != RN_OK) goto fail;
    rn_pipeline_desc cd = {
        .name = "dof classify",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_dof_classify_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 4,
        .push_size = sizeof(dof_push),
        .color_formats = {DOF_BLOCK_FORMAT, DOF_BLOCK_SUM_FORMAT},
        .color_count = 2,
    };
    if ((st = rn_pipeline_create(r, &cd, &s->classify)) != RN_OK) goto fail;
    rn_pipeline_desc rd = {
        .name = "dof resolve",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_dof_resolve_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 4,
        .push_size = sizeof(dof_push),
        .color_formats = {RN_HDR_FORMAT},
        .color_count = 1,
    };
    if ((st = rn_pipeline_create(r, &rd, &s->resolve)) != RN_OK) goto fail;
    rn_pipeline_desc vd = {
        .name = "dof coc view",
        .vs = RN_SPV(spv_fullscreen_vert),
        .fs = RN_SPV(spv_dof_coc_view_frag),
        .bindings = {RN_B_UBO, RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT), RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT),
                     RN_B_TEX(VK_SHADER_STAGE_FRAGMENT_BIT)},
        .binding_count = 5,
        .push_size = sizeof(dof_push),
        .color_formats = {RN_LDR_FORMAT},
        .color_count = 1,
    };
    if ((st = rn_pipeline_create(r, &vd, &s->coc_view)) != RN_OK) goto fail;
    if ((st = scatter_pipeline(r, s->naive == 1, &s->scatter)) != RN_OK) goto fail;
    VkSamplerCreateInfo sci = {
        .sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO,
        .magFilter = VK_FILTER_LINEAR,
        .minFilter = VK_FILTER_LINEAR,
        /* the geometry shader picks the level (the coarsest no coarser than the quad's texel
         * spacing) and the fragment shader reads it from the atlas at level 0; one level, not a
         * blend of two: bilinear taps of one level cost a software rasteriser about a fifth of
         * the scatter less */
        .mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST,
        .addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
        .addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
        .addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
        .maxLod = VK_LOD_CLAMP_NONE,
    };
    RN_VK_GOTO(&r->ctx, vkCreateSampler(r->ctx.device, &sci, NULL, &s->samp_bokeh), st);
    RN_NAME(&r->ctx, VK_OBJECT_TYPE_SAMPLER, s->samp_bokeh, "dof bokeh sampler");
    *state = s;
    return RN_OK;
fail:
    destroy(r, s);
    return st;
}

static dof_push push_for(const dof_state *s, const dof_data *d, int32_t mode) {
    return (dof_push){
        .size = {(int32_t)d->hw, (int32_t)d->hh, (int32_t)d->scale, mode},
        .misc = {s->bokeh_mean > 0 ? 1.f / s->bokeh_mean : 0.f,
                 (float)(DOF_BOKEH_SIZE - 2 * DOF_BOKEH_MARGIN) / (float)DOF_BOKEH_SIZE,
                 (float)DOF_BOKEH_SIZE, 0.f},
    };
}

static void record_prepare(const rn_record_ctx *rc, void *state, void *data) {
    dof_state *s = state;
    const dof_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_res c[2] = {d->half_colour, d->half_cocz};
    rn_begin_rendering(rc, c, 2, RN_GRAPH_NONE, d->hw, d->hh);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->prepare.pipeline);
    rn_write w[4] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->in_hdr), r->samp_nearest_clamp),
                     rn_write_sampled(2, rn_graph_vk_image(r, d->in_depth), r->samp_nearest_clamp),
                     rn_write_sampled(3, &s->bokeh_norm, r->samp_nearest_clamp)};
    rn_push_descriptors(cmd, &s->prepare, w, 4);
    dof_push pc = push_for(s, d, 0);
    vkCmdPushConstants(cmd, s->prepare.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, &pc);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

static void record_classify(const rn_record_ctx *rc, void *state, void *data) {
    dof_state *s = state;
    const dof_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_res c[2] = {d->block, d->block_sum};
    rn_begin_rendering(rc, c, 2, RN_GRAPH_NONE, (d->hw + 1) / 2, (d->hh + 1) / 2);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->classify.pipeline);
    rn_write w[4] = {
        rn_write_frame(fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->half_colour), r->samp_nearest_clamp),
        rn_write_sampled(2, rn_graph_vk_image(r, d->half_cocz), r->samp_nearest_clamp),
        rn_write_sampled(3, &s->bokeh_norm, r->samp_nearest_clamp)};
    rn_push_descriptors(cmd, &s->classify, w, 4);
    dof_push pc = push_for(s, d, s->naive == 4 ? 1 : 0);
    vkCmdPushConstants(cmd, s->classify.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, &pc);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

static void record_scatter(const rn_record_ctx *rc, void *state, void *data) {
    dof_state *s = state;
    const dof_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_res c = d->layers;
    rn_begin_rendering(rc, &c, 1, RN_GRAPH_NONE, 2 * d->hw, d->hh);
    VkViewport vp = {0.f, 0.f, (float)(2 * d->hw), (float)d->hh, 0.f, 1.f};
    VkRect2D sc = {{0, 0}, {2 * d->hw, d->hh}};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->scatter.pipeline);
    rn_write w[6] = {
        rn_write_frame(fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->half_colour), r->samp_nearest_clamp),
        rn_write_sampled(2, rn_graph_vk_image(r, d->half_cocz), r->samp_nearest_clamp),
        rn_write_sampled(3, &s->bokeh, s->samp_bokeh),
        rn_write_sampled(4, rn_graph_vk_image(r, d->block), r->samp_nearest_clamp),
        rn_write_sampled(5, rn_graph_vk_image(r, d->block_sum), r->samp_nearest_clamp)};
    rn_push_descriptors(cmd, &s->scatter, w, 6);
    dof_push pc = push_for(s, d, s->naive == 1 ? 1 : 0);
    vkCmdPushConstants(cmd, s->scatter.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, &pc);
    uint32_t points = s->naive == 1 ? d->hw * d->hh : ((d->hw + 1) / 2) * ((d->hh + 1) / 2);
    vkCmdDraw(cmd, points, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

static void record_resolve(const rn_record_ctx *rc, void *state, void *data) {
    dof_state *s = state;
    const dof_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_res c = d->out;
    rn_begin_rendering(rc, &c, 1, RN_GRAPH_NONE, fc->width, fc->height);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->resolve.pipeline);
    rn_write w[4] = {rn_write_frame(fc),
                     rn_write_sampled(1, rn_graph_vk_image(r, d->in_hdr), r->samp_nearest_clamp),
                     rn_write_sampled(2, rn_graph_vk_image(r, d->in_depth), r->samp_nearest_clamp),
                     rn_write_sampled(3, rn_graph_vk_image(r, d->layers), r->samp_linear_clamp)};
    rn_push_descriptors(cmd, &s->resolve, w, 4);
    dof_push pc = push_for(s, d, 0);
    vkCmdPushConstants(cmd, s->resolve.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, &pc);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

static void record_coc_view(const rn_record_ctx *rc, void *state, void *data) {
    dof_state *s = state;
    const dof_data *d = data;
    VkCommandBuffer cmd = rc->cmd;
    const rn_frame_ctx *fc = rc->fc;
    rn_renderer *r = rc->r;
    rn_res c = d->view_out;
    rn_begin_rendering(rc, &c, 1, RN_GRAPH_NONE, fc->width, fc->height);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s->coc_view.pipeline);
    rn_write w[5] = {
        rn_write_frame(fc),
        rn_write_sampled(1, rn_graph_vk_image(r, d->in_depth), r->samp_nearest_clamp),
        rn_write_sampled(2, rn_graph_vk_image(r, d->half_colour), r->samp_nearest_clamp),
        rn_write_sampled(3, rn_graph_vk_image(r, d->half_cocz), r->samp_nearest_clamp),
        rn_write_sampled(4, rn_graph_vk_image(r, d->block), r->samp_nearest_clamp)};
    rn_push_descriptors(cmd, &s->coc_view, w, 5);
    dof_push pc = push_for(s, d, !d->on ? 0 : s->naive == 1 ? 2 : 1);
    vkCmdPushConstants(cmd, s->coc_view.layout, VK_SHADER_STAGE_ALL, 0, sizeof pc, &pc);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
}

static void declare_prepare(dof_state *s, dof_data *d, rn_frame_ctx *fc) {
    rn_graph *g = fc->graph;
    /* half resolution (the bench's naive references: full), the blocks half of that, sized by
     * the graph relative to the frame */
    d->scale = s->naive ? 1 : 2;
    rn_size_rel half = s->naive ? RN_SIZE_FULL : RN_SIZE_HALF;
    rn_size_rel block = s->naive ? RN_SIZE_HALF : RN_SIZE_QUARTER;
    rn_graph_rel_size(g, half, &d->hw, &d->hh);
    uint32_t p = rn_graph_add_pass(g, "dof prepare", record_prepare, s);
    rn_graph_pass_attach(g, p, d);
    d->in_hdr = rn_bb_get(fc, RN_BB_HDR);
    d->in_depth = rn_bb_get(fc, RN_BB_DEPTH_RESOLVED);
    rn_graph_read(g, p, d->in_hdr, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->in_depth, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_image_desc id = {.format = DOF_HALF_COLOUR_FORMAT, .rel = half};
    d->half_colour = rn_graph_write(g, p, rn_graph_create_image(g, "dof half colour", &id),
                                    RN_ACCESS_COLOR_WRITE);
    id.format = DOF_HALF_COCZ_FORMAT;
    d->half_cocz =
        rn_graph_write(g, p, rn_graph_create_image(g, "dof half coc", &id), RN_ACCESS_COLOR_WRITE);

    p = rn_graph_add_pass(g, "dof classify", record_classify, s);
    rn_graph_pass_attach(g, p, d);
    rn_graph_read(g, p, d->half_colour, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->half_cocz, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_image_desc bd = {.format = DOF_BLOCK_FORMAT, .rel = block};
    d->block =
        rn_graph_write(g, p, rn_graph_create_image(g, "dof blocks", &bd), RN_ACCESS_COLOR_WRITE);
    bd.format = DOF_BLOCK_SUM_FORMAT;
    d->block_sum = rn_graph_write(g, p, rn_graph_create_image(g, "dof block sums", &bd),
                                  RN_ACCESS_COLOR_WRITE);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    dof_state *s = state;
    if (!fc->last_sub_frame) return RN_OK;
    const nc_frame_params *prm = fc->params;
    /* view=reflections shows the reflected radiance as it is, not blurred */
    bool on = (fc->effects & NC_FX_BIT(NC_FX_DOF)) != 0 && prm->view != NC_VIEW_REFLECTIONS;
    bool view = prm->view == NC_VIEW_COC;
    if (!on && !view) return RN_OK;
    rn_graph *g = fc->graph;
    /* the shape and its normalisation table, which the prepare pass reads (the coc view too) */
    int blades = prm->bokeh == NC_BOKEH_CIRCLE ? 0 : prm->bokeh_blades;
    float rot = blades ? (float)prm->bokeh_rotation_deg : 0.f; /* a circle looks the same turned */
    if (blades != s->bokeh_blades || rot != s->bokeh_rotation_deg || !s->bokeh.image) {
        rn_status st = bokeh_make(fc->r, s, blades, rot);
        if (st != RN_OK) {
            /* the frame goes on without DoF rather than fail (the coc view, if asked, with the
             * previous shape's table); the log says why, and the frame that it lacks DoF */
            rn_logf(&fc->r->ctx.log, RN_LOG_ERROR, "dof: bokeh texture: %s", rn_status_str(st));
            if (on) fc->out->effects_missing |= NC_FX_BIT(NC_FX_DOF);
            if (!view || !s->bokeh_norm.image) return RN_OK;
            on = false;
        }
    }
    dof_data *d = rn_graph_alloc(g, sizeof *d);
    if (!d) return RN_ERR_INTERNAL;
    d->on = on;
    declare_prepare(s, d, fc);
    if (view) {
        uint32_t p = rn_graph_add_pass(g, "dof coc view", record_coc_view, s);
        rn_graph_pass_attach(g, p, d);
        rn_graph_read(g, p, d->in_depth, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_graph_read(g, p, d->half_colour, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_graph_read(g, p, d->half_cocz, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_graph_read(g, p, d->block, RN_ACCESS_SAMPLED_FRAGMENT);
        rn_image_desc id = {.format = RN_LDR_FORMAT, .rel = RN_SIZE_FULL};
        d->view_out =
            rn_graph_write(g, p, rn_graph_create_image(g, "ldr", &id), RN_ACCESS_COLOR_WRITE);
        rn_bb_set(fc, RN_BB_LDR, d->view_out);
        if (!on) return RN_OK;
    }
    uint32_t p = rn_graph_add_pass(g, "dof scatter", record_scatter, s);
    rn_graph_pass_attach(g, p, d);
    rn_graph_read(g, p, d->half_colour, RN_ACCESS_SAMPLED_VERTEX);
    rn_graph_read(g, p, d->half_cocz, RN_ACCESS_SAMPLED_VERTEX);
    rn_graph_read(g, p, d->block, RN_ACCESS_SAMPLED_VERTEX);
    rn_graph_read(g, p, d->block_sum, RN_ACCESS_SAMPLED_VERTEX);
    rn_image_desc ld = {.format = DOF_LAYER_FORMAT, .width = 2 * d->hw, .height = d->hh};
    d->layers = rn_graph_write_clear(g, p, rn_graph_create_image(g, "dof layers", &ld),
                                     RN_ACCESS_COLOR_WRITE, (VkClearValue){0});

    p = rn_graph_add_pass(g, "dof resolve", record_resolve, s);
    rn_graph_pass_attach(g, p, d);
    rn_graph_read(g, p, d->in_hdr, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->in_depth, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p, d->layers, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_image_desc od = {.format = RN_HDR_FORMAT, .rel = RN_SIZE_FULL};
    d->out = rn_graph_write(g, p, rn_graph_create_image(g, "hdr dof", &od), RN_ACCESS_COLOR_WRITE);
    rn_bb_set(fc, RN_BB_HDR, d->out);
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) {
    dof_state *s = state;
    if (!s) return;
    rn_pipeline_destroy(&r->ctx, &s->prepare);
    rn_pipeline_destroy(&r->ctx, &s->classify);
    rn_pipeline_destroy(&r->ctx, &s->scatter);
    rn_pipeline_destroy(&r->ctx, &s->resolve);
    rn_pipeline_destroy(&r->ctx, &s->coc_view);
    rn_image_destroy(&r->ctx, &s->bokeh);
    rn_image_destroy(&r->ctx, &s->bokeh_norm);
    if (s->samp_bokeh) vkDestroySampler(r->ctx.device, s->samp_bokeh, NULL);
    free(s);
}

const rn_pass_desc rn_pass_dof = {
    .name = "dof",
    .effects = NC_FX_BIT(NC_FX_DOF),
    .views = RN_VIEW_BIT(NC_VIEW_COC),
    .reads = RN_BB_BIT(HDR) | RN_BB_BIT(DEPTH_RESOLVED),
    .writes = RN_BB_BIT(HDR) | RN_BB_BIT(LDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
