/* test_repaint.c — the screen after every mode change is the screen a full
 * redraw gives.  A figure is drawn with the emulated pen on the default
 * database, then the station goes through each mode transition (draw →
 * skeleton → rig → fix rig → draw, hint on and off, play and stop, the
 * Motion chooser open and closed, a frame added and deleted); after each,
 * the incrementally rendered framebuffer is compared pixel for pixel with
 * tm_app_invalidate + tm_app_render of the same state.  Rig pressed in
 * Skeleton mode (a change that must clear the joint figure and its prompt
 * from the side panel) is also pinned with a golden image.  Taps go straight to
 * tm_app_event at the button's centre; the figure goes through libevdev. */
#include "tm_test.h"

#include <stdio.h>
#include <string.h>

#include "e2e_rig.h"
#include "golden.h"
#include "headless/display_headless.h"
#include "ui/app_internal.h"   /* app_next_joint */

static tm_app_t app;
static uint32_t incremental[RIG_W * RIG_H];

/* The incremental framebuffer against a full redraw of the same state. */
static void check_full(rig_t *r, const char *step)
{
    (void)r;
    int w = app.layout.w, h = app.layout.h;
    memcpy(incremental, app.px.fb, sizeof(uint32_t) * (size_t)w * (size_t)h);
    tm_rect_t rects[TM_MAX_DIRTY];
    tm_app_invalidate(&app);
    tm_app_render(&app, rects, TM_MAX_DIRTY);
    int differ = 0, fx = -1, fy = -1, lx = 0, ly = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            if (incremental[y * w + x] != app.px.fb[y * w + x]) {
                if (!differ) { fx = x; fy = y; }
                lx = x; ly = y;
                differ++;
            }
    print_message("%-34s %d pixels differ from a full redraw\n", step, differ);
    if (differ) {
        char path[256];
        snprintf(path, sizeof path, "build/golden-fail/repaint-%s.png", step);
        golden_write_png(path, incremental, w, h, w);
        fail_msg("after %s the screen is stale: %d pixels differ from a full redraw, first (%d,%d), last (%d,%d); "
                 "the incremental screen is %s", step, differ, fx, fy, lx, ly, path);
    }
}

static void test_mode_transitions(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("repaint");
    rig_t r;
    rig_open_db(&r, &app, NULL);
    rig_frame(&r);
    check_full(&r, "start");

    float J[TM_JOINT_COUNT][2];
    rig_db_pose(&r, "walk", 10, 90, J);
    rig_draw_figure(&r, dir, J);
    check_full(&r, "figure-drawn");

    /* Skeleton → Rig: the sequence that once left the side panel stale */
    rig_tap_button(&r, TM_BTN_SKELETON);
    check_full(&r, "skeleton-on");
    rig_mark_joints(&r, J);
    assert_int_equal(app_next_joint(&app), -1);
    check_full(&r, "skeleton-marked");
    rig_tap_button(&r, TM_BTN_RIG);
    assert_int_equal(app.pen.mode, TM_MODE_DRAW);
    assert_true(app.moving.rig_view);
    int gw, gh;
    const uint32_t *px = tm_headless_pixels(r.disp, &gw, &gh);
    golden_diff_t diff;
    char why[256];
    if (golden_check("repaint-skeleton-rig", px, gw, gh, gw, 24, 60, &diff, why, sizeof why) != 0) fail_msg("%s", why);
    check_full(&r, "skeleton-then-rig");

    rig_tap_button(&r, TM_BTN_FIXRIG);
    assert_int_equal(app.pen.mode, TM_MODE_FIXRIG);
    check_full(&r, "fix-rig-on");
    rig_tap_doc(&r, J[TM_JOINT_L_WRIST][0], J[TM_JOINT_L_WRIST][1]);
    check_full(&r, "fix-rig-stroke-chosen");
    rig_tap_button(&r, TM_BTN_FIXRIG);
    assert_int_equal(app.pen.mode, TM_MODE_DRAW);
    check_full(&r, "fix-rig-off");
    rig_tap_button(&r, TM_BTN_RIG);
    rig_tap_button(&r, TM_BTN_RIG);
    check_full(&r, "rig-off");

    /* the static hint: computed, hidden, shown */
    rig_tap_button(&r, TM_BTN_HINT);
    check_full(&r, "hint-busy");
    rig_settle(&r);
    assert_true(app.hint.have);
    check_full(&r, "hint-on");
    rig_tap_button(&r, TM_BTN_SHOWHINT);
    check_full(&r, "hint-hidden");
    rig_tap_button(&r, TM_BTN_SHOWHINT);
    check_full(&r, "hint-shown");

    /* a next frame, playback, stop */
    rig_tap_button(&r, TM_BTN_NEXTPOSE);
    rig_settle(&r);
    assert_int_equal(tm_doc_frame_count(&app.doc), 2);
    check_full(&r, "next-frame");
    rig_tap_button(&r, TM_BTN_PLAY);
    assert_true(app.play.playing);
    check_full(&r, "play");
    for (int i = 0; i < 12; i++) rig_frame(&r);
    check_full(&r, "playing");
    rig_tap_button(&r, TM_BTN_PLAY);
    assert_false(app.play.playing);
    rig_settle(&r);
    check_full(&r, "stop");

    /* the Motion chooser, open and closed */
    rig_tap_button(&r, TM_BTN_MOTION);
    assert_true(app.moving.chooser.open);
    check_full(&r, "chooser-open");
    rig_tap_screen(&r, (float)app.layout.canvas.x + 4, (float)app.layout.canvas.y + 4);
    assert_false(app.moving.chooser.open);
    check_full(&r, "chooser-closed");

    /* a new empty frame, then deleting it: back on a drawn frame */
    rig_tap_button(&r, TM_BTN_ADD);
    rig_settle(&r);
    check_full(&r, "empty-frame");
    rig_tap_button(&r, TM_BTN_DEL);
    rig_settle(&r);
    check_full(&r, "frame-deleted");
    rig_tap_button(&r, TM_BTN_SKELETON);
    check_full(&r, "skeleton-again");
    rig_tap_button(&r, TM_BTN_SKELETON);
    check_full(&r, "draw-again");
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mode_transitions),
    };
    return cmocka_run_group_tests_name("repaint", tests, NULL, NULL);
}
