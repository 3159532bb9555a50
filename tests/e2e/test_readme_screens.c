/* test_readme_screens.c — the README's pictures of a visitor's steps,
 * taken on the headless display at 1280 × 800 and kept at half size (a
 * few tens of KB each): a drawing with its shadow, the skeleton marked,
 * the rig, the animation strip after Fill 4, the Motion chooser, and the
 * kiosk's attract loop playing the visitor's animation.  Each step is
 * also checked (the state it shows is the state the station is in).
 * Written to build/screens/; with SCREENS_UPDATE=1 to assets/screens/, the
 * README's copies (look at them before committing). */
#include "tm_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "e2e_rig.h"
#include "golden.h"
#include "headless/display_headless.h"
#include "ui/app_internal.h"

static tm_app_t app;
static uint32_t half[(RIG_W / 2) * (RIG_H / 2)];

/* The screen at half size (a 2 × 2 box filter) as name.png. */
static void shoot(rig_t *r, const char *name)
{
    int w, h;
    const uint32_t *px = tm_headless_pixels(r->disp, &w, &h);
    int hw = w / 2, hh = h / 2;
    for (int y = 0; y < hh; y++)
        for (int x = 0; x < hw; x++) {
            const uint32_t p[4] = { px[(2 * y) * w + 2 * x], px[(2 * y) * w + 2 * x + 1],
                                    px[(2 * y + 1) * w + 2 * x], px[(2 * y + 1) * w + 2 * x + 1] };
            uint32_t out = 0;
            for (int c = 0; c < 24; c += 8) {
                unsigned s = 0;
                for (int k = 0; k < 4; k++) s += (p[k] >> c) & 255u;
                out |= ((s + 2) / 4) << c;
            }
            half[y * hw + x] = out;
        }
    const char *upd = getenv("SCREENS_UPDATE");
    const char *dir = upd && *upd == '1' ? "assets/screens" : "build/screens";
    mkdir(dir, 0755);
    char path[256];
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    assert_int_equal(golden_write_png(path, half, hw, hh, hw), 0);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    print_message("%s: %ld bytes\n", path, (long)st.st_size);
    assert_true(st.st_size < 120 * 1024);
}

static void test_visitor_steps(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("screens");
    char session[600];
    snprintf(session, sizeof session, "%s/session.tmsn", dir);
    mkdir("build", 0755);
    rig_t r;
    tm_app_config_t cfg = { .db_path = rig_default_db(), .session_path = session, .kiosk = 1, .export_folder = dir,
                            .idle_ms = 600000, .attract_ms = 30000, .idle_export = 0 };
    rig_open_db(&r, &app, &cfg);

    /* 1: a figure drawn, Hint: the shadow under it and in the side window */
    float J[TM_JOINT_COUNT][2];
    rig_db_pose(&r, "walk", 10, 90, J);
    rig_draw_figure(&r, dir, J);
    rig_tap_button(&r, TM_BTN_HINT);
    rig_settle(&r);
    assert_true(app.hint.have);
    app.msg.text[0] = 0;
    tm_app_invalidate(&app);
    rig_frame(&r);
    shoot(&r, "1-drawing-and-shadow");

    /* 2: the skeleton marked, joint by joint */
    rig_tap_button(&r, TM_BTN_SKELETON);
    rig_mark_joints(&r, J);
    assert_int_equal(app_next_joint(&app), -1);
    shoot(&r, "2-skeleton-marked");

    /* 3: rigged: each stroke in the colour of its bone */
    rig_tap_button(&r, TM_BTN_RIG);
    assert_true(app.moving.rig_view);
    shoot(&r, "3-rigged");

    /* 4: Fill 4: the next frames from motion capture, in the strip */
    rig_tap_button(&r, TM_BTN_FILL);
    rig_settle(&r);
    assert_int_equal(tm_doc_frame_count(&app.doc), 5);
    shoot(&r, "4-animation-strip");

    /* 5: the Motion chooser */
    rig_tap_button(&r, TM_BTN_MOTION);
    assert_true(app.moving.chooser.open);
    for (int i = 0; i < 6; i++) rig_frame(&r);
    shoot(&r, "5-motion-chooser");
    rig_tap_screen(&r, (float)app.layout.canvas.x + 4, (float)app.layout.canvas.y + 4);

    /* 6: the visitor leaves: the attract loop plays their animation */
    r.now += cfg.idle_ms;
    for (int i = 0; i < 20; i++) rig_frame(&r);
    assert_true(app.kiosk.attract);
    assert_true(app.play.playing);
    shoot(&r, "6-kiosk-attract-loop");
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_visitor_steps),
    };
    return cmocka_run_group_tests_name("readme_screens", tests, NULL, NULL);
}
