/* test_gpu_shared.c — the C view of what the CPU and the shaders share (shaders/gpu_shared.h)
 * against glslang's own layout, read back from the SPIR-V the build embedded (CPU only).
 *
 * gpu_shared.h's _Static_asserts prove the C structs follow the std140 rules as written there;
 * this checks those rules against the compiler that lays out the shaders: in every module that
 * declares them, the Frame block, the Light and Material structs and the Exposure and EdgeList
 * buffers and the depth-of-field push constants must have exactly the C members, in order, by name,
 * with the SPIR-V type the member list names (float, uint, vec4, uvec4, ivec4, column-major mat4 of
 * stride 16, Light[16], uvec4[NC_EDGE_WINDOWS]), at the C offset, and the arrays' strides must be
 * the C sizeof. A member added, retyped or reordered on one side only (a GLSL-only field in a
 * block, a row_major matrix) fails here.
 */
#include "gpu_shared.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "nc_shaders_all.h"
#include "nc_test.h"

/* ---- the C side, from the same member lists the structs are declared from ---- */

typedef struct member {
    const char *type, *name;
    uint32_t offset, size;
} member;

#define ROW(S, type, name) {#type, #name, (uint32_t)offsetof(S, name), sizeof(((S *)0)->name)},
static const member frame_members[] = {NC_GPU_FRAME_FIELDS(ROW, rn_gpu_frame)};
static const member light_members[] = {NC_GPU_LIGHT_FIELDS(ROW, rn_gpu_light)};
static const member material_members[] = {NC_GPU_MATERIAL_FIELDS(ROW, rn_gpu_material)};
static const member exposure_members[] = {NC_GPU_EXPOSURE_FIELDS(ROW, rn_gpu_exposure)};
static const member edge_list_members[] = {NC_GPU_EDGE_LIST_FIELDS(ROW, rn_gpu_edge_list)};
static const member dof_push_members[] = {NC_GPU_DOF_PUSH_FIELDS(ROW, rn_gpu_dof_push)};
static const member probe_members[] = {NC_GPU_PROBE_FIELDS(ROW, rn_gpu_probes)};
#define COUNT(a) (uint32_t)(sizeof(a) / sizeof(a[0]))

/* ---- a SPIR-V module, just what layout needs ---- */

enum {
    OP_NAME = 5,
    OP_MEMBER_NAME = 6,
    OP_TYPE_INT = 21,
    OP_TYPE_FLOAT = 22,
    OP_TYPE_VECTOR = 23,
    OP_TYPE_MATRIX = 24,
    OP_TYPE_ARRAY = 28,
    OP_TYPE_RUNTIME_ARRAY = 29,
    OP_TYPE_STRUCT = 30,
    OP_CONSTANT = 43,
    OP_DECORATE = 71,
    OP_MEMBER_DECORATE = 72,
};
enum { DEC_ROW_MAJOR = 4, DEC_COL_MAJOR = 5, DEC_ARRAY_STRIDE = 6, DEC_MATRIX_STRIDE = 7 };
enum { DEC_OFFSET = 35 };

typedef struct module {
    const uint32_t *w;
    uint32_t n; /* words */
    const char *label;
} module;

/* The operands of the next instruction with opcode op from word *at on (NULL at the end),
 * their count in *nops; *at moves past it. */
static const uint32_t *next_op(const module *m, uint32_t *at, uint32_t op, uint32_t *nops) {
    while (*at < m->n) {
        uint32_t i = *at, count = m->w[i] >> 16;
        if (count == 0 || i + count > m->n) break;
        *at += count;
        if ((m->w[i] & 0xffffu) == op) {
            *nops = count - 1;
            return m->w + i + 1;
        }
    }
    *at = m->n;
    return NULL;
}
#define EACH_OP(m, op, ops, nops)                                                                  \
    for (uint32_t at_ = 5, nops = 0; at_ < (m)->n;)                                                \
        for (const uint32_t *ops = next_op(m, &at_, op, &nops); ops; ops = NULL)

/* The id OpName gives `name` (a type: Frame, Light, Material), 0 if none. */
static uint32_t id_named(const module *m, const char *name) {
    EACH_OP(m, OP_NAME, ops, n) {
        if (n >= 2 && strcmp((const char *)(ops + 1), name) == 0) return ops[0];
    }
    return 0;
}

/* The OpName of id, "" if none. */
static const char *name_of(const module *m, uint32_t id) {
    EACH_OP(m, OP_NAME, ops, n) {
        if (n >= 2 && ops[0] == id) return (const char *)(ops + 1);
    }
    return "";
}

