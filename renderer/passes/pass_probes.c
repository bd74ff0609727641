/* pass_probes.c — image-based lighting from the scene (ibl): the reflection probes the lighting
 * reads (reflections.glsl's cubemap fill, lighting_body.glsl's irradiance), built before a
 * frame runs, not during one. The first frame with ibl of a scene with probes
 * (rn_scene.probe_pos), and the first after a cache drop or a device reset (they are device
 * state), captures the scene from each probe with the renderer's own frame path: six 90-degree
 * square frames per probe, NC_GPU_PROBE_FACE pixels, shadows, the wet materials and msaa on
 * (anti-aliased edges; the 4x pipelines most frames use anyway), depth of field, tonemapping and
 * every reflection off, without the lens flares (the
 * camera's, not the scene's: rn_renderer.scene_capture), read back as HDR floats. So the
 * capture is the scene as lit — lamps, windows, the neon sign and the sky — with nothing drawn
 * twice a different way; the cost is six small frames' overhead per probe, once.
 * Each cube is then prefiltered on the CPU into NC_GPU_PROBE_MIPS levels of Phong lobes
 * (rn_cubemap.c; powers in gpu_shared.h), its irradiance projected into 9 SH coefficients and
 * evaluated into a second cube per probe (every level: the irradiance over pi toward each
 * texel's direction), and all uploaded: a cube-array image (6 layers a cube; cubes 0..count-1
 * the prefiltered radiance, level 0 the capture; cubes count..2count-1 the irradiance) and a
 * host-visible buffer of positions, the parallax box and SH (rn_gpu_probes). The lighting reads
 * the irradiance with one filtered lookup a probe: the SH9 sum over two probes was 18 vec4
 * gathers a sample on llvmpipe, about 80 ms of the 1280x720 street's lighting. Every frame's
 * declare imports them into the graph as the PROBES / PROBE_DATA slots: the scene's probes where
 * built, else an empty cube and a buffer saying "no probes" (the lighting's sky fill). */
#include <math.h>
#include <string.h>

#include "rn_cubemap.h"
#include "rn_pass_util.h"

#define PROBE_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT
_Static_assert(NC_GPU_PROBE_IRR_LOD < NC_GPU_PROBE_MIPS, "the irradiance level exists");
/* The brightest radiance (cd/m^2) a capture's texel adds to the irradiance. The light sources'
 * own glass (the lamps: 24000) is their analytic lights', which the lighting adds itself,
 * shadowed; counted again through the SH it would light every surface a second time,
 * unshadowed, and ring (SH9 cannot hold a 2-degree source). The brightest emitter that is no
 * light, the neon (650), counts whole. The reflections keep the lamps whole. */
#define PROBE_IRRADIANCE_MAX 1000.f

typedef struct probes_state {
    rn_image cubes; /* the scene's: 2 cubes a probe (radiance, irradiance), NC_GPU_PROBE_MIPS
                     * levels, sampled layout */
    rn_buffer data; /* its rn_gpu_probes (host-visible) */
    int scene;      /* the scene cubes/data show, -1 none */
    rn_image empty; /* one black 1-texel cube: what the lighting samples without probes */
    rn_buffer none; /* rn_gpu_probes with no probes */
    bool capturing; /* scene_build is rendering its captures (their frames must not recurse) */
    rn_probe_info info;
} probes_state;

extern const rn_pass_desc rn_pass_probes;

/* IEEE half from float, rounded to nearest even; beyond the half range it saturates to the
 * largest finite half (a capture holds no infinities to keep). */
static uint16_t half_of(float f) {
    uint32_t x;
    memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u, e = (x >> 23) & 0xffu, m = x & 0x7fffffu;
    if (e == 0xff) return (uint16_t)(sign | (m ? 0x7e00u : 0x7bffu));
    int he = (int)e - 127 + 15;
    if (he >= 31) return (uint16_t)(sign | 0x7bffu);
    if (he <= 0) {
        if (he < -10) return (uint16_t)sign;
        m |= 0x800000u;
        uint32_t shift = (uint32_t)(14 - he), hm = m >> shift, rem = m & ((1u << shift) - 1u);
        uint32_t half = 1u << (shift - 1);
        if (rem > half || (rem == half && (hm & 1u))) hm++;
        return (uint16_t)(sign | hm);
    }
    uint32_t hm = m >> 13, rem = m & 0x1fffu;
    uint32_t h = sign | ((uint32_t)he << 10) | hm;
    if (rem > 0x1000u || (rem == 0x1000u && (hm & 1u))) h++; /* may carry into the exponent */
    if ((h & 0x7fffu) >= 0x7c00u) h = sign | 0x7bffu;
    return (uint16_t)h;
}

