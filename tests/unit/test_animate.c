/* test_animate.c — the moving pose hint as the station uses it
 * (app/motion/animate.c): status sentences; without a database there are
 * no motions and Next frame says so; skeletons belong to frames (by
 * handle: they follow a frame when others are deleted, and a new frame in
 * a reused slot has none); Rig needs a complete skeleton; with the default
 * database (TRACEMOVE_DB, else $BUILD/default.tmdb; skipped when absent)
 * walking is offered first, Next frame from a pose taken out of a walk
 * clip finds that clip's frame, and Next frame / Fill add predicted frames
 * that go on along the clip until a joint is moved. */
#include "tm_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "doc/doc.h"
#include "motion/animate.h"
#include "motion/skeleton.h"

static tm_doc_t doc;     /* large: static */
static tm_animate_t anim;
static tm_db_t tdb;

/* A complete skeleton standing at x = cx: joint j at (cx + j, 100 + 20 j). */
static void skeleton_line(tm_sketch_skeleton_t *s, float cx)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        s->joints[j][0] = cx + (float)j;
        s->joints[j][1] = 100.0f + 20.0f * (float)j;
        s->placed[j] = 1;
    }
}

/* A straight stroke of 20 samples from a to b, added to frame fi. */
static void add_stroke(uint32_t fi, const float a[2], const float b[2])
{
    tm_sample_t s[20];
    for (int i = 0; i < 20; i++) {
        float t = (float)i / 19;
        s[i] = (tm_sample_t){ a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), 0.6f, (uint32_t)i };
    }
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_stroke_create(&doc, s, 20, NULL, 0, 4, &id), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_append(&doc, fi, id), TM_DOC_OK);
}

static void test_status_texts(void **state)
{
    (void)state;
    assert_string_equal(tm_animate_status_text(TM_ANIMATE_OK), "");
    const tm_animate_status_t bad[] = { TM_ANIMATE_NO_SKELETON, TM_ANIMATE_NO_MOTION, TM_ANIMATE_MATCH_FAILED,
                                     TM_ANIMATE_RIG_FAILED, TM_ANIMATE_DOC_FULL };
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *t = tm_animate_status_text(bad[i]);
        size_t n = strlen(t);
        /* a sentence: capital first, full stop last */
        assert_true(n > 20);
        assert_true(t[0] >= 'A' && t[0] <= 'Z');
        assert_int_equal(t[n - 1], '.');
        for (unsigned k = 0; k < i; k++) assert_string_not_equal(t, tm_animate_status_text(bad[k]));
    }
    assert_non_null(strstr(tm_animate_status_text(TM_ANIMATE_NO_SKELETON), "skeleton"));
    assert_string_equal(tm_animate_status_text((tm_animate_status_t)99), "");
}

static void test_no_database(void **state)
{
    (void)state;
    tm_doc_init(&doc);
    tm_animate_init(&anim, NULL);
    assert_string_equal(tm_animate_label(&anim), "");
    tm_animate_next_label(&anim);
    assert_string_equal(tm_animate_label(&anim), "");
    assert_int_equal(anim.set.n_clips, 0);
    assert_null(tm_animate_skeleton(&anim, &doc, 0));
    /* no skeleton: mark one first, and the document is untouched */
    tm_doc_status_t ds = TM_DOC_BAD_ARG;
    assert_int_equal(tm_animate_next_frames(&anim, &doc, 1, &ds, NULL), TM_ANIMATE_NO_SKELETON);
    assert_int_equal(ds, TM_DOC_OK);
    /* half a skeleton is none */
    tm_sketch_skeleton_t *s = tm_animate_skeleton_new(&anim, &doc, 0);
    assert_non_null(s);
    s->joints[0][0] = 5;
    s->placed[0] = 1;
    assert_int_equal(tm_animate_next_frames(&anim, &doc, 1, NULL, NULL), TM_ANIMATE_NO_SKELETON);
    assert_int_equal(tm_animate_rig(&anim, &doc), TM_ANIMATE_NO_SKELETON);
    /* a complete one, but no motions */
    skeleton_line(s, 300);
    assert_int_equal(tm_animate_next_frames(&anim, &doc, 1, &ds, NULL), TM_ANIMATE_NO_MOTION);
    assert_int_equal(tm_doc_frame_count(&doc), 1);
    assert_int_equal(doc.cur, 0);
}

