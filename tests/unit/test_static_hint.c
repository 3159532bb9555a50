/* test_static_hint.c — the static pose hint engine (shadow/static_hint.h,
 * design §4.1).
 *
 * A synthetic database of stick figures with known poses is written through
 * the real writer (tests/eval/hint_support.h), so every test but the last
 * runs without shared data: retrieval of a database figure (exact, shifted,
 * partial), incremental update = from-scratch query, undo restores the
 * votes exactly, slices = one big step and stay in budget, a blank canvas
 * gives no hint, a full vote table is reported and recovered, no heap
 * allocation during a query, the pose behind the hint.  The last test
 * indexes the authors' edge images from ../shared/data. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tm_test.h"
#include "alloc_count.h"
#include "../eval/hint_support.h"

#include "doc/doc.h"
#include "shadow/static_hint.h"
#include "io/hintdb_writer.h"

#define N_SYNTH 80

static tm_db_t g_db;
static char g_db_path[512];
static tm_static_hint_t g_a, g_b;
static uint8_t g_grey[TM_STATIC_HINT_PIXELS];
static tm_doc_t g_doc;

static int setup(void **state)
{
    (void)state;
    snprintf(g_db_path, sizeof g_db_path, "%s/synth.tmdb", tm_test_tmpdir("static_hint"));
    if (hs_db_synthetic(g_db_path, N_SYNTH) != TM_DB_OK) return -1;
    if (tm_db_open(&g_db, g_db_path, NULL) != TM_DB_OK) return -1;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    tm_db_close(&g_db);
    return 0;
}

static const tm_box_t k_all = { 0, 0, TM_STATIC_HINT_SIZE, TM_STATIC_HINT_SIZE };

static void query_grey(tm_static_hint_t *h, const uint8_t *grey)
{
    tm_static_hint_reset(h);
    tm_static_hint_begin_update(h, grey, k_all);
    tm_static_hint_finish(h);
}

static void figure_grey(uint8_t *grey, int seed, float ox, float oy, float part)
{
    float pose[TM_DB_POSE_JOINTS][2];
    hs_figure_pose((uint32_t)seed, pose);
    memset(grey, 255, TM_STATIC_HINT_PIXELS);
    hs_figure_draw(grey, (const float (*)[2])pose, ox, oy, 2.0f, part);
}

static int rank_of(const tm_static_hint_t *h, uint32_t image)
{
    const tm_static_hint_match_t *m;
    int n = tm_static_hint_top(h, &m);
    for (int i = 0; i < n; i++)
        if (m[i].image == image) return i;
    return -1;
}

static void assert_same_result(const tm_static_hint_t *a, const tm_static_hint_t *b)
{
    assert_true(tm_static_hint_votes_equal(a, b));
    const tm_static_hint_match_t *ma, *mb;
    int na = tm_static_hint_top(a, &ma), nb = tm_static_hint_top(b, &mb);
    assert_int_equal(na, nb);
    for (int i = 0; i < na; i++) {
        assert_int_equal(ma[i].image, mb[i].image);
        assert_int_equal(ma[i].score, mb[i].score);
        assert_int_equal(ma[i].tx, mb[i].tx);
        assert_int_equal(ma[i].ty, mb[i].ty);
        assert_int_equal(ma[i].ax, mb[i].ax);
        assert_int_equal(ma[i].ay, mb[i].ay);
    }
    const uint8_t *ha = tm_static_hint_image(a), *hb = tm_static_hint_image(b);
    assert_true((ha == NULL) == (hb == NULL));
    if (ha) assert_memory_equal(ha, hb, TM_STATIC_HINT_PIXELS);
}

static void test_blank_canvas_no_hint(void **state)
{
    (void)state;
    assert_int_equal(tm_static_hint_init(&g_a, &g_db, NULL), TM_STATIC_HINT_OK);
    memset(g_grey, 255, sizeof g_grey);
    query_grey(&g_a, g_grey);
    const tm_static_hint_match_t *m;
    assert_int_equal(tm_static_hint_top(&g_a, &m), 0);
    assert_null(tm_static_hint_image(&g_a));
    float pose[TM_DB_POSE_JOINTS][2];
    assert_int_equal(tm_static_hint_pose(&g_a, pose), 0);
    assert_int_equal(g_a.n_vote_used, 0);
}

static void test_retrieves_database_figure(void **state)
{
    (void)state;
    tm_static_hint_init(&g_a, &g_db, NULL);
    int top1 = 0, top10 = 0, shifted10 = 0, partial10 = 0;
    for (int s = 0; s < 20; s++) {
        figure_grey(g_grey, s, 0, 0, 1.0f);
        query_grey(&g_a, g_grey);
        top1 += rank_of(&g_a, (uint32_t)s) == 0;
        top10 += rank_of(&g_a, (uint32_t)s) >= 0;
        const tm_static_hint_match_t *m;
        tm_static_hint_top(&g_a, &m);
        if (rank_of(&g_a, (uint32_t)s) == 0) {
            assert_int_equal(m[0].tx, 0);
            assert_int_equal(m[0].ty, 0);
            assert_true(abs(m[0].ax) <= 2 && abs(m[0].ay) <= 2);
        }
        /* drawn elsewhere on the canvas, and only part of it */
        figure_grey(g_grey, s, 23, -17, 1.0f);
        query_grey(&g_a, g_grey);
        shifted10 += rank_of(&g_a, (uint32_t)s) >= 0;
        if (rank_of(&g_a, (uint32_t)s) == 0) {
            tm_static_hint_top(&g_a, &m);
            /* a database pixel p shows query pixel p − a: a = −(23, −17) */
            assert_true(abs(m[0].ax + 23) <= 3 && abs(m[0].ay - 17) <= 3);
        }
        figure_grey(g_grey, s, 0, 0, 0.6f);
        query_grey(&g_a, g_grey);
        partial10 += rank_of(&g_a, (uint32_t)s) >= 0;
    }
    print_message("synthetic: top-1 %d/20, top-10 %d/20, shifted top-10 %d/20, partial top-10 %d/20\n",
                  top1, top10, shifted10, partial10);
    assert_int_equal(top1, 20);
    assert_true(shifted10 >= 18);
    assert_true(partial10 >= 16);
}

