/* rn_passes.c — the pass list, in the Samaritan frame order of DESIGN.md, and the order the
 * renderer runs it in. Adding a technique is one line here plus its file(s) and shaders: its
 * descriptor says which effects and views it provides and which blackboard slots it reads and
 * writes, and rn_pass_order puts it after what it reads; the frame graph culls what a request
 * doesn't need. */
#include <stdio.h>
#include <string.h>

#include "rn_internal.h"

/* One line per technique: X(name) names its descriptor rn_pass_<name> (pass_<name>.c). */
#define RN_PASSES(X)                                                                               \
    X(probes)              /* 1. reflection probes (ibl): built before the frame, imported */      \
    X(shadow)              /* 2. shadow maps */                                                    \
    X(gbuffer)             /* 3. G-buffer */                                                       \
    X(resolve_gbuffer)     /* 3b. 1x albedo and normals of the 4x G-buffer */                      \
    X(light_cull)          /* 5a. tiled light culling (msaa: and the 1x depth) */                  \
    X(planar)              /* 5b. planar reflection of the ground (cached across frames) */        \
    X(dyn_refl_shadow)     /* 5c. dynamic reflection shadows of the ground (cached likewise) */    \
    X(billboards)          /* 5d. reflection billboards culled per tile, their shadows */          \
    X(lighting)            /* 4.+5. deferred lighting; msaa: pass 1, edge list, pass 2 */          \
    X(edges)               /* view=edges */                                                        \
    X(emissive)            /* 6. forward: emissive surfaces */                                     \
    X(resolve_hdr)         /* 8. resolve to 1x HDR */                                              \
    X(accumulate)          /* accumulate=N sub-frames */                                           \
    X(dof)                 /* 10. bokeh depth of field (HDR, last sub-frame) */                    \
    X(after_dof)           /* 11. translucency composed after DoF (lens flares) */                 \
    X(exposure)            /* ev100=auto metering */                                               \
    X(tonemap)             /* 12. filmic tonemap */                                                \
    X(debug_view)          /* view= debug outputs */                                               \
    X(distance_field_view) /* view=distance_field */                                               \
    X(reflection_shadows_view) /* view=reflection_shadows */                                       \
    X(readback)                /* 13. readback */

#ifdef RN_WITH_TEST_PASSES
#include "rn_test_passes.h" /* a test build's extra passes (tests/passes/): RN_TEST_PASSES(X) */
#else
#define RN_TEST_PASSES(X)
#endif

#define RN_PASS_EXTERN(name) extern const rn_pass_desc rn_pass_##name;
#define RN_PASS_ENTRY(name) &rn_pass_##name,
RN_PASSES(RN_PASS_EXTERN)
RN_TEST_PASSES(RN_PASS_EXTERN)
const rn_pass_desc *const rn_pass_list[] = {RN_PASSES(RN_PASS_ENTRY) RN_TEST_PASSES(RN_PASS_ENTRY)
                                                NULL};

/* Kahn's algorithm over "a must declare before b" edges, the lowest list index first among the
 * ready ones, so a list already in dependency order keeps its order. */
bool rn_pass_order(const rn_pass_desc *const *list, uint32_t n, uint32_t *order, char *err,
                   size_t err_cap) {
    enum { MAXN = 64 };
    if (n > MAXN) {
        snprintf(err, err_cap, "%u passes (max %d)", n, MAXN);
        return false;
    }
    uint64_t before[MAXN] = {0}; /* before[b] bit a: a must come before b */
    for (uint32_t a = 0; a < n; a++)
        for (uint32_t b = 0; b < n; b++) {
            if (a == b) continue;
            uint32_t ra = list[a]->reads, wa = list[a]->writes;
            uint32_t rb = list[b]->reads, wb = list[b]->writes;
            uint32_t create_a = wa & ~ra, modify_a = wa & ra, modify_b = wb & rb;
            /* a creates what b reads or modifies; a modifies what b only reads; two modifiers
             * of one slot in list order */
            if ((create_a & rb) || (modify_a & rb & ~wb) || ((modify_a & modify_b) && a < b))
                before[b] |= 1ull << a;
        }
    uint64_t done = 0;
    for (uint32_t k = 0; k < n; k++) {
        uint32_t pick = UINT32_MAX;
        for (uint32_t i = 0; i < n && pick == UINT32_MAX; i++)
            if (!(done >> i & 1) && (before[i] & ~done) == 0) pick = i;
        if (pick == UINT32_MAX) {
            size_t o = (size_t)snprintf(err, err_cap, "the blackboard masks form a cycle among:");
            for (uint32_t i = 0; i < n && o < err_cap; i++)
                if (!(done >> i & 1))
                    o += (size_t)snprintf(err + o, err_cap - o, " %s", list[i]->name);
            return false;
        }
        order[k] = pick;
        done |= 1ull << pick;
    }
    return true;
}

/* From the pass list: a view no pass draws is not implemented; one whose pass needs effects the
 * request switched off says which. */
const char *rn_view_unsupported(const nc_frame_params *p) {
    static _Thread_local char why[160];
    if ((unsigned)p->view >= NC_VIEW_COUNT) return "unknown view";
    const char *name = nc_view_names[p->view];
    for (uint32_t i = 0; rn_pass_list[i]; i++) {
        const rn_pass_desc *d = rn_pass_list[i];
        if (!(d->views & RN_VIEW_BIT(p->view))) continue;
        uint32_t off = d->view_fx & ~p->effects;
        if (!off) return NULL;
        int n = snprintf(why, sizeof why, "view '%s' (drawn by the %s pass) needs the effect%s",
                         name, d->name, (off & (off - 1)) ? "s" : "");
        for (int e = 0; e < NC_FX_COUNT && n > 0 && (size_t)n < sizeof why; e++)
            if (off & NC_FX_BIT(e))
                n += snprintf(why + n, sizeof why - (size_t)n, " %s", nc_effect_names[e]);
        return why;
    }
    snprintf(why, sizeof why, "view '%s' is not implemented yet (no pass draws it)", name);
    return why;
}

uint32_t rn_views_implemented(void) {
    uint32_t v = 0;
    for (uint32_t i = 0; rn_pass_list[i]; i++) v |= rn_pass_list[i]->views;
    return v;
}

uint32_t rn_view_effects_needed(nc_view v) {
    for (uint32_t i = 0; rn_pass_list[i]; i++)
        if (rn_pass_list[i]->views & RN_VIEW_BIT(v)) return rn_pass_list[i]->view_fx;
    return 0;
}
