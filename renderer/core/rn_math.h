/* rn_math.h — the little vector and matrix maths the renderer needs on the CPU (camera, shadow
 * frusta). Matrices are column-major like GLSL: m[col*4 + row]. Header-only, no state. */
#ifndef RN_MATH_H
#define RN_MATH_H

#include <math.h>
#include <string.h>

typedef struct rn_vec3 {
    float x, y, z;
} rn_vec3;

typedef struct rn_mat4 {
    float m[16];
} rn_mat4;

static inline rn_vec3 rn_v3(float x, float y, float z) { return (rn_vec3){x, y, z}; }
static inline rn_vec3 rn_v3_add(rn_vec3 a, rn_vec3 b) {
    return rn_v3(a.x + b.x, a.y + b.y, a.z + b.z);
}
static inline rn_vec3 rn_v3_sub(rn_vec3 a, rn_vec3 b) {
    return rn_v3(a.x - b.x, a.y - b.y, a.z - b.z);
}
static inline rn_vec3 rn_v3_scale(rn_vec3 a, float s) { return rn_v3(a.x * s, a.y * s, a.z * s); }
static inline float rn_v3_dot(rn_vec3 a, rn_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline rn_vec3 rn_v3_cross(rn_vec3 a, rn_vec3 b) {
    return rn_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float rn_v3_len(rn_vec3 a) { return sqrtf(rn_v3_dot(a, a)); }
static inline rn_vec3 rn_v3_norm(rn_vec3 a) {
    float l = rn_v3_len(a);
    return l > 0.f ? rn_v3_scale(a, 1.f / l) : rn_v3(0, 0, 0);
}

static inline rn_mat4 rn_m4_identity(void) {
    rn_mat4 r;
    memset(&r, 0, sizeof r);
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1.f;
    return r;
}

static inline rn_mat4 rn_m4_mul(rn_mat4 a, rn_mat4 b) {
    rn_mat4 r;
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            float s = 0.f;
            for (int k = 0; k < 4; k++) s += a.m[k * 4 + row] * b.m[c * 4 + k];
            r.m[c * 4 + row] = s;
        }
    return r;
}

/* Right-handed view matrix: camera looks down -Z in view space. */
static inline rn_mat4 rn_m4_look_at(rn_vec3 eye, rn_vec3 target, rn_vec3 up) {
    rn_vec3 f = rn_v3_norm(rn_v3_sub(target, eye));
    rn_vec3 s = rn_v3_norm(rn_v3_cross(f, up));
    if (rn_v3_len(s) < 1e-6f) s = rn_v3_norm(rn_v3_cross(f, rn_v3(0, 0, 1)));
    rn_vec3 u = rn_v3_cross(s, f);
    rn_mat4 r = rn_m4_identity();
    r.m[0] = s.x, r.m[4] = s.y, r.m[8] = s.z;
    r.m[1] = u.x, r.m[5] = u.y, r.m[9] = u.z;
    r.m[2] = -f.x, r.m[6] = -f.y, r.m[10] = -f.z;
    r.m[12] = -rn_v3_dot(s, eye);
    r.m[13] = -rn_v3_dot(u, eye);
    r.m[14] = rn_v3_dot(f, eye);
    return r;
}

/* Vulkan clip space (y down, depth 0..1), reverse Z with an infinite far plane:
 * depth = near / z_view_distance, 1 at the near plane, 0 at infinity. */
static inline rn_mat4 rn_m4_perspective_rz(float fov_y_rad, float aspect, float near) {
    float f = 1.f / tanf(fov_y_rad * 0.5f);
    rn_mat4 r;
    memset(&r, 0, sizeof r);
    r.m[0] = f / aspect;
    r.m[5] = -f;
    r.m[11] = -1.f;
    r.m[14] = near;
    return r;
}

/* Standard (forward Z, finite) perspective for shadow maps: depth 0 near .. 1 far. */
static inline rn_mat4 rn_m4_perspective(float fov_y_rad, float aspect, float near, float far) {
    float f = 1.f / tanf(fov_y_rad * 0.5f);
    rn_mat4 r;
    memset(&r, 0, sizeof r);
    r.m[0] = f / aspect;
    r.m[5] = -f;
    r.m[10] = far / (near - far);
    r.m[11] = -1.f;
    r.m[14] = near * far / (near - far);
    return r;
}

static inline rn_mat4 rn_m4_transpose(rn_mat4 a) {
    rn_mat4 r;
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) r.m[c * 4 + row] = a.m[row * 4 + c];
    return r;
}

/* General 4x4 inverse (cofactors); returns identity for a singular matrix. */
static inline rn_mat4 rn_m4_inverse(rn_mat4 a) {
    const float *m = a.m;
    float inv[16];
    inv[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] +
             m[9] * m[7] * m[14] + m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
    inv[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] -
             m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
    inv[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] +
             m[8] * m[7] * m[13] + m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
    inv[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] -
              m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
    inv[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] -
             m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
    inv[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] +
             m[8] * m[3] * m[14] + m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
    inv[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] -
             m[8] * m[3] * m[13] - m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
    inv[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] +
              m[8] * m[2] * m[13] + m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
    inv[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] + m[5] * m[3] * m[14] +
             m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
    inv[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] -
             m[4] * m[3] * m[14] - m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
    inv[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] +
              m[4] * m[3] * m[13] + m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
    inv[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] -
              m[4] * m[2] * m[13] - m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
    inv[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] -
             m[5] * m[3] * m[10] - m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
    inv[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] + m[4] * m[3] * m[10] +
             m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
    inv[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] - m[4] * m[3] * m[9] -
              m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
    inv[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] + m[4] * m[2] * m[9] +
              m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
    float det = m[0] * inv[0] + m[1] * inv[4] + m[2] * inv[8] + m[3] * inv[12];
    if (fabsf(det) < 1e-30f) return rn_m4_identity();
    rn_mat4 r;
    for (int i = 0; i < 16; i++) r.m[i] = inv[i] / det;
    return r;
}

static inline void rn_m4_mul_point(const rn_mat4 *a, rn_vec3 p, float out[4]) {
    for (int row = 0; row < 4; row++)
        out[row] = a->m[row] * p.x + a->m[4 + row] * p.y + a->m[8 + row] * p.z + a->m[12 + row];
}

#endif