/* Adds a pen stroke along a polyline of doc points; returns its id. */
static tm_stroke_id_t doc_stroke(const float (*pts)[2], int n)
{
    tm_sample_t s = { pts[0][0], pts[0][1], 1.0f, 0 };
    assert_int_equal(tm_doc_draw_begin(&g_doc, s, 4.0f), TM_DOC_OK);
    for (int i = 1; i < n; i++) {
        /* dense samples like a pen */
        for (int k = 1; k <= 8; k++) {
            float t = (float)k / 8;
            tm_sample_t q = { pts[i - 1][0] + t * (pts[i][0] - pts[i - 1][0]),
                              pts[i - 1][1] + t * (pts[i][1] - pts[i - 1][1]), 1.0f,
                              (uint32_t)(i * 8 + k) };
            int added;
            tm_doc_draw_add(&g_doc, q, &added);
        }
    }
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_draw_end(&g_doc, &id), TM_DOC_OK);
    return id;
}

/* The bones of synthetic figure `seed` as document strokes (doc = 2 × px). */
static int figure_strokes(int seed, float out[TM_BONE_COUNT][2][2])
{
    float pose[TM_DB_POSE_JOINTS][2];
    hs_figure_pose((uint32_t)seed, pose);
    int n = 0;
    for (int b = 0; b < TM_BONE_COUNT; b++) {
        int c = tm_skeleton_bones[b].child, p = tm_skeleton_bones[b].parent;
        out[n][0][0] = 2 * pose[p][0]; out[n][0][1] = 2 * pose[p][1];
        out[n][1][0] = 2 * pose[c][0]; out[n][1][1] = 2 * pose[c][1];
        n++;
    }
    return n;
}

