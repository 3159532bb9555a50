/* eval_static_hint.c — retrieval quality of the static pose hint (issue 4
 * part 6; figures, not assertions) and the Quick, Draw! yoga drawings
 * through the hint, saved as PNGs for a person to look at.
 *
 *   eval_static_hint [--figures N] [--queries Q] [--edges-db FILE]
 *                    [--quickdraw FILE] [--out DIR]
 *
 * 1. Retrieval on figures with known poses that are NOT in the database:
 *    a database of N synthetic stick figures (hint_support.h; the mannequin
 *    database with real mocap poses replaces them when db-builder provides
 *    it) and Q held-out figures as queries.  Mean joint error as a fraction
 *    of skeleton height (tm_skeleton_height), translation removed (pose
 *    centroids aligned), of the top-1 and the best of the top 10, beside a
 *    random database figure and the best figure in the whole database; for
 *    the clean drawing and a novice-like one (a sparse subset of the bones,
 *    thinner lines, every joint jittered), for the default engine and the
 *    paper's variant (TM_HINT_FLAG_PAPER).
 * 2. Quick, Draw! yoga drawings (0–255 strokes, scaled into the 300×300
 *    canvas) queried against the edge database; each saved as
 *    OUT/quickdraw_NN.png: the drawing in black over the faint blue hint. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "hint_support.h"
#include "static_hint.h"

static tm_static_hint_t g_h;
static uint8_t g_grey[TM_HINT_PIXELS];

typedef float pose_t[TM_DB_POSE_JOINTS][2];

/* mean joint distance after aligning centroids, over skeleton height */
static float pose_error(const pose_t a, const pose_t b)
{
    float ca[2] = { 0, 0 }, cb[2] = { 0, 0 };
    for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
        ca[0] += a[j][0]; ca[1] += a[j][1];
        cb[0] += b[j][0]; cb[1] += b[j][1];
    }
    float e = 0;
    for (int j = 0; j < TM_DB_POSE_JOINTS; j++)
        e += hypotf((a[j][0] - ca[0] / TM_DB_POSE_JOINTS) - (b[j][0] - cb[0] / TM_DB_POSE_JOINTS),
                    (a[j][1] - ca[1] / TM_DB_POSE_JOINTS) - (b[j][1] - cb[1] / TM_DB_POSE_JOINTS));
    float hgt = tm_skeleton_height(&b[0][0], 2);
    return hgt > 0 ? e / TM_DB_POSE_JOINTS / hgt : 0;
}

