/* rn_scene_tex.c — the procedural textures of the demo street (all tex_size^2, tileable,
 * deterministic). Albedo/emissive layers are authored in sRGB; normal layers pack
 * rg = tangent-space normal xy (0..255 = -1..1), b = height, a = puddle mask (255 = water). */
#include <stdlib.h>
#include <string.h>

#include "rn_scene_int.h"

typedef struct texctx {
    int n;        /* texture size */
    float *h;     /* scratch height field, n*n */
    float *aux;   /* scratch, n*n */
} texctx;

static inline uint8_t u8(float v) { return (uint8_t)(rn_clampf(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

static void put(uint8_t *px, int n, int x, int y, float r, float g, float b, float a) {
    uint8_t *p = px + ((size_t)y * n + x) * 4;
    p[0] = u8(r);
    p[1] = u8(g);
    p[2] = u8(b);
    p[3] = u8(a);
}

/* Normal layer from the height field in c->h (0..1). `bump` = height range in texels' units
 * (larger = stronger relief); puddle mask from c->aux (0..1) when given. */
static void write_normals(const texctx *c, uint8_t *px, float bump, const float *puddle) {
    int n = c->n;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            int xl = (x + n - 1) % n, xr = (x + 1) % n, yu = (y + n - 1) % n, yd = (y + 1) % n;
            float dx = (c->h[(size_t)y * n + xr] - c->h[(size_t)y * n + xl]) * 0.5f * bump;
            float dy = (c->h[(size_t)yd * n + x] - c->h[(size_t)yu * n + x]) * 0.5f * bump;
            float nx = -dx, ny = -dy, nz = 1.0f, l = sqrtf(nx * nx + ny * ny + nz * nz);
            float w = puddle ? puddle[(size_t)y * n + x] : 0.0f;
            put(px, n, x, y, (nx / l) * 0.5f + 0.5f, (ny / l) * 0.5f + 0.5f, c->h[(size_t)y * n + x], w);
        }
}

/* ---- cobblestones: 16x16 rounded stones per tile, puddles in the gaps and in shallow dips */
static void tex_cobble(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const int per = 16;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float fx = (float)x * per / (float)n, fy = (float)y * per / (float)n, f1, f2;
            uint32_t id;
            /* rows of setts: offset every other row, slightly squashed cells */
            rn_worley2(fx, fy, per, 17u, 0.55f, &f1, &f2, &id, NULL, NULL);
            float edge = f2 - f1;
            float stone = rn_smoothstepf(0.02f, 0.32f, edge);
            float rnd = rn_hash01(id);
            float grain = rn_vnoise2(fx * 8.0f, fy * 8.0f, per * 8, 5u);
            float dip = rn_fbm2((float)x * 3.0f / n, (float)y * 3.0f / n, 3, 2, 9u); /* large scale */
            float hh = stone * (0.62f + 0.25f * rnd) + 0.06f * grain - 0.35f * (dip - 0.5f);
            hh = rn_clampf(hh * 0.85f + 0.1f, 0.0f, 1.0f);
            c->h[(size_t)y * n + x] = hh;
            /* water stands in the gaps where the ground dips, and over whole stones in deep dips */
            float level = 0.16f + 0.55f * rn_smoothstepf(0.52f, 0.75f, dip);
            c->aux[(size_t)y * n + x] = rn_smoothstepf(level + 0.04f, level - 0.04f, hh);
            float tint = 0.75f + 0.35f * rnd, g2 = 0.85f + 0.3f * grain;
            float br = (0.30f + 0.05f * rn_hash01(id * 7u)) * tint * g2, gap = 1.0f - stone;
            float r = br * (1.02f + 0.1f * (rn_hash01(id * 13u) - 0.5f)), g = br * 0.97f, b = br * 0.92f;
            r = rn_mixf(r, 0.12f, gap * 0.8f);
            g = rn_mixf(g, 0.10f, gap * 0.8f);
            b = rn_mixf(b, 0.08f, gap * 0.8f);
            put(alb, n, x, y, r, g, b, 1.0f);
        }
    write_normals(c, nrm, 24.0f, c->aux);
}

/* ---- asphalt: fine aggregate, worn patches, shallow dips that hold puddles */
static void tex_asphalt(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float u = (float)x / n, v = (float)y / n;
            uint32_t hsh = rn_hash3i(x, y, 77);
            float fine = rn_hash01(hsh);
            float mid = rn_vnoise2(u * 64.0f, v * 64.0f, 64, 3u);
            float dip = rn_fbm2(u * 4.0f, v * 4.0f, 4, 3, 11u);
            float hh = 0.5f + 0.05f * (fine - 0.5f) + 0.08f * (mid - 0.5f) + 0.55f * (dip - 0.5f);
            c->h[(size_t)y * n + x] = rn_clampf(hh, 0.0f, 1.0f);
            c->aux[(size_t)y * n + x] = rn_smoothstepf(0.42f, 0.36f, hh);
            float g = 0.10f + 0.05f * fine + 0.04f * mid + 0.04f * rn_smoothstepf(0.5f, 0.8f, dip);
            put(alb, n, x, y, g, g, g * 1.02f, 1.0f);
        }
    write_normals(c, nrm, 6.0f, c->aux);
}

