/* test_guess_session.c — Guess skeleton at the station with the emulated
 * pen: a striding figure is drawn over a walking pose of the default
 * database (a head and one stroke per limb and the trunk), Guess skeleton
 * is tapped, and the fit runs in slices between display frames.  The
 * guessed joints must sit on the drawing (mean error against the pose the
 * figure was drawn on, as a share of its height) with left and right on
 * the right legs, and the screen is pinned with a golden image. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "e2e_rig.h"
#include "motion/skeleton.h"

static tm_app_t app;

static float dist(const float *a, const float *b) { return hypotf(a[0] - b[0], a[1] - b[1]); }

static void test_guess_striding_figure(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("guess");
    char rec[600];
    snprintf(rec, sizeof rec, "%s/figure.evemu", dir);
    rig_t r;
    rig_open_db(&r, &app, NULL);

    float J[TM_JOINT_COUNT][2];
    rig_db_pose(&r, "walk", 6, 90, J);   /* mid-stride, side view */
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_figure(&r, w, J);
    rec_tap(&r, w, TM_BTN_GUESS);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&r, rec);
    rig_play(&r);   /* the recording, then 200 frames: the slices run */

    assert_false(app.moving.guess_pending);
    const tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app.moving.anim, &app.doc, app.doc.cur);
    assert_non_null(sk);
    assert_true(tm_sketch_skeleton_complete(sk));
    float top = J[0][1], bottom = J[0][1];
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (J[j][1] < top) top = J[j][1];
        if (J[j][1] > bottom) bottom = J[j][1];
    }
    float h = bottom - top;
    /* a side view: the two limbs of a pair move in one plane and the
     * drawing does not show which is near, so each pair is scored under
     * its nearer labelling (as tests/eval/eval_guess.c scores side views;
     * README-guess.md) */
    double sum = 0;
    int swapped[2] = { 0, 0 };
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        if (j < TM_JOINT_L_SHOULDER) sum += dist(sk->joints[j], J[j]);
    static const int first[2] = { TM_JOINT_L_SHOULDER, TM_JOINT_L_HIP };
    for (int p = 0; p < 2; p++) {
        double own = 0, other = 0;
        for (int j = first[p]; j < first[p] + 6; j++) {
            own += dist(sk->joints[j], J[j]);
            other += dist(sk->joints[tm_skeleton_joint_mirror((tm_joint_t)j)], J[j]);
        }
        swapped[p] = other < own;
        sum += swapped[p] ? other : own;
    }
    double mean = sum / TM_JOINT_COUNT / h;
    printf("guess on a striding figure: mean joint error %.1f%% of its height (arms %s, legs %s)\n", 100 * mean,
           swapped[0] ? "read swapped" : "as drawn", swapped[1] ? "read swapped" : "as drawn");
    assert_true(mean < 0.06);
    /* every hand and foot on its own drawn limb, under that reading */
    static const int ends[4] = { TM_JOINT_L_WRIST, TM_JOINT_R_WRIST, TM_JOINT_L_ANKLE, TM_JOINT_R_ANKLE };
    for (int k = 0; k < 4; k++) {
        int e = ends[k], o = tm_skeleton_joint_mirror((tm_joint_t)e);
        const float *ge = sk->joints[swapped[k / 2] ? o : e];
        assert_true(dist(ge, J[e]) < dist(ge, J[o]));
    }
    assert_int_equal(app.pen.mode, TM_MODE_MARK);   /* ready to drag a joint */

    rig_golden_check(&r, "guess-skeleton-stride");
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_guess_striding_figure),
    };
    return cmocka_run_group_tests_name("guess_session", tests, NULL, NULL);
}
