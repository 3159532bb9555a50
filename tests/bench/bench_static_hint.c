/* bench_static_hint.c — cost of the static pose hint (design §8).  Figures
 * only, never assertions.
 *
 *   bench_static_hint [[--query-db Q] --db FILE]... [--reps N]
 *       medians of thread CPU time (x86 or wherever it runs) per database of:
 *       incremental  the update after one typical stroke (≈ 60 px line
 *                    drawn over a figure; alternately drawn and undone):
 *                    the whole hint
 *       match        the same, matching only (edges, describe, votes, rank)
 *       full         a full query from scratch (reset, whole canvas)
 *       align        alignment plus blending of the top 10
 *       slice        the worst single slice of TM_STATIC_HINT_SLICE_UNITS units
 *                    over a full query and an incremental update
 *   bench_static_hint --only OP --reps N [--query-db Q] [--db FILE] [--slice K]
 *       runs OP N times without output, for ../shared/tools/arm-insns:
 *       cost = (count(N) − count(M)) / (N − M).  OP: incremental, full,
 *       match, align, setup (nothing), slice (slices 0..K of a full query, so
 *       slice K costs count(K) − count(K−1), per repetition), islice (the
 *       same over the incremental update after the stroke), slices and
 *       islices (print how many slices each has), uptoK (the stroke's
 *       update through phase K of tm_static_hint_phase_t only: upto1 the edge map,
 *       upto2 + folding the changed pixels, upto3 + describing, upto5 +
 *       votes and ranking, as match; differences give each phase);
 *       fuptoK the same for a full query from scratch; slicemap and
 *       islicemap print each slice's phases and charged units.
 *
 * Without --db it uses the databases named in TM_BENCH_DBS (colon
 * separated), else build/default.tmdb, else a synthetic 600-figure database
 * it writes to $TMPDIR.  The query is the database's middle image, its
 * edges above mid darkness taken as ink: a clean drawing of a figure.
 * --query-db Q takes it from Q's middle image instead, for the databases
 * named after it: the same drawing against a small and a large database of
 * the same kind of figures, so that their costs compare. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../eval/hint_support.h"
#include "shadow/static_hint.h"

static tm_static_hint_t g_h;
static tm_static_hint_params_t g_prm;
static tm_db_t g_db;
static uint8_t g_base[TM_STATIC_HINT_PIXELS], g_with[TM_STATIC_HINT_PIXELS];
static tm_box_t g_stroke_rect;
static const tm_box_t k_all = { 0, 0, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE };

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);   /* CPU time: robust to a loaded machine */
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n ? v[n / 2] : 0;
}

/* The query: the middle image of the database (or of `qpath`) as a clean
 * drawing, and the same with one more stroke (a 60 px line across the
 * figure's legs). */
static int query_make(const char *qpath)
{
    static uint8_t dark[TM_STATIC_HINT_PIXELS];
    static tm_db_t q;
    const tm_db_t *src = &g_db;
    if (qpath) {
        if (tm_db_open(&q, qpath, NULL) != TM_DB_OK) {
            fprintf(stderr, "bench_static_hint: %s\n", tm_db_message(&q));
            return -1;
        }
        src = &q;
    }
    uint32_t n = tm_db_image_count(src);
    tm_db_image_edges(src, n / 2, dark);
    if (qpath) tm_db_close(&q);
    for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) g_base[i] = dark[i] > 128 ? 0 : 255;
    memcpy(g_with, g_base, sizeof g_with);
    hs_line(g_with, 120, 190, 170, 225, 2.0f);
    g_stroke_rect = (tm_box_t){ 117, 187, 173, 228 };
    return 0;
}

static void state_base(void)
{
    tm_static_hint_reset(&g_h);
    tm_static_hint_begin_update(&g_h, g_base, k_all);
    tm_static_hint_finish(&g_h);
}

/* one incremental update; even i draws the stroke, odd i undoes it */
static void op_incremental(int i)
{
    tm_static_hint_begin_update(&g_h, (i & 1) ? g_base : g_with, g_stroke_rect);
    tm_static_hint_finish(&g_h);
}

/* the matching part of one incremental update only (edge map, describe,
 * votes, ranking): items run one at a time until alignment would start */
