/* test_palm.c — pen and palm on a pen display with a touch layer: two
 * emulated devices (the Wacom-like pen of evemu_write.h and a multi-touch
 * screen that reports contact sizes), read through the real libevdev
 * backend into the core, each replaying its own recording on one
 * timeline.  A palm landing mid-stroke draws nothing and leaves the pen's
 * stroke whole; a fingertip while the pen hovers, and within half a second
 * after it left, draws nothing, later it draws; a large contact with no
 * pen near is a palm and draws nothing; a finger stroke under way ends
 * when the pen comes near. */
#include "tm_test.h"

#include <linux/input.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "e2e_rig.h"

static tm_app_t app;

/* A 10-finger touch screen over the 1280 × 800 display, 16 units/mm
 * (256 × 160 mm), with contact sizes in the same units. */
static const uint16_t touch_keys[] = { BTN_TOUCH };
static const evemu_abs_t touch_abs[] = {
    { ABS_MT_SLOT, 0, 9, 0, 0, 0 },
    { ABS_MT_TOUCH_MAJOR, 0, 4095, 0, 0, 16 },
    { ABS_MT_POSITION_X, 0, 4095, 0, 0, 16 },
    { ABS_MT_POSITION_Y, 0, 2559, 0, 0, 16 },
    { ABS_MT_TRACKING_ID, 0, 65535, 0, 0, 0 },
};
static const evemu_desc_t touch_desc = {
    "Pen display touch layer", 0x18, 0x056a, 0x0399, 0x0100, 1u << INPUT_PROP_DIRECT,
    touch_keys, 1, touch_abs, 5, NULL, 0, NULL, 0
};

typedef struct {
    rig_t r;
    fake_evdev_t *touch;
    char dir[512];
} world_t;

static void world_open(world_t *w, const tm_app_config_t *cfg)
{
    snprintf(w->dir, sizeof w->dir, "%s", tm_test_tmpdir("palm"));
    rig_open(&w->r, &app, cfg, NULL);
    w->touch = fake_evdev_new_from_desc(&touch_desc);
    assert_non_null(w->touch);
    assert_true(tm_evdev_add_fd(w->r.pens, fake_evdev_fd(w->touch), "fake touch") >= 0);
    assert_int_equal(tm_evdev_count(w->r.pens), 2);
    for (int i = 0; i < 4; i++) rig_frame(&w->r);   /* the devices are announced */
}

static void world_close(world_t *w)
{
    fake_evdev_free(w->touch);
    rig_close(&w->r);
}

/* Screen pixels of a document point, in touch-screen units. */
static int tx(const world_t *w, float doc_x) { return (int)lroundf(rig_fx(&w->r, doc_x) * 4095.0f); }
static int ty(const world_t *w, float doc_y) { return (int)lroundf(rig_fy(&w->r, doc_y) * 2559.0f); }

/* A contact of `mm` millimetres from (x0, y0) to (x1, y1) in document
 * units, `frames` frames at 100 Hz, then lifted. */
static void rec_contact(const world_t *w, evemu_writer_t *e, float x0, float y0, float x1, float y1, int frames, int mm)
{
    evemu_writer_set_frame_ms(e, 10);
    for (int k = 0; k <= frames; k++) {
        float t = (float)k / (float)frames;
        evemu_writer_event(e, EV_ABS, ABS_MT_SLOT, 0);
        if (k == 0) evemu_writer_event(e, EV_ABS, ABS_MT_TRACKING_ID, 11);
        evemu_writer_event(e, EV_ABS, ABS_MT_POSITION_X, tx(w, x0 + (x1 - x0) * t));
        evemu_writer_event(e, EV_ABS, ABS_MT_POSITION_Y, ty(w, y0 + (y1 - y0) * t));
        evemu_writer_event(e, EV_ABS, ABS_MT_TOUCH_MAJOR, mm * 16 + (k & 1));
        if (k == 0) evemu_writer_event(e, EV_KEY, BTN_TOUCH, 1);
        evemu_writer_syn(e);
    }
    evemu_writer_event(e, EV_ABS, ABS_MT_TRACKING_ID, -1);
    evemu_writer_event(e, EV_KEY, BTN_TOUCH, 0);
    evemu_writer_syn(e);
}

/* Plays the pen's recording from pen_at_ms and the touch screen's from
 * touch_at_ms on (a recording's time starts at its first event), a display
 * frame (16 ms) at a time, then idles. */
static void play_both(world_t *w, const char *pen_rec, uint32_t pen_at_ms, const char *touch_rec, uint32_t touch_at_ms)
{
    if (pen_rec) assert_int_equal(fake_evdev_load_recording(w->r.fake, pen_rec), 0);
    if (touch_rec) assert_int_equal(fake_evdev_load_recording(w->touch, touch_rec), 0);
    uint32_t end = touch_at_ms + (touch_rec ? fake_evdev_play_duration(w->touch) : 0);
    if (pen_rec && pen_at_ms + fake_evdev_play_duration(w->r.fake) > end) end = pen_at_ms + fake_evdev_play_duration(w->r.fake);
    for (uint32_t t = 0; t <= end + 32; t += 16) {
        if (pen_rec && t >= pen_at_ms) fake_evdev_play(w->r.fake, t - pen_at_ms);
        if (touch_rec && t >= touch_at_ms) fake_evdev_play(w->touch, t - touch_at_ms);
        rig_frame(&w->r);
    }
    for (int i = 0; i < 10; i++) rig_frame(&w->r);
}

static uint32_t strokes(void) { return tm_doc_frame_at(&app.doc, app.doc.cur)->n; }

