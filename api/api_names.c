/* api_names.c — the name tables of the request model (indexed by the enums of nc_params.h) and
 * the FNV-1a hash behind ETags. Everything here is constant data or a pure function. */
#include "nc_params.h"

const char *const nc_scene_names[NC_SCENE_COUNT] = {"street", "calibration", "mirror"};

const char *const nc_preset_names[NC_PRESET_COUNT] = {"closeup", "street", "puddle", "overview"};

const char *const nc_view_names[NC_VIEW_COUNT] = {
    "final",
    "albedo",
    "normal",
    "depth",
    "edges",
    "sss",
    "coc",
    "shadow",
    "reflections",
    "distance_field",
    "reflection_shadows",
};

const char *const nc_format_names[NC_FORMAT_COUNT] = {"png", "jpeg", "exr"};

const char *const nc_exr_compression_names[NC_EXR_COMPRESSION_COUNT] = {
    "zip", "none", "piz", "rle", "zips",
};

const char *const nc_effect_names[NC_FX_COUNT] = {
    "tessellation",
    "hair",
    "msaa",
    "sss",
    "shadows",
    "ibl",
    "planar_reflections",
    "billboard_reflections",
    "reflection_shadows",
    "wet",
    "rain",
    "dof",
    "tonemap",
};

const char *const nc_effect_descriptions[NC_FX_COUNT] = {
    "screen-adaptive PN-triangle tessellation and displacement of streets and the head",
    "hair and beard strands, alpha-tested per MSAA sample",
    "4x MSAA G-buffer with per-sample shading on detected edges",
    "screen-space subsurface scattering on skin",
    "shadow maps for the spot and point lights",
    "image-based lighting from the prefiltered scene cubemap",
    "planar reflections of the scene in puddles and wet surfaces",
    "billboard reflections of lit windows and the neon sign",
    "shadowing of billboard reflections (distance field and dynamic objects)",
    "two-layer wet material with energy-preserving point-light specular",
    "rain particles simulated on the GPU, and ripples on standing water",
    "bokeh depth of field from the thin-lens circle of confusion",
    "filmic tonemap with physical exposure (EV100) to sRGB",
};

/* A seed of 0 starts from the FNV offset basis; any other seed continues a previous hash, so
 * api_hash64(b, nb, api_hash64(a, na, 0)) equals the hash of a followed by b. */
uint64_t api_hash64(const void *data, size_t len, uint64_t seed) {
    const unsigned char *s = data;
    uint64_t h = seed ? seed : 14695981039346656037ull;
    for (size_t i = 0; i < len; i++) {
        h ^= s[i];
        h *= 1099511628211ull;
    }
    return h;
}
