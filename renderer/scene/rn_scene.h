/* rn_scene.h — the scene as plain CPU data: the generated demo street, the calibration scene
 * and (later) glTF imports all produce this; the renderer uploads it once at startup.
 * Units: metres; light intensities in candela, emissive radiance in cd/m^2 (nits), so that
 * EV100 exposure is physical (exposure = 1 / (1.2 * 2^EV100)). Y is up, the street runs along
 * X, the camera presets look mostly down -Z / along the street. Deterministic: same inputs,
 * same bytes. */
#ifndef RN_SCENE_H
#define RN_SCENE_H

#include <stdbool.h>
#include <stdint.h>

#include "../../api/nc_params.h"
#include "../rn_status.h"

typedef struct rn_vertex {
    float pos[3];
    float normal[3];
    float tangent[4]; /* xyz tangent along +u, w = bitangent sign */
    float uv[2];
} rn_vertex;

enum {
    RN_MAT_SKIN = 1u << 0, /* forward skin / SSS later; deferred for now */
    RN_MAT_EMISSIVE = 1u << 1,
    RN_MAT_WET = 1u << 2,       /* two-layer wet material: puddles from the height texture */
    RN_MAT_AFTER_DOF = 1u << 3, /* composed after depth of field */
    RN_MAT_EYE = 1u << 4,
    RN_MAT_HAIR = 1u << 5,
    RN_MAT_UNLIT = 1u << 6, /* emissive only (calibration spheres, sky objects) */
};

#define RN_TEX_NONE (-1)
#define RN_MAX_PROBES 8 /* = NC_GPU_MAX_PROBES (shaders/gpu_shared.h) */

typedef struct rn_material {
    char name[32];
    uint32_t flags;
    float albedo[3];      /* linear, multiplies the albedo texture */
    float spec_color[3];  /* F0 */
    float spec_power;     /* Blinn-Phong exponent (glossiness), 1..8192 */
    float wetness;        /* 0..1: how wet (darkening + water layer); puddles add to it */
    float emissive[3];    /* cd/m^2, multiplies the emissive texture (or constant) */
    float sss_color[3];   /* scatter colour (skin) */
    float sss_radius_m;   /* world-space scatter radius */
    float uv_scale;       /* texture repeats per UV unit */
    int32_t albedo_tex;   /* layer in the sRGB texture array, or RN_TEX_NONE */
    int32_t normal_tex;   /* layer in the linear array: rg = normal xy, b = height, a = puddle */
    int32_t emissive_tex; /* layer in the sRGB array (rgb, multiplied by emissive) */
} rn_material;

typedef struct rn_mesh {
    char name[32];
    uint32_t first_index, index_count;
    int32_t vertex_offset;
    uint32_t material;
    float bounds_min[3], bounds_max[3];
    bool cast_shadow;
    /* a coarse stand-in drawn only into shadow maps (its detailed mesh casts no shadow): a
     * shadow's outline needs a fraction of the triangles the G-buffer does */
    bool shadow_only;
    /* Level of detail. detail_m: the mesh's typical triangle edge (m; 0 = one level only). A
     * mesh with lod_count > 0 has coarser copies of its surface at meshes lod_first ..
     * lod_first + lod_count - 1, each about twice the previous one's edge; those are lod_child
     * (drawn only in place of their parent, never cast shadows) and the parent's bounds hold
     * them all. rn_lod_select picks the level a view needs. */
    float detail_m;
    uint32_t lod_first;
    uint8_t lod_count;
    bool lod_child;
    /* Culling clusters (rn_scene_optimize): a large mesh's triangles are grouped by facing and
     * place into clusters cluster_first .. + cluster_count - 1 of the scene, which tile its index
     * range in order; 0 = drawn whole. */
    uint32_t cluster_first, cluster_count;
    /* part of a dynamic object (the character; set by rn_scene_build): the dynamic reflection
     * shadows of the ground plane draw it (pass_dyn_refl_shadow.c); a static technique (the
     * distance field) can leave it out */
    bool dynamic;
} rn_mesh;

/* A contiguous run of one mesh's triangles (indices first_index .. + index_count - 1, absolute
 * like the mesh's), its bounds and its normal cone: every triangle faces away from an eye e
 * when dot(normalize(cone_apex - e), cone_axis) >= cone_cutoff (cutoff 1 or more: never). */
typedef struct rn_cluster {
    uint32_t first_index, index_count;
    float bounds_min[3], bounds_max[3];
    float cone_apex[3], cone_axis[3], cone_cutoff;
} rn_cluster;

