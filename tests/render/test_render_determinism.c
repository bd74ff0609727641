/* test_render_determinism.c — DESIGN.md's determinism contract: the same parameters give the
 * same bytes, within a process (also after other frames were rendered in between, so no state
 * leaks from one request into the next), across processes (the `nocturne render` CLI run twice,
 * and against this process's own encoding; the CLI's format from suffix or format=, and its
 * errors), and with accumulate=N (jittered sub-frames averaged
 * in a fixed order). accumulate=4 differs from accumulate=1 only slightly (anti-aliasing), and
 * the seed changes the frame. Accumulation is an average: on a sphere of radiance 1000 (the
 * calibration scene's nearest, from 10 cm) the pixels inside it stay exactly 1000 in linear HDR
 * and the sphere's summed light stays that of one frame. */
#include <sys/stat.h>
#include <sys/wait.h>

#include "rt_common.h"

#define Q "preset=closeup&width=192&height=108"

static bool encode_png(const nc_frame_params *p, const rn_frame *f, uint8_t **bytes, size_t *size) {
    nc_frame_params q = *p;
    q.format = NC_FORMAT_PNG;
    rn_status st = rn_frame_encode(rt_r, &q, f, bytes, size, NULL);
    NC_CHECKF(st == RN_OK, "encode: %s", rn_status_str(st));
    return st == RN_OK;
}

static void test_same_params_twice(void) {
    rn_frame a, b, other;
    nc_frame_params p;
    NC_REQUIRE(rt_render_q(&a, &p, Q));
    /* something else in between: another scene, size, view and exposure */
    NC_REQUIRE(rt_render_q(&other, NULL, "preset=street&width=160&height=90&ev100=0&view=normal"));
    NC_REQUIRE(rt_render_q(&b, NULL, Q));
    NC_CHECK(rt_same_rgba(&a, &b));
    NC_CHECK(!rt_same_rgba(&a, &other));
    if (!rt_same_rgba(&a, &b)) {
        nc_img_diff d = nc_image_compare(a.rgba8, b.rgba8, a.width, a.height, 0);
        fprintf(stderr, "  %ld pixels differ, max %d\n", d.failing, d.max_diff);
    }
    uint8_t *pa = NULL, *pb = NULL;
    size_t na = 0, nb = 0;
    if (encode_png(&p, &a, &pa, &na) && encode_png(&p, &b, &pb, &nb))
        NC_CHECKF(na == nb && memcmp(pa, pb, na) == 0, "PNG bytes differ (%zu vs %zu bytes)", na,
                  nb);
    /* the frame reports the same camera both times */
    NC_CHECK(memcmp(a.world_to_ndc, b.world_to_ndc, sizeof a.world_to_ndc) == 0);
    free(pa);
    free(pb);
    rn_frame_release(&a);
    rn_frame_release(&b);
    rn_frame_release(&other);
}

#ifdef RT_NOCTURNE
/* Run `nocturne render ARGS -o path --validate --quiet REDIRECT` (REDIRECT: shell redirections,
 * e.g. "2>'file'", or ""); returns its exit status. */
static int run_cli(const char *args, const char *path, const char *redirect) {
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "'%s' render %s -o '%s' --validate --quiet %s", RT_NOCTURNE, args,
             path, redirect);
    int rc = system(cmd);
    return rc == -1 ? -1 : WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

static void test_across_processes(void) {
    const char *dir = RT_OUT_DIR;
    mkdir(dir, 0777);
    char f1[1024], f2[1024];
    snprintf(f1, sizeof f1, "%s/determinism_cli_1.png", dir);
    snprintf(f2, sizeof f2, "%s/determinism_cli_2.png", dir);
    remove(f1);
    remove(f2);
    const char *args = "preset=street width=160 height=90 seed=7";
    int rc1 = run_cli(args, f1, ""), rc2 = run_cli(args, f2, "");
    if (rc1 == NC_SKIP && rc2 == NC_SKIP) {
        NC_CHECKF(false, "the CLI found no device although this process did");
        return;
    }
    /* exit 3 = the CLI saw validation errors */
    NC_CHECKF(rc1 == 0 && rc2 == 0, "nocturne render exit status %d, %d", rc1, rc2);
    uint8_t *d1 = NULL, *d2 = NULL, *mine = NULL;
    size_t n1 = 0, n2 = 0, nm = 0;
    NC_REQUIRE(rt_read_file(f1, &d1, &n1));
    if (!rt_read_file(f2, &d2, &n2)) {
        free(d1);
        NC_REQUIRE(false);
    }
    NC_CHECKF(n1 == n2 && memcmp(d1, d2, n1) == 0,
              "two CLI runs wrote different files (%zu vs %zu bytes)", n1, n2);
    /* and the same bytes as this process renders and encodes for the same parameters */
    rn_frame f;
    nc_frame_params p;
    if (rt_render_q(&f, &p, "preset=street&width=160&height=90&seed=7") &&
        encode_png(&p, &f, &mine, &nm))
        NC_CHECKF(nm == n1 && memcmp(mine, d1, n1) == 0,
                  "CLI file differs from the in-process PNG (%zu vs %zu bytes)", n1, nm);
    uint8_t *px = NULL;
    int w = 0, h = 0;
    NC_CHECK(rn_png_decode(d1, n1, &px, &w, &h) == RN_OK && w == 160 && h == 90);
    free(px);
    free(d1);
    free(d2);
    free(mine);
    rn_frame_release(&f);
}