static float float_of(uint16_t h) {
    uint32_t s = (h >> 15) & 1u, e = (h >> 10) & 31u, m = h & 1023u;
    float v = e == 0    ? ldexpf((float)m, -24)
              : e == 31 ? INFINITY
                        : ldexpf((float)(m | 1024u), (int)e - 25);
    return s ? -v : v;
}

static void release_probes(rn_renderer *r, probes_state *s) {
    rn_image_destroy(&r->ctx, &s->cubes);
    rn_buffer_destroy(&r->ctx, &s->data);
    s->scene = -1;
}

static void drop_caches(rn_renderer *r, void *state) { release_probes(r, state); }

static void destroy(rn_renderer *r, void *state) {
    probes_state *s = state;
    if (!s) return;
    release_probes(r, s);
    rn_image_destroy(&r->ctx, &s->empty);
    rn_buffer_destroy(&r->ctx, &s->none);
    free(s);
}

static rn_status make_data_buffer(rn_ctx *ctx, const char *name, rn_buffer *b) {
    RN_TRY(rn_buffer_create(
        ctx, sizeof(rn_gpu_probes), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, name, b));
    memset(b->mem.mapped, 0, sizeof(rn_gpu_probes));
    return RN_OK;
}

static rn_status create(rn_renderer *r, void **state) {
    probes_state *s = rn_calloc(1, sizeof *s);
    if (!s) return RN_ERR_NO_MEMORY;
    s->scene = -1;
    rn_ctx *ctx = &r->ctx;
    rn_status st;
    rn_image_desc d = {.format = PROBE_FORMAT, .width = 1, .height = 1, .layers = 6};
    if ((st = rn_image_create_cubes(ctx, &d,
                                    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                    "probe cubes (none)", &s->empty)) != RN_OK)
        goto fail;
    if ((st = make_data_buffer(ctx, "probe data (none)", &s->none)) != RN_OK) goto fail;
    VkCommandBuffer cmd;
    if ((st = rn_cmd_begin_once(ctx, &cmd)) != RN_OK) goto fail;
    rn_cmd_image_barrier(cmd, &s->empty, VK_PIPELINE_STAGE_2_NONE, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                         VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkClearColorValue black = {{0, 0, 0, 0}};
    VkImageSubresourceRange all = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 6};
    vkCmdClearColorImage(cmd, s->empty.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &black, 1,
                         &all);
    rn_cmd_image_barrier(cmd, &s->empty, VK_PIPELINE_STAGE_2_CLEAR_BIT,
                         VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                         VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_READ_BIT,
                         VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    if ((st = rn_cmd_end_once(ctx, cmd)) != RN_OK) goto fail;
    *state = s;
    return RN_OK;
fail:
    destroy(r, s);
    return st;
}

/* Capture face f of the probe at pos into dst (n x n RGBA, rn_cubemap.h's layout). The frame's
 * camera looks along the face's axis with up +y (+-z for the up and down faces: rn_m4_look_at's
 * fallback); its image is the face up to a mirror in x and/or y, read off the camera's axes. */
static rn_status capture_face(rn_renderer *r, nc_frame_params *p, const float pos[3], uint32_t f,
                              uint32_t n, float *dst) {
    float axis[3], right[3], down[3];
    rn_cube_dir(f, 0, 0, axis);
    rn_cube_dir(f, 1, 0, right); /* axis + the face's s direction (unnormalised: 1/sqrt 2) */
    rn_cube_dir(f, 0, 1, down);
    for (int k = 0; k < 3; k++) {
        p->cam_pos[k] = pos[k];
        p->cam_target[k] = pos[k] + axis[k];
    }
    rn_frame fr;
    RN_TRY(rn_render(r, p, &fr));
    rn_status st = RN_OK;
    if (NEVER(!fr.hdr || fr.width != (int)n || fr.height != (int)n)) {
        st = RN_ERR_INTERNAL;
        goto done;
    }
    /* the view matrix's rows: camera right and up (world_to_camera is its memory) */
    const float *v = fr.world_to_camera;
    float cr[3] = {v[0], v[4], v[8]}, cu[3] = {v[1], v[5], v[9]}, dr = 0, du = 0;
    for (int k = 0; k < 3; k++) {
        dr += cr[k] * (right[k] - axis[k]);
        du += cu[k] * (down[k] - axis[k]);
    }
    bool flip_x = dr<0, flip_y = du> 0; /* image row 0 is the camera's up side */
    for (uint32_t y = 0; y < n; y++)
        for (uint32_t x = 0; x < n; x++) {
            uint32_t sx = flip_x ? n - 1 - x : x, sy = flip_y ? n - 1 - y : y;
            const float *src = fr.hdr + ((size_t)sy * n + sx) * 4;
            float *o = dst + ((size_t)y * n + x) * 4;
            for (int k = 0; k < 3; k++) o[k] = isfinite(src[k]) ? fmaxf(src[k], 0.f) : 0.f;
            o[3] = 1.f;
        }
done:
    rn_frame_release(&fr);
    return st;
}

/* Every level of every cube (chain: count chains of rn_cube_chain_floats) into s->cubes. */
static rn_status upload(rn_renderer *r, probes_state *s, const float *chain, uint32_t count) {
    rn_ctx *ctx = &r->ctx;
    const uint32_t n = NC_GPU_PROBE_FACE, levels = NC_GPU_PROBE_MIPS;
    size_t per = rn_cube_chain_floats(n, levels);
    rn_buffer staging;
    RN_TRY(
        rn_buffer_create(ctx, per * count * 2, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                         "probe upload", &staging));
    uint16_t *h = staging.mem.mapped;
    for (size_t i = 0; i < per * count; i++) h[i] = half_of(chain[i]);
    VkBufferImageCopy regions[2 * NC_GPU_MAX_PROBES * NC_GPU_PROBE_MIPS];
    uint32_t nr = 0;
    for (uint32_t p = 0; p < count; p++)
        for (uint32_t l = 0; l < levels; l++)
            regions[nr++] = (VkBufferImageCopy){
                .bufferOffset = (p * per + rn_cube_level_offset(n, l)) * 2,
                .imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, l, 6 * p, 6},
                .imageExtent = {n >> l, n >> l, 1},
            };
    VkCommandBuffer cmd;
    rn_status st = rn_cmd_begin_once(ctx, &cmd);
    if (st == RN_OK) {
        rn_cmd_image_barrier(cmd, &s->cubes, VK_PIPELINE_STAGE_2_NONE, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                             VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                             VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
        vkCmdCopyBufferToImage(cmd, staging.buffer, s->cubes.image,
                               VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, nr, regions);
        rn_cmd_image_barrier(cmd, &s->cubes, VK_PIPELINE_STAGE_2_COPY_BIT,
                             VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                             VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_READ_BIT,
                             VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        st = rn_cmd_end_once(ctx, cmd);
    }
    rn_buffer_destroy(ctx, &staging);
    return st;
}

/* The irradiance cube of SH sh: every texel of every level the irradiance over pi toward its
 * direction (rn_sh9_eval, clamped at 0: SH9 rings below 0 behind a bright source). */
static void irradiance_cube(const float sh[9][3], uint32_t n, uint32_t levels, float *chain) {
    for (uint32_t l = 0; l < levels; l++) {
        uint32_t m = n >> l;
        float *lv = chain + rn_cube_level_offset(n, l);
        for (uint32_t f = 0; f < 6; f++)
            for (uint32_t y = 0; y < m; y++)
                for (uint32_t x = 0; x < m; x++) {
                    float d[3], e[3];
                    rn_cube_texel_dir(f, x, y, m, d);
                    rn_sh9_eval(sh, d, e);
                    float *t = lv + (((size_t)f * m + y) * m + x) * 4;
                    for (int j = 0; j < 3; j++) t[j] = e[j] > 0.f ? e[j] : 0.f;
                    t[3] = 1.f;
                }
    }
}

/* Capture, prefilter and upload the probes of scene id (s->capturing set meanwhile). */
static rn_status build(rn_renderer *r, probes_state *s, nc_scene_id id) {
    const rn_scene *sc = &r->scenes[id].cpu;
    const uint32_t n = NC_GPU_PROBE_FACE, levels = NC_GPU_PROBE_MIPS;
    uint32_t count = sc->probe_count < NC_GPU_MAX_PROBES ? sc->probe_count : NC_GPU_MAX_PROBES;
    size_t per = rn_cube_chain_floats(n, levels);
    double t0 = rn_now_ms();
    release_probes(r, s);
    float *chain = rn_malloc(per * 2 * count * sizeof(float));
    if (!chain) return RN_ERR_NO_MEMORY;
    nc_frame_params p;
    api_params_defaults(&p);
    p.width = p.height = (int32_t)n;
    p.scene = id;
    p.has_cam_pos = p.has_cam_target = p.has_fov = true;
    p.fov_deg = 90.0;
    p.has_ev100 = true; /* the HDR readback is radiance; exposure only keeps validation quiet */
    p.ev100 = 0.0;
    p.effects = NC_FX_BIT(NC_FX_SHADOWS) | NC_FX_BIT(NC_FX_WET) | NC_FX_BIT(NC_FX_MSAA);
    p.format = NC_FORMAT_EXR;
    p.exr_layers = NC_LAYER_RGBA;
    rn_status st = RN_OK;
    s->capturing = r->scene_capture = true;
    for (uint32_t i = 0; i < count && st == RN_OK; i++)
        for (uint32_t f = 0; f < 6 && st == RN_OK; f++)
            st = capture_face(r, &p, sc->probe_pos[i], f, n,
                              chain + i * per + (size_t)f * n * n * 4);
    s->capturing = r->scene_capture = false;
    double t1 = rn_now_ms();
    rn_gpu_probes gp;
    memset(&gp, 0, sizeof gp);
    for (uint32_t i = 0; i < count && st == RN_OK; i++) {
        st = rn_cube_prefilter(chain + i * per, n, levels);
        float sh[9][3];
        rn_cube_sh9_irradiance(chain + i * per, n, PROBE_IRRADIANCE_MAX, sh);
        for (int k = 0; k < 9; k++) memcpy(gp.sh[i * 9 + k], sh[k], 12);
        memcpy(gp.pos[i], sc->probe_pos[i], 12);
        memcpy(s->info.sh[i], sh, sizeof sh);
        memcpy(s->info.pos[i], sc->probe_pos[i], 12);
        irradiance_cube(sh, n, levels, chain + (count + i) * per);
    }
    double t2 = rn_now_ms();
    if (st == RN_OK) {
        rn_image_desc d = {
            .format = PROBE_FORMAT, .width = n, .height = n, .layers = 12 * count, .mips = levels};
        st = rn_image_create_cubes(&r->ctx, &d,
                                   VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                       VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                   "probe cubes", &s->cubes);
    }
    if (st == RN_OK) st = upload(r, s, chain, 2 * count);
    if (st == RN_OK) st = make_data_buffer(&r->ctx, "probe data", &s->data);
    free(chain);
    if (st != RN_OK) {
        release_probes(r, s);
        return st;
    }
    gp.info[0] = count, gp.info[1] = levels, gp.info[2] = n;
    memcpy(gp.box_min, sc->probe_box_min, 12);
    memcpy(gp.box_max, sc->probe_box_max, 12);
    memcpy(s->data.mem.mapped, &gp, sizeof gp);
    s->scene = (int)id;
    s->info.count = count, s->info.face = n, s->info.levels = levels;
    s->info.irradiance_max = PROBE_IRRADIANCE_MAX;
    s->info.capture_ms = t1 - t0;
    s->info.prefilter_ms = t2 - t1;
    s->info.build_ms = rn_now_ms() - t0;
    s->info.builds++;
    rn_logf(&r->ctx.log, RN_LOG_INFO,
            "reflection probes: %u x 6 faces of %u px captured in %.0f ms, prefiltered (%u "
            "levels) and SH in %.0f ms, %.0f ms in all",
            count, n, s->info.capture_ms, levels, s->info.prefilter_ms, s->info.build_ms);
    return RN_OK;
}

static rn_status scene_build(rn_renderer *r, void *state, const nc_frame_params *p) {
    probes_state *s = state;
    if (s->capturing || !(p->effects & r->implemented & NC_FX_BIT(NC_FX_IBL))) return RN_OK;
    if (s->scene == (int)p->scene || !r->scenes[p->scene].cpu.probe_count) return RN_OK;
    /* not from a scene on stand-in textures (rn_scene_gpu.c): the probes would keep them after
     * the textures load, and each capture frame would try the upload again, so a degraded
     * request could turn full halfway through its captures. The frame reflects the sky and
     * says ibl is missing (declare); the first frame with the textures builds them. */
    if (r->scenes[p->scene].textures_missing) return RN_OK;
    return build(r, s, p->scene);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    probes_state *s = state;
    bool on = (fc->effects & NC_FX_BIT(NC_FX_IBL)) && s->scene == (int)fc->params->scene;
    /* asked for, the scene has probes, and they could not be built (stand-in textures) */
    if ((fc->effects & NC_FX_BIT(NC_FX_IBL)) && !on && !s->capturing &&
        fc->r->scenes[fc->params->scene].cpu.probe_count)
        fc->out->effects_missing |= NC_FX_BIT(NC_FX_IBL);
    rn_image *img = on ? &s->cubes : &s->empty;
    rn_buffer *buf = on ? &s->data : &s->none;
    rn_bb_set(fc, RN_BB_PROBES,
              rn_graph_import_image(fc->graph, "probe cubes", &img->desc, img,
                                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL));
    rn_bb_set(fc, RN_BB_PROBE_DATA,
              rn_graph_import_buffer(fc->graph, "probe data", buf->size, buf));
    return RN_OK;
}

static probes_state *state_of(rn_renderer *r) {
    for (uint32_t i = 0; r && i < r->pass_count; i++)
        if (r->passes[i].desc == &rn_pass_probes) return r->passes[i].state;
    return NULL;
}

rn_status rn_renderer_probes(rn_renderer *r, nc_scene_id scene, rn_probe_info *info) {
    memset(info, 0, sizeof *info);
    probes_state *s = state_of(r);
    if (!s || (unsigned)scene >= NC_SCENE_COUNT) return RN_ERR_INVALID;
    if (r->ctx.device_lost) return RN_ERR_DEVICE_LOST;
    RN_TRY(rn_gpu_scene_load(r, scene));
    nc_frame_params p;
    api_params_defaults(&p);
    p.scene = scene;
    RN_TRY(scene_build(r, s, &p));
    *info = s->info;
    if (s->scene != (int)scene) info->count = 0;
    return RN_OK;
}

rn_status rn_renderer_probe_level(rn_renderer *r, uint32_t probe, uint32_t level, float **out) {
    *out = NULL;
    probes_state *s = state_of(r);
    if (!s || s->scene < 0 || probe >= 2 * s->info.count || level >= s->info.levels)
        return RN_ERR_INVALID;
    rn_ctx *ctx = &r->ctx;
    uint32_t m = s->info.face >> level;
    size_t texels = (size_t)6 * m * m;
    rn_buffer b;
    RN_TRY(
        rn_buffer_create(ctx, texels * 8, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                         "probe readback", &b));
    VkCommandBuffer cmd;
    rn_status st = rn_cmd_begin_once(ctx, &cmd);
    if (st == RN_OK) {
        rn_cmd_image_barrier(cmd, &s->cubes, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, 0,
                             VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                             VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
        VkBufferImageCopy c = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 6 * probe, 6},
                               .imageExtent = {m, m, 1}};
        vkCmdCopyImageToBuffer(cmd, s->cubes.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, b.buffer,
                               1, &c);
        rn_cmd_image_barrier(cmd, &s->cubes, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                             VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                             VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_SHADER_READ_BIT,
                             VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
        VkBufferMemoryBarrier2 hb = {.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2,
                                     .srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT,
                                     .srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                     .dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT,
                                     .dstAccessMask = VK_ACCESS_2_HOST_READ_BIT,
                                     .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                     .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                     .buffer = b.buffer,
                                     .size = VK_WHOLE_SIZE};
        VkDependencyInfo di = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                               .bufferMemoryBarrierCount = 1,
                               .pBufferMemoryBarriers = &hb};
        vkCmdPipelineBarrier2(cmd, &di);
        st = rn_cmd_end_once(ctx, cmd);
    }
    float *f = st == RN_OK ? rn_malloc(texels * 4 * sizeof(float)) : NULL;
    if (st == RN_OK && !f) st = RN_ERR_NO_MEMORY;
    if (f) {
        const uint16_t *h = b.mem.mapped;
        for (size_t i = 0; i < texels * 4; i++) f[i] = float_of(h[i]);
    }
    rn_buffer_destroy(ctx, &b);
    *out = f;
    return st;
}

const rn_pass_desc rn_pass_probes = {
    .name = "probes",
    .effects = NC_FX_BIT(NC_FX_IBL),
    .writes = RN_BB_BIT(PROBES) | RN_BB_BIT(PROBE_DATA),
    .create = create,
    .scene_build = scene_build,
    .declare = declare,
    .drop_caches = drop_caches,
    .destroy = destroy,
};
