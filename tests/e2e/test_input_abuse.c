/* test_input_abuse.c — pens that misbehave, through the real libevdev
 * backend: recordings with garbage values (coordinates,
 * pressure and tilt far outside the device's ranges, INT_MIN/INT_MAX),
 * events for codes the station has no use for (a pen that also has a
 * wheel, pad buttons, keys, a relative axis and scan codes), a stuck pen
 * (down for five minutes without a lift, still and then wandering), a
 * flood of SYN_DROPPED (recorded ones in a row and real buffer overflows)
 * and devices that come and go rapidly in a watched folder (vanish and
 * replug loops, mid-stroke too, with a keyboard appearing beside it).
 *
 * After each: the app still answers (a plain stroke afterwards is drawn),
 * the document is consistent (tm_doc_check), no stroke is being drawn
 * once the pen is gone, and every sample is finite, has a pressure in
 * [0, 1] and lies on the screen (document units of the screen's corners).
 * Depends on the e2e rig and fake_evdev. */
#include "tm_test.h"

#include <dirent.h>
#include <limits.h>
#include <linux/input.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ui/app.h"
#include "e2e_rig.h"

#define PEN_MAX_X 31496
#define PEN_MAX_Y 19685
#define PEN_MAX_P 2047

static tm_app_t app;
static rig_t rig;

/* ---- checks ---------------------------------------------------------------------- */
static void check_doc(const char *when)
{
    char why[256];
    if (tm_doc_check(&app.doc, why, sizeof why) != 0) fail_msg("%s: document inconsistent: %s", when, why);
    /* the screen's corners in document units: where a clamped pen can be */
    float x0 = (0 - app.layout.to_screen.ox) / app.layout.to_screen.scale - 1;
    float y0 = (0 - app.layout.to_screen.oy) / app.layout.to_screen.scale - 1;
    float x1 = ((float)RIG_W - app.layout.to_screen.ox) / app.layout.to_screen.scale + 1;
    float y1 = ((float)RIG_H - app.layout.to_screen.oy) / app.layout.to_screen.scale + 1;
    for (uint32_t f = 0; f < tm_doc_frame_count(&app.doc); f++) {
        const tm_frame_t *fr = tm_doc_frame_at_c(&app.doc, f);
        for (uint32_t i = 0; i < fr->n; i++) {
            const tm_stroke_t *s = tm_doc_stroke_c(&app.doc, fr->strokes[i]);
            assert_non_null(s);
            if (s->n_samples > TM_MAX_STROKE_SAMPLES) fail_msg("%s: a stroke of %u samples", when, s->n_samples);
            for (int k = 0; k < 4; k++)
                if (!isfinite(s->bbox[k])) fail_msg("%s: a stroke with a non-finite box", when);
            const tm_sample_t *p = tm_doc_stroke_samples(&app.doc, s);
            for (uint32_t k = 0; k < s->n_samples; k++)
                if (!isfinite(p[k].x) || !isfinite(p[k].y) || !(p[k].p >= 0 && p[k].p <= 1) || p[k].x < x0 ||
                    p[k].x > x1 || p[k].y < y0 || p[k].y > y1)
                    fail_msg("%s: frame %u stroke %u sample %u is (%g, %g) pressure %g: off the screen", when, f,
                             i, k, p[k].x, p[k].y, p[k].p);
        }
    }
}

static uint32_t strokes_now(void) { return tm_doc_frame_at_c(&app.doc, app.doc.cur)->n; }

static void frames(int n) { for (int i = 0; i < n; i++) rig_frame(&rig); }

/* ---- a raw pen on any fake ------------------------------------------------------- */
static void ev(fake_evdev_t *f, unsigned type, unsigned code, int value)
{
    struct input_event e;
    memset(&e, 0, sizeof e);
    e.type = (uint16_t)type;
    e.code = (uint16_t)code;
    e.value = value;
    (void)fake_evdev_write(f, &e, 1);   /* -1 once vanished: that is the point */
}
static void syn(fake_evdev_t *f) { ev(f, EV_SYN, SYN_REPORT, 0); }
static int dev_x(float doc_x) { return (int)(rig_fx(&rig, doc_x) * PEN_MAX_X); }
static int dev_y(float doc_y) { return (int)(rig_fy(&rig, doc_y) * PEN_MAX_Y); }

