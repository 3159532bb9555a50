/* test_mark_session.c — marking a skeleton by hand with the emulated pen
 * at the pen-sized targets (tm_config.h TM_MARK_*): a figure is drawn over
 * a walking pose of the default database, every joint is tapped in the
 * order the screen asks, then a joint is grabbed by a press 20 px from it
 * (beyond the old 16 px reach, within the 24 px one) and dragged: while
 * the pen is down the joint rides TM_MARK_LIFT_PX above the tip (the
 * screen is pinned there with a golden image), and the release leaves it
 * there.  A press farther than the touch radius from every joint moves
 * nothing and leaves no undo step; Undo takes back the drag, then the last
 * tap, Redo brings the tap back, in turn with the strokes on the same
 * stack.  The prompt naming the joint is at least 22 px. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "e2e_rig.h"
#include "draw/text.h"
#include "motion/skeleton.h"

static tm_app_t app;

/* A drag from one screen point to another. */
static void rec_drag_px(evemu_writer_t *w, float x0, float y0, float x1, float y1, int up)
{
    evemu_writer_hover_f(w, x0 / RIG_W, y0 / RIG_H);
    evemu_writer_down_f(w, x0 / RIG_W, y0 / RIG_H, 0.5f);
    for (int k = 1; k <= 20; k++) {
        float t = (float)k / 20.0f;
        evemu_writer_move_f(w, (x0 + (x1 - x0) * t) / RIG_W, (y0 + (y1 - y0) * t) / RIG_H, 0.5f);
    }
    evemu_writer_wait(w, 80);
    if (up) {
        evemu_writer_up(w);
        evemu_writer_leave(w);
        evemu_writer_wait(w, 60);
    }
}

/* A recording of one tap on a button. */
static void write_button_tap(const rig_t *r, const char *path, int button)
{
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_tap(r, w, button);
    assert_int_equal(evemu_writer_close(w), 0);
}

static void play_file(rig_t *r, const char *path)
{
    rig_load(r, path);
    rig_play(r);
}

static float sx(float doc_x) { return app.layout.to_screen.ox + doc_x * app.layout.to_screen.scale; }
static float sy(float doc_y) { return app.layout.to_screen.oy + doc_y * app.layout.to_screen.scale; }

