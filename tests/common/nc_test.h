/* nc_test.h — the tiny assert harness every C test uses.
 *   NC_CHECK(cond)            record a failure (with file:line and the expression), go on
 *   NC_CHECKF(cond, fmt, ...) same with a message
 *   NC_REQUIRE(cond)          record and return from the current test function
 *   NC_RUN(fn)                run `static void fn(void)` and report
 *   return nc_test_finish();  prints "N passed, N failed" and returns the exit code
 * Render tests return NC_SKIP (77) only when no Vulkan device exists at all. */
#ifndef NC_TEST_H
#define NC_TEST_H

#include <stdio.h>
#include <stdlib.h>

#define NC_SKIP 77

static int nc_test_failures_ = 0, nc_test_passed_ = 0, nc_test_failed_ = 0, nc_test_cur_fail_ = 0;

#define NC_CHECK(cond)                                                                             \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
            nc_test_failures_++;                                                                   \
            nc_test_cur_fail_++;                                                                   \
        }                                                                                          \
    } while (0)

#define NC_CHECKF(cond, ...)                                                                       \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
            nc_test_failures_++;                                                                   \
            nc_test_cur_fail_++;                                                                   \
        }                                                                                          \
    } while (0)

#define NC_REQUIRE(cond)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: requirement failed: %s\n", __FILE__, __LINE__, #cond);         \
            nc_test_failures_++;                                                                   \
            nc_test_cur_fail_++;                                                                   \
            return;                                                                                \
        }                                                                                          \
    } while (0)

#define NC_RUN(fn)                                                                                 \
    do {                                                                                           \
        nc_test_cur_fail_ = 0;                                                                     \
        fn();                                                                                      \
        if (nc_test_cur_fail_) {                                                                   \
            nc_test_failed_++;                                                                     \
            fprintf(stderr, "FAIL %s\n", #fn);                                                     \
        } else {                                                                                   \
            nc_test_passed_++;                                                                     \
            fprintf(stderr, "ok   %s\n", #fn);                                                     \
        }                                                                                          \
    } while (0)

static inline int nc_test_finish(void) {
    printf("%d passed, %d failed\n", nc_test_passed_, nc_test_failed_);
    return nc_test_failed_ ? 1 : 0;
}

#endif