static void test_incremental_equals_scratch_and_undo(void **state)
{
    (void)state;
    tm_doc_init(&g_doc);
    tm_static_hint_init(&g_a, &g_db, NULL);
    tm_static_hint_init(&g_b, &g_db, NULL);
    float bones[TM_BONE_COUNT][2][2];
    int nb = figure_strokes(7, bones);
    memset(g_grey, 255, sizeof g_grey);
    for (int i = 0; i < nb; i++) {
        tm_stroke_id_t id = doc_stroke((const float (*)[2])bones[i], 2);
        const tm_stroke_t *st = tm_doc_stroke_c(&g_doc, id);
        assert_non_null(st);
        tm_box_t r = tm_static_hint_rect_from_doc(st->bbox);
        const tm_frame_t *f = tm_doc_frame_at_c(&g_doc, g_doc.cur);
        tm_static_hint_render_query_rect(&g_doc, f, r, g_grey);
        tm_static_hint_begin_update(&g_a, g_grey, r);
        tm_static_hint_finish(&g_a);
        if (i == 5 || i == nb - 1) {
            static uint8_t full[TM_STATIC_HINT_PIXELS];
            tm_static_hint_render_query(&g_doc, f, full);
            assert_memory_equal(full, g_grey, sizeof full);
            query_grey(&g_b, full);
            assert_same_result(&g_a, &g_b);
        }
    }
    /* the incremental updates re-described only touched patches */
    assert_true(g_a.stats.patches_described < (uint32_t)nb * TM_STATIC_HINT_QPATCHES / 2);
    assert_int_equal(rank_of(&g_a, 7), 0);

    /* a stroke added and undone restores the votes exactly */
    float extra[2][2] = { { 100, 520 }, { 220, 430 } };
    tm_stroke_id_t id = doc_stroke((const float (*)[2])extra, 2);
    float bb[4];
    memcpy(bb, tm_doc_stroke_c(&g_doc, id)->bbox, sizeof bb);
    tm_box_t r = tm_static_hint_rect_from_doc(bb);
    const tm_frame_t *f = tm_doc_frame_at_c(&g_doc, g_doc.cur);
    tm_static_hint_render_query_rect(&g_doc, f, r, g_grey);
    tm_static_hint_begin_update(&g_a, g_grey, r);
    tm_static_hint_finish(&g_a);
    assert_false(tm_static_hint_votes_equal(&g_a, &g_b));
    assert_int_equal(tm_doc_undo(&g_doc), TM_DOC_OK);
    f = tm_doc_frame_at_c(&g_doc, g_doc.cur);
    tm_static_hint_render_query_rect(&g_doc, f, r, g_grey);
    tm_static_hint_begin_update(&g_a, g_grey, r);
    tm_static_hint_finish(&g_a);
    assert_same_result(&g_a, &g_b);
}

/* Votes are cast only within the reach (±30 px, design §4.1): the default
 * engine's votes are exactly the unbounded engine's in the bins around
 * zero translation, and none elsewhere. */
typedef struct {
    const tm_static_hint_t *other;
    int reach_bins, in_reach, checked;
} reach_ctx_t;

static void reach_visit(void *ctx, uint32_t image, int bx, int by, int32_t v)
{
    reach_ctx_t *c = ctx;
    int inside = abs(bx - 16) <= c->reach_bins && abs(by - 16) <= c->reach_bins;
    c->in_reach += inside;
    if (inside) assert_int_equal(tm_static_hint_vote(c->other, image, bx, by), v);
    c->checked++;
}

static void test_votes_within_reach(void **state)
{
    (void)state;
    tm_static_hint_params_t pa, pb;
    tm_static_hint_params_default(&pa);
    tm_static_hint_params_default(&pb);
    pb.flags |= TM_STATIC_HINT_FLAG_ANY_OFFSET;
    tm_static_hint_init(&g_a, &g_db, &pa);
    tm_static_hint_init(&g_b, &g_db, &pb);
    figure_grey(g_grey, 7, 9, -4, 0.8f);
    query_grey(&g_a, g_grey);
    query_grey(&g_b, g_grey);
    int r = (int)(pa.vote_reach / TM_STATIC_HINT_BIN_PX);
    /* every bounded vote is in reach and equals the unbounded one */
    reach_ctx_t ca = { &g_b, r, 0, 0 };
    tm_static_hint_votes_each(&g_a, reach_visit, &ca);
    assert_true(ca.checked > 0);
    assert_int_equal(ca.in_reach, ca.checked);
    /* and every unbounded vote in reach is there: the unbounded engine
     * also votes farther out */
    reach_ctx_t cb = { &g_a, r, 0, 0 };
    tm_static_hint_votes_each(&g_b, reach_visit, &cb);
    assert_int_equal(cb.in_reach, ca.checked);
    assert_true(cb.checked > cb.in_reach);
    print_message("reach: %d votes in ±%u px, %d without the bound\n", ca.checked, pa.vote_reach, cb.checked);
}