static void test_palm_mid_stroke(void **st)
{
    (void)st;
    world_t w;
    tm_app_config_t cfg = { 0 };
    world_open(&w, &cfg);
    char pen[600], touch[600];
    snprintf(pen, sizeof pen, "%s/pen.evemu", w.dir);
    snprintf(touch, sizeof touch, "%s/palm.evemu", w.dir);
    /* the pen draws a line across the canvas for about 0.7 s ... */
    evemu_writer_t *e = evemu_writer_open(pen, evemu_desc_pen());
    float line[] = { 100, 250, 500, 250 };
    rec_poly(&w.r, e, line, 2, 0.6f, 0.6f);
    assert_int_equal(evemu_writer_close(e), 0);
    /* ... and 0.2 s in, the hand holding it lands below and slides */
    e = evemu_writer_open(touch, &touch_desc);
    rec_contact(&w, e, 420, 480, 300, 520, 30, 45);
    assert_int_equal(evemu_writer_close(e), 0);
    play_both(&w, pen, 0, touch, 200);

    assert_int_equal(strokes(), 1);
    const tm_frame_t *f = tm_doc_frame_at(&app.doc, 0);
    const tm_stroke_t *s = tm_doc_stroke_c(&app.doc, f->strokes[0]);
    print_message("one stroke, bbox %.0f,%.0f - %.0f,%.0f\n", s->bbox[0], s->bbox[1], s->bbox[2], s->bbox[3]);
    assert_true(s->bbox[0] < 110 && s->bbox[2] > 490);          /* the pen's line, whole */
    assert_true(s->bbox[1] > 240 && s->bbox[3] < 260);          /* nothing from the palm */
    assert_false(app.pen.down);
    world_close(&w);
}

static void test_fingers_near_the_pen(void **st)
{
    (void)st;
    world_t w;
    tm_app_config_t cfg = { 0 };
    world_open(&w, &cfg);
    char pen[600], touch[600];
    snprintf(pen, sizeof pen, "%s/hover.evemu", w.dir);
    snprintf(touch, sizeof touch, "%s/finger.evemu", w.dir);
    /* the pen hovers for 0.6 s, then leaves */
    evemu_writer_t *e = evemu_writer_open(pen, evemu_desc_pen());
    for (int k = 0; k < 120; k++) evemu_writer_hover_f(e, rig_fx(&w.r, 300 + k), rig_fy(&w.r, 100));
    evemu_writer_leave(e);
    assert_int_equal(evemu_writer_close(e), 0);
    e = evemu_writer_open(touch, &touch_desc);
    rec_contact(&w, e, 100, 400, 400, 400, 20, 8);   /* a fingertip: 8 mm */
    assert_int_equal(evemu_writer_close(e), 0);

    play_both(&w, pen, 0, touch, 100);                    /* while the pen hovers */
    assert_int_equal(strokes(), 0);
    play_both(&w, pen, 0, touch, 600 + 200);              /* 0.2 s after it left */
    assert_int_equal(strokes(), 0);
    play_both(&w, NULL, 0, touch, 0);                     /* long after */
    assert_int_equal(strokes(), 1);
    world_close(&w);
}

static void test_palm_alone_and_a_cut_finger(void **st)
{
    (void)st;
    world_t w;
    tm_app_config_t cfg = { 0 };
    world_open(&w, &cfg);
    char touch[600], pen[600];
    snprintf(touch, sizeof touch, "%s/palm-alone.evemu", w.dir);
    evemu_writer_t *e = evemu_writer_open(touch, &touch_desc);
    rec_contact(&w, e, 100, 400, 400, 420, 20, 35);  /* 35 mm: a palm */
    assert_int_equal(evemu_writer_close(e), 0);
    play_both(&w, NULL, 0, touch, 0);
    assert_int_equal(strokes(), 0);

    /* a finger draws; 0.15 s in the pen comes near and draws: the
     * finger's stroke ends where the pen arrived, the pen's is its own */
    snprintf(touch, sizeof touch, "%s/finger-long.evemu", w.dir);
    e = evemu_writer_open(touch, &touch_desc);
    rec_contact(&w, e, 100, 450, 500, 450, 40, 9);
    assert_int_equal(evemu_writer_close(e), 0);
    snprintf(pen, sizeof pen, "%s/pen-late.evemu", w.dir);
    e = evemu_writer_open(pen, evemu_desc_pen());
    float line[] = { 100, 150, 400, 150 };
    rec_poly(&w.r, e, line, 2, 0.6f, 0.6f);
    assert_int_equal(evemu_writer_close(e), 0);
    play_both(&w, pen, 150, touch, 0);
    assert_int_equal(strokes(), 2);
    const tm_frame_t *f = tm_doc_frame_at(&app.doc, 0);
    const tm_stroke_t *finger = tm_doc_stroke_c(&app.doc, f->strokes[0]);
    const tm_stroke_t *pen_s = tm_doc_stroke_c(&app.doc, f->strokes[1]);
    print_message("finger stroke ends at x %.0f (of 500); pen stroke y %.0f-%.0f\n", finger->bbox[2], pen_s->bbox[1], pen_s->bbox[3]);
    assert_true(finger->bbox[2] < 350);
    assert_true(pen_s->bbox[1] > 140 && pen_s->bbox[3] < 160);
    world_close(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_palm_mid_stroke),
        cmocka_unit_test(test_fingers_near_the_pen),
        cmocka_unit_test(test_palm_alone_and_a_cut_finger),
    };
    return cmocka_run_group_tests_name("palm", tests, NULL, NULL);
}
