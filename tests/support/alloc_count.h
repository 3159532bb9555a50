/* alloc_count.h — counts heap allocations, so a test can prove a code path
 * allocates nothing (design §3: no heap allocation after start-up).
 *
 * alloc_count.c defines malloc, calloc, realloc and free for the whole test
 * program (and for every library it loads: libevdev's calloc lands here
 * too), forwarding to glibc's __libc_* allocator.  Counting happens only
 * between alloc_count_arm() and alloc_count_disarm():
 *
 *     alloc_count_arm();
 *     ... code under test ...
 *     alloc_count_disarm();
 *     assert_int_equal(alloc_count_get(), 0);
 *
 * Limits: single-threaded counting; posix_memalign/aligned_alloc/strdup
 * inside glibc are not seen (glibc calls its own allocator internally).
 * Under AddressSanitizer (a libFuzzer build) the override is compiled out,
 * because ASan must own malloc; alloc_count_available() then returns 0 and
 * tests should skip.  Depends on glibc. */
#ifndef TM_ALLOC_COUNT_H
#define TM_ALLOC_COUNT_H

#include <stddef.h>

/* 1 when allocations are really counted in this build. */
int alloc_count_available(void);
/* Starts counting from zero. */
void alloc_count_arm(void);
/* Stops counting; the count stays readable. */
void alloc_count_disarm(void);
/* malloc + calloc + realloc calls seen while armed. */
long alloc_count_get(void);
/* Bytes requested while armed. */
size_t alloc_count_bytes(void);

#endif
