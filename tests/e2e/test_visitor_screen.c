/* test_visitor_screen.c — what a visitor reads and sees, on the headless
 * display: a station without a database says so in one sentence (with the
 * command that builds it) and still draws; a grey button says why when
 * tapped; messages come only from what happened (an empty frame says
 * nothing about figures); off, on, disabled and busy buttons look
 * different, and so do Pen and Onion skin during playback, which says
 * "Playing — tap Stop"; nothing is said at start-up; deleting a frame brings the shadow of the frame
 * now shown back; Save is grey on an empty drawing and tells a number, the
 * folder going to the log; prompts are at least 22 px and buttons 48 px
 * tall at 1280 × 800, larger on a larger screen; the first-stroke prompt
 * is on the empty canvas until the first stroke; with finger drawing off
 * a touch presses buttons but does not draw.  Events go straight to
 * tm_app_event (the pen path is covered by the other e2e tests). */
#include "tm_test.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "e2e_rig.h"
#include "headless/display_headless.h"
#include "ui/app_internal.h"
#include "ui/settings.h"

static tm_app_t app;
static char logged[2048];

static void log_to_buffer(void *ctx, const char *line)
{
    (void)ctx;
    snprintf(logged + strlen(logged), sizeof logged - strlen(logged), "%s\n", line);
}

static void pen_event(rig_t *r, int type, float x, float y, int tool)
{
    tm_event_t e;
    memset(&e, 0, sizeof e);
    e.type = (uint8_t)type;
    e.x = x;
    e.y = y;
    e.pressure = type == TM_EV_PEN_UP ? 0 : 0.6f;
    e.tool = (uint8_t)tool;
    e.time_ms = r->now;
    tm_app_event(&app, &e);
}

static void tap_screen(rig_t *r, float x, float y, int tool)
{
    pen_event(r, TM_EV_PEN_DOWN, x, y, tool);
    pen_event(r, TM_EV_PEN_UP, x, y, tool);
    rig_frame(r);
}

static void tap_button(rig_t *r, int id)
{
    tm_rect_t b = app.layout.buttons[id].r;
    tap_screen(r, (float)b.x + (float)b.w / 2, (float)b.y + (float)b.h / 2, TM_DEVICE_TOOL_PEN);
}

/* A line in document units, as screen events. */
static void stroke(rig_t *r, float x0, float y0, float x1, float y1, int tool)
{
    const tm_xform_t *t = &app.layout.to_screen;
    for (int k = 0; k <= 20; k++) {
        float x = x0 + (x1 - x0) * (float)k / 20, y = y0 + (y1 - y0) * (float)k / 20;
        pen_event(r, k ? TM_EV_PEN_MOVE : TM_EV_PEN_DOWN, t->ox + x * t->scale, t->oy + y * t->scale, tool);
        rig_frame(r);
    }
    pen_event(r, TM_EV_PEN_UP, t->ox + x1 * t->scale, t->oy + y1 * t->scale, tool);
    rig_frame(r);
}

static void settle(rig_t *r)
{
    for (int i = 0; i < 400 && (app.hint.wanted || app.export.running); i++) {
        if (app.export.running) usleep(2000);
        rig_frame(r);
    }
    rig_frame(r);
}

static uint32_t centre_pixel(rig_t *r, int id)
{
    int w, h;
    const uint32_t *px = tm_headless_pixels(r->disp, &w, &h);
    tm_rect_t b = app.layout.buttons[id].r;
    return px[(b.y + 6) * w + b.x + 8];   /* the face, clear of the label */
}

/* Pixels of the first-stroke prompt's grey in the canvas's upper half. */
static int prompt_pixels(rig_t *r)
{
    int w, h, n = 0;
    const uint32_t *px = tm_headless_pixels(r->disp, &w, &h);
    tm_rect_t c = app.layout.canvas;
    for (int y = c.y; y < c.y + c.h / 2; y++)
        for (int x = c.x; x < c.x + c.w; x++) n += px[y * w + x] == COL_PROMPT;
    return n;
}

