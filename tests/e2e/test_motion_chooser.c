/* test_motion_chooser.c — the Motion chooser with the emulated pen on the
 * default database: the database offers at least eight motions; tapping
 * Motion opens a panel with a tile per motion (a name and a moving stick
 * figure); the previews move between display frames; tapping a tile
 * chooses that motion and closes the panel; tapping outside only closes
 * it.  The open panel is pinned with a golden image. */
#include "tm_test.h"

#include <stdio.h>
#include <string.h>

#include "e2e_rig.h"
#include "golden.h"
#include "ui/app_internal.h"   /* app_chooser_tile: where the tiles are */
#include "headless/display_headless.h"

static tm_app_t app;
static uint32_t shot[RIG_W * RIG_H];

/* A tap at screen pixel (x, y) as its own short recording. */
static void tap_at(rig_t *r, const char *dir, const char *name, float x, float y)
{
    x /= RIG_W;
    y /= RIG_H;
    char rec[600];
    snprintf(rec, sizeof rec, "%s/%s.evemu", dir, name);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    evemu_writer_hover_f(w, x, y);
    evemu_writer_down_f(w, x, y, 0.5f);
    evemu_writer_up(w);
    evemu_writer_leave(w);
    evemu_writer_wait(w, 60);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(r, rec);
    rig_play(r);
}

static int tile_of(const char *label)
{
    for (int i = 0; i < app.moving.anim.n_labels; i++)
        if (!strcmp(app.moving.anim.labels[i], label)) return i;
    return -1;
}

static void test_chooser(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("chooser");
    rig_t r;
    rig_open_db(&r, &app, NULL);
    int n = app.moving.anim.n_labels;
    assert_true(n >= 8);
    assert_string_equal(tm_animate_label(&app.moving.anim), "walk");
    rig_frame(&r);
    assert_non_null(strstr(app.layout.buttons[TM_BTN_MOTION].label, "Walk"));

    /* Motion opens the chooser: a tile per motion, each with a preview */
    tm_rect_t mb = app.layout.buttons[TM_BTN_MOTION].r;
    char rec[600];
    snprintf(rec, sizeof rec, "%s/open.evemu", dir);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_tap(&r, w, TM_BTN_MOTION);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&r, rec);
    rig_play(&r);
    assert_true(app.moving.chooser.open);
    for (int i = 0; i < n; i++) {
        assert_true(app.moving.chooser.clip[i] >= 0);
        tm_rect_t t = app_chooser_tile(&app, i);
        assert_false(tm_rect_empty(tm_rect_intersect(t, app.layout.canvas)));
    }
    int gw, gh;
    const uint32_t *px = tm_headless_pixels(r.disp, &gw, &gh);
    char why[256];
    golden_diff_t diff;
    if (golden_check("motion-chooser", px, gw, gh, gw, 24, 60, &diff, why, sizeof why) != 0) fail_msg("%s", why);

    /* the previews move: a few frames later the tiles' pixels differ */
    memcpy(shot, px, sizeof(uint32_t) * (size_t)gw * (size_t)gh);
    for (int k = 0; k < 10; k++) rig_frame(&r);
    px = tm_headless_pixels(r.disp, &gw, &gh);
    int moved = 0;
    for (int i = 0; i < n; i++) {
        tm_rect_t t = app_chooser_tile(&app, i);
        long d = 0;
        for (int y = t.y; y < t.y + t.h; y++)
            for (int x = t.x; x < t.x + t.w; x++) d += px[y * gw + x] != shot[y * gw + x];
        moved += d > 20;
    }
    assert_true(moved >= n - 1);   /* every motion moves (a bow may rest a moment) */

    /* a tile chooses its motion and closes the panel */
    int jj = tile_of("jumping-jacks");
    assert_true(jj >= 0);
    tm_rect_t t = app_chooser_tile(&app, jj);
    tap_at(&r, dir, "pick", t.x + t.w / 2.0f, t.y + t.h / 2.0f);
    assert_false(app.moving.chooser.open);
    assert_string_equal(tm_animate_label(&app.moving.anim), "jumping-jacks");
    assert_non_null(strstr(app.layout.buttons[TM_BTN_MOTION].label, "Jumping jacks"));

    /* tapping outside the tiles closes it without a change */
    tap_at(&r, dir, "reopen", mb.x + mb.w / 2.0f, mb.y + mb.h / 2.0f);
    assert_true(app.moving.chooser.open);
    tap_at(&r, dir, "outside", app.layout.canvas.x + 4.0f, app.layout.canvas.y + 4.0f);
    assert_false(app.moving.chooser.open);
    assert_string_equal(tm_animate_label(&app.moving.anim), "jumping-jacks");
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chooser),
    };
    return cmocka_run_group_tests_name("motion_chooser", tests, NULL, NULL);
}
