/* test_moving_hint_session.c — the moving pose hint end to end with the
 * emulated pen: a figure is drawn over a walking pose from the
 * default database, its skeleton marked by tapping the joints in the order
 * the screen asks, the drawing rigged, and "Fill" makes four more frames.
 * Asserts on the document (five frames, the strokes moved with their
 * bones, a predicted skeleton per frame) and pins the screen — the strip
 * shows the character walking — with a golden image. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "e2e_rig.h"
#include "motion/skeleton.h"

static tm_app_t app;

static void test_mark_rig_fill(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("moving");
    char rec[600];
    snprintf(rec, sizeof rec, "%s/figure.evemu", dir);
    rig_t r;
    rig_open_db(&r, &app, NULL);
    assert_true(app.moving.anim.n_labels >= 2);   /* walk and jump at least */
    assert_string_equal(tm_animate_label(&app.moving.anim), "walk");

    float J[TM_JOINT_COUNT][2];
    rig_db_pose(&r, "walk", 6, 90, J);   /* a walking pose, side view */
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_figure(&r, w, J);
    rec_mark_joints(&r, w, J);
    rec_tap(&r, w, TM_BTN_SKELETON);   /* done marking */
    rec_tap(&r, w, TM_BTN_RIG);
    rec_tap(&r, w, TM_BTN_FILL);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&r, rec);
    rig_play(&r);

    tm_doc_t *d = &app.doc;
    const tm_sketch_skeleton_t *sk0 = tm_animate_skeleton(&app.moving.anim, d, 0);
    assert_non_null(sk0);
    assert_true(tm_sketch_skeleton_complete(sk0));
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_float_equal(sk0->joints[j][0], J[j][0], 1.5);   /* the taps landed on the joints */
        assert_float_equal(sk0->joints[j][1], J[j][1], 1.5);
    }
    assert_int_equal(tm_doc_frame_count(d), 5);
    assert_int_equal(d->cur, 4);
    uint32_t n0 = tm_doc_frame_at(d, 0)->n;
    assert_int_equal(n0, 6);
    float prev_ankle = sk0->joints[TM_JOINT_L_ANKLE][0];
    float moved_total = 0;
    for (uint32_t f = 1; f < 5; f++) {
        const tm_frame_t *fr = tm_doc_frame_at(d, f);
        assert_int_equal(fr->n, n0);
        const tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app.moving.anim, d, f);
        assert_non_null(sk);
        assert_true(tm_sketch_skeleton_complete(sk));
        /* the left-leg stroke's last sample follows the predicted ankle */
        const tm_stroke_t *leg = tm_doc_stroke(d, fr->strokes[4]);
        const tm_sample_t *p = tm_doc_stroke_samples(d, leg);
        float ex = p[leg->n_samples - 1].x, ey = p[leg->n_samples - 1].y;
        assert_float_equal(ex, sk->joints[TM_JOINT_L_ANKLE][0], 6.0);
        assert_float_equal(ey, sk->joints[TM_JOINT_L_ANKLE][1], 6.0);
        moved_total += fabsf(sk->joints[TM_JOINT_L_ANKLE][0] - prev_ankle);
        prev_ankle = sk->joints[TM_JOINT_L_ANKLE][0];
        /* in place: the root does not travel */
        assert_float_equal(sk->joints[TM_JOINT_ROOT][0], sk0->joints[TM_JOINT_ROOT][0], 0.5);
    }
    /* a walk swings the legs: over four frames the ankle moves visibly */
    assert_true(moved_total > 20.0f);
    assert_non_null(strstr(app.msg.text, "alk"));     /* "Walk, side view ..." */
    char why[256];
    assert_int_equal(tm_doc_check(d, why, sizeof why), 0);

    rig_golden_check(&r, "moving-hint-fill4");
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mark_rig_fill),
    };
    return cmocka_run_group_tests_name("moving_hint_session", tests, NULL, NULL);
}