/* The CLI's output format: from the file's suffix, unless format= says otherwise; a bad
 * parameter or option is exit status 2 with the culprit named, and writes no file; --device picks
 * by index, and a device that does not exist fails; --graph prints the compiled frame graph. */
static void test_cli_formats(void) {
    static const struct {
        const char *args, *file, *magic;
        size_t magic_len;
    } cases[] = {
        {"width=32 height=18", "cli.jpg", "\xff\xd8\xff", 3},
        {"width=32 height=18", "cli.EXR", "\x76\x2f\x31\x01", 4},
        {"width=32 height=18 format=png --device 0", "cli_png.jpeg", "\x89PNG", 4},
    };
    char path[1024], err[1024], to_err[1100];
    snprintf(err, sizeof err, "%s/cli.stderr", RT_OUT_DIR);
    snprintf(to_err, sizeof to_err, "2>'%s'", err);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", RT_OUT_DIR, cases[i].file);
        remove(path);
        int rc = run_cli(cases[i].args, path, to_err);
        uint8_t *d = NULL;
        size_t n = 0;
        NC_CHECKF(rc == 0, "nocturne render %s -o %s: exit %d", cases[i].args, cases[i].file, rc);
        if (!rt_read_file(path, &d, &n)) {
            NC_CHECKF(false, "%s not written", cases[i].file);
            continue;
        }
        NC_CHECKF(n > cases[i].magic_len && !memcmp(d, cases[i].magic, cases[i].magic_len),
                  "%s -o %s: not the expected format (first byte 0x%02x)", cases[i].args,
                  cases[i].file, n ? d[0] : 0);
        free(d);
    }
    /* --graph prints the frame's compiled graph on stdout (its format: unit.graph) */
    char gout[1024], to_out[1100];
    snprintf(gout, sizeof gout, "%s/cli_graph.txt", RT_OUT_DIR);
    snprintf(to_out, sizeof to_out, ">'%s' 2>&1", gout);
    snprintf(path, sizeof path, "%s/cli_graph.png", RT_OUT_DIR);
    int grc = run_cli("width=32 height=18 --graph", path, to_out);
    uint8_t *gd = NULL;
    size_t gn = 0;
    NC_CHECKF(grc == 0, "nocturne render --graph: status %d", grc);
    if (rt_read_file(gout, &gd, &gn)) {
        char *txt = calloc(gn + 1, 1);
        NC_REQUIRE(txt);
        memcpy(txt, gd, gn);
        const char *head = strstr(txt, "frame graph: "), *gb = strstr(txt, ". gbuffer\n"),
                   *tm = strstr(txt, ". tonemap\n");
        NC_CHECKF(head && gb && tm && gb < tm,
                  "--graph printed no graph with gbuffer before "
                  "tonemap:\n%s",
                  txt);
        free(txt);
        free(gd);
    } else {
        NC_CHECKF(false, "--graph wrote nothing to %s", gout);
    }
    static const struct {
        const char *args, *named;
    } bad[] = {
        {"width=15", "width"},
        {"fstop=0.5 height=18", "fstop"},
        {"bokeh=square", "bokeh"},
        {"--no-such-option", "--no-such-option"},
        {"width=32 height=18 --device no-such-gpu", "no-such-gpu"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(path, sizeof path, "%s/cli_bad.png", RT_OUT_DIR);
        remove(path);
        int rc = run_cli(bad[i].args, path, to_err);
        uint8_t *e = NULL, *d = NULL;
        size_t n = 0, nd = 0;
        /* a device that does not exist is not a usage error, but a failure all the same */
        bool dev = strstr(bad[i].args, "--device") != NULL;
        NC_CHECKF(dev ? rc != 0 : rc == 2, "nocturne render %s: exit %d", bad[i].args, rc);
        NC_CHECKF(!rt_read_file(path, &d, &nd), "nocturne render %s wrote a file", bad[i].args);
        free(d);
        bool got = rt_read_file(err, &e, &n);
        NC_CHECKF(got, "nocturne render %s: no stderr in %s", bad[i].args, err);
        if (got) {
            char *txt = calloc(n + 1, 1);
            if (txt) memcpy(txt, e, n);
            NC_CHECKF(txt && strstr(txt, bad[i].named),
                      "nocturne render %s: stderr names no %s: %s", bad[i].args, bad[i].named,
                      txt ? txt : "");
            free(txt);
            free(e);
        }
    }
}
#endif

