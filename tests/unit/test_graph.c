/* test_graph.c — unit tests of the frame-graph compiler (renderer/core/rn_graph.c), CPU only.
 *
 * Exact expectations for small graphs (order, culling, every barrier field, slots), plus an
 * independent checker run on every compiled graph: it replays the barriers and verifies that
 * each access finds its resource in the right layout, ordered after (and seeing) the last
 * write, that writes wait for earlier reads, and that aliases never overlap; the load/store
 * ops and layouts derived for every attachment access (clear / load / don't-care; store when a
 * kept pass reads the version, for outputs and imports' final contents, else don't-care;
 * read-only depth); images sized relative to the frame (rounding up, aliasing); and the dump
 * of a compiled graph (text and dot), with those ops and sizes.
 */
#include "renderer/core/rn_graph.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nc_test.h"

#define ST_COLOR VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT
#define ST_TESTS                                                                                   \
    (VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT)
#define ST_FRAG VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT
#define ST_COMP VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
#define ST_XFER VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT
#define ST_ALL VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT
#define ST_VTX VK_PIPELINE_STAGE_2_VERTEX_INPUT_BIT
#define ST_UNI (VK_PIPELINE_STAGE_2_PRE_RASTERIZATION_SHADERS_BIT | ST_FRAG | ST_COMP)
#define AC_CW VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT
#define AC_CR VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT
#define AC_DSR VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT
#define AC_DSW VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT
#define AC_SAMP VK_ACCESS_2_SHADER_SAMPLED_READ_BIT
#define AC_STR VK_ACCESS_2_SHADER_STORAGE_READ_BIT
#define AC_STW VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT
#define AC_TR VK_ACCESS_2_TRANSFER_READ_BIT
#define AC_TW VK_ACCESS_2_TRANSFER_WRITE_BIT
#define AC_MW VK_ACCESS_2_MEMORY_WRITE_BIT
#define AC_MR VK_ACCESS_2_MEMORY_READ_BIT
#define AC_VTX (VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_INDEX_READ_BIT)
#define L_UNDEF VK_IMAGE_LAYOUT_UNDEFINED
#define L_COLOR VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL
#define L_DS VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL
#define L_DSRO VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL
#define L_SRO VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL
#define L_GEN VK_IMAGE_LAYOUT_GENERAL
#define L_TSRC VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL
#define L_TDST VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL

#define WRITE_BITS (AC_CW | AC_DSW | AC_STW | AC_TW | AC_MW | VK_ACCESS_2_SHADER_WRITE_BIT)

/* The graph is ~300 KB: keep it off the stack. */
static rn_graph G;

static const rn_image_desc RGBA8 = {VK_FORMAT_R8G8B8A8_UNORM, 640, 360, 0, 0, 0, RN_SIZE_ABSOLUTE};
static const rn_image_desc RGBA16F = {
    VK_FORMAT_R16G16B16A16_SFLOAT, 640, 360, 1, 1, VK_SAMPLE_COUNT_1_BIT, RN_SIZE_ABSOLUTE};
static const rn_image_desc R32U = {VK_FORMAT_R32_UINT, 640, 360, 0, 0, 0, RN_SIZE_ABSOLUTE};
static const rn_image_desc DEPTH = {
    VK_FORMAT_D32_SFLOAT_S8_UINT, 640, 360, 0, 0, 0, RN_SIZE_ABSOLUTE};
static const rn_image_desc SHADOW = {VK_FORMAT_D32_SFLOAT, 1024, 1024, 0, 0, 0, RN_SIZE_ABSOLUTE};
static const rn_image_desc RGBA8_MS = {
    VK_FORMAT_R8G8B8A8_UNORM, 640, 360, 0, 0, VK_SAMPLE_COUNT_4_BIT, RN_SIZE_ABSOLUTE};
static const rn_image_desc RGBA16F_MS = {
    VK_FORMAT_R16G16B16A16_SFLOAT, 640, 360, 0, 0, VK_SAMPLE_COUNT_4_BIT, RN_SIZE_ABSOLUTE};
static const rn_image_desc DEPTH_MS = {
    VK_FORMAT_D32_SFLOAT_S8_UINT, 640, 360, 0, 0, VK_SAMPLE_COUNT_4_BIT, RN_SIZE_ABSOLUTE};

/* ---------------------------------------------------------------------------------------------
 * Helpers
 * ------------------------------------------------------------------------------------------- */

static uint32_t position_of(const rn_graph *g, uint32_t pass) {
    for (uint32_t o = 0; o < g->order_count; o++)
        if (g->order[o] == pass) return o;
    return RN_GRAPH_NONE;
}

static const rn_barrier *find_barrier(const rn_graph *g, uint32_t pass, uint32_t res) {
    const rn_barrier *found = NULL;
    for (uint32_t i = 0; i < g->passes[pass].barrier_count; i++) {
        if (g->passes[pass].barriers[i].resource != res) continue;
        if (found) {
            fprintf(stderr, "  two barriers for resource %u in pass '%s'\n", res,
                    g->passes[pass].name);
            return NULL;
        }
        found = &g->passes[pass].barriers[i];
    }
    return found;
}

static bool barrier_is(const rn_barrier *b, VkPipelineStageFlags2 ss, VkAccessFlags2 sa,
                       VkPipelineStageFlags2 ds, VkAccessFlags2 da, VkImageLayout ol,
                       VkImageLayout nl) {
    if (!b) {
        fprintf(stderr, "  barrier missing\n");
        return false;
    }
    bool ok = b->src_stage == ss && b->src_access == sa && b->dst_stage == ds &&
              b->dst_access == da && b->old_layout == ol && b->new_layout == nl;
    if (!ok)
        fprintf(stderr,
                "  barrier res %u: src %#llx/%#llx dst %#llx/%#llx layout %d->%d; expected "
                "%#llx/%#llx %#llx/%#llx %d->%d\n",
                b->resource, (unsigned long long)b->src_stage, (unsigned long long)b->src_access,
                (unsigned long long)b->dst_stage, (unsigned long long)b->dst_access,
                (int)b->old_layout, (int)b->new_layout, (unsigned long long)ss,
                (unsigned long long)sa, (unsigned long long)ds, (unsigned long long)da, (int)ol,
                (int)nl);
    return ok;
}

#define EXPECT_BARRIER(g, pass, res, ss, sa, ds, da, ol, nl)                                       \
    NC_CHECK(barrier_is(find_barrier((g), (pass), (res)), (ss), (sa), (ds), (da), (ol), (nl)))

static bool is_depth_format(VkFormat f) {
    return f == VK_FORMAT_D16_UNORM || f == VK_FORMAT_D32_SFLOAT ||
           f == VK_FORMAT_D32_SFLOAT_S8_UINT || f == VK_FORMAT_D24_UNORM_S8_UINT ||
           f == VK_FORMAT_X8_D24_UNORM_PACK32 || f == VK_FORMAT_D16_UNORM_S8_UINT ||
           f == VK_FORMAT_S8_UINT;
}

static VkImageLayout expected_layout(const rn_graph *g, uint32_t r, rn_access a) {
    if (g->resources[r].kind != RN_RES_IMAGE) return L_UNDEF;
    if ((a == RN_ACCESS_SAMPLED_FRAGMENT || a == RN_ACCESS_SAMPLED_COMPUTE ||
         a == RN_ACCESS_SAMPLED_VERTEX) &&
        is_depth_format(g->resources[r].image.format))
        return L_DSRO;
    return rn_access_info_get(a).layout;
}

/* Independent replay of a compiled graph; returns the number of problems found (printed). */
typedef struct sim_state {
    VkImageLayout layout;
    VkPipelineStageFlags2 write_stage; /* last write (0: none) */
    VkAccessFlags2 write_access;
    VkPipelineStageFlags2 ordered; /* stages ordered after that write by barriers */
    bool available;                /* its writes were in some barrier's src access */
    VkPipelineStageFlags2 reads;   /* read stages since that write */
    VkAccessFlags2 visible;        /* dst accesses of barriers covering that write */
    bool started;
} sim_state;

static int check_graph(const rn_graph *g) {
    int bad = 0;
#define BAD(...) (fprintf(stderr, "  check_graph: " __VA_ARGS__), fputc('\n', stderr), bad++)
    /* 1. the order lists exactly the kept passes, once */
    uint32_t kept = 0;
    for (uint32_t p = 0; p < g->pass_count; p++) {
        uint32_t pos = position_of(g, p), seen = 0;
        for (uint32_t o = 0; o < g->order_count; o++) seen += g->order[o] == p;
        if (!g->passes[p].culled) kept++;
        if (g->passes[p].culled ? seen != 0 : seen != 1)
            BAD("pass %s in order %u times", g->passes[p].name, seen);
        (void)pos;
    }
    if (kept != g->order_count) BAD("order_count %u, kept %u", g->order_count, kept);

    /* 2. dependencies respected */
    uint32_t prev[RN_GRAPH_MAX_VERSIONS], tip[RN_GRAPH_MAX_RESOURCES];
    for (uint32_t r = 0; r < g->resource_count; r++) tip[r] = RN_GRAPH_NONE;
    for (uint32_t v = 0; v < g->version_count; v++) {
        prev[v] = tip[g->versions[v].resource];
        tip[g->versions[v].resource] = v;
    }
    for (uint32_t v = 0; v < g->version_count; v++) {
        uint32_t w = g->versions[v].writer;
        if (g->versions[v].output && w != RN_GRAPH_NONE && g->passes[w].culled)
            BAD("producer of output culled");
    }
    for (uint32_t p = 0; p < g->pass_count; p++) {
        if (g->passes[p].side_effect && g->passes[p].culled)
            BAD("side-effect pass %s culled", g->passes[p].name);
        if (g->passes[p].culled) continue;
        uint32_t pos = position_of(g, p);
        for (uint32_t i = 0; i < g->passes[p].access_count; i++) {
            uint32_t vin = g->passes[p].accesses[i].version_in,
                     vout = g->passes[p].accesses[i].version_out;
            if (vin != RN_GRAPH_NONE && g->versions[vin].writer != RN_GRAPH_NONE &&
                g->versions[vin].writer != p) {
                uint32_t w = g->versions[vin].writer;
                if (g->passes[w].culled || position_of(g, w) >= pos)
                    BAD("%s reads before its producer %s", g->passes[p].name, g->passes[w].name);
            }
            if (vout == RN_GRAPH_NONE || prev[vout] == RN_GRAPH_NONE) continue;
            uint32_t pv = prev[vout];
            for (uint32_t q = 0; q < g->pass_count; q++) {
                if (q == p || g->passes[q].culled) continue;
                bool touches = g->versions[pv].writer == q;
                for (uint32_t j = 0; j < g->passes[q].access_count; j++)
                    touches |= g->passes[q].accesses[j].version_in == pv;
                if (touches && position_of(g, q) >= pos)
                    BAD("%s overwrites what %s still uses", g->passes[p].name, g->passes[q].name);
            }
        }
    }

    /* 3. barrier replay */
    sim_state st[RN_GRAPH_MAX_RESOURCES];
    memset(st, 0, sizeof st);
    for (uint32_t r = 0; r < g->resource_count; r++) {
        if (g->resources[r].imported) {
            st[r].layout = g->resources[r].import_layout;
            st[r].write_stage = ST_ALL;
            st[r].write_access = AC_MW;
        }
    }
    uint32_t slot_prev[RN_GRAPH_MAX_RESOURCES]; /* previous alias in the slot, by execution */
    for (uint32_t r = 0; r < g->resource_count; r++) slot_prev[r] = RN_GRAPH_NONE;
    for (uint32_t r = 0; r < g->resource_count; r++) {
        const rn_graph_resource *a = &g->resources[r];
        if (!a->used || a->imported) {
            if (a->physical != RN_GRAPH_NONE)
                BAD("resource %s has a slot but is unused/imported", a->name);
            continue;
        }
        if (a->physical >= g->physical_count) {
            BAD("resource %s has no slot", a->name);
            continue;
        }
        if ((g->physical_usage[a->physical] & a->usage) != a->usage ||
            (g->physical_buffer_usage[a->physical] & a->buffer_usage) != a->buffer_usage)
            BAD("slot usage of %s misses its usage", a->name);
        for (uint32_t s = 0; s < g->resource_count; s++) {
            const rn_graph_resource *b = &g->resources[s];
            if (s == r || b->physical != a->physical) continue;
            if (!(b->last_pass < a->first_pass || a->last_pass < b->first_pass))
                BAD("aliases %s and %s overlap", a->name, b->name);
            /* the resolved descriptions: a half-size image may share a slot with an absolute
             * one of the same size */
            rn_image_desc ai = a->image, bi = b->image;
            ai.rel = bi.rel = RN_SIZE_ABSOLUTE;
            if (a->kind != b->kind || a->buffer_size != b->buffer_size ||
                memcmp(&ai, &bi, sizeof ai))
                BAD("aliases %s and %s differ", a->name, b->name);
            if (b->last_pass < a->first_pass &&
                (slot_prev[r] == RN_GRAPH_NONE ||
                 g->resources[slot_prev[r]].last_pass < b->last_pass))
                slot_prev[r] = s;
        }
    }
    for (uint32_t o = 0; o < g->order_count; o++) {
        const rn_graph_pass *p = &g->passes[g->order[o]];
        /* merged per-resource needs of this pass */
        VkPipelineStageFlags2 need_stage[RN_GRAPH_MAX_RESOURCES] = {0};
        VkAccessFlags2 need_access[RN_GRAPH_MAX_RESOURCES] = {0};
        bool writes[RN_GRAPH_MAX_RESOURCES] = {0}, touched[RN_GRAPH_MAX_RESOURCES] = {0};
        VkPipelineStageFlags2 covered_src[RN_GRAPH_MAX_RESOURCES] = {0};
        for (uint32_t i = 0; i < p->access_count; i++) {
            uint32_t r = p->accesses[i].resource;
            rn_access_info info = rn_access_info_get(p->accesses[i].access);
            need_stage[r] |= info.stage;
            need_access[r] |= info.access;
            writes[r] |= info.writes;
            touched[r] = true;
        }
        for (uint32_t i = 0; i < p->barrier_count; i++) {
            const rn_barrier *b = &p->barriers[i];
            uint32_t r = b->resource;
            sim_state *s = &st[r];
            if (!touched[r]) BAD("%s: barrier on untouched resource %u", p->name, r);
            if (!s->started && !g->resources[r].imported && slot_prev[r] != RN_GRAPH_NONE) {
                const sim_state *ps = &st[slot_prev[r]];
                if ((b->src_stage & ps->reads) != ps->reads ||
                    !(b->src_stage & (ps->write_stage | ps->ordered)))
                    BAD("%s: reuse of %s's memory does not wait for it", p->name,
                        g->resources[slot_prev[r]].name);
                if (b->old_layout != L_UNDEF) BAD("%s: alias reuse keeps contents", p->name);
            }
            s->started = true;
            if (b->old_layout != s->layout)
                BAD("%s: barrier on %s from layout %d but it is in %d", p->name,
                    g->resources[r].name, (int)b->old_layout, (int)s->layout);
            if ((b->src_access & ~WRITE_BITS) != 0) BAD("%s: read bits in src access", p->name);
            covered_src[r] |= b->src_stage;
            if (s->write_stage && (b->src_stage & (s->write_stage | s->ordered))) {
                s->ordered |= b->dst_stage;
                s->visible |= b->dst_access;
                if ((b->src_access & s->write_access) == s->write_access) s->available = true;
            }
            s->layout = b->new_layout;
        }
        for (uint32_t i = 0; i < p->access_count; i++) {
            uint32_t r = p->accesses[i].resource;
            if (g->resources[r].kind == RN_RES_IMAGE &&
                st[r].layout != expected_layout(g, r, p->accesses[i].access))
                BAD("%s: %s in layout %d for access %d", p->name, g->resources[r].name,
                    (int)st[r].layout, (int)p->accesses[i].access);
        }
        for (uint32_t r = 0; r < g->resource_count; r++) {
            if (!touched[r]) continue;
            sim_state *s = &st[r];
            s->started = true;
            if (s->write_stage) {
                if ((need_stage[r] & ~s->ordered) || !s->available)
                    BAD("%s: %s not ordered after/visible from its last write", p->name,
                        g->resources[r].name);
                if (!writes[r] && (need_access[r] & ~s->visible))
                    BAD("%s: %s read accesses not made visible", p->name, g->resources[r].name);
            }
            if (writes[r] && (covered_src[r] & s->reads) != s->reads)
                BAD("%s: write of %s does not wait for earlier reads", p->name,
                    g->resources[r].name);
            if (writes[r]) {
                s->write_stage = need_stage[r];
                s->write_access = need_access[r] & WRITE_BITS;
                s->ordered = 0;
                s->visible = 0;
                s->available = false;
                s->reads = 0;
            } else {
                s->reads |= need_stage[r];
            }
        }
    }
    for (uint32_t i = 0; i < g->final_barrier_count; i++) {
        const rn_barrier *b = &g->final_barriers[i];
        const rn_graph_resource *res = &g->resources[b->resource];
        if (!res->imported || b->new_layout != res->export_layout)
            BAD("bad final barrier for %s", res->name);
        if (b->old_layout != st[b->resource].layout)
            BAD("final barrier of %s from wrong layout", res->name);
        if ((b->src_stage & st[b->resource].reads) != st[b->resource].reads)
            BAD("final barrier ignores reads");
    }
#undef BAD
    return bad;
}

