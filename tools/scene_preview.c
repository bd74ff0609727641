/* scene_preview.c — a developer's look at the generated scene without a GPU: rasterises the
 * meshes on the CPU (z-buffer, Lambert on the vertex normals, albedo texture where a mesh has
 * one) into PNGs: head front / side / three-quarter, and a top view of the street. Also times
 * the parts of the build. Usage: scene_preview [outdir] */
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "renderer/scene/rn_scene_int.h"

typedef struct img {
    int w, h;
    float *z;
    uint8_t *rgb;
} img;

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* view: camera basis (right r, up u, forward f toward the scene), ortho window centre/extent */
typedef struct view {
    float r[3], u[3], f[3], c[3], half_w;
} view;

static void raster(img *im, const rn_scene *s, const view *v, const char *only_prefix,
                   const float L[3]) {
    for (uint32_t m = 0; m < s->mesh_count; m++) {
        const rn_mesh *me = &s->meshes[m];
        if (only_prefix && strncmp(me->name, only_prefix, strlen(only_prefix)) != 0 &&
            !(strcmp(only_prefix, "bust") == 0 &&
              (!strcmp(me->name, "head") || !strncmp(me->name, "eye", 3) ||
               !strcmp(me->name, "coat"))))
            continue;
        const rn_material *mat = &s->materials[me->material];
        const rn_texture *tex = NULL;
        if (mat->albedo_tex >= 0)
            for (uint32_t t = 0, l = 0; t < s->texture_count; t++)
                if (s->textures[t].srgb && (int32_t)l++ == mat->albedo_tex) tex = &s->textures[t];
        if (!tex && mat->emissive_tex >= 0)
            for (uint32_t t = 0, l = 0; t < s->texture_count; t++)
                if (s->textures[t].srgb && (int32_t)l++ == mat->emissive_tex) tex = &s->textures[t];
        float scale = (float)im->w / (2.0f * v->half_w);
        for (uint32_t i = 0; i + 2 < me->index_count; i += 3) {
            float sx[3], sy[3], sz[3];
            const rn_vertex *V[3];
            for (int c = 0; c < 3; c++) {
                V[c] =
                    &s->vertices[s->indices[me->first_index + i + c] + (uint32_t)me->vertex_offset];
                float d[3] = {V[c]->pos[0] - v->c[0], V[c]->pos[1] - v->c[1],
                              V[c]->pos[2] - v->c[2]};
                sx[c] = rn_dot3(d, v->r) * scale + (float)im->w * 0.5f;
                sy[c] = -rn_dot3(d, v->u) * scale + (float)im->h * 0.5f;
                sz[c] = rn_dot3(d, v->f);
            }
            float area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
            if (fabsf(area) < 1e-12f) continue;
            int x0 = (int)fmaxf(0, floorf(fminf(sx[0], fminf(sx[1], sx[2]))));
            int x1 = (int)fminf((float)im->w - 1, ceilf(fmaxf(sx[0], fmaxf(sx[1], sx[2]))));
            int y0 = (int)fmaxf(0, floorf(fminf(sy[0], fminf(sy[1], sy[2]))));
            int y1 = (int)fminf((float)im->h - 1, ceilf(fmaxf(sy[0], fmaxf(sy[1], sy[2]))));
            for (int y = y0; y <= y1; y++)
                for (int x = x0; x <= x1; x++) {
                    float px = (float)x + 0.5f, py = (float)y + 0.5f;
                    float w0 = ((sx[1] - px) * (sy[2] - py) - (sx[2] - px) * (sy[1] - py)) / area;
                    float w1 = ((sx[2] - px) * (sy[0] - py) - (sx[0] - px) * (sy[2] - py)) / area;
                    float w2 = 1.0f - w0 - w1;
                    if (w0 < 0 || w1 < 0 || w2 < 0) continue;
                    float z = w0 * sz[0] + w1 * sz[1] + w2 * sz[2];
                    size_t pi = (size_t)y * im->w + x;
                    if (z >= im->z[pi]) continue;
                    im->z[pi] = z;
                    float n[3], uv[2];
                    for (int k = 0; k < 3; k++)
                        n[k] = w0 * V[0]->normal[k] + w1 * V[1]->normal[k] + w2 * V[2]->normal[k];
                    for (int k = 0; k < 2; k++)
                        uv[k] = w0 * V[0]->uv[k] + w1 * V[1]->uv[k] + w2 * V[2]->uv[k];
                    rn_norm3(n);
                    float lam = fmaxf(0.0f, rn_dot3(n, L)) * 0.8f + 0.2f;
                    float alb[3] = {0.8f, 0.8f, 0.8f};
                    if (tex) {
                        int N = (int)s->tex_size;
                        float us = uv[0] * mat->uv_scale, vs = uv[1] * mat->uv_scale;
                        int tx = ((int)floorf((us - floorf(us)) * N)) % N,
                            ty = ((int)floorf((vs - floorf(vs)) * N)) % N;
                        const uint8_t *t = tex->rgba + ((size_t)ty * N + tx) * 4;
                        for (int k = 0; k < 3; k++) alb[k] = (float)t[k] / 255.0f;
                    }
                    for (int k = 0; k < 3; k++)
                        im->rgb[pi * 3 + k] = (uint8_t)fminf(255.0f, alb[k] * lam * 255.0f);
                }
        }
    }
}