/* The type or constant instruction defining id: its operands, opcode and operand count. */
static const uint32_t *def_of(const module *m, uint32_t id, uint32_t *op, uint32_t *nops) {
    for (uint32_t i = 5; i < m->n;) {
        uint32_t count = m->w[i] >> 16, o = m->w[i] & 0xffffu;
        if (count == 0 || i + count > m->n) break;
        const uint32_t *ops = m->w + i + 1;
        uint32_t result = o == OP_CONSTANT ? 1 : 0; /* OpConstant: result type, then result */
        if (((o >= OP_TYPE_INT && o <= OP_TYPE_STRUCT) || o == OP_CONSTANT) && count > result + 1 &&
            ops[result] == id) {
            *op = o, *nops = count - 1;
            return ops;
        }
        i += count;
    }
    return NULL;
}

/* The first literal of decoration dec on member k of struct id (0 if it has none), -1 if the
 * member lacks it. */
static int64_t member_dec(const module *m, uint32_t id, uint32_t k, uint32_t dec) {
    EACH_OP(m, OP_MEMBER_DECORATE, ops, n) {
        if (n >= 3 && ops[0] == id && ops[1] == k && ops[2] == dec)
            return n >= 4 ? (int64_t)ops[3] : 0;
    }
    return -1;
}

/* The same for a decoration of id itself. */
static int64_t id_dec(const module *m, uint32_t id, uint32_t dec) {
    EACH_OP(m, OP_DECORATE, ops, n) {
        if (n >= 2 && ops[0] == id && ops[1] == dec) return n >= 3 ? (int64_t)ops[2] : 0;
    }
    return -1;
}

static const char *member_name(const module *m, uint32_t id, uint32_t k) {
    EACH_OP(m, OP_MEMBER_NAME, ops, n) {
        if (n >= 3 && ops[0] == id && ops[1] == k) return (const char *)(ops + 2);
    }
    return "";
}

/* Whether type id is a 32-bit scalar: a float (kind OP_TYPE_FLOAT) or an int (OP_TYPE_INT, of
 * the signedness given). */
static int is_scalar(const module *m, uint32_t id, uint32_t kind, uint32_t is_signed) {
    uint32_t op, n;
    const uint32_t *c = def_of(m, id, &op, &n);
    if (!c || op != kind || c[1] != 32) return 0;
    return kind == OP_TYPE_FLOAT || (n >= 3 && c[2] == is_signed);
}

/* The length of array type id (its constant), 0 if it is not a sized array. */
static uint32_t array_length(const module *m, uint32_t id) {
    uint32_t op = 0, n = 0, cop = 0, cn = 0;
    const uint32_t *t = def_of(m, id, &op, &n);
    const uint32_t *len = t && op == OP_TYPE_ARRAY && n == 3 ? def_of(m, t[2], &cop, &cn) : NULL;
    return len && cop == OP_CONSTANT && cn >= 3 ? len[2] : 0;
}

/* Whether type id is a 4-vector of 32-bit floats (kind OP_TYPE_FLOAT) or ints (OP_TYPE_INT, of
 * the signedness given). */
static int is_vec4(const module *m, uint32_t id, uint32_t kind, uint32_t is_signed) {
    uint32_t op, n;
    const uint32_t *v = def_of(m, id, &op, &n);
    if (!v || op != OP_TYPE_VECTOR || n != 3 || v[2] != 4) return 0;
    return is_scalar(m, v[1], kind, is_signed);
}

/* Mismatches found (printed unless quiet): the checker's result; and the structs checked. */
static uint32_t mismatches, n_frame, n_light, n_material, n_exposure, n_edge_list, n_dof_push,
    n_probes;
static int quiet;
#define MISMATCH(...)                                                                              \
    do {                                                                                           \
        mismatches++;                                                                              \
        if (!quiet) fprintf(stderr, __VA_ARGS__), fputc('\n', stderr);                             \
    } while (0)

static void check_struct(const module *m, uint32_t id, const char *sname, const member *want,
                         uint32_t count);