static void test_skeleton_per_frame(void **state)
{
    (void)state;
    tm_doc_init(&doc);
    tm_animate_init(&anim, NULL);
    /* a new skeleton starts empty, and is the frame's from then on */
    tm_sketch_skeleton_t *s0 = tm_animate_skeleton_new(&anim, &doc, 0);
    assert_non_null(s0);
    for (int j = 0; j < TM_JOINT_COUNT; j++) assert_int_equal(s0->placed[j], 0);
    skeleton_line(s0, 100);
    assert_ptr_equal(tm_animate_skeleton(&anim, &doc, 0), s0);
    /* no frame 1 yet: nothing to mark */
    assert_null(tm_animate_skeleton(&anim, &doc, 1));
    assert_null(tm_animate_skeleton_new(&anim, &doc, 1));
    assert_int_equal(tm_doc_frame_add(&doc), TM_DOC_OK);      /* frame 1, current */
    assert_null(tm_animate_skeleton(&anim, &doc, 1));
    tm_sketch_skeleton_t *s1 = tm_animate_skeleton_new(&anim, &doc, 1);
    assert_non_null(s1);
    assert_ptr_not_equal(s1, s0);
    skeleton_line(s1, 200);
    /* starting again on a frame empties its skeleton */
    s0 = tm_animate_skeleton_new(&anim, &doc, 0);
    assert_int_equal(s0->placed[0], 0);
    skeleton_line(s0, 100);
    /* delete frame 0: frame 1 becomes frame 0 and keeps its skeleton */
    tm_doc_frame_goto(&doc, 0);
    assert_int_equal(tm_doc_frame_delete(&doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_count(&doc), 1);
    tm_sketch_skeleton_t *k = tm_animate_skeleton(&anim, &doc, 0);
    assert_non_null(k);
    assert_true(k->joints[0][0] == 200.0f && k->joints[5][1] == 200.0f);
    assert_null(tm_animate_skeleton(&anim, &doc, 1));
    /* a frame added after the old one is freed has no skeleton, even if it
     * takes the old frame's slot (the handle's generation differs) */
    tm_doc_forget_history(&doc);                              /* frees the slot */
    assert_int_equal(tm_doc_frame_add(&doc), TM_DOC_OK);
    assert_null(tm_animate_skeleton(&anim, &doc, 1));
    /* forgetting drops them all */
    tm_animate_forget(&anim);
    assert_null(tm_animate_skeleton(&anim, &doc, 0));
}

static void test_rig_needs_complete_skeleton(void **state)
{
    (void)state;
    tm_doc_init(&doc);
    tm_animate_init(&anim, NULL);
    tm_sketch_skeleton_t sk;
    memset(&sk, 0, sizeof sk);
    skeleton_line(&sk, 300);
    add_stroke(0, sk.joints[TM_JOINT_ROOT], sk.joints[TM_JOINT_NECK]);
    add_stroke(0, sk.joints[TM_JOINT_L_HIP], sk.joints[TM_JOINT_L_KNEE]);
    assert_int_equal(tm_animate_rig(&anim, &doc), TM_ANIMATE_NO_SKELETON);
    tm_sketch_skeleton_t *s = tm_animate_skeleton_new(&anim, &doc, 0);
    *s = sk;
    s->placed[TM_JOINT_R_ANKLE] = 0;
    assert_int_equal(tm_animate_rig(&anim, &doc), TM_ANIMATE_NO_SKELETON);
    s->placed[TM_JOINT_R_ANKLE] = 1;
    assert_int_equal(tm_animate_rig(&anim, &doc), TM_ANIMATE_OK);
    assert_int_equal(anim.rig.frame_index, 0);
    assert_int_equal(anim.rig.n_strokes, 2);
    assert_int_equal(anim.rig.n_points, 2 * 20 + tm_doc_stroke_c(&doc, doc.frames[0].strokes[0])->n_curve +
                                            tm_doc_stroke_c(&doc, doc.frames[0].strokes[1])->n_curve);
}

/* ---- with the default database ---------------------------------------------- */
static int open_db(void)
{
    char path[700];
    const char *env = getenv("TRACEMOVE_DB"), *b = getenv("BUILD");
    if (env && *env) snprintf(path, sizeof path, "%s", env);
    else snprintf(path, sizeof path, "%s/default.tmdb", b && *b ? b : "build");
    if (access(path, R_OK) != 0) return 0;
    if (tm_db_open(&tdb, path, NULL) != TM_DB_OK) fail_msg("%s: %s", path, tm_db_message(&tdb));
    return 1;
}

/* Frame f, view v of clip c as a sketch 300 units tall standing at 300. */
static void clip_skeleton(const tm_motion_ref_t *c, int f, int v, tm_sketch_skeleton_t *sk)
{
    const float *j = tm_motion_ref_joints(c, f, v);
    float s = 300.0f / tm_skeleton_height(j, 2);
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        sk->joints[k][0] = 300 + j[2 * k] * s;
        sk->joints[k][1] = 300 + j[2 * k + 1] * s;
        sk->placed[k] = 1;
    }
}

