/* bench_http.c — load generator for the nocturne server (built, not run by CTest).
 *   bench_http --server PATH/nocturne [--seconds S]   starts `nocturne serve --port 0` itself
 *   bench_http --url http://127.0.0.1:PORT [--seconds S]
 * For 320x180 and 1280x720 PNG frames at 1, 8 and 32 keep-alive connections it reports
 * requests/s and p50/p99 latency, and the ratio of that throughput to render-only throughput
 * (frames / summed rn_render wall time, from the server's /metrics over the same run: what the
 * render thread alone could sustain). Then the MJPEG stream rate at 640x360 on the closeup
 * preset with animate on. Compare figures only within one run (DESIGN.md). */
#include <curl/curl.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static char g_url[256];
static double g_seconds = 10;

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

typedef struct sink {
    char *d;
    size_t n, cap;
} sink;

static size_t on_data(char *p, size_t sz, size_t nm, void *user) {
    sink *s = user;
    size_t n = sz * nm;
    if (s->n + n + 1 > s->cap) {
        size_t cap = s->cap ? s->cap * 2 : 65536;
        while (cap < s->n + n + 1) cap *= 2;
        char *d = realloc(s->d, cap);
        if (!d) return 0;
        s->d = d;
        s->cap = cap;
    }
    memcpy(s->d + s->n, p, n);
    s->n += n;
    s->d[s->n] = 0;
    return n;
}

static long get(CURL *c, const char *path, sink *s) {
    char url[512];
    snprintf(url, sizeof url, "%s%s", g_url, path);
    s->n = 0;
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, s);
    curl_easy_setopt(c, CURLOPT_TIMEOUT, 600L);
    if (curl_easy_perform(c) != CURLE_OK) return 0;
    long st = 0;
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &st);
    return st;
}

static double metric(const char *name) {
    CURL *c = curl_easy_init();
    sink s = {0};
    double v = -1;
    if (get(c, "/metrics", &s) == 200) {
        char key[128];
        snprintf(key, sizeof key, "\n%s ", name);
        const char *p = strstr(s.d, key);
        if (p) v = atof(p + strlen(key));
    }
    free(s.d);
    curl_easy_cleanup(c);
    return v;
}

typedef struct load {
    int w, h;
    double t_end;
    atomic_int next_seed;
    pthread_mutex_t mu;
    double *lat;
    size_t nlat, cap;
    int errors;
} load;

static void *load_main(void *arg) {
    load *L = arg;
    CURL *c = curl_easy_init();
    sink s = {0};
    while (now_s() < L->t_end) {
        char path[128];
        snprintf(path, sizeof path, "/v1/frame?width=%d&height=%d&format=png&seed=%d", L->w, L->h,
                 atomic_fetch_add(&L->next_seed, 1) % 100000);
        double t0 = now_s();
        long st = get(c, path, &s);
        double dt = now_s() - t0;
        pthread_mutex_lock(&L->mu);
        if (st == 200) {
            if (L->nlat == L->cap) {
                L->cap = L->cap ? L->cap * 2 : 1024;
                L->lat = realloc(L->lat, L->cap * sizeof *L->lat);
            }
            L->lat[L->nlat++] = dt;
        } else {
            L->errors++;
        }
        pthread_mutex_unlock(&L->mu);
        if (st != 200) usleep(100 * 1000);
    }
    free(s.d);
    curl_easy_cleanup(c);
    return NULL;
}

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void run_load(int w, int h, int conns) {
    load L = {.w = w, .h = h};
    pthread_mutex_init(&L.mu, NULL);
    { /* warm the size up (first use allocates its targets) */
        CURL *c = curl_easy_init();
        sink s = {0};
        char path[96];
        snprintf(path, sizeof path, "/v1/frame?width=%d&height=%d&seed=999999", w, h);
        get(c, path, &s);
        free(s.d);
        curl_easy_cleanup(c);
    }
    double r_sum0 = metric("nocturne_render_seconds_sum"),
           r_n0 = metric("nocturne_render_seconds_count");
    double t0 = now_s();
    L.t_end = t0 + g_seconds;
    pthread_t th[64];
    for (int i = 0; i < conns; i++) pthread_create(&th[i], NULL, load_main, &L);
    for (int i = 0; i < conns; i++) pthread_join(th[i], NULL);
    double wall = now_s() - t0;
    double r_sum = metric("nocturne_render_seconds_sum") - r_sum0,
           r_n = metric("nocturne_render_seconds_count") - r_n0;
    qsort(L.lat, L.nlat, sizeof *L.lat, cmp_d);
    double rps = (double)L.nlat / wall;
    double p50 = L.nlat ? L.lat[L.nlat / 2] * 1e3 : 0;
    double p99 = L.nlat ? L.lat[(size_t)((double)(L.nlat - 1) * 0.99)] * 1e3 : 0;
    double render_only = r_sum > 0 ? r_n / r_sum : 0;
    printf("%4dx%-4d png  conns %2d: %6.2f req/s  p50 %8.1f ms  p99 %8.1f ms  errors %d  "
           "render-only %6.2f frames/s  ratio %.2f\n",
           w, h, conns, rps, p50, p99, L.errors, render_only,
           render_only > 0 ? rps / render_only : 0);
    fflush(stdout);
    free(L.lat);
    pthread_mutex_destroy(&L.mu);
}