static void test_no_database(void **st)
{
    (void)st;
    rig_t r;
    tm_app_config_t cfg = { .db_path = "/nonexistent/default.tmdb" };
    rig_open(&r, &app, &cfg, NULL);
    rig_frame(&r);
    const char *s = app_status_text(&app);
    assert_non_null(s);
    print_message("no database: \"%s\"\n", s);
    assert_non_null(strstr(s, "Hints are off"));
    assert_non_null(strstr(s, "missing"));
    assert_non_null(strstr(s, "make db-default"));
    assert_null(strstr(s, ". "));                      /* one sentence */
    assert_int_equal(s[strlen(s) - 1], '.');
    for (int i = 0; i < 800; i++) rig_frame(&r);   /* more than a message's 8 s */
    assert_non_null(app_status_text(&app));           /* still said */
    app.msg.text[0] = 0;
    tap_button(&r, TM_BTN_HINT);
    assert_non_null(strstr(app.msg.text, "make db-default"));
    stroke(&r, 100, 100, 400, 300, TM_DEVICE_TOOL_PEN);    /* the station still draws */
    assert_int_equal(tm_doc_frame_at(&app.doc, 0)->n, 1);
    rig_close(&r);

    /* no database at all */
    cfg.db_path = NULL;
    rig_open(&r, &app, &cfg, NULL);
    assert_non_null(strstr(app_status_text(&app), "no hint database"));
    rig_close(&r);
}

static void test_reasons_and_states(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("visitor-screen");
    rig_t r;
    logged[0] = 0;
    tm_app_config_t cfg = { .db_path = rig_default_db(), .export_folder = dir, .log = log_to_buffer };
    rig_open_db(&r, &app, &cfg);
    for (int i = 0; i < 4; i++) rig_frame(&r);
    assert_null(app_status_text(&app));
    if (app.msg.text[0]) fail_msg("at start-up the station said \"%s\"", app.msg.text);   /* the pen found at start-up is not news */

    /* type and targets at 1280 × 800 */
    assert_true(app.text.height[TM_FONT_PROMPT] >= 25);   /* a 22 px face: DejaVu's line is 1.16 em */
    for (int i = 0; i < TM_BTN_COUNT; i++) assert_true(app.layout.buttons[i].r.h >= 48);

    /* the first-stroke prompt is there, and the empty drawing has no Save */
    int before = prompt_pixels(&r);
    print_message("first-stroke prompt: %d pixels\n", before);
    assert_true(before > 200);
    assert_false(app.layout.buttons[TM_BTN_SAVE].enabled);
    app.msg.text[0] = 0;
    tap_button(&r, TM_BTN_SAVE);
    assert_non_null(strstr(app.msg.text, "Draw something first"));

    /* grey buttons say why */
    const struct { int id; const char *says; } grey[] = {
        { TM_BTN_RIG, "Mark the skeleton first: tap Skeleton." },
        { TM_BTN_FIXRIG, "Mark the skeleton first: tap Skeleton." },
        { TM_BTN_NEXTPOSE, "Mark the skeleton first" },
        { TM_BTN_FILL, "Mark the skeleton first" },
        { TM_BTN_SHOWHINT, "tap Hint" },
        { TM_BTN_GUESS, "Draw a figure first" },
        { TM_BTN_UNDO, "Nothing to undo" },
        { TM_BTN_PLAY, "add frames" },
        { TM_BTN_PREV, "first frame" },
        { TM_BTN_NEXT, "last frame" },
        { TM_BTN_DEL, "Nothing to delete" },
    };
    for (unsigned i = 0; i < sizeof grey / sizeof grey[0]; i++) {
        assert_false(app.layout.buttons[grey[i].id].enabled);
        app.msg.text[0] = 0;
        tap_button(&r, grey[i].id);
        if (!strstr(app.msg.text, grey[i].says))
            fail_msg("tapping grey %s said \"%s\", not \"%s\"", app.layout.buttons[grey[i].id].label, app.msg.text, grey[i].says);
    }

    /* the first stroke takes the prompt away */
    stroke(&r, 250, 150, 350, 450, TM_DEVICE_TOOL_PEN);
    stroke(&r, 200, 250, 400, 250, TM_DEVICE_TOOL_PEN);
    assert_int_equal(prompt_pixels(&r), 0);
    assert_true(app.layout.buttons[TM_BTN_SAVE].enabled);

    /* off, on, disabled, busy: four looks */
    tap_button(&r, TM_BTN_HINT);
    assert_true(app.layout.buttons[TM_BTN_HINT].busy);
    rig_frame(&r);
    uint32_t busy = centre_pixel(&r, TM_BTN_HINT), on = centre_pixel(&r, TM_BTN_PEN);
    uint32_t off = centre_pixel(&r, TM_BTN_ERASER), disabled = centre_pixel(&r, TM_BTN_REDO);
    print_message("looks: off %06x on %06x disabled %06x busy %06x\n", off, on, disabled, busy);
    assert_true(off != on && off != disabled && off != busy && on != disabled && on != busy && disabled != busy);
    settle(&r);
    assert_true(app.hint.have);
    assert_true(app.layout.buttons[TM_BTN_SHOWHINT].toggled);
    uint8_t shadow[TM_STATIC_HINT_PIXELS];
    memcpy(shadow, app.hint.px, sizeof shadow);

    /* an empty new frame: no shadow, "Show hint" neither on nor usable,
     * and no sentence about figures */
    app.msg.text[0] = 0;
    tap_button(&r, TM_BTN_ADD);
    settle(&r);
    assert_int_equal(app.doc.cur, 1);
    assert_false(app.hint.have);
    assert_false(app.layout.buttons[TM_BTN_SHOWHINT].enabled);
    assert_false(app.layout.buttons[TM_BTN_SHOWHINT].toggled);
    assert_null(strstr(app.msg.text, "No figure"));

    /* deleting it: the drawn frame and its shadow are back */
    tap_button(&r, TM_BTN_DEL);
    settle(&r);
    assert_int_equal(tm_doc_frame_count(&app.doc), 1);
    assert_true(app.hint.have);
    assert_true(app.hint.show);
    assert_memory_equal(shadow, app.hint.px, sizeof shadow);

    /* playback: the bar says how to stop; Pen and Onion skin look apart */
    tap_button(&r, TM_BTN_DUP);
    tap_button(&r, TM_BTN_PLAY);
    assert_true(app.play.playing);
    rig_frame(&r);
    assert_string_equal(app_status_text(&app), "Playing \xe2\x80\x94 tap Stop");
    assert_int_equal(app.msg.text[0], 0);
    assert_true(centre_pixel(&r, TM_BTN_PEN) != centre_pixel(&r, TM_BTN_ONION));
    app.msg.text[0] = 0;
    tap_button(&r, TM_BTN_ADD);
    assert_non_null(strstr(app.msg.text, "tap Stop"));
    tap_button(&r, TM_BTN_PLAY);
    assert_false(app.play.playing);
    settle(&r);

    /* Save: a number for the visitor, the folder in the log */
    tap_button(&r, TM_BTN_SAVE);
    assert_true(app.layout.buttons[TM_BTN_SAVE].busy);
    settle(&r);
    print_message("save: \"%s\"; log: %s", app.msg.text, logged);
    assert_true(app.export.job.ok);
    assert_non_null(strstr(app.msg.text, "Saved! Your animation is number"));
    assert_null(strchr(app.msg.text, '/'));
    assert_non_null(strstr(logged, dir));
    rig_close(&r);
}