/* The station's deferred marking, a slice at a time, marks what the
 * all-at-once init marks, and a clip not yet marked reads as unmarked;
 * the same for the fit of the blend of predictors after it. */
static void test_deferred_marking_equals_init(void **state)
{
    (void)state;
    if (!open_db()) { print_message("skipped: no default database\n"); skip(); }
    static tm_animate_t whole;
    tm_animate_init(&whole, &tdb);
    tm_animate_init_deferred(&anim, &tdb);
    assert_int_equal(anim.set.n_clips, whole.set.n_clips);
    for (int c = 0; c < anim.set.n_clips; c++) assert_null(anim.clips[c].misread);
    int slices = 0;
    while (tm_animate_mark_step(&anim, 500)) slices++;
    assert_true(slices > 2);
    assert_int_equal(anim.mark_used, whole.mark_used);
    assert_true(whole.mark_used > 0);
    for (int c = 0; c < anim.set.n_clips; c++) {
        assert_int_equal(anim.clips[c].misread == NULL, whole.clips[c].misread == NULL);
        if (anim.clips[c].misread)
            assert_int_equal(anim.clips[c].misread - anim.misread, whole.clips[c].misread - whole.misread);
    }
    assert_memory_equal(anim.misread, whole.misread, (size_t)whole.mark_used);
    assert_int_equal(tm_animate_mark_step(&anim, 500), 0);
    /* and both what the set's own whole-clip marking writes */
    static uint8_t pool[TM_ANIMATE_MISREAD_MAX];
    long used = tm_moving_hint_mark_misread(whole.clips, whole.set.n_clips, pool, (long)sizeof pool);
    assert_int_equal(used, anim.mark_used);
    assert_memory_equal(pool, anim.misread, (size_t)used);
    /* the blend's fit, a step a slice, fits what the init fits; before it
     * nothing is fitted */
    int fitted = 0;
    for (int c = 0; c < anim.set.n_clips; c++) assert_int_equal(anim.clips[c].blend_n, 0);
    for (int c = 0; c < whole.set.n_clips; c++) fitted += whole.clips[c].blend_n > 0;
    assert_true(fitted > 0);
    slices = 0;
    while (tm_animate_fit_step(&anim, 1)) slices++;
    assert_true(slices > TM_MOVING_HINT_BLEND_SAMPLES);
    for (int c = 0; c < anim.set.n_clips; c++) {
        assert_int_equal(anim.clips[c].blend_n, whole.clips[c].blend_n);
        assert_memory_equal(anim.clips[c].blend, whole.clips[c].blend, sizeof anim.clips[c].blend);
    }
    assert_int_equal(tm_animate_fit_step(&anim, 1), 0);
}

static void test_labels_walk_first(void **state)
{
    (void)state;
    if (!open_db()) { print_message("skipped: no default database\n"); skip(); }
    tm_animate_init(&anim, &tdb);
    assert_true(anim.set.n_clips > 0);
    assert_true(anim.n_labels >= 2);
    assert_string_equal(tm_animate_label(&anim), "walk");
    /* the labels are distinct, each that of some clip, and cycle */
    for (int l = 0; l < anim.n_labels; l++) {
        int found = 0;
        for (int c = 0; c < anim.set.n_clips; c++) found |= !strcmp(anim.clips[c].label, anim.labels[l]);
        assert_true(found);
        for (int m = 0; m < l; m++) assert_string_not_equal(anim.labels[l], anim.labels[m]);
    }
    const char *first = tm_animate_label(&anim);
    tm_animate_next_label(&anim);
    assert_string_not_equal(tm_animate_label(&anim), first);
    for (int l = 1; l < anim.n_labels; l++) tm_animate_next_label(&anim);
    assert_string_equal(tm_animate_label(&anim), first);
    tm_db_close(&tdb);
}