/* The derived attachment ops of (pass, res), printed when they differ from the expected. */
static bool ops_are(const rn_graph *g, uint32_t pass, rn_res res, VkAttachmentLoadOp load,
                    VkAttachmentStoreOp store, VkImageLayout layout) {
    rn_graph_attachment a;
    memset(&a, 0xab, sizeof a);
    if (!rn_graph_attachment_ops(g, pass, res, &a)) {
        fprintf(stderr, "  no attachment ops for pass %u, resource version %u\n", pass, res);
        return false;
    }
    bool ok = a.load == load && a.store == store && a.layout == layout;
    if (!ok)
        fprintf(stderr,
                "  pass '%s' res %u: load %d store %d layout %d; expected load %d store %d "
                "layout %d\n",
                g->passes[pass].name, res, (int)a.load, (int)a.store, (int)a.layout, (int)load,
                (int)store, (int)layout);
    return ok;
}

#define LD_LOAD VK_ATTACHMENT_LOAD_OP_LOAD
#define LD_CLEAR VK_ATTACHMENT_LOAD_OP_CLEAR
#define LD_DC VK_ATTACHMENT_LOAD_OP_DONT_CARE
#define SO_STORE VK_ATTACHMENT_STORE_OP_STORE
#define SO_DC VK_ATTACHMENT_STORE_OP_DONT_CARE
#define SO_NONE VK_ATTACHMENT_STORE_OP_NONE
#define EXPECT_OPS(g, pass, res, load, store, layout)                                              \
    NC_CHECK(ops_are((g), (pass), (res), (load), (store), (layout)))

static void nop_record(const struct rn_record_ctx *ctx, void *state, void *data) {
    (void)ctx;
    (void)state;
    (void)data;
}

/* ---------------------------------------------------------------------------------------------
 * Tests
 * ------------------------------------------------------------------------------------------- */
/* Per-frame pass data: zeroed, 16-aligned, the same block on a second call, shared by attach,
 * gone (NULL) on reset, and a full arena is an error, not an overflow. */
static void test_pass_data(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    uint32_t a = rn_graph_add_pass(g, "a", nop_record, NULL);
    uint32_t b = rn_graph_add_pass(g, "b", nop_record, NULL);
    unsigned char *d = rn_graph_pass_data(g, a, 24);
    NC_REQUIRE(d);
    NC_CHECK(((uintptr_t)d & 15) == 0);
    int zero = 1;
    for (int i = 0; i < 24; i++) zero &= d[i] == 0;
    NC_CHECK(zero);
    memset(d, 0xab, 24);
    NC_CHECK(rn_graph_pass_data(g, a, 24) == (void *)d);
    rn_graph_pass_attach(g, b, d);
    NC_CHECK(g->passes[b].data == d && g->passes[a].data == d);
    NC_CHECK(rn_graph_pass_data(g, 99, 8) == NULL && g->error[0]);
    rn_graph_reset(g);
    uint32_t c = rn_graph_add_pass(g, "c", nop_record, NULL);
    NC_CHECK(g->passes[c].data == NULL);
    unsigned char *e = rn_graph_pass_data(g, c, 8);
    NC_CHECK(e && e[0] == 0); /* reset: the arena starts over, zeroed */
    NC_CHECK(rn_graph_alloc(g, RN_GRAPH_ARENA_BYTES) == NULL && strstr(g->error, "arena"));
}