/* accumulate=4: jittered sub-frames averaged. Deterministic, close to accumulate=1 (only edges
 * and sub-pixel detail move), yet not identical. */
static void test_accumulate(void) {
    rn_frame one, four, four_again;
    NC_REQUIRE(rt_render_q(&one, NULL, Q));
    NC_REQUIRE(rt_render_q(&four, NULL, Q "&accumulate=4"));
    NC_REQUIRE(rt_render_q(&four_again, NULL, Q "&accumulate=4"));
    NC_CHECK(rt_same_rgba(&four, &four_again));
    nc_img_diff d = nc_image_compare(one.rgba8, four.rgba8, one.width, one.height, 0);
    nc_img_diff d8 = nc_image_compare(one.rgba8, four.rgba8, one.width, one.height, 24);
    double m1 = rt_mean_lum(&one), m4 = rt_mean_lum(&four);
    printf("accumulate 4 vs 1: %.1f%% pixels differ, %.2f%% by more than 24, max %d, PSNR %.1f dB, "
           "mean lum %.4f vs %.4f\n",
           100 * d.fail_fraction, 100 * d8.fail_fraction, d.max_diff, d.psnr, m4, m1);
    NC_CHECKF(d.failing > 0, "accumulate=4 is identical to accumulate=1: no jitter");
    NC_CHECKF(d.psnr > 25.0, "accumulate=4 differs too much: PSNR %.1f dB", d.psnr);
    NC_CHECKF(d8.fail_fraction < 0.10, "%.1f%% of pixels moved by more than 24",
              100 * d8.fail_fraction);
    /* averaging jittered samples preserves overall brightness */
    NC_CHECKF(fabs(m4 - m1) < 0.05 * m1, "mean luminance %.4f vs %.4f", m4, m1);
    rn_frame_release(&one);
    rn_frame_release(&four);
    rn_frame_release(&four_again);
}

/* Every sub-frame sees 1000 inside the sphere and 0 on the black around it, so their average is
 * 1000 wherever a pixel and its 8 neighbours are 1000 in the single frame (jitter is under half
 * a pixel); the summed light of the jittered frames is the sphere's area times 1000 as in one
 * frame, to the sampling of its outline (measured +0.25% with 4 sub-frames, +0.43% with 7: 1%). */
static void test_accumulate_preserves_radiance(void) {
    static const int ns[2] = {4, 7};
    const char *q = "scene=calibration&cam_pos=-0.1,0,-0.9&cam_target=-0.1,0,-1&fov=10&width=160"
                    "&height=90&effects=-dof&format=exr&layers=rgba";
    rn_frame one;
    NC_REQUIRE(rt_render_q(&one, NULL, "%s", q));
    NC_REQUIRE(one.hdr);
    const int w = one.width, h = one.height;
    double sum1 = 0;
    for (size_t k = 0; k < (size_t)w * h; k++) sum1 += one.hdr[k * 4 + 1];
    for (int t = 0; t < 2; t++) {
        rn_frame acc;
        if (!rt_render_q(&acc, NULL, "%s&accumulate=%d", q, ns[t]) || !acc.hdr) break;
        long inside = 0, off = 0;
        double sum = 0, worst = 0;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                sum += acc.hdr[((size_t)y * w + x) * 4 + 1];
                bool in = x > 0 && y > 0 && x + 1 < w && y + 1 < h;
                for (int dy = -1; dy <= 1 && in; dy++)
                    for (int dx = -1; dx <= 1 && in; dx++)
                        in = one.hdr[((size_t)(y + dy) * w + x + dx) * 4 + 1] == 1000.0f;
                if (!in) continue;
                inside++;
                for (int c = 0; c < 3; c++) {
                    double e = fabs(acc.hdr[((size_t)y * w + x) * 4 + c] - 1000.0);
                    if (e > worst) worst = e;
                    off += !(e <= 0.5); /* half of 1000 rounds to 0.5 */
                }
            }
        printf("  accumulate=%d on the near sphere: %ld inside pixels, worst |radiance - 1000| "
               "%.3g; summed light %.4f of one frame's\n",
               ns[t], inside, worst, sum / sum1);
        NC_CHECKF(inside > 150, "only %ld pixels inside the sphere", inside);
        NC_CHECKF(off == 0,
                  "accumulate=%d: %ld channels inside the sphere are not 1000 (worst "
                  "off by %.3g)",
                  ns[t], off, worst);
        NC_CHECKF(fabs(sum / sum1 - 1) <= 0.01, "accumulate=%d: summed light %.4f of one frame's",
                  ns[t], sum / sum1);
        rn_frame_release(&acc);
    }
    rn_frame_release(&one);
}

