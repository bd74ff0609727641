/* test_render_progressive.c — the stream's refinement (issue 15): rn_render_progressive steps
 * through accumulate=N one sub-frame at a time on the renderer's own accumulation, each step
 * showing the mean so far, and the step that reaches N gives exactly the frame of accumulate=N;
 * a step whose accumulation was overwritten in between (another accumulated frame) starts again
 * and still gives that frame. */
#include "rt_common.h"

#define Q "preset=closeup&width=96&height=54&accumulate=4"

static void test_steps_reach_accumulate(void) {
    nc_frame_params p;
    rn_frame whole, one;
    NC_REQUIRE(rt_render_q(&whole, &p, Q));
    NC_REQUIRE(rt_render_q(&one, NULL, "preset=closeup&width=96&height=54"));
    rn_frame prev = {0};
    for (uint32_t k = 1; k <= 4; k++) {
        rn_frame f;
        rn_status st = rn_render_progressive(rt_r, &p, k - 1, k, &f);
        NC_REQUIRE(st == RN_OK);
        NC_CHECK(f.width == 96 && f.height == 54 && f.rgba8);
        /* the mean of k jittered frames: close to the single frame, never far from the end */
        long far = rt_count_diff_pixels(f.rgba8, whole.rgba8, 96, 54, 24);
        NC_CHECKF(far < 96 * 54 / 20, "step %u: %ld pixels far from accumulate=4", k, far);
        if (k > 1) NC_CHECKF(!rt_same_rgba(&f, &prev), "step %u shows what step %u did", k, k - 1);
        if (k == 4) NC_CHECKF(rt_same_rgba(&f, &whole), "the last step is not accumulate=4");
        else NC_CHECKF(!rt_same_rgba(&f, &whole), "step %u already equals accumulate=4", k);
        rn_frame_release(&prev);
        prev = f;
    }
    rn_frame_release(&prev);
    rn_frame_release(&whole);
    rn_frame_release(&one);
}

static void test_overwritten_restarts(void) {
    nc_frame_params p;
    rn_frame whole, f, other;
    NC_REQUIRE(rt_render_q(&whole, &p, Q));
    NC_REQUIRE(rn_render_progressive(rt_r, &p, 0, 2, &f) == RN_OK);
    rn_frame_release(&f);
    /* another accumulated frame of the same size uses the accumulation image in between */
    NC_REQUIRE(rt_render_q(&other, NULL, "preset=street&width=96&height=54&accumulate=2"));
    rn_frame_release(&other);
    NC_REQUIRE(rn_render_progressive(rt_r, &p, 2, 4, &f) == RN_OK);
    NC_CHECKF(rt_same_rgba(&f, &whole), "a continuation after an overwrite is not accumulate=4");
    rn_frame_release(&f);
    /* and after a cache drop */
    NC_REQUIRE(rn_render_progressive(rt_r, &p, 0, 3, &f) == RN_OK);
    rn_frame_release(&f);
    rn_renderer_drop_caches(rt_r, false);
    NC_REQUIRE(rn_render_progressive(rt_r, &p, 3, 4, &f) == RN_OK);
    NC_CHECKF(rt_same_rgba(&f, &whole), "a continuation after a cache drop is not accumulate=4");
    rn_frame_release(&f);
    rn_frame_release(&whole);
    NC_CHECK(rn_render_progressive(rt_r, &p, 4, 5, &f) == RN_ERR_INVALID);
}

int main(void) {
    rt_begin();
    RT_RUN(test_steps_reach_accumulate);
    RT_RUN(test_overwritten_restarts);
    return rt_end();
}
