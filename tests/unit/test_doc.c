/* test_doc.c — the document model: pools and their full condition, the
 * Bézier fit's error bound, eraser splits, undo/redo (with state kept by
 * another module: NOTE steps), frames, and every finished stroke bounded
 * to the page plus a margin. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "doc/bezier.h"
#include "doc/doc.h"

static tm_doc_t doc;

static void check_consistent(void)
{
    char why[256];
    if (tm_doc_check(&doc, why, sizeof why) != 0) fail_msg("document inconsistent: %s", why);
}

static tm_stroke_id_t draw_line(float x0, float y0, float x1, float y1, int n)
{
    tm_sample_t s = { x0, y0, 0.5f, 1000 };
    assert_int_equal(tm_doc_draw_begin(&doc, s, TM_INK_WIDTH), TM_DOC_OK);
    for (int i = 1; i < n; i++) {
        float t = (float)i / (float)(n - 1);
        tm_sample_t q = { x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, 0.5f, 1000 + (uint32_t)i * 8 };
        int added;
        assert_int_equal(tm_doc_draw_add(&doc, q, &added), TM_DOC_OK);
    }
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_draw_end(&doc, &id), TM_DOC_OK);
    return id;
}

static int setup(void **st) { (void)st; tm_doc_init(&doc); return 0; }

static void test_draw_and_undo(void **st)
{
    (void)st;
    tm_stroke_id_t a = draw_line(10, 10, 200, 10, 50);
    tm_stroke_id_t b = draw_line(10, 50, 200, 80, 50);
    assert_int_not_equal(a, 0);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 2);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 1);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->strokes[0], a);
    assert_non_null(tm_doc_stroke(&doc, b));  /* kept alive by redo */
    assert_int_equal(tm_doc_redo(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 2);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    /* A new edit gives up the redo branch: b is freed. */
    draw_line(0, 100, 100, 100, 10);
    assert_null(tm_doc_stroke(&doc, b));
    assert_int_equal(tm_doc_redo(&doc), TM_DOC_NOTHING);
    check_consistent();
}

/* The owner of NOTE steps: one int per frame, exchanged in place. */
static int note_state[8];
static int note_calls;
static void note_swap(void *ctx, uint32_t frame_index, void *bytes, uint32_t n)
{
    assert_ptr_equal(ctx, &note_state);
    assert_int_equal(n, sizeof(int));
    int t;
    memcpy(&t, bytes, sizeof t);
    memcpy(bytes, &note_state[frame_index], sizeof t);
    note_state[frame_index] = t;
    note_calls++;
}

static void test_note_undo(void **st)
{
    (void)st;
    memset(note_state, 0, sizeof note_state);
    note_calls = 0;
    tm_doc_note_hook(&doc, note_swap, &note_state);
    draw_line(10, 10, 200, 10, 20);
    /* two edits of the owner's state, each saved before it is made */
    int before = note_state[0];
    assert_int_equal(tm_doc_note_push(&doc, 0, &before, sizeof before), TM_DOC_OK);
    note_state[0] = 7;
    before = note_state[0];
    assert_int_equal(tm_doc_note_push(&doc, 0, &before, sizeof before), TM_DOC_OK);
    note_state[0] = 9;
    draw_line(10, 50, 200, 50, 20);
    /* one stack: the stroke, then the edits, then the first stroke */
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 1);
    assert_int_equal(note_state[0], 9);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(note_state[0], 7);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(note_state[0], 0);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 1);
    assert_int_equal(tm_doc_redo(&doc), TM_DOC_OK);
    assert_int_equal(note_state[0], 7);
    assert_int_equal(tm_doc_redo(&doc), TM_DOC_OK);
    assert_int_equal(note_state[0], 9);
    assert_int_equal(note_calls, 4);   /* strokes undo without it */
    /* too large, or while a stroke is open: refused, nothing pushed */
    uint32_t n_undo = doc.n_undo;
    static uint8_t big[TM_DOC_NOTE_BYTES + 1];
    assert_int_equal(tm_doc_note_push(&doc, 0, big, sizeof big), TM_DOC_BAD_ARG);
    assert_int_equal(tm_doc_note_push(&doc, 5, &before, sizeof before), TM_DOC_BAD_ARG);
    assert_int_equal(doc.n_undo, n_undo);
    /* a step whose frame is gone is skipped as a no-op */
    assert_int_equal(tm_doc_frame_add(&doc), TM_DOC_OK);
    before = note_state[1];
    assert_int_equal(tm_doc_note_push(&doc, 1, &before, sizeof before), TM_DOC_OK);
    note_state[1] = 3;
    assert_int_equal(tm_doc_frame_delete(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);   /* the delete */
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);   /* the note: frame 1 is back */
    assert_int_equal(note_state[1], 0);
    tm_doc_note_hook(&doc, NULL, NULL);
    check_consistent();
}

