/* test_passes.c — the pass list as data, without a device: rn_pass_order sorts any list by the
 * descriptors' blackboard masks (the real list keeps its order; reversed or shuffled it sorts back
 * to an order that satisfies every slot's creators -> modifiers -> readers rule; a cycle is an
 * error naming the passes), the views and their needed effects come from the descriptors
 * (rn_views_implemented, rn_view_unsupported's messages), and rn_bb_get/rn_bb_set refuse a slot
 * a descriptor does not list, and a second creator. */
#include <stdlib.h>
#include <string.h>

#include "nc_test.h"
#include "renderer/core/rn_internal.h"

static uint32_t list_len(void) {
    uint32_t n = 0;
    while (rn_pass_list[n]) n++;
    return n;
}

/* Every slot: each creator before each modifier and reader, each modifier before each reader. */
static bool order_valid(const rn_pass_desc *const *list, const uint32_t *order, uint32_t n) {
    uint32_t pos[64];
    for (uint32_t k = 0; k < n; k++) pos[order[k]] = k;
    for (uint32_t a = 0; a < n; a++)
        for (uint32_t b = 0; b < n; b++) {
            if (a == b) continue;
            uint32_t ra = list[a]->reads, wa = list[a]->writes, rb = list[b]->reads,
                     wb = list[b]->writes;
            uint32_t need = ((wa & ~ra) & rb) | ((wa & ra) & (rb & ~wb));
            if (need && pos[a] > pos[b]) {
                fprintf(stderr, "  %s must come before %s\n", list[a]->name, list[b]->name);
                return false;
            }
        }
    return true;
}

static void test_real_list_keeps_its_order(void) {
    uint32_t n = list_len(), order[64];
    char err[160];
    NC_REQUIRE(n > 10 && n <= 64);
    NC_REQUIRE(rn_pass_order(rn_pass_list, n, order, err, sizeof err));
    for (uint32_t k = 0; k < n; k++)
        NC_CHECKF(order[k] == k, "position %u: %s", k, rn_pass_list[order[k]]->name);
    NC_CHECK(order_valid(rn_pass_list, order, n));
}

/* Reversed, the sort must still put every creator first and every reader last. */
static void test_reversed_list_sorts_back(void) {
    uint32_t n = list_len(), order[64];
    const rn_pass_desc *rev[64];
    for (uint32_t i = 0; i < n; i++) rev[i] = rn_pass_list[n - 1 - i];
    char err[160];
    NC_REQUIRE(rn_pass_order(rev, n, order, err, sizeof err));
    NC_CHECK(order_valid(rev, order, n));
    /* the shadow maps and the G-buffer come before lighting, readback after tonemap */
    uint32_t pos[64];
    for (uint32_t k = 0; k < n; k++) pos[order[k]] = k;
    int shadow = -1, gbuf = -1, light = -1, tone = -1, rb = -1;
    for (uint32_t i = 0; i < n; i++) {
        const char *nm = rev[i]->name;
        if (!strcmp(nm, "shadow")) shadow = (int)pos[i];
        if (!strcmp(nm, "gbuffer")) gbuf = (int)pos[i];
        if (!strcmp(nm, "lighting")) light = (int)pos[i];
        if (!strcmp(nm, "tonemap")) tone = (int)pos[i];
        if (!strcmp(nm, "readback")) rb = (int)pos[i];
    }
    NC_CHECK(shadow >= 0 && gbuf >= 0 && light >= 0 && tone >= 0 && rb >= 0);
    NC_CHECK(shadow < light && gbuf < light && light < tone && tone < rb);
}

static rn_status nop_declare(void *s, void *f, rn_frame_ctx *fc) {
    (void)s, (void)f, (void)fc;
    return RN_OK;
}

static void test_synthetic(void) {
    /* a new pass appended at the end of a list, modifying HDR, lands before HDR's readers */
    rn_pass_desc lit = {.name = "lit", .writes = RN_BB_BIT(HDR), .declare = nop_declare};
    rn_pass_desc tone = {.name = "tone", .reads = RN_BB_BIT(HDR), .writes = RN_BB_BIT(LDR)};
    rn_pass_desc rb = {.name = "rb", .reads = RN_BB_BIT(LDR) | RN_BB_BIT(HDR)};
    rn_pass_desc fx = {.name = "fx", .reads = RN_BB_BIT(HDR), .writes = RN_BB_BIT(HDR)};
    const rn_pass_desc *l1[] = {&rb, &tone, &lit, &fx};
    uint32_t order[4];
    char err[160];
    NC_REQUIRE(rn_pass_order(l1, 4, order, err, sizeof err));
    NC_CHECK(order[0] == 2 && order[1] == 3 && order[2] == 1 && order[3] == 0);
    /* two modifiers of one slot keep their list order */
    rn_pass_desc fx2 = {.name = "fx2", .reads = RN_BB_BIT(HDR), .writes = RN_BB_BIT(HDR)};
    const rn_pass_desc *l2[] = {&fx2, &lit, &fx};
    NC_REQUIRE(rn_pass_order(l2, 3, order, err, sizeof err));
    NC_CHECK(order[0] == 1 && order[1] == 0 && order[2] == 2);
    /* a cycle: a creates X read by b, b creates Y read by a */
    rn_pass_desc a = {.name = "a", .reads = RN_BB_BIT(LDR), .writes = RN_BB_BIT(HDR)};
    rn_pass_desc b = {.name = "b", .reads = RN_BB_BIT(HDR), .writes = RN_BB_BIT(LDR)};
    const rn_pass_desc *l3[] = {&a, &b};
    NC_CHECK(!rn_pass_order(l3, 2, order, err, sizeof err));
    NC_CHECKF(strstr(err, "cycle") && strstr(err, " a") && strstr(err, " b"), "%s", err);
}