/* ---- brick: 4 bricks x 12 courses per tile, running bond */
static void tex_brick(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    const float bw = 0.25f, bh = 1.0f / 12.0f, mortar = 0.008f / 0.9f;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float u = (float)x / n, v = (float)y / n;
            int row = (int)(v / bh);
            float uu = u + ((row & 1) ? 0.5f * bw : 0.0f);
            int col = (int)floorf(uu / bw);
            float lx = uu - (float)col * bw, ly = v - (float)row * bh;
            float ex = fminf(lx, bw - lx), ey = fminf(ly, bh - ly), e = fminf(ex, ey);
            float brick = rn_smoothstepf(mortar * 0.5f, mortar * 1.5f, e);
            uint32_t id = rn_hash3i(col & 3, row, 31);
            float rnd = rn_hash01(id), nz = rn_vnoise2(u * 48.0f, v * 48.0f, 48, 8u);
            c->h[(size_t)y * n + x] = brick * (0.7f + 0.1f * nz) + 0.1f * nz;
            float r = (0.36f + 0.12f * rnd) * (0.8f + 0.4f * nz), g = r * (0.45f + 0.08f * rnd),
                  b = r * (0.33f + 0.05f * rnd);
            float grime = rn_fbm2(u * 3.0f, v * 3.0f, 3, 2, 21u);
            float m = 0.45f + 0.1f * nz;
            r = rn_mixf(m, r, brick) * (0.7f + 0.5f * grime);
            g = rn_mixf(m * 0.95f, g, brick) * (0.7f + 0.5f * grime);
            b = rn_mixf(m * 0.88f, b, brick) * (0.7f + 0.5f * grime);
            put(alb, n, x, y, r, g, b, 1.0f);
        }
    write_normals(c, nrm, 10.0f, NULL);
}

/* ---- plaster: stained render with fine relief */
static void tex_plaster(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float u = (float)x / n, v = (float)y / n;
            float f = rn_fbm2(u * 16.0f, v * 16.0f, 16, 3, 41u);
            float stain = rn_fbm2(u * 2.0f, v * 2.0f, 2, 2, 43u);
            float streak = rn_vnoise2(u * 24.0f, v * 1.5f, 24, 47u);
            c->h[(size_t)y * n + x] = f;
            float k = (0.72f + 0.2f * f) * (0.75f + 0.35f * stain) * (0.9f + 0.15f * streak);
            put(alb, n, x, y, 0.62f * k, 0.56f * k, 0.47f * k, 1.0f);
        }
    write_normals(c, nrm, 5.0f, NULL);
}