/* The shadow's strongest lines reach the shadow strength. */
static void test_shadow_strength(void **state)
{
    (void)state;
    static uint8_t full[TM_STATIC_HINT_PIXELS];
    for (int k = 0; k < 2; k++) {
        tm_static_hint_params_t p;
        tm_static_hint_params_default(&p);
        if (k) p.shadow_strength = 128;
        tm_static_hint_init(&g_a, &g_db, &p);
        figure_grey(g_grey, 7, 0, 0, 1.0f);
        query_grey(&g_a, g_grey);
        const uint8_t *h = tm_static_hint_image(&g_a);
        assert_non_null(h);
        int mx = 0;
        long dark = 0;
        for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++)
            if (h[i] > mx) mx = h[i];
        for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) dark += h[i] >= mx / 2;
        assert_int_equal(mx, k ? 128 : TM_STATIC_HINT_SHADOW_STRENGTH);
        /* more than a few pixels are at the strongest half: a quantile
         * sets the level, not one pixel */
        assert_true(dark > 200);
        if (!k) memcpy(full, h, sizeof full);
        else
            for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) assert_true(abs(h[i] * 255 - full[i] * 128) <= 2 * 255);
    }
}

/* The hashed pair counter (databases too large for the direct one) counts
 * the same shared sketches: a full query and an incremental stroke give
 * the same votes, matches and shadow either way. */
static void test_hashed_pairs_equal_direct(void **state)
{
    (void)state;
    tm_static_hint_params_t hp;
    tm_static_hint_params_default(&hp);
    hp.flags |= TM_STATIC_HINT_FLAG_PAIR_HASH;
    tm_static_hint_init(&g_a, &g_db, NULL);
    tm_static_hint_init(&g_b, &g_db, &hp);
    assert_true(g_a.pair_direct);
    assert_false(g_b.pair_direct);
    figure_grey(g_grey, 11, 0, 0, 1.0f);
    query_grey(&g_a, g_grey);
    query_grey(&g_b, g_grey);
    assert_true(g_a.stats.votes_cast > 0);
    assert_same_result(&g_a, &g_b);
    /* one more stroke, folded in incrementally by both */
    static uint8_t with[TM_STATIC_HINT_PIXELS];
    memcpy(with, g_grey, sizeof with);
    hs_line(with, 110, 200, 180, 150, 2.0f);
    tm_box_t r = { 105, 145, 185, 205 };
    tm_static_hint_begin_update(&g_a, with, r);
    tm_static_hint_finish(&g_a);
    tm_static_hint_begin_update(&g_b, with, r);
    tm_static_hint_finish(&g_b);
    assert_same_result(&g_a, &g_b);
}

/* Rescoring gives a candidate exactly the vote it would hold without a
 * stop-list: against an engine that visits every list (same weights, no
 * rescoring), on a query whose lists a tight stop-list cuts. */
