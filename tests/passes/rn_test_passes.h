/* rn_test_passes.h — the test build's pass list (renderer/passes/rn_passes.c includes this when
 * RN_WITH_TEST_PASSES is defined): one X(name) line per test pass, as in RN_PASSES. */
#define RN_TEST_PASSES(X) X(probe) /* tests/passes/pass_probe.c */
