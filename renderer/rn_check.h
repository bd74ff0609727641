/* rn_check.h — SQLite-style defensive checks for invariants that are ours (a graph handle that
 * must resolve, a slot the binder must have filled), not for anything a request or a driver can
 * cause (those are rn_status values). Use them as conditions that take the safe branch:
 *
 *     if (NEVER(t == UINT32_MAX)) return NULL;     // "never true"
 *     if (!ALWAYS(img != NULL)) return RN_ERR_INTERNAL;
 *
 * In debug builds (no NDEBUG: the Debug and ASan/UBSan configurations the unit tests run under)
 * a broken check aborts with the expression and file:line, so the bug is found where it is. In
 * release builds it is logged to stderr, counted (rn_check_failures) and the code goes on with
 * the safe branch, so one bad frame answers RN_ERR_INTERNAL instead of taking the server down. */
#ifndef RN_CHECK_H
#define RN_CHECK_H

#if !defined(NDEBUG) && !defined(RN_CHECK_ABORT)
#define RN_CHECK_ABORT 1
#endif

/* Reports a failed check (aborts when RN_CHECK_ABORT is defined where rn_status.c is built). */
void rn_check_failed(const char *expr, const char *file, int line);
/* Failed checks so far in this process (release builds go on after one). */
unsigned rn_check_failures(void);

#define ALWAYS(x) ((x) ? 1 : (rn_check_failed(#x, __FILE__, __LINE__), 0))
#define NEVER(x) ((x) ? (rn_check_failed(#x, __FILE__, __LINE__), 1) : 0)

#endif