static void raw_sample(fake_evdev_t *f, int x, int y, int p)
{
    ev(f, EV_ABS, ABS_X, x);
    ev(f, EV_ABS, ABS_Y, y);
    ev(f, EV_ABS, ABS_PRESSURE, p);
    syn(f);
}

/* A plain stroke on the rig's own pen: proof that the station still draws. */
static void plain_stroke(fake_evdev_t *f, float y)
{
    uint32_t before = strokes_now();
    ev(f, EV_KEY, BTN_TOOL_PEN, 1);
    raw_sample(f, dev_x(100), dev_y(y), 0);
    ev(f, EV_KEY, BTN_TOUCH, 1);
    for (int i = 0; i <= 40; i++) {
        raw_sample(f, dev_x(100 + 10 * (float)i), dev_y(y), PEN_MAX_P / 2);
        if (i % 4 == 0) rig_frame(&rig);
    }
    ev(f, EV_KEY, BTN_TOUCH, 0);
    raw_sample(f, dev_x(500), dev_y(y), 0);
    ev(f, EV_KEY, BTN_TOOL_PEN, 0);
    syn(f);
    frames(3);
    if (strokes_now() != before + 1) fail_msg("a plain stroke after the abuse was not drawn (%u → %u)", before, strokes_now());
}

static void open_rig(const char *input_dir)
{
    tm_app_config_t ac = { 0 };
    rig_open(&rig, &app, &ac, input_dir);
    frames(2);
}

/* ---- garbage values ---------------------------------------------------------------- */
static void test_garbage_values(void **state)
{
    (void)state;
    open_rig(NULL);
    char rec[600];
    snprintf(rec, sizeof rec, "%s/garbage.evemu", tm_test_tmpdir("abuse-garbage"));
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    assert_non_null(w);
    /* fractions far outside the device range, written as they are */
    evemu_writer_hover_f(w, 40.0f, -25.0f);
    evemu_writer_down_f(w, -1e4f, 1e4f, 80.0f);
    for (int i = 0; i < 30; i++) evemu_writer_move_f(w, (float)(i % 2 ? 9e5 : -9e5), 0.5f, -50.0f);
    evemu_writer_up(w);
    /* raw extremes: every axis at INT_MIN / INT_MAX, tilt and distance too */
    const int vals[] = { INT_MAX, INT_MIN, -1, 0, INT_MAX - 1, 1 << 30, -(1 << 30) };
    for (int i = 0; i < 7; i++) {
        for (int j = 0; j < 7; j++) {
            evemu_writer_event(w, EV_ABS, ABS_X, vals[i]);
            evemu_writer_event(w, EV_ABS, ABS_Y, vals[j]);
            evemu_writer_event(w, EV_ABS, ABS_PRESSURE, vals[(i + j) % 7]);
            evemu_writer_event(w, EV_ABS, ABS_TILT_X, vals[j]);
            evemu_writer_event(w, EV_ABS, ABS_TILT_Y, vals[i]);
            evemu_writer_event(w, EV_ABS, ABS_DISTANCE, vals[(i * j) % 7]);
            evemu_writer_event(w, EV_KEY, BTN_TOUCH, (i + j) % 3 != 0);
            evemu_writer_event(w, EV_KEY, BTN_TOOL_RUBBER, j % 4 == 0);
            evemu_writer_event(w, EV_KEY, BTN_STYLUS, (int)(vals[i] & 1));
            evemu_writer_event(w, EV_MSC, MSC_SERIAL, vals[j]);
            evemu_writer_syn(w);
        }
    }
    /* key values that are not 0/1/2 */
    evemu_writer_event(w, EV_KEY, BTN_TOUCH, 7);
    evemu_writer_event(w, EV_KEY, BTN_TOOL_PEN, -3);
    evemu_writer_syn(w);
    /* then a clean lift: BTN_TOUCH says contact whatever the tool bits say */
    evemu_writer_event(w, EV_ABS, ABS_PRESSURE, 0);
    evemu_writer_event(w, EV_KEY, BTN_TOUCH, 0);
    evemu_writer_syn(w);
    evemu_writer_leave(w);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(&rig, rec);
    rig_play(&rig);
    check_doc("garbage values");
    plain_stroke(rig.fake, 560);
    check_doc("after garbage values");
    rig_close(&rig);
}