/* ---- window atlas: 4x4 variants (frame, mullions, panes lit warm / cool / dark / curtained) */
static void tex_windows(const texctx *c, uint8_t *emi) {
    int n = c->n, cs = n / 4;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            int ci = x / cs, cj = y / cs, cell = cj * 4 + ci;
            float u = (float)(x % cs) / cs, v = (float)(y % cs) / cs;
            uint32_t h = rn_hash_u32((uint32_t)cell * 2654435761u + 99u);
            int kind = cell % 8 < 3 ? 0 : (cell % 8 < 5 ? 1 : (cell % 8 < 7 ? 2 : 3));
            float frame = (u < 0.06f || u > 0.94f || v < 0.06f || v > 0.94f) ? 1.0f : 0.0f;
            float mull = (fabsf(u - 0.5f) < 0.025f || fabsf(v - 0.62f) < 0.02f) ? 1.0f : 0.0f;
            float r = 0, g = 0, b = 0;
            if (!frame && !mull) {
                float fine = rn_vnoise2(u * 20.0f + (float)cell * 3.0f, v * 20.0f, 1 << 12, 5u);
                if (kind == 0 || kind == 3) { /* warm interior, lamp hotspot, curtains at the sides */
                    float hx = 0.3f + 0.4f * rn_hash01(h), hy = 0.35f + 0.3f * rn_hash01(h >> 3);
                    float d2 = (u - hx) * (u - hx) + (v - hy) * (v - hy);
                    float k = 0.35f + 0.65f * expf(-d2 * 6.0f);
                    float curtain = kind == 3 ? rn_smoothstepf(0.28f, 0.18f, fminf(u, 1.0f - u)) : 0.0f;
                    float fold = 0.7f + 0.3f * sinf(u * 60.0f);
                    r = k * 1.0f;
                    g = k * (0.62f + 0.1f * rn_hash01(h >> 7));
                    b = k * 0.30f;
                    r = rn_mixf(r, 0.85f * fold, curtain);
                    g = rn_mixf(g, 0.35f * fold, curtain);
                    b = rn_mixf(b, 0.18f * fold, curtain);
                    r *= 0.9f + 0.1f * fine;
                    g *= 0.9f + 0.1f * fine;
                    b *= 0.9f + 0.1f * fine;
                } else if (kind == 1) { /* cool: fluorescent / TV light */
                    float k = 0.45f + 0.25f * v + 0.1f * fine;
                    r = 0.45f * k;
                    g = 0.68f * k;
                    b = 1.0f * k;
                } else { /* dark room, a faint glow from deeper inside */
                    float k = 0.03f + 0.03f * fine;
                    r = k;
                    g = k * 0.9f;
                    b = k * 1.1f;
                }
            }
            put(emi, n, x, y, r, g, b, 1.0f);
        }
}

/* ---- neon sign: "NOCTURNE" in pink tubes inside a cyan frame; the layer maps onto a 4:1
 * quad, so distances are measured in sign units (x 0..4, y 0..1). */
