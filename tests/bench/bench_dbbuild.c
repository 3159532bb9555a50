/* bench_dbbuild.c — database build at scale: build time,
 * peak memory (ru_maxrss of the tracemove-db process) and file size for
 * databases of about 3,000, 30,000 and 100,000 figures, rendered as
 * mannequins from the CMU clips of Debian's assimp-testmodels (so it runs
 * on a fresh machine), plus a 2-shard build merged back (and compared with
 * the direct build byte for byte).
 *
 *   bench_dbbuild [small]     small: only the 3,000-figure row (quick look)
 *
 * The tool is found next to this program's folder ($(BUILD)/tracemove-db
 * for $(BUILD)/bench/bench_dbbuild) or at $TRACEMOVE_DB.  Output files go
 * to $TMPDIR and are removed.  Skips (exit 0) without the BVH files. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define BVH_DIR "/usr/share/assimp/models/BVH"

static char g_tool[4096];

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Runs argv; wall seconds and the child's peak RSS (KiB).  0 ok. */
static int run(char *const *argv, double *secs, long *maxrss_kb)
{
    double t0 = now_s();
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        execv(argv[0], argv);
        _exit(127);
    }
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid) return -1;
    *secs = now_s() - t0;
    *maxrss_kb = ru.ru_maxrss;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

static long long file_size(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long long)st.st_size : -1;
}

static int files_equal(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int eq = fa && fb;
    while (eq) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb) eq = 0;
        if (ca == EOF || cb == EOF) break;
    }
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return eq;
}

/* Image count from `tracemove-db verify` output. */
static long images_of(const char *db)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "'%s' verify '%s'", g_tool, db);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    char line[1024];
    long n = -1;
    if (fgets(line, sizeof line, p)) {
        const char *s = strstr(line, "ok (");
        if (s) n = strtol(s + 4, NULL, 10);
    }
    pclose(p);
    return n;
}

typedef struct {
    const char *name;
    const char *fps, *views, *mviews;   /* mviews NULL: every clip view */
} scale_t;

static int bench_scale(const scale_t *sc, const char *out, const char *extra, double *secs, long *rss)
{
    char *argv[40];
    int n = 0;
    argv[n++] = g_tool;
    argv[n++] = "build";
    argv[n++] = "-q";
    argv[n++] = "-o";
    argv[n++] = (char *)out;
    argv[n++] = "--bvh";
    argv[n++] = BVH_DIR "/01_03.bvh:walk";
    argv[n++] = "--bvh";
    argv[n++] = BVH_DIR "/01_01.bvh:jump";
    argv[n++] = "--fps";
    argv[n++] = (char *)sc->fps;
    argv[n++] = "--views";
    argv[n++] = (char *)sc->views;
    argv[n++] = "--mannequins";
    argv[n++] = "--mannequin-step";
    argv[n++] = "1";
    argv[n++] = "--mannequin-thin";
    argv[n++] = "0";
    argv[n++] = "--mirror";
    if (sc->mviews) {
        argv[n++] = "--mannequin-views";
        argv[n++] = (char *)sc->mviews;
    }
    if (extra) {
        argv[n++] = "--shard";
        argv[n++] = (char *)extra;
    }
    argv[n] = NULL;
    return run(argv, secs, rss);
}