/* ---- codes the station has no use for ------------------------------------------------ */
static const uint16_t odd_keys[] = { BTN_TOOL_PEN, BTN_TOOL_RUBBER, BTN_TOUCH, BTN_STYLUS, BTN_STYLUS2,
                                     BTN_0, BTN_1, BTN_TOOL_BRUSH, BTN_TOOL_AIRBRUSH, BTN_TOOL_MOUSE,
                                     BTN_TOOL_LENS, BTN_TOOL_DOUBLETAP, KEY_A, KEY_PROG1, BTN_LEFT };
static const evemu_abs_t odd_abs[] = {
    { ABS_X, 0, 31496, 4, 0, 200 }, { ABS_Y, 0, 19685, 4, 0, 200 }, { ABS_PRESSURE, 0, 2047, 0, 0, 0 },
    { ABS_DISTANCE, 0, 63, 0, 0, 0 }, { ABS_TILT_X, -64, 63, 0, 0, 57 }, { ABS_TILT_Y, -64, 63, 0, 0, 57 },
    { ABS_Z, -900, 899, 0, 0, 0 }, { ABS_WHEEL, 0, 1023, 0, 0, 0 }, { ABS_THROTTLE, -1023, 1023, 0, 0, 0 },
    { ABS_MISC, 0, 0, 0, 0, 0 }, { ABS_RX, 5, 5, 0, 0, 0 },   /* degenerate ranges too */
};
static const uint16_t odd_rels[] = { REL_WHEEL, REL_HWHEEL };
static const uint16_t odd_mscs[] = { MSC_SERIAL, MSC_SCAN, MSC_RAW };
static const evemu_desc_t odd_pen = {
    "Odd Tablet Pen and Pad", 0x03, 0x056a, 0x0099, 0x0001, 0,
    odd_keys, (int)(sizeof odd_keys / sizeof odd_keys[0]), odd_abs, (int)(sizeof odd_abs / sizeof odd_abs[0]),
    odd_rels, 2, odd_mscs, 3
};

static void test_unknown_codes(void **state)
{
    (void)state;
    open_rig(NULL);
    fake_evdev_t *f = fake_evdev_new_from_desc(&odd_pen);
    assert_non_null(f);
    assert_true(tm_evdev_add_fd(rig.pens, fake_evdev_fd(f), "odd pen") >= 0);
    frames(2);
    uint32_t rng = 7;
    /* a stroke whose every frame also carries the pad's and the wheel's events,
     * then bursts of them alone, with tool changes between exotic tools */
    ev(f, EV_KEY, BTN_TOOL_PEN, 1);
    ev(f, EV_KEY, BTN_TOUCH, 1);
    for (int i = 0; i < 2000; i++) {
        rng = rng * 1103515245u + 12345u;
        int r = (int)(rng >> 8);
        ev(f, EV_ABS, ABS_X, dev_x(150 + (float)(i % 300)));
        ev(f, EV_ABS, ABS_Y, dev_y(150 + (float)(i % 7) * 40));
        ev(f, EV_ABS, ABS_PRESSURE, r % PEN_MAX_P);
        ev(f, EV_ABS, ABS_Z, r % 1800 - 900);
        ev(f, EV_ABS, ABS_WHEEL, r % 1024);
        ev(f, EV_ABS, ABS_THROTTLE, r % 2000 - 1000);
        ev(f, EV_ABS, ABS_MISC, r);
        ev(f, EV_ABS, ABS_RX, r);
        ev(f, EV_REL, REL_WHEEL, r % 5 - 2);
        ev(f, EV_REL, REL_HWHEEL, r % 3 - 1);
        ev(f, EV_MSC, MSC_SCAN, r);
        ev(f, EV_MSC, MSC_RAW, r);
        ev(f, EV_KEY, BTN_0, r & 1);
        ev(f, EV_KEY, KEY_A, (r >> 1) & 1);
        ev(f, EV_KEY, KEY_PROG1, (r >> 2) & 1);
        ev(f, EV_KEY, BTN_LEFT, (r >> 3) & 1);
        if (i % 97 == 0) {
            static const unsigned tools[] = { BTN_TOOL_BRUSH, BTN_TOOL_AIRBRUSH, BTN_TOOL_MOUSE,
                                              BTN_TOOL_LENS, BTN_TOOL_DOUBLETAP, BTN_TOOL_RUBBER, BTN_TOOL_PEN };
            ev(f, EV_KEY, tools[(i / 97) % 7], 1);
            ev(f, EV_KEY, tools[(i / 97 + 6) % 7], 0);
        }
        syn(f);
        if (i % 4 == 0) rig_frame(&rig);
    }
    ev(f, EV_KEY, BTN_TOUCH, 0);
    syn(f);
    frames(10);
    check_doc("unknown codes");
    assert_true(strokes_now() > 0);
    plain_stroke(rig.fake, 560);
    check_doc("after unknown codes");
    tm_evdev_close(rig.pens);   /* closes the adopted fds before the fakes go */
    rig.pens = NULL;
    fake_evdev_free(f);
    fake_evdev_free(rig.fake);
    tm_display_close(rig.disp);
}

