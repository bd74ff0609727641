/* rn_frame.c — one frame: camera and visible lights, the frame uniform block, then the pass list
 * in its run order (prepare once; per sub-frame declare into the frame graph, compile, record,
 * submit, wait, finish), per-pass GPU times, and the blackboard passes share while declaring. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rn_internal.h"

const char *const rn_bb_names[RN_BB_COUNT] = {
#define RN_BB_NAME(name, what) #name,
    RN_BB_SLOTS(RN_BB_NAME)
#undef RN_BB_NAME
};

static void bb_fail(rn_frame_ctx *fc, rn_bb_slot slot, const char *what) {
    const char *pass = fc->declaring ? fc->declaring->name : "?";
    rn_logf(&fc->r->ctx.log, RN_LOG_ERROR, "pass %s: %s blackboard slot %s", pass, what,
            (unsigned)slot < RN_BB_COUNT ? rn_bb_names[slot] : "?");
    if (fc->bb_error == RN_OK) fc->bb_error = RN_ERR_INTERNAL;
}

rn_res rn_bb_get(rn_frame_ctx *fc, rn_bb_slot slot) {
    if ((unsigned)slot >= RN_BB_COUNT) {
        bb_fail(fc, slot, "reads an unknown");
        return RN_GRAPH_NONE;
    }
    if (fc->declaring && !(fc->declaring->reads & (1u << slot)))
        bb_fail(fc, slot, "reads (without listing it in .reads) the");
    return fc->bb[slot];
}

void rn_bb_set(rn_frame_ctx *fc, rn_bb_slot slot, rn_res res) {
    if ((unsigned)slot >= RN_BB_COUNT) {
        bb_fail(fc, slot, "writes an unknown");
        return;
    }
    const rn_pass_desc *d = fc->declaring;
    if (d && !(d->writes & (1u << slot)))
        bb_fail(fc, slot, "writes (without listing it in .writes) the");
    /* a creator (writes, doesn't read) finding the slot set: two creators ran in one sub-frame,
     * and which one wins would depend on the order the masks do not fix */
    if (d && !(d->reads & (1u << slot)) && (fc->bb_set_mask & (1u << slot)))
        bb_fail(fc, slot, "creates the already created");
    fc->bb[slot] = res;
    fc->bb_set_mask |= 1u << slot;
}