/* Member k of struct id, of type type_id, against the C member w. */
static void check_member(const module *m, uint32_t id, uint32_t type_id, uint32_t k,
                         const char *sname, const member *w) {
    const char *name = member_name(m, id, k);
    if (strcmp(name, w->name) != 0)
        MISMATCH("%s: %s member %u is '%s', C has '%s'", m->label, sname, k, name, w->name);
    int64_t off = member_dec(m, id, k, DEC_OFFSET);
    if (off != w->offset)
        MISMATCH("%s: %s.%s at offset %lld, C at %u", m->label, sname, w->name, (long long)off,
                 w->offset);
    uint32_t op = 0, n = 0;
    const uint32_t *t = def_of(m, type_id, &op, &n);
    int type_ok = 0;
    if (!t) {
    } else if (strcmp(w->type, "float") == 0) {
        type_ok = is_scalar(m, type_id, OP_TYPE_FLOAT, 0);
    } else if (strcmp(w->type, "uint") == 0) {
        type_ok = is_scalar(m, type_id, OP_TYPE_INT, 0);
    } else if (strcmp(w->type, "vec4") == 0) {
        type_ok = is_vec4(m, type_id, OP_TYPE_FLOAT, 0);
    } else if (strcmp(w->type, "uvec4") == 0) {
        type_ok = is_vec4(m, type_id, OP_TYPE_INT, 0);
    } else if (strcmp(w->type, "ivec4") == 0) {
        type_ok = is_vec4(m, type_id, OP_TYPE_INT, 1);
    } else if (strcmp(w->type, "mat4") == 0) {
        /* column-major, one vec4 column every 16 bytes: what C's column-major float[16] holds */
        type_ok = op == OP_TYPE_MATRIX && n == 3 && t[2] == 4 &&
                  is_vec4(m, t[1], OP_TYPE_FLOAT, 0) && member_dec(m, id, k, DEC_COL_MAJOR) >= 0 &&
                  member_dec(m, id, k, DEC_ROW_MAJOR) < 0 &&
                  member_dec(m, id, k, DEC_MATRIX_STRIDE) == 16;
    } else if (strcmp(w->type, "light_array") == 0) {
        /* the element type itself: glslang also makes an undecorated copy of a struct (named
         * alike) for locals such as `Light L = frame.lights[i]` */
        uint32_t light = op == OP_TYPE_ARRAY && n == 3 ? t[1] : 0;
        type_ok = array_length(m, type_id) == NC_GPU_MAX_LIGHTS &&
                  strcmp(name_of(m, light), "Light") == 0 &&
                  id_dec(m, type_id, DEC_ARRAY_STRIDE) == (int64_t)sizeof(rn_gpu_light) &&
                  NC_GPU_MAX_LIGHTS * sizeof(rn_gpu_light) == w->size;
        if (type_ok) check_struct(m, light, "Light", light_members, COUNT(light_members));
        n_light += type_ok;
    } else if (strcmp(w->type, "probe_vec4s") == 0 || strcmp(w->type, "probe_sh") == 0) {
        uint32_t len = NC_GPU_MAX_PROBES * (strcmp(w->type, "probe_sh") == 0 ? 9 : 1);
        type_ok = array_length(m, type_id) == len && is_vec4(m, t[1], OP_TYPE_FLOAT, 0) &&
                  id_dec(m, type_id, DEC_ARRAY_STRIDE) == 16 && len * 16 == w->size;
    } else if (strcmp(w->type, "edge_dispatches") == 0) {
        type_ok = array_length(m, type_id) == NC_EDGE_WINDOWS && is_vec4(m, t[1], OP_TYPE_INT, 0) &&
                  id_dec(m, type_id, DEC_ARRAY_STRIDE) == 16 && NC_EDGE_WINDOWS * 16 == w->size;
    }
    if (!type_ok)
        MISMATCH("%s: %s.%s is not the %s (%u bytes) C declares", m->label, sname, w->name, w->type,
                 w->size);
}

/* Struct id of module m against the C members; GLSL may end it with one runtime array more (the
 * edge list's pixels[]), which C does not declare. */
static void check_struct(const module *m, uint32_t id, const char *sname, const member *want,
                         uint32_t count) {
    uint32_t op = 0, n = 0, top = 0, tn = 0;
    const uint32_t *s = def_of(m, id, &op, &n);
    if (!s || op != OP_TYPE_STRUCT) {
        MISMATCH("%s: %s is not a struct", m->label, sname);
        return;
    }
    uint32_t members = n - 1;
    if (members == count + 1 && def_of(m, s[members], &top, &tn) && top == OP_TYPE_RUNTIME_ARRAY)
        members--;
    if (members != count)
        MISMATCH("%s: %s has %u members, C has %u", m->label, sname, members, count);
    for (uint32_t k = 0; k < count && k + 1 < n; k++)
        check_member(m, id, s[k + 1], k, sname, &want[k]);
}