static int save_png(const char *path, const img *im) {
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(p);
    if (setjmp(png_jmpbuf(p))) {
        fclose(f);
        return -1;
    }
    png_init_io(p, f);
    png_set_IHDR(p, info, (png_uint_32)im->w, (png_uint_32)im->h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(p, info);
    for (int y = 0; y < im->h; y++) png_write_row(p, im->rgb + (size_t)y * im->w * 3);
    png_write_end(p, NULL);
    png_destroy_write_struct(&p, &info);
    fclose(f);
    return 0;
}

static void render(const char *dir, const char *name, const rn_scene *s, const view *v,
                   const char *only, int w, int h) {
    img im = {w, h, malloc(sizeof(float) * (size_t)w * h), calloc((size_t)w * h, 3)};
    for (int i = 0; i < w * h; i++) im.z[i] = INFINITY;
    for (int i = 0; i < w * h * 3; i++) im.rgb[i] = 40;
    float L[3] = {-0.4f, 0.5f, 0.75f};
    for (int k = 0; k < 3; k++) L[k] = -L[k] * 0 + L[k];
    rn_norm3(L);
    /* light comes from the viewer's upper left */
    float Lw[3];
    for (int k = 0; k < 3; k++) Lw[k] = -v->f[k] * 0.8f + v->u[k] * 0.5f - v->r[k] * 0.4f;
    rn_norm3(Lw);
    raster(&im, s, v, only, Lw);
    char path[512];
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    if (save_png(path, &im) == 0) printf("wrote %s\n", path);
    free(im.z);
    free(im.rgb);
}

int main(int argc, char **argv) {
    const char *dir = argc > 1 ? argv[1] : ".";
    /* timing of the parts */
    rn_scene s;
    memset(&s, 0, sizeof s);
    s.tex_size = 512;
    rn_sb b = {.s = &s};
    rn_tex_ids t;
    double t0 = now_ms();
    rn_scene_textures(&b, &t);
    double t1 = now_ms();
    rn_scene_street(&b, &t);
    double t2 = now_ms();
    rn_scene_bust(&b, &t);
    double t3 = now_ms();
    printf("textures %.1f ms, street %.1f ms, bust %.1f ms\n", t1 - t0, t2 - t1, t3 - t2);
    rn_scene_free(&s);

    double a = now_ms();
    if (rn_scene_build(NC_SCENE_STREET, &s) != RN_OK) return 1;
    printf("rn_scene_build(street) %.1f ms, %u triangles\n", now_ms() - a, s.index_count / 3);
    view front = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {0, 1.62f, 0}, 0.15f};
    view side = {{0, 0, -1}, {0, 1, 0}, {-1, 0, 0}, {0, 1.62f, 0}, 0.15f};
    const float k = 0.70710678f;
    view tq = {{k, 0, -k}, {0, 1, 0}, {-k, 0, -k}, {0, 1.62f, 0}, 0.15f};
    view body = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0.9f, 0}, 1.0f};
    view top = {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}, {0, 30, 0}, 42.0f};
    view face = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}, {0, 1.61f, 0}, 0.09f};
    render(dir, "head_front", &s, &front, "bust", 600, 600);
    render(dir, "head_face", &s, &face, "bust", 700, 700);
    render(dir, "head_side", &s, &side, "bust", 600, 600);
    render(dir, "head_34", &s, &tq, "bust", 600, 600);
    render(dir, "body_front", &s, &body, "bust", 400, 400);
    render(dir, "street_top", &s, &top, NULL, 1000, 500);
    rn_scene_free(&s);
    return 0;
}
