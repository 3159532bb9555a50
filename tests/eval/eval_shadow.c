/* eval_shadow.c — how well the static hint's shadow fits real drawings:
 * coverage, clutter and chamfer (shadow_metrics.h, the definitions of
 * ../shared/tools/shadow-metrics) over
 *   (a) the shared photo edge images, leave one subject out: each image is
 *       a query against a database of the other subjects' images (the
 *       subject is the file name's prefix before the first '-'; eval.mk
 *       builds one database per subject as DIR/SUBJECT.tmdb);
 *   (b) drawings (Quick, Draw! yoga: 0–255 strokes, 240 px on the longer
 *       side, centred in the 300×300 canvas) against a given database.
 * Each query's side-by-side (query | shadow | ink over the tinted shadow)
 * goes to OUT/shadow/.  Part of eval_static_hint (eval_static_hint.c calls
 * these); README-static.md says what the tables mean.
 *
 * Depends on the static hint engine, hint_support.h (PNG, lines),
 * shadow_metrics.h; POSIX directory listing. */
#include "eval_shadow.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "hint_support.h"
#include "shadow_metrics.h"

static tm_static_hint_t g_sh;
int eval_shadow_each;

typedef struct {
    double cov, clut, cham, ms;
    int n, n_cham, none;
} es_acc_t;

static void es_add(es_acc_t *a, const sm_result_t *r, double ms, int has_hint)
{
    a->cov += isnan(r->coverage) ? 0 : r->coverage;
    a->clut += isnan(r->clutter) ? 0 : r->clutter;
    if (!isnan(r->chamfer)) { a->cham += r->chamfer; a->n_cham++; }
    a->ms += ms;
    a->none += !has_hint;
    a->n++;
}

static void es_print(const char *name, const es_acc_t *a)
{
    int n = a->n ? a->n : 1;
    printf("  %-22s %4d %9.3f %8.3f %8.2f %8d %7.1f\n", name, a->n, a->cov / n, a->clut / n,
           a->n_cham ? a->cham / a->n_cham : NAN, a->none, a->ms / n);
}

static void es_header(void)
{
    printf("  %-22s %4s %9s %8s %8s %8s %7s\n", "", "n", "coverage", "clutter", "chamfer", "no-hint", "ms");
}

/* Runs one whole query; returns the shadow as grey (255 − hint) in out. */
static double es_query(const uint8_t *grey, uint8_t *out, int *has)
{
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    tm_static_hint_reset(&g_sh);
    tm_static_hint_begin_update(&g_sh, grey, (tm_box_t){ 0, 0, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE });
    tm_static_hint_finish(&g_sh);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    const uint8_t *hint = tm_static_hint_image(&g_sh);
    *has = hint != NULL;
    for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) out[i] = (uint8_t)(255 - (hint ? hint[i] : 0));
    return (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6;
}

/* query | shadow | ink over the shadow tinted blue, as the station shows it */
static void es_side_by_side(const char *path, const uint8_t *query, const uint8_t *shadow)
{
    static uint8_t rgb[3 * TM_STATIC_HINT_PIXELS * 3];
    const int sw = 3 * HS_W;
    for (int y = 0; y < HS_W; y++)
        for (int x = 0; x < HS_W; x++) {
            int i = y * HS_W + x;
            uint8_t *a = &rgb[3 * (y * sw + x)], *b = a + 3 * HS_W, *c = b + 3 * HS_W;
            memset(a, query[i], 3);
            memset(b, shadow[i], 3);
            float s = (255 - shadow[i]) / 255.0f, ink = (255 - query[i]) / 255.0f;
            float r = 255 * (1 - s) + 40 * s, g = 255 * (1 - s) + 90 * s, bl = 255 * (1 - s) + 200 * s;
            c[0] = (uint8_t)(r * (1 - ink));
            c[1] = (uint8_t)(g * (1 - ink));
            c[2] = (uint8_t)(bl * (1 - ink));
        }
    hs_png_write_rgb(path, rgb, sw, HS_W);
}

static int es_cmp(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* The .png names of dir, sorted; *n their count (caller frees). */
static char **es_list_png(const char *dir, int *n)
{
    DIR *d = opendir(dir);
    *n = 0;
    if (!d) return NULL;
    int cap = 1024;
    char **names = malloc((size_t)cap * sizeof *names);
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name);
        if (l < 5 || strcmp(e->d_name + l - 4, ".png")) continue;
        if (*n == cap) names = realloc(names, (size_t)(cap *= 2) * sizeof *names);
        names[(*n)++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)*n, sizeof *names, es_cmp);
    return names;
}

static void es_subject(const char *name, char *out, size_t cap)
{
    size_t k = strcspn(name, "-");
    if (k >= cap) k = cap - 1;
    memcpy(out, name, k);
    out[k] = 0;
}

