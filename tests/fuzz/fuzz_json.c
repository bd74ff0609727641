/* fuzz_json.c — libFuzzer target for api_params_parse_json. Any bytes must be handled without
 * a crash, leak or UB; malformed input is 400 and bad values 422; an accepted body must
 * validate and survive canonical and JSON round trips. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    char *js = malloc(size ? size : 1); /* exact size: ASan catches over-reads */
    if (!js) return 0;
    memcpy(js, data, size);
    nc_frame_params p;
    api_errors e;
    api_params_defaults(&p);
    api_errors_clear(&e);
    bool ok = api_params_parse_json(js, size, &p, &e);
    NC_FUZZ_ASSERT(ok == (e.status == 0));
    if (ok) {
        nc_fuzz_check_accepted(&p);
    } else {
        nc_fuzz_check_rejected(&e);
        /* Malformed bodies name no parameter; value errors always do. */
        NC_FUZZ_ASSERT(e.status != 422 || e.count > 0);
        NC_FUZZ_ASSERT(e.status != 400 || e.detail[0]);
    }
    free(js);
    return 0;
}