static void test_access_table(void) {
    rn_access_info i = rn_access_info_get(RN_ACCESS_COLOR_WRITE);
    NC_CHECK(i.stage == ST_COLOR && i.access == AC_CW && i.layout == L_COLOR &&
             i.image_usage == VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT && i.writes && !i.depth);
    i = rn_access_info_get(RN_ACCESS_COLOR_RW);
    NC_CHECK(i.access == (AC_CW | AC_CR) && i.writes);
    i = rn_access_info_get(RN_ACCESS_DEPTH_WRITE);
    NC_CHECK(i.stage == ST_TESTS && i.access == (AC_DSR | AC_DSW) && i.layout == L_DS && i.depth &&
             i.writes && i.image_usage == VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
    i = rn_access_info_get(RN_ACCESS_DEPTH_RW);
    NC_CHECK(i.stage == ST_TESTS && i.access == (AC_DSR | AC_DSW) && i.layout == L_DS && i.writes);
    i = rn_access_info_get(RN_ACCESS_DEPTH_READ);
    NC_CHECK(i.stage == ST_TESTS && i.access == AC_DSR && i.layout == L_DSRO && i.depth &&
             !i.writes);
    i = rn_access_info_get(RN_ACCESS_SAMPLED_FRAGMENT);
    NC_CHECK(i.stage == ST_FRAG && i.access == AC_SAMP && i.layout == L_SRO &&
             i.image_usage == VK_IMAGE_USAGE_SAMPLED_BIT && !i.writes);
    NC_CHECK(rn_access_info_get(RN_ACCESS_SAMPLED_COMPUTE).stage == ST_COMP);
    /* sync2 meta-stage: vertex, tessellation and geometry shaders */
    NC_CHECK(rn_access_info_get(RN_ACCESS_SAMPLED_VERTEX).stage ==
             VK_PIPELINE_STAGE_2_PRE_RASTERIZATION_SHADERS_BIT);
    i = rn_access_info_get(RN_ACCESS_STORAGE_RW);
    NC_CHECK(i.stage == ST_COMP && i.access == (AC_STR | AC_STW) && i.layout == L_GEN && i.writes &&
             i.image_usage == VK_IMAGE_USAGE_STORAGE_BIT &&
             i.buffer_usage == VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    NC_CHECK(!rn_access_info_get(RN_ACCESS_STORAGE_READ).writes);
    NC_CHECK(rn_access_info_get(RN_ACCESS_STORAGE_WRITE).access == AC_STW);
    i = rn_access_info_get(RN_ACCESS_RESOLVE_DST);
    NC_CHECK(i.stage == ST_COLOR && i.access == AC_CW && i.layout == L_COLOR && i.writes);
    i = rn_access_info_get(RN_ACCESS_TRANSFER_SRC);
    NC_CHECK(i.stage == ST_XFER && i.access == AC_TR && i.layout == L_TSRC && !i.writes &&
             i.buffer_usage == VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    i = rn_access_info_get(RN_ACCESS_TRANSFER_DST);
    NC_CHECK(i.access == AC_TW && i.layout == L_TDST && i.writes &&
             i.image_usage == VK_IMAGE_USAGE_TRANSFER_DST_BIT);
    i = rn_access_info_get(RN_ACCESS_UNIFORM_READ);
    NC_CHECK(i.stage == ST_UNI && i.access == VK_ACCESS_2_UNIFORM_READ_BIT && i.layout == L_UNDEF &&
             i.buffer_usage == VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
    i = rn_access_info_get(RN_ACCESS_VERTEX_READ);
    NC_CHECK(i.stage == ST_VTX && i.access == AC_VTX);
    i = rn_access_info_get(RN_ACCESS_INDIRECT_READ);
    NC_CHECK(i.stage == VK_PIPELINE_STAGE_2_DRAW_INDIRECT_BIT &&
             i.access == VK_ACCESS_2_INDIRECT_COMMAND_READ_BIT &&
             i.buffer_usage == VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
    i = rn_access_info_get(RN_ACCESS_COUNT);
    NC_CHECK(i.stage == 0 && i.access == 0 && !i.writes);
}

/* The consumer is declared first; the compiler must still run the producer before it. */
static void test_order_reversed(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    uint32_t c = rn_graph_add_pass(g, "consume", nop_record, NULL);
    uint32_t b = rn_graph_add_pass(g, "middle", nop_record, NULL);
    uint32_t a = rn_graph_add_pass(g, "produce", nop_record, NULL);
    rn_res x = rn_graph_create_image(g, "x", &RGBA8);
    rn_res y = rn_graph_create_image(g, "y", &RGBA8);
    rn_res out = rn_graph_import_buffer(g, "out", 4096, NULL);
    x = rn_graph_write(g, a, x, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, b, x, RN_ACCESS_SAMPLED_FRAGMENT);
    y = rn_graph_write(g, b, y, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, c, y, RN_ACCESS_TRANSFER_SRC);
    out = rn_graph_write(g, c, out, RN_ACCESS_TRANSFER_DST);
    rn_graph_output(g, out);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->order_count == 3);
    NC_CHECK(g->order[0] == a && g->order[1] == b && g->order[2] == c);
    NC_CHECK(check_graph(g) == 0);
}

/* Independent passes keep declaration order; a dependency only moves the pass it constrains. */
static void test_order_declaration_ties(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    uint32_t p[5];
    rn_res img[5];
    char name[8];
    for (int i = 0; i < 5; i++) {
        snprintf(name, sizeof name, "p%d", i);
        p[i] = rn_graph_add_pass(g, name, nop_record, NULL);
        snprintf(name, sizeof name, "i%d", i);
        img[i] = rn_graph_create_image(g, name, &RGBA8);
    }
    /* p0, p2, p3, p4 independent side effects; p1 reads what p4 writes */
    for (int i = 0; i < 5; i++) {
        if (i == 1) continue;
        img[i] = rn_graph_write(g, p[i], img[i], RN_ACCESS_COLOR_WRITE);
        rn_graph_side_effect(g, p[i]);
    }
    rn_graph_read(g, p[1], img[4], RN_ACCESS_SAMPLED_FRAGMENT);
    img[1] = rn_graph_write(g, p[1], img[1], RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, img[1]);
    NC_REQUIRE(rn_graph_compile(g));
    NC_REQUIRE(g->order_count == 5);
    const uint32_t expect[5] = {p[0], p[2], p[3], p[4], p[1]};
    for (int i = 0; i < 5; i++)
        NC_CHECKF(g->order[i] == expect[i], "order[%d] = %u", i, g->order[i]);
    NC_CHECK(check_graph(g) == 0);

    /* declared in a valid order: exactly declaration order */
    rn_graph_reset(g);
    rn_res r = rn_graph_create_buffer(g, "b", 256);
    uint32_t q0 = rn_graph_add_pass(g, "q0", NULL, NULL);
    uint32_t q1 = rn_graph_add_pass(g, "q1", NULL, NULL);
    uint32_t q2 = rn_graph_add_pass(g, "q2", NULL, NULL);
    r = rn_graph_write(g, q0, r, RN_ACCESS_STORAGE_WRITE);
    r = rn_graph_write(g, q1, r, RN_ACCESS_STORAGE_RW);
    r = rn_graph_write(g, q2, r, RN_ACCESS_STORAGE_RW);
    rn_graph_output(g, r);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->order_count == 3 && g->order[0] == q0 && g->order[1] == q1 && g->order[2] == q2);
    NC_CHECK(check_graph(g) == 0);
}

static void test_cull(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    rn_res src = rn_graph_create_image(g, "src", &RGBA8);
    rn_res used = rn_graph_create_image(g, "used", &RGBA8);
    rn_res lonely_in = rn_graph_create_image(g, "lonely_in", &RGBA16F);
    rn_res lonely = rn_graph_create_image(g, "lonely", &RGBA16F);
    rn_res stamp = rn_graph_create_buffer(g, "stamp", 64);
    uint32_t p_src = rn_graph_add_pass(g, "src", NULL, NULL);
    uint32_t p_used = rn_graph_add_pass(g, "used", NULL, NULL);
    uint32_t p_lonely_in = rn_graph_add_pass(g, "lonely_in", NULL, NULL);
    uint32_t p_lonely = rn_graph_add_pass(g, "lonely", NULL, NULL);
    uint32_t p_stamp = rn_graph_add_pass(g, "stamp", NULL, NULL);
    src = rn_graph_write(g, p_src, src, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_used, src, RN_ACCESS_SAMPLED_FRAGMENT);
    used = rn_graph_write(g, p_used, used, RN_ACCESS_COLOR_WRITE);
    /* lonely reads src too, and lonely_in exclusively; nobody reads lonely */
    lonely_in = rn_graph_write(g, p_lonely_in, lonely_in, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_lonely, lonely_in, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_lonely, src, RN_ACCESS_SAMPLED_FRAGMENT);
    lonely = rn_graph_write(g, p_lonely, lonely, RN_ACCESS_COLOR_WRITE);
    /* a side-effect pass with no output */
    stamp = rn_graph_write(g, p_stamp, stamp, RN_ACCESS_TRANSFER_DST);
    rn_graph_side_effect(g, p_stamp);
    rn_graph_output(g, used);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(!g->passes[p_src].culled);
    NC_CHECK(!g->passes[p_used].culled);
    NC_CHECK(g->passes[p_lonely].culled);
    NC_CHECK(g->passes[p_lonely_in].culled);
    NC_CHECK(!g->passes[p_stamp].culled);
    NC_CHECK(g->order_count == 3);
    NC_CHECK(g->passes[p_lonely].barrier_count == 0 && g->passes[p_lonely_in].barrier_count == 0);
    uint32_t r_lonely = rn_graph_resource_of(g, lonely),
             r_lonely_in = rn_graph_resource_of(g, lonely_in);
    NC_CHECK(!g->resources[r_lonely].used && !g->resources[r_lonely_in].used);
    NC_CHECK(g->resources[r_lonely].physical == RN_GRAPH_NONE && g->resources[r_lonely].usage == 0);
    NC_CHECK(g->resources[r_lonely].first_pass == RN_GRAPH_NONE);
    /* src: only the kept reader counts, so its lifetime ends at 'used' and usage is attach+sampled
     */
    uint32_t r_src = rn_graph_resource_of(g, src);
    NC_CHECK(g->resources[r_src].first_pass == position_of(g, p_src));
    NC_CHECK(g->resources[r_src].last_pass == position_of(g, p_used));
    NC_CHECK(g->resources[r_src].usage ==
             (VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT));
    NC_CHECK(g->resources[rn_graph_resource_of(g, stamp)].buffer_usage ==
             VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    NC_CHECK(check_graph(g) == 0);

    /* Nothing output, nothing side-effecting: everything goes. */
    rn_graph_reset(g);
    rn_res t = rn_graph_create_image(g, "t", &RGBA8);
    uint32_t p = rn_graph_add_pass(g, "p", NULL, NULL);
    rn_graph_write(g, p, t, RN_ACCESS_COLOR_WRITE);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->passes[p].culled && g->order_count == 0 && g->physical_count == 0);
}

/* A realistic chain with every barrier spelled out. */
static void test_barriers_chain(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    rn_res shadow = rn_graph_create_image(g, "shadow", &SHADOW);
    rn_res albedo = rn_graph_create_image(g, "albedo", &RGBA8);
    rn_res depth = rn_graph_create_image(g, "depth", &DEPTH);
    rn_res particles = rn_graph_create_buffer(g, "particles", 1 << 16);
    rn_res binned = rn_graph_create_image(g, "binned", &R32U);
    rn_res hdr = rn_graph_create_image(g, "hdr", &RGBA16F);
    rn_res ldr = rn_graph_create_image(g, "ldr", &RGBA8);
    rn_res readback = rn_graph_import_buffer(g, "readback", 640 * 360 * 12, (void *)0x1234);
    uint32_t r_shadow = rn_graph_resource_of(g, shadow), r_albedo = rn_graph_resource_of(g, albedo),
             r_depth = rn_graph_resource_of(g, depth),
             r_particles = rn_graph_resource_of(g, particles),
             r_binned = rn_graph_resource_of(g, binned), r_hdr = rn_graph_resource_of(g, hdr),
             r_ldr = rn_graph_resource_of(g, ldr), r_readback = rn_graph_resource_of(g, readback);

    uint32_t p_shadow = rn_graph_add_pass(g, "shadow", NULL, NULL);
    shadow = rn_graph_write(g, p_shadow, shadow, RN_ACCESS_DEPTH_WRITE);
    uint32_t p_gbuf = rn_graph_add_pass(g, "gbuffer", NULL, NULL);
    albedo = rn_graph_write(g, p_gbuf, albedo, RN_ACCESS_COLOR_WRITE);
    depth = rn_graph_write(g, p_gbuf, depth, RN_ACCESS_DEPTH_WRITE);
    uint32_t p_sim = rn_graph_add_pass(g, "sim", NULL, NULL);
    particles = rn_graph_write(g, p_sim, particles, RN_ACCESS_STORAGE_WRITE);
    uint32_t p_bin = rn_graph_add_pass(g, "bin", NULL, NULL);
    rn_graph_read(g, p_bin, particles, RN_ACCESS_STORAGE_READ);
    binned = rn_graph_write(g, p_bin, binned, RN_ACCESS_STORAGE_WRITE);
    uint32_t p_light = rn_graph_add_pass(g, "lighting", NULL, NULL);
    rn_graph_read(g, p_light, shadow, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_light, albedo, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_light, depth, RN_ACCESS_DEPTH_READ);
    rn_graph_read(g, p_light, depth, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_light, binned, RN_ACCESS_SAMPLED_FRAGMENT);
    hdr = rn_graph_write(g, p_light, hdr, RN_ACCESS_COLOR_WRITE);
    uint32_t p_sky = rn_graph_add_pass(g, "sky", NULL, NULL);
    hdr = rn_graph_write(g, p_sky, hdr, RN_ACCESS_COLOR_RW);
    rn_graph_read(g, p_sky, depth, RN_ACCESS_DEPTH_READ);
    uint32_t p_tone = rn_graph_add_pass(g, "tonemap", NULL, NULL);
    rn_graph_read(g, p_tone, hdr, RN_ACCESS_SAMPLED_FRAGMENT);
    ldr = rn_graph_write(g, p_tone, ldr, RN_ACCESS_COLOR_WRITE);
    uint32_t p_copy = rn_graph_add_pass(g, "readback", NULL, NULL);
    rn_graph_read(g, p_copy, hdr, RN_ACCESS_TRANSFER_SRC);
    rn_graph_read(g, p_copy, ldr, RN_ACCESS_TRANSFER_SRC);
    readback = rn_graph_write(g, p_copy, readback, RN_ACCESS_TRANSFER_DST);
    rn_graph_side_effect(g, p_copy);

    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECKF(!g->error[0], "%s", g->error);
    NC_REQUIRE(g->order_count == 8);
    for (uint32_t i = 0; i < 8; i++) NC_CHECK(g->order[i] == i);

    NC_CHECK(g->passes[p_shadow].barrier_count == 1);
    EXPECT_BARRIER(g, p_shadow, r_shadow, 0, 0, ST_TESTS, AC_DSR | AC_DSW, L_UNDEF, L_DS);
    NC_CHECK(g->passes[p_gbuf].barrier_count == 2);
    EXPECT_BARRIER(g, p_gbuf, r_albedo, 0, 0, ST_COLOR, AC_CW, L_UNDEF, L_COLOR);
    EXPECT_BARRIER(g, p_gbuf, r_depth, 0, 0, ST_TESTS, AC_DSR | AC_DSW, L_UNDEF, L_DS);
    /* first write of a fresh buffer waits for nothing */
    NC_CHECK(g->passes[p_sim].barrier_count == 0);
    NC_CHECK(g->passes[p_bin].barrier_count == 2);
    EXPECT_BARRIER(g, p_bin, r_particles, ST_COMP, AC_STW, ST_COMP, AC_STR, L_UNDEF, L_UNDEF);
    EXPECT_BARRIER(g, p_bin, r_binned, 0, 0, ST_COMP, AC_STW, L_UNDEF, L_GEN);
    NC_CHECK(g->passes[p_light].barrier_count == 5);
    /* a sampled depth image goes to the read-only depth layout */
    EXPECT_BARRIER(g, p_light, r_shadow, ST_TESTS, AC_DSW, ST_FRAG, AC_SAMP, L_DS, L_DSRO);
    EXPECT_BARRIER(g, p_light, r_albedo, ST_COLOR, AC_CW, ST_FRAG, AC_SAMP, L_COLOR, L_SRO);
    /* depth test + sampling in one pass: one merged barrier */
    EXPECT_BARRIER(g, p_light, r_depth, ST_TESTS, AC_DSW, ST_TESTS | ST_FRAG, AC_DSR | AC_SAMP,
                   L_DS, L_DSRO);
    EXPECT_BARRIER(g, p_light, r_binned, ST_COMP, AC_STW, ST_FRAG, AC_SAMP, L_GEN, L_SRO);
    EXPECT_BARRIER(g, p_light, r_hdr, 0, 0, ST_COLOR, AC_CW, L_UNDEF, L_COLOR);
    /* blending onto hdr: WAW + RAW in the same layout; depth-test read again: nothing */
    NC_CHECK(g->passes[p_sky].barrier_count == 1);
    EXPECT_BARRIER(g, p_sky, r_hdr, ST_COLOR, AC_CW, ST_COLOR, AC_CW | AC_CR, L_COLOR, L_COLOR);
    NC_CHECK(find_barrier(g, p_sky, r_depth) == NULL);
    NC_CHECK(g->passes[p_tone].barrier_count == 2);
    EXPECT_BARRIER(g, p_tone, r_hdr, ST_COLOR, AC_CW, ST_FRAG, AC_SAMP, L_COLOR, L_SRO);
    /* ldr reuses albedo's memory (same description, albedo dead after lighting): the
     * discard waits for albedo's last readers */
    NC_CHECK(g->resources[r_ldr].physical == g->resources[r_albedo].physical);
    EXPECT_BARRIER(g, p_tone, r_ldr, ST_FRAG, 0, ST_COLOR, AC_CW, L_UNDEF, L_COLOR);
    NC_CHECK(g->passes[p_copy].barrier_count == 3);
    /* sampled -> transfer: a transition after reads only (no write to make available) */
    EXPECT_BARRIER(g, p_copy, r_hdr, ST_FRAG, 0, ST_XFER, AC_TR, L_SRO, L_TSRC);
    EXPECT_BARRIER(g, p_copy, r_ldr, ST_COLOR, AC_CW, ST_XFER, AC_TR, L_COLOR, L_TSRC);
    /* imported: the frame boundary is conservative */
    EXPECT_BARRIER(g, p_copy, r_readback, ST_ALL, AC_MW, ST_XFER, AC_TW, L_UNDEF, L_UNDEF);
    NC_CHECK(g->final_barrier_count == 0);

    NC_CHECK(g->resources[r_hdr].usage ==
             (VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
              VK_IMAGE_USAGE_TRANSFER_SRC_BIT));
    NC_CHECK(g->resources[r_depth].usage ==
             (VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT));
    NC_CHECK(g->resources[r_binned].usage ==
             (VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT));
    NC_CHECK(g->resources[r_particles].buffer_usage == VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    NC_CHECK(g->resources[r_particles].usage == 0);
    NC_CHECK(g->resources[r_readback].buffer_usage == VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    NC_CHECK(g->resources[r_readback].physical == RN_GRAPH_NONE);
    NC_CHECK(g->resources[r_readback].external == (void *)0x1234);
    uint32_t slot = g->resources[r_albedo].physical;
    NC_REQUIRE(slot < g->physical_count);
    NC_CHECK(g->physical_resource[slot] == r_albedo);
    NC_CHECK(g->physical_usage[slot] ==
             (VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
              VK_IMAGE_USAGE_TRANSFER_SRC_BIT));
    /* shadow, albedo+ldr, depth, particles, binned, hdr */
    NC_CHECK(g->physical_count == 6);
    NC_CHECK(g->resources[r_shadow].first_pass == 0 && g->resources[r_shadow].last_pass == 4);
    NC_CHECK(g->resources[r_depth].first_pass == 1 && g->resources[r_depth].last_pass == 5);
    NC_CHECK(check_graph(g) == 0);
}

/* Write-after-read: the overwrite waits on every earlier reader and is ordered after them even
 * when declared before them. */
static void test_war(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    rn_res buf = rn_graph_create_buffer(g, "verts", 4096);
    rn_res out1 = rn_graph_create_image(g, "out1", &RGBA8);
    rn_res out2 = rn_graph_create_image(g, "out2", &RGBA16F);
    rn_res dst = rn_graph_import_buffer(g, "dst", 4096, NULL);
    uint32_t r_buf = rn_graph_resource_of(g, buf);
    uint32_t p_fill = rn_graph_add_pass(g, "fill", NULL, NULL);
    uint32_t p_over = rn_graph_add_pass(g, "overwrite", NULL, NULL);
    uint32_t p_draw = rn_graph_add_pass(g, "draw", NULL, NULL);
    uint32_t p_draw2 = rn_graph_add_pass(g, "draw2", NULL, NULL);
    uint32_t p_copy = rn_graph_add_pass(g, "copy", NULL, NULL);
    rn_res v1 = rn_graph_write(g, p_fill, buf, RN_ACCESS_STORAGE_WRITE);
    rn_res v2 = rn_graph_write(g, p_over, v1, RN_ACCESS_TRANSFER_DST);
    /* readers of v1 declared after the overwrite of v1 */
    rn_graph_read(g, p_draw, v1, RN_ACCESS_VERTEX_READ);
    out1 = rn_graph_write(g, p_draw, out1, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_draw2, v1, RN_ACCESS_UNIFORM_READ);
    out2 = rn_graph_write(g, p_draw2, out2, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_copy, v2, RN_ACCESS_TRANSFER_SRC);
    dst = rn_graph_write(g, p_copy, dst, RN_ACCESS_TRANSFER_DST);
    rn_graph_output(g, out1);
    rn_graph_output(g, out2);
    rn_graph_output(g, dst);
    NC_REQUIRE(rn_graph_compile(g));
    NC_REQUIRE(g->order_count == 5);
    NC_CHECK(g->order[0] == p_fill && g->order[1] == p_draw && g->order[2] == p_draw2 &&
             g->order[3] == p_over && g->order[4] == p_copy);
    EXPECT_BARRIER(g, p_draw, r_buf, ST_COMP, AC_STW, ST_VTX, AC_VTX, L_UNDEF, L_UNDEF);
    EXPECT_BARRIER(g, p_draw2, r_buf, ST_COMP, AC_STW, ST_UNI, VK_ACCESS_2_UNIFORM_READ_BIT,
                   L_UNDEF, L_UNDEF);
    /* WAR on both readers (and WAW on the fill) */
    EXPECT_BARRIER(g, p_over, r_buf, ST_COMP | ST_VTX | ST_UNI, AC_STW, ST_XFER, AC_TW, L_UNDEF,
                   L_UNDEF);
    EXPECT_BARRIER(g, p_copy, r_buf, ST_XFER, AC_TW, ST_XFER, AC_TR, L_UNDEF, L_UNDEF);
    NC_CHECK(check_graph(g) == 0);

    /* If the readers are culled they impose nothing. */
    rn_graph_reset(g);
    buf = rn_graph_create_buffer(g, "verts", 4096);
    out1 = rn_graph_create_image(g, "out1", &RGBA8);
    p_fill = rn_graph_add_pass(g, "fill", NULL, NULL);
    p_over = rn_graph_add_pass(g, "overwrite", NULL, NULL);
    p_draw = rn_graph_add_pass(g, "draw", NULL, NULL);
    v1 = rn_graph_write(g, p_fill, buf, RN_ACCESS_STORAGE_WRITE);
    v2 = rn_graph_write(g, p_over, v1, RN_ACCESS_STORAGE_WRITE);
    rn_graph_read(g, p_draw, v1, RN_ACCESS_VERTEX_READ);
    rn_graph_write(g, p_draw, out1, RN_ACCESS_COLOR_WRITE);
    rn_graph_side_effect(g, p_fill);
    rn_graph_output(g, v2);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->passes[p_draw].culled);
    NC_REQUIRE(g->order_count == 2);
    NC_CHECK(g->order[0] == p_fill && g->order[1] == p_over);
    /* WAW only */
    EXPECT_BARRIER(g, p_over, rn_graph_resource_of(g, v2), ST_COMP, AC_STW, ST_COMP, AC_STW,
                   L_UNDEF, L_UNDEF);
    NC_CHECK(check_graph(g) == 0);

    /* WAW alone orders passes: a side effect writes x, a later-declared-first pass overwrites */
    rn_graph_reset(g);
    rn_res x = rn_graph_create_buffer(g, "x", 64);
    uint32_t p_second = rn_graph_add_pass(g, "second", NULL, NULL);
    uint32_t p_first = rn_graph_add_pass(g, "first", NULL, NULL);
    x = rn_graph_write(g, p_first, x, RN_ACCESS_TRANSFER_DST);
    rn_graph_side_effect(g, p_first);
    x = rn_graph_write(g, p_second, x, RN_ACCESS_STORAGE_WRITE);
    rn_graph_output(g, x);
    NC_REQUIRE(rn_graph_compile(g));
    NC_REQUIRE(g->order_count == 2);
    NC_CHECK(g->order[0] == p_first && g->order[1] == p_second);
    EXPECT_BARRIER(g, p_second, rn_graph_resource_of(g, x), ST_XFER, AC_TW, ST_COMP, AC_STW,
                   L_UNDEF, L_UNDEF);
    NC_CHECK(check_graph(g) == 0);

    /* image WAR: sampled twice, then overwritten as a storage image */
    rn_graph_reset(g);
    rn_res t = rn_graph_create_image(g, "t", &RGBA16F);
    rn_res a = rn_graph_create_image(g, "a", &RGBA8);
    uint32_t r_t = rn_graph_resource_of(g, t);
    uint32_t q0 = rn_graph_add_pass(g, "write", NULL, NULL);
    uint32_t q1 = rn_graph_add_pass(g, "sample_fs", NULL, NULL);
    uint32_t q2 = rn_graph_add_pass(g, "sample_cs", NULL, NULL);
    uint32_t q3 = rn_graph_add_pass(g, "rewrite", NULL, NULL);
    t = rn_graph_write(g, q0, t, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, q1, t, RN_ACCESS_SAMPLED_FRAGMENT);
    a = rn_graph_write(g, q1, a, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, q2, t, RN_ACCESS_SAMPLED_COMPUTE);
    a = rn_graph_write(g, q2, a, RN_ACCESS_STORAGE_RW);
    /* back to the fragment stage, already covered by the first barrier */
    uint32_t q2b = rn_graph_add_pass(g, "sample_fs_again", NULL, NULL);
    rn_graph_read(g, q2b, t, RN_ACCESS_SAMPLED_FRAGMENT);
    a = rn_graph_write(g, q2b, a, RN_ACCESS_COLOR_RW);
    t = rn_graph_write(g, q3, t, RN_ACCESS_STORAGE_WRITE);
    rn_graph_output(g, a);
    rn_graph_output(g, t);
    NC_REQUIRE(rn_graph_compile(g));
    EXPECT_BARRIER(g, q1, r_t, ST_COLOR, AC_CW, ST_FRAG, AC_SAMP, L_COLOR, L_SRO);
    /* same layout, but compute was not covered by the first barrier */
    EXPECT_BARRIER(g, q2, r_t, ST_FRAG, 0, ST_COMP, AC_SAMP, L_SRO, L_SRO);
    NC_CHECK(find_barrier(g, q2b, r_t) == NULL);
    NC_CHECK(position_of(g, q2b) < position_of(g, q3));
    EXPECT_BARRIER(g, q3, r_t, ST_FRAG | ST_COMP, 0, ST_COMP, AC_STW, L_SRO, L_GEN);
    NC_CHECK(check_graph(g) == 0);
}

static void test_imported(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    rn_res hist = rn_graph_import_image(g, "history", &RGBA16F, (void *)0x10, L_SRO, L_SRO);
    rn_res target = rn_graph_import_image(g, "target", &RGBA8, (void *)0x20, L_UNDEF, L_TSRC);
    rn_res idle = rn_graph_import_image(g, "idle", &RGBA8, NULL, L_GEN, L_SRO);
    rn_res idle_same = rn_graph_import_image(g, "idle_same", &RGBA8, NULL, L_SRO, L_SRO);
    rn_res keep = rn_graph_import_image(g, "keep", &RGBA8, NULL, L_SRO, L_UNDEF);
    rn_res tmp = rn_graph_create_image(g, "tmp", &RGBA16F);
    uint32_t r_hist = rn_graph_resource_of(g, hist), r_target = rn_graph_resource_of(g, target),
             r_idle = rn_graph_resource_of(g, idle), r_keep = rn_graph_resource_of(g, keep);
    (void)idle_same;
    uint32_t p_store = rn_graph_add_pass(g, "store_history", NULL, NULL);
    uint32_t p_repro = rn_graph_add_pass(g, "reproject", NULL, NULL);
    uint32_t p_out = rn_graph_add_pass(g, "present", NULL, NULL);
    /* overwrite of the history declared before the pass that reads last frame's */
    rn_res hist1 = rn_graph_write(g, p_store, hist, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_repro, hist, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_repro, keep, RN_ACCESS_SAMPLED_FRAGMENT);
    tmp = rn_graph_write(g, p_repro, tmp, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_out, tmp, RN_ACCESS_SAMPLED_FRAGMENT);
    target = rn_graph_write(g, p_out, target, RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, hist1);
    rn_graph_output(g, target);
    NC_REQUIRE(rn_graph_compile(g));
    NC_REQUIRE(g->order_count == 3);
    NC_CHECK(g->order[0] == p_repro && g->order[1] == p_store && g->order[2] == p_out);
    /* first use of an imported image: from its import layout, after anything before the frame */
    EXPECT_BARRIER(g, p_repro, r_hist, ST_ALL, AC_MW, ST_FRAG, AC_SAMP, L_SRO, L_SRO);
    EXPECT_BARRIER(g, p_repro, r_keep, ST_ALL, AC_MW, ST_FRAG, AC_SAMP, L_SRO, L_SRO);
    EXPECT_BARRIER(g, p_store, r_hist, ST_ALL | ST_FRAG, AC_MW, ST_COLOR, AC_CW, L_SRO, L_COLOR);
    EXPECT_BARRIER(g, p_out, r_target, ST_ALL, AC_MW, ST_COLOR, AC_CW, L_UNDEF, L_COLOR);
    NC_CHECK(g->resources[r_hist].physical == RN_GRAPH_NONE &&
             g->resources[r_target].physical == RN_GRAPH_NONE);
    NC_CHECK(g->physical_count == 1);
    /* finals: history back to SRO, target to TRANSFER_SRC, idle GENERAL->SRO; idle_same (no
     * change, unused) and keep (no export layout) get none */
    NC_REQUIRE(g->final_barrier_count == 3);
    const rn_barrier *fh = NULL, *ft = NULL, *fi = NULL;
    for (uint32_t i = 0; i < g->final_barrier_count; i++) {
        const rn_barrier *b = &g->final_barriers[i];
        if (b->resource == r_hist) fh = b;
        if (b->resource == r_target) ft = b;
        if (b->resource == r_idle) fi = b;
        NC_CHECK(b->resource != r_keep);
    }
    NC_CHECK(barrier_is(fh, ST_COLOR, AC_CW, ST_ALL, AC_MR | AC_MW, L_COLOR, L_SRO));
    NC_CHECK(barrier_is(ft, ST_COLOR, AC_CW, ST_ALL, AC_MR | AC_MW, L_COLOR, L_TSRC));
    NC_CHECK(barrier_is(fi, ST_ALL, AC_MW, ST_ALL, AC_MR | AC_MW, L_GEN, L_SRO));
    NC_CHECK(check_graph(g) == 0);
}

static void test_aliasing(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    const rn_image_desc hdr_desc = {
        VK_FORMAT_R16G16B16A16_SFLOAT, 256, 256, 0, 0, 0, RN_SIZE_ABSOLUTE};
    const rn_image_desc ldr_desc = {VK_FORMAT_R8G8B8A8_UNORM, 256, 256, 0, 0, 0, RN_SIZE_ABSOLUTE};
    rn_res a = rn_graph_create_image(g, "a", &hdr_desc);
    rn_res b = rn_graph_create_image(g, "b", &hdr_desc);
    rn_res c = rn_graph_create_image(g, "c", &hdr_desc);
    rn_res d = rn_graph_create_image(g, "d", &ldr_desc);
    rn_res imp = rn_graph_import_image(g, "imp", &hdr_desc, NULL, L_SRO, L_UNDEF);
    rn_res s1 = rn_graph_create_buffer(g, "s1", 1024);
    rn_res s2 = rn_graph_create_buffer(g, "s2", 1024);
    rn_res s3 = rn_graph_create_buffer(g, "s3", 2048);
    uint32_t ra = rn_graph_resource_of(g, a), rb = rn_graph_resource_of(g, b),
             rc = rn_graph_resource_of(g, c), rd = rn_graph_resource_of(g, d),
             ri = rn_graph_resource_of(g, imp), rs1 = rn_graph_resource_of(g, s1),
             rs2 = rn_graph_resource_of(g, s2), rs3 = rn_graph_resource_of(g, s3);
    uint32_t p0 = rn_graph_add_pass(g, "p0", NULL, NULL);
    uint32_t p1 = rn_graph_add_pass(g, "p1", NULL, NULL);
    uint32_t p2 = rn_graph_add_pass(g, "p2", NULL, NULL);
    uint32_t p3 = rn_graph_add_pass(g, "p3", NULL, NULL);
    a = rn_graph_write(g, p0, a, RN_ACCESS_COLOR_WRITE);
    s1 = rn_graph_write(g, p0, s1, RN_ACCESS_STORAGE_WRITE);
    rn_graph_read(g, p1, a, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p1, s1, RN_ACCESS_STORAGE_READ);
    rn_graph_read(g, p1, imp, RN_ACCESS_SAMPLED_FRAGMENT);
    c = rn_graph_write(g, p1, c, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p2, c, RN_ACCESS_SAMPLED_FRAGMENT);
    b = rn_graph_write(g, p2, b, RN_ACCESS_COLOR_WRITE);
    s2 = rn_graph_write(g, p2, s2, RN_ACCESS_TRANSFER_DST);
    s3 = rn_graph_write(g, p2, s3, RN_ACCESS_TRANSFER_DST);
    rn_graph_read(g, p3, b, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p3, c, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p3, s2, RN_ACCESS_UNIFORM_READ);
    rn_graph_read(g, p3, s3, RN_ACCESS_UNIFORM_READ);
    d = rn_graph_write(g, p3, d, RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, d);
    NC_REQUIRE(rn_graph_compile(g));
    NC_REQUIRE(g->order_count == 4);
    /* a [0,1] and b [2,3]: same slot; c [1,3] overlaps both; d differs; imported never */
    NC_CHECK(g->resources[ra].physical == g->resources[rb].physical);
    NC_CHECK(g->resources[rc].physical != g->resources[ra].physical);
    NC_CHECK(g->resources[rd].physical != g->resources[ra].physical &&
             g->resources[rd].physical != g->resources[rc].physical);
    NC_CHECK(g->resources[ri].physical == RN_GRAPH_NONE);
    /* s1 [0,1] and s2 [2,3] share; s3 has a different size */
    NC_CHECK(g->resources[rs1].physical == g->resources[rs2].physical);
    NC_CHECK(g->resources[rs3].physical != g->resources[rs1].physical);
    NC_CHECK(g->physical_count == 5);
    uint32_t slot = g->resources[ra].physical;
    NC_REQUIRE(slot < g->physical_count);
    NC_CHECK(g->physical_resource[slot] == ra);
    uint32_t bslot = g->resources[rs1].physical;
    NC_REQUIRE(bslot < g->physical_count);
    NC_CHECK(g->physical_buffer_usage[bslot] ==
             (VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
              VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT));
    NC_CHECK(g->resources[rs2].buffer_usage ==
             (VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT));
    /* b's first barrier discards and waits for a's last reads; c (fresh slot) waits on nothing */
    EXPECT_BARRIER(g, p2, rb, ST_FRAG, 0, ST_COLOR, AC_CW, L_UNDEF, L_COLOR);
    EXPECT_BARRIER(g, p1, rc, 0, 0, ST_COLOR, AC_CW, L_UNDEF, L_COLOR);
    /* s2 reuses s1: a buffer's first write only needs a barrier because of the alias */
    EXPECT_BARRIER(g, p2, rs2, ST_COMP, AC_STW, ST_XFER, AC_TW, L_UNDEF, L_UNDEF);
    NC_CHECK(find_barrier(g, p2, rs3) == NULL);
    NC_CHECK(find_barrier(g, p0, rs1) == NULL);
    NC_CHECK(check_graph(g) == 0);

    /* Lifetimes touching in one pass are not disjoint: a read and b written by the same pass. */
    rn_graph_reset(g);
    a = rn_graph_create_image(g, "a", &hdr_desc);
    b = rn_graph_create_image(g, "b", &hdr_desc);
    p0 = rn_graph_add_pass(g, "p0", NULL, NULL);
    p1 = rn_graph_add_pass(g, "p1", NULL, NULL);
    a = rn_graph_write(g, p0, a, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p1, a, RN_ACCESS_SAMPLED_FRAGMENT);
    b = rn_graph_write(g, p1, b, RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, b);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->physical_count == 2);
    NC_CHECK(g->resources[rn_graph_resource_of(g, a)].physical !=
             g->resources[rn_graph_resource_of(g, b)].physical);
    NC_CHECK(check_graph(g) == 0);

    /* Ping-pong blur chain: 6 passes, 2 slots; the reuse after a write waits on that write. */
    rn_graph_reset(g);
    rn_res src = rn_graph_create_image(g, "src", &ldr_desc);
    uint32_t pw = rn_graph_add_pass(g, "src", NULL, NULL);
    rn_res cur = rn_graph_write(g, pw, src, RN_ACCESS_COLOR_WRITE);
    for (int i = 0; i < 5; i++) {
        char name[16];
        snprintf(name, sizeof name, "blur%d", i);
        rn_res nxt = rn_graph_create_image(g, name, &ldr_desc);
        uint32_t p = rn_graph_add_pass(g, name, NULL, NULL);
        rn_graph_read(g, p, cur, RN_ACCESS_SAMPLED_COMPUTE);
        cur = rn_graph_write(g, p, nxt, RN_ACCESS_STORAGE_WRITE);
    }
    rn_graph_output(g, cur);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->physical_count == 2);
    NC_CHECK(check_graph(g) == 0);
    /* blur1 writes into src's memory, which blur0 sampled in compute */
    EXPECT_BARRIER(g, 2, 2, ST_COMP, 0, ST_COMP, AC_STW, L_UNDEF, L_GEN);
}

static bool error_has(const rn_graph *g, const char *needle) {
    if (!strstr(g->error, needle)) {
        fprintf(stderr, "  error is \"%s\", expected it to mention \"%s\"\n", g->error, needle);
        return false;
    }
    return true;
}

static void test_errors(void) {
    rn_graph *g = &G;

    /* read of a transient nobody wrote */
    rn_graph_reset(g);
    rn_res t = rn_graph_create_image(g, "never_written", &RGBA8);
    uint32_t p = rn_graph_add_pass(g, "reader", NULL, NULL);
    rn_graph_read(g, p, t, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_side_effect(g, p);
    NC_CHECK(!g->error[0]);
    NC_CHECK(!rn_graph_compile(g));
    NC_CHECK(error_has(g, "never_written") && error_has(g, "before"));

    /* an RW access reads too */
    rn_graph_reset(g);
    t = rn_graph_create_image(g, "blend_target", &RGBA8);
    p = rn_graph_add_pass(g, "blend", NULL, NULL);
    rn_graph_output(g, rn_graph_write(g, p, t, RN_ACCESS_COLOR_RW));
    NC_CHECK(!rn_graph_compile(g));
    NC_CHECK(error_has(g, "blend_target"));

    /* ...but an imported resource's first version is readable */
    rn_graph_reset(g);
    t = rn_graph_import_image(g, "imported", &RGBA8, NULL, L_COLOR, L_UNDEF);
    p = rn_graph_add_pass(g, "blend", NULL, NULL);
    rn_graph_output(g, rn_graph_write(g, p, t, RN_ACCESS_COLOR_RW));
    NC_CHECK(rn_graph_compile(g));
    EXPECT_BARRIER(g, p, 0, ST_ALL, AC_MW, ST_COLOR, AC_CW | AC_CR, L_COLOR, L_COLOR);

    /* writing an old version */
    rn_graph_reset(g);
    t = rn_graph_create_image(g, "img", &RGBA8);
    p = rn_graph_add_pass(g, "a", NULL, NULL);
    uint32_t q = rn_graph_add_pass(g, "b", NULL, NULL);
    rn_res t1 = rn_graph_write(g, p, t, RN_ACCESS_COLOR_WRITE);
    NC_CHECK(t1 != RN_GRAPH_NONE && !g->error[0]);
    NC_CHECK(rn_graph_write(g, q, t, RN_ACCESS_COLOR_WRITE) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "old version") && error_has(g, "img"));
    NC_CHECK(g->passes[q].access_count == 0);
    NC_CHECK(!rn_graph_compile(g)); /* the declaration error sticks */
    /* the first error is kept */
    rn_graph_read(g, 999, t1, RN_ACCESS_SAMPLED_FRAGMENT);
    NC_CHECK(error_has(g, "old version"));

    /* a cycle: versions make one expressible only by declaring accesses out of order */
    rn_graph_reset(g);
    rn_res x = rn_graph_create_image(g, "x", &RGBA8);
    rn_res y = rn_graph_create_image(g, "y", &RGBA16F);
    p = rn_graph_add_pass(g, "pa", NULL, NULL);
    q = rn_graph_add_pass(g, "pb", NULL, NULL);
    x = rn_graph_write(g, q, x, RN_ACCESS_COLOR_WRITE);
    y = rn_graph_write(g, p, y, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p, x, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, q, y, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_side_effect(g, p);
    NC_CHECK(!g->error[0]);
    NC_CHECK(!rn_graph_compile(g));
    NC_CHECK(error_has(g, "cycle"));

    /* two layouts of one image in a pass (feedback loop) */
    rn_graph_reset(g);
    rn_res d = rn_graph_create_image(g, "depth", &DEPTH);
    p = rn_graph_add_pass(g, "zfill", NULL, NULL);
    q = rn_graph_add_pass(g, "feedback", NULL, NULL);
    d = rn_graph_write(g, p, d, RN_ACCESS_DEPTH_WRITE);
    rn_graph_read(g, q, d, RN_ACCESS_SAMPLED_FRAGMENT);
    d = rn_graph_write(g, q, d, RN_ACCESS_DEPTH_RW);
    rn_graph_output(g, d);
    NC_CHECK(!g->error[0]);
    NC_CHECK(!rn_graph_compile(g));
    NC_CHECK(error_has(g, "feedback") && error_has(g, "layouts"));

    /* too many passes */
    rn_graph_reset(g);
    for (int i = 0; i < RN_GRAPH_MAX_PASSES; i++)
        NC_CHECK(rn_graph_add_pass(g, "p", NULL, NULL) == (uint32_t)i);
    NC_CHECK(!g->error[0]);
    NC_CHECK(rn_graph_add_pass(g, "one_too_many", NULL, NULL) == RN_GRAPH_NONE);
    NC_CHECK(g->pass_count == RN_GRAPH_MAX_PASSES);
    NC_CHECK(error_has(g, "too many passes"));
    NC_CHECK(!rn_graph_compile(g));

    /* too many resources */
    rn_graph_reset(g);
    for (int i = 0; i < RN_GRAPH_MAX_RESOURCES; i++)
        NC_CHECK(rn_graph_create_buffer(g, "b", 16) != RN_GRAPH_NONE);
    NC_CHECK(!g->error[0]);
    NC_CHECK(rn_graph_create_image(g, "img", &RGBA8) == RN_GRAPH_NONE);
    NC_CHECK(rn_graph_import_buffer(g, "imp", 16, NULL) == RN_GRAPH_NONE);
    NC_CHECK(g->resource_count == RN_GRAPH_MAX_RESOURCES);
    NC_CHECK(error_has(g, "too many resources"));

    /* too many versions */
    rn_graph_reset(g);
    rn_res v = rn_graph_create_buffer(g, "chain", 16);
    int ok_writes = 0;
    rn_res last = v;
    for (int i = 0; i < 40 && last != RN_GRAPH_NONE; i++) {
        uint32_t pp = rn_graph_add_pass(g, "w", NULL, NULL);
        for (int k = 0; k < RN_GRAPH_MAX_ACCESSES && last != RN_GRAPH_NONE; k++) {
            last = rn_graph_write(g, pp, last, RN_ACCESS_STORAGE_RW);
            if (last != RN_GRAPH_NONE) ok_writes++;
        }
    }
    NC_CHECK(ok_writes == RN_GRAPH_MAX_VERSIONS - 1);
    NC_CHECK(g->version_count == RN_GRAPH_MAX_VERSIONS);
    NC_CHECK(error_has(g, "versions"));

    /* too many accesses in a pass */
    rn_graph_reset(g);
    rn_res imp = rn_graph_import_buffer(g, "u", 256, NULL);
    p = rn_graph_add_pass(g, "greedy", NULL, NULL);
    for (int i = 0; i < RN_GRAPH_MAX_ACCESSES; i++)
        rn_graph_read(g, p, imp, RN_ACCESS_UNIFORM_READ);
    NC_CHECK(!g->error[0]);
    rn_graph_read(g, p, imp, RN_ACCESS_UNIFORM_READ);
    NC_CHECK(g->passes[p].access_count == RN_GRAPH_MAX_ACCESSES);
    NC_CHECK(error_has(g, "too many accesses"));

    /* invalid handles, each on a fresh graph so each error is the first */
    rn_graph_reset(g);
    imp = rn_graph_import_buffer(g, "u", 256, NULL);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    rn_graph_read(g, p, 77, RN_ACCESS_UNIFORM_READ);
    NC_CHECK(error_has(g, "invalid resource"));
    NC_CHECK(g->passes[p].access_count == 0);
    rn_graph_reset(g);
    imp = rn_graph_import_buffer(g, "u", 256, NULL);
    NC_CHECK(rn_graph_write(g, 5, imp, RN_ACCESS_STORAGE_WRITE) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "invalid pass"));
    NC_CHECK(g->version_count == 1);
    rn_graph_reset(g);
    rn_graph_output(g, RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "output"));
    rn_graph_reset(g);
    rn_graph_side_effect(g, 0);
    NC_CHECK(error_has(g, "side_effect"));
    rn_graph_reset(g);
    NC_CHECK(rn_graph_resource_of(g, 0) == RN_GRAPH_NONE);
    NC_CHECK(rn_graph_resource_of(g, RN_GRAPH_NONE) == RN_GRAPH_NONE);
    NC_CHECK(rn_graph_create_image(g, "nodesc", NULL) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "nodesc"));

    /* accesses that don't fit the resource */
    rn_graph_reset(g);
    rn_res buf = rn_graph_create_buffer(g, "buf", 64);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    NC_CHECK(rn_graph_write(g, p, buf, RN_ACCESS_COLOR_WRITE) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "buf"));
    rn_graph_reset(g);
    rn_res img = rn_graph_create_image(g, "colour", &RGBA8);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    NC_CHECK(rn_graph_write(g, p, img, RN_ACCESS_DEPTH_WRITE) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "depth"));
    rn_graph_reset(g);
    img = rn_graph_create_image(g, "z", &DEPTH);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    NC_CHECK(rn_graph_write(g, p, img, RN_ACCESS_COLOR_WRITE) == RN_GRAPH_NONE);
    NC_CHECK(g->error[0]);
    rn_graph_reset(g);
    img = rn_graph_create_image(g, "img", &RGBA8);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    rn_graph_read(g, p, img, RN_ACCESS_UNIFORM_READ);
    NC_CHECK(error_has(g, "img"));
    /* read declared with a writing access, write with a reading one, out-of-range access */
    rn_graph_reset(g);
    img = rn_graph_create_image(g, "img", &RGBA8);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    rn_graph_read(g, p, img, RN_ACCESS_COLOR_WRITE);
    NC_CHECK(error_has(g, "read"));
    rn_graph_reset(g);
    img = rn_graph_create_image(g, "img", &RGBA8);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    NC_CHECK(rn_graph_write(g, p, img, RN_ACCESS_SAMPLED_FRAGMENT) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "write"));
    rn_graph_reset(g);
    img = rn_graph_create_image(g, "img", &RGBA8);
    p = rn_graph_add_pass(g, "p", NULL, NULL);
    NC_CHECK(rn_graph_write(g, p, img, RN_ACCESS_COUNT) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "invalid access"));

    /* NULL graph: no crash */
    rn_graph_reset(NULL);
    NC_CHECK(rn_graph_create_image(NULL, "x", &RGBA8) == RN_GRAPH_NONE);
    NC_CHECK(rn_graph_add_pass(NULL, "x", NULL, NULL) == RN_GRAPH_NONE);
    NC_CHECK(!rn_graph_compile(NULL));
}

