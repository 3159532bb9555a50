/* eval_static_hint.c — retrieval quality of the static pose hint (figures,
 * not assertions) and the Quick, Draw! yoga drawings
 * through the hint, saved as PNGs for a person to look at.  What the tables
 * mean: tests/eval/README-static.md.  Run by `make eval` (tests/eval/eval.mk
 * builds the databases).
 *
 *   eval_static_hint [--figures N] [--queries Q] [--mq-db FILE --mq-queries FILE]
 *                    [--mq-step K] [--mq-examples E] [--edges-db FILE]
 *                    [--mq-stick-db FILE --mq-stick-queries FILE]
 *                    [--list-cap N] [--match-min N] [--match-cap N]
 *                    [--paper 0]   (0: the mannequin part without the paper's variant)
 *                    [--rescore 0] (0: the default engine without rescoring)
 *                    [--any-offset 1] (1: parts 1–3 with unbounded voting offsets)
 *                    [--quickdraw FILE] [--out DIR]
 *                    [--loso-edges DIR --loso-dbs DIR] [--qd-db FILE] [--only shadow]
 *                    [--loso-person-edges DIR --loso-person-dbs DIR]
 *                    [--shadow-variants 1] (1: the shadow parts without the
 *                    unbounded-offset variant) [--shadow-each 1] (a line per
 *                    drawing)
 *
 * Retrieval is measured on figures with known poses that are NOT in the
 * database.  Error = mean joint distance as a fraction of the query's
 * skeleton height (tm_skeleton_height), translation removed (pose
 * centroids aligned), of the top-1 and the best of the top 10, beside a
 * random database figure and the best figure in the whole database; for the
 * clean query and a novice-like one, for the default engine and the paper's
 * variant (TM_STATIC_HINT_FLAG_PAPER).
 * 1. Synthetic: a database of N stick figures (hint_support.h) and Q
 *    held-out ones as queries; novice = a share of the bones, thinner
 *    lines, every joint jittered.
 * 2. Real motion capture: a database of mannequin figures (db-builder
 *    --mannequins, --mq-db) from some clips, and a second database of the
 *    held-out clips only (--mq-queries), whose edge images and exact poses
 *    are the queries (every K-th with --mq-step); random = the mean over
 *    every database figure.  Novice = nv_degrade: a sparse subset of the
 *    edges, thinned to 1-px lines, jittered, with a fixed seed per query.
 *    E example strips go to OUT/mannequin_NN.png.
 * 3. Quick, Draw! yoga drawings (0–255 strokes, scaled into the 300×300
 *    canvas) queried against the edge database; each saved as
 *    OUT/quickdraw_NN.png: the drawing in black over the faint blue hint.
 * 4. The shadow's fit (eval_shadow.c): coverage, clutter and chamfer on
 *    the photo edges of --loso-edges, leave one subject out (databases in
 *    --loso-dbs; with --loso-person-dbs also against databases of the
 *    person's edges alone, queried with the photos' edges and with the
 *    person-only edges of --loso-person-edges), and on the Quick, Draw!
 *    drawings against --qd-db (the
 *    mannequin database of the whole library) and the edge database; the
 *    default engine and the unbounded-offset variant. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "eval_shadow.h"
#include "hint_support.h"
#include "shadow/static_hint.h"

static tm_static_hint_t g_h;
/* --list-cap, --match-min, --match-cap: the default engine's knobs (0 = as
 * tm_static_hint_params_default), to show what each costs and buys */
static uint32_t g_list_cap, g_match_min, g_match_cap;
static int g_no_paper;

static unsigned g_extra_flags;
static void params_override(tm_static_hint_params_t *p)
{
    p->flags |= g_extra_flags;
    if (g_list_cap) p->list_cap = g_list_cap;
    if (g_match_min) p->match_min = g_match_min;
    if (g_match_cap) p->match_cap = g_match_cap;
}
static uint8_t g_grey[TM_STATIC_HINT_PIXELS];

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