static void test_undo_depth_bounded(void **st)
{
    (void)st;
    for (int i = 0; i < TM_UNDO_DEPTH + 20; i++) draw_line(5, (float)i, 100, (float)i, 5);
    int undone = 0;
    while (tm_doc_undo(&doc) == TM_DOC_OK) undone++;
    assert_int_equal(undone, TM_UNDO_DEPTH);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 20);
    check_consistent();
}

static void test_frames(void **st)
{
    (void)st;
    draw_line(10, 10, 100, 100, 20);
    assert_int_equal(tm_doc_frame_duplicate(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_count(&doc), 2);
    assert_int_equal(doc.cur, 1);
    /* The duplicate shares the stroke, not a copy of its samples. */
    assert_int_equal(tm_doc_frame_at(&doc, 1)->strokes[0], tm_doc_frame_at(&doc, 0)->strokes[0]);
    assert_int_equal(tm_doc_frame_add(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_at(&doc, 2)->n, 0);
    tm_doc_frame_goto(&doc, 1);
    assert_int_equal(tm_doc_frame_delete(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_count(&doc), 2);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_count(&doc), 3);
    assert_int_equal(doc.cur, 1);
    assert_int_equal(tm_doc_frame_at(&doc, 1)->n, 1);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK); /* the add */
    assert_int_equal(tm_doc_frame_count(&doc), 2);
    /* deleting the only frame empties it */
    tm_doc_clear(&doc);
    draw_line(10, 10, 100, 100, 20);
    assert_int_equal(tm_doc_frame_delete(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_count(&doc), 1);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 0);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 1);
    check_consistent();
}

static void test_eraser_splits(void **st)
{
    (void)st;
    draw_line(100, 300, 500, 300, 200);
    tm_doc_erase_begin(&doc);
    float bb[4];
    tm_doc_status_t es;
    assert_true(tm_doc_erase_at(&doc, 300, 300, 10, bb, &es));
    tm_doc_erase_end(&doc);
    tm_frame_t *f = tm_doc_frame_at(&doc, 0);
    assert_int_equal(f->n, 2);
    const tm_stroke_t *l = tm_doc_stroke(&doc, f->strokes[0]);
    const tm_stroke_t *r = tm_doc_stroke(&doc, f->strokes[1]);
    const tm_sample_t *ls = tm_doc_stroke_samples(&doc, l), *rs = tm_doc_stroke_samples(&doc, r);
    /* The cut ends exactly on the eraser's edge (radius + a quarter width). */
    float edge = 10 + TM_INK_WIDTH * 0.25f;
    assert_float_equal(ls[l->n_samples - 1].x, 300 - edge, 0.01);
    assert_float_equal(rs[0].x, 300 + edge, 0.01);
    assert_float_equal(ls[0].x, 100, 0.01);
    assert_float_equal(rs[r->n_samples - 1].x, 500, 0.01);
    /* Erasing the end removes, not splits. */
    tm_doc_erase_begin(&doc);
    assert_true(tm_doc_erase_at(&doc, 500, 300, 30, bb, &es));
    tm_doc_erase_end(&doc);
    assert_int_equal(f->n, 2);
    /* Erasing empty paper leaves no undo step. */
    uint32_t n_undo = doc.n_undo;
    tm_doc_erase_begin(&doc);
    assert_false(tm_doc_erase_at(&doc, 50, 50, 5, bb, &es));
    tm_doc_erase_end(&doc);
    assert_int_equal(doc.n_undo, n_undo);
    /* One gesture is one undo step. */
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_undo(&doc), TM_DOC_OK);
    assert_int_equal(f->n, 1);
    check_consistent();
}