static void test_views_from_the_list(void) {
    uint32_t v = rn_views_implemented();
    NC_CHECK(v & RN_VIEW_BIT(NC_VIEW_FINAL));
    NC_CHECK(v & RN_VIEW_BIT(NC_VIEW_COC));
    NC_CHECK(v & RN_VIEW_BIT(NC_VIEW_EDGES));
    NC_CHECK(!(v & RN_VIEW_BIT(NC_VIEW_SSS)));
    NC_CHECK(v & RN_VIEW_BIT(NC_VIEW_REFLECTIONS));
    NC_CHECK(rn_view_effects_needed(NC_VIEW_EDGES) == NC_FX_BIT(NC_FX_MSAA));
    NC_CHECK(rn_view_effects_needed(NC_VIEW_FINAL) == 0);
    nc_frame_params p;
    api_params_defaults(&p);
    p.view = NC_VIEW_EDGES;
    NC_CHECK(rn_view_unsupported(&p) == NULL);
    p.effects &= ~NC_FX_BIT(NC_FX_MSAA);
    const char *why = rn_view_unsupported(&p);
    NC_CHECKF(why && strstr(why, "'edges'") && strstr(why, "msaa"), "%s", why ? why : "NULL");
    p.view = NC_VIEW_SSS;
    why = rn_view_unsupported(&p);
    NC_CHECKF(why && strstr(why, "'sss'") && strstr(why, "not implemented"), "%s",
              why ? why : "NULL");
    /* each view is drawn by at most one pass (else which one draws it would depend on order) */
    for (int view = 0; view < NC_VIEW_COUNT; view++) {
        int owners = 0;
        for (uint32_t i = 0; rn_pass_list[i]; i++) owners += !!(rn_pass_list[i]->views >> view & 1);
        NC_CHECKF(owners <= 1, "view %s drawn by %d passes", nc_view_names[view], owners);
    }
}

static void quiet(void *u, rn_log_level l, const char *m) { (void)u, (void)l, (void)m; }

static void test_blackboard_checks(void) {
    rn_renderer *r = calloc(1, sizeof *r);
    NC_REQUIRE(r);
    r->ctx.log.fn = quiet;
    rn_pass_desc creator = {.name = "creator", .writes = RN_BB_BIT(HDR)};
    rn_pass_desc modifier = {.name = "modifier", .reads = RN_BB_BIT(HDR), .writes = RN_BB_BIT(HDR)};
    rn_frame_ctx fc = {.r = r};
    for (int k = 0; k < RN_BB_COUNT; k++) fc.bb[k] = RN_GRAPH_NONE;
    fc.declaring = &creator;
    rn_bb_set(&fc, RN_BB_HDR, 7);
    NC_CHECK(fc.bb_error == RN_OK && fc.bb[RN_BB_HDR] == 7);
    fc.declaring = &modifier;
    NC_CHECK(rn_bb_get(&fc, RN_BB_HDR) == 7);
    rn_bb_set(&fc, RN_BB_HDR, 8);
    NC_CHECK(fc.bb_error == RN_OK);
    /* reading a slot not in .reads */
    rn_bb_get(&fc, RN_BB_DEPTH);
    NC_CHECK(fc.bb_error == RN_ERR_INTERNAL);
    fc.bb_error = RN_OK;
    /* writing a slot not in .writes */
    rn_bb_set(&fc, RN_BB_LDR, 9);
    NC_CHECK(fc.bb_error == RN_ERR_INTERNAL);
    fc.bb_error = RN_OK;
    /* a second creator in one sub-frame */
    fc.declaring = &creator;
    rn_bb_set(&fc, RN_BB_HDR, 10);
    NC_CHECK(fc.bb_error == RN_ERR_INTERNAL);
    free(r);
}

int main(void) {
    NC_RUN(test_real_list_keeps_its_order);
    NC_RUN(test_reversed_list_sorts_back);
    NC_RUN(test_synthetic);
    NC_RUN(test_views_from_the_list);
    NC_RUN(test_blackboard_checks);
    return nc_test_finish();
}