static void eval_retrieval(int nfig, int nq)
{
    char path[600];
    const char *tmp = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    snprintf(path, sizeof path, "%s/eval_static_hint_synth%d.tmdb", tmp, nfig);
    struct stat st;
    if (stat(path, &st) != 0 && hs_db_synthetic(path, nfig) != TM_DB_OK) {
        fprintf(stderr, "eval: cannot write %s\n", path);
        return;
    }
    static tm_db_t db;
    if (tm_db_open(&db, path, NULL) != TM_DB_OK) { fprintf(stderr, "%s\n", tm_db_message(&db)); return; }
    static pose_t *dbp;
    dbp = calloc((size_t)nfig, sizeof *dbp);
    for (int i = 0; i < nfig; i++) {
        tm_db_image_t info;
        tm_db_image_get(&db, (uint32_t)i, &info);
        memcpy(dbp[i], info.pose, sizeof(pose_t));
    }
    printf("\n== Retrieval on %d held-out synthetic figures, database of %d (error = mean joint\n"
           "   distance / skeleton height, translation removed; lower is better)\n", nq, nfig);
    printf("  %-8s %-8s %8s %8s %8s %8s %8s %8s\n", "variant", "query", "top-1", "top-10", "random",
           "db-best", "hit-1", "ms");
    for (int variant = 0; variant < 2; variant++) {
        tm_hint_params_t prm;
        tm_hint_params_default(&prm);
        if (variant) prm.flags |= TM_HINT_FLAG_PAPER;
        tm_hint_init(&g_h, &db, &prm);
        for (int novice = 0; novice < 2; novice++) {
            double e1 = 0, e10 = 0, er = 0, eb = 0, ms = 0;
            int n = 0, hit = 0;
            uint32_t rs = 777;
            for (int q = 0; q < nq; q++) {
                pose_t pose, drawn;
                hs_figure_pose((uint32_t)(nfig + 1000 + q), pose);
                memcpy(drawn, pose, sizeof pose);
                memset(g_grey, 255, sizeof g_grey);
                if (novice) {
                    for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
                        drawn[j][0] += 8 * (hs_randf(&rs) - 0.5f);
                        drawn[j][1] += 8 * (hs_randf(&rs) - 0.5f);
                    }
                    hs_figure_draw(g_grey, (const float (*)[2])drawn, 0, 0, 1.0f, 0.6f);
                } else {
                    hs_figure_draw(g_grey, (const float (*)[2])drawn, 0, 0, 2.0f, 1.0f);
                }
                struct timespec t0, t1;
                clock_gettime(CLOCK_MONOTONIC, &t0);
                tm_hint_reset(&g_h);
                tm_hint_begin_update(&g_h, g_grey, (tm_edgemap_rect_t){ 0, 0, 300, 300 });
                tm_hint_finish(&g_h);
                clock_gettime(CLOCK_MONOTONIC, &t1);
                ms += (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6;
                const tm_hint_match_t *m;
                int nt = tm_hint_top(&g_h, &m);
                float best_all = 1e9f;
                int best_id = 0;
                for (int i = 0; i < nfig; i++) {
                    float e = pose_error(dbp[i], pose);
                    if (e < best_all) { best_all = e; best_id = i; }
                }
                float r = pose_error(dbp[hs_rand(&rs) % (uint32_t)nfig], pose);
                float t1e = nt ? pose_error(dbp[m[0].image], pose) : r;
                float t10 = 1e9f;
                for (int i = 0; i < nt; i++) {
                    float e = pose_error(dbp[m[i].image], pose);
                    if (e < t10) t10 = e;
                    if ((int)m[i].image == best_id) hit++;
                }
                if (!nt) t10 = r;
                e1 += t1e; e10 += t10; er += r; eb += best_all; n++;
                (void)hit;
            }
            printf("  %-8s %-8s %8.3f %8.3f %8.3f %8.3f %8s %8.2f\n", variant ? "paper" : "default",
                   novice ? "novice" : "clean", e1 / n, e10 / n, er / n, eb / n, "", ms / n);
        }
    }
    free(dbp);
    tm_db_close(&db);
}

/* Quick, Draw! ndjson: "drawing":[[[x...],[y...]],...] */
static int qd_parse(const char *line, float (*pts)[2], int *starts, int max_pts, int max_strokes)
{
    const char *p = strstr(line, "\"drawing\":");
    if (!p) return 0;
    p += 10;
    int ns = 0, np = 0;
    /* each stroke: [[xs],[ys]] */
    while ((p = strstr(p, "[[")) && ns < max_strokes) {
        p += 2;
        float xs[1024], ys[1024];
        int nx = 0, ny = 0;
        char *e;
        while (*p && *p != ']' && nx < 1024) { xs[nx++] = strtof(p, &e); p = e; if (*p == ',') p++; }
        p = strchr(p, '[');
        if (!p) break;
        p++;
        while (*p && *p != ']' && ny < 1024) { ys[ny++] = strtof(p, &e); p = e; if (*p == ',') p++; }
        int k = nx < ny ? nx : ny;
        starts[ns++] = np;
        for (int i = 0; i < k && np < max_pts; i++) { pts[np][0] = xs[i]; pts[np][1] = ys[i]; np++; }
        p = strchr(p, ']');
        if (!p) break;
    }
    starts[ns] = np;
    return ns;
}