static void test_names(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    const char *longname = "a_very_long_pass_name_that_does_not_fit_in_32_bytes";
    uint32_t p = rn_graph_add_pass(g, longname, nop_record, (void *)0x99);
    rn_res r = rn_graph_create_image(g, longname, &RGBA8);
    rn_res n = rn_graph_create_buffer(g, NULL, 16);
    NC_CHECK(strlen(g->passes[p].name) == 31 && !strncmp(g->passes[p].name, longname, 31));
    NC_CHECK(strlen(g->resources[rn_graph_resource_of(g, r)].name) == 31);
    NC_CHECK(g->resources[rn_graph_resource_of(g, n)].name[0] == '\0');
    NC_CHECK(g->passes[p].record == nop_record && g->passes[p].user == (void *)0x99);
    /* desc defaults normalised */
    const rn_graph_resource *res = &g->resources[rn_graph_resource_of(g, r)];
    NC_CHECK(res->image.layers == 1 && res->image.mips == 1 &&
             res->image.samples == VK_SAMPLE_COUNT_1_BIT);
    NC_CHECK(res->image.width == 640 && res->image.format == VK_FORMAT_R8G8B8A8_UNORM);
}

/* The renderer's frame: shadow -> gbuffer (4 colour + depth, 4x MSAA) -> edges -> lighting ->
 * sky -> resolve -> tonemap -> readback, plus a luminance histogram nobody reads yet, and debug
 * views that read an intermediate instead of the tonemapped image. */