typedef enum rn_light_type { RN_LIGHT_SPOT = 0, RN_LIGHT_POINT } rn_light_type;

typedef struct rn_light {
    rn_light_type type;
    float pos[3];
    float dir[3];               /* spot: unit direction */
    float color[3];             /* linear, max component 1 */
    float intensity_cd;         /* candela */
    float inner_deg, outer_deg; /* spot cone half-angles */
    float radius_m;             /* source radius (soft shadow size, spec energy) */
    float range_m;              /* attenuation window */
    bool cast_shadow;
} rn_light;

typedef struct rn_camera_preset {
    char name[16];
    float pos[3], target[3];
    float fov_deg, focus_m, ev100;
} rn_camera_preset;

typedef struct rn_texture {
    char name[32];
    bool srgb;     /* albedo/emissive array, else the linear (normal/height) array */
    uint8_t *rgba; /* tex_size^2 * 4 */
} rn_texture;

/* A reflection billboard (pass_billboards.c, reflections.glsl): a textured quad the reflected eye
 * ray is tested against, standing in for an emissive surface or a glow. Placed like a static
 * object (centre, two half-axes) and movable: the renderer keeps them in a buffer it refills
 * each frame (rn_renderer_set_billboards). */
enum {
    RN_BILLBOARD_TWO_SIDED = 1u << 0, /* seen from both sides (a glow), else only along u x v */
    RN_BILLBOARD_FACE_EYE = 1u << 1,  /* turned about its v axis toward the camera each frame */
};
typedef struct rn_billboard {
    float center[3];
    float half_u[3], half_v[3]; /* half-axes (m): u to the texture's right, v up it */
    float radiance[3];          /* cd/m^2, multiplies the layer's colour */
    float opacity;              /* multiplies the layer's alpha (0: purely additive) */
    uint32_t layer;             /* in the scene's billboard texture array */
    uint32_t flags;             /* RN_BILLBOARD_* */
} rn_billboard;

/* The billboard texture array: per layer RN_BILLBOARD_TEX_LEVELS blur levels, each
 * RN_BILLBOARD_TEX_SIZE^2 RGBA8 (level m: the layer box-filtered down to SIZE >> m, then
 * bilinearly up again), colour premultiplied by opacity (sRGB-encoded), alpha = opacity; billboard
 * layer l is array layers l * LEVELS .. + LEVELS - 1. Layer 0 is plain white. Blur levels as array
 * layers, not mips: the lighting picks one per sample, and llvmpipe's compute shaders take one
 * texture lod for a group of lanes, which made pass 2's edge samples depend on their order in the
 * edge list. */
#define RN_BILLBOARD_TEX_SIZE 64u  /* = NC_GPU_BB_TEX_SIZE */
#define RN_BILLBOARD_TEX_LEVELS 7u /* = NC_GPU_BB_TEX_LEVELS */

/* A static occluder of the distance-field volume (reflection shadows): an exact SDF primitive. */
typedef enum rn_occluder_kind { RN_OCCLUDER_BOX = 0, RN_OCCLUDER_CAPSULE } rn_occluder_kind;
typedef struct rn_occluder {
    rn_occluder_kind kind;
    float a[3], b[3]; /* box: lo, hi; capsule: the segment's ends */
    float radius;     /* capsule */
} rn_occluder;

typedef struct rn_scene {
    nc_scene_id id;
    rn_vertex *vertices;
    uint32_t vertex_count;
    uint32_t *indices;
    uint32_t index_count;
    rn_mesh *meshes;
    uint32_t mesh_count;
    rn_cluster *clusters;
    uint32_t cluster_count;
    rn_material *materials;
    uint32_t material_count;
    rn_light *lights;
    uint32_t light_count;
    rn_camera_preset presets[NC_PRESET_COUNT];
    uint32_t preset_count;
    rn_texture *textures; /* all tex_size x tex_size */
    uint32_t texture_count;
    uint32_t tex_size;
    float bounds_min[3], bounds_max[3];
    /* sky: night gradient, city glow at the horizon */
    float sky_zenith[3], sky_horizon[3]; /* cd/m^2 */
    float ambient[3]; /* uniform fill (cd/m^2 per unit albedo) standing in for IBL */
    bool has_sky;
    /* Reflection probes (ibl, pass_probes.c): where the renderer captures the scene into
     * cubemaps, and the box their captures are parallax-corrected against (the street's
     * corridor: a reflected ray is followed to this box, then looked up from the probe). A scene
     * without probes reflects its sky alone. */
    uint32_t probe_count;
    float probe_pos[RN_MAX_PROBES][3];
    float probe_box_min[3], probe_box_max[3];
    /* reflection billboards (rn_scene_billboards.c): one per emissive quad and lamp glow */
    rn_billboard *billboards;
    uint32_t billboard_count;
    uint8_t *billboard_pixels; /* layers x (mip chain of RN_BILLBOARD_TEX_SIZE^2 RGBA8) */
    uint32_t billboard_layers;
    /* the static scene as exact SDF primitives (the distance-field volume's source) */
    rn_occluder *occluders;
    uint32_t occluder_count;
} rn_scene;