static void test_bezier_bound(void **st)
{
    (void)st;
    static tm_sample_t pts[800];
    static tm_vec2_t out[3000];
    static float u[800];
    srand(7);
    for (int trial = 0; trial < 20; trial++) {
        int n = 50 + trial * 30;
        float x = 300, y = 300, a = 0;
        for (int i = 0; i < n; i++) {
            a += ((float)rand() / RAND_MAX - 0.5f) * 0.6f;
            x += cosf(a) * 2.0f + ((float)rand() / RAND_MAX - 0.5f) * 0.5f;
            y += sinf(a) * 2.0f + ((float)rand() / RAND_MAX - 0.5f) * 0.5f;
            pts[i] = (tm_sample_t){ x, y, 1, (uint32_t)i };
        }
        for (float tol = 0.25f; tol <= 2.0f; tol *= 2) {
            int k = tm_bezier_fit(pts, (uint32_t)n, tol, out, 3000, u);
            assert_true(k >= 4);
            assert_int_equal((k - 1) % 3, 0);
            float err = tm_bezier_max_distance(pts, (uint32_t)n, out, (uint32_t)k);
            if (err > tol + 0.02f) fail_msg("n=%d tol=%.2f: error %.3f", n, tol, err);
            /* The chain starts and ends on the stroke. */
            assert_float_equal(out[0].x, pts[0].x, 1e-4);
            assert_float_equal(out[k - 1].y, pts[n - 1].y, 1e-4);
        }
    }
    /* A smooth arc needs few segments: the fit compresses. */
    for (int i = 0; i < 200; i++)
        pts[i] = (tm_sample_t){ 300 + 100 * cosf(i * 0.0157f), 300 + 100 * sinf(i * 0.0157f), 1, 0 };
    int k = tm_bezier_fit(pts, 200, 0.5f, out, 3000, u);
    assert_true((k - 1) / 3 <= 4);
}

static void test_pool_full(void **st)
{
    (void)st;
    /* Fill the strokes of one frame: the last draw is refused with the
     * frame-full status and the document stays consistent. */
    int i;
    tm_doc_status_t s = TM_DOC_OK;
    for (i = 0; i < TM_MAX_FRAME_STROKES + 5; i++) {
        tm_sample_t a = { (float)(i % 500), (float)(i / 500), 1, 0 };
        s = tm_doc_draw_begin(&doc, a, 2);
        if (s != TM_DOC_OK) break;
        int added;
        tm_sample_t b = { a.x + 5, a.y + 5, 1, 5 };
        tm_doc_draw_add(&doc, b, &added);
        tm_stroke_id_t id;
        s = tm_doc_draw_end(&doc, &id);
        if (s != TM_DOC_OK) break;
    }
    assert_int_equal(s, TM_DOC_FULL_FRAME);
    assert_int_equal(i, TM_MAX_FRAME_STROKES);
    assert_string_not_equal(tm_doc_status_text(s), "");
    check_consistent();
    /* Fill the stroke pool across frames: undo history is given up first,
     * then the pool reports full. */
    tm_doc_clear(&doc);
    int total = 0;
    for (int f = 0; f < 40 && s != TM_DOC_FULL_STROKES; f++) {
        if (f) assert_int_equal(tm_doc_frame_add(&doc), TM_DOC_OK);
        for (int j = 0; j < TM_MAX_FRAME_STROKES - 1; j++) {
            tm_sample_t a = { (float)(j % 500), 10, 1, 0 };
            tm_sample_t b = { (float)(j % 500) + 3, 20, 1, 1 };
            tm_stroke_id_t ids[1];
            s = tm_doc_stroke_create(&doc, (tm_sample_t[]){ a, b }, 2, NULL, 0, 2, ids);
            if (s != TM_DOC_OK) break;
            s = tm_doc_frame_append(&doc, doc.cur, ids[0]);
            assert_int_equal(s, TM_DOC_OK);
            total++;
        }
    }
    assert_int_equal(s, TM_DOC_FULL_STROKES);
    assert_int_equal(total, TM_MAX_STROKES);
    check_consistent();
}

