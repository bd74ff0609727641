/* main.c — the nocturne command: dispatches subcommands. `render` is implemented by the renderer
 * (renderer/core/rn_cmd_render.c) so it shares nothing with the HTTP server but api/; `serve` is
 * the HTTP server (server/srv_main.c). */
#include <stdio.h>
#include <string.h>

#include "rn_heap.h"

int nc_cmd_render(int argc, char **argv);
int nc_cmd_serve(int argc, char **argv);

static void usage(FILE *f) {
    fprintf(
        f,
        "usage: nocturne render [name=value ...] -o FILE [--device D] [--validate]\n"
        "       nocturne serve [--listen ADDR] [--port N] [--token T] [--allow-origin LIST] ...\n"
        "       nocturne serve --help\n");
}

int main(int argc, char **argv) {
    rn_heap_tune(); /* both commands render on lavapipe where there is no GPU */
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "render")) return nc_cmd_render(argc - 1, argv + 1);
    if (!strcmp(argv[1], "serve")) return nc_cmd_serve(argc - 1, argv + 1);
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(stdout);
        return 0;
    }
    fprintf(stderr, "nocturne: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