/* ---- a stuck pen ---------------------------------------------------------------------- */
static void test_stuck_pen(void **state)
{
    (void)state;
    open_rig(NULL);
    fake_evdev_t *f = rig.fake;
    /* five minutes of a 200 Hz pen that never lifts: two minutes still
     * (every sample merges), three wandering (strokes split at the limit) */
    ev(f, EV_KEY, BTN_TOOL_PEN, 1);
    raw_sample(f, dev_x(300), dev_y(300), 0);
    ev(f, EV_KEY, BTN_TOUCH, 1);
    long samples = 0;
    int pending = 0;
    for (int ms = 0; ms < 5 * 60 * 1000; ms += 5) {
        float x = 300, y = 300;
        if (ms >= 120000) {
            float t = (float)(ms - 120000) / 1000.0f;
            x = 300 + 200 * sinf(t * 0.7f) * cosf(t * 0.13f);
            y = 300 + 200 * cosf(t * 0.5f);
        }
        raw_sample(f, dev_x(x) + (ms < 120000 ? (ms / 5) % 2 : 0), dev_y(y), PEN_MAX_P / 2 + (ms / 5) % 3);
        samples++;
        if (++pending == 3) { rig_frame(&rig); pending = 0; }   /* ~16 ms of pen per display frame */
    }
    frames(2);
    assert_true(app.doc.drawing);           /* still down: the stroke is open */
    check_doc("stuck pen, still down");
    ev(f, EV_KEY, BTN_TOUCH, 0);
    raw_sample(f, dev_x(300), dev_y(300), 0);
    ev(f, EV_KEY, BTN_TOOL_PEN, 0);
    syn(f);
    frames(5);
    assert_false(app.doc.drawing);
    uint32_t n = strokes_now();
    printf("stuck pen: %ld samples over 5 minutes became %u strokes\n", samples, n);
    assert_true(n >= 2);                    /* split, not dropped */
    check_doc("stuck pen");
    plain_stroke(f, 560);
    check_doc("after a stuck pen");
    rig_close(&rig);
}

