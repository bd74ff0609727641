/* rn_scene_tex.c — the procedural textures of the demo street (all tex_size^2, tileable,
 * deterministic). Albedo/emissive layers are authored in sRGB; normal layers pack
 * rg = tangent-space normal xy (0..255 = -1..1), b = height, a = puddle mask (255 = water). */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "rn_scene_int.h"

typedef struct texctx {
    int n;         /* texture size */
    float *h;      /* scratch height field, n*n */
    float *aux;    /* scratch, n*n */
    float *row[4]; /* per-row noise scratch, n each */
    uint32_t *rid; /* per-row cell ids, n */
} texctx;

static inline uint8_t u8(float v) { return (uint8_t)(rn_clampf(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

static inline void put(uint8_t *px, int n, int x, int y, float r, float g, float b, float a) {
    uint8_t *p = px + ((size_t)y * n + x) * 4;
    p[0] = u8(r);
    p[1] = u8(g);
    p[2] = u8(b);
    p[3] = u8(a);
}

static void zero_row(float *r, int n) { memset(r, 0, sizeof(float) * (size_t)n); }

/* Normal layer from the height field in c->h (0..1). `bump` = height range in texels' units
 * (larger = stronger relief); puddle mask from c->aux (0..1) when given. */
static void write_normals(const texctx *c, uint8_t *px, float bump, const float *puddle) {
    int n = c->n;
    for (int y = 0; y < n; y++) {
        const float *hu = c->h + (size_t)((y + n - 1) % n) * n, *hc = c->h + (size_t)y * n,
                    *hd = c->h + (size_t)((y + 1) % n) * n;
        for (int x = 0; x < n; x++) {
            int xl = x == 0 ? n - 1 : x - 1, xr = x == n - 1 ? 0 : x + 1;
            float dx = (hc[xr] - hc[xl]) * 0.5f * bump;
            float dy = (hd[x] - hu[x]) * 0.5f * bump;
            float il = 1.0f / sqrtf(dx * dx + dy * dy + 1.0f);
            float w = puddle ? puddle[(size_t)y * n + x] : 0.0f;
            put(px, n, x, y, -dx * il * 0.5f + 0.5f, -dy * il * 0.5f + 0.5f, hc[x], w);
        }
    }
}

/* ---- cobblestones: 16x16 rounded stones per tile, puddles in the gaps and in shallow dips */
static void tex_cobble(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const int per = 16;
    const float step = (float)per / (float)n;
    float *f1 = c->row[0], *f2 = c->row[1], *grain = c->row[2], *dip = c->row[3];
    for (int y = 0; y < n; y++) {
        float fy = (float)y * step;
        rn_worley2_row(0.0f, step, fy, per, 17u, 0.55f, n, f1, f2, c->rid);
        zero_row(grain, n);
        rn_vnoise2_row_add(0.0f, step * 8.0f, fy * 8.0f, per * 8, 5u, 1.0f, n, grain);
        /* large-scale dips; 2 octaves (a third is below the puddle edge's softness) */
        rn_fbm2_row(0.0f, 3.0f / (float)n, (float)y * 3.0f / (float)n, 3, 2, 9u, n, dip);
        for (int x = 0; x < n; x++) {
            uint32_t id = c->rid[x];
            float edge = f2[x] - f1[x];
            float stone = rn_smoothstepf(0.02f, 0.32f, edge);
            float rnd = rn_hash01(id);
            float hh = stone * (0.62f + 0.25f * rnd) + 0.06f * grain[x] - 0.35f * (dip[x] - 0.5f);
            hh = rn_clampf(hh * 0.85f + 0.1f, 0.0f, 1.0f);
            c->h[(size_t)y * n + x] = hh;
            /* water stands in the gaps where the ground dips, and over whole stones in deep dips */
            float level = 0.16f + 0.55f * rn_smoothstepf(0.52f, 0.75f, dip[x]);
            c->aux[(size_t)y * n + x] = rn_smoothstepf(level + 0.04f, level - 0.04f, hh);
            float tint = 0.75f + 0.35f * rnd, g2 = 0.85f + 0.3f * grain[x];
            float br = (0.30f + 0.05f * rn_hash01(id * 7u)) * tint * g2, gap = 1.0f - stone;
            float r = br * (1.02f + 0.1f * (rn_hash01(id * 13u) - 0.5f)), g = br * 0.97f,
                  b = br * 0.92f;
            r = rn_mixf(r, 0.12f, gap * 0.8f);
            g = rn_mixf(g, 0.10f, gap * 0.8f);
            b = rn_mixf(b, 0.08f, gap * 0.8f);
            put(alb, n, x, y, r, g, b, 1.0f);
        }
    }
    write_normals(c, nrm, 24.0f, c->aux);
}

/* ---- asphalt: fine aggregate, worn patches, shallow dips that hold puddles */
static void tex_asphalt(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const float inv = 1.0f / (float)n;
    float *mid = c->row[0], *dip = c->row[1];
    for (int y = 0; y < n; y++) {
        float v = (float)y * inv;
        zero_row(mid, n);
        rn_vnoise2_row_add(0.0f, 64.0f * inv, v * 64.0f, 64, 3u, 1.0f, n, mid);
        rn_fbm2_row(0.0f, 4.0f * inv, v * 4.0f, 4, 3, 11u, n, dip);
        for (int x = 0; x < n; x++) {
            float fine = rn_hash01(rn_hash3i(x, y, 77));
            float hh =
                0.5f + 0.05f * (fine - 0.5f) + 0.08f * (mid[x] - 0.5f) + 0.55f * (dip[x] - 0.5f);
            c->h[(size_t)y * n + x] = rn_clampf(hh, 0.0f, 1.0f);
            c->aux[(size_t)y * n + x] = rn_smoothstepf(0.42f, 0.36f, hh);
            float g =
                0.10f + 0.05f * fine + 0.04f * mid[x] + 0.04f * rn_smoothstepf(0.5f, 0.8f, dip[x]);
            put(alb, n, x, y, g, g, g * 1.02f, 1.0f);
        }
    }
    write_normals(c, nrm, 6.0f, c->aux);
}

/* ---- brick: 4 bricks x 12 courses per tile, running bond */
static void tex_brick(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const float bw = 0.25f, bh = 1.0f / 12.0f, mortar = 0.008f / 0.9f, inv = 1.0f / (float)n;
    float *nzr = c->row[0], *grr = c->row[1];
    for (int y = 0; y < n; y++) {
        float v = (float)y * inv;
        zero_row(nzr, n);
        rn_vnoise2_row_add(0.0f, 48.0f * inv, v * 48.0f, 48, 8u, 1.0f, n, nzr);
        rn_fbm2_row(0.0f, 3.0f * inv, v * 3.0f, 3, 2, 21u, n, grr);
        int row = (int)(v / bh);
        float ly = v - (float)row * bh, ey = fminf(ly, bh - ly);
        for (int x = 0; x < n; x++) {
            float u = (float)x * inv;
            float uu = u + ((row & 1) ? 0.5f * bw : 0.0f);
            int col = (int)floorf(uu / bw);
            float lx = uu - (float)col * bw;
            float ex = fminf(lx, bw - lx), e = fminf(ex, ey);
            float brick = rn_smoothstepf(mortar * 0.5f, mortar * 1.5f, e);
            uint32_t id = rn_hash3i(col & 3, row, 31);
            float rnd = rn_hash01(id), nz = nzr[x];
            c->h[(size_t)y * n + x] = brick * (0.7f + 0.1f * nz) + 0.1f * nz;
            float r = (0.36f + 0.12f * rnd) * (0.8f + 0.4f * nz), g = r * (0.45f + 0.08f * rnd),
                  b = r * (0.33f + 0.05f * rnd);
            float grime = 0.7f + 0.5f * grr[x];
            float m = 0.45f + 0.1f * nz;
            r = rn_mixf(m, r, brick) * grime;
            g = rn_mixf(m * 0.95f, g, brick) * grime;
            b = rn_mixf(m * 0.88f, b, brick) * grime;
            put(alb, n, x, y, r, g, b, 1.0f);
        }
    }
    write_normals(c, nrm, 10.0f, NULL);
}

/* ---- plaster: stained render with fine relief */
static void tex_plaster(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const float inv = 1.0f / (float)n;
    float *f = c->row[0], *stain = c->row[1], *streak = c->row[2];
    for (int y = 0; y < n; y++) {
        float v = (float)y * inv;
        rn_fbm2_row(0.0f, 16.0f * inv, v * 16.0f, 16, 3, 41u, n, f);
        rn_fbm2_row(0.0f, 2.0f * inv, v * 2.0f, 2, 2, 43u, n, stain);
        zero_row(streak, n);
        rn_vnoise2_row_add(0.0f, 24.0f * inv, v * 1.5f, 24, 47u, 1.0f, n, streak);
        for (int x = 0; x < n; x++) {
            c->h[(size_t)y * n + x] = f[x];
            float k =
                (0.72f + 0.2f * f[x]) * (0.75f + 0.35f * stain[x]) * (0.9f + 0.15f * streak[x]);
            put(alb, n, x, y, 0.62f * k, 0.56f * k, 0.47f * k, 1.0f);
        }
    }
    write_normals(c, nrm, 5.0f, NULL);
}

/* ---- window atlas: 4x4 variants (frame, mullions, panes lit warm / cool / dark / curtained) */
static void tex_windows(const texctx *c, uint8_t *emi, uint8_t *unused) {
    (void)unused;
    int n = c->n, cs = n / 4;
    float *fine = c->row[0];
    for (int y = 0; y < n; y++) {
        int cj = y / cs;
        float v = (float)(y % cs) / cs;
        zero_row(fine, n);
        for (int ci = 0; ci < 4; ci++)
            rn_vnoise2_row_add((float)(cj * 4 + ci) * 3.0f, 20.0f / (float)cs, v * 20.0f, 1 << 12,
                               5u, 1.0f, cs, fine + ci * cs);
        for (int x = 0; x < n; x++) {
            int ci = x / cs, cell = cj * 4 + ci;
            float u = (float)(x % cs) / cs;
            uint32_t h = rn_hash_u32((uint32_t)cell * 2654435761u + 99u);
            int kind = cell % 8 < 3 ? 0 : (cell % 8 < 5 ? 1 : (cell % 8 < 7 ? 2 : 3));
            float frame = (u < 0.06f || u > 0.94f || v < 0.06f || v > 0.94f) ? 1.0f : 0.0f;
            float mull = (fabsf(u - 0.5f) < 0.025f || fabsf(v - 0.62f) < 0.02f) ? 1.0f : 0.0f;
            float r = 0, g = 0, b = 0, fn = fine[x];
            if (!frame && !mull) {
                if (kind == 0 ||
                    kind == 3) { /* warm interior, lamp hotspot, curtains at the sides */
                    float hx = 0.3f + 0.4f * rn_hash01(h), hy = 0.35f + 0.3f * rn_hash01(h >> 3);
                    float d2 = (u - hx) * (u - hx) + (v - hy) * (v - hy);
                    float k = 0.35f + 0.65f * expf(-d2 * 6.0f);
                    float curtain =
                        kind == 3 ? rn_smoothstepf(0.28f, 0.18f, fminf(u, 1.0f - u)) : 0.0f;
                    float fold = 0.7f + 0.3f * sinf(u * 60.0f);
                    r = k * 1.0f;
                    g = k * (0.62f + 0.1f * rn_hash01(h >> 7));
                    b = k * 0.30f;
                    r = rn_mixf(r, 0.85f * fold, curtain);
                    g = rn_mixf(g, 0.35f * fold, curtain);
                    b = rn_mixf(b, 0.18f * fold, curtain);
                    r *= 0.9f + 0.1f * fn;
                    g *= 0.9f + 0.1f * fn;
                    b *= 0.9f + 0.1f * fn;
                } else if (kind == 1) { /* cool: fluorescent / TV light */
                    float k = 0.45f + 0.25f * v + 0.1f * fn;
                    r = 0.45f * k;
                    g = 0.68f * k;
                    b = 1.0f * k;
                } else { /* dark room, a faint glow from deeper inside */
                    float k = 0.03f + 0.03f * fn;
                    r = k;
                    g = k * 0.9f;
                    b = k * 1.1f;
                }
            }
            put(emi, n, x, y, r, g, b, 1.0f);
        }
    }
}

/* ---- neon sign: "NOCTURNE" in pink tubes inside a cyan frame; the layer maps onto a 4:1
 * quad, so distances are measured in sign units (x 0..4, y 0..1). */
typedef struct seg {
    float ax, ay, bx, by;
} seg;
/* squared distance from (px, py) to segment s */
static float dseg2(float px, float py, const seg *s) {
    float vx = s->bx - s->ax, vy = s->by - s->ay, wx = px - s->ax, wy = py - s->ay;
    float t = rn_clampf((wx * vx + wy * vy) / (vx * vx + vy * vy + 1e-12f), 0.0f, 1.0f);
    float dx = wx - vx * t, dy = wy - vy * t;
    return dx * dx + dy * dy;
}
static int letter_segs(char ch, seg *o) {
    int n = 0;
#define S(a, b, c, d)                                                                              \
    o[n++] = (seg) { a, b, c, d }
    switch (ch) {
    case 'N':
        S(0, 0, 0, 1);
        S(0, 1, 1, 0);
        S(1, 0, 1, 1);
        break;
    case 'O':
        S(0, 0.15f, 0, 0.85f);
        S(0.15f, 1, 0.85f, 1);
        S(1, 0.85f, 1, 0.15f);
        S(0.85f, 0, 0.15f, 0);
        S(0, 0.85f, 0.15f, 1);
        S(0.85f, 1, 1, 0.85f);
        S(1, 0.15f, 0.85f, 0);
        S(0.15f, 0, 0, 0.15f);
        break;
    case 'C':
        S(1, 1, 0.15f, 1);
        S(0.15f, 1, 0, 0.85f);
        S(0, 0.85f, 0, 0.15f);
        S(0, 0.15f, 0.15f, 0);
        S(0.15f, 0, 1, 0);
        break;
    case 'T':
        S(0, 1, 1, 1);
        S(0.5f, 1, 0.5f, 0);
        break;
    case 'U':
        S(0, 1, 0, 0.15f);
        S(0, 0.15f, 0.15f, 0);
        S(0.15f, 0, 0.85f, 0);
        S(0.85f, 0, 1, 0.15f);
        S(1, 0.15f, 1, 1);
        break;
    case 'R':
        S(0, 0, 0, 1);
        S(0, 1, 0.85f, 1);
        S(0.85f, 1, 1, 0.85f);
        S(1, 0.85f, 1, 0.65f);
        S(1, 0.65f, 0.85f, 0.5f);
        S(0.85f, 0.5f, 0, 0.5f);
        S(0.45f, 0.5f, 1, 0);
        break;
    case 'E':
        S(1, 1, 0, 1);
        S(0, 1, 0, 0);
        S(0, 0, 1, 0);
        S(0, 0.5f, 0.75f, 0.5f);
        break;
    default: break;
    }
#undef S
    return n;
}
static void tex_neon(const texctx *c, uint8_t *emi, uint8_t *unused) {
    (void)unused;
    int n = c->n;
    const char *word = "NOCTURNE";
    seg segs[8][10];
    int ns[8];
    for (int i = 0; i < 8; i++) {
        ns[i] = letter_segs(word[i], segs[i]);
        for (int k = 0; k < ns[i]; k++) { /* letter box: 0.36 wide x 0.5 tall, 0.46 pitch */
            float ox = 0.2f + 0.46f * (float)i + 0.05f, oy = 0.25f;
            segs[i][k].ax = ox + segs[i][k].ax * 0.36f;
            segs[i][k].bx = ox + segs[i][k].bx * 0.36f;
            segs[i][k].ay = oy + segs[i][k].ay * 0.5f;
            segs[i][k].by = oy + segs[i][k].by * 0.5f;
        }
    }
    const float tube = 0.018f;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float px = ((float)x + 0.5f) * 4.0f / n, py = 1.0f - ((float)y + 0.5f) / n;
            float dl = 1e18f;
            int li = (int)floorf((px - 0.25f) / 0.46f);
            for (int i = li - 1; i <= li + 1; i++) {
                if (i < 0 || i >= 8) continue;
                for (int k = 0; k < ns[i]; k++) dl = fminf(dl, dseg2(px, py, &segs[i][k]));
            }
            dl = sqrtf(dl);
            /* frame: rounded rectangle outline */
            float fx = fabsf(px - 2.0f) - 1.9f, fy = fabsf(py - 0.5f) - 0.42f;
            float df =
                fabsf(fx > 0 || fy > 0
                          ? sqrtf(fmaxf(fx, 0) * fmaxf(fx, 0) + fmaxf(fy, 0) * fmaxf(fy, 0)) +
                                fminf(fmaxf(fx, fy), 0.0f)
                          : fmaxf(fx, fy));
            /* glows beyond 0.35 units are below half an 8-bit step: skip their exp */
            float cl = rn_smoothstepf(tube, tube * 0.4f, dl),
                  gl = dl < 0.35f ? 0.35f * expf(-dl / 0.05f) : 0.0f;
            float cf = rn_smoothstepf(tube, tube * 0.4f, df),
                  gf = df < 0.35f ? 0.3f * expf(-df / 0.05f) : 0.0f;
            /* tube cores run hot (whitish), glows keep the hue */
            float r = cl * 1.0f + gl * 1.0f + cf * 0.6f + gf * 0.05f;
            float g = cl * 0.55f + gl * 0.12f + cf * 1.0f + gf * 0.8f;
            float b = cl * 0.85f + gl * 0.55f + cf * 1.0f + gf * 1.0f;
            put(emi, n, x, y, r, g, b, 1.0f);
        }
}

/* ---- skin: u = angle around the head (0.5 = front), v = (y - 1.35 m) / 0.45 m. Lips, cheeks,
 * eyebrows, stubble and short hair are painted where the bust's projection puts them. One
 * texel is ~1.2 mm on the face and is magnified at the close-up, so nothing here varies per
 * texel: pores and grain are value noise a few texels across, at a few percent of contrast. */
static void tex_skin(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const float inv = 1.0f / (float)n;
    float *low = c->row[0], *blot = c->row[1], *pore = c->row[2], *grain = c->row[3];
    for (int y = 0; y < n; y++) {
        float v = ((float)y + 0.5f) * inv, x0 = 0.5f * inv;
        zero_row(low, n);
        rn_vnoise2_row_add(x0 * 6.0f, 6.0f * inv, v * 6.0f, 6, 59u, 1.0f, n, low);
        rn_fbm2_row(x0 * 24.0f, 24.0f * inv, v * 24.0f, 24, 2, 61u, n, blot);
        zero_row(pore, n);
        rn_vnoise2_row_add(x0 * 160.0f, 160.0f * inv, v * 160.0f, 160, 63u, 1.0f, n, pore);
        zero_row(grain, n);
        rn_vnoise2_row_add(x0 * 128.0f, 128.0f * inv, v * 96.0f, 128, 67u, 1.0f, n, grain);
        float yl = v * 0.45f - 0.28f; /* head-local height */
        for (int x = 0; x < n; x++) {
            float u = ((float)x + 0.5f) * inv;
            float ang = (u - 0.5f) * 6.2831853f;
            float aa = fabsf(ang);
            /* smooth warm base: broad tone drift, faint blotches, pores barely darker */
            float lo = low[x] - 0.5f, bl = blot[x] - 0.5f, po = pore[x] - 0.5f;
            float k = 1.0f + 0.07f * lo + 0.035f * bl + 0.025f * po;
            float r = 0.80f * k * (1.0f + 0.03f * lo), g = 0.575f * k * (1.0f - 0.02f * bl),
                  b = 0.47f * k * (1.0f - 0.03f * lo);
            /* cheeks, nose tip and ears flush redder */
            float cheek = expf(-((aa - 0.55f) * (aa - 0.55f)) / 0.035f -
                               ((yl + 0.03f) * (yl + 0.03f)) / 0.0008f);
            float nose = expf(-(aa * aa) / 0.008f - ((yl + 0.033f) * (yl + 0.033f)) / 0.0003f);
            float flush = fminf(0.5f * cheek + 0.3f * nose, 0.6f);
            r = rn_mixf(r, 0.84f, flush);
            g = rn_mixf(g, 0.46f, flush);
            b = rn_mixf(b, 0.42f, flush);
            /* lips: a clearly redder, slightly darker band with a soft edge */
            float lip = rn_smoothstepf(0.32f, 0.17f, aa) *
                        rn_smoothstepf(0.0145f, 0.0045f, fabsf(yl + 0.069f));
            r = rn_mixf(r, 0.70f, lip);
            g = rn_mixf(g, 0.30f, lip);
            b = rn_mixf(b, 0.30f, lip);
            /* stubble: jaw, chin and upper lip, a soft cool shadow with a faint grain */
            float jaw = rn_smoothstepf(-0.035f, -0.06f, yl) * rn_smoothstepf(-0.14f, -0.11f, yl) *
                        rn_smoothstepf(1.6f, 1.2f, aa);
            float upper = rn_smoothstepf(0.25f, 0.15f, aa) *
                          rn_smoothstepf(0.013f, 0.005f, fabsf(yl + 0.056f));
            float stub = fmaxf(jaw * (1.0f - lip), upper) * (0.85f + 0.3f * (grain[x] - 0.5f));
            r = rn_mixf(r, 0.45f, 0.35f * stub);
            g = rn_mixf(g, 0.38f, 0.35f * stub);
            b = rn_mixf(b, 0.36f, 0.35f * stub);
            /* eyebrows: dark, denser in the middle, along-the-hair grain */
            float brow = rn_smoothstepf(0.1f, 0.16f, aa) * rn_smoothstepf(0.62f, 0.5f, aa) *
                         rn_smoothstepf(0.0065f, 0.0025f, fabsf(yl - 0.024f - 0.01f * (aa - 0.3f)));
            brow *= 0.8f + 0.4f * (grain[x] - 0.5f);
            r = rn_mixf(r, 0.18f, brow);
            g = rn_mixf(g, 0.12f, brow);
            b = rn_mixf(b, 0.09f, brow);
            /* short hair: a soft darker cap above the hairline (higher at the front), the whole
             * back of the head; skin shows through a little, as on a buzz cut */
            float hairline = 0.075f - 0.05f * rn_smoothstepf(0.3f, 1.7f, aa);
            float hair = rn_smoothstepf(hairline - 0.008f, hairline + 0.012f, yl);
            hair = fmaxf(hair, rn_smoothstepf(1.9f, 2.3f, aa) * rn_smoothstepf(-0.09f, -0.06f, yl));
            hair *= 0.82f + 0.3f * (grain[x] - 0.5f);
            r = rn_mixf(r, 0.13f, hair);
            g = rn_mixf(g, 0.095f, hair);
            b = rn_mixf(b, 0.075f, hair);
            put(alb, n, x, y, r, g, b, 1.0f);
            c->h[(size_t)y * n + x] = 0.5f + 0.35f * po + 0.15f * bl;
        }
    }
    write_normals(c, nrm, 1.5f, NULL);
}

/* ---- coat: 2/2 twill wool, dark charcoal with a faint blue */
static void tex_coat(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const float inv = 1.0f / (float)n;
    float twill[8], *thread = c->row[0];
    for (int i = 0; i < 8; i++) twill[i] = sinf((float)i * 6.2831853f / 8.0f) * 0.5f + 0.5f;
    for (int y = 0; y < n; y++) {
        zero_row(thread, n);
        rn_vnoise2_row_add(0.0f, 128.0f * inv, (float)y * inv * 16.0f, 128, 71u, 1.0f, n, thread);
        for (int x = 0; x < n; x++) {
            float fuzz = rn_hash01(rn_hash3i(x, y, 73));
            float hh = 0.5f * twill[(x + y) & 7] + 0.3f * thread[x] + 0.2f * fuzz;
            c->h[(size_t)y * n + x] = hh;
            float k = 0.09f + 0.05f * hh;
            put(alb, n, x, y, k * 0.95f, k, k * 1.15f, 1.0f);
        }
    }
    write_normals(c, nrm, 2.0f, NULL);
}

/* ---- iris: u = azimuth, v = polar angle / pi from the gaze direction. The pupil and iris
 * cover the front cap (the cornea's ~11 mm); sclera is a slightly warm off-white. */
static void tex_iris(const texctx *c, uint8_t *alb, uint8_t *unused) {
    (void)unused;
    int n = c->n;
    const float inv = 1.0f / (float)n;
    float *fib = c->row[0], *fib2 = c->row[1];
    for (int y = 0; y < n; y++) {
        float th = ((float)y + 0.5f) * inv * 3.14159265f, x0 = 0.5f * inv;
        zero_row(fib, n);
        rn_vnoise2_row_add(x0 * 96.0f, 96.0f * inv, th * 6.0f, 96, 81u, 1.0f, n, fib);
        zero_row(fib2, n);
        rn_vnoise2_row_add(x0 * 48.0f, 48.0f * inv, th * 3.0f, 48, 83u, 1.0f, n, fib2);
        for (int x = 0; x < n; x++) {
            float r, g, b;
            const float pupil = 0.16f, iris = 0.50f;
            if (th < pupil) {
                r = g = b = 0.03f;
            } else if (th < iris) {
                float t = (th - pupil) / (iris - pupil);
                float k = (0.75f + 0.4f * (fib[x] - 0.5f)) * (0.9f + 0.2f * fib2[x]);
                /* amber-brown collarette around the pupil to a green-blue-grey outer iris */
                float ring = rn_smoothstepf(0.35f, 0.15f, t);
                r = rn_mixf(0.28f, 0.58f, ring) * k;
                g = rn_mixf(0.40f, 0.38f, ring) * k;
                b = rn_mixf(0.42f, 0.16f, ring) * k;
                float limbal = rn_smoothstepf(0.8f, 1.0f, t);
                r *= 1.0f - 0.6f * limbal;
                g *= 1.0f - 0.6f * limbal;
                b *= 1.0f - 0.6f * limbal;
                float edge = rn_smoothstepf(0.0f, 0.06f, t); /* soft pupil edge */
                r = rn_mixf(0.03f, r, edge);
                g = rn_mixf(0.03f, g, edge);
                b = rn_mixf(0.03f, b, edge);
            } else {
                float t = rn_smoothstepf(iris, iris + 0.06f, th);
                float vein = rn_smoothstepf(0.75f, 0.95f, fib2[x]) * rn_smoothstepf(1.0f, 1.6f, th);
                r = rn_mixf(0.10f, 0.84f, t);
                g = rn_mixf(0.09f, 0.78f - 0.2f * vein, t);
                b = rn_mixf(0.08f, 0.72f - 0.2f * vein, t);
            }
            put(alb, n, x, y, r, g, b, 1.0f);
        }
    }
}

/* ---- painted cast iron (lamp posts) */
static void tex_metal(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const float inv = 1.0f / (float)n;
    float *f = c->row[0], *chipn = c->row[1];
    for (int y = 0; y < n; y++) {
        float v = (float)y * inv;
        rn_fbm2_row(0.0f, 8.0f * inv, v * 8.0f, 8, 2, 91u, n, f);
        zero_row(chipn, n);
        rn_vnoise2_row_add(0.0f, 16.0f * inv, v * 16.0f, 16, 93u, 1.0f, n, chipn);
        for (int x = 0; x < n; x++) {
            float chip = rn_smoothstepf(0.72f, 0.76f, chipn[x]);
            c->h[(size_t)y * n + x] = 0.5f + 0.2f * f[x] - 0.2f * chip;
            float k = 0.85f + 0.3f * f[x];
            float r = rn_mixf(0.10f, 0.30f, chip) * k;
            float g = rn_mixf(0.13f, 0.22f, chip) * k;
            float b = rn_mixf(0.11f, 0.16f, chip) * k;
            put(alb, n, x, y, r, g, b, 1.0f);
        }
    }
    write_normals(c, nrm, 3.0f, NULL);
}

/* ---- the generation jobs: every layer is allocated up front (fixing the layer indices), then
 * the pixels are filled by whichever thread takes the job. Jobs share nothing but the job index,
 * so the bytes do not depend on which thread ran what. */
typedef void (*tex_fn)(const texctx *c, uint8_t *p0, uint8_t *p1);
typedef struct tex_job {
    tex_fn fn;
    uint8_t *p0, *p1;
} tex_job;

#define TEX_JOBS 10

struct rn_tex_work {
    tex_job jobs[TEX_JOBS];
    int njobs, n;
    atomic_int next;
    bool threaded;
    pthread_t thread;
};

static bool ctx_alloc(texctx *c, int n) {
    memset(c, 0, sizeof *c);
    c->n = n;
    size_t plane = (size_t)n * n * sizeof(float);
    c->h = rn_malloc(plane);
    c->aux = rn_malloc(plane);
    c->rid = rn_malloc((size_t)n * sizeof(uint32_t));
    bool ok = c->h && c->aux && c->rid;
    for (int i = 0; i < 4; i++)
        ok = (c->row[i] = rn_malloc((size_t)n * sizeof(float))) != NULL && ok;
    return ok;
}
static void ctx_free(texctx *c) {
    free(c->h);
    free(c->aux);
    free(c->rid);
    for (int i = 0; i < 4; i++) free(c->row[i]);
}

/* Runs jobs until none are left. False only when this thread's scratch could not be allocated
 * (its jobs then stay for the other thread). */
static bool run_jobs(rn_tex_work *w) {
    texctx c;
    if (!ctx_alloc(&c, w->n)) {
        ctx_free(&c);
        return false;
    }
    for (;;) {
        int j = atomic_fetch_add(&w->next, 1);
        if (j >= w->njobs) break;
        w->jobs[j].fn(&c, w->jobs[j].p0, w->jobs[j].p1);
    }
    ctx_free(&c);
    return true;
}

static void *worker_main(void *arg) {
    run_jobs(arg);
    return NULL;
}

rn_tex_work *rn_scene_textures_begin(rn_sb *b, rn_tex_ids *t) {
    rn_tex_work *w = rn_calloc(1, sizeof *w);
    if (!w) {
        b->oom = true;
        return NULL;
    }
    w->n = (int)b->s->tex_size;
    atomic_init(&w->next, 0);
    /* allocation order fixes the layer numbers (and the queue order) */
    uint8_t *p0, *p1;
#define PAIR(fn, an, nn, A, N)                                                                     \
    do {                                                                                           \
        t->A = rn_sb_texture(b, an, true, &p0);                                                    \
        t->N = rn_sb_texture(b, nn, false, &p1);                                                   \
        w->jobs[w->njobs++] = (tex_job){fn, p0, p1};                                               \
    } while (0)
#define ONE(fn, an, A)                                                                             \
    do {                                                                                           \
        t->A = rn_sb_texture(b, an, true, &p0);                                                    \
        w->jobs[w->njobs++] = (tex_job){fn, p0, NULL};                                             \
    } while (0)
    PAIR(tex_cobble, "cobble_albedo", "cobble_normal", cobble_alb, cobble_nrm);
    PAIR(tex_asphalt, "asphalt_albedo", "asphalt_normal", asphalt_alb, asphalt_nrm);
    PAIR(tex_brick, "brick_albedo", "brick_normal", brick_alb, brick_nrm);
    PAIR(tex_plaster, "plaster_albedo", "plaster_normal", plaster_alb, plaster_nrm);
    PAIR(tex_skin, "skin_albedo", "skin_normal", skin_alb, skin_nrm);
    PAIR(tex_coat, "coat_albedo", "coat_normal", coat_alb, coat_nrm);
    PAIR(tex_metal, "metal_albedo", "metal_normal", metal_alb, metal_nrm);
    ONE(tex_windows, "window_emissive", window_emi);
    ONE(tex_neon, "neon_emissive", neon_emi);
    ONE(tex_iris, "iris_albedo", iris_alb);
#undef PAIR
#undef ONE
    if (b->oom) { /* some layer is missing: generate nothing */
        w->njobs = 0;
        return w;
    }
    w->threaded = pthread_create(&w->thread, NULL, worker_main, w) == 0;
    return w;
}

bool rn_scene_textures_end(rn_sb *b, rn_tex_work *w) {
    if (!w) return false;
    bool ok = run_jobs(w);
    if (w->threaded) pthread_join(w->thread, NULL);
    /* this thread could not allocate scratch: finish what the worker left (if it ran at all) */
    if (!ok && atomic_load(&w->next) < w->njobs) b->oom = true;
    free(w);
    return !b->oom;
}

bool rn_scene_textures(rn_sb *b, rn_tex_ids *t) {
    return rn_scene_textures_end(b, rn_scene_textures_begin(b, t));
}
