/* alloc_count.c — see alloc_count.h.  Overrides the allocator entry points
 * by defining them in the program: the dynamic linker binds every library's
 * malloc to the program's own definition first. */
#include "alloc_count.h"

#if defined(__has_feature)
#  if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#    define TM_ALLOC_NO_OVERRIDE 1
#  endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#  define TM_ALLOC_NO_OVERRIDE 1
#endif

static int g_armed;
static long g_count;
static size_t g_bytes;

#ifndef TM_ALLOC_NO_OVERRIDE

/* glibc's real allocator, exported under these names for exactly this use */
extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_realloc(void *p, size_t size);
extern void __libc_free(void *p);

void *malloc(size_t size)
{
    if (g_armed) { g_count++; g_bytes += size; }
    return __libc_malloc(size);
}

void *calloc(size_t n, size_t size)
{
    if (g_armed) { g_count++; g_bytes += n * size; }
    return __libc_calloc(n, size);
}

void *realloc(void *p, size_t size)
{
    if (g_armed) { g_count++; g_bytes += size; }
    return __libc_realloc(p, size);
}

void free(void *p)
{
    __libc_free(p);
}

int alloc_count_available(void) { return 1; }
#else
int alloc_count_available(void) { return 0; }
#endif

void alloc_count_arm(void)
{
    g_count = 0;
    g_bytes = 0;
    g_armed = 1;
}

void alloc_count_disarm(void)
{
    g_armed = 0;
}

long alloc_count_get(void)
{
    return g_count;
}

size_t alloc_count_bytes(void)
{
    return g_bytes;
}