static void test_rescore_is_the_unstopped_vote(void **state)
{
    (void)state;
    tm_static_hint_params_t pa, pb;
    tm_static_hint_params_default(&pa);
    pa.list_cap = 6;
    tm_static_hint_params_default(&pb);
    pb.list_cap = UINT32_MAX;
    pb.flags |= TM_STATIC_HINT_FLAG_NO_RESCORE;
    tm_static_hint_init(&g_a, &g_db, &pa);
    tm_static_hint_init(&g_b, &g_db, &pb);
    assert_true(g_a.rescore);
    assert_false(g_b.rescore);
    figure_grey(g_grey, 7, 9, -4, 0.8f);
    query_grey(&g_a, g_grey);
    query_grey(&g_b, g_grey);
    assert_true(g_a.stats.lists_stopped > 0);
    assert_int_equal(g_b.stats.lists_stopped, 0);
    assert_true(g_a.stats.candidates_rescored > TM_STATIC_HINT_TOP);
    int undercounted = 0, bins = 0;
    for (int i = 0; i < g_a.n_rank; i++) {
        const tm_static_hint_match_t *m = &g_a.rank[i];
        int bx0 = (m->tx + 240) / TM_STATIC_HINT_BIN_PX, by0 = (m->ty + 240) / TM_STATIC_HINT_BIN_PX;
        /* the rescored score is the unstopped vote of its bin */
        assert_int_equal(m->score, tm_static_hint_vote(&g_b, m->image, bx0, by0));
        for (int dy = -2; dy <= 2; dy++)
            for (int dx = -2; dx <= 2; dx++) {
                int bx = bx0 + dx, by = by0 + dy;
                int32_t want = tm_static_hint_vote(&g_b, m->image, bx, by);
                assert_int_equal(tm_static_hint_rescore_bin(&g_a, m->image, bx, by), want);
                undercounted += tm_static_hint_vote(&g_a, m->image, bx, by) < want;
                bins++;
            }
    }
    print_message("rescoring: %d candidates, %d of %d bins undercounted by the stop-list\n",
                  g_a.n_rank, undercounted, bins);
    assert_true(undercounted > 0);
    /* the top is the best of the candidates by the rescored score */
    const tm_static_hint_match_t *m;
    int n = tm_static_hint_top(&g_a, &m);
    assert_int_equal(n, TM_STATIC_HINT_TOP);
    for (int i = 0; i < g_a.n_rank; i++) {
        int in_top = 0;
        for (int j = 0; j < TM_STATIC_HINT_TOP; j++) in_top |= g_a.top[j].image == g_a.rank[i].image;
        if (!in_top) assert_true(g_a.rank[i].score <= g_a.top[TM_STATIC_HINT_TOP - 1].score);
    }
}

/* Ranking (a heap of the best images with a position map) against a plain
 * reference over every vote: the best bin of each image, ordered by score,
 * then lower image, then lower bin. */
typedef struct { int32_t best[N_SYNTH]; int bin[N_SYNTH]; } best_bins_t;

static void best_bin_each(void *ctx, uint32_t image, int bx, int by, int32_t v)
{
    best_bins_t *b = ctx;
    int bin = by * TM_STATIC_HINT_TBINS + bx;
    if (image >= N_SYNTH) return;
    if (v > b->best[image] || (v == b->best[image] && bin < b->bin[image])) {
        b->best[image] = v;
        b->bin[image] = bin;
    }
}

static void test_ranking_is_the_best_bins(void **state)
{
    (void)state;
    tm_static_hint_params_t pb;
    tm_static_hint_params_default(&pb);
    pb.flags |= TM_STATIC_HINT_FLAG_NO_RESCORE;
    tm_static_hint_init(&g_a, &g_db, NULL);
    tm_static_hint_init(&g_b, &g_db, &pb);
    int cut = 0;
    for (int q = 0; q < 3; q++) {
        figure_grey(g_grey, 3 + 5 * q, 6.0f * q, -5.0f * q, 1.0f - 0.2f * q);
        query_grey(&g_a, g_grey);
        query_grey(&g_b, g_grey);
        static best_bins_t b;
        memset(&b, 0, sizeof b);
        tm_static_hint_votes_each(&g_b, best_bin_each, &b);
        /* the reference order */
        int order[N_SYNTH], n = 0;
        for (int i = 0; i < N_SYNTH; i++)
            if (b.best[i] > 0) order[n++] = i;
        for (int i = 1; i < n; i++)
            for (int j = i; j > 0; j--) {
                int x = order[j - 1], y = order[j];
                if (b.best[y] > b.best[x] || (b.best[y] == b.best[x] && y < x)) {
                    order[j - 1] = y; order[j] = x;
                } else break;
            }
        assert_true(n > TM_STATIC_HINT_TOP);
        /* without rescoring the top 10 are the first ten, with their bins */
        assert_int_equal(g_b.n_top, TM_STATIC_HINT_TOP);
        for (int i = 0; i < TM_STATIC_HINT_TOP; i++) {
            assert_int_equal(g_b.top[i].image, order[i]);
            assert_int_equal(g_b.top[i].score, b.best[order[i]]);
            assert_int_equal((g_b.top[i].ty + 240) / TM_STATIC_HINT_BIN_PX * TM_STATIC_HINT_TBINS +
                             (g_b.top[i].tx + 240) / TM_STATIC_HINT_BIN_PX, b.bin[order[i]]);
        }
        /* with it, the candidates are the first K images that hold at
         * least 1/TM_STATIC_HINT_CANDIDATE_SHARE of the best one's votes */
        int32_t share = (b.best[order[0]] + TM_STATIC_HINT_CANDIDATE_SHARE - 1) / TM_STATIC_HINT_CANDIDATE_SHARE;
        int k = 0;
        while (k < n && k < TM_STATIC_HINT_CANDIDATES && b.best[order[k]] >= share) k++;
        print_message("ranking: %d images voted, %d hold the share of the best\n", n, k);
        cut += k < n;
        assert_int_equal(g_a.n_rank, k);
        for (int i = 0; i < k; i++) {
            int found = 0;
            for (int j = 0; j < g_a.n_rank; j++) found |= (int)g_a.rank[j].image == order[i];
            assert_true(found);
        }
    }
    assert_true(cut > 0);          /* the share did cut somewhere */
}