typedef enum view { VIEW_FINAL, VIEW_NORMALS, VIEW_SHADOW } view;

typedef struct frame_ids {
    uint32_t shadow, gbuffer, edges, lighting, sky, resolve, tonemap, histogram, debug, readback;
    uint32_t r_shadow, r_albedo, r_normal, r_depth, r_hdr_ms, r_hdr, r_ldr, r_debug, r_readback;
} frame_ids;

static void declare_frame(rn_graph *g, view v, bool reverse_passes, frame_ids *id) {
    rn_graph_reset(g);
    memset(id, 0xff, sizeof *id);
    /* passes may be created in any order; accesses define the dependencies */
    const char *names[] = {"shadow",  "gbuffer", "edges",     "lighting",   "sky",
                           "resolve", "tonemap", "histogram", "debug_view", "readback"};
    uint32_t *slots[] = {&id->shadow,  &id->gbuffer, &id->edges,     &id->lighting, &id->sky,
                         &id->resolve, &id->tonemap, &id->histogram, &id->debug,    &id->readback};
    const int count = 10;
    for (int i = 0; i < count; i++) {
        int k = reverse_passes ? count - 1 - i : i;
        if (k == 8 && v == VIEW_FINAL) continue;
        *slots[k] = rn_graph_add_pass(g, names[k], nop_record, NULL);
    }
    const rn_image_desc rgb10 = {VK_FORMAT_A2B10G10R10_UNORM_PACK32,
                                 640,
                                 360,
                                 0,
                                 0,
                                 VK_SAMPLE_COUNT_4_BIT,
                                 RN_SIZE_ABSOLUTE};
    rn_res shadow = rn_graph_create_image(g, "shadow", &SHADOW);
    rn_res albedo = rn_graph_create_image(g, "gb_albedo", &RGBA8_MS);
    rn_res spec = rn_graph_create_image(g, "gb_spec", &RGBA8_MS);
    rn_res normal = rn_graph_create_image(g, "gb_normal", &rgb10);
    rn_res specn = rn_graph_create_image(g, "gb_spec_normal", &rgb10);
    rn_res depth = rn_graph_create_image(g, "depth", &DEPTH_MS);
    rn_res hdr_ms = rn_graph_create_image(g, "hdr_ms", &RGBA16F_MS);
    rn_res hdr = rn_graph_create_image(g, "hdr", &RGBA16F);
    rn_res ldr = rn_graph_create_image(g, "ldr", &RGBA8);
    rn_res hist = rn_graph_create_buffer(g, "histogram", 256 * 4);
    rn_res lights = rn_graph_import_buffer(g, "lights", 4096, NULL);
    rn_res readback = rn_graph_import_buffer(g, "readback", 640 * 360 * 4, NULL);
    id->r_shadow = rn_graph_resource_of(g, shadow);
    id->r_albedo = rn_graph_resource_of(g, albedo);
    id->r_normal = rn_graph_resource_of(g, normal);
    id->r_depth = rn_graph_resource_of(g, depth);
    id->r_hdr_ms = rn_graph_resource_of(g, hdr_ms);
    id->r_hdr = rn_graph_resource_of(g, hdr);
    id->r_ldr = rn_graph_resource_of(g, ldr);
    id->r_readback = rn_graph_resource_of(g, readback);

    rn_graph_read(g, id->shadow, lights, RN_ACCESS_UNIFORM_READ);
    shadow = rn_graph_write(g, id->shadow, shadow, RN_ACCESS_DEPTH_WRITE);
    albedo = rn_graph_write(g, id->gbuffer, albedo, RN_ACCESS_COLOR_WRITE);
    spec = rn_graph_write(g, id->gbuffer, spec, RN_ACCESS_COLOR_WRITE);
    normal = rn_graph_write(g, id->gbuffer, normal, RN_ACCESS_COLOR_WRITE);
    specn = rn_graph_write(g, id->gbuffer, specn, RN_ACCESS_COLOR_WRITE);
    depth = rn_graph_write(g, id->gbuffer, depth, RN_ACCESS_DEPTH_WRITE);
    /* edge detection marks stencil */
    rn_graph_read(g, id->edges, normal, RN_ACCESS_SAMPLED_FRAGMENT);
    depth = rn_graph_write(g, id->edges, depth, RN_ACCESS_DEPTH_RW);
    rn_res gb[4] = {albedo, spec, normal, specn};
    for (int i = 0; i < 4; i++) rn_graph_read(g, id->lighting, gb[i], RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, id->lighting, shadow, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, id->lighting, depth, RN_ACCESS_DEPTH_READ);
    rn_graph_read(g, id->lighting, lights, RN_ACCESS_UNIFORM_READ);
    hdr_ms = rn_graph_write(g, id->lighting, hdr_ms, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, id->sky, depth, RN_ACCESS_DEPTH_READ);
    hdr_ms = rn_graph_write(g, id->sky, hdr_ms, RN_ACCESS_COLOR_RW);
    rn_graph_read(g, id->resolve, hdr_ms, RN_ACCESS_TRANSFER_SRC);
    hdr = rn_graph_write(g, id->resolve, hdr, RN_ACCESS_TRANSFER_DST);
    rn_graph_read(g, id->tonemap, hdr, RN_ACCESS_SAMPLED_FRAGMENT);
    ldr = rn_graph_write(g, id->tonemap, ldr, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, id->histogram, hdr, RN_ACCESS_SAMPLED_COMPUTE);
    hist = rn_graph_write(g, id->histogram, hist, RN_ACCESS_STORAGE_WRITE);
    rn_res shown = ldr;
    if (v != VIEW_FINAL) {
        rn_res dbg = rn_graph_create_image(g, "debug", &RGBA8);
        id->r_debug = rn_graph_resource_of(g, dbg);
        if (v == VIEW_NORMALS) rn_graph_read(g, id->debug, normal, RN_ACCESS_SAMPLED_FRAGMENT);
        else rn_graph_read(g, id->debug, shadow, RN_ACCESS_SAMPLED_FRAGMENT);
        shown = rn_graph_write(g, id->debug, dbg, RN_ACCESS_COLOR_WRITE);
    }
    rn_graph_read(g, id->readback, shown, RN_ACCESS_TRANSFER_SRC);
    readback = rn_graph_write(g, id->readback, readback, RN_ACCESS_TRANSFER_DST);
    rn_graph_side_effect(g, id->readback);
}