static void fill_frame_ubo(rn_renderer *r, rn_frame_ctx *fc, uint32_t sub) {
    const rn_scene *s = &r->scenes[fc->params->scene].cpu;
    const nc_frame_params *p = fc->params;
    rn_gpu_frame *u = r->frame_ubo.mem.mapped;
    memset(u, 0, sizeof *u);
    rn_camera *c = &fc->cam;
    memcpy(u->view, c->view.m, 64);
    memcpy(u->proj, c->proj.m, 64);
    memcpy(u->view_proj, c->view_proj.m, 64);
    memcpy(u->inv_view_proj, c->inv_view_proj.m, 64);
    u->cam_pos[0] = c->pos.x, u->cam_pos[1] = c->pos.y, u->cam_pos[2] = c->pos.z;
    u->cam_pos[3] = (float)p->time_s;
    u->resolution[0] = (float)fc->width, u->resolution[1] = (float)fc->height;
    u->resolution[2] = 1.f / fc->width, u->resolution[3] = 1.f / fc->height;
    if (fc->sub_frames > 1) {
        /* Halton(2,3) sub-pixel jitter, offset by the seed so different seeds differ */
        uint32_t idx = sub + 1 + (p->seed % 64);
        float hx = 0, hy = 0, f = 0.5f;
        for (uint32_t i = idx; i; i /= 2, f *= 0.5f) hx += f * (i % 2);
        f = 1.f / 3.f;
        for (uint32_t i = idx; i; i /= 3, f /= 3.f) hy += f * (i % 3);
        u->jitter[0] = hx - 0.5f, u->jitter[1] = hy - 0.5f;
    }
    u->jitter[2] = (float)sub;
    u->jitter[3] = (float)fc->sub_frames;
    u->exposure[0] = 1.f / (1.2f * exp2f(c->ev100));
    u->exposure[1] = c->ev100;
    u->exposure[2] = c->ev100_auto ? 1.f : 0.f;
    u->exposure[3] = (fc->effects & NC_FX_BIT(NC_FX_TONEMAP)) ? 1.f : 0.f;
    for (int i = 0; i < 3; i++) {
        u->sky_zenith[i] = s->has_sky ? s->sky_zenith[i] : 0.f;
        u->sky_horizon[i] = s->has_sky ? s->sky_horizon[i] : 0.f;
        u->ambient[i] = s->ambient[i];
    }
    u->lens[0] = c->focus_m, u->lens[1] = c->fstop, u->lens[2] = c->focal_mm;
    u->lens[3] = (float)(fc->height / API_SENSOR_H_MM);
    u->flags[0] = fc->effects;
    u->flags[1] = (uint32_t)p->view;
    u->flags[3] = p->seed;
    u->near_far[0] = c->near;
    u->near_far[1] = 0.0005f;
    u->near_far[2] = r->wet_stretch > 0.f ? r->wet_stretch : (float)NC_GPU_WET_STRETCH;
    bool wet = (fc->effects & NC_FX_BIT(NC_FX_WET)) != 0;
    for (int k = 0; k < 3; k++)
        u->cam_axis[k] = -c->view.m[k * 4 + 2]; /* -(third row of the view rotation) */
    uint32_t n = 0;
    for (uint32_t li = 0; li < fc->light_count; li++, n++) {
        uint32_t i = fc->light_list[li];
        const rn_light *L = &s->lights[i];
        rn_gpu_light *g = &u->lights[n];
        memcpy(g->pos_radius, L->pos, 12);
        g->pos_radius[3] = L->radius_m;
        rn_vec3 d = rn_v3_norm(rn_v3(L->dir[0], L->dir[1], L->dir[2]));
        g->dir_type[0] = d.x, g->dir_type[1] = d.y, g->dir_type[2] = d.z;
        g->dir_type[3] = (float)(L->type == RN_LIGHT_SPOT ? NC_GPU_LIGHT_SPOT : NC_GPU_LIGHT_POINT);
        for (int k = 0; k < 3; k++) g->color[k] = L->color[k] * L->intensity_cd;
        g->color[3] = L->range_m > 0 ? L->range_m : 30.f;
        g->cone[0] = cosf(L->outer_deg * (float)M_PI / 180.f);
        g->cone[1] = cosf(L->inner_deg * (float)M_PI / 180.f);
        g->cone[2] = (float)NC_GPU_SHADOW_NONE;
        g->cone[3] = g->color[3] * (wet ? (float)NC_GPU_WET_REACH : 1.f);
        for (uint32_t k = 0; k < fc->shadow_count; k++)
            if (fc->shadow_light[k] == i) {
                g->cone[2] = (float)k;
                memcpy(g->shadow_mat, fc->shadow_mats[k].m, 64);
            }
    }
    u->flags[2] = n;
    fc->frame_ubo = r->frame_ubo.buffer;
    fc->frame_ubo_offset = 0;
}

/* Sphere against the frustum's side and near planes (Gribb-Hartmann planes of view_proj; the
 * far plane is at infinity). */
static bool sphere_visible(const rn_mat4 *vp, const float c[3], float radius) {
    const float *m = vp->m;
    for (int k = 0; k < 5; k++) {
        float pl[4];
        for (int j = 0; j < 4; j++) {
            float row3 = m[j * 4 + 3];
            float rowk = k < 4 ? m[j * 4 + (k / 2)] : m[j * 4 + 2];
            pl[j] = k < 4 ? (k % 2 ? row3 - rowk : row3 + rowk) : row3 - rowk;
        }
        float len = sqrtf(pl[0] * pl[0] + pl[1] * pl[1] + pl[2] * pl[2]);
        if (len <= 0) continue;
        float d = (pl[0] * c[0] + pl[1] * c[1] + pl[2] * c[2] + pl[3]) / len;
        if (d < -radius) return false;
    }
    return true;
}