/* ---- SYN_DROPPED -------------------------------------------------------------------- */
static void test_syn_dropped_flood(void **state)
{
    (void)state;
    open_rig(NULL);
    fake_evdev_t *f = rig.fake;
    /* recorded drops: a thousand in a row, in the middle of a stroke */
    ev(f, EV_KEY, BTN_TOOL_PEN, 1);
    raw_sample(f, dev_x(100), dev_y(100), 0);
    ev(f, EV_KEY, BTN_TOUCH, 1);
    for (int i = 0; i < 400; i++) {
        raw_sample(f, dev_x(100 + (float)i), dev_y(100 + (float)(i % 50)), 900);
        if (i % 10 == 5)
            for (int k = 0; k < 100; k++) ev(f, EV_SYN, SYN_DROPPED, 0);
        if (i % 3 == 0) rig_frame(&rig);
    }
    /* real overflows: 20,000 frames written while the station does not read */
    for (int i = 0; i < 20000; i++) raw_sample(f, dev_x(100 + (float)(i % 400)), dev_y(200 + (float)(i % 90)), 500 + i % 900);
    long overflows = fake_evdev_overflows(f);
    frames(3);
    /* the lift itself may be lost in a drop: the resync must still see it */
    ev(f, EV_KEY, BTN_TOUCH, 0);
    raw_sample(f, dev_x(100), dev_y(100), 0);
    for (int i = 0; i < 500; i++) ev(f, EV_SYN, SYN_DROPPED, 0);
    ev(f, EV_KEY, BTN_TOOL_PEN, 0);
    syn(f);
    frames(5);
    printf("SYN_DROPPED flood: %ld buffer overflows, %u resyncs\n", overflows, tm_evdev_resyncs(rig.pens));
    assert_true(overflows > 10);
    assert_true(tm_evdev_resyncs(rig.pens) > 10);
    assert_false(app.doc.drawing);          /* the lift was not lost */
    check_doc("SYN_DROPPED flood");
    plain_stroke(f, 560);
    check_doc("after a SYN_DROPPED flood");
    rig_close(&rig);
}

/* ---- devices that come and go -------------------------------------------------------- */
static int open_fds(void)
{
    int n = 0;
    DIR *d = opendir("/proc/self/fd");
    if (!d) return -1;
    while (readdir(d)) n++;
    closedir(d);
    return n;
}

static void test_devices_come_and_go(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("abuse-hotplug");
    open_rig(dir);
    char node[700], kbd_node[700];
    snprintf(node, sizeof node, "%s/event0", dir);
    snprintf(kbd_node, sizeof kbd_node, "%s/event1", dir);
    fake_evdev_t *f = rig.fake, *kbd = fake_evdev_new_from_desc(evemu_desc_keyboard());
    assert_non_null(kbd);
    frames(2);
    int fds0 = open_fds();
    for (int round = 0; round < 150; round++) {
        int mid_stroke = round % 3 == 0;
        if (mid_stroke) {
            ev(f, EV_KEY, BTN_TOOL_PEN, 1);
            raw_sample(f, dev_x(200), dev_y(200 + (float)(round % 50)), 0);
            ev(f, EV_KEY, BTN_TOUCH, 1);
            for (int i = 0; i < 12; i++) raw_sample(f, dev_x(200 + 5 * (float)i), dev_y(200 + (float)(round % 50)), 800);
            rig_frame(&rig);
            assert_true(app.doc.drawing || round > 0);
        }
        /* unplug; sometimes gone and back before the station looks */
        fake_evdev_vanish(f);
        if (round % 5 != 4) rig_frame(&rig);
        unlink(node);
        if (round % 2) {
            /* a keyboard appears and goes meanwhile: skipped, never opened for good */
            assert_int_equal(fake_evdev_replug(kbd, kbd_node), 0);
            rig_frame(&rig);
            fake_evdev_vanish(kbd);
            unlink(kbd_node);
        }
        assert_int_equal(fake_evdev_replug(f, node), 0);
        rig_frame(&rig);
        rig_frame(&rig);
        if (mid_stroke && app.doc.drawing) fail_msg("round %d: the stroke stayed open after the pen vanished", round);
    }
    frames(3);
    printf("hotplug: 150 unplug/replug rounds, %d devices open, %d fds before and %d after\n",
           tm_evdev_count(rig.pens), fds0, open_fds());
    assert_int_equal(tm_evdev_count(rig.pens), 1);
    assert_true(open_fds() <= fds0 + 2);    /* no fd left behind per round */
    check_doc("devices coming and going");
    plain_stroke(f, 560);
    check_doc("after devices came and went");
    fake_evdev_free(kbd);
    rig_close(&rig);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_garbage_values),
        cmocka_unit_test(test_unknown_codes),
        cmocka_unit_test(test_stuck_pen),
        cmocka_unit_test(test_syn_dropped_flood),
        cmocka_unit_test(test_devices_come_and_go),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