typedef struct seg { float ax, ay, bx, by; } seg;
static float dseg(float px, float py, const seg *s) {
    float vx = s->bx - s->ax, vy = s->by - s->ay, wx = px - s->ax, wy = py - s->ay;
    float t = rn_clampf((wx * vx + wy * vy) / (vx * vx + vy * vy + 1e-12f), 0.0f, 1.0f);
    float dx = wx - vx * t, dy = wy - vy * t;
    return sqrtf(dx * dx + dy * dy);
}
static int letter_segs(char ch, seg *o) {
    int n = 0;
#define S(a, b, c, d) o[n++] = (seg){a, b, c, d}
    switch (ch) {
    case 'N': S(0, 0, 0, 1); S(0, 1, 1, 0); S(1, 0, 1, 1); break;
    case 'O': S(0, 0.15f, 0, 0.85f); S(0.15f, 1, 0.85f, 1); S(1, 0.85f, 1, 0.15f); S(0.85f, 0, 0.15f, 0);
        S(0, 0.85f, 0.15f, 1); S(0.85f, 1, 1, 0.85f); S(1, 0.15f, 0.85f, 0); S(0.15f, 0, 0, 0.15f); break;
    case 'C': S(1, 1, 0.15f, 1); S(0.15f, 1, 0, 0.85f); S(0, 0.85f, 0, 0.15f); S(0, 0.15f, 0.15f, 0);
        S(0.15f, 0, 1, 0); break;
    case 'T': S(0, 1, 1, 1); S(0.5f, 1, 0.5f, 0); break;
    case 'U': S(0, 1, 0, 0.15f); S(0, 0.15f, 0.15f, 0); S(0.15f, 0, 0.85f, 0); S(0.85f, 0, 1, 0.15f);
        S(1, 0.15f, 1, 1); break;
    case 'R': S(0, 0, 0, 1); S(0, 1, 0.85f, 1); S(0.85f, 1, 1, 0.85f); S(1, 0.85f, 1, 0.65f);
        S(1, 0.65f, 0.85f, 0.5f); S(0.85f, 0.5f, 0, 0.5f); S(0.45f, 0.5f, 1, 0); break;
    case 'E': S(1, 1, 0, 1); S(0, 1, 0, 0); S(0, 0, 1, 0); S(0, 0.5f, 0.75f, 0.5f); break;
    default: break;
    }
#undef S
    return n;
}
static void tex_neon(const texctx *c, uint8_t *emi) {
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
            float dl = 1e9f;
            int li = (int)floorf((px - 0.25f) / 0.46f);
            for (int i = li - 1; i <= li + 1; i++) {
                if (i < 0 || i >= 8) continue;
                for (int k = 0; k < ns[i]; k++) dl = fminf(dl, dseg(px, py, &segs[i][k]));
            }
            /* frame: rounded rectangle outline */
            float fx = fabsf(px - 2.0f) - 1.9f, fy = fabsf(py - 0.5f) - 0.42f;
            float df = fabsf(fx > 0 || fy > 0 ? sqrtf(fmaxf(fx, 0) * fmaxf(fx, 0) + fmaxf(fy, 0) * fmaxf(fy, 0)) +
                                                 fminf(fmaxf(fx, fy), 0.0f)
                                               : fmaxf(fx, fy));
            float cl = rn_smoothstepf(tube, tube * 0.4f, dl), gl = 0.35f * expf(-dl / 0.05f);
            float cf = rn_smoothstepf(tube, tube * 0.4f, df), gf = 0.3f * expf(-df / 0.05f);
            /* tube cores run hot (whitish), glows keep the hue */
            float r = cl * 1.0f + gl * 1.0f + cf * 0.6f + gf * 0.05f;
            float g = cl * 0.55f + gl * 0.12f + cf * 1.0f + gf * 0.8f;
            float b = cl * 0.85f + gl * 0.55f + cf * 1.0f + gf * 1.0f;
            put(emi, n, x, y, r, g, b, 1.0f);
        }
}

/* ---- skin: u = angle around the head (0.5 = front), v = (y - 1.35 m) / 0.45 m. Lips, cheeks,
 * eyebrows, stubble and short hair are painted where the bust's projection puts them. */