static void test_arena_compaction(void **st)
{
    (void)st;
    /* Draw and erase long strokes over and over: the sample arena fills
     * with garbage and must compact, keeping every live stroke intact. */
    tm_stroke_id_t keep = draw_line(1, 1, 599, 1, 400);
    float first_x = tm_doc_stroke_samples(&doc, tm_doc_stroke(&doc, keep))[10].x;
    uint64_t drawn = 0;
    while (drawn < (uint64_t)TM_MAX_SAMPLES * 2) {
        draw_line(10, 300, 590, 300, 2000);
        drawn += 2000;
        float bb[4];
        tm_doc_status_t es;
        tm_doc_erase_begin(&doc);
        for (float x = 0; x <= 600; x += 15) tm_doc_erase_at(&doc, x, 300, 12, bb, &es);
        tm_doc_erase_end(&doc);
        tm_doc_forget_history(&doc);
    }
    const tm_stroke_t *k = tm_doc_stroke(&doc, keep);
    assert_non_null(k);
    assert_float_equal(tm_doc_stroke_samples(&doc, k)[10].x, first_x, 1e-5);
    assert_int_equal(tm_doc_frame_at(&doc, 0)->n, 1);
    check_consistent();
}

/* A stroke written in place (tm_doc_stroke_reserve/commit) is the stroke
 * tm_doc_stroke_create makes from the same data: samples, curve (given or
 * fitted), bbox with the ink margin; cancel gives the room back; a full
 * pool is reported with nothing reserved. */
