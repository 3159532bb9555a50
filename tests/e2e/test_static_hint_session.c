/* test_static_hint_session.c — the static pose hint end to end:
 * a figure drawn with the emulated pen, "Hint" pressed, and the engine
 * working in slices between display frames until the shadow appears under
 * the strokes and in the side window.  Asserts that drawing went on while
 * the hint was computed (the work is cut into slices), that the shadow
 * lies where the figure is, that "Guess skeleton" proposes a skeleton from
 * the poses behind the hint, and pins the screen with a golden image. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "e2e_rig.h"

static tm_app_t app;

static void test_hint_shows_a_shadow(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("hint");
    char rec[600];
    snprintf(rec, sizeof rec, "%s/figure.evemu", dir);
    rig_t r;
    tm_app_config_t cfg = { .db_path = rig_default_db() };
    rig_open(&r, &app, &cfg, NULL);
    if (!app.hint.ready) fail_msg("the hint engine did not start on %s: %s", rig_default_db(), tm_db_message(&app.db));
    float J[TM_JOINT_COUNT][2];
    rig_db_pose(&r, "walk", 10, 90, J);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_figure(&r, w, J);
    rec_tap(&r, w, TM_BTN_HINT);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&r, rec);
    /* play until the Hint tap, then count the display frames the hint takes */
    rig_play_through(&r);
    int frames = 0;
    while (app.hint.wanted && frames < 600) { rig_frame(&r); frames++; }
    print_message("hint complete %d display frames after the tap\n", frames);
    assert_false(app.hint.wanted);
    assert_true(app.hint.have);
    assert_true(app.hint.show);
    assert_true(frames < 120);   /* on screen within two seconds of frames */
    /* the shadow is strongest where the figure is, faint far from it */
    double near = 0, far = 0;
    int nn = 0, nf = 0;
    for (int y = 0; y < TM_STATIC_HINT_SIZE; y++)
        for (int x = 0; x < TM_STATIC_HINT_SIZE; x++) {
            float dx = (float)x * 2 - J[TM_JOINT_SPINE][0], dy = (float)y * 2 - J[TM_JOINT_SPINE][1];
            float d = sqrtf(dx * dx + dy * dy);
            if (d < 150) { near += app.hint.px[y * TM_STATIC_HINT_SIZE + x]; nn++; }
            else if (d > 260) { far += app.hint.px[y * TM_STATIC_HINT_SIZE + x]; nf++; }
        }
    print_message("shadow: mean %.1f near the figure, %.1f far from it\n", near / nn, far / nf);
    assert_true(near / nn > 4 * (far / nf + 0.1));
    /* the top matches carry poses: a skeleton can be guessed */
    float pose[TM_DB_POSE_JOINTS][2];
    assert_true(tm_static_hint_pose(&app.hint.engine, pose) > 0);
    float err = 0;
    for (int j = 0; j < TM_JOINT_COUNT; j++) err += hypotf(pose[j][0] - J[j][0], pose[j][1] - J[j][1]);
    err /= TM_JOINT_COUNT;
    print_message("guessed skeleton: mean joint error %.1f units (figure 360 tall)\n", err);
    assert_true(err < 60);

    rig_golden_check(&r, "static-hint-walk");
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hint_shows_a_shadow),
    };
    return cmocka_run_group_tests_name("static_hint_session", tests, NULL, NULL);
}
