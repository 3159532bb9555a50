/* test_replay_session.c — end to end through the real libevdev read path
 * (design §7, §9): evemu recordings of a pen session are written, played
 * into a fake evdev device frame by frame, read by platform/evdev with
 * libevdev, handed to the core, rendered and presented by the headless
 * backend.  Asserts on the document and on pixels (a golden image), and
 * counts heap allocations over a replay of more than 10,000 pen events. */
#include "tm_test.h"

#include <linux/input.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "alloc_count.h"
#include "ui/app.h"
#include "headless/display_headless.h"
#include "e2e_rig.h"
#include "golden.h"
#include "platform.h"

#define W RIG_W
#define H RIG_H

static tm_app_t app;
static rig_t *cur_rig;   /* the recording helpers below speak of this rig */

static void open_rig(rig_t *r, const char *session, const char *input_dir)
{
    tm_app_config_t ac = { .session_path = session, .autosave = session != NULL };
    rig_open(r, &app, &ac, input_dir);
    cur_rig = r;
}

static float fx_of(float x) { return rig_fx(cur_rig, x); }
static float fy_of(float y) { return rig_fy(cur_rig, y); }
#define rec_poly(w, xy, n, p0, p1) rec_poly(cur_rig, w, xy, n, p0, p1)
#define rec_circle(w, cx, cy, r, p0, p1) rec_circle(cur_rig, w, cx, cy, r, p0, p1)
#define rec_tap(w, b) rec_tap(cur_rig, w, b)
#define rec_erase(w, xy, n) rec_erase(cur_rig, w, xy, n)

/* A stick figure walking: frame 1 drawn, frames 2 and 3 copied and edited
 * with the eraser end of the pen. */
static void write_walk(const char *path)
{
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    assert_non_null(w);
    evemu_writer_set_frame_ms(w, 5);
    float ground[] = { 60, 520, 540, 520 };
    float body[] = { 300, 190, 300, 340 };
    float arm_l[] = { 300, 220, 250, 290 }, arm_r[] = { 300, 220, 350, 290 };
    float leg_l[] = { 300, 340, 260, 450 }, leg_r[] = { 300, 340, 340, 450 };
    rec_circle(w, 300, 150, 40, 0.2f, 0.9f);       /* head: pressure rises */
    rec_poly(w, body, 2, 1.0f, 0.4f);
    rec_poly(w, arm_l, 2, 0.5f, 0.5f);
    rec_poly(w, arm_r, 2, 0.5f, 0.5f);
    rec_poly(w, leg_l, 2, 0.8f, 0.3f);
    rec_poly(w, leg_r, 2, 0.8f, 0.3f);
    rec_poly(w, ground, 2, 0.3f, 0.3f);
    /* frame 2: the right arm swings forward, the ground is cut in two */
    rec_tap(w, TM_BTN_DUP);
    float wipe_arm[] = { 318, 245, 335, 270, 352, 293 };  /* clear of the body */
    rec_erase(w, wipe_arm, 3);
    float arm_r2[] = { 300, 220, 370, 250 };
    rec_poly(w, arm_r2, 2, 0.5f, 0.9f);
    float wipe_ground[] = { 150, 515, 150, 525 };
    rec_erase(w, wipe_ground, 2);
    /* frame 3: the left leg steps forward */
    rec_tap(w, TM_BTN_DUP);
    float wipe_leg[] = { 292, 362, 278, 400, 262, 448 };
    rec_erase(w, wipe_leg, 3);
    float leg_l2[] = { 300, 340, 230, 430 };
    rec_poly(w, leg_l2, 2, 0.9f, 0.2f);
    assert_int_equal(evemu_writer_close(w), 0);
}

static void test_three_frame_session(void **st)
{
    (void)st;
    rig_t r;
    const char *dir = tm_test_tmpdir("replay");
    char rec[600], session[600];
    snprintf(rec, sizeof rec, "%s/walk.evemu", dir);
    snprintf(session, sizeof session, "%s/session.tmsn", dir);
    open_rig(&r, session, NULL);
    write_walk(rec);
    rig_load(&r, rec);
    rig_play(&r);
    for (uint32_t f = 0; f < tm_doc_frame_count(&app.doc); f++)
        print_message("frame %u: %u strokes\n", f + 1, tm_doc_frame_at(&app.doc, f)->n);
    if (getenv("REPLAY_DUMP")) golden_write_png(getenv("REPLAY_DUMP"), app.px.fb, W, H, W);

    tm_doc_t *d = &app.doc;
    assert_int_equal(tm_doc_frame_count(d), 3);
    assert_int_equal(tm_doc_frame_at(d, 0)->n, 7);
    /* frame 2: the arm's hand end erased (a stub stays at the shoulder), a
     * new arm, the ground cut in two; frame 3: the leg likewise */
    assert_int_equal(tm_doc_frame_at(d, 1)->n, 9);
    assert_int_equal(tm_doc_frame_at(d, 2)->n, 10);
    /* pressure came through libevdev: the head's samples rise from light to firm */
    const tm_stroke_t *head = tm_doc_stroke(d, tm_doc_frame_at(d, 0)->strokes[0]);
    const tm_sample_t *p = tm_doc_stroke_samples(d, head);
    assert_true(p[1].p < 0.35f);
    assert_true(p[head->n_samples - 2].p > 0.8f);
    /* frame 1 keeps the first pose: undo history and duplicates are separate */
    const tm_stroke_t *arm1 = tm_doc_stroke(d, tm_doc_frame_at(d, 0)->strokes[3]);
    assert_float_equal(tm_doc_stroke_samples(d, arm1)[arm1->n_samples - 1].x, 350, 2.0);
    char why[256];
    assert_int_equal(tm_doc_check(d, why, sizeof why), 0);
    /* the autosave wrote it */
    assert_int_equal(app.save.saved_changes, d->changes);

    int w, h;
    const uint32_t *px = tm_headless_pixels(r.disp, &w, &h);
    golden_diff_t diff;
    if (golden_check("replay-walk-3frames", px, w, h, w, 24, 40, &diff, why, sizeof why) != 0)
        fail_msg("%s", why);
    rig_close(&r);
}