void eval_shadow_loso(const char *edges_dir, const char *db_dir, const char *tag, const char *outdir,
                      const unsigned *flags, const char *const *names, int n_variants)
{
    int n = 0;
    char **files = es_list_png(edges_dir, &n);
    if (!files || !n) { printf("\n== Shadow on held-out photos: %s has no PNGs; skipped\n", edges_dir); return; }
    char sdir[700];
    snprintf(sdir, sizeof sdir, "%s/shadow", outdir);
    mkdir(outdir, 0755);
    mkdir(sdir, 0755);
    printf("\n== Shadow on held-out photos: %d edge images of %s, leave one subject out\n"
           "   (each against a database of the other subjects, %s/SUBJECT.tmdb); metrics as\n"
           "   ../shared/tools/shadow-metrics; pictures %s/%s-NAME.png\n", n, edges_dir, db_dir, sdir, tag);
    es_header();
    static uint8_t query[TM_STATIC_HINT_PIXELS], shadow[TM_STATIC_HINT_PIXELS];
    static tm_db_t db;
    for (int v = 0; v < n_variants; v++) {
        es_acc_t all = { 0 };
        char cur[64] = "";
        int open = 0;
        for (int i = 0; i < n; i++) {
            char subj[64], path[1200];
            es_subject(files[i], subj, sizeof subj);
            if (strcmp(subj, cur)) {
                if (open) tm_db_close(&db);
                open = 0;
                snprintf(cur, sizeof cur, "%s", subj);
                snprintf(path, sizeof path, "%s/%s.tmdb", db_dir, subj);
                if (tm_db_open(&db, path, NULL) != TM_DB_OK) {
                    printf("  %s: %s\n", subj, tm_db_message(&db));
                    continue;
                }
                open = 1;
                tm_static_hint_params_t prm;
                tm_static_hint_params_default(&prm);
                prm.flags |= flags[v];
                tm_static_hint_init(&g_sh, &db, &prm);
            }
            if (!open) continue;
            snprintf(path, sizeof path, "%s/%s", edges_dir, files[i]);
            if (hs_png_read_grey(path, query) != 0) continue;
            int has;
            double ms = es_query(query, shadow, &has);
            sm_result_t r;
            if (sm_metrics(query, shadow, HS_W, HS_W, &r) != 0) continue;
            es_add(&all, &r, ms, has);
            if (v == 0) {
                size_t l = strlen(files[i]);
                snprintf(path, sizeof path, "%s/%s-%.*s.png", sdir, tag, (int)(l - 4), files[i]);
                es_side_by_side(path, query, shadow);
            }
        }
        if (open) tm_db_close(&db);
        es_print(names[v], &all);
    }
    for (int i = 0; i < n; i++) free(files[i]);
    free(files);
}

void eval_shadow_drawings(const char *ndjson, const char *dbpath, const char *tag, const char *outdir,
                          const unsigned *flags, const char *const *names, int n_variants)
{
    FILE *f = fopen(ndjson, "r");
    if (!f) { printf("\n== Shadow on drawings: %s not found; skipped\n", ndjson); return; }
    static tm_db_t db;
    if (tm_db_open(&db, dbpath, NULL) != TM_DB_OK) {
        printf("\n== Shadow on drawings: %s; skipped\n", tm_db_message(&db));
        fclose(f);
        return;
    }
    char sdir[700];
    snprintf(sdir, sizeof sdir, "%s/shadow", outdir);
    mkdir(outdir, 0755);
    mkdir(sdir, 0755);
    printf("\n== Shadow on drawings: %s against %s (%u figures); pictures %s/%s-NN.png\n", ndjson, dbpath,
           tm_db_image_count(&db), sdir, tag);
    es_header();
    static char line[1 << 16];
    static float pts[8192][2];
    static int starts[257];
    static uint8_t query[TM_STATIC_HINT_PIXELS], shadow[TM_STATIC_HINT_PIXELS];
    for (int v = 0; v < n_variants; v++) {
        tm_static_hint_params_t prm;
        tm_static_hint_params_default(&prm);
        prm.flags |= flags[v];
        tm_static_hint_init(&g_sh, &db, &prm);
        rewind(f);
        es_acc_t all = { 0 };
        int k = 0;
        while (fgets(line, sizeof line, f)) {
            int ns = hs_qd_parse(line, pts, starts, 8192, 256);
            if (!ns) continue;
            /* Quick, Draw! stores a drawing scaled to 0..255 on its longer
             * side and moved to the top-left corner; it is put back in the
             * middle of the canvas (its box centred, 240 px on its longer
             * side), where a visitor draws a figure */
            float x0 = 255, y0 = 255, x1 = 0, y1 = 0;
            for (int i = 0; i < starts[ns]; i++) {
                x0 = fminf(x0, pts[i][0]); x1 = fmaxf(x1, pts[i][0]);
                y0 = fminf(y0, pts[i][1]); y1 = fmaxf(y1, pts[i][1]);
            }
            const float sc = 240.0f / 255.0f;
            float ox = 150 - sc * (x0 + x1) / 2, oy = 150 - sc * (y0 + y1) / 2;
            memset(query, 255, sizeof query);
            for (int s = 0; s < ns; s++)
                for (int i = starts[s]; i + 1 < starts[s + 1]; i++)
                    hs_line(query, ox + pts[i][0] * sc, oy + pts[i][1] * sc,
                            ox + pts[i + 1][0] * sc, oy + pts[i + 1][1] * sc, 2.0f);
            int has;
            double ms = es_query(query, shadow, &has);
            sm_result_t r;
            if (sm_metrics(query, shadow, HS_W, HS_W, &r) == 0) {
                es_add(&all, &r, ms, has);
                if (eval_shadow_each && v == 0)
                    printf("    %s-%02d %9.3f %8.3f %8.2f\n", tag, k, r.coverage, r.clutter, r.chamfer);
            }
            if (v == 0) {
                char path[800];
                snprintf(path, sizeof path, "%s/%s-%02d.png", sdir, tag, k);
                es_side_by_side(path, query, shadow);
            }
            k++;
        }
        es_print(names[v], &all);
    }
    fclose(f);
    tm_db_close(&db);
}