typedef struct stream_count {
    int delims;
    double t_first, t_end;
    int parts_after_first;
} stream_count;

static size_t on_stream(char *p, size_t sz, size_t nm, void *user) {
    stream_count *s = user;
    size_t n = sz * nm;
    for (size_t i = 0; i + 15 <= n; i++)
        if (p[i] == '-' && !memcmp(p + i, "--nocturneframe", 15)) {
            s->delims++;
            if (s->delims == 2) s->t_first = now_s(); /* first part complete */
            else if (s->delims > 2) s->parts_after_first++;
        }
    return now_s() < s->t_end ? n : 0;
}

static void run_stream(void) {
    CURL *c = curl_easy_init();
    sink s = {0};
    char url[512];
    snprintf(url, sizeof url, "%s/v1/sessions", g_url);
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_POSTFIELDS,
                     "{\"width\":640,\"height\":360,\"camera\":{\"preset\":\"closeup\"},"
                     "\"animate\":true,\"fps\":60}");
    struct curl_slist *hl = curl_slist_append(NULL, "Content-Type: application/json");
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, hl);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
    curl_easy_perform(c);
    curl_slist_free_all(hl);
    const char *k = s.d ? strstr(s.d, "\"id\":\"") : NULL;
    if (!k) {
        printf("stream: cannot create a session\n");
        return;
    }
    char id[40];
    snprintf(id, sizeof id, "%.32s", k + 6);
    curl_easy_reset(c);
    snprintf(url, sizeof url, "%s/v1/sessions/%s/stream", g_url, id);
    double r_sum0 = metric("nocturne_render_seconds_sum"),
           r_n0 = metric("nocturne_render_seconds_count");
    stream_count sc = {.t_end = now_s() + g_seconds + 5};
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_stream);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &sc);
    curl_easy_perform(c);
    double dt = now_s() - sc.t_first;
    double r_sum = metric("nocturne_render_seconds_sum") - r_sum0,
           r_n = metric("nocturne_render_seconds_count") - r_n0;
    double fps = dt > 0 ? sc.parts_after_first / dt : 0, render_only = r_sum > 0 ? r_n / r_sum : 0;
    printf("stream 640x360 closeup animate: %d parts in %.1f s after the first: %.2f fps  "
           "render-only %.2f "
           "frames/s  ratio %.2f\n",
           sc.parts_after_first, dt, fps, render_only, render_only > 0 ? fps / render_only : 0);
    curl_easy_reset(c);
    snprintf(url, sizeof url, "%s/v1/sessions/%s", g_url, id);
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_CUSTOMREQUEST, "DELETE");
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_data);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
    curl_easy_perform(c);
    free(s.d);
    curl_easy_cleanup(c);
}

/* Start `nocturne serve --port 0` and read its port from the log. */
static pid_t start_server(const char *bin) {
    int fds[2];
    if (pipe(fds)) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 2);
        close(fds[0]);
        execl(bin, bin, "serve", "--listen", "127.0.0.1", "--port", "0", "--queue", "64",
              (char *)NULL);
        _exit(127);
    }
    close(fds[1]);
    FILE *f = fdopen(fds[0], "r");
    char line[1024];
    while (fgets(line, sizeof line, f)) {
        const char *m = strstr(line, "listening on http://127.0.0.1:");
        if (m) {
            int port = atoi(m + strlen("listening on http://127.0.0.1:"));
            snprintf(g_url, sizeof g_url, "http://127.0.0.1:%d", port);
            break;
        }
    }
    /* keep draining the log so the server never blocks on a full pipe */
    if (fork() == 0) {
        while (fgets(line, sizeof line, f)) {
        }
        _exit(0);
    }
    fclose(f);
    return g_url[0] ? pid : -1;
}

int main(int argc, char **argv) {
    const char *server = NULL, *only = NULL;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--server")) server = argv[i + 1];
        else if (!strcmp(argv[i], "--url")) snprintf(g_url, sizeof g_url, "%s", argv[i + 1]);
        else if (!strcmp(argv[i], "--seconds")) g_seconds = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--only")) only = argv[i + 1];
    }
    if (!server && !g_url[0]) {
        fprintf(stderr, "usage: bench_http --server PATH/nocturne | --url URL [--seconds S] "
                        "[--only load|stream]\n");
        return 2;
    }
    curl_global_init(CURL_GLOBAL_DEFAULT);
    pid_t pid = server ? start_server(server) : 0;
    if (pid < 0) {
        fprintf(stderr, "bench_http: server did not start\n");
        return 1;
    }
    for (int i = 0; i < 600 && metric("nocturne_ready") != 1; i++) usleep(200 * 1000);
    static const int sizes[2][2] = {{320, 180}, {1280, 720}};
    static const int conns[3] = {1, 8, 32};
    if (!only || !strcmp(only, "load"))
        for (int s = 0; s < 2; s++)
            for (int c = 0; c < 3; c++) run_load(sizes[s][0], sizes[s][1], conns[c]);
    if (!only || !strcmp(only, "stream")) run_stream();
    if (pid > 0) {
        kill(pid, SIGTERM);
        int st = 0;
        waitpid(pid, &st, 0);
    }
    curl_global_cleanup();
    return 0;
}
