/* tm_test.h — helpers every test program may use.
 *
 * Shared data: tests that need ../shared/data call TM_NEED_SHARED_DATA()
 * at the top of a cmocka test.  When the folder is absent the test is
 * skipped with a message — unless TRACEMOVE_REQUIRE_SHARED=1 (set by
 * .ci/run), which turns the absence into a failure. */
#ifndef TM_TEST_H
#define TM_TEST_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

/* The shared data folder (TRACEMOVE_SHARED_DATA or ../shared/data), or
 * NULL when it does not exist. */
const char *tm_test_shared_data(void);
/* 1 when TRACEMOVE_REQUIRE_SHARED=1. */
int tm_test_require_shared(void);
/* Joins the shared folder and a relative path into a static buffer. */
const char *tm_test_shared_path(const char *rel);

#define TM_NEED_SHARED_DATA()                                                \
    do {                                                                     \
        if (!tm_test_shared_data()) {                                        \
            if (tm_test_require_shared())                                    \
                fail_msg("../shared/data is missing and "                    \
                         "TRACEMOVE_REQUIRE_SHARED=1");                      \
            print_message("skipped: ../shared/data is not here\n");         \
            skip();                                                          \
        }                                                                    \
    } while (0)

/* A fresh empty folder under $TMPDIR for one test; returns its path. */
const char *tm_test_tmpdir(const char *tag);

/* A whole file in a malloc'd buffer (the caller frees it), *size its
 * length; the test fails when it cannot be read. */
uint8_t *tm_test_file_read(const char *path, size_t *size);
/* Writes n bytes of b as the file path; the test fails when it cannot. */
void tm_test_file_write(const char *path, const uint8_t *b, size_t n);

#endif