static void expect_names(const rn_graph *g, const char *const *names, uint32_t n) {
    NC_CHECKF(g->order_count == n, "order_count %u, expected %u", g->order_count, n);
    for (uint32_t i = 0; i < n && i < g->order_count; i++)
        NC_CHECKF(!strcmp(g->passes[g->order[i]].name, names[i]), "order[%u] = %s, expected %s", i,
                  g->passes[g->order[i]].name, names[i]);
}

static void test_full_frame(void) {
    rn_graph *g = &G;
    frame_ids id;
    for (int rev = 0; rev < 2; rev++) {
        declare_frame(g, VIEW_FINAL, rev, &id);
        NC_REQUIRE(!g->error[0]);
        NC_REQUIRE(rn_graph_compile(g));
        NC_CHECK(check_graph(g) == 0);
        NC_CHECK(g->passes[id.histogram].culled);
        NC_CHECK(!g->passes[id.lighting].culled && !g->passes[id.readback].culled);
        if (!rev) {
            const char *order[] = {"shadow", "gbuffer", "edges",   "lighting",
                                   "sky",    "resolve", "tonemap", "readback"};
            expect_names(g, order, 8);
        } else {
            /* reversed creation: gbuffer's chain comes first (lower index), shadow when needed */
            NC_CHECK(g->order_count == 8);
            NC_CHECK(position_of(g, id.shadow) < position_of(g, id.lighting));
            NC_CHECK(position_of(g, id.edges) < position_of(g, id.lighting));
            NC_CHECK(position_of(g, id.tonemap) == 6 && position_of(g, id.readback) == 7);
        }
        /* hdr is resolved into by a transfer and sampled; never used by the culled histogram */
        NC_CHECK(g->resources[id.r_hdr].usage ==
                 (VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT));
        NC_CHECK(g->resources[id.r_hdr_ms].usage ==
                 (VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT));
        NC_CHECK(g->resources[id.r_depth].usage == VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
        /* edges: DEPTH_RW after gbuffer's write; lighting: read-only test */
        EXPECT_BARRIER(g, id.edges, id.r_depth, ST_TESTS, AC_DSW, ST_TESTS, AC_DSR | AC_DSW, L_DS,
                       L_DS);
        EXPECT_BARRIER(g, id.lighting, id.r_depth, ST_TESTS, AC_DSW, ST_TESTS, AC_DSR, L_DS,
                       L_DSRO);
        NC_CHECK(find_barrier(g, id.sky, id.r_depth) == NULL);
        EXPECT_BARRIER(g, id.resolve, id.r_hdr_ms, ST_COLOR, AC_CW, ST_XFER, AC_TR, L_COLOR,
                       L_TSRC);
        EXPECT_BARRIER(g, id.resolve, id.r_hdr, 0, 0, ST_XFER, AC_TW, L_UNDEF, L_TDST);
        EXPECT_BARRIER(g, id.tonemap, id.r_hdr, ST_XFER, AC_TW, ST_FRAG, AC_SAMP, L_TDST, L_SRO);
        NC_CHECK(g->resources[id.r_readback].physical == RN_GRAPH_NONE);
        /* gbuffer MSAA colour targets are all alive together: 2 RGBA8_MS + 2 rgb10 slots */
        NC_CHECK(g->resources[id.r_albedo].physical != RN_GRAPH_NONE);
    }

    /* view=normals: only the G-buffer feeds the readback */
    for (int rev = 0; rev < 2; rev++) {
        declare_frame(g, VIEW_NORMALS, rev, &id);
        NC_REQUIRE(rn_graph_compile(g));
        NC_CHECK(check_graph(g) == 0);
        const char *order[] = {"gbuffer", "debug_view", "readback"};
        expect_names(g, order, 3);
        NC_CHECK(g->passes[id.shadow].culled && g->passes[id.edges].culled &&
                 g->passes[id.lighting].culled && g->passes[id.sky].culled &&
                 g->passes[id.resolve].culled && g->passes[id.tonemap].culled &&
                 g->passes[id.histogram].culled);
        NC_CHECK(!g->resources[id.r_shadow].used && !g->resources[id.r_hdr].used &&
                 !g->resources[id.r_ldr].used);
        NC_CHECK(g->resources[id.r_shadow].physical == RN_GRAPH_NONE);
        /* depth written by the G-buffer pass still exists (it's a depth test target) */
        NC_CHECK(g->resources[id.r_depth].used);
        NC_CHECK(g->resources[id.r_normal].usage ==
                 (VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT));
        EXPECT_BARRIER(g, id.debug, id.r_normal, ST_COLOR, AC_CW, ST_FRAG, AC_SAMP, L_COLOR, L_SRO);
        EXPECT_BARRIER(g, id.readback, id.r_debug, ST_COLOR, AC_CW, ST_XFER, AC_TR, L_COLOR,
                       L_TSRC);
        /* 4 gbuffer colour + depth + debug */
        NC_CHECK(g->physical_count == 6);
    }

    /* view=shadow */
    declare_frame(g, VIEW_SHADOW, false, &id);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(check_graph(g) == 0);
    const char *order[] = {"shadow", "debug_view", "readback"};
    expect_names(g, order, 3);
    NC_CHECK(g->passes[id.gbuffer].culled);
    EXPECT_BARRIER(g, id.debug, id.r_shadow, ST_TESTS, AC_DSW, ST_FRAG, AC_SAMP, L_DS, L_DSRO);
    NC_CHECK(g->physical_count == 2);
}

/* Load/store ops derived from the declared accesses: a clear where the pass asked for one, a
 * load where the access reads the previous contents, else don't-care; a store where a kept pass
 * reads the version produced, for outputs and the final contents of imports, else don't-care;
 * read-only depth stores nothing. A deferred frame in miniature. */
static void test_attachment_ops(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    const VkClearValue black = {.color = {{0.f, 0.f, 0.f, 1.f}}};
    const VkClearValue far = {.depthStencil = {0.f, 0}};
    rn_res albedo = rn_graph_create_image(g, "albedo", &RGBA8);
    rn_res depth = rn_graph_create_image(g, "depth", &DEPTH);
    rn_res velocity = rn_graph_create_image(g, "velocity", &RGBA16F); /* nobody reads it */
    rn_res zprepass = rn_graph_create_image(g, "zscratch", &DEPTH);   /* nor this */
    rn_res hdr = rn_graph_create_image(g, "hdr", &RGBA16F);
    rn_res ldr = rn_graph_import_image(g, "swapchain", &RGBA8, NULL, L_UNDEF, L_TSRC);
    rn_res dbg = rn_graph_create_image(g, "debug", &RGBA8);
    uint32_t p_gbuf = rn_graph_add_pass(g, "gbuffer", NULL, NULL);
    uint32_t p_light = rn_graph_add_pass(g, "lighting", NULL, NULL);
    uint32_t p_emis = rn_graph_add_pass(g, "emissive", NULL, NULL);
    uint32_t p_tone = rn_graph_add_pass(g, "tonemap", NULL, NULL);
    uint32_t p_dbg = rn_graph_add_pass(g, "debug view", NULL, NULL); /* culled */
    rn_res albedo1 = rn_graph_write_clear(g, p_gbuf, albedo, RN_ACCESS_COLOR_WRITE, black);
    rn_res depth1 = rn_graph_write_clear(g, p_gbuf, depth, RN_ACCESS_DEPTH_WRITE, far);
    rn_res velocity1 = rn_graph_write(g, p_gbuf, velocity, RN_ACCESS_COLOR_WRITE);
    rn_res zscratch1 = rn_graph_write(g, p_gbuf, zprepass, RN_ACCESS_DEPTH_WRITE);
    rn_graph_read(g, p_light, albedo1, RN_ACCESS_SAMPLED_FRAGMENT);
    /* sampled and depth-tested in one pass: read-only depth for both */
    rn_graph_read(g, p_light, depth1, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_light, depth1, RN_ACCESS_DEPTH_READ);
    rn_res hdr1 = rn_graph_write(g, p_light, hdr, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_emis, depth1, RN_ACCESS_DEPTH_READ);
    rn_res hdr2 = rn_graph_write(g, p_emis, hdr1, RN_ACCESS_COLOR_RW);
    rn_graph_read(g, p_tone, hdr2, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_res ldr1 = rn_graph_write(g, p_tone, ldr, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_dbg, velocity1, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_dbg, albedo1, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_write(g, p_dbg, dbg, RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, ldr1);
    NC_REQUIRE(!g->error[0]);
    /* nothing before compiling */
    rn_graph_attachment a;
    NC_CHECK(!rn_graph_attachment_ops(g, p_gbuf, albedo1, &a));
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(check_graph(g) == 0);
    NC_CHECK(g->passes[p_dbg].culled);

    /* gbuffer: cleared targets that lighting reads are stored; the velocity target only the
     * culled debug view reads, and the unsampled depth, are neither loaded nor stored */
    EXPECT_OPS(g, p_gbuf, albedo1, LD_CLEAR, SO_STORE, L_COLOR);
    EXPECT_OPS(g, p_gbuf, depth1, LD_CLEAR, SO_STORE, L_DS);
    EXPECT_OPS(g, p_gbuf, velocity1, LD_DC, SO_DC, L_COLOR);
    EXPECT_OPS(g, p_gbuf, zscratch1, LD_DC, SO_DC, L_DS);
    NC_REQUIRE(rn_graph_attachment_ops(g, p_gbuf, albedo1, &a));
    NC_CHECK(a.access == RN_ACCESS_COLOR_WRITE && a.clear.color.float32[3] == 1.f &&
             a.clear.color.float32[0] == 0.f);
    NC_REQUIRE(rn_graph_attachment_ops(g, p_gbuf, depth1, &a));
    NC_CHECK(a.access == RN_ACCESS_DEPTH_WRITE && a.clear.depthStencil.depth == 0.f);
    /* any version of the resource names it: the one written, or the one before */
    EXPECT_OPS(g, p_gbuf, albedo, LD_CLEAR, SO_STORE, L_COLOR);

    /* lighting: the depth read-only both as attachment and sampler (one barrier, one layout) */
    EXPECT_OPS(g, p_light, depth1, LD_LOAD, SO_NONE, L_DSRO);
    NC_REQUIRE(rn_graph_attachment_ops(g, p_light, depth1, &a));
    NC_CHECK(a.access == RN_ACCESS_DEPTH_READ);
    EXPECT_BARRIER(g, p_light, rn_graph_resource_of(g, depth), ST_TESTS, AC_DSW, ST_FRAG | ST_TESTS,
                   AC_SAMP | AC_DSR, L_DS, L_DSRO);
    EXPECT_OPS(g, p_light, hdr1, LD_DC, SO_STORE, L_COLOR); /* emissive blends onto it */
    /* sampled only: no attachment ops */
    NC_CHECK(!rn_graph_attachment_ops(g, p_light, albedo1, &a));

    /* emissive: blends (loads), tests read-only; tonemap reads the result */
    EXPECT_OPS(g, p_emis, hdr1, LD_LOAD, SO_STORE, L_COLOR);
    EXPECT_OPS(g, p_emis, hdr2, LD_LOAD, SO_STORE, L_COLOR);
    EXPECT_OPS(g, p_emis, depth1, LD_LOAD, SO_NONE, L_DSRO);
    NC_CHECK(find_barrier(g, p_emis, rn_graph_resource_of(g, depth)) == NULL);

    /* the frame output, an import written without being read first */
    EXPECT_OPS(g, p_tone, ldr1, LD_DC, SO_STORE, L_COLOR);
    NC_CHECK(!rn_graph_attachment_ops(g, p_tone, hdr2, &a));

    /* culled passes, bad handles, other passes' resources: none */
    NC_CHECK(!rn_graph_attachment_ops(g, p_dbg, dbg, &a));
    NC_CHECK(!rn_graph_attachment_ops(g, p_tone, albedo1, &a));
    NC_CHECK(!rn_graph_attachment_ops(g, 99, ldr1, &a));
    NC_CHECK(!rn_graph_attachment_ops(g, p_tone, RN_GRAPH_NONE, &a));
    NC_CHECK(!rn_graph_attachment_ops(NULL, p_tone, ldr1, &a));
    /* a declaration after compiling makes the results stale */
    rn_graph_add_pass(g, "late", NULL, NULL);
    NC_CHECK(!rn_graph_attachment_ops(g, p_tone, ldr1, &a));
    NC_REQUIRE(rn_graph_compile(g));
    EXPECT_OPS(g, p_tone, ldr1, LD_DC, SO_STORE, L_COLOR);
}

/* Stores of versions nobody reads in the frame: transient outputs and the final contents of an
 * imported image are stored, an import's earlier contents overwritten unread are not, nor are
 * versions whose only reader was culled. Resolve targets and depth read-modify-write. */
static void test_attachment_store(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    rn_res hist = rn_graph_import_image(g, "history", &RGBA16F, NULL, L_SRO, L_UNDEF);
    rn_res shadow = rn_graph_import_image(g, "shadow", &SHADOW, NULL, L_UNDEF, L_DSRO);
    rn_res out = rn_graph_create_image(g, "out", &RGBA8);
    rn_res ms = rn_graph_create_image(g, "colour 4x", &RGBA8_MS);
    rn_res resolved = rn_graph_create_image(g, "colour", &RGBA8);
    rn_res depth = rn_graph_create_image(g, "depth", &DEPTH);
    rn_res stencil = rn_graph_create_image(g, "stencil", &DEPTH_MS);
    uint32_t p_a = rn_graph_add_pass(g, "history a", NULL, NULL);
    uint32_t p_b = rn_graph_add_pass(g, "history b", NULL, NULL);
    uint32_t p_c = rn_graph_add_pass(g, "history c", NULL, NULL);
    uint32_t p_sh = rn_graph_add_pass(g, "shadow", NULL, NULL);
    uint32_t p_draw = rn_graph_add_pass(g, "draw", NULL, NULL);
    uint32_t p_decal = rn_graph_add_pass(g, "decals", NULL, NULL);
    uint32_t p_mark = rn_graph_add_pass(g, "mark", NULL, NULL);
    uint32_t p_use = rn_graph_add_pass(g, "use marks", NULL, NULL);
    uint32_t p_peek = rn_graph_add_pass(g, "peek", NULL, NULL); /* culled reader */
    /* history: overwritten unread (a), then overwritten again and blended onto (b, c) */
    rn_res h1 = rn_graph_write(g, p_a, hist, RN_ACCESS_COLOR_WRITE);
    rn_res h2 = rn_graph_write(g, p_b, h1, RN_ACCESS_COLOR_WRITE);
    rn_res h3 = rn_graph_write(g, p_c, h2, RN_ACCESS_COLOR_RW);
    rn_graph_side_effect(g, p_a);
    rn_graph_side_effect(g, p_b);
    rn_graph_side_effect(g, p_c);
    rn_res s1 = rn_graph_write_clear(g, p_sh, shadow, RN_ACCESS_DEPTH_WRITE,
                                     (VkClearValue){.depthStencil = {1.f, 0}});
    rn_graph_side_effect(g, p_sh);
    /* draw: 4x colour resolved in the pass, depth cleared, then loaded by decals */
    rn_res ms1 = rn_graph_write(g, p_draw, ms, RN_ACCESS_COLOR_WRITE);
    rn_res res1 = rn_graph_write(g, p_draw, resolved, RN_ACCESS_RESOLVE_DST);
    rn_res d1 = rn_graph_write_clear(g, p_draw, depth, RN_ACCESS_DEPTH_WRITE,
                                     (VkClearValue){.depthStencil = {0.f, 0}});
    rn_res res2 = rn_graph_write(g, p_decal, res1, RN_ACCESS_COLOR_RW);
    rn_res d2 = rn_graph_write(g, p_decal, d1, RN_ACCESS_DEPTH_RW);
    rn_graph_read(g, p_peek, d2, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_read(g, p_peek, ms1, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_write(g, p_peek, out, RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, res2);
    /* the MSAA edge stencil: marked, then tested read-modify-write by its last user */
    rn_res st1 = rn_graph_write_clear(g, p_mark, stencil, RN_ACCESS_DEPTH_WRITE,
                                      (VkClearValue){.depthStencil = {0.f, 0}});
    rn_res st2 = rn_graph_write(g, p_use, st1, RN_ACCESS_DEPTH_RW);
    rn_graph_side_effect(g, p_use);
    NC_REQUIRE(!g->error[0]);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(check_graph(g) == 0);
    NC_CHECK(g->passes[p_peek].culled && !g->passes[p_decal].culled);

    EXPECT_OPS(g, p_a, h1, LD_DC, SO_DC, L_COLOR);      /* overwritten by b unread */
    EXPECT_OPS(g, p_b, h2, LD_DC, SO_STORE, L_COLOR);   /* c loads it */
    EXPECT_OPS(g, p_c, h3, LD_LOAD, SO_STORE, L_COLOR); /* the import's final contents */
    EXPECT_OPS(g, p_sh, s1, LD_CLEAR, SO_STORE, L_DS);  /* persistent shadow maps */
    EXPECT_OPS(g, p_draw, ms1, LD_DC, SO_DC, L_COLOR);  /* read only by the culled peek */
    EXPECT_OPS(g, p_draw, res1, LD_DC, SO_STORE, L_COLOR);
    EXPECT_OPS(g, p_draw, d1, LD_CLEAR, SO_STORE, L_DS);      /* decals load it */
    EXPECT_OPS(g, p_decal, res2, LD_LOAD, SO_STORE, L_COLOR); /* a frame output */
    EXPECT_OPS(g, p_decal, d2, LD_LOAD, SO_DC, L_DS);         /* its last (kept) user */
    EXPECT_OPS(g, p_mark, st1, LD_CLEAR, SO_STORE, L_DS);
    EXPECT_OPS(g, p_use, st2, LD_LOAD, SO_DC, L_DS);

    /* an import whose last writer is culled: the kept write before it holds the final contents */
    rn_graph_reset(g);
    hist = rn_graph_import_image(g, "history", &RGBA16F, NULL, L_SRO, L_UNDEF);
    p_a = rn_graph_add_pass(g, "kept", NULL, NULL);
    p_b = rn_graph_add_pass(g, "culled", NULL, NULL);
    h1 = rn_graph_write(g, p_a, hist, RN_ACCESS_COLOR_WRITE);
    rn_graph_write(g, p_b, h1, RN_ACCESS_COLOR_RW);
    rn_graph_side_effect(g, p_a);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->passes[p_b].culled);
    EXPECT_OPS(g, p_a, h1, LD_DC, SO_STORE, L_COLOR);

    /* only a discarding write can clear */
    rn_graph_reset(g);
    rn_res c = rn_graph_create_image(g, "c", &RGBA8);
    p_a = rn_graph_add_pass(g, "p", NULL, NULL);
    c = rn_graph_write(g, p_a, c, RN_ACCESS_COLOR_WRITE);
    NC_CHECK(rn_graph_write_clear(g, p_a, c, RN_ACCESS_COLOR_RW, (VkClearValue){0}) ==
             RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "clear"));
    rn_graph_reset(g);
    c = rn_graph_create_image(g, "c", &RGBA8);
    p_a = rn_graph_add_pass(g, "p", NULL, NULL);
    NC_CHECK(rn_graph_write_clear(g, p_a, c, RN_ACCESS_RESOLVE_DST, (VkClearValue){0}) ==
             RN_GRAPH_NONE);
    NC_CHECK(rn_graph_write_clear(g, p_a, c, RN_ACCESS_STORAGE_WRITE, (VkClearValue){0}) ==
             RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "clear"));
    /* and a clear still checks the rest: a depth clear of a colour image */
    rn_graph_reset(g);
    c = rn_graph_create_image(g, "c", &RGBA8);
    p_a = rn_graph_add_pass(g, "p", NULL, NULL);
    NC_CHECK(rn_graph_write_clear(g, p_a, c, RN_ACCESS_DEPTH_WRITE, (VkClearValue){0}) ==
             RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "depth access to colour image"));
    NC_CHECK(rn_graph_write_clear(NULL, 0, 0, RN_ACCESS_COLOR_WRITE, (VkClearValue){0}) ==
             RN_GRAPH_NONE);
}

/* Images sized relative to the frame: rounded up (half of 161 is 81), resolved at declaration,
 * aliased like any image of the same resolved description; absolute sizes unchanged. */
static void test_relative_sizes(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    rn_graph_set_frame_size(g, 161, 91);
    uint32_t w = 0, h = 0;
    rn_graph_rel_size(g, RN_SIZE_HALF, &w, &h);
    NC_CHECK(w == 81 && h == 46);
    rn_graph_rel_size(g, RN_SIZE_QUARTER, &w, &h);
    NC_CHECK(w == 41 && h == 23);
    rn_graph_rel_size(g, RN_SIZE_FULL, &w, &h);
    NC_CHECK(w == 161 && h == 91);
    const rn_image_desc half = {.format = VK_FORMAT_R16G16B16A16_SFLOAT, .rel = RN_SIZE_HALF};
    const rn_image_desc quarter = {.format = VK_FORMAT_R16G16B16A16_SFLOAT,
                                   .width = 7, /* ignored */
                                   .rel = RN_SIZE_QUARTER};
    const rn_image_desc full = {.format = VK_FORMAT_R8G8B8A8_UNORM, .rel = RN_SIZE_FULL};
    const rn_image_desc abs81 = {
        .format = VK_FORMAT_R16G16B16A16_SFLOAT, .width = 81, .height = 46};
    rn_res a = rn_graph_create_image(g, "half a", &half);
    rn_res b = rn_graph_create_image(g, "half b", &half);
    rn_res q = rn_graph_create_image(g, "quarter", &quarter);
    rn_res f = rn_graph_create_image(g, "full", &full);
    rn_res x = rn_graph_create_image(g, "absolute", &abs81);
    rn_res big = rn_graph_create_image(g, "absolute big", &RGBA8);
    uint32_t ra = rn_graph_resource_of(g, a), rb = rn_graph_resource_of(g, b),
             rq = rn_graph_resource_of(g, q), rf = rn_graph_resource_of(g, f),
             rx = rn_graph_resource_of(g, x), rbig = rn_graph_resource_of(g, big);
    NC_CHECK(g->resources[ra].image.width == 81 && g->resources[ra].image.height == 46);
    NC_CHECK(g->resources[rq].image.width == 41 && g->resources[rq].image.height == 23);
    NC_CHECK(g->resources[rf].image.width == 161 && g->resources[rf].image.height == 91);
    NC_CHECK(g->resources[rbig].image.width == 640 && g->resources[rbig].image.height == 360 &&
             g->resources[rbig].image.rel == RN_SIZE_ABSOLUTE);
    NC_CHECK(g->resources[ra].image.rel == RN_SIZE_HALF && g->resources[ra].image.layers == 1);
    /* a chain: half a -> quarter -> half b -> quarter 2 -> absolute 81x46 -> full. The three
     * 81x46 ones (two relative, one absolute) have disjoint lifetimes: one slot; the quarters
     * another */
    rn_res q2 = rn_graph_create_image(g, "quarter 2", &quarter);
    uint32_t rq2 = rn_graph_resource_of(g, q2);
    uint32_t p0 = rn_graph_add_pass(g, "down", NULL, NULL);
    uint32_t p1 = rn_graph_add_pass(g, "down more", NULL, NULL);
    uint32_t p2 = rn_graph_add_pass(g, "up", NULL, NULL);
    uint32_t p3 = rn_graph_add_pass(g, "down again", NULL, NULL);
    uint32_t p4 = rn_graph_add_pass(g, "up again", NULL, NULL);
    uint32_t p5 = rn_graph_add_pass(g, "compose", NULL, NULL);
    a = rn_graph_write(g, p0, a, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p1, a, RN_ACCESS_SAMPLED_FRAGMENT);
    q = rn_graph_write(g, p1, q, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p2, q, RN_ACCESS_SAMPLED_FRAGMENT);
    b = rn_graph_write(g, p2, b, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p3, b, RN_ACCESS_SAMPLED_FRAGMENT);
    q2 = rn_graph_write(g, p3, q2, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p4, q2, RN_ACCESS_SAMPLED_FRAGMENT);
    x = rn_graph_write(g, p4, x, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p5, x, RN_ACCESS_SAMPLED_FRAGMENT);
    f = rn_graph_write(g, p5, f, RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, f);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(check_graph(g) == 0);
    NC_CHECK(g->resources[ra].physical == g->resources[rb].physical);
    NC_CHECK(g->resources[rx].physical == g->resources[ra].physical);
    NC_CHECK(g->resources[rq].physical == g->resources[rq2].physical);
    NC_CHECK(g->resources[rq].physical != g->resources[ra].physical);
    NC_CHECK(g->physical_count == 3); /* 81x46, 41x23, 161x91 */

    char *t = NULL;
    size_t n = 0;
    FILE *mf = open_memstream(&t, &n);
    NC_REQUIRE(mf);
    rn_graph_dump(g, mf, RN_GRAPH_DUMP_TEXT);
    fclose(mf);
    NC_REQUIRE(t);
    NC_CHECK(strstr(t, "  half a               81x46 RGBA16F (half), slot 0, passes 1..2\n"));
    NC_CHECK(strstr(t, "  half b               81x46 RGBA16F (half), slot 0, passes 3..4\n"));
    NC_CHECK(strstr(t, "  quarter              41x23 RGBA16F (quarter), slot 1, passes 2..3\n"));
    NC_CHECK(strstr(t, "  full                 161x91 RGBA8 (full), slot 2, passes 6..6\n"));
    NC_CHECK(strstr(t, "  absolute             81x46 RGBA16F, slot 0, passes 5..6\n"));
    free(t);

    /* a half of an even size is exact, of 1 is 1; an imported image resolves too */
    rn_graph_reset(g);
    rn_graph_set_frame_size(g, 1, 2);
    rn_graph_rel_size(g, RN_SIZE_QUARTER, &w, &h);
    NC_CHECK(w == 1 && h == 1);
    rn_graph_set_frame_size(g, 320, 180);
    rn_res imp = rn_graph_import_image(g, "imp", &half, NULL, L_UNDEF, L_UNDEF);
    NC_CHECK(g->resources[rn_graph_resource_of(g, imp)].image.width == 160 &&
             g->resources[rn_graph_resource_of(g, imp)].image.height == 90);
    NC_CHECK(!g->error[0]);

    /* reset forgets the frame size: a relative image without one is an error */
    rn_graph_reset(g);
    NC_CHECK(g->frame_width == 0 && g->frame_height == 0);
    rn_graph_rel_size(g, RN_SIZE_HALF, &w, &h);
    NC_CHECK(w == 0 && h == 0);
    NC_CHECK(rn_graph_create_image(g, "lost", &half) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "lost") && error_has(g, "frame size"));
    NC_CHECK(!rn_graph_compile(g));
    /* absolute images need none */
    rn_graph_reset(g);
    NC_CHECK(rn_graph_create_image(g, "fine", &RGBA8) != RN_GRAPH_NONE && !g->error[0]);
    /* an empty frame size, an unknown relative size */
    rn_graph_reset(g);
    rn_graph_set_frame_size(g, 0, 90);
    NC_CHECK(error_has(g, "frame size"));
    rn_graph_reset(g);
    rn_graph_set_frame_size(g, 160, 90);
    rn_image_desc bad = half;
    bad.rel = RN_SIZE_REL_COUNT;
    NC_CHECK(rn_graph_create_image(g, "bad", &bad) == RN_GRAPH_NONE);
    NC_CHECK(error_has(g, "relative size"));
}