/* Lights whose reach can touch anything in view (their range, or with wet on the further reach
 * of their reflections in wet surfaces, lighting.glsl); the rest cost nothing (no shadow map,
 * not in the per-pixel loop). */
static void select_lights(rn_renderer *r, rn_frame_ctx *fc) {
    const rn_scene *s = &r->scenes[fc->params->scene].cpu;
    bool wet = (fc->effects & NC_FX_BIT(NC_FX_WET)) != 0;
    fc->light_count = 0;
    /* those whose range reaches the view first, so they keep their place (and their shadow
     * maps) when reflected lights fill the list */
    for (int reach = 0; reach < (wet ? 2 : 1); reach++) {
        for (uint32_t i = 0; i < s->light_count && fc->light_count < RN_MAX_LIGHTS; i++) {
            const rn_light *L = &s->lights[i];
            float range = L->range_m > 0 ? L->range_m : 30.f;
            bool lit = sphere_visible(&fc->cam.view_proj, L->pos, range);
            if (reach ? lit || !sphere_visible(&fc->cam.view_proj, L->pos,
                                               range * (float)NC_GPU_WET_REACH)
                      : !lit)
                continue;
            fc->light_list[fc->light_count++] = i;
        }
        if (!reach) fc->light_lit = fc->light_count;
    }
}

/* Run one step of every available pass, in order; the first failure stops the frame. */
typedef enum { STEP_PREPARE, STEP_DECLARE, STEP_FINISH } pass_step;

static rn_status run_passes(rn_renderer *r, rn_frame_ctx *fc, pass_step step) {
    for (uint32_t i = 0; i < r->pass_count; i++) {
        const rn_pass_entry *e = &r->passes[i];
        void *frame = e->desc->frame_size ? (char *)r->frame_scratch + e->frame_offset : NULL;
        rn_status st = RN_OK;
        fc->declaring = e->desc;
        if (step == STEP_PREPARE && e->desc->prepare) st = e->desc->prepare(e->state, frame, fc);
        else if (step == STEP_DECLARE) st = e->desc->declare(e->state, frame, fc);
        else if (step == STEP_FINISH && e->desc->finish) st = e->desc->finish(e->state, frame, fc);
        fc->declaring = NULL;
        if (st == RN_OK) st = fc->bb_error;
        if (st != RN_OK) {
            rn_logf(&r->ctx.log, st == RN_ERR_INTERNAL ? RN_LOG_ERROR : RN_LOG_WARN,
                    "pass %s: %s failed: %s", e->desc->name,
                    step == STEP_PREPARE   ? "prepare"
                    : step == STEP_DECLARE ? "declare"
                                           : "finish",
                    rn_status_str(st));
            return st;
        }
    }
    return RN_OK;
}

