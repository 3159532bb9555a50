/* bench_startup.c — the station's start-up with a hint database and the
 * database on cold storage (`make bench`, tests/bench/arm-insns-startup.sh).
 * Figures only, never assertions.
 *
 *   bench_startup [--db FILE]...
 *       per database: the idle slices the station takes (tm_app_tick, as
 *       platform/main.c runs it) until the static hint is available, the
 *       units they spent, and x86 thread-CPU time of the start-up and of
 *       the slices (median, worst); then the cold first query.
 *   bench_startup --only ticks --ticks K --db FILE
 *       the station's start-up (tm_app_init with the database, CPU
 *       features as platform/main.c asks them, the first frame) and K idle
 *       ticks, without output, for ../shared/tools/arm-insns: slice K costs
 *       count(K) − count(K − 1); K = −1 stops before the first frame.
 *       (With --only the file's pages are locked in the page cache first.)
 *   bench_startup --only slices --db FILE
 *       prints "slices N" (ticks until the static hint is available) and
 *       "slicemap K JOB" lines: the job each slice starts in.
 *   bench_startup --cold --db FILE
 *       the cold first query: the file's pages dropped from the page cache
 *       (madvise MADV_DONTNEED on the mapping, posix_fadvise
 *       POSIX_FADV_DONTNEED on the file), then a full static-hint query:
 *       its major page faults (getrusage) and wall time; then the
 *       station's checking pass over the dropped file (a lazy open checked
 *       to the end, one slice each 8 ms): its faults and its longest
 *       slice; then the query again, after that pass.
 *
 * The query is the database's middle image, edges above mid darkness as
 * ink (as bench_static_hint). */
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "cpu/cpu_features.h"
#include "shadow/static_hint.h"
#include "ui/app.h"

static tm_app_t app;
static tm_rect_t rects[TM_MAX_DIRTY];

static double now_ms(clockid_t c)
{
    struct timespec t;
    clock_gettime(c, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The station's start-up as platform/main.c does it, to the first frame. */
static void station_start(const char *db)
{
    char err[1024];
    tm_app_config_t cfg = { .width = 1280, .height = 800, .db_path = db, .cpu_crc32 = tm_cpu_has_crc32() };
    tm_app_init(&app, &cfg, err, sizeof err);
    if (err[0]) fprintf(stderr, "bench_startup: %s\n", err);
    tm_app_tick(&app, 1);
    tm_app_render(&app, rects, TM_MAX_DIRTY);
}

static int station_tick(uint32_t k)
{
    tm_app_tick(&app, 2 + 16 * k);
    tm_app_render(&app, rects, TM_MAX_DIRTY);
    return app.db_checking;
}

/* Locks the file's pages in the page cache for the instruction counts: a
 * lazy step checksums only what the kernel has read, so with pages evicted
 * by whatever else the machine does the counts would follow it (cold
 * storage is --cold's).  The page cache is shared by every mapping of the
 * file, the station's too. */
static void pages_lock(const char *path)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0) return;
    off_t n = lseek(fd, 0, SEEK_END);
    void *m = n > 0 ? mmap(NULL, (size_t)n, PROT_READ, MAP_SHARED, fd, 0) : MAP_FAILED;
    close(fd);
    if (m != MAP_FAILED && mlock(m, (size_t)n) != 0) fprintf(stderr, "bench_startup: cannot lock %s in memory\n", path);
}

static void only_ticks(const char *db, int ticks)
{
    if (ticks < 0) {   /* the start-up without its first frame */
        char err[1024];
        tm_app_config_t cfg = { .width = 1280, .height = 800, .db_path = db, .cpu_crc32 = tm_cpu_has_crc32() };
        tm_app_init(&app, &cfg, err, sizeof err);
        return;
    }
    station_start(db);
    for (int k = 0; k < ticks && station_tick((uint32_t)k); k++) {}
}

/* Ticks until the static hint is available; "slicemap K JOB" per slice. */
static void only_slices(const char *db)
{
    station_start(db);
    uint32_t k = 0;
    printf("slicemap %u %u\n", app.db_slices, app.db.verify.job);
    while (!app.hint.ready && app.db_ok) {
        uint32_t job = app.db.verify.job;
        station_tick(k++);
        printf("slicemap %u %u\n", app.db_slices, job);
    }
    printf("slices %u\n", app.db_slices);
}

static void bench_db(const char *db)
{
    double t0 = now_ms(CLOCK_THREAD_CPUTIME_ID);
    station_start(db);
    double t1 = now_ms(CLOCK_THREAD_CPUTIME_ID);
    static double per[1 << 16];
    uint32_t n = 0;
    while (app.db_checking && n < (1u << 16)) {
        double a = now_ms(CLOCK_THREAD_CPUTIME_ID);
        station_tick(n);
        per[n++] = now_ms(CLOCK_THREAD_CPUTIME_ID) - a;
    }
    printf("%s: %u images, hints %s after %u idle slices (%.1f M units of checks, %u units a slice)\n", db,
           tm_db_image_count(&app.db), app.hint.ready ? "on" : "OFF", app.db_slices,
           (double)app.db.verify.units / 1e6, (unsigned)TM_DB_VERIFY_SLICE_UNITS);
    double total = 0;
    for (uint32_t i = 0; i < n; i++) total += per[i];
    qsort(per, n, sizeof *per, cmp_d);
    printf("  start-up to the first frame (x86 CPU)   %8.3f ms\n", t1 - t0);
    printf("  idle slices: median %.3f ms, worst %.3f ms, all %.1f ms (x86 CPU; CRC-32 by %s)\n",
           n ? per[n / 2] : 0, n ? per[n - 1] : 0, total, app.cfg.cpu_crc32 ? "ARMv8 instructions" : "zlib");
}