static void test_big_screen_and_fingers(void **st)
{
    (void)st;
    /* a 1920 × 1200 screen: prompts and buttons scale up */
    tm_display_t *disp;
    char err[512];
    tm_display_config_t dc = { 1920, 1200, 0, "test" };
    assert_int_equal(tm_display_open(&disp, &dc, err, sizeof err), 0);
    tm_app_config_t big = { .width = 1920, .height = 1200 };
    assert_int_equal(tm_app_init(&app, &big, err, sizeof err), 0);
    assert_true(app.text.height[TM_FONT_PROMPT] >= 37);
    for (int i = 0; i < TM_BTN_COUNT; i++) assert_true(app.layout.buttons[i].r.h >= 72);
    tm_display_close(disp);

    /* finger drawing off (the settings file's finger_drawing = no): a
     * touch on the canvas draws nothing, a touch on a button presses it */
    tm_settings_t set;
    tm_settings_defaults(&set);
    assert_int_equal(set.finger_drawing, 1);
    const char conf[] = "finger_drawing = no\n";
    assert_int_equal(tm_settings_parse(&set, conf, sizeof conf - 1, "test.conf", err, sizeof err), 0);
    assert_int_equal(set.finger_drawing, 0);
    rig_t r;
    tm_app_config_t cfg = { .no_finger_drawing = 1 };
    rig_open(&r, &app, &cfg, NULL);
    stroke(&r, 100, 100, 400, 300, TM_DEVICE_TOOL_TOUCH);
    assert_int_equal(tm_doc_frame_at(&app.doc, 0)->n, 0);
    tm_rect_t b = app.layout.buttons[TM_BTN_ADD].r;
    tap_screen(&r, (float)b.x + 10, (float)b.y + 10, TM_DEVICE_TOOL_TOUCH);
    assert_int_equal(tm_doc_frame_count(&app.doc), 2);
    stroke(&r, 100, 100, 400, 300, TM_DEVICE_TOOL_PEN);   /* the pen still draws */
    assert_int_equal(tm_doc_frame_at(&app.doc, app.doc.cur)->n, 1);
    rig_close(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_no_database),
        cmocka_unit_test(test_reasons_and_states),
        cmocka_unit_test(test_big_screen_and_fingers),
    };
    return cmocka_run_group_tests_name("visitor_screen", tests, NULL, NULL);
}
