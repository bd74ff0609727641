/* rn_test_passes.h — the test build's pass list lines (renderer/passes/rn_passes.c includes this
 * when RN_TEST_PASSES is defined): one line per test pass. */
extern const rn_pass_desc rn_pass_probe;
#define RN_TEST_PASSES &rn_pass_probe,