/* ---- the cold first query --------------------------------------------------- */

static long major_faults(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_majflt;
}

/* Drops the file's pages: unmapped from this process, then from the
 * page cache (clean pages nobody maps). */
static void pages_drop(const char *path, const tm_db_t *db)
{
    madvise((void *)db->map, db->size, MADV_DONTNEED);
    int fd = open(path, O_RDONLY);
    if (fd >= 0) {
        fdatasync(fd);
        posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
        close(fd);
    }
}

static void query_run(const char *what, tm_static_hint_t *h, const uint8_t *q)
{
    static const tm_box_t all = { 0, 0, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE };
    long f0 = major_faults();
    double a = now_ms(CLOCK_MONOTONIC);
    tm_static_hint_reset(h);
    tm_static_hint_begin_update(h, q, all);
    tm_static_hint_finish(h);
    double b = now_ms(CLOCK_MONOTONIC);
    printf("  first query, %-44s %6ld major faults  %9.1f ms wall\n", what, major_faults() - f0, b - a);
}

static void bench_cold(const char *path)
{
    static tm_db_t db, lazy;
    static tm_static_hint_t h;
    static uint8_t dark[TM_STATIC_HINT_PIXELS], q[TM_STATIC_HINT_PIXELS];
    if (tm_db_open(&db, path, NULL) != TM_DB_OK) { fprintf(stderr, "bench_startup: %s\n", tm_db_message(&db)); return; }
    tm_db_image_edges(&db, tm_db_image_count(&db) / 2, dark);
    for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) q[i] = dark[i] > 128 ? 0 : 255;
    tm_static_hint_init(&h, &db, NULL);
    printf("%s: the cold first query (%u images, %.0f MB)\n", path, tm_db_image_count(&db), (double)db.size / 1e6);
    query_run("page cache warm:", &h, q);
    pages_drop(path, &db);
    query_run("file's pages dropped (cold storage):", &h, q);
    /* the station: the pages dropped, then its checking pass in slices */
    pages_drop(path, &db);
    long f0 = major_faults();
    double a = now_ms(CLOCK_MONOTONIC);
    uint32_t slices = 0;
    double worst = 0;
    /* one slice a display frame, as the station's loop waits for the next */
    const struct timespec frame = { 0, 8 * 1000 * 1000 };
    if (tm_db_open_ex(&lazy, path, NULL, TM_DB_OPEN_LAZY | (tm_cpu_has_crc32() ? TM_DB_OPEN_CRC_ARMV8 : 0)) ==
        TM_DB_OK)
        while (!tm_db_verify_done(&lazy)) {
            double s0 = now_ms(CLOCK_MONOTONIC);
            if (tm_db_verify_step(&lazy, TM_DB_VERIFY_SLICE_UNITS) != TM_DB_OK) break;
            double s1 = now_ms(CLOCK_MONOTONIC);
            if (s1 - s0 > worst) worst = s1 - s0;
            slices++;
            nanosleep(&frame, NULL);
        }
    double b = now_ms(CLOCK_MONOTONIC);
    printf("  the station's checking pass after the drop: %u slices 8 ms apart, %ld major faults,\n"
           "    longest slice %.1f ms wall, %.1f s in all\n", slices, major_faults() - f0, worst, (b - a) / 1e3);
    tm_db_close(&lazy);   /* its pages stay in the page cache */
    madvise((void *)db.map, db.size, MADV_DONTNEED);   /* this mapping refaults from the cache */
    query_run("after the station's checking pass:", &h, q);
    tm_db_close(&db);
}

int main(int argc, char **argv)
{
    const char *dbs[16], *only = NULL;
    int ndb = 0, ticks = 0, cold = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--db") && i + 1 < argc && ndb < 16) dbs[ndb++] = argv[++i];
        else if (!strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
        else if (!strcmp(argv[i], "--ticks") && i + 1 < argc) ticks = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--cold")) cold = 1;
        else {
            fprintf(stderr, "usage: %s [--db FILE]... [--cold] [--only ticks|slices [--ticks K]]\n", argv[0]);
            return 2;
        }
    }
    if (ndb == 0) dbs[ndb++] = "build/default.tmdb";
    if (only) pages_lock(dbs[0]);
    if (only && !strcmp(only, "ticks")) { only_ticks(dbs[0], ticks); return 0; }
    if (only && !strcmp(only, "slices")) { only_slices(dbs[0]); return 0; }
    for (int i = 0; i < ndb; i++) {
        if (cold) bench_cold(dbs[i]);
        else bench_db(dbs[i]);
    }
    return 0;
}
