/* tm_test.c — see tm_test.h. */
#include "tm_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *tm_test_shared_data(void)
{
    static char dir[1024];
    const char *env = getenv("TRACEMOVE_SHARED_DATA");
    snprintf(dir, sizeof dir, "%s", env && *env ? env : "../shared/data");
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) return NULL;
    return dir;
}

int tm_test_require_shared(void)
{
    const char *env = getenv("TRACEMOVE_REQUIRE_SHARED");
    return env && strcmp(env, "1") == 0;
}

const char *tm_test_shared_path(const char *rel)
{
    static char path[2048];
    const char *dir = tm_test_shared_data();
    snprintf(path, sizeof path, "%s/%s", dir ? dir : "../shared/data", rel);
    return path;
}

const char *tm_test_tmpdir(const char *tag)
{
    static char path[1024];
    const char *t = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/tracemove-%s-XXXXXX", t && *t ? t : "/tmp", tag);
    if (!mkdtemp(path)) return NULL;
    return path;
}

uint8_t *tm_test_file_read(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    assert_true(n >= 0);
    uint8_t *b = malloc((size_t)n + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *size = (size_t)n;
    return b;
}

void tm_test_file_write(const char *path, const uint8_t *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(b, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}
