/* replay_main.c — runs a libFuzzer target without libFuzzer (style.md §18,
 * like stb's fuzz main): every file named on the command line, and every
 * regular file inside each directory named (recursively), is read and
 * passed once to LLVMFuzzerTestOneInput.  Used by every tests/fuzz/fuzz_*.c
 * in the plain gcc build; a clang -fsanitize=fuzzer build links libFuzzer's
 * own main instead and leaves this file out.
 *
 * Exit status 0 when all inputs ran (a crash ends the program, which is the
 * point); 1 when an argument could not be read.  POSIX (dirent). */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define REPLAY_MAX_INPUT (64u << 20) /* larger inputs are not fuzz cases */
#define REPLAY_MAX_DEPTH 16

static int replay_file(const char *path, long *count)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "replay: cannot open %s\n", path);
        return -1;
    }
    size_t cap = 4096, n = 0;
    uint8_t *buf = malloc(cap);
    while (buf) {
        if (n == cap) {
            if (cap >= REPLAY_MAX_INPUT) break;
            uint8_t *nb = realloc(buf, cap * 2);
            if (!nb) { free(buf); buf = NULL; break; }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    fclose(f);
    if (!buf) {
        fprintf(stderr, "replay: out of memory reading %s\n", path);
        return -1;
    }
    /* Shrink to the exact size so AddressSanitizer sees any overread. */
    uint8_t *exact = malloc(n ? n : 1);
    if (exact) memcpy(exact, buf, n);
    free(buf);
    if (!exact) return -1;
    LLVMFuzzerTestOneInput(exact, n);
    free(exact);
    (*count)++;
    return 0;
}

static int replay_path(const char *path, int depth, long *count)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        fprintf(stderr, "replay: no such file or directory: %s\n", path);
        return -1;
    }
    if (!S_ISDIR(st.st_mode)) return replay_file(path, count);
    if (depth >= REPLAY_MAX_DEPTH) return 0;
    DIR *d = opendir(path);
    if (!d) {
        fprintf(stderr, "replay: cannot list %s\n", path);
        return -1;
    }
    int rc = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char child[4096];
        int w = snprintf(child, sizeof child, "%s/%s", path, e->d_name);
        if (w < 0 || (size_t)w >= sizeof child) continue;
        if (replay_path(child, depth + 1, count)) rc = -1;
    }
    closedir(d);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s FILE_OR_DIR...\n", argv[0]);
        return 1;
    }
    long count = 0;
    int rc = 0;
    for (int i = 1; i < argc; i++)
        if (replay_path(argv[i], 0, &count)) rc = 1;
    printf("replay: %ld inputs ran\n", count);
    return rc;
}