/* One sub-frame: declare, compile, record, submit, wait, finish. */
static rn_status render_sub_frame(rn_renderer *r, rn_frame_ctx *fc, double *cpu_ms,
                                  double *gpu_wall) {
    rn_ctx *ctx = &r->ctx;
    rn_graph *g = &r->graph;
    double c0 = rn_now_ms();
    for (uint32_t k = 0; k < RN_BB_COUNT; k++) fc->bb[k] = RN_GRAPH_NONE;
    fc->bb_set_mask = 0;
    fc->last_sub_frame = fc->sub_frame + 1 == fc->sub_end;
    rn_graph_reset(g);
    rn_graph_set_frame_size(g, fc->width, fc->height);
    fill_frame_ubo(r, fc, fc->sub_frame);
    RN_TRY(run_passes(r, fc, STEP_DECLARE));
    if (!rn_graph_compile(g)) {
        rn_logf(&ctx->log, RN_LOG_ERROR, "frame graph: %s", g->error);
        return RN_ERR_INTERNAL;
    }
    RN_VK(ctx, vkResetCommandBuffer(r->cmd, 0));
    VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                   .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
    RN_VK(ctx, vkBeginCommandBuffer(r->cmd, &bi));
    rn_status st = rn_graph_vk_execute(r, fc, r->cmd);
    if (st != RN_OK) {
        vkEndCommandBuffer(r->cmd);
        return st;
    }
    /* shader writes outside the graph (counters) become visible to the host after the fence */
    VkMemoryBarrier2 hb = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2,
        .srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
        .srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT,
        .dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT,
        .dstAccessMask = VK_ACCESS_2_HOST_READ_BIT,
    };
    VkDependencyInfo hdi = {.sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO,
                            .memoryBarrierCount = 1,
                            .pMemoryBarriers = &hb};
    vkCmdPipelineBarrier2(r->cmd, &hdi);
    RN_VK(ctx, vkEndCommandBuffer(r->cmd));
    *cpu_ms += rn_now_ms() - c0;
    double s0 = rn_now_ms();
    VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO,
                       .commandBufferCount = 1,
                       .pCommandBuffers = &r->cmd};
    RN_VK(ctx, vkResetFences(ctx->device, 1, &ctx->fence));
    RN_VK(ctx, vkQueueSubmit(ctx->queue, 1, &si, ctx->fence));
    RN_TRY(rn_wait_fence(ctx));
    *gpu_wall += rn_now_ms() - s0;
    rn_logf(&ctx->log, RN_LOG_DEBUG, "sub-frame %u: record %.1f ms, execute %.1f ms", fc->sub_frame,
            s0 - c0, rn_now_ms() - s0);
    RN_TRY(rn_graph_vk_collect_times(r));
    return run_passes(r, fc, STEP_FINISH);
}