static void check_module(const module *m) {
    uint32_t frame = id_named(m, "Frame"), materials = id_named(m, "Materials");
    uint32_t exposure = id_named(m, "Exposure"), edge_list = id_named(m, "EdgeList");
    uint32_t probes = id_named(m, "Probes");
    if (probes) {
        n_probes++;
        check_struct(m, probes, "Probes", probe_members, COUNT(probe_members));
    }
    if (exposure) {
        n_exposure++;
        check_struct(m, exposure, "Exposure", exposure_members, COUNT(exposure_members));
    }
    if (edge_list) {
        n_edge_list++;
        check_struct(m, edge_list, "EdgeList", edge_list_members, COUNT(edge_list_members));
    }
    /* every shader's push block is "Push"; the depth-of-field ones start with size */
    uint32_t push = id_named(m, "Push");
    if (push && strcmp(member_name(m, push, 0), "size") == 0) {
        n_dof_push++;
        check_struct(m, push, "Push (depth of field)", dof_push_members, COUNT(dof_push_members));
    }
    if (frame) {
        n_frame++;
        check_struct(m, frame, "Frame", frame_members, COUNT(frame_members));
    }
    if (materials) {
        /* the block { Material materials[]; }: a runtime array of Material, one C record apart */
        uint32_t op = 0, n = 0, aop = 0, an = 0;
        const uint32_t *b = def_of(m, materials, &op, &n);
        const uint32_t *arr =
            b && op == OP_TYPE_STRUCT && n == 2 ? def_of(m, b[1], &aop, &an) : NULL;
        if (!arr || aop != OP_TYPE_RUNTIME_ARRAY || an != 2 ||
            strcmp(name_of(m, arr[1]), "Material") != 0) {
            MISMATCH("%s: Materials is not { Material materials[]; }", m->label);
            return;
        }
        n_material++;
        check_struct(m, arr[1], "Material", material_members, COUNT(material_members));
        int64_t stride = id_dec(m, b[1], DEC_ARRAY_STRIDE);
        if (stride != (int64_t)sizeof(rn_gpu_material))
            MISMATCH("%s: materials[] stride %lld, C rn_gpu_material %zu", m->label,
                     (long long)stride, sizeof(rn_gpu_material));
    }
}

static void test_every_module(void) {
    mismatches = 0;
    for (size_t i = 0; i < nc_shader_count; i++) {
        char label[48];
        snprintf(label, sizeof label, "shader module %zu", i);
        module m = {nc_shader_table[i].code, (uint32_t)(nc_shader_table[i].size / 4), label};
        NC_REQUIRE(m.n > 5 && m.w[0] == 0x07230203u);
        check_module(&m);
    }
    printf("of %zu modules, checked Frame in %u (Light in %u), Material in %u, Exposure in %u, "
           "EdgeList in %u, the DoF Push in %u, Probes in %u: %u mismatches\n",
           nc_shader_count, n_frame, n_light, n_material, n_exposure, n_edge_list, n_dof_push,
           n_probes, mismatches);
    NC_CHECK(mismatches == 0);
    /* not vacuous: the names are there to find (glslang keeps OpName unless told to strip) */
    NC_CHECK(n_frame >= 10);
    NC_CHECK(n_light == n_frame);
    NC_CHECK(n_material >= 3);
    NC_CHECK(n_exposure >= 2);  /* exposure.comp, tonemap.frag */
    NC_CHECK(n_edge_list >= 2); /* edge_list.comp, lighting_edges.comp */
    NC_CHECK(n_dof_push >= 6);  /* prepare, classify, coc view, resolve, scatter (and naive) */
    NC_CHECK(n_probes >= 4);    /* the four lighting variants */
}

/* The checker itself: a module whose Frame differs from C (hand-made: a block of one vec4 at
 * offset 16) must be reported, so a parser that finds nothing cannot pass the test above. */
static void test_checker_sees_a_mismatch(void) {
    /* ids: 1 float, 2 vec4, 3 struct Frame { vec4 cam_pos; } */
    static const uint32_t words[] = {
        0x07230203u,
        0x00010000u,
        0,
        4,
        0,
        (4u << 16) | OP_NAME,
        3,
        0x6d617246u /* "Fram" */,
        0x00000065u /* "e" */,
        (4u << 16) | OP_MEMBER_NAME,
        3,
        0,
        0x00736f70u /* "pos" */,
        (5u << 16) | OP_MEMBER_DECORATE,
        3,
        0,
        DEC_OFFSET,
        16,
        (3u << 16) | OP_TYPE_FLOAT,
        1,
        32,
        (4u << 16) | OP_TYPE_VECTOR,
        2,
        1,
        4,
        (3u << 16) | OP_TYPE_STRUCT,
        3,
        2,
    };
    module m = {words, COUNT(words), "hand-made module"};
    NC_REQUIRE(id_named(&m, "Frame") == 3);
    NC_CHECK(strcmp(member_name(&m, 3, 0), "pos") == 0);
    NC_CHECK(member_dec(&m, 3, 0, DEC_OFFSET) == 16);
    NC_CHECK(is_vec4(&m, 2, OP_TYPE_FLOAT, 0));
    mismatches = 0, quiet = 1;
    check_struct(&m, 3, "Frame", frame_members, COUNT(frame_members));
    quiet = 0;
    /* against Frame's first member (view, a mat4 at 0): the count, name, offset and type */
    NC_CHECKF(mismatches == 4, "%u mismatches", mismatches);
}

int main(void) {
    NC_RUN(test_every_module);
    NC_RUN(test_checker_sees_a_mismatch);
    return nc_test_finish();
}