/* Bytes of one billboard layer with all its blur levels. */
uint64_t rn_billboard_layer_bytes(void);

/* Signed distance (m) from p to the nearest occluder of s (negative inside); large (1e9) when it
 * has none. Exact for boxes and capsules. */
float rn_occluders_distance(const rn_scene *s, const float p[3]);
/* The renderer's distance-field volume (pass_billboards.c): RN_SDF_NX x _NY x _NZ samples over
 * the occluders' bounds padded by RN_SDF_PAD_M, about 0.66 x 0.7 x 0.53 m voxels on the street. */
#define RN_SDF_NX 128u
#define RN_SDF_NY 32u
#define RN_SDF_NZ 64u
#define RN_SDF_PAD_M 2.0f

/* The occluders' bounds padded by pad_m on every side (a 2 m cube at the origin when there are
 * none): the extent of the distance-field volume. */
void rn_occluders_bounds(const rn_scene *s, float pad_m, float lo[3], float hi[3]);
/* The distance-field volume of s's occluders: nx*ny*nz samples (x fastest) at the centres of the
 * cells of [lo, hi], each the exact distance clamped to +-clamp_m. out has nx*ny*nz floats. */
void rn_occluders_volume(const rn_scene *s, const float lo[3], const float hi[3], uint32_t nx,
                         uint32_t ny, uint32_t nz, float clamp_m, float *out);

/* Finest detail a view resolves: a level's triangles may be at most this many pixels across. */
#define RN_LOD_MAX_PX 1.25f

/* The level of scene mesh i to draw where one metre at distance dist_m spans px_per_m_at_1m /
 * dist_m pixels: the coarsest whose triangle edge stays within RN_LOD_MAX_PX (i itself when it
 * has no levels, or when the camera is inside its bounds: dist_m <= 0). */
uint32_t rn_lod_select(const rn_scene *s, uint32_t i, float px_per_m_at_1m, float dist_m);

rn_status rn_scene_build(nc_scene_id id, rn_scene *out);
/* Once, at the end of rn_scene_build (meshoptimizer): planar street and facade meshes merged
 * into as few triangles as keep their shape (grids of coplanar quads become a few large ones,
 * which a tiling rasteriser shades far fewer partly covered blocks of); every mesh's triangles
 * reordered for the post-transform cache, large ones clustered for culling first; each mesh's
 * vertices reordered for fetch. The surface drawn is the same. */
rn_status rn_scene_optimize(rn_scene *s);
void rn_scene_free(rn_scene *s);

/* The /v1/scene JSON body (scene name, bounds, presets, lights, materials; for the calibration
 * scene the spheres' centres, radius and radiance). Returns a malloc'd string the caller frees
 * with free() (cJSON's default allocator), or NULL on allocation failure.
 * Texture indices in rn_material (albedo_tex, normal_tex, emissive_tex) are layers within
 * their array: the n-th texture with srgb == true is sRGB layer n, likewise for linear. */
char *rn_scene_to_json(const rn_scene *s);

/* The mirror scene's layout (rn_scene_mirror.c): where its quads, wall and light are, for the
 * reflection tests. */
#define RN_MIRROR_QUADS 3
#define RN_MIRROR_LIGHTS 2
#define RN_MIRROR_RADIANCE 40.0f /* cd/m^2 of the quads' brightest channel */
typedef struct rn_mirror_geom {
    float quad_lo[RN_MIRROR_QUADS][3], quad_hi[RN_MIRROR_QUADS][3]; /* each in its z plane */
    float quad_radiance[RN_MIRROR_QUADS][3];
    float wall_lo[3], wall_hi[3]; /* a box in front of quad 0 */
    float light_pos[RN_MIRROR_LIGHTS][3], light_range_m[RN_MIRROR_LIGHTS];
} rn_mirror_geom;
void rn_mirror_layout(rn_mirror_geom *g);

#endif