static void tex_skin(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float u = ((float)x + 0.5f) / n, v = ((float)y + 0.5f) / n;
            float ang = (u - 0.5f) * 6.2831853f, yl = v * 0.45f - 0.28f; /* head-local height */
            float aa = fabsf(ang);
            float blot = rn_fbm2(u * 24.0f, v * 24.0f, 24, 2, 61u);
            float pore = rn_hash01(rn_hash3i(x, y, 63));
            float r = 0.80f, g = 0.58f, b = 0.47f;
            float k = 0.94f + 0.1f * (blot - 0.5f);
            r *= k;
            g *= k * (0.98f + 0.04f * blot);
            b *= k;
            /* lips */
            float lip = rn_smoothstepf(0.30f, 0.18f, aa) * rn_smoothstepf(0.013f, 0.004f, fabsf(yl + 0.069f));
            r = rn_mixf(r, 0.72f, lip);
            g = rn_mixf(g, 0.38f, lip);
            b = rn_mixf(b, 0.36f, lip);
            /* cheeks flush */
            float cheek = expf(-((aa - 0.55f) * (aa - 0.55f)) / 0.03f - ((yl + 0.03f) * (yl + 0.03f)) / 0.0006f);
            r = rn_mixf(r, 0.82f, 0.35f * cheek);
            g = rn_mixf(g, 0.50f, 0.35f * cheek);
            /* stubble: jaw, chin and upper lip, a cool grey-blue shadow */
            float jaw = rn_smoothstepf(-0.035f, -0.06f, yl) * rn_smoothstepf(-0.14f, -0.11f, yl) *
                        rn_smoothstepf(1.6f, 1.2f, aa);
            float upper = rn_smoothstepf(0.25f, 0.15f, aa) * rn_smoothstepf(0.012f, 0.004f, fabsf(yl + 0.056f));
            float stub = fmaxf(jaw * (1.0f - lip), upper) * (0.6f + 0.4f * pore);
            r = rn_mixf(r, 0.42f, 0.45f * stub);
            g = rn_mixf(g, 0.36f, 0.45f * stub);
            b = rn_mixf(b, 0.34f, 0.45f * stub);
            /* eyebrows */
            float brow = rn_smoothstepf(0.1f, 0.16f, aa) * rn_smoothstepf(0.62f, 0.5f, aa) *
                         rn_smoothstepf(0.006f, 0.002f, fabsf(yl - 0.024f - 0.01f * (aa - 0.3f)));
            brow *= 0.7f + 0.3f * pore;
            r = rn_mixf(r, 0.16f, brow);
            g = rn_mixf(g, 0.11f, brow);
            b = rn_mixf(b, 0.08f, brow);
            /* short hair: above the hairline (higher at the front), whole back of the head */
            float hairline = 0.075f - 0.05f * rn_smoothstepf(0.3f, 1.7f, aa);
            float hair = rn_smoothstepf(hairline - 0.004f, hairline + 0.006f, yl);
            hair = fmaxf(hair, rn_smoothstepf(1.9f, 2.3f, aa) * rn_smoothstepf(-0.09f, -0.06f, yl));
            float strand = 0.7f + 0.3f * rn_vnoise2(u * 256.0f, v * 64.0f, 256, 67u);
            r = rn_mixf(r, 0.12f * strand, hair);
            g = rn_mixf(g, 0.085f * strand, hair);
            b = rn_mixf(b, 0.06f * strand, hair);
            put(alb, n, x, y, r, g, b, 1.0f);
            c->h[(size_t)y * n + x] = 0.5f + 0.25f * (pore - 0.5f) + 0.2f * (blot - 0.5f);
        }
    write_normals(c, nrm, 1.5f, NULL);
}

/* ---- coat: 2/2 twill wool, dark charcoal with a faint blue */
static void tex_coat(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float u = (float)x / n, v = (float)y / n;
            float tw = sinf((float)(x + y) * 6.2831853f / 8.0f) * 0.5f + 0.5f;
            float thread = rn_vnoise2(u * 128.0f, v * 16.0f, 128, 71u);
            float fuzz = rn_hash01(rn_hash3i(x, y, 73));
            float hh = 0.5f * tw + 0.3f * thread + 0.2f * fuzz;
            c->h[(size_t)y * n + x] = hh;
            float k = 0.09f + 0.05f * hh;
            put(alb, n, x, y, k * 0.95f, k, k * 1.15f, 1.0f);
        }
    write_normals(c, nrm, 2.0f, NULL);
}