static void test_slices_equal_one_step(void **state)
{
    (void)state;
    tm_static_hint_init(&g_a, &g_db, NULL);
    tm_static_hint_init(&g_b, &g_db, NULL);
    figure_grey(g_grey, 11, 5, 9, 1.0f);
    query_grey(&g_b, g_grey);
    const uint32_t budgets[] = { TM_STATIC_HINT_ITEM_MAX_UNITS, 4200, TM_STATIC_HINT_SLICE_UNITS };
    for (size_t k = 0; k < sizeof budgets / sizeof budgets[0]; k++) {
        tm_static_hint_reset(&g_a);
        tm_static_hint_begin_update(&g_a, g_grey, k_all);
        int slices = 0;
        for (;;) {
            int done = tm_static_hint_step(&g_a, budgets[k]);
            slices++;
            assert_true(g_a.stats.last_slice_units <= budgets[k]);
            if (done) break;
            assert_true(slices < 100000);
        }
        assert_true(slices > 1);
        assert_same_result(&g_a, &g_b);
    }
    /* a second update arriving mid-way is merged */
    figure_grey(g_grey, 12, 0, 0, 1.0f);
    tm_static_hint_reset(&g_a);
    tm_static_hint_begin_update(&g_a, g_grey, k_all);
    tm_static_hint_step(&g_a, 1500);
    hs_line(g_grey, 20, 20, 80, 60, 2);
    tm_static_hint_begin_update(&g_a, g_grey, (tm_box_t){ 15, 15, 85, 65 });
    tm_static_hint_finish(&g_a);
    query_grey(&g_b, g_grey);
    assert_same_result(&g_a, &g_b);
}

/* A slot per (image, bin) (this database is small enough) and the hashed
 * table give the same votes, matches and shadow, from scratch and after a
 * stroke and its undo. */
static void test_dense_votes_equal_hashed(void **state)
{
    (void)state;
    tm_static_hint_params_t hp;
    tm_static_hint_params_default(&hp);
    hp.vote_capacity = 1u << 16;       /* fewer slots than (image, bin) pairs */
    tm_static_hint_init(&g_a, &g_db, NULL);
    tm_static_hint_init(&g_b, &g_db, &hp);
    assert_true(g_a.vote_dense);
    assert_false(g_b.vote_dense);
    figure_grey(g_grey, 13, -8, 5, 1.0f);
    query_grey(&g_a, g_grey);
    query_grey(&g_b, g_grey);
    assert_int_equal(tm_static_hint_status(&g_b), TM_STATIC_HINT_OK);
    assert_true(g_a.stats.votes_cast > 1000);
    assert_same_result(&g_a, &g_b);
    static uint8_t with[TM_STATIC_HINT_PIXELS];
    memcpy(with, g_grey, sizeof with);
    hs_line(with, 90, 60, 200, 240, 2.0f);
    tm_box_t r = { 85, 55, 205, 245 };
    for (int k = 0; k < 2; k++) {
        const uint8_t *img = k ? g_grey : with;
        tm_static_hint_begin_update(&g_a, img, r);
        tm_static_hint_finish(&g_a);
        tm_static_hint_begin_update(&g_b, img, r);
        tm_static_hint_finish(&g_b);
        assert_same_result(&g_a, &g_b);
    }
}