static void eval_quickdraw(const char *qd, const char *dbpath, const char *outdir)
{
    FILE *f = fopen(qd, "r");
    if (!f) { printf("\n== Quick, Draw!: %s not found; skipped\n", qd); return; }
    static tm_db_t db;
    if (tm_db_open(&db, dbpath, NULL) != TM_DB_OK) {
        printf("\n== Quick, Draw!: %s\n", tm_db_message(&db));
        fclose(f);
        return;
    }
    tm_hint_init(&g_h, &db, NULL);
    mkdir(outdir, 0755);
    printf("\n== Quick, Draw! yoga through the hint (database %s, %u figures) -> %s/quickdraw_NN.png\n",
           dbpath, tm_db_image_count(&db), outdir);
    static char line[1 << 16];
    static float pts[8192][2];
    static int starts[257];
    static uint8_t rgb[TM_HINT_PIXELS * 3];
    int k = 0;
    while (fgets(line, sizeof line, f)) {
        int ns = qd_parse(line, pts, starts, 8192, 256);
        if (!ns) continue;
        memset(g_grey, 255, sizeof g_grey);
        /* 0..255 into the middle 240 px of the canvas */
        for (int s = 0; s < ns; s++)
            for (int i = starts[s]; i + 1 < starts[s + 1]; i++)
                hs_line(g_grey, 30 + pts[i][0] * 240 / 255, 30 + pts[i][1] * 240 / 255,
                        30 + pts[i + 1][0] * 240 / 255, 30 + pts[i + 1][1] * 240 / 255, 2.0f);
        tm_hint_reset(&g_h);
        tm_hint_begin_update(&g_h, g_grey, (tm_edgemap_rect_t){ 0, 0, 300, 300 });
        tm_hint_finish(&g_h);
        const uint8_t *hint = tm_hint_image(&g_h);
        for (int i = 0; i < TM_HINT_PIXELS; i++) {
            /* faint blue shadow under black ink */
            float a = hint ? 0.6f * hint[i] / 255.0f : 0.0f;
            float r = 255 * (1 - a) + 40 * a, g = 255 * (1 - a) + 90 * a, b = 255 * (1 - a) + 200 * a;
            float ink = (255 - g_grey[i]) / 255.0f;
            rgb[3 * i] = (uint8_t)(r * (1 - ink));
            rgb[3 * i + 1] = (uint8_t)(g * (1 - ink));
            rgb[3 * i + 2] = (uint8_t)(b * (1 - ink));
        }
        char out[700];
        snprintf(out, sizeof out, "%s/quickdraw_%02d.png", outdir, k);
        hs_png_write_rgb(out, rgb, TM_HINT_SIZE, TM_HINT_SIZE);
        const tm_hint_match_t *m;
        int nt = tm_hint_top(&g_h, &m);
        tm_db_image_t info;
        if (nt) tm_db_image_get(&db, m[0].image, &info);
        printf("  %2d: %3d strokes, top-1 %-40s score %3d, shift (%d, %d)\n", k, ns,
               nt ? info.source : "-", nt ? m[0].score : 0, nt ? m[0].ax : 0, nt ? m[0].ay : 0);
        k++;
    }
    fclose(f);
    tm_db_close(&db);
}

int main(int argc, char **argv)
{
    int nfig = 2000, nq = 60;
    const char *edges_db = "/tmp/edges.tmdb", *out = "build/eval";
    const char *qd = "../shared/data/sketches/quickdraw/yoga_15.ndjson";
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--figures")) nfig = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--queries")) nq = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--edges-db")) edges_db = argv[i + 1];
        else if (!strcmp(argv[i], "--quickdraw")) qd = argv[i + 1];
        else if (!strcmp(argv[i], "--out")) out = argv[i + 1];
    }
    eval_retrieval(nfig, nq);
    eval_quickdraw(qd, edges_db, out);
    return 0;
}