/* Sub-frames [first, last) of p's accumulate sequence; the outputs show the mean of [0, last). */
static rn_status render_range(rn_renderer *r, const nc_frame_params *p, uint32_t first,
                              uint32_t last, rn_frame *out) {
    memset(out, 0, sizeof *out);
    if (!r || !p) return RN_ERR_INVALID;
    if (r->ctx.device_lost) return RN_ERR_DEVICE_LOST;
    /* the API's own validation, so a caller that builds params by hand gets the same limits
     * (every range, every enum, finite numbers) as a request */
    api_errors e;
    api_errors_clear(&e);
    if (!api_params_validate(p, &e)) {
        rn_logf(&r->ctx.log, RN_LOG_WARN, "invalid parameters: %s (%s)",
                e.count ? e.params[0].name : "?", e.count ? e.params[0].reason : e.detail);
        return RN_ERR_INVALID;
    }
    bool msaa = (p->effects & r->implemented & NC_FX_BIT(NC_FX_MSAA)) != 0;
    const char *why = rn_view_unsupported(p);
    if (why) {
        rn_logf(&r->ctx.log, RN_LOG_WARN, "%s", why);
        return RN_ERR_UNSUPPORTED;
    }
    rn_status st = rn_gpu_scene_load(r, p->scene);
    if (st != RN_OK) return st;
    rn_frame_ctx fc = {
        .r = r,
        .params = p,
        .out = out,
        .width = (uint32_t)p->width,
        .height = (uint32_t)p->height,
        .samples = msaa ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT,
        .effects = p->effects & r->implemented,
        .sub_frames = (uint32_t)p->accumulate,
        .sub_end = last,
        .graph = &r->graph,
    };
    rn_camera_setup(&fc.cam, &r->scenes[p->scene].cpu, p, fc.width, fc.height);
    select_lights(r, &fc);
    out->width = p->width;
    out->height = p->height;
    out->samples = (int)fc.samples;
    out->ev100 = fc.cam.ev100; /* the exposure pass reports the metered one */
    if (r->frame_scratch) memset(r->frame_scratch, 0, r->frame_scratch_size);
    r->last_time_count = 0;
    double cpu_ms = 0, gpu_wall = 0;
    st = run_passes(r, &fc, STEP_PREPARE);
    for (uint32_t sub = first; st == RN_OK && sub < last; sub++) {
        /* between sub-frames the device is idle and nothing is half-recorded: the one place a
         * frame can stop early and leave every cache valid for the next */
        if (r->cancel && atomic_load(r->cancel)) {
            rn_logf(&r->ctx.log, RN_LOG_INFO, "frame cancelled before sub-frame %u of %u", sub,
                    fc.sub_frames);
            st = RN_ERR_CANCELLED;
            break;
        }
        fc.sub_frame = sub;
        st = render_sub_frame(r, &fc, &cpu_ms, &gpu_wall);
    }
    if (st != RN_OK) {
        rn_frame_release(out);
        memset(out, 0, sizeof *out);
        return st;
    }
    rn_graph_vk_trim(r);
    out->pass_count = (int)r->last_time_count;
    for (uint32_t i = 0; i < r->last_time_count; i++) {
        out->passes[i] = r->last_times[i];
        out->gpu_ms += r->last_times[i].gpu_ms;
    }
    out->frame_ms = gpu_wall;
    out->cpu_ms = cpu_ms;
    /* camera for EXR attributes: OpenEXR's matrices are row-vector (p * M), i.e. the transpose
     * of our column-major column-vector matrices, which is the same memory layout read
     * row-major. */
    memcpy(out->world_to_camera, fc.cam.view.m, 64);
    memcpy(out->world_to_ndc, fc.cam.view_proj.m, 64);
    out->cam_pos[0] = fc.cam.pos.x, out->cam_pos[1] = fc.cam.pos.y, out->cam_pos[2] = fc.cam.pos.z;
    out->fov_deg = fc.cam.fov_deg;
    out->focus_m = fc.cam.focus_m;
    out->fstop = fc.cam.fstop;
    out->focal_length_mm = fc.cam.focal_mm;
    rn_gpu_scene_report(&r->scenes[p->scene], fc.effects, out);
    return RN_OK;
}

rn_status rn_render(rn_renderer *r, const nc_frame_params *p, rn_frame *out) {
    if (r && p && p->accumulate > 1) r->accum_done = 0; /* its sub-frames overwrite the image */
    return render_range(r, p, 0, p ? (uint32_t)p->accumulate : 0, out);
}

rn_status rn_render_progressive(rn_renderer *r, const nc_frame_params *p, uint32_t first,
                                uint32_t last, rn_frame *out) {
    memset(out, 0, sizeof *out);
    if (!r || !p || last == 0 || first >= last || last > (uint32_t)p->accumulate)
        return RN_ERR_INVALID;
    char key[sizeof r->accum_key];
    if (api_params_canonical(p, key, sizeof key) < 0) return RN_ERR_INVALID;
    /* nothing to continue from (another frame used the image): the whole prefix, in one go */
    if (first > 0 && (r->accum_done != first || strcmp(key, r->accum_key) != 0)) first = 0;
    r->accum_done = 0;
    rn_status st = render_range(r, p, first, last, out);
    if (st == RN_OK && p->accumulate > 1) {
        r->accum_done = last;
        memcpy(r->accum_key, key, sizeof key);
    }
    return st;
}

void rn_renderer_set_cancel(rn_renderer *r, const atomic_bool *flag) {
    if (r) r->cancel = flag;
}

void rn_frame_release(rn_frame *f) {
    if (!f) return;
    free(f->rgba8);
    free(f->hdr);
    free(f->depth);
    free(f->normal);
    free(f->albedo);
    free(f->coc);
    f->rgba8 = NULL;
    f->hdr = f->depth = f->normal = f->albedo = f->coc = NULL;
}