static void test_vote_table_full(void **state)
{
    (void)state;
    tm_static_hint_params_t p;
    tm_static_hint_params_default(&p);
    p.vote_capacity = 256;
    tm_static_hint_init(&g_a, &g_db, &p);
    figure_grey(g_grey, 3, 0, 0, 1.0f);
    query_grey(&g_a, g_grey);
    assert_int_equal(tm_static_hint_status(&g_a), TM_STATIC_HINT_VOTES_FULL);
    assert_true(g_a.stats.votes_dropped > 0);
    assert_true(g_a.n_vote_used <= 256);
    /* a small stroke: the next update rebuilds (and is still full) */
    hs_line(g_grey, 20, 20, 40, 30, 2);
    tm_static_hint_begin_update(&g_a, g_grey, (tm_box_t){ 15, 15, 45, 35 });
    tm_static_hint_finish(&g_a);
    assert_true(g_a.stats.rebuilds >= 1);
    assert_int_equal(tm_static_hint_status(&g_a), TM_STATIC_HINT_VOTES_FULL);
    /* with room again (a blank canvas), the condition clears */
    memset(g_grey, 255, sizeof g_grey);
    tm_static_hint_begin_update(&g_a, g_grey, k_all);
    tm_static_hint_finish(&g_a);
    assert_int_equal(tm_static_hint_status(&g_a), TM_STATIC_HINT_OK);
    assert_int_equal(g_a.n_vote_used, 0);
}

static void test_no_heap_during_query(void **state)
{
    (void)state;
    if (!alloc_count_available()) skip();
    tm_static_hint_init(&g_a, &g_db, NULL);
    figure_grey(g_grey, 5, 0, 0, 1.0f);
    alloc_count_arm();
    tm_static_hint_reset(&g_a);
    tm_static_hint_begin_update(&g_a, g_grey, k_all);
    while (!tm_static_hint_step(&g_a, TM_STATIC_HINT_SLICE_UNITS)) {}
    hs_line(g_grey, 200, 30, 260, 90, 2);
    tm_static_hint_begin_update(&g_a, g_grey, (tm_box_t){ 195, 25, 265, 95 });
    tm_static_hint_finish(&g_a);
    alloc_count_disarm();
    assert_int_equal(alloc_count_get(), 0);
    assert_non_null(tm_static_hint_image(&g_a));
}

static void test_hint_and_pose(void **state)
{
    (void)state;
    tm_static_hint_init(&g_a, &g_db, NULL);
    float pose[TM_DB_POSE_JOINTS][2];
    hs_figure_pose(9, pose);
    figure_grey(g_grey, 9, 10, 4, 1.0f);
    query_grey(&g_a, g_grey);
    const uint8_t *img = tm_static_hint_image(&g_a);
    assert_non_null(img);
    /* the shadow is strong on the figure's lines, faint far from them */
    int x = (int)(pose[TM_JOINT_SPINE][0] + pose[TM_JOINT_ROOT][0]) / 2 + 10;
    int y = (int)(pose[TM_JOINT_SPINE][1] + pose[TM_JOINT_ROOT][1]) / 2 + 4;
    int on = 0;
    for (int dx = -2; dx <= 2; dx++) if (img[y * TM_STATIC_HINT_SIZE + x + dx] > on) on = img[y * TM_STATIC_HINT_SIZE + x + dx];
    assert_true(on > 60);
    assert_true(img[5 * TM_STATIC_HINT_SIZE + 5] < 10);
    float got[TM_DB_POSE_JOINTS][2];
    assert_int_equal(tm_static_hint_pose(&g_a, got), 1);
    /* the blended pose sits on the drawn figure (doc units = 2 × px) */
    float err = 0;
    for (int j = 0; j < TM_DB_POSE_JOINTS; j++)
        err += hypotf(got[j][0] - 2 * (pose[j][0] + 10), got[j][1] - 2 * (pose[j][1] + 4));
    err /= TM_DB_POSE_JOINTS;
    print_message("pose: mean joint distance %.1f doc units\n", err);
    assert_true(err < 40);
}