static void op_match(int i)
{
    tm_static_hint_begin_update(&g_h, (i & 1) ? g_base : g_with, g_stroke_rect);
    while (g_h.busy && g_h.phase < TM_STATIC_HINT_PH_ALIGN_PREP) tm_static_hint_step(&g_h, 1);
}

static void op_full(void)
{
    tm_static_hint_reset(&g_h);
    tm_static_hint_begin_update(&g_h, g_with, k_all);
    tm_static_hint_finish(&g_h);
}

static void op_align(void)
{
    g_h.phase = TM_STATIC_HINT_PH_ALIGN_PREP;
    g_h.busy = 1;
    tm_static_hint_finish(&g_h);
}

static int db_load(const char *path, const char *qpath)
{
    if (tm_db_open(&g_db, path, NULL) != TM_DB_OK) {
        fprintf(stderr, "bench_static_hint: %s\n", tm_db_message(&g_db));
        return -1;
    }
    if (tm_static_hint_init(&g_h, &g_db, &g_prm) != TM_STATIC_HINT_OK) return -1;
    return query_make(qpath);
}

/* Schedules a full query from scratch, or (stroke) the update after the
 * stroke from the base state. */
static void begin_full_or_stroke(int stroke)
{
    if (stroke) {
        state_base();
        tm_static_hint_begin_update(&g_h, g_with, g_stroke_rect);
    } else {
        tm_static_hint_reset(&g_h);
        tm_static_hint_begin_update(&g_h, g_with, k_all);
    }
}

static void run_only(const char *op, int reps, int slice)
{
    if (!strcmp(op, "incremental")) {
        state_base();
        for (int i = 0; i < reps; i++) op_incremental(i);
    } else if (!strncmp(op, "upto", 4)) {   /* the stroke's phases up to K */
        int k = atoi(op + 4);
        state_base();
        for (int i = 0; i < reps; i++) {
            tm_static_hint_begin_update(&g_h, (i & 1) ? g_base : g_with, g_stroke_rect);
            while (g_h.busy && (int)g_h.phase <= k) tm_static_hint_step(&g_h, 1);
        }
    } else if (!strncmp(op, "fupto", 5)) {  /* a full query's phases up to K */
        int k = atoi(op + 5);
        for (int i = 0; i < reps; i++) {
            tm_static_hint_reset(&g_h);
            tm_static_hint_begin_update(&g_h, g_with, k_all);
            while (g_h.busy && (int)g_h.phase <= k) tm_static_hint_step(&g_h, 1);
        }
    } else if (!strcmp(op, "match")) {
        state_base();
        for (int i = 0; i < reps; i++) op_match(i);
    } else if (!strcmp(op, "full")) {
        for (int i = 0; i < reps; i++) op_full();
    } else if (!strcmp(op, "align")) {
        state_base();
        for (int i = 0; i < reps; i++) op_align();
    } else if (!strcmp(op, "slice")) {
        for (int i = 0; i < reps; i++) {
            tm_static_hint_reset(&g_h);
            tm_static_hint_begin_update(&g_h, g_with, k_all);
            for (int k = 0; k <= slice; k++)
                if (tm_static_hint_step(&g_h, TM_STATIC_HINT_SLICE_UNITS)) break;
        }
    } else if (!strcmp(op, "islice")) {
        for (int i = 0; i < reps; i++) {
            state_base();
            tm_static_hint_begin_update(&g_h, g_with, g_stroke_rect);
            for (int k = 0; k <= slice; k++)
                if (tm_static_hint_step(&g_h, TM_STATIC_HINT_SLICE_UNITS)) break;
        }
    } else if (!strcmp(op, "item")) {
        /* one work item of the alignment phase (sub-item `slice`: 0 decode,
         * 1 planes, 2 search, 3 agreement) for each of the top images, or
         * the blend item (slice 4), per repetition: to find what costs */
        state_base();
        for (int i = 0; i < reps; i++)
            for (int k = 0; k < (slice == 4 ? 1 : g_h.n_top); k++) {
                g_h.busy = 1;
                g_h.phase = slice == 4 ? TM_STATIC_HINT_PH_BLEND : TM_STATIC_HINT_PH_ALIGN;
                g_h.cursor = k;
                g_h.sub = slice;
                tm_static_hint_step(&g_h, 1);
            }
    } else if (!strcmp(op, "slicemap") || !strcmp(op, "islicemap")) {
        /* per slice of a full query (or of the update after the stroke):
         * the phase it starts in and the units it was charged, to set
         * against the aarch64 counts of `slice K` */
        begin_full_or_stroke(op[0] == 'i');
        for (int k = 0;; k++) {
            int ph = (int)g_h.phase;
            int done = tm_static_hint_step(&g_h, TM_STATIC_HINT_SLICE_UNITS);
            printf("slice %d: phase %d..%d, %u units\n", k, ph, done ? TM_STATIC_HINT_PH_DONE : (int)g_h.phase,
                   g_h.stats.last_slice_units);
            if (done) break;
        }
    } else if (!strcmp(op, "slices") || !strcmp(op, "islices")) {
        /* prints the number of slices of a full query or of the incremental
         * update after the stroke (for the script) */
        begin_full_or_stroke(op[0] == 'i');
        int k = 0;
        while (!tm_static_hint_step(&g_h, TM_STATIC_HINT_SLICE_UNITS)) k++;
        printf("%s %d\n", op, k + 1);
    }
}