/* The seed drives every random choice (dither, jitter): a different seed changes the frame,
 * though only slightly. */
static void test_seed(void) {
    rn_frame a, b;
    NC_REQUIRE(rt_render_q(&a, NULL, Q "&seed=1"));
    NC_REQUIRE(rt_render_q(&b, NULL, Q "&seed=2"));
    nc_img_diff d = nc_image_compare(a.rgba8, b.rgba8, a.width, a.height, 0);
    NC_CHECKF(d.failing > 0, "seed 1 and 2 give identical frames");
    NC_CHECKF(d.psnr > 30.0, "seed changed the picture itself: PSNR %.1f dB", d.psnr);
    rn_frame_release(&a);
    rn_frame_release(&b);
}

/* The renderer's memory contract: no device allocation per resource per frame (images and
 * buffers are sub-ranges of a few large blocks), and the frame graph's transient images are
 * created once per frame size and reused by later frames of that size. */
static void test_memory_reuse(void) {
    rn_frame f;
    rn_memory_stats a, b, c;
    NC_REQUIRE(rt_render_q(&f, NULL, "preset=street&width=200&height=120"));
    rn_frame_release(&f);
    NC_REQUIRE(rt_render_q(&f, NULL, "preset=street&width=120&height=200&format=exr"));
    rn_frame_release(&f);
    rn_renderer_memory_stats(rt_r, &a);
    for (int i = 0; i < 3; i++) {
        NC_REQUIRE(rt_render_q(&f, NULL, "preset=street&width=200&height=120&fstop=%d", 2 + i));
        rn_frame_release(&f);
        NC_REQUIRE(rt_render_q(&f, NULL, "preset=street&width=120&height=200&format=exr"));
        rn_frame_release(&f);
    }
    rn_renderer_memory_stats(rt_r, &b);
    printf("  device memory: %u blocks, %.1f MB reserved, %.1f MB live; transients created %llu -> "
           "%llu\n",
           b.device_blocks, b.bytes_reserved / 1048576.0, b.bytes_live / 1048576.0,
           (unsigned long long)a.transients_created, (unsigned long long)b.transients_created);
    NC_CHECKF(b.transients_created == a.transients_created,
              "repeated frame sizes created %llu new transients",
              (unsigned long long)(b.transients_created - a.transients_created));
    /* (older sizes from earlier tests may be evicted meanwhile, so these can only shrink) */
    NC_CHECKF(b.device_blocks <= a.device_blocks, "device blocks %u -> %u over repeated frames",
              a.device_blocks, b.device_blocks);
    NC_CHECKF(b.bytes_live <= a.bytes_live, "live bytes %llu -> %llu over repeated frames",
              (unsigned long long)a.bytes_live, (unsigned long long)b.bytes_live);
    /* far fewer device allocations than resources: dozens of images and buffers share them */
    NC_CHECKF(b.device_blocks <= 16, "%u device memory blocks", b.device_blocks);
    /* a new size allocates its own transients */
    NC_REQUIRE(rt_render_q(&f, NULL, "preset=street&width=96&height=64"));
    rn_frame_release(&f);
    rn_renderer_memory_stats(rt_r, &c);
    NC_CHECKF(c.transients_created > b.transients_created,
              "a new frame size reused old transients");
}

int main(void) {
    rt_begin();
    RT_RUN(test_same_params_twice);
#ifdef RT_NOCTURNE
    RT_RUN(test_across_processes);
    RT_RUN(test_cli_formats);
#else
    fprintf(stderr, "nocturne executable not built: cross-process determinism not checked\n");
    nc_test_failed_++;
#endif
    RT_RUN(test_accumulate);
    RT_RUN(test_accumulate_preserves_radiance);
    RT_RUN(test_seed);
    RT_RUN(test_memory_reuse);
    return rt_end();
}
