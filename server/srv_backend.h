/* srv_backend.h — what the render thread drives: a small function table in front of the
 * renderer so the queue can be unit-tested without a GPU. Production uses srv_backend_rn (the
 * real rn_renderer); only the queue's unit test plugs in a deterministic fake. Every function
 * but frame_release is called on the render thread alone (the renderer is not thread-safe). */
#ifndef SRV_BACKEND_H
#define SRV_BACKEND_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "../renderer/rn.h"

typedef struct srv_backend_desc {
    const char *device;    /* --device: name substring or index, NULL = best */
    bool validate;         /* --validate: Vulkan validation layers */
    const char *head_gltf; /* --head FILE */
    rn_log_fn log;
    void *log_user;
} srv_backend_desc;

typedef struct srv_backend {
    void *impl;
    rn_status (*render)(void *impl, const nc_frame_params *p, rn_frame *out);
    /* Frees a frame's host buffers; safe on any thread (encode workers call it). */
    void (*frame_release)(void *impl, rn_frame *f);
    const char *(*device_name)(void *impl);
    const char *(*build_id)(void *impl);
    char *(*scene_json)(void *impl, nc_scene_id scene); /* malloc'd or NULL */
    uint32_t (*effects_implemented)(void *impl);
    bool (*device_lost)(void *impl);
    void (*destroy)(void *impl);
    /* Gives back memory held between frames beyond a budget (rn_renderer_trim, then the heap's
     * free memory to the kernel: rn_heap_trim). Called when the queue has been idle a while,
     * never between the jobs of a busy stream. May be NULL. */
    void (*trim)(void *impl);
    /* Encode a frame as p->format (rn_frame_encode); safe on any thread (encode workers). */
    rn_status (*encode)(void *impl, const nc_frame_params *p, const rn_frame *f, uint8_t **out,
                        size_t *len);
    /* Once, right after open: render stops at its next sub-frame with RN_ERR_CANCELLED while
     * *flag is true (rn_renderer_set_cancel). May be NULL: renders then always run to the end. */
    void (*set_cancel)(void *impl, const atomic_bool *flag);
    /* A progressive step (rn_render_progressive): sub-frames [first, last) of p's accumulate
     * sequence, the mean of [0, last) out. May be NULL: the queue then renders p->accumulate =
     * last in full. */
    rn_status (*render_progressive)(void *impl, const nc_frame_params *p, uint32_t first,
                                    uint32_t last, rn_frame *out);
} srv_backend;

/* Opens a backend on the calling thread (the render thread) and fills *out. */
typedef rn_status (*srv_backend_open_fn)(const srv_backend_desc *desc, srv_backend *out);

/* The real renderer (srv_backend_rn.c). */
rn_status srv_backend_rn_open(const srv_backend_desc *desc, srv_backend *out);

#endif