/* One graph object reused across frames, including after a failed frame; compiling twice gives
 * the same result. */
static void test_reset_reuse(void) {
    rn_graph *g = &G;
    frame_ids id;
    declare_frame(g, VIEW_FINAL, false, &id);
    NC_REQUIRE(rn_graph_compile(g));
    uint32_t order1[RN_GRAPH_MAX_PASSES], n1 = g->order_count, phys1 = g->physical_count;
    memcpy(order1, g->order, sizeof order1);
    uint32_t barriers1 = 0;
    for (uint32_t p = 0; p < g->pass_count; p++) barriers1 += g->passes[p].barrier_count;

    NC_REQUIRE(rn_graph_compile(g)); /* recompiling the same declarations */
    uint32_t barriers2 = 0;
    for (uint32_t p = 0; p < g->pass_count; p++) barriers2 += g->passes[p].barrier_count;
    NC_CHECK(g->order_count == n1 && !memcmp(order1, g->order, n1 * sizeof(uint32_t)));
    NC_CHECK(barriers1 == barriers2 && g->physical_count == phys1);
    NC_CHECK(check_graph(g) == 0);

    /* a broken frame */
    rn_graph_reset(g);
    rn_res t = rn_graph_create_image(g, "t", &RGBA8);
    uint32_t p = rn_graph_add_pass(g, "p", NULL, NULL);
    rn_graph_read(g, p, t, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_side_effect(g, p);
    NC_CHECK(!rn_graph_compile(g));
    NC_CHECK(g->error[0]);

    /* a smaller frame afterwards: nothing stale */
    rn_graph_reset(g);
    NC_CHECK(!g->error[0] && g->pass_count == 0 && g->resource_count == 0 && g->version_count == 0);
    rn_res b = rn_graph_create_buffer(g, "b", 16);
    p = rn_graph_add_pass(g, "only", NULL, NULL);
    rn_graph_output(g, rn_graph_write(g, p, b, RN_ACCESS_TRANSFER_DST));
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->order_count == 1 && g->order[0] == 0 && g->physical_count == 1 &&
             g->final_barrier_count == 0);
    NC_CHECK(g->passes[0].barrier_count == 0 && !g->passes[0].culled);
    NC_CHECK(g->passes[1].barrier_count == 0 && g->passes[1].access_count == 0);

    /* and the full frame again gives the first frame's result */
    declare_frame(g, VIEW_FINAL, false, &id);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(g->order_count == n1 && !memcmp(order1, g->order, n1 * sizeof(uint32_t)) &&
             g->physical_count == phys1);
}