/* ---- 1. synthetic stick figures ------------------------------------------ */

static void eval_retrieval(int nfig, int nq)
{
    if (nfig <= 0 || nq <= 0) return;          /* --figures 0: part 1 skipped */
    char path[600];
    const char *tmp = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    snprintf(path, sizeof path, "%s/eval_static_hint_synth%d.tmdb", tmp, nfig);
    /* the cached database is reused, and written again when missing or
     * unreadable (an older format version after a descriptor change) */
    static tm_db_t db;
    if (tm_db_open(&db, path, NULL) != TM_DB_OK) {
        if (hs_db_synthetic(path, nfig) != TM_DB_OK) {
            fprintf(stderr, "eval: cannot write %s\n", path);
            return;
        }
        if (tm_db_open(&db, path, NULL) != TM_DB_OK) { fprintf(stderr, "%s\n", tm_db_message(&db)); return; }
    }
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
        tm_static_hint_params_t prm;
        tm_static_hint_params_default(&prm);
        if (variant) prm.flags |= TM_STATIC_HINT_FLAG_PAPER;
        params_override(&prm);
        tm_static_hint_init(&g_h, &db, &prm);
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
                tm_static_hint_reset(&g_h);
                tm_static_hint_begin_update(&g_h, g_grey, (tm_box_t){ 0, 0, 300, 300 });
                tm_static_hint_finish(&g_h);
                clock_gettime(CLOCK_MONOTONIC, &t1);
                ms += (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6;
                const tm_static_hint_match_t *m;
                int nt = tm_static_hint_top(&g_h, &m);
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

/* ---- 2. mannequin figures from real motion capture ------------------------ */

/* Novice degradation of a clean figure (design §4.1: people draw the long
 * edges first, few of them, wobbly).  Deterministic for a seed.  The steps:
 * ink = darkness ≥ NV_INK; Zhang–Suen thinning to 1-px curves; the curves
 * are traced into 8-connected chains (junction pixels split them) and cut
 * into pieces of about NV_PIECE px, a stand-in for strokes; pieces shorter
 * than NV_MIN px are dropped (details a novice leaves out) and each other
 * piece is kept with probability NV_KEEP; the kept pieces are redrawn as
 * 1-px polylines (a vertex every NV_VSTEP px) jittered three ways: a smooth
 * warp of the whole figure (wrong proportions), a shift of each piece (a
 * stroke put down a little off) and a wobble of each vertex (an unsteady
 * hand). */
#define NV_INK     96      /* darkness 0..255 counted as a line             */
#define NV_PIECE   40      /* px of curve per stroke piece                  */
#define NV_MIN     8       /* px: shorter pieces are dropped                */
#define NV_KEEP    0.5f    /* share of the other pieces that is drawn       */
#define NV_VSTEP   4       /* px between polyline vertices                  */
#define NV_WARP    4.0f    /* px amplitude of the smooth whole-figure warp  */
#define NV_SHIFT   3.0f    /* px: a piece moves by up to this in x and y    */
#define NV_WOBBLE  0.75f   /* px: a vertex moves by up to this in x and y   */

/* Zhang & Suen (1984) thinning of a 0/1 image in place; the border is 0. */
static void nv_thin(uint8_t *b)
{
    static int del[HS_W * HS_W];
    for (int i = 0; i < HS_W; i++)
        b[i] = b[(HS_W - 1) * HS_W + i] = b[i * HS_W] = b[i * HS_W + HS_W - 1] = 0;
    int changed = 1;
    while (changed) {
        changed = 0;
        for (int pass = 0; pass < 2; pass++) {
            int nd = 0;
            for (int y = 1; y < HS_W - 1; y++)
                for (int x = 1; x < HS_W - 1; x++) {
                    int i = y * HS_W + x;
                    if (!b[i]) continue;
                    /* p2..p9 clockwise from north */
                    int p[8] = { b[i - HS_W], b[i - HS_W + 1], b[i + 1], b[i + HS_W + 1],
                                 b[i + HS_W], b[i + HS_W - 1], b[i - 1], b[i - HS_W - 1] };
                    int nb = 0, tr = 0;
                    for (int k = 0; k < 8; k++) {
                        nb += p[k];
                        tr += !p[k] && p[(k + 1) & 7];
                    }
                    if (nb < 2 || nb > 6 || tr != 1) continue;
                    if (pass == 0 ? (p[0] && p[2] && p[4]) || (p[2] && p[4] && p[6])
                                  : (p[0] && p[2] && p[6]) || (p[0] && p[4] && p[6]))
                        continue;
                    del[nd++] = i;
                }
            for (int k = 0; k < nd; k++) b[del[k]] = 0;
            changed |= nd > 0;
        }
    }
}

/* 4-neighbours first, so a chain steps along a staircase, not across it */
static const int nv_dx[8] = { 1, -1, 0, 0, 1, -1, 1, -1 };
static const int nv_dy[8] = { 0, 0, 1, -1, 1, 1, -1, -1 };

static int nv_neighbours(const uint8_t *b, int x, int y)
{
    int n = 0;
    for (int k = 0; k < 8; k++) {
        int u = x + nv_dx[k], v = y + nv_dy[k];
        n += u >= 0 && v >= 0 && u < HS_W && v < HS_W && b[v * HS_W + u];
    }
    return n;
}

/* darkness (0 = paper .. 255 = ink) → novice grey query (255 = paper). */
static void nv_degrade(const uint8_t *dark, uint8_t *grey, uint32_t seed)
{
    static uint8_t b[HS_W * HS_W], s[HS_W * HS_W], seen[HS_W * HS_W];
    static int pix[HS_W * HS_W], cstart[HS_W * HS_W + 1];
    for (int i = 0; i < HS_W * HS_W; i++) b[i] = dark[i] >= NV_INK;
    nv_thin(b);
    /* curves without their junctions: every component is a path or a loop */
    for (int y = 0; y < HS_W; y++)
        for (int x = 0; x < HS_W; x++)
            s[y * HS_W + x] = b[y * HS_W + x] && nv_neighbours(b, x, y) <= 2;
    memset(seen, 0, sizeof seen);
    int np = 0, nc = 0;
    for (int pass = 0; pass < 2; pass++)          /* paths from an end, then loops */
        for (int i = 0; i < HS_W * HS_W; i++) {
            if (!s[i] || seen[i] || (pass == 0 && nv_neighbours(s, i % HS_W, i / HS_W) > 1)) continue;
            cstart[nc++] = np;
            int cur = i;
            for (;;) {
                seen[cur] = 1;
                pix[np++] = cur;
                int next = -1, x = cur % HS_W, y = cur / HS_W;
                for (int k = 0; k < 8 && next < 0; k++) {
                    int u = x + nv_dx[k], v = y + nv_dy[k];
                    if (u >= 0 && v >= 0 && u < HS_W && v < HS_W && s[v * HS_W + u] &&
                        !seen[v * HS_W + u])
                        next = v * HS_W + u;
                }
                if (next < 0) break;
                cur = next;
            }
        }
    cstart[nc] = np;

    uint32_t rs = seed * 2654435761u + 99;
    for (int i = 0; i < 3; i++) hs_rand(&rs);
    float wl[4], wp[4];                            /* warp wavelengths, phases */
    for (int k = 0; k < 4; k++) {
        wl[k] = 6.2831853f / (200 + 200 * hs_randf(&rs));
        wp[k] = 6.2831853f * hs_randf(&rs);
    }
    memset(grey, 255, TM_STATIC_HINT_PIXELS);
    for (int c = 0; c < nc; c++) {
        int len = cstart[c + 1] - cstart[c];
        int npieces = (len + NV_PIECE / 2) / NV_PIECE;
        if (npieces < 1) npieces = 1;
        for (int q = 0; q < npieces; q++) {
            int a = cstart[c] + len * q / npieces, e = cstart[c] + len * (q + 1) / npieces;
            float keep = hs_randf(&rs);
            float sx = NV_SHIFT * (2 * hs_randf(&rs) - 1), sy = NV_SHIFT * (2 * hs_randf(&rs) - 1);
            if (e - a < NV_MIN || keep >= NV_KEEP) continue;
            float px = 0, py = 0;
            for (int k = a;; k += NV_VSTEP) {
                if (k > e - 1) k = e - 1;
                float x = (float)(pix[k] % HS_W) + 0.5f, y = (float)(pix[k] / HS_W) + 0.5f;
                float wx = NV_WARP * 0.5f * (sinf(wl[0] * y + wp[0]) + sinf(wl[1] * x + wp[1]));
                float wy = NV_WARP * 0.5f * (sinf(wl[2] * x + wp[2]) + sinf(wl[3] * y + wp[3]));
                float vx = x + wx + sx + NV_WOBBLE * (2 * hs_randf(&rs) - 1);
                float vy = y + wy + sy + NV_WOBBLE * (2 * hs_randf(&rs) - 1);
                if (k > a) hs_line(grey, px, py, vx, vy, 1.0f);
                px = vx; py = vy;
                if (k == e - 1) break;
            }
        }
    }
}

typedef struct {
    double e1, e10, eblend, er, eb, ms, same_label;
    int n, none;
} mq_stats_t;

#define MQ_MAX_CLIPS 64        /* held-out clips broken down (mirrors too) */

/* The clip label of a database image ("" when it has no clip). */
static const char *mq_label(const tm_db_t *db, uint32_t image)
{
    tm_db_image_t info;
    tm_db_clip_t clip;
    if (tm_db_image_get(db, image, &info) || info.clip == TM_DB_NO_CLIP ||
        tm_db_clip_get(db, info.clip, &clip))
        return "";
    return clip.label;
}

/* Lists the clips of db (a mirrored clip with its original) and how many
 * figures each gave. */
static void mq_print_clips(const tm_db_t *db, const char *what)
{
    printf("   %s:", what);
    uint32_t nc = tm_db_clip_count(db), ni = tm_db_image_count(db);
    int first = 1;
    for (uint32_t c = 0; c < nc; c++) {
        tm_db_clip_t clip;
        if (tm_db_clip_get(db, c, &clip) || clip.mirrored) continue;
        uint32_t n = 0;
        for (uint32_t i = 0; i < ni; i++) {
            tm_db_image_t info;
            if (tm_db_image_get(db, i, &info)) continue;
            n += info.clip == c || (info.clip == c + 1 && (tm_db_clip_flags(db, c + 1) & TM_DB_CLIP_MIRRORED));
        }
        printf("%s\n     %s", first ? "" : ",", clip.name);
        if (!strstr(clip.name, clip.label)) printf(" [%s]", clip.label);
        printf(": %u frames at %.0f fps, %u figures", clip.frame_count, clip.fps, n);
        first = 0;
    }
    printf("\n");
}

/* Grey panel into an RGB strip at column x0. */
static void mq_panel(uint8_t *rgb, int strip_w, int x0, const uint8_t *grey)
{
    for (int y = 0; y < HS_W; y++)
        for (int x = 0; x < HS_W; x++)
            memset(&rgb[3 * (y * strip_w + x0 + x)], grey[y * HS_W + x], 3);
}

static void eval_mannequins(const char *dbpath, const char *qpath, int step, int examples,
                            const char *outdir)
{
    static tm_db_t db, qdb;
    if (!dbpath || !qpath) return;
    if (tm_db_open(&db, dbpath, NULL) != TM_DB_OK) {
        printf("\n== Mannequin retrieval: %s; skipped\n", tm_db_message(&db));
        return;
    }
    if (tm_db_open(&qdb, qpath, NULL) != TM_DB_OK) {
        printf("\n== Mannequin retrieval: %s; skipped\n", tm_db_message(&qdb));
        tm_db_close(&db);
        return;
    }
    uint32_t nfig = tm_db_image_count(&db), nall = tm_db_image_count(&qdb);
    pose_t *dbp = calloc(nfig ? nfig : 1, sizeof *dbp);
    const char **dbl = calloc(nfig ? nfig : 1, sizeof *dbl);
    uint32_t nknown = 0;
    for (uint32_t i = 0; i < nfig; i++) {
        tm_db_image_t info;
        tm_db_image_get(&db, i, &info);
        memcpy(dbp[i], info.pose, sizeof(pose_t));
        dbl[i] = mq_label(&db, i);
        nknown += info.pose_known;
    }
    if (step < 1) step = 1;
    int nq = 0;
    for (uint32_t q = 0; q < nall; q += (uint32_t)step) nq++;
    printf("\n== Retrieval on mannequin figures from real motion capture, whole clips held out\n"
           "   (db-builder --mannequins; error = mean joint distance / skeleton height,\n"
           "   translation removed; lower is better)\n");
    mq_print_clips(&qdb, "held out");
    mq_print_clips(&db, "database");
    uint32_t nmir = 0;
    for (uint32_t i = 0; i < nall; i++) {
        tm_db_image_t info;
        if (!tm_db_image_get(&qdb, i, &info)) nmir += info.mirrored;
    }
    printf("   %d queries: %s%u held-out figures (%u views, %u mirrored); database of %u\n"
           "   figures (%u with a pose).  random = mean over every database figure; blend =\n"
           "   the engine's blended pose (tm_static_hint_pose); label = top-1 has the query's\n"
           "   motion label; no-hint = no match (counted as random);\n"
           "   novice = a sparse subset of the edges, thinned to 1-px lines, jittered\n"
           "   (seeded); ms = one whole query\n",
           nq, step == 1 ? "all " : "", nall, tm_db_view_count(&qdb), nmir, nfig, nknown);
    if (step > 1) printf("   (subsampled: every %d-th held-out figure is a query)\n", step);
    printf("  %-8s %-8s %8s %8s %8s %8s %8s %8s %8s %8s\n", "variant", "query", "top-1", "top-10",
           "random", "db-best", "blend", "label", "no-hint", "ms");
    if (!nfig || !nq || nknown < nfig) {
        printf("  (no figures, or figures without poses: nothing to measure)\n");
        goto done;
    }

    static tm_static_hint_t engines[2];
    for (int v = 0; v < 2; v++) {
        tm_static_hint_params_t prm;
        tm_static_hint_params_default(&prm);
        if (v) prm.flags |= TM_STATIC_HINT_FLAG_PAPER;
        params_override(&prm);
        tm_static_hint_init(&engines[v], &db, &prm);
    }
    static mq_stats_t st[2][2], per_clip[MQ_MAX_CLIPS][2][2], per_style[2][2][2];
    memset(st, 0, sizeof st);
    memset(per_style, 0, sizeof per_style);
    memset(per_clip, 0, sizeof per_clip);
    static uint8_t dark[TM_EDGE_PIXELS], tdark[TM_EDGE_PIXELS], query[2][TM_STATIC_HINT_PIXELS], top1[2][TM_STATIC_HINT_PIXELS];
    static uint8_t strip[4 * TM_STATIC_HINT_PIXELS * 3];
    if (examples) mkdir(outdir, 0755);
    int qi = 0, saved = 0, every = examples ? (nq + examples - 1) / examples : 0;
    for (uint32_t q = 0; q < nall; q += (uint32_t)step, qi++) {
        tm_db_image_t info;
        tm_db_image_get(&qdb, q, &info);
        if (!info.pose_known) continue;
        tm_db_image_edges(&qdb, q, dark);
        for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) query[0][i] = (uint8_t)(255 - dark[i]);
        nv_degrade(dark, query[1], q + 1);
        const char *qlabel = mq_label(&qdb, q);
        /* baselines, the same for every variant and query version */
        double er = 0;
        float eb = 1e9f;
        for (uint32_t i = 0; i < nfig; i++) {
            float e = pose_error(dbp[i], info.pose);
            er += e;
            if (e < eb) eb = e;
        }
        er /= nfig;
        for (int v = 0; v < (g_no_paper ? 1 : 2); v++)
            for (int novice = 0; novice < 2; novice++) {
                tm_static_hint_t *h = &engines[v];
                struct timespec t0, t1;
                clock_gettime(CLOCK_MONOTONIC, &t0);
                tm_static_hint_reset(h);
                tm_static_hint_begin_update(h, query[novice], (tm_box_t){ 0, 0, 300, 300 });
                tm_static_hint_finish(h);
                clock_gettime(CLOCK_MONOTONIC, &t1);
                const tm_static_hint_match_t *m;
                int nt = tm_static_hint_top(h, &m);
                mq_stats_t *s = &st[v][novice];
                double ms = (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6;
                /* no match: the engine gives nothing, counted as a random pick */
                float e1 = nt ? pose_error(dbp[m[0].image], info.pose) : (float)er, e10 = 1e9f;
                for (int i = 0; i < nt; i++) {
                    float e = pose_error(dbp[m[i].image], info.pose);
                    if (e < e10) e10 = e;
                }
                if (!nt) e10 = (float)er;
                /* the blended pose the app hands the moving hint (document
                 * units back to query pixels; translation is removed anyway) */
                pose_t blend;
                float ebl = (float)er;
                if (tm_static_hint_pose(h, blend)) {
                    for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
                        blend[j][0] *= TM_STATIC_HINT_DOC_SCALE;
                        blend[j][1] *= TM_STATIC_HINT_DOC_SCALE;
                    }
                    ebl = pose_error(blend, info.pose);
                }
                int same = nt && !strcmp(dbl[m[0].image], qlabel);
                /* the query's drawing style: the builder names stick
                 * figures "stick/…" (db-builder --stick-figures) */
                int stick = info.source && !strncmp(info.source, "stick/", 6);
                mq_stats_t *acc[3] = { s, &per_style[stick][v][novice],
                                       info.clip < MQ_MAX_CLIPS ? &per_clip[info.clip][v][novice] : NULL };
                for (int k = 0; k < 3 && acc[k]; k++) {
                    acc[k]->e1 += e1; acc[k]->e10 += e10; acc[k]->eblend += ebl; acc[k]->er += er; acc[k]->eb += eb;
                    acc[k]->ms += ms; acc[k]->same_label += same;
                    acc[k]->none += !nt;
                    acc[k]->n++;
                }
                if (v == 0) {
                    memset(top1[novice], 255, TM_STATIC_HINT_PIXELS);
                    if (nt && !tm_db_image_edges(&db, m[0].image, tdark))
                        for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) top1[novice][i] = (uint8_t)(255 - tdark[i]);
                }
            }
        if (every && qi % every == 0 && saved < examples) {
            /* clean query | its top-1 | novice query | its top-1 (default engine) */
            mq_panel(strip, 4 * HS_W, 0, query[0]);
            mq_panel(strip, 4 * HS_W, HS_W, top1[0]);
            mq_panel(strip, 4 * HS_W, 2 * HS_W, query[1]);
            mq_panel(strip, 4 * HS_W, 3 * HS_W, top1[1]);
            char out[700];
            snprintf(out, sizeof out, "%s/mannequin_%02d.png", outdir, saved++);
            hs_png_write_rgb(out, strip, 4 * HS_W, HS_W);
        }
    }
    for (int v = 0; v < (g_no_paper ? 1 : 2); v++)
        for (int novice = 0; novice < 2; novice++) {
            const mq_stats_t *s = &st[v][novice];
            int n = s->n ? s->n : 1;
            printf("  %-8s %-8s %8.3f %8.3f %8.3f %8.3f %8.3f %7.0f%% %7.0f%% %8.2f\n",
                   v ? "paper" : "default", novice ? "novice" : "clean", s->e1 / n, s->e10 / n,
                   s->er / n, s->eb / n, s->eblend / n, 100.0 * s->same_label / n,
                   100.0 * s->none / n, s->ms / n);
        }
    if (per_style[1][0][0].n) {
        /* stick-figure queries beside the outline queries of the same poses */
        printf("   by query style (default engine): top-1 / top-10 of clean, novice\n");
        for (int k = 0; k < 2; k++) {
            const mq_stats_t *c = &per_style[k][0][0], *nv = &per_style[k][0][1];
            int nc = c->n ? c->n : 1, nn = nv->n ? nv->n : 1;
            printf("     %-8s %4d q  %.3f / %.3f, %.3f / %.3f\n", k ? "stick" : "outline", c->n,
                   c->e1 / nc, c->e10 / nc, nv->e1 / nn, nv->e10 / nn);
        }
    }
    printf("   by held-out clip: top-1 of default clean / novice, paper clean / novice; random; db-best\n");
    for (uint32_t c = 0; c < tm_db_clip_count(&qdb) && c < MQ_MAX_CLIPS; c++) {
        tm_db_clip_t clip;
        const mq_stats_t (*pc)[2] = per_clip[c];
        if (tm_db_clip_get(&qdb, c, &clip) || !pc[0][0].n) continue;
        printf("     %-44.44s %3d q  %.3f / %.3f, %.3f / %.3f; %.3f; %.3f\n", clip.name, pc[0][0].n,
               pc[0][0].e1 / pc[0][0].n, pc[0][1].e1 / pc[0][1].n, pc[1][0].e1 / pc[1][0].n,
               pc[1][1].e1 / pc[1][1].n, pc[0][0].er / pc[0][0].n, pc[0][0].eb / pc[0][0].n);
    }
    if (saved)
        printf("   examples: %s/mannequin_NN.png (clean query | its top-1 | novice query | its top-1)\n",
               outdir);
done:
    free(dbp);
    free(dbl);
    tm_db_close(&qdb);
    tm_db_close(&db);
}

