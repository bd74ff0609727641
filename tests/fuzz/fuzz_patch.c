/* fuzz_patch.c — libFuzzer target for api_params_merge_patch. Input: an optional query string
 * giving the session's current params, a NUL byte, then the patch body (no NUL: the whole
 * input is the patch onto the defaults). Invariants: a failed patch leaves the params
 * unchanged; an accepted one yields valid params that round-trip; merge patches are
 * idempotent; and the JSON form of any params, used as a patch, reproduces them exactly. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    nc_frame_params base;
    api_errors e;
    api_params_defaults(&base);
    const uint8_t *patch = data;
    size_t plen = size;
    const uint8_t *nul = memchr(data, 0, size);
    if (nul) {
        api_errors_clear(&e);
        if (!api_params_parse_query((const char *)data, (size_t)(nul - data), &base, &e))
            api_params_defaults(&base);
        patch = nul + 1;
        plen = size - (size_t)(nul - data) - 1;
    }
    char *js = malloc(plen ? plen : 1);
    if (!js) return 0;
    memcpy(js, patch, plen);

    nc_frame_params p = base;
    api_errors_clear(&e);
    bool ok = api_params_merge_patch(&p, js, plen, &e);
    NC_FUZZ_ASSERT(ok == (e.status == 0));
    if (!ok) {
        NC_FUZZ_ASSERT(nc_params_same(&p, &base));
        nc_fuzz_check_rejected(&e);
    } else {
        nc_fuzz_check_accepted(&p);
        nc_frame_params again = p;
        api_errors_clear(&e);
        NC_FUZZ_ASSERT(api_params_merge_patch(&again, js, plen, &e));
        NC_FUZZ_ASSERT(nc_params_same(&again, &p));
    }

    /* Full JSON of the base as a patch onto the (possibly patched) params gives the base. */
    char *full = api_params_to_json(&base);
    NC_FUZZ_ASSERT(full != NULL);
    api_errors_clear(&e);
    NC_FUZZ_ASSERT(api_params_merge_patch(&p, full, strlen(full), &e));
    NC_FUZZ_ASSERT(nc_params_same(&p, &base));
    free(full);
    free(js);
    return 0;
}