static void test_shared_edge_images(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    const char *dir = tm_test_shared_path("images/tracemove-edges");
    DIR *d = opendir(dir);
    assert_non_null(d);
    static char names[600][256];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < 600)
        if (strstr(e->d_name, ".png")) snprintf(names[n++], sizeof names[0], "%.250s", e->d_name);
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], (int (*)(const void *, const void *))strcmp);
    /* every third image keeps the test short */
    static char path[512], dbp[512];
    snprintf(dbp, sizeof dbp, "%s/edges.tmdb", tm_test_tmpdir("static_hint_edges"));
    static tm_edgemap_t em;
    static tm_edgemap_work_t ew;
    static tm_bice_work_t bw;
    static tm_minhash_t mh;
    tm_edgemap_work_init(&ew);
    tm_bice_work_init(&bw);
    tm_minhash_init(&mh, TM_MINHASH_SEED);
    tm_db_writer_t *w;
    tm_db_writer_params_t prm = { 12 };
    assert_int_equal(tm_db_writer_open(&w, dbp, &prm), TM_DB_OK);
    int used[200], nu = 0;
    for (int i = 0; i < n && nu < 200; i += 3) {
        snprintf(path, sizeof path, "%.300s/%.200s", dir, names[i]);
        if (hs_png_read_grey(path, g_grey)) continue;
        assert_int_equal(hs_db_add(w, g_grey, names[i], (uint32_t)i, NULL, &em, &ew, &bw, &mh), TM_DB_OK);
        used[nu++] = i;
    }
    assert_int_equal(tm_db_writer_finish(w, NULL, 0), TM_DB_OK);
    static tm_db_t db;
    assert_int_equal(tm_db_open(&db, dbp, NULL), TM_DB_OK);
    tm_static_hint_init(&g_a, &db, NULL);
    int top1 = 0, jit10 = 0, tried = 0;
    uint32_t s = 99;
    for (int k = 0; k < nu; k += 10) {
        snprintf(path, sizeof path, "%.300s/%.200s", dir, names[used[k]]);
        assert_int_equal(hs_png_read_grey(path, g_grey), 0);
        query_grey(&g_a, g_grey);
        top1 += rank_of(&g_a, (uint32_t)k) == 0;
        /* a little jitter: shifted by a few pixels, a random 70 % of the
         * dark pixels kept */
        static uint8_t j[TM_STATIC_HINT_PIXELS];
        memset(j, 255, sizeof j);
        int ox = (int)(hs_rand(&s) % 7) - 3, oy = (int)(hs_rand(&s) % 7) - 3;
        for (int y = 0; y < TM_STATIC_HINT_SIZE; y++)
            for (int x = 0; x < TM_STATIC_HINT_SIZE; x++) {
                int sx = x - ox, sy = y - oy;
                if (sx < 0 || sy < 0 || sx >= TM_STATIC_HINT_SIZE || sy >= TM_STATIC_HINT_SIZE) continue;
                uint8_t v = g_grey[sy * TM_STATIC_HINT_SIZE + sx];
                if (v < 200 && (hs_rand(&s) % 10) < 7) j[y * TM_STATIC_HINT_SIZE + x] = v;
            }
        query_grey(&g_a, j);
        jit10 += rank_of(&g_a, (uint32_t)k) >= 0;
        tried++;
    }
    print_message("edge images (%d indexed): top-1 %d/%d unjittered, top-10 %d/%d jittered\n",
                  nu, top1, tried, jit10, tried);
    assert_int_equal(top1, tried);
    assert_true(jit10 * 10 >= tried * 8);
    tm_db_close(&db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_blank_canvas_no_hint),
        cmocka_unit_test(test_retrieves_database_figure),
        cmocka_unit_test(test_incremental_equals_scratch_and_undo),
        cmocka_unit_test(test_hashed_pairs_equal_direct),
        cmocka_unit_test(test_votes_within_reach),
        cmocka_unit_test(test_shadow_strength),
        cmocka_unit_test(test_rescore_is_the_unstopped_vote),
        cmocka_unit_test(test_ranking_is_the_best_bins),
        cmocka_unit_test(test_slices_equal_one_step),
        cmocka_unit_test(test_dense_votes_equal_hashed),
        cmocka_unit_test(test_vote_table_full),
        cmocka_unit_test(test_no_heap_during_query),
        cmocka_unit_test(test_hint_and_pose),
        cmocka_unit_test(test_shared_edge_images),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