/* The dump (rn_graph_dump.c): execution order, accesses, barriers with layouts, culled passes,
 * slots shared by aliases, export transitions; and the same graph as Graphviz dot. */
static char *dump_of(const rn_graph *g, rn_graph_dump_format fmt) {
    char *text = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&text, &n);
    if (!f) return NULL;
    rn_graph_dump(g, f, fmt);
    fclose(f);
    return text;
}

static void test_dump(void) {
    rn_graph *g = &G;
    rn_graph_reset(g);
    const rn_image_desc hdr = {VK_FORMAT_R16G16B16A16_SFLOAT, 256, 128, 0, 0, 0, RN_SIZE_ABSOLUTE};
    rn_res a = rn_graph_create_image(g, "first", &hdr);
    rn_res b = rn_graph_create_image(g, "second", &hdr);
    rn_res out = rn_graph_import_image(g, "out", &RGBA8, NULL, L_UNDEF, L_TSRC);
    rn_res unused = rn_graph_create_image(g, "spare", &RGBA8_MS);
    uint32_t p_late = rn_graph_add_pass(g, "compose", NULL, NULL);
    uint32_t p_mid = rn_graph_add_pass(g, "blur", NULL, NULL);
    uint32_t p_early = rn_graph_add_pass(g, "draw", NULL, NULL);
    uint32_t p_dead = rn_graph_add_pass(g, "debug", NULL, NULL);
    a = rn_graph_write(g, p_early, a, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_mid, a, RN_ACCESS_SAMPLED_FRAGMENT);
    b = rn_graph_write(g, p_mid, b, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_late, b, RN_ACCESS_SAMPLED_FRAGMENT);
    out = rn_graph_write(g, p_late, out, RN_ACCESS_COLOR_WRITE);
    rn_graph_write(g, p_dead, unused, RN_ACCESS_COLOR_WRITE);
    rn_graph_output(g, out);
    NC_REQUIRE(rn_graph_compile(g));
    NC_CHECK(check_graph(g) == 0);
    /* first [draw, blur] and second [blur, compose] overlap at blur: two slots */
    NC_REQUIRE(g->physical_count == 2);
    char *t = dump_of(g, RN_GRAPH_DUMP_TEXT);
    NC_REQUIRE(t);
    printf("%s", t);
    NC_CHECK(strstr(t, "frame graph: 4 passes (1 culled), 4 resources (1 imported), 2 transient "
                       "in 2 slots\n"));
    /* execution order, not declaration order, each with its numbered line */
    const char *d = strstr(t, " 1. draw\n"), *bl = strstr(t, " 2. blur\n"),
               *c = strstr(t, " 3. compose\n");
    NC_CHECK(d && bl && c && d < bl && bl < c);
    NC_CHECK(!strstr(t, ". debug"));
    NC_CHECK(strstr(t, "culled: debug\n"));
    NC_CHECK(strstr(t, "barrier first                color-attachment -> shader-read\n"));
    NC_CHECK(strstr(t, "reads   first                sampled-fragment\n"));
    NC_CHECK(strstr(t, "writes  out                  color-write (load dont-care, store store)\n"));
    NC_CHECK(strstr(t, "  first                256x128 RGBA16F, slot 0, passes 1..2\n"));
    NC_CHECK(strstr(t, "  second               256x128 RGBA16F, slot 1, passes 2..3\n"));
    NC_CHECK(strstr(t, "  out                  640x360 RGBA8, imported\n"));
    NC_CHECK(strstr(t, "  spare                640x360 RGBA8 x4 samples, unused\n"));
    NC_CHECK(strstr(t, "export out                  color-attachment -> transfer-src\n"));
    free(t);

    char *dot = dump_of(g, RN_GRAPH_DUMP_DOT);
    NC_REQUIRE(dot);
    NC_CHECK(!strncmp(dot, "digraph frame {\n", 16));
    char want[96];
    snprintf(want, sizeof want, "  p%u [shape=box, label=\"debug\", style=dashed];\n", p_dead);
    NC_CHECK(strstr(dot, want));
    snprintf(want, sizeof want,
             "  p%u -> r%u [label=\"color-write\\nload dont-care, store store\"];\n", p_early,
             rn_graph_resource_of(g, a));
    NC_CHECK(strstr(dot, want));
    snprintf(want, sizeof want, "  r%u -> p%u [label=\"sampled-fragment\"];\n",
             rn_graph_resource_of(g, a), p_mid);
    NC_CHECK(strstr(dot, want));
    snprintf(want, sizeof want, "  p%u -> r%u [label=\"color-write\"];\n", p_dead,
             rn_graph_resource_of(g, unused)); /* a culled pass has no ops */
    NC_CHECK(strstr(dot, want));
    size_t n = strlen(dot);
    NC_CHECK(n > 2 && !strcmp(dot + n - 2, "}\n"));
    free(dot);

    /* every attachment access shows its load and store ops (text), on the edge of what it
     * writes, or reads for read-only depth (dot); sampling shows none */
    rn_graph_reset(g);
    rn_res col = rn_graph_create_image(g, "colour", &RGBA8);
    rn_res z = rn_graph_create_image(g, "z", &DEPTH);
    rn_res mask = rn_graph_create_image(g, "mask", &RGBA8);
    rn_res fin = rn_graph_import_image(g, "final", &RGBA8, NULL, L_UNDEF, L_TSRC);
    uint32_t p_draw = rn_graph_add_pass(g, "draw", NULL, NULL);
    uint32_t p_blend = rn_graph_add_pass(g, "blend", NULL, NULL);
    uint32_t p_post = rn_graph_add_pass(g, "post", NULL, NULL);
    col = rn_graph_write_clear(g, p_draw, col, RN_ACCESS_COLOR_WRITE, (VkClearValue){0});
    z = rn_graph_write_clear(g, p_draw, z, RN_ACCESS_DEPTH_WRITE, (VkClearValue){0});
    rn_graph_write(g, p_draw, mask, RN_ACCESS_COLOR_WRITE);
    rn_graph_read(g, p_blend, z, RN_ACCESS_DEPTH_READ);
    col = rn_graph_write(g, p_blend, col, RN_ACCESS_COLOR_RW);
    rn_graph_read(g, p_post, col, RN_ACCESS_SAMPLED_FRAGMENT);
    rn_graph_output(g, rn_graph_write(g, p_post, fin, RN_ACCESS_COLOR_WRITE));
    NC_REQUIRE(rn_graph_compile(g));
    t = dump_of(g, RN_GRAPH_DUMP_TEXT);
    NC_REQUIRE(t);
    printf("%s", t);
    NC_CHECK(strstr(t, "      writes  colour               color-write (load clear, store store)\n"
                       "      writes  z                    depth-write (load clear, store store)\n"
                       "      writes  mask                 color-write (load dont-care, store "
                       "dont-care)\n"));
    NC_CHECK(strstr(t, "      reads   z                    depth-read (load load, store none)\n"
                       "      writes  colour               color-rw (load load, store store)\n"));
    NC_CHECK(strstr(t, "      reads   colour               sampled-fragment\n"
                       "      writes  final                color-write (load dont-care, store "
                       "store)\n"));
    NC_CHECK(strstr(t, "      barrier z                    depth-attachment -> depth-read-only\n"));
    free(t);
    dot = dump_of(g, RN_GRAPH_DUMP_DOT);
    NC_REQUIRE(dot);
    uint32_t rz = rn_graph_resource_of(g, z), rcol = rn_graph_resource_of(g, col);
    snprintf(want, sizeof want, "  p%u -> r%u [label=\"depth-write\\nload clear, store store\"];\n",
             p_draw, rz);
    NC_CHECK(strstr(dot, want));
    snprintf(want, sizeof want, "  r%u -> p%u [label=\"depth-read\\nload load, store none\"];\n",
             rz, p_blend);
    NC_CHECK(strstr(dot, want));
    /* read-modify-write: the ops on the written edge only */
    snprintf(want, sizeof want, "  r%u -> p%u [label=\"color-rw\"];\n", rcol, p_blend);
    NC_CHECK(strstr(dot, want));
    snprintf(want, sizeof want, "  p%u -> r%u [label=\"color-rw\\nload load, store store\"];\n",
             p_blend, rcol);
    NC_CHECK(strstr(dot, want));
    snprintf(want, sizeof want, "  r%u -> p%u [label=\"sampled-fragment\"];\n", rcol, p_post);
    NC_CHECK(strstr(dot, want));
    free(dot);
}

/* One definition of depth/stencil formats: every depth and stencil format Vulkan has in core,
 * and which aspects each carries; colour formats are neither. */
static void test_depth_formats(void) {
    static const struct {
        VkFormat f;
        bool depth, stencil;
    } fmts[] = {
        {VK_FORMAT_D16_UNORM, true, false},         {VK_FORMAT_X8_D24_UNORM_PACK32, true, false},
        {VK_FORMAT_D32_SFLOAT, true, false},        {VK_FORMAT_S8_UINT, false, true},
        {VK_FORMAT_D16_UNORM_S8_UINT, true, true},  {VK_FORMAT_D24_UNORM_S8_UINT, true, true},
        {VK_FORMAT_D32_SFLOAT_S8_UINT, true, true},
    };
    for (size_t i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
        NC_CHECKF(rn_format_is_depth(fmts[i].f), "format %d", (int)fmts[i].f);
        NC_CHECKF(rn_format_has_depth(fmts[i].f) == fmts[i].depth, "format %d", (int)fmts[i].f);
        NC_CHECKF(rn_format_has_stencil(fmts[i].f) == fmts[i].stencil, "format %d", (int)fmts[i].f);
    }
    static const VkFormat colour[] = {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R16G16B16A16_SFLOAT,
                                      VK_FORMAT_R32_SFLOAT, VK_FORMAT_R8_UNORM,
                                      VK_FORMAT_UNDEFINED};
    for (size_t i = 0; i < sizeof colour / sizeof colour[0]; i++)
        NC_CHECK(!rn_format_is_depth(colour[i]) && !rn_format_has_depth(colour[i]) &&
                 !rn_format_has_stencil(colour[i]));
}

int main(void) {
    NC_RUN(test_access_table);
    NC_RUN(test_order_reversed);
    NC_RUN(test_order_declaration_ties);
    NC_RUN(test_cull);
    NC_RUN(test_barriers_chain);
    NC_RUN(test_war);
    NC_RUN(test_imported);
    NC_RUN(test_aliasing);
    NC_RUN(test_errors);
    NC_RUN(test_names);
    NC_RUN(test_full_frame);
    NC_RUN(test_reset_reuse);
    NC_RUN(test_attachment_ops);
    NC_RUN(test_attachment_store);
    NC_RUN(test_relative_sizes);
    NC_RUN(test_dump);
    NC_RUN(test_depth_formats);
    NC_RUN(test_pass_data);
    return nc_test_finish();
}