static void bench_db(const char *path, const char *qpath, int reps)
{
    if (db_load(path, qpath)) return;
    double *t = calloc((size_t)reps * 64, sizeof *t);
    state_base();
    const tm_static_hint_match_t *m;
    int nt = tm_static_hint_top(&g_h, &m);
    printf("%s: %u images, %u vote slots used after a full query, top-1 image %u (score %d), %d matches%s%s\n",
           path, tm_db_image_count(&g_db), g_h.stats.votes_used, nt ? m[0].image : 0,
           nt ? m[0].score : 0, nt, qpath ? "; query drawn from " : "", qpath ? qpath : "");
    for (int i = 0; i < reps; i++) {
        double a = now_ms();
        op_incremental(i);
        t[i] = now_ms() - a;
    }
    tm_static_hint_stats_t s0 = g_h.stats;
    op_incremental(reps);
    tm_static_hint_stats_t s1 = g_h.stats;
    uint32_t desc0 = s0.patches_described, desc1 = s1.patches_described;
    op_incremental(reps + 1);
    double inc = median(t, reps);
    for (int i = 0; i < reps; i++) {
        double a = now_ms();
        op_full();
        t[i] = now_ms() - a;
    }
    double full = median(t, reps);
    tm_static_hint_stats_t f0 = g_h.stats;
    op_full();
    tm_static_hint_stats_t f1 = g_h.stats;
    for (int i = 0; i < reps; i++) {
        double a = now_ms();
        op_align();
        t[i] = now_ms() - a;
    }
    double align = median(t, reps);
    /* worst slice over a full query and an incremental update */
    double worst = 0;
    int nslices = 0;
    for (int mode = 0; mode < 2; mode++) {
        double *per = calloc(4096, sizeof *per);
        int ns = 0;
        for (int r = 0; r < reps; r++) {
            if (mode == 0) { tm_static_hint_reset(&g_h); tm_static_hint_begin_update(&g_h, g_with, k_all); }
            else { state_base(); tm_static_hint_begin_update(&g_h, g_with, g_stroke_rect); }
            int k = 0;
            for (;;) {
                double a = now_ms();
                int done = tm_static_hint_step(&g_h, TM_STATIC_HINT_SLICE_UNITS);
                double d = now_ms() - a;
                if (k < 4096 / reps) per[k * reps + r] = d;
                k++;
                if (done) break;
            }
            if (mode == 0) nslices = k;
            ns = k;
        }
        for (int k = 0; k < ns && k < 4096 / reps; k++) {
            double v = median(per + k * reps, reps);
            if (v > worst) worst = v;
        }
        free(per);
    }
    printf("  incremental (one stroke, %u patches re-described)  %8.3f ms\n", desc1 - desc0, inc);
    printf("    (%u edge pixels folded in, %u patches re-voted, %u postings visited, %u database\n"
           "     patches counted, %u votes cast, %u lists stopped)\n",
           s1.pixels_folded - s0.pixels_folded,
           s1.patches_revoted - s0.patches_revoted, s1.postings_visited - s0.postings_visited,
           s1.pairs_counted - s0.pairs_counted, s1.votes_cast - s0.votes_cast,
           s1.lists_stopped - s0.lists_stopped);
    printf("  full query from scratch                            %8.3f ms (%d slices of %u units)\n",
           full, nslices, TM_STATIC_HINT_SLICE_UNITS);
    printf("    (%u patches described, %u postings visited, %u database patches counted,\n"
           "     %u votes cast, %u vote slots used, %u lists stopped, %u candidates rescored,\n"
           "     %u slots on the hot list)\n",
           f1.patches_described - f0.patches_described, f1.postings_visited - f0.postings_visited,
           f1.pairs_counted - f0.pairs_counted, f1.votes_cast - f0.votes_cast, f1.votes_used,
           f1.lists_stopped - f0.lists_stopped, f1.candidates_rescored - f0.candidates_rescored,
           f1.hot_listed);
    printf("  alignment + blending (top %d)                      %8.3f ms\n", nt, align);
    printf("  worst single slice                                 %8.3f ms\n", worst);
    free(t);
    tm_db_close(&g_db);
}