/* ---- iris: u = azimuth, v = polar angle / pi from the gaze direction */
static void tex_iris(const texctx *c, uint8_t *alb) {
    int n = c->n;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float u = ((float)x + 0.5f) / n, th = ((float)y + 0.5f) / n * 3.14159265f;
            float fib = rn_vnoise2(u * 96.0f, th * 6.0f, 96, 81u);
            float fib2 = rn_vnoise2(u * 48.0f, th * 3.0f, 48, 83u);
            float r, g, b;
            const float pupil = 0.20f, iris = 0.55f;
            if (th < pupil) {
                r = g = b = 0.02f;
            } else if (th < iris) {
                float t = (th - pupil) / (iris - pupil);
                float k = (0.6f + 0.5f * fib) * (0.8f + 0.3f * fib2);
                r = (0.30f - 0.12f * t) * k; /* hazel centre to grey-green rim */
                g = (0.22f + 0.02f * t) * k;
                b = (0.10f + 0.08f * t) * k;
                float limbal = rn_smoothstepf(0.75f, 1.0f, t);
                r *= 1.0f - 0.7f * limbal;
                g *= 1.0f - 0.7f * limbal;
                b *= 1.0f - 0.7f * limbal;
            } else {
                float t = rn_smoothstepf(iris, iris + 0.05f, th);
                float vein = rn_smoothstepf(0.75f, 0.95f, fib2) * rn_smoothstepf(1.0f, 1.6f, th);
                r = rn_mixf(0.08f, 0.86f, t);
                g = rn_mixf(0.07f, 0.80f - 0.3f * vein, t);
                b = rn_mixf(0.05f, 0.76f - 0.3f * vein, t);
            }
            put(alb, n, x, y, r, g, b, 1.0f);
        }
}

/* ---- painted cast iron (lamp posts) */
static void tex_metal(const texctx *c, uint8_t *alb, uint8_t *nrm) {
    int n = c->n;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            float u = (float)x / n, v = (float)y / n;
            float f = rn_fbm2(u * 8.0f, v * 8.0f, 8, 2, 91u);
            float chip = rn_smoothstepf(0.72f, 0.76f, rn_vnoise2(u * 16.0f, v * 16.0f, 16, 93u));
            c->h[(size_t)y * n + x] = 0.5f + 0.2f * f - 0.2f * chip;
            float r = rn_mixf(0.10f, 0.30f, chip) * (0.85f + 0.3f * f);
            float g = rn_mixf(0.13f, 0.22f, chip) * (0.85f + 0.3f * f);
            float b = rn_mixf(0.11f, 0.16f, chip) * (0.85f + 0.3f * f);
            put(alb, n, x, y, r, g, b, 1.0f);
        }
    write_normals(c, nrm, 3.0f, NULL);
}

bool rn_scene_textures(rn_sb *b, rn_tex_ids *t) {
    int n = (int)b->s->tex_size;
    texctx c = {n, malloc((size_t)n * n * sizeof(float)), malloc((size_t)n * n * sizeof(float))};
    if (!c.h || !c.aux) {
        free(c.h);
        free(c.aux);
        b->oom = true;
        return false;
    }
    uint8_t *p0, *p1;
#define PAIR(fn, an, nn, A, N)                                                                     \
    do {                                                                                           \
        t->A = rn_sb_texture(b, an, true, &p0);                                                    \
        t->N = rn_sb_texture(b, nn, false, &p1);                                                   \
        if (b->oom) goto done;                                                                     \
        fn(&c, p0, p1);                                                                            \
    } while (0)
    PAIR(tex_cobble, "cobble_albedo", "cobble_normal", cobble_alb, cobble_nrm);
    PAIR(tex_asphalt, "asphalt_albedo", "asphalt_normal", asphalt_alb, asphalt_nrm);
    PAIR(tex_brick, "brick_albedo", "brick_normal", brick_alb, brick_nrm);
    PAIR(tex_plaster, "plaster_albedo", "plaster_normal", plaster_alb, plaster_nrm);
    PAIR(tex_skin, "skin_albedo", "skin_normal", skin_alb, skin_nrm);
    PAIR(tex_coat, "coat_albedo", "coat_normal", coat_alb, coat_nrm);
    PAIR(tex_metal, "metal_albedo", "metal_normal", metal_alb, metal_nrm);
#undef PAIR
    t->window_emi = rn_sb_texture(b, "window_emissive", true, &p0);
    if (b->oom) goto done;
    tex_windows(&c, p0);
    t->neon_emi = rn_sb_texture(b, "neon_emissive", true, &p0);
    if (b->oom) goto done;
    tex_neon(&c, p0);
    t->iris_alb = rn_sb_texture(b, "iris_albedo", true, &p0);
    if (b->oom) goto done;
    tex_iris(&c, p0);
done:
    free(c.h);
    free(c.aux);
    return !b->oom;
}
