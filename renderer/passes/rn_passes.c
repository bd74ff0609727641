/* rn_passes.c — the pass list, in the Samaritan frame order of DESIGN.md. Adding a pass is one
 * line here plus its file and shaders; the frame graph culls what a request doesn't need. */
#include "rn_internal.h"

extern const rn_pass_desc rn_pass_shadow, rn_pass_light_cull, rn_pass_resolve_gbuffer,
    rn_pass_edges, rn_pass_resolve_hdr, rn_pass_gbuffer, rn_pass_lighting, rn_pass_lighting_edges,
    rn_pass_emissive, rn_pass_accumulate, rn_pass_exposure, rn_pass_tonemap, rn_pass_debug_view,
    rn_pass_readback;
extern const rn_pass_desc rn_pass_dof, rn_pass_after_dof;

const rn_pass_desc *const rn_pass_list[] = {
    &rn_pass_shadow,          /* 2. shadow maps */
    &rn_pass_gbuffer,         /* 3. G-buffer */
    &rn_pass_resolve_gbuffer, /* 3b. 1x albedo and normals of the 4x G-buffer */
    &rn_pass_light_cull,      /* 5a. tiled light culling (msaa: and the 1x depth) */
    &rn_pass_lighting, /* 4.+5. deferred lighting; msaa: pass 1 (edge heuristic, discard, stencil)
                        */
    &rn_pass_edges,    /* 5b. msaa: the pixels pass 1 left, listed */
    &rn_pass_lighting_edges, /* 5c. msaa: pass 2, per sample */
    &rn_pass_emissive,       /* 6. forward: emissive surfaces */
    &rn_pass_resolve_hdr,    /* 8. resolve to 1x HDR */
    &rn_pass_accumulate,     /* accumulate=N sub-frames */
    &rn_pass_dof,            /* 10. bokeh depth of field (HDR, last sub-frame) */
    &rn_pass_after_dof,      /* 11. translucency composed after DoF (lens flares) */
    &rn_pass_exposure,       /* ev100=auto metering */
    &rn_pass_tonemap,        /* 12. filmic tonemap */
    &rn_pass_debug_view,     /* view= debug outputs */
    &rn_pass_readback,       /* 13. readback */
    NULL,
};