int main(int argc, char **argv)
{
    const char *dbs[16], *qdbs[16] = { 0 }, *qdb = NULL;
    int ndb = 0, reps = 9, slice = -1;
    const char *only = NULL;
    tm_static_hint_params_default(&g_prm);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--db") && i + 1 < argc && ndb < 16) qdbs[ndb] = qdb, dbs[ndb++] = argv[++i];
        else if (!strcmp(argv[i], "--query-db") && i + 1 < argc) qdb = argv[++i];
        else if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
        else if (!strcmp(argv[i], "--slice") && i + 1 < argc) slice = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--list-cap") && i + 1 < argc) g_prm.list_cap = (uint32_t)atoi(argv[++i]);
        else if (!strcmp(argv[i], "--match-min") && i + 1 < argc) g_prm.match_min = (uint32_t)atoi(argv[++i]);
        else if (!strcmp(argv[i], "--match-cap") && i + 1 < argc) g_prm.match_cap = (uint32_t)atoi(argv[++i]);
        else if (!strcmp(argv[i], "--paper")) g_prm.flags |= TM_STATIC_HINT_FLAG_PAPER;
        else {
            fprintf(stderr, "usage: %s [[--query-db Q] --db FILE]... [--reps N] [--only OP [--slice K]]\n"
                    "       [--list-cap N] [--match-min N] [--match-cap N] [--paper]\n", argv[0]);
            return 2;
        }
    }
    static char env[4096], synth[600];
    if (ndb == 0 && getenv("TM_BENCH_DBS")) {
        snprintf(env, sizeof env, "%s", getenv("TM_BENCH_DBS"));
        for (char *tok = strtok(env, ":"); tok && ndb < 16; tok = strtok(NULL, ":")) dbs[ndb++] = tok;
    }
    if (ndb == 0) {
        FILE *f = fopen("build/default.tmdb", "rb");
        if (f) { fclose(f); dbs[ndb++] = "build/default.tmdb"; }
    }
    if (ndb == 0) {
        const char *tmp = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
        snprintf(synth, sizeof synth, "%s/bench_static_hint_synth600.tmdb", tmp);
        /* written again when missing or unreadable (an older format) */
        static tm_db_t probe;
        if (tm_db_open(&probe, synth, NULL) == TM_DB_OK) tm_db_close(&probe);
        else if (hs_db_synthetic(synth, 600) != TM_DB_OK) { fprintf(stderr, "cannot write %s\n", synth); return 1; }
        dbs[ndb++] = synth;
    }
    if (reps < 1) reps = 1;
    if (only) {
        if (db_load(dbs[0], qdbs[0] ? qdbs[0] : qdb)) return 1;
        run_only(only, reps, slice);
        return 0;
    }
    for (int i = 0; i < ndb; i++) bench_db(dbs[i], qdbs[i], reps);
    return 0;
}