static void test_next_frames_follow_clip(void **state)
{
    (void)state;
    if (!open_db()) { print_message("skipped: no default database\n"); skip(); }
    tm_animate_init(&anim, &tdb);
    const tm_motion_ref_t *walk = &anim.clips[0];
    assert_string_equal(walk->label, "walk");
    tm_doc_init(&doc);
    tm_sketch_skeleton_t sk;
    clip_skeleton(walk, 5, 2, &sk);
    add_stroke(0, sk.joints[TM_JOINT_ROOT], sk.joints[TM_JOINT_NECK]);
    add_stroke(0, sk.joints[TM_JOINT_L_HIP], sk.joints[TM_JOINT_L_KNEE]);
    add_stroke(0, sk.joints[TM_JOINT_R_HIP], sk.joints[TM_JOINT_R_KNEE]);
    *tm_animate_skeleton_new(&anim, &doc, 0) = sk;

    /* Next frame: the pose found is the one the sketch came from */
    tm_moving_match_t m;
    tm_doc_status_t ds;
    assert_int_equal(tm_animate_next_frames(&anim, &doc, 1, &ds, &m), TM_ANIMATE_OK);
    assert_int_equal(ds, TM_DOC_OK);
    assert_int_equal(m.frame, 5);
    assert_int_equal(m.with_prev, 0);   /* frame 0 has no frame before it */
    assert_string_equal(anim.clips[m.clip].label, "walk");
    assert_int_equal(tm_doc_frame_count(&doc), 2);
    assert_int_equal(doc.cur, 1);
    assert_int_equal(tm_doc_frame_at_c(&doc, 1)->n, 3);        /* every stroke, deformed */
    tm_sketch_skeleton_t *p1 = tm_animate_skeleton(&anim, &doc, 1);
    assert_non_null(p1);
    assert_true(tm_sketch_skeleton_complete(p1));
    assert_true(memcmp(p1->joints, sk.joints, sizeof sk.joints) != 0);   /* it moved */
    const tm_animate_frame_t *e1 = &anim.frames[doc.order[1] & 0xffffu];
    assert_int_equal(e1->predicted, 1);
    assert_int_equal(e1->clip, m.clip);
    assert_true(e1->t > 5);

    /* Fill 3 from the predicted frame: along the same clip, time going on */
    assert_int_equal(tm_animate_next_frames(&anim, &doc, 3, &ds, NULL), TM_ANIMATE_OK);
    assert_int_equal(tm_doc_frame_count(&doc), 5);
    assert_int_equal(doc.cur, 4);
    int t = e1->t;
    for (uint32_t i = 2; i < 5; i++) {
        const tm_animate_frame_t *e = &anim.frames[doc.order[i] & 0xffffu];
        assert_int_equal(e->frame, doc.order[i]);
        assert_int_equal(e->predicted, 1);
        assert_int_equal(e->clip, m.clip);
        assert_true(e->t > t);
        t = e->t;
    }
    /* moving a joint: the next press matches again */
    tm_animate_skeleton_edited(&anim, &doc, 4);
    assert_int_equal(anim.frames[doc.order[4] & 0xffffu].predicted, 0);
    assert_int_equal(tm_animate_next_frames(&anim, &doc, 1, &ds, &m), TM_ANIMATE_OK);
    /* matched anew with the skeleton of the frame before (frame 3) */
    assert_int_equal(m.with_prev, 1);
    assert_int_equal(tm_doc_frame_count(&doc), 6);
    char why[200];
    assert_int_equal(tm_doc_check(&doc, why, sizeof why), 0);
    tm_db_close(&tdb);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_texts),
        cmocka_unit_test(test_no_database),
        cmocka_unit_test(test_skeleton_per_frame),
        cmocka_unit_test(test_rig_needs_complete_skeleton),
        cmocka_unit_test(test_labels_walk_first),
        cmocka_unit_test(test_deferred_marking_equals_init),
        cmocka_unit_test(test_next_frames_follow_clip),
    };
    return cmocka_run_group_tests_name("animate", tests, NULL, NULL);
}