int main(int argc, char **argv)
{
    const char *env = getenv("TRACEMOVE_DB");
    if (env) snprintf(g_tool, sizeof g_tool, "%s", env);
    else {
        snprintf(g_tool, sizeof g_tool, "%s", argv[0]);
        char *s = strrchr(g_tool, '/');
        if (s) *s = 0; else snprintf(g_tool, sizeof g_tool, ".");
        s = strrchr(g_tool, '/');
        if (s) s[1] = 0; else snprintf(g_tool, sizeof g_tool, "./");
        strncat(g_tool, "tracemove-db", sizeof g_tool - strlen(g_tool) - 1);
        if (!strstr(argv[0], "/")) snprintf(g_tool, sizeof g_tool, "../tracemove-db");
    }
    if (access(g_tool, X_OK) != 0) {
        fprintf(stderr, "bench_dbbuild: %s is not built (make %s).\n", g_tool, g_tool);
        return 1;
    }
    if (access(BVH_DIR "/01_03.bvh", R_OK) != 0 || access(BVH_DIR "/01_01.bvh", R_OK) != 0) {
        printf("bench_dbbuild: skipped, %s is not installed (Debian package assimp-testmodels).\n", BVH_DIR);
        return 0;
    }
    int small = argc > 1 && !strcmp(argv[1], "small");
    const char *tmp = getenv("TMPDIR");
    if (!tmp || !*tmp) tmp = "/tmp";
    char out[4096], s1[4096], s2[4096], merged[4096];
    snprintf(out, sizeof out, "%s/bench-dbbuild-%d.tmdb", tmp, (int)getpid());
    snprintf(s1, sizeof s1, "%s/bench-dbbuild-%d-s1.tmdb", tmp, (int)getpid());
    snprintf(s2, sizeof s2, "%s/bench-dbbuild-%d-s2.tmdb", tmp, (int)getpid());
    snprintf(merged, sizeof merged, "%s/bench-dbbuild-%d-m.tmdb", tmp, (int)getpid());
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    /* CMU 01_03 (37.6 s) + 01_01 (22.9 s), every frame, mirrored:
     * frames × mannequin views × 2 figures */
    static const scale_t scales[] = {
        { "~3,000", "12", "8", "90,270" },      /* 726 frames × 2 views × 2  */
        { "~30,000", "16", "16", NULL },        /* 968 frames × 16 views × 2 */
        { "~100,000", "52", "16", NULL },       /* 3146 frames × 16 × 2      */
    };
    printf("database build, mannequins from assimp-testmodels CMU 01_01 + 01_03, %ld CPUs, default workers\n", cpus);
    printf("%-10s %9s %9s %10s %11s %12s %9s\n", "scale", "figures", "time s", "fig/s", "peak MiB", "file MiB", "B/figure");
    int rc = 0;
    for (size_t i = 0; i < sizeof scales / sizeof scales[0] && !rc; i++) {
        if (small && i > 0) break;
        double secs;
        long rss;
        if (bench_scale(&scales[i], out, NULL, &secs, &rss)) {
            fprintf(stderr, "bench_dbbuild: the %s build failed.\n", scales[i].name);
            rc = 1;
            break;
        }
        long n = images_of(out);
        long long size = file_size(out);
        printf("%-10s %9ld %9.1f %10.0f %11.1f %12.1f %9.0f\n", scales[i].name, n, secs, n / secs, rss / 1024.0,
               size / 1048576.0, n > 0 ? (double)size / n : 0.0);
        fflush(stdout);
        if (i == 0) {
            /* two shards merged back: the same bytes as the direct build */
            double t1, t2, t3;
            long r1, r2, r3;
            char *margv[] = { g_tool, "merge", "-q", "-o", merged, s1, s2, NULL };
            if (bench_scale(&scales[i], s1, "1/2", &t1, &r1) || bench_scale(&scales[i], s2, "2/2", &t2, &r2) ||
                run(margv, &t3, &r3)) {
                fprintf(stderr, "bench_dbbuild: the shard build or merge failed.\n");
                rc = 1;
            } else {
                printf("%-10s %9s %9.1f %10s %11.1f %12.1f   2 shards %.1f + %.1f s, merge %.1f s, %s\n",
                       "  sharded", "", t1 + t2 + t3, "", (r3 > r1 ? r3 : r1) / 1024.0, file_size(merged) / 1048576.0,
                       t1, t2, t3, files_equal(out, merged) ? "byte-identical to the direct build" : "DIFFERS from the direct build");
            }
            remove(s1);
            remove(s2);
            remove(merged);
        }
        remove(out);
    }
    return rc;
}
