/* fuzz_query.c — libFuzzer target for the query-string and CLI parsers (api_params_parse_query,
 * api_params_parse_args). Any bytes must be handled without a crash, leak or UB; an accepted
 * query must validate and survive canonical and JSON round trips; a rejection must produce a
 * valid problem body; parsing is deterministic. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    /* An exact-size heap copy so ASan catches any read past `size`. */
    char *q = malloc(size ? size : 1);
    if (!q) return 0;
    memcpy(q, data, size);

    nc_frame_params p, p2;
    api_errors e, e2;
    api_params_defaults(&p);
    api_errors_clear(&e);
    bool ok = api_params_parse_query(q, size, &p, &e);
    NC_FUZZ_ASSERT(ok == (e.status == 0));
    if (ok) nc_fuzz_check_accepted(&p);
    else nc_fuzz_check_rejected(&e);

    api_params_defaults(&p2);
    api_errors_clear(&e2);
    NC_FUZZ_ASSERT(api_params_parse_query(q, size, &p2, &e2) == ok);
    NC_FUZZ_ASSERT(e2.count == e.count && e2.dropped == e.dropped);
    if (ok) NC_FUZZ_ASSERT(nc_params_same(&p, &p2));

    /* The same bytes as CLI arguments: split on '&' and NUL-terminate each. */
    if (size <= API_QUERY_MAX) {
        char *buf = malloc(size + 1);
        char **argv = malloc(sizeof(char *) * (size + 1));
        if (buf && argv) {
            memcpy(buf, data, size);
            buf[size] = '\0';
            int argc = 0;
            char *s = buf;
            for (size_t i = 0; i <= size; i++)
                if (buf[i] == '&' || i == size) {
                    buf[i] = '\0';
                    argv[argc++] = s;
                    s = buf + i + 1;
                }
            api_params_defaults(&p);
            api_errors_clear(&e);
            ok = api_params_parse_args(argc, argv, &p, &e);
            if (ok) nc_fuzz_check_accepted(&p);
            else nc_fuzz_check_rejected(&e);
        }
        free(buf);
        free(argv);
    }
    free(q);
    return 0;
}
