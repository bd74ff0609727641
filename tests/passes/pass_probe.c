/* pass_probe.c — a pass that exists only in the test build (nocturne_probe, tests/passes): the
 * proof that a technique is one file plus one list line (rn_test_passes.h). It claims the `rain`
 * effect and the `sss` view, which the real renderer does not implement yet, so the test
 * (tests/http/test_new_pass.py) can tell the two builds apart over HTTP:
 *   - rain on: a full-screen pass over the HDR colour that paints the top-left quarter of the
 *     frame a fixed colour (attachment clear rectangles: no shader needed), before tonemap;
 *   - view=sss: the 8-bit output cleared to PROBE_VIEW_RGBA.
 * It uses only what any pass has: the descriptor, the blackboard, the graph. */
#include "rn_pass_util.h"

typedef struct probe_data {
    rn_res target;
} probe_data;

static rn_status create(rn_renderer *r, void **state) {
    (void)r;
    static int dummy; /* no pipelines, no persistent state */
    *state = &dummy;
    return RN_OK;
}

static void record_effect(const rn_record_ctx *rc, void *state, void *data) {
    (void)state;
    const probe_data *d = data;
    rn_begin_rendering(rc, &d->target, 1, RN_GRAPH_NONE, rc->fc->width, rc->fc->height);
    VkClearAttachment ca = {.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT,
                            .colorAttachment = 0,
                            .clearValue = {.color = {.float32 = {4.f, 0.f, 4.f, 1.f}}}};
    VkClearRect rect = {{{0, 0}, {rc->fc->width / 2, rc->fc->height / 2}}, 0, 1};
    vkCmdClearAttachments(rc->cmd, 1, &ca, 1, &rect);
    vkCmdEndRendering(rc->cmd);
}

static void record_view(const rn_record_ctx *rc, void *state, void *data) {
    (void)state;
    const probe_data *d = data;
    rn_begin_rendering(rc, &d->target, 1, RN_GRAPH_NONE, rc->fc->width, rc->fc->height);
    vkCmdEndRendering(rc->cmd);
}

static rn_status declare(void *state, void *frame, rn_frame_ctx *fc) {
    (void)frame;
    rn_graph *g = fc->graph;
    if ((fc->effects & NC_FX_BIT(NC_FX_RAIN)) && fc->last_sub_frame) {
        rn_res hdr = rn_bb_get(fc, RN_BB_HDR);
        const rn_graph_resource *res = &g->resources[rn_graph_resource_of(g, hdr)];
        if (res->image.format == RN_HDR_FORMAT && !res->imported) { /* not the accumulation */
            uint32_t p = rn_graph_add_pass(g, "probe effect", record_effect, state);
            probe_data *d = rn_graph_pass_data(g, p, sizeof *d);
            if (!d) return RN_ERR_INTERNAL;
            d->target = rn_graph_write(g, p, hdr, RN_ACCESS_COLOR_RW);
            rn_bb_set(fc, RN_BB_HDR, d->target);
        }
    }
    if (fc->params->view == NC_VIEW_SSS && fc->last_sub_frame) {
        uint32_t p = rn_graph_add_pass(g, "probe view", record_view, state);
        probe_data *d = rn_graph_pass_data(g, p, sizeof *d);
        if (!d) return RN_ERR_INTERNAL;
        rn_image_desc id = {.format = RN_LDR_FORMAT, .rel = RN_SIZE_FULL};
        VkClearValue probe = {.color = {.float32 = {0.25f, 0.5f, 0.75f, 1.f}}};
        d->target = rn_graph_write_clear(g, p, rn_graph_create_image(g, "ldr", &id),
                                         RN_ACCESS_COLOR_WRITE, probe);
        rn_bb_set(fc, RN_BB_LDR, d->target);
    }
    return RN_OK;
}

static void destroy(rn_renderer *r, void *state) {
    (void)r;
    (void)state;
}

const rn_pass_desc rn_pass_probe = {
    .name = "probe",
    .effects = NC_FX_BIT(NC_FX_RAIN),
    .views = RN_VIEW_BIT(NC_VIEW_SSS),
    .reads = RN_BB_BIT(HDR),
    .writes = RN_BB_BIT(HDR) | RN_BB_BIT(LDR),
    .create = create,
    .declare = declare,
    .destroy = destroy,
};