static void test_ten_thousand_events_no_allocation(void **st)
{
    (void)st;
    if (!alloc_count_available()) skip();
    rig_t r;
    const char *dir = tm_test_tmpdir("alloc");
    char rec[600], session[600];
    snprintf(rec, sizeof rec, "%s/scribble.evemu", dir);
    snprintf(session, sizeof session, "%s/session.tmsn", dir);
    open_rig(&r, session, NULL);
    /* scribbles, frame changes, erasing: > 10,000 pen events */
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    for (int s = 0; s < 60; s++) {
        float xy[2 * 30];
        for (int i = 0; i < 30; i++) {
            xy[2 * i] = 60 + (float)((s * 37 + i * 17) % 480);
            xy[2 * i + 1] = 60 + (float)((s * 53 + i * 29) % 480);
        }
        if (s % 7 == 6) rec_erase(w, xy, 8);
        else rec_poly(w, xy, 30, 0.2f + 0.01f * (float)(s % 50), 0.9f);
        if (s % 15 == 14) rec_tap(w, TM_BTN_DUP);
        if (s % 20 == 19) rec_tap(w, TM_BTN_UNDO);
    }
    long lines = evemu_writer_count(w);
    assert_int_equal(evemu_writer_close(w), 0);
    assert_true(lines > 10000);

    rig_load(&r, rec);
    alloc_count_arm();
    rig_play(&r);
    alloc_count_disarm();
    assert_true(r.events > 3000);          /* pen events after decoding (SYN frames) */
    long allocs = alloc_count_get();
    if (allocs) fail_msg("%ld heap allocations (%zu bytes) after start-up", allocs, alloc_count_bytes());
    assert_true(tm_doc_frame_count(&app.doc) >= 4);
    assert_int_equal(app.save.saved_changes, app.doc.changes);   /* autosave ran, without malloc */
    rig_close(&r);
}

/* The pen is unplugged halfway through a stroke: the stroke ends cleanly
 * where the pen was, the station says so and keeps running; plugged back
 * in, the pen draws again. */
static void test_pen_unplugged_mid_stroke(void **st)
{
    (void)st;
    rig_t r;
    const char *dir = tm_test_tmpdir("unplug");
    char rec[600], rec2[600], node[700];
    snprintf(rec, sizeof rec, "%s/unplug.evemu", dir);
    snprintf(rec2, sizeof rec2, "%s/again.evemu", dir);
    snprintf(node, sizeof node, "%s/event0", dir);
    open_rig(&r, NULL, dir);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    evemu_writer_hover_f(w, fx_of(100), fy_of(300));
    evemu_writer_down_f(w, fx_of(100), fy_of(300), 0.7f);
    for (int i = 1; i <= 50; i++) evemu_writer_move_f(w, fx_of(100 + 4.0f * (float)i), fy_of(300), 0.7f);
    evemu_writer_vanish(w);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&r, rec);
    rig_play(&r);
    assert_true(fake_evdev_vanished(r.fake));
    assert_false(app.doc.drawing);
    assert_int_equal(tm_doc_frame_at(&app.doc, 0)->n, 1);
    const tm_stroke_t *s = tm_doc_stroke(&app.doc, tm_doc_frame_at(&app.doc, 0)->strokes[0]);
    /* events still queued when the device went are lost, as with a real
     * unplug; the stroke ends at the last position that was read */
    float end_x = tm_doc_stroke_samples(&app.doc, s)[s->n_samples - 1].x;
    assert_true(end_x > 250 && end_x <= 300.5f);
    assert_true(s->n_curve >= 4);
    assert_non_null(strstr(app.msg.text, "disconnected"));
    assert_int_equal(tm_evdev_count(r.pens), 0);

    unlink(node);
    assert_int_equal(fake_evdev_replug(r.fake, node), 0);
    for (int i = 0; i < 10; i++) rig_frame(&r);
    assert_int_equal(tm_evdev_count(r.pens), 1);
    w = evemu_writer_open(rec2, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    float line[] = { 100, 400, 300, 420 };
    rec_poly(w, line, 2, 0.5f, 0.5f);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&r, rec2);
    rig_play(&r);
    assert_int_equal(tm_doc_frame_at(&app.doc, 0)->n, 2);
    char why[256];
    assert_int_equal(tm_doc_check(&app.doc, why, sizeof why), 0);
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_three_frame_session),
        cmocka_unit_test(test_ten_thousand_events_no_allocation),
        cmocka_unit_test(test_pen_unplugged_mid_stroke),
    };
    return cmocka_run_group_tests_name("replay_session", tests, NULL, NULL);
}