/* ---- 3. Quick, Draw! ------------------------------------------------------- */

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
    tm_static_hint_init(&g_h, &db, NULL);
    mkdir(outdir, 0755);
    printf("\n== Quick, Draw! yoga through the hint (database %s, %u figures) -> %s/quickdraw_NN.png\n",
           dbpath, tm_db_image_count(&db), outdir);
    static char line[1 << 16];
    static float pts[8192][2];
    static int starts[257];
    static uint8_t rgb[TM_STATIC_HINT_PIXELS * 3];
    int k = 0;
    while (fgets(line, sizeof line, f)) {
        int ns = hs_qd_parse(line, pts, starts, 8192, 256);
        if (!ns) continue;
        memset(g_grey, 255, sizeof g_grey);
        /* 0..255 into the middle 240 px of the canvas */
        for (int s = 0; s < ns; s++)
            for (int i = starts[s]; i + 1 < starts[s + 1]; i++)
                hs_line(g_grey, 30 + pts[i][0] * 240 / 255, 30 + pts[i][1] * 240 / 255,
                        30 + pts[i + 1][0] * 240 / 255, 30 + pts[i + 1][1] * 240 / 255, 2.0f);
        tm_static_hint_reset(&g_h);
        tm_static_hint_begin_update(&g_h, g_grey, (tm_box_t){ 0, 0, 300, 300 });
        tm_static_hint_finish(&g_h);
        const uint8_t *hint = tm_static_hint_image(&g_h);
        for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) {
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
        hs_png_write_rgb(out, rgb, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE);
        const tm_static_hint_match_t *m;
        int nt = tm_static_hint_top(&g_h, &m);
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
    int nfig = 2000, nq = 60, mq_step = 1, mq_examples = 6;
    const char *edges_db = "/tmp/edges.tmdb", *out = "build/eval";
    const char *mq_sdb = NULL, *mq_squeries = NULL;
    const char *mq_db = NULL, *mq_queries = NULL, *loso_edges = NULL, *loso_dbs = NULL, *qd_db = NULL;
    const char *loso_p_edges = NULL, *loso_p_dbs = NULL;
    int only_shadow = 0, n_variants = 2;
    const char *qd = "../shared/data/sketches/quickdraw/yoga_15.ndjson";
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--figures")) nfig = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--queries")) nq = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--edges-db")) edges_db = argv[i + 1];
        else if (!strcmp(argv[i], "--quickdraw")) qd = argv[i + 1];
        else if (!strcmp(argv[i], "--out")) out = argv[i + 1];
        else if (!strcmp(argv[i], "--mq-db")) mq_db = argv[i + 1];
        else if (!strcmp(argv[i], "--list-cap")) g_list_cap = (uint32_t)atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--match-min")) g_match_min = (uint32_t)atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--match-cap")) g_match_cap = (uint32_t)atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--paper")) g_no_paper = !atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--rescore")) g_extra_flags |= atoi(argv[i + 1]) ? 0u : TM_STATIC_HINT_FLAG_NO_RESCORE;
        else if (!strcmp(argv[i], "--any-offset")) g_extra_flags |= atoi(argv[i + 1]) ? TM_STATIC_HINT_FLAG_ANY_OFFSET : 0u;
        else if (!strcmp(argv[i], "--mq-queries")) mq_queries = argv[i + 1];
        else if (!strcmp(argv[i], "--mq-stick-db")) mq_sdb = argv[i + 1];
        else if (!strcmp(argv[i], "--mq-stick-queries")) mq_squeries = argv[i + 1];
        else if (!strcmp(argv[i], "--mq-step")) mq_step = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--mq-examples")) mq_examples = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--loso-edges")) loso_edges = argv[i + 1];
        else if (!strcmp(argv[i], "--loso-dbs")) loso_dbs = argv[i + 1];
        else if (!strcmp(argv[i], "--qd-db")) qd_db = argv[i + 1];
        else if (!strcmp(argv[i], "--loso-person-edges")) loso_p_edges = argv[i + 1];
        else if (!strcmp(argv[i], "--loso-person-dbs")) loso_p_dbs = argv[i + 1];
        else if (!strcmp(argv[i], "--shadow-each")) eval_shadow_each = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--only")) only_shadow = !strcmp(argv[i + 1], "shadow");
        else if (!strcmp(argv[i], "--shadow-variants")) n_variants = atoi(argv[i + 1]) == 1 ? 1 : 2;
    }
    if (!only_shadow) {
        eval_retrieval(nfig, nq);
        eval_mannequins(mq_db, mq_queries, mq_step, mq_examples, out);
        if (mq_sdb && mq_squeries) {
            /* outlines and stick figures in the database and the queries;
             * the default engine only (the table breaks it down by style) */
            printf("\n   (with stick figures: db-builder --stick-figures in both databases)");
            int no_paper = g_no_paper;
            g_no_paper = 1;
            eval_mannequins(mq_sdb, mq_squeries, mq_step, 0, out);
            g_no_paper = no_paper;
        }
        eval_quickdraw(qd, edges_db, out);
    }
    static const unsigned flags[] = { 0, TM_STATIC_HINT_FLAG_ANY_OFFSET };
    static const char *const names[] = { "default", "any-offset" };
    if (loso_edges && loso_dbs) eval_shadow_loso(loso_edges, loso_dbs, "photo", out, flags, names, n_variants);
    /* the person's edges alone in the databases: the raw photos' edges as
     * queries, then the person-only edges as queries */
    if (loso_edges && loso_p_dbs)
        eval_shadow_loso(loso_edges, loso_p_dbs, "photo-vs-person", out, flags, names, n_variants);
    if (loso_p_edges && loso_p_dbs)
        eval_shadow_loso(loso_p_edges, loso_p_dbs, "person", out, flags, names, n_variants);
    if (qd_db) eval_shadow_drawings(qd, qd_db, "quickdraw-mq", out, flags, names, n_variants);
    eval_shadow_drawings(qd, edges_db, "quickdraw-edges", out, flags, names, n_variants);
    return 0;
}
