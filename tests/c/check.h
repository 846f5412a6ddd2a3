/* Shared helpers of the C link tests (test_api.c, test_solve.c): a CHECK
 * macro counting checks and failures, EXPECT_ERR for an exact status and
 * message, and sentinel-filled outputs to prove they stay untouched. */
#ifndef DSM_TEST_CHECK_H
#define DSM_TEST_CHECK_H

#include <dsm.h>
#include <stdio.h>
#include <string.h>

static int failures = 0;
static int checks = 0;

#define CHECK(cond, ...)                                                  \
    do {                                                                  \
        checks++;                                                         \
        if (!(cond)) {                                                    \
            failures++;                                                   \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);          \
            fprintf(stderr, __VA_ARGS__);                                 \
            fprintf(stderr, "\n");                                        \
        }                                                                 \
    } while (0)

static char msgbuf[1024];
static inline const char *last_msg(void) {
    dsm_last_error_message(msgbuf, sizeof msgbuf);
    return msgbuf;
}

#define EXPECT_ERR(call, status, message)                                             \
    do {                                                                              \
        int32_t st_ = (call);                                                         \
        const char *m_ = last_msg();                                                  \
        CHECK(st_ == (status), "%s: status %d (%s), expected %d; message: %s", #call, \
              st_, dsm_status_name(st_), (status), m_);                               \
        CHECK(strcmp(m_, (message)) == 0, "%s: message \"%s\", expected \"%s\"", #call, \
              m_, (message));                                                         \
    } while (0)

#define SENTINEL (-12345.678)
static inline void fill(double *a, size_t n) { for (size_t i = 0; i < n; i++) a[i] = SENTINEL; }
static inline int untouched(const double *a, size_t n) {
    for (size_t i = 0; i < n; i++) if (a[i] != SENTINEL) return 0;
    return 1;
}

#endif