static void test_stroke_reserve_commit(void **st)
{
    (void)st;
    tm_sample_t smp[40];
    for (int i = 0; i < 40; i++) {
        float t = (float)i / 39.0f;
        smp[i] = (tm_sample_t){ 50 + 300 * t, 100 + 40 * sinf(6 * t), 0.2f + 0.7f * t,
                                (uint32_t)(8 * i) };
    }
    tm_stroke_id_t ref;
    assert_int_equal(tm_doc_stroke_create(&doc, smp, 40, NULL, 0, 3.0f, &ref), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_append(&doc, 0, ref), TM_DOC_OK);
    const tm_stroke_t *r = tm_doc_stroke_c(&doc, ref);
    assert_true(r->n_curve >= 4);
    tm_vec2_t curve[64];
    uint32_t nc = r->n_curve;
    memcpy(curve, tm_doc_stroke_curve(&doc, r), nc * sizeof curve[0]);

    for (int mode = 0; mode < 3; mode++) {
        /* 0: curve in place, bbox given; 1: curve in place, bbox computed;
         * 2: curve fitted at commit. */
        tm_doc_usage_t u0, u1;
        tm_doc_usage(&doc, &u0);
        tm_sample_t *ds;
        tm_vec2_t *dc;
        assert_int_equal(tm_doc_stroke_reserve(&doc, 40, mode < 2 ? nc : 0, &ds, &dc), TM_DOC_OK);
        assert_non_null(ds);
        if (mode < 2) assert_non_null(dc); else assert_null(dc);
        /* Nothing else may be done meanwhile: the document says so. */
        tm_stroke_id_t other;
        assert_int_equal(tm_doc_stroke_create(&doc, smp, 40, NULL, 0, 3.0f, &other), TM_DOC_BAD_ARG);
        float bb[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
        for (int i = 0; i < 40; i++) {
            ds[i] = smp[i];
            bb[0] = fminf(bb[0], smp[i].x); bb[1] = fminf(bb[1], smp[i].y);
            bb[2] = fmaxf(bb[2], smp[i].x); bb[3] = fmaxf(bb[3], smp[i].y);
        }
        if (mode < 2) memcpy(dc, curve, nc * sizeof curve[0]);
        tm_stroke_id_t id;
        assert_int_equal(tm_doc_stroke_commit(&doc, mode == 0 ? bb : NULL, 3.0f, &id), TM_DOC_OK);
        assert_int_not_equal(id, 0);
        assert_int_equal(tm_doc_stroke_commit(&doc, NULL, 3.0f, &other), TM_DOC_BAD_ARG);
        r = tm_doc_stroke_c(&doc, ref);
        const tm_stroke_t *s = tm_doc_stroke_c(&doc, id);
        assert_int_equal(s->n_samples, 40);
        assert_int_equal(s->n_curve, nc);
        assert_int_equal(s->refs, 0);
        assert_int_equal(s->bone, TM_STROKE_RIG_AUTO);
        assert_memory_equal(tm_doc_stroke_samples(&doc, s), smp, sizeof smp);
        assert_memory_equal(tm_doc_stroke_curve(&doc, s), curve, nc * sizeof curve[0]);
        assert_memory_equal(s->bbox, r->bbox, sizeof s->bbox);
        tm_doc_usage(&doc, &u1);
        assert_int_equal(u1.samples_live, u0.samples_live + 40);
        assert_int_equal(u1.curve_live, u0.curve_live + nc);
        assert_int_equal(tm_doc_frame_append(&doc, 0, id), TM_DOC_OK);
        check_consistent();
    }
    /* Cancel: the arenas are as before. */
    tm_doc_usage_t u0, u1;
    tm_doc_usage(&doc, &u0);
    tm_sample_t *ds;
    tm_vec2_t *dc;
    assert_int_equal(tm_doc_stroke_reserve(&doc, 40, nc, &ds, &dc), TM_DOC_OK);
    tm_doc_stroke_cancel(&doc);
    tm_doc_usage(&doc, &u1);
    assert_memory_equal(&u0, &u1, sizeof u0);
    assert_int_equal(doc.drawing, 0);
    check_consistent();
    /* Bad arguments. */
    assert_int_equal(tm_doc_stroke_reserve(&doc, 0, 0, &ds, &dc), TM_DOC_BAD_ARG);
    assert_int_equal(tm_doc_stroke_reserve(&doc, 10, 3, &ds, &dc), TM_DOC_BAD_ARG);
    assert_int_equal(tm_doc_stroke_reserve(&doc, 10, 4, &ds, NULL), TM_DOC_BAD_ARG);
    assert_int_equal(tm_doc_stroke_reserve(&doc, TM_MAX_STROKE_SAMPLES + 1, 0, &ds, &dc),
                     TM_DOC_BAD_ARG);
    /* A full sample arena with no history to give up: reported, nothing
     * reserved, and the document still works. */
    tm_doc_forget_history(&doc);
    tm_doc_status_t s = TM_DOC_OK;
    int made = 0;
    while (s == TM_DOC_OK) {
        s = tm_doc_stroke_reserve(&doc, TM_MAX_STROKE_SAMPLES, 0, &ds, &dc);
        if (s != TM_DOC_OK) break;
        for (uint32_t i = 0; i < TM_MAX_STROKE_SAMPLES; i++)
            ds[i] = (tm_sample_t){ (float)(i % 500), (float)(i / 500), 1, i };
        tm_doc_stroke_cancel(&doc);   /* keep the pool: only the arena fills */
        tm_stroke_id_t id;
        s = tm_doc_stroke_reserve(&doc, TM_MAX_STROKE_SAMPLES, 4, &ds, &dc);
        if (s != TM_DOC_OK) break;
        for (uint32_t i = 0; i < TM_MAX_STROKE_SAMPLES; i++)
            ds[i] = (tm_sample_t){ (float)(i % 500), 1, 1, i };
        for (int i = 0; i < 4; i++) dc[i] = (tm_vec2_t){ (float)i, 1 };
        assert_int_equal(tm_doc_stroke_commit(&doc, NULL, 2, &id), TM_DOC_OK);
        if (tm_doc_frame_append(&doc, 0, id) != TM_DOC_OK) break;
        made++;
    }
    assert_int_equal(s, TM_DOC_FULL_SAMPLES);
    assert_true(made > 0);
    assert_int_equal(doc.drawing, 0);
    check_consistent();
}

/* A finished stroke is bounded by construction: points beyond the page plus
 * TM_DOC_COORD_MARGIN (and NaN) are clamped onto its border, pressure onto
 * [0, 1], width onto (0, TM_DOC_MAX_WIDTH]; the bbox follows. */
static void test_stroke_bounded(void **st)
{
    (void)st;
    tm_doc_t *d = &doc;
    const float lo = -TM_DOC_COORD_MARGIN, hi = TM_DOC_SIZE + TM_DOC_COORD_MARGIN;
    tm_sample_t s[4] = { { 10, 10, 0.5f, 0 }, { 2.1e7f, -3e38f, 7.0f, 5 }, { NAN, 50, -1.0f, 9 }, { 20, INFINITY, 0.5f, 12 } };
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_stroke_create(d, s, 4, NULL, 0, 5000.0f, &id), TM_DOC_OK);
    const tm_stroke_t *k = tm_doc_stroke_c(d, id);
    const tm_sample_t *p = tm_doc_stroke_samples(d, k);
    assert_true(p[1].x == hi && p[1].y == lo && p[1].p == 1.0f);
    assert_true(p[2].x == lo && p[2].p == 0.0f);
    assert_true(p[3].y == hi);
    assert_true(p[0].x == 10 && p[0].y == 10);
    assert_true(k->width == TM_DOC_MAX_WIDTH);
    assert_true(k->bbox[0] < lo && k->bbox[2] > hi && isfinite(k->bbox[1]) && isfinite(k->bbox[3]));
    for (uint32_t i = 0; i < k->n_curve; i++) {
        const tm_vec2_t *c = tm_doc_stroke_curve(d, k) + i;
        assert_true(c->x >= lo && c->x <= hi && c->y >= lo && c->y <= hi);
    }
    /* written in place (as the rig does), with the caller's bbox: the same */
    tm_sample_t *w;
    tm_vec2_t *cv;
    assert_int_equal(tm_doc_stroke_reserve(d, 2, 4, &w, &cv), TM_DOC_OK);
    w[0] = (tm_sample_t){ 1, 2, 0.5f, 0 };
    w[1] = (tm_sample_t){ 13371.0f, 2, 0.5f, 3 };
    for (int i = 0; i < 4; i++) cv[i] = (tm_vec2_t){ 1 + 4457.0f * (float)i, 2 };
    const float bb[4] = { 1, 2, 13371.0f, 2 };
    assert_int_equal(tm_doc_stroke_commit(d, bb, 4, &id), TM_DOC_OK);
    k = tm_doc_stroke_c(d, id);
    assert_true(tm_doc_stroke_samples(d, k)[1].x == hi);
    assert_true(tm_doc_stroke_curve(d, k)[3].x == hi);
    assert_true(k->bbox[2] < hi + 10);
    float x = 5, y = 7;
    assert_int_equal(tm_doc_bound_point(&x, &y), 0);
    x = -1e9f;
    assert_int_equal(tm_doc_bound_point(&x, &y), 1);
    assert_true(x == lo && y == 7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_draw_and_undo, setup),
        cmocka_unit_test_setup(test_note_undo, setup),
        cmocka_unit_test_setup(test_undo_depth_bounded, setup),
        cmocka_unit_test_setup(test_frames, setup),
        cmocka_unit_test_setup(test_eraser_splits, setup),
        cmocka_unit_test(test_bezier_bound),
        cmocka_unit_test_setup(test_pool_full, setup),
        cmocka_unit_test_setup(test_arena_compaction, setup),
        cmocka_unit_test_setup(test_stroke_reserve_commit, setup),
        cmocka_unit_test_setup(test_stroke_bounded, setup),
    };
    return cmocka_run_group_tests_name("doc", tests, NULL, NULL);
}
