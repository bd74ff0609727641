/* test_render_memory.c — what the renderer keeps between frames, and how it gives it back
 * (issue 14, memory follows the largest frame ever rendered):
 * - rn_renderer_trim releases the frame graph's transients whatever the budget, and the passes'
 *   caches too only when the device memory still reserved is over it; the frames after a trim
 *   are bit-identical to those before.
 * - A frame whose transients alone are over the transient budget (768 MiB; a 3072x2048 frame
 *   needs about 950 MiB of them) releases them as soon as it is done, so what stays reserved is
 *   far below what it used; a trim then leaves as many device-memory blocks as before the frame
 *   (the empty ones go back to the driver). */
#include <malloc.h>
#include <stdint.h>
#include <stdio.h>

#include "renderer/rn_heap.h"
#include "rt_common.h"

#define MIB (1024.0 * 1024.0)

static rn_memory_stats stats(const char *what) {
    rn_memory_stats m;
    rn_renderer_memory_stats(rt_r, &m);
    printf("  %-28s %2u blocks, %7.1f MiB reserved, %7.1f MiB live, %llu transients made\n", what,
           m.device_blocks, m.bytes_reserved / MIB, m.bytes_live / MIB,
           (unsigned long long)m.transients_created);
    return m;
}

static void test_trim(void) {
    const char *q = "preset=street&width=200&height=120";
    rn_frame a, b, c;
    NC_REQUIRE(rt_render_q(&a, NULL, "%s", q));
    rn_memory_stats m0 = stats("after a frame");
    /* a budget nothing exceeds: the transients go, the passes' caches stay */
    uint64_t given = rn_renderer_trim(rt_r, UINT64_MAX);
    rn_memory_stats m1 = stats("trim, no budget");
    NC_CHECKF(m1.bytes_live < m0.bytes_live, "live bytes %.1f -> %.1f MiB: no transient released",
              m0.bytes_live / MIB, m1.bytes_live / MIB);
    NC_CHECKF(given == m0.bytes_reserved - m1.bytes_reserved, "trim says %.1f MiB given back",
              given / MIB);
    NC_REQUIRE(rt_render_q(&b, NULL, "%s", q));
    rn_memory_stats m2 = stats("the frame again");
    NC_CHECKF(m2.transients_created > m1.transients_created, "no transient made again");
    NC_CHECKF(rt_same_rgba(&a, &b), "the frame after a trim differs");
    /* a budget everything exceeds: the passes' caches go too, and every empty block */
    rn_renderer_trim(rt_r, 0);
    rn_memory_stats m3 = stats("trim, budget 0");
    NC_CHECKF(m3.bytes_live < m1.bytes_live,
              "live bytes %.1f MiB after trim(0), %.1f after trim(max): no pass cache dropped",
              m3.bytes_live / MIB, m1.bytes_live / MIB);
    NC_REQUIRE(rt_render_q(&c, NULL, "%s", q));
    stats("the frame again");
    NC_CHECKF(rt_same_rgba(&a, &c), "the frame after trim(0) differs");
    rn_frame_release(&a);
    rn_frame_release(&b);
    rn_frame_release(&c);
}

/* Host memory in use: every arena's chunks and the mmapped ones. Both, because which of the two
 * glibc serves a large block from (lavapipe's device memory, its rasteriser's bins) depends on
 * the free space its arenas happen to hold, not on what the renderer keeps: counting only the
 * arenas saw a 64 MiB device-memory block move into them after an earlier frame left a hole. */
static double heap_in_use_mib(void) {
    rn_heap_trim();
    struct mallinfo2 mi = mallinfo2(); /* every arena */
    return (mi.uordblks + mi.hblkhd) / MIB;
}

static void test_big_frame(void) {
    rn_frame f, a, b;
    const char *small = "preset=street&width=200&height=120";
    /* a switch set before the reset stays set after it: with mesh culling off every triangle
     * is drawn, which the triangle count shows */
    rn_renderer_set_mesh_cull(rt_r, false);
    NC_REQUIRE(rt_render_q(&a, NULL, "%s", small));
    rn_renderer_trim(rt_r, 0);
    rn_memory_stats m0 = stats("before");
    double heap0 = heap_in_use_mib();
    double t0 = rt_now_ms();
    NC_REQUIRE(rt_render_q(&f, NULL, "preset=closeup&width=3072&height=2048"));
    rn_memory_stats m1 = stats("after 3072x2048");
    double heap1 = heap_in_use_mib();
    printf("  3072x2048 in %.0f ms\n", rt_now_ms() - t0);
    rn_frame_release(&f);
    /* its transients (about 950 MiB) are gone: what stays is the readback buffer and scenes */
    NC_CHECKF(m1.bytes_reserved < m0.bytes_reserved + (256ull << 20),
              "%.1f MiB reserved after the frame (%.1f before): its transients were kept",
              m1.bytes_reserved / MIB, m0.bytes_reserved / MIB);
    /* the trim gives back its readback buffer, and the blocks left empty go to the driver; the
     * frame was over the transient budget, so it re-creates the device too, and the host memory
     * lavapipe's rasteriser grew for the frame goes with the old one */
    t0 = rt_now_ms();
    rn_renderer_trim(rt_r, 0);
    rn_memory_stats m2 = stats("trim, budget 0");
    double heap2 = heap_in_use_mib();
    printf("  trim in %.0f ms; heap in use %.1f MiB before the frame, %.1f after, %.1f after the "
           "trim\n",
           rt_now_ms() - t0, heap0, heap1, heap2);
    NC_CHECKF(m2.device_blocks <= m0.device_blocks && m2.bytes_reserved <= m0.bytes_reserved,
              "%u blocks, %.1f MiB reserved after the trim (%u, %.1f before the frame): empty "
              "blocks kept",
              m2.device_blocks, m2.bytes_reserved / MIB, m0.device_blocks, m0.bytes_reserved / MIB);
    NC_CHECKF(m2.device_resets == m0.device_resets + 1,
              "device re-created %u times by the trim after a frame over the budget (want 1)",
              m2.device_resets - m0.device_resets);
    NC_CHECKF(heap2 < heap0 + 32.0,
              "heap in use %.1f MiB after the trim, %.1f before the 3072x2048 frame: the driver "
              "kept what it grew",
              heap2, heap0);
    /* the renderer on its new device draws the same frames, and a trim with nothing over the
     * budget since keeps the device (a reset costs about half a second) */
    NC_REQUIRE(rt_render_q(&b, NULL, "%s", small));
    NC_CHECKF(rt_same_rgba(&a, &b), "the frame on the re-created device differs");
    NC_CHECKF(b.gbuffer_triangles == a.gbuffer_triangles,
              "%llu triangles drawn after the reset, %llu before: the mesh-cull switch was lost",
              (unsigned long long)b.gbuffer_triangles, (unsigned long long)a.gbuffer_triangles);
    rn_renderer_set_mesh_cull(rt_r, true);
    rn_renderer_trim(rt_r, 0);
    rn_memory_stats m3 = stats("trim again");
    NC_CHECKF(m3.device_resets == m2.device_resets,
              "a trim after a small frame re-created the device");
    rn_frame_release(&a);
    rn_frame_release(&b);
}

int main(void) {
    rt_begin();
    RT_RUN(test_trim);
    RT_RUN(test_big_frame);
    return rt_end();
}