static void test_mark_by_hand(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("mark");
    char rec[600];
    rig_t r;
    rig_open_db(&r, &app, NULL);
    assert_float_equal(app.layout.ui, 1.0, 1e-6);   /* 1280×800: the sizes as written */
    /* the prompt font that names the joint */
    assert_true(app.text.height[TM_FONT_PROMPT] >= 22);

    float J[TM_JOINT_COUNT][2];
    rig_db_pose(&r, "walk", 6, 0, J);   /* a walking pose, front view */
    snprintf(rec, sizeof rec, "%s/mark.evemu", dir);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_figure(&r, w, J);
    rec_mark_joints(&r, w, J);
    assert_int_equal(evemu_writer_close(w), 0);
    play_file(&r, rec);

    tm_doc_t *d = &app.doc;
    const tm_sketch_skeleton_t *sk = tm_animate_skeleton(&app.moving.anim, d, d->cur);
    assert_non_null(sk);
    assert_true(tm_sketch_skeleton_complete(sk));
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_float_equal(sk->joints[j][0], J[j][0], 1.5);   /* a tap places the joint at the tip */
        assert_float_equal(sk->joints[j][1], J[j][1], 1.5);
    }
    assert_int_equal(app.pen.mode, TM_MODE_MARK);
    uint32_t undo_marked = d->n_undo;   /* the strokes and a step a tap */
    assert_true(undo_marked >= TM_JOINT_COUNT);

    /* grab the left wrist 20 px to its right and drag it 50 px left, 60
     * px down; the pen stays down: the joint rides above the tip */
    const int wj = TM_JOINT_L_WRIST;
    float gx = sx(J[wj][0]) + 20.0f, gy = sy(J[wj][1]);
    float tx = gx - 50.0f, ty = gy + 60.0f;
    snprintf(rec, sizeof rec, "%s/drag.evemu", dir);
    w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_drag_px(w, gx, gy, tx, ty, 0);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&r, rec);
    rig_play_through(&r);
    assert_int_equal(app.moving.drag_joint, wj);
    assert_true(app.moving.lifted);
    float lift = (float)TM_MARK_LIFT_PX / app.layout.to_screen.scale;
    float ex = (tx - app.layout.to_screen.ox) / app.layout.to_screen.scale;
    float ey = (ty - app.layout.to_screen.oy) / app.layout.to_screen.scale - lift;
    assert_float_equal(sk->joints[wj][0], ex, 1.5);
    assert_float_equal(sk->joints[wj][1], ey, 1.5);
    rig_golden_check(&r, "mark-drag-lifted");

    /* the release leaves it there: one more undo step */
    snprintf(rec, sizeof rec, "%s/up.evemu", dir);
    w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    evemu_writer_down_f(w, tx / RIG_W, ty / RIG_H, 0.5f);   /* the pen is down already: no change */
    evemu_writer_up(w);
    evemu_writer_leave(w);
    evemu_writer_wait(w, 60);
    assert_int_equal(evemu_writer_close(w), 0);
    play_file(&r, rec);
    assert_int_equal(app.moving.drag_joint, -1);
    assert_float_equal(sk->joints[wj][0], ex, 1.5);
    assert_float_equal(sk->joints[wj][1], ey, 1.5);
    assert_int_equal(d->n_undo, undo_marked + 1);

    /* a press 30 px from every joint grabs nothing and leaves no step */
    float far_x = 0, far_y = 0;
    for (int k = 0; k < 400 && !far_x; k++) {
        float cx = sx(J[TM_JOINT_ROOT][0]) + (float)(k % 20 - 10) * 9.0f;
        float cy = sy(J[TM_JOINT_ROOT][1]) + (float)(k / 20 - 10) * 9.0f;
        float near = 1e9f;
        for (int j = 0; j < TM_JOINT_COUNT; j++)
            near = fminf(near, hypotf(sx(sk->joints[j][0]) - cx, sy(sk->joints[j][1]) - cy));
        if (near > 30.0f && near < 34.0f) { far_x = cx; far_y = cy; }
    }
    assert_true(far_x > 0);
    tm_sketch_skeleton_t keep = *sk;
    snprintf(rec, sizeof rec, "%s/miss.evemu", dir);
    w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_drag_px(w, far_x, far_y, far_x + 30.0f, far_y + 30.0f, 1);
    assert_int_equal(evemu_writer_close(w), 0);
    play_file(&r, rec);
    assert_memory_equal(&keep, sk, sizeof keep);
    assert_int_equal(d->n_undo, undo_marked + 1);

    /* Undo takes back the drag, then the last tap; Redo brings the tap back */
    char undo_rec[600];
    snprintf(undo_rec, sizeof undo_rec, "%s/undo.evemu", dir);
    write_button_tap(&r, undo_rec, TM_BTN_UNDO);
    play_file(&r, undo_rec);
    sk = tm_animate_skeleton(&app.moving.anim, d, d->cur);
    assert_float_equal(sk->joints[wj][0], J[wj][0], 1.5);
    assert_float_equal(sk->joints[wj][1], J[wj][1], 1.5);
    assert_true(tm_sketch_skeleton_complete(sk));

    play_file(&r, undo_rec);   /* Undo again */
    const int last = tm_skeleton_tap_order[TM_JOINT_COUNT - 1];
    sk = tm_animate_skeleton(&app.moving.anim, d, d->cur);
    assert_false(sk->placed[last]);
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        if (j != last) assert_true(sk->placed[j]);

    snprintf(rec, sizeof rec, "%s/redo.evemu", dir);
    write_button_tap(&r, rec, TM_BTN_REDO);
    play_file(&r, rec);
    sk = tm_animate_skeleton(&app.moving.anim, d, d->cur);
    assert_true(sk->placed[last]);
    assert_float_equal(sk->joints[last][0], J[last][0], 1.5);
    assert_float_equal(sk->joints[last][1], J[last][1], 1.5);
    /* the strokes are on the same stack, below the taps: once every tap
     * is taken back, the next Undo takes back the last stroke */
    const tm_frame_t *f = tm_doc_frame_at(d, d->cur);
    uint32_t strokes = f->n;
    for (int k = 0; k < TM_JOINT_COUNT; k++) play_file(&r, undo_rec);
    sk = tm_animate_skeleton(&app.moving.anim, d, d->cur);
    for (int j = 0; j < TM_JOINT_COUNT; j++) assert_false(sk && sk->placed[j]);
    assert_int_equal(tm_doc_frame_at(d, d->cur)->n, strokes);
    play_file(&r, undo_rec);
    assert_int_equal(tm_doc_frame_at(d, d->cur)->n, strokes - 1);
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mark_by_hand),
    };
    return cmocka_run_group_tests_name("mark_session", tests, NULL, NULL);
}
