/* test_app.c — the drawing station driven like a person: tools, buttons,
 * frames, playback, dirty-rectangle rendering against a full redraw, the
 * session across a restart, a corrupt session kept aside, a pen that
 * vanishes mid-stroke, and the full-pool message. */
#include "tm_test.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ui/app.h"
#include "ui/app_internal.h"   /* the operator panel's and the title's places, the palette */
#include "pen_script.h"

static tm_app_t app, app2;
static uint32_t snapshot[TM_MAX_SCREEN_W * TM_MAX_SCREEN_H];

static void start(tm_app_t *a, const char *session)
{
    tm_app_config_t cfg = { .width = 1280, .height = 800, .session_path = session, .autosave = 1 };
    char err[1024];
    assert_int_equal(tm_app_init(a, &cfg, err, sizeof err), 0);
}

static const tm_frame_t *cur_frame(tm_app_t *a) { return tm_doc_frame_at(&a->doc, a->doc.cur); }

static void test_draw_undo_redo_buttons(void **st)
{
    (void)st;
    pen_script_t ps;
    start(&app, NULL);
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 100, 400, 120);
    ps_line(&ps, 100, 200, 400, 260);
    ps_line(&ps, 300, 50, 320, 500);
    assert_int_equal(cur_frame(&app)->n, 3);
    ps_tap_button(&ps, TM_BTN_UNDO);
    assert_int_equal(cur_frame(&app)->n, 2);
    ps_tap_button(&ps, TM_BTN_UNDO);
    ps_tap_button(&ps, TM_BTN_REDO);
    assert_int_equal(cur_frame(&app)->n, 2);
    /* pressure made it into the samples */
    const tm_stroke_t *s = tm_doc_stroke(&app.doc, cur_frame(&app)->strokes[0]);
    const tm_sample_t *p = tm_doc_stroke_samples(&app.doc, s);
    assert_true(p[0].p < 0.4f && p[s->n_samples - 1].p > 0.8f);
    /* a press that starts on a button and ends off it does nothing */
    tm_rect_t r = app.layout.buttons[TM_BTN_UNDO].r;
    tm_event_t ev = { .type = TM_EV_PEN_DOWN, .x = (float)r.x + 5, .y = (float)r.y + 5, .pressure = 1 };
    tm_app_event(&app, &ev);
    ev.type = TM_EV_PEN_UP; ev.x = 640; ev.y = 400;
    tm_app_event(&app, &ev);
    assert_int_equal(cur_frame(&app)->n, 2);
}

static void test_eraser_tool_and_pen_end(void **st)
{
    (void)st;
    pen_script_t ps;
    start(&app, NULL);
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 300, 500, 300);
    /* the pen's eraser end erases whatever tool is chosen */
    float cut[4] = { 300, 250, 300, 350 };
    ps_stroke(&ps, TM_DEVICE_TOOL_ERASER, cut, 2, 2.0f, 1, 1);
    assert_int_equal(cur_frame(&app)->n, 2);
    assert_int_equal(app.pen.tool, TM_UI_TOOL_PEN);
    /* the Eraser button turns the tip into an eraser */
    ps_tap_button(&ps, TM_BTN_ERASER);
    assert_int_equal(app.pen.tool, TM_UI_TOOL_ERASER);
    float cut2[4] = { 150, 250, 150, 350 };
    ps_stroke(&ps, TM_DEVICE_TOOL_PEN, cut2, 2, 2.0f, 1, 1);
    assert_int_equal(cur_frame(&app)->n, 3);
    ps_tap_button(&ps, TM_BTN_UNDO);
    assert_int_equal(cur_frame(&app)->n, 2);
}

static void test_frames_and_strip(void **st)
{
    (void)st;
    pen_script_t ps;
    start(&app, NULL);
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 100, 200, 200);
    ps_tap_button(&ps, TM_BTN_DUP);
    ps_tap_button(&ps, TM_BTN_ADD);
    ps_line(&ps, 300, 300, 400, 400);
    assert_int_equal(tm_doc_frame_count(&app.doc), 3);
    assert_int_equal(app.doc.cur, 2);
    ps_tap_button(&ps, TM_BTN_PREV);
    assert_int_equal(app.doc.cur, 1);
    assert_int_equal(cur_frame(&app)->n, 1);
    ps_tap_button(&ps, TM_BTN_DEL);
    assert_int_equal(tm_doc_frame_count(&app.doc), 2);
    ps_tap_button(&ps, TM_BTN_UNDO);
    assert_int_equal(tm_doc_frame_count(&app.doc), 3);
    /* tapping a thumbnail goes to its frame */
    tm_rect_t c = { 0 };
    int cell = TM_THUMB_SIZE + (int)(10 * app.layout.ui);
    c.x = app.layout.strip_thumbs_x + 2 * cell + TM_THUMB_SIZE / 2;
    c.y = app.layout.strip.y + app.layout.strip.h / 2;
    tm_event_t ev = { .type = TM_EV_PEN_DOWN, .x = (float)c.x, .y = (float)c.y, .pressure = 1 };
    tm_app_event(&app, &ev);
    ev.type = TM_EV_PEN_UP;
    tm_app_event(&app, &ev);
    assert_int_equal(app.doc.cur, 2);
    ps_tap_button(&ps, TM_BTN_NEXT);   /* disabled at the last frame */
    assert_int_equal(app.doc.cur, 2);
}

static void test_playback_rate(void **st)
{
    (void)st;
    pen_script_t ps;
    start(&app, NULL);
    ps_init(&ps, &app, 1000);
    for (int i = 0; i < 3; i++) {
        ps_line(&ps, 100 + 50 * i, 100, 150 + 50 * i, 200);
        ps_tap_button(&ps, TM_BTN_ADD);
    }
    assert_int_equal(tm_doc_frame_count(&app.doc), 4);
    ps_tap_button(&ps, TM_BTN_PLAY);
    assert_true(app.play.playing);
    assert_int_equal(app.doc.cur, 0);
    /* 12 fps: one frame every 83 ms; after 1 s, 12 steps = 3 loops of 4 */
    uint32_t t0 = ps.now;
    int steps = 0;
    uint32_t last = app.doc.cur;
    while (ps.now - t0 < 1000) {
        ps.now += 1;
        tm_app_tick(&app, ps.now);
        if (app.doc.cur != last) { steps++; last = app.doc.cur; }
    }
    assert_in_range(steps, 11, 12);
    /* editing is blocked while playing; Stop returns to the frame we left */
    ps_tap_button(&ps, TM_BTN_ADD);
    assert_int_equal(tm_doc_frame_count(&app.doc), 4);
    ps_tap_button(&ps, TM_BTN_PLAY);
    assert_false(app.play.playing);
    assert_int_equal(app.doc.cur, 3);
}

static void test_dirty_rects_match_full_redraw(void **st)
{
    (void)st;
    pen_script_t ps;
    start(&app, NULL);
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 50, 50, 550, 80);
    ps_tap_button(&ps, TM_BTN_DUP);
    float wave[] = { 50, 300, 150, 250, 250, 350, 350, 250, 450, 350, 550, 300 };
    ps_stroke(&ps, TM_DEVICE_TOOL_PEN, wave, 6, 2.0f, 0.1f, 1.0f);
    float cut[4] = { 250, 200, 260, 400 };
    ps_stroke(&ps, TM_DEVICE_TOOL_ERASER, cut, 2, 2.0f, 1, 1);
    /* and a stroke still being drawn */
    ps_event(&ps, TM_EV_PEN_DOWN, TM_DEVICE_TOOL_PEN, 100, 500, 0.5f);
    ps_event(&ps, TM_EV_PEN_MOVE, TM_DEVICE_TOOL_PEN, 200, 520, 0.7f);
    ps_event(&ps, TM_EV_PEN_MOVE, TM_DEVICE_TOOL_PEN, 300, 500, 0.9f);
    memcpy(snapshot, app.px.fb, sizeof(uint32_t) * (size_t)app.layout.w * app.layout.h);
    tm_app_invalidate(&app);
    ps_render(&ps);
    long differ = 0;
    for (long i = 0; i < (long)app.layout.w * app.layout.h; i++) differ += snapshot[i] != app.px.fb[i];
    if (differ) fail_msg("%ld pixels differ between incremental and full rendering", differ);
    /* a pen move redraws a small rectangle, not the screen */
    tm_rect_t rects[TM_MAX_DIRTY];
    tm_event_t ev = { .type = TM_EV_PEN_MOVE, .pressure = 0.9f };
    ev.x = app.layout.to_screen.ox + 310 * app.layout.to_screen.scale;
    ev.y = app.layout.to_screen.oy + 505 * app.layout.to_screen.scale;
    tm_app_event(&app, &ev);
    int n = tm_app_render(&app, rects, TM_MAX_DIRTY);
    assert_int_equal(n, 1);
    assert_true(rects[0].w * rects[0].h < 40 * 40);
}

static void test_session_survives_restart(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("app");
    char path[600];
    snprintf(path, sizeof path, "%s/session.tmsn", dir);
    pen_script_t ps;
    start(&app, path);
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 100, 300, 300);
    ps_tap_button(&ps, TM_BTN_ADD);
    ps_line(&ps, 300, 100, 100, 300);
    ps_line(&ps, 200, 50, 200, 550);
    ps_advance(&ps, TM_AUTOSAVE_MS + 100);   /* autosave after a pause */
    assert_int_equal(app.save.saved_changes, app.doc.changes);
    start(&app2, path);
    assert_int_equal(tm_doc_frame_count(&app2.doc), 2);
    assert_int_equal(tm_doc_frame_at(&app2.doc, 0)->n, 1);
    assert_int_equal(tm_doc_frame_at(&app2.doc, 1)->n, 2);
    assert_int_equal(app2.doc.cur, 1);
    const tm_stroke_t *a = tm_doc_stroke(&app.doc, tm_doc_frame_at(&app.doc, 1)->strokes[1]);
    const tm_stroke_t *b = tm_doc_stroke(&app2.doc, tm_doc_frame_at(&app2.doc, 1)->strokes[1]);
    assert_int_equal(a->n_samples, b->n_samples);
    assert_int_equal(a->n_curve, b->n_curve);
    assert_memory_equal(tm_doc_stroke_samples(&app.doc, a), tm_doc_stroke_samples(&app2.doc, b),
                        a->n_samples * sizeof(tm_sample_t));
    /* and shutdown saves what the pause did not */
    pen_script_t ps2;
    ps_init(&ps2, &app2, 5000);
    ps_line(&ps2, 10, 10, 20, 20);
    tm_app_shutdown(&app2);
    start(&app, path);
    assert_int_equal(tm_doc_frame_at(&app.doc, 1)->n, 3);
}

static void test_corrupt_session_kept_aside(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("corrupt");
    char path[600], moved[620];
    snprintf(path, sizeof path, "%s/session.tmsn", dir);
    FILE *f = fopen(path, "wb");
    fputs("TMSESS\r\nthis is not what a session looks like", f);
    fclose(f);
    start(&app, path);
    assert_true(strstr(app.msg.text, path) != NULL);
    assert_true(strstr(app.msg.text, "kept as") != NULL);
    snprintf(moved, sizeof moved, "%s.bad-1", path);
    assert_int_equal(access(moved, F_OK), 0);        /* kept, not deleted */
    assert_int_not_equal(access(path, F_OK), 0);
    assert_int_equal(tm_doc_frame_count(&app.doc), 1);
    assert_int_equal(tm_doc_frame_at(&app.doc, 0)->n, 0);
    /* the app runs on */
    pen_script_t ps;
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 100, 200, 100);
    assert_int_equal(cur_frame(&app)->n, 1);
    ps_advance(&ps, TM_AUTOSAVE_MS + 100);
    assert_int_equal(access(path, F_OK), 0);
}

static void test_pen_vanishes_mid_stroke(void **st)
{
    (void)st;
    pen_script_t ps;
    start(&app, NULL);
    ps_init(&ps, &app, 1000);
    ps_event(&ps, TM_EV_PEN_DOWN, TM_DEVICE_TOOL_PEN, 100, 100, 0.5f);
    for (int i = 1; i <= 20; i++) ps_event(&ps, TM_EV_PEN_MOVE, TM_DEVICE_TOOL_PEN, 100 + 10.0f * i, 100, 0.5f);
    tm_event_t up = { .type = TM_EV_PEN_UP, .flags = TM_EVF_CANCELLED, .pressure = 0 };
    up.x = app.layout.to_screen.ox + 300 * app.layout.to_screen.scale;
    up.y = app.layout.to_screen.oy + 100 * app.layout.to_screen.scale;
    tm_app_event(&app, &up);
    tm_event_t gone = { .type = TM_EV_DEVICE };
    tm_app_event(&app, &gone);
    ps_render(&ps);
    assert_int_equal(cur_frame(&app)->n, 1);
    const tm_stroke_t *s = tm_doc_stroke(&app.doc, cur_frame(&app)->strokes[0]);
    const tm_sample_t *p = tm_doc_stroke_samples(&app.doc, s);
    assert_float_equal(p[s->n_samples - 1].x, 300, 0.01);
    assert_true(s->n_curve >= 4);
    assert_false(app.doc.drawing);
    assert_true(strstr(app.msg.text, "disconnected") != NULL);
    ps_line(&ps, 100, 200, 300, 200);
    assert_int_equal(cur_frame(&app)->n, 2);
}

static void test_full_frame_is_told(void **st)
{
    (void)st;
    pen_script_t ps;
    start(&app, NULL);
    ps_init(&ps, &app, 1000);
    ps.render_each = 0;
    for (int i = 0; i < TM_MAX_FRAME_STROKES + 3; i++) {
        float x = (float)(20 + (i % 50) * 11), y = (float)(20 + (i / 50) * 25);
        ps_line(&ps, x, y, x + 6, y + 12);
    }
    ps_render(&ps);
    assert_int_equal(cur_frame(&app)->n, TM_MAX_FRAME_STROKES);
    assert_true(strstr(app.msg.text, "full") != NULL);
    char why[200];
    assert_int_equal(tm_doc_check(&app.doc, why, sizeof why), 0);
}

static void test_kiosk_idle_attract_fresh_start(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("kiosk");
    char path[600];
    snprintf(path, sizeof path, "%s/session.tmsn", dir);
    tm_app_config_t cfg = { .width = 1280, .height = 800, .session_path = path, .autosave = 1, .kiosk = 1,
                            .idle_ms = 5000, .attract_ms = 3000 };
    char err[1024];
    assert_int_equal(tm_app_init(&app, &cfg, err, sizeof err), 0);
    pen_script_t ps;
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 100, 300, 300);
    ps_tap_button(&ps, TM_BTN_DUP);
    ps_line(&ps, 300, 100, 100, 300);
    ps_advance(&ps, 4000);
    assert_false(app.kiosk.attract);                 /* not idle long enough */
    ps_advance(&ps, 1200);
    assert_true(app.kiosk.attract);                  /* the visitor left */
    assert_true(app.play.playing);                  /* their animation plays as the attract loop */
    assert_int_equal(tm_doc_frame_count(&app.doc), 2);
    assert_int_equal(app.kiosk.n_archives, 1);
    assert_int_equal(access(app.kiosk.archives[app.kiosk.archive_head], F_OK), 0);   /* kept on disk */
    assert_non_null(strstr(app.msg.text, "Touch"));
    /* editing is off during the loop; a touch starts fresh */
    ps_event(&ps, TM_EV_PEN_DOWN, TM_DEVICE_TOOL_PEN, 300, 300, 0.5f);
    ps_event(&ps, TM_EV_PEN_UP, TM_DEVICE_TOOL_PEN, 300, 300, 0);
    assert_false(app.kiosk.attract);
    assert_int_equal(tm_doc_frame_count(&app.doc), 1);
    assert_int_equal(tm_doc_frame_at(&app.doc, 0)->n, 0);
    ps_line(&ps, 50, 50, 150, 50);
    assert_int_equal(cur_frame(&app)->n, 1);
    /* the previous visitor's work loads from its archive */
    static tm_doc_t keep;
    static tm_session_scratch_t io;
    assert_int_equal(tm_session_load(app.kiosk.archives[app.kiosk.archive_head], &keep, &tm_fs_posix, &io, err, sizeof err),
                     TM_SESSION_OK);
    assert_int_equal(tm_doc_frame_count(&keep), 2);
    /* the operator gesture: hold the title three seconds, then Quit */
    tm_event_t ev = { .type = TM_EV_PEN_DOWN, .x = 40, .y = 20, .pressure = 1 };
    tm_app_event(&app, &ev);
    ps_advance(&ps, 3100);
    ev.type = TM_EV_PEN_UP;
    tm_app_event(&app, &ev);
    assert_true(app.kiosk.operator_panel);
    ps_render(&ps);
    tm_rect_t q = app_operator_rect(&app, 3);   /* Quit TraceMove */
    ev.type = TM_EV_PEN_DOWN; ev.x = (float)(q.x + q.w / 2); ev.y = (float)(q.y + q.h / 2);
    tm_app_event(&app, &ev);
    assert_true(app.quit);
}

/* The kiosk across restarts: killed during the attract loop, the station
 * comes back blank (the session was saved empty, the archive it played was
 * not saved into it), its attract loop plays the archives in visitors/,
 * a half-written export left by a kill is removed, and "Save now" in the
 * operator panel exports as well as saving. */
static void test_kiosk_restarts(void **st)
{
    (void)st;
    const char *dir = tm_test_tmpdir("kiosk-restart");
    char path[600], exp[600], partial[700], junk[800];
    snprintf(path, sizeof path, "%s/session.tmsn", dir);
    snprintf(exp, sizeof exp, "%s/export", dir);
    mkdir(exp, 0755);
    tm_app_config_t cfg = { .width = 1280, .height = 800, .session_path = path, .autosave = 1, .kiosk = 1,
                            .idle_ms = 5000, .attract_ms = 3000, .fps = 9 };
    char err[1024];
    assert_int_equal(tm_app_init(&app, &cfg, err, sizeof err), 0);
    pen_script_t ps;
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 100, 300, 300);
    ps_tap_button(&ps, TM_BTN_DUP);
    ps_advance(&ps, 5300);
    assert_true(app.kiosk.attract);
    assert_int_equal(tm_doc_frame_count(&app.doc), 2);      /* the archive plays */
    ps_advance(&ps, 2500);                                  /* autosave would have run */
    /* killed here: no shutdown.  The session holds an empty animation. */
    static tm_doc_t back;
    static tm_session_scratch_t io;
    assert_int_equal(tm_session_load(path, &back, &tm_fs_posix, &io, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(tm_doc_frame_count(&back), 1);
    assert_int_equal(tm_doc_frame_at(&back, 0)->n, 0);
    /* a half-written export of a killed station, then the restart */
    snprintf(partial, sizeof partial, "%s/.partial-tracemove-20260101-000000-1", exp);
    mkdir(partial, 0755);
    snprintf(junk, sizeof junk, "%s/animation.gif", partial);
    FILE *f = fopen(junk, "w");
    fputs("GIF89a half", f);
    fclose(f);
    cfg.export_folder = exp;
    memset(&app2.kiosk, 0, sizeof app2.kiosk);   /* a new process: app2 served other tests */
    assert_int_equal(tm_app_init(&app2, &cfg, err, sizeof err), 0);
    assert_int_equal(tm_doc_frame_at(&app2.doc, 0)->n, 0);     /* blank for the next visitor */
    assert_int_equal(app2.doc.fps, 9);
    ps_init(&ps, &app2, 1000);
    ps_advance(&ps, 100);
    assert_int_not_equal(access(partial, F_OK), 0);            /* the partial export is gone */
    assert_int_equal(app2.kiosk.n_archives, 1);                /* the archive is found again */
    ps_advance(&ps, 5200);
    assert_true(app2.kiosk.attract);
    assert_int_equal(tm_doc_frame_count(&app2.doc), 2);        /* and plays */
    /* a touch, a drawing, then the operator's Save now: saved and exported */
    ps_event(&ps, TM_EV_PEN_DOWN, TM_DEVICE_TOOL_PEN, 300, 300, 0.5f);
    ps_event(&ps, TM_EV_PEN_UP, TM_DEVICE_TOOL_PEN, 300, 300, 0);
    ps_line(&ps, 50, 50, 150, 50);
    tm_event_t ev = { .type = TM_EV_PEN_DOWN, .x = 40, .y = 20, .pressure = 1 };
    tm_app_event(&app2, &ev);
    ps_advance(&ps, 3100);
    ev.type = TM_EV_PEN_UP;
    tm_app_event(&app2, &ev);
    assert_true(app2.kiosk.operator_panel);
    ps_render(&ps);
    tm_rect_t r = app_operator_rect(&app2, 1);
    ev.type = TM_EV_PEN_DOWN; ev.x = (float)(r.x + r.w / 2); ev.y = (float)(r.y + r.h / 2);
    tm_app_event(&app2, &ev);
    assert_true(app2.export.running);
    for (int k = 0; k < 400 && app2.export.running; k++) { usleep(10000); ps_advance(&ps, 20); }
    assert_false(app2.export.running);
    assert_non_null(strstr(app2.msg.text, "Saved!"));
    assert_int_equal(tm_session_load(path, &back, &tm_fs_posix, &io, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(tm_doc_frame_at(&back, 0)->n, 1);
    tm_app_shutdown(&app2);
}

/* A finished stroke is on disk within 0.25 s of the pen lifting, and so
 * is a skeleton. */
static void test_stroke_durable_quickly(void **st)
{
    (void)st;
    char path[600], err[1024];
    snprintf(path, sizeof path, "%s/quick.tmsn", tm_test_tmpdir("durable"));
    start(&app, path);
    pen_script_t ps;
    ps_init(&ps, &app, 1000);
    ps_line(&ps, 100, 100, 300, 300);
    ps_advance(&ps, 250);
    static tm_doc_t back;
    static tm_session_scratch_t io;
    assert_int_equal(tm_session_load(path, &back, &tm_fs_posix, &io, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(tm_doc_frame_at(&back, 0)->n, 1);
    assert_int_equal(io.skel.has[0], 0);
    /* a skeleton set without counting as a change (as "Guess skeleton"
     * sets one) is saved too, with nothing else following */
    tm_sketch_skeleton_t *sk = tm_animate_skeleton_new(&app.moving.anim, &app.doc, 0);
    assert_non_null(sk);
    for (int j = 0; j < TM_JOINT_COUNT; j++) { sk->joints[j][0] = 100.0f + j; sk->joints[j][1] = 200.0f; sk->placed[j] = 1; }
    ps_advance(&ps, 250);
    assert_int_equal(tm_session_load(path, &back, &tm_fs_posix, &io, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(io.skel.has[0], 1);
    assert_true(io.skel.joints[0][5][0] == 105.0f);
}

/* Marking at 1920×1080: a placed joint answers a press within the touch
 * radius scaled with the screen (TM_MARK_TOUCH_PX × 1.35 here), not
 * beyond; a drag carries it TM_MARK_LIFT_PX × 1.35 above the tip. */
static void test_mark_targets_scale(void **st)
{
    (void)st;
    tm_app_config_t cfg = { .width = 1920, .height = 1080 };
    char err[1024];
    assert_int_equal(tm_app_init(&app, &cfg, err, sizeof err), 0);
    pen_script_t ps;
    ps_init(&ps, &app, 1000);
    float u = app.layout.ui, sc = app.layout.to_screen.scale;
    assert_float_equal(u, 1.35, 1e-4);
    tm_sketch_skeleton_t *sk = tm_animate_skeleton_new(&app.moving.anim, &app.doc, 0);
    assert_non_null(sk);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk->joints[j][0] = 300.0f + 60.0f * (float)(j % 4);
        sk->joints[j][1] = 200.0f + 60.0f * (float)(j / 4);
        sk->placed[j] = 1;
    }
    app.pen.mode = TM_MODE_MARK;
    const int j = 5;
    float x = sk->joints[j][0], y = sk->joints[j][1];
    /* 1.2 × the unscaled radius: beyond 24 px, within 24 × 1.35 */
    float in = 1.2f * TM_MARK_TOUCH_PX / sc, out = 1.45f * TM_MARK_TOUCH_PX / sc;
    ps_event(&ps, TM_EV_PEN_DOWN, TM_DEVICE_TOOL_PEN, x + in, y, 0.5f);
    assert_int_equal(app.moving.drag_joint, j);
    ps_event(&ps, TM_EV_PEN_MOVE, TM_DEVICE_TOOL_PEN, x + in + 40.0f / sc * u, y + 40.0f / sc * u, 0.5f);
    ps_event(&ps, TM_EV_PEN_UP, TM_DEVICE_TOOL_PEN, x + in + 40.0f / sc * u, y + 40.0f / sc * u, 0.0f);
    assert_float_equal(sk->joints[j][0], x + in + 40.0f / sc * u, 0.5);
    assert_float_equal(sk->joints[j][1], y + 40.0f / sc * u - (float)TM_MARK_LIFT_PX * u / sc, 0.5);
    /* the same press 1.45 × out grabs nothing */
    x = sk->joints[j][0];
    y = sk->joints[j][1];
    ps_event(&ps, TM_EV_PEN_DOWN, TM_DEVICE_TOOL_PEN, x + out, y, 0.5f);
    assert_int_equal(app.moving.drag_joint, -1);
    ps_event(&ps, TM_EV_PEN_UP, TM_DEVICE_TOOL_PEN, x + out, y, 0.0f);
    tm_app_shutdown(&app);
}

/* The operator's shadow_strength (percent) reaches the hint engine; 0
 * keeps the engine's default. */
static void test_shadow_strength_setting(void **st)
{
    (void)st;
    const char *db = getenv("TRACEMOVE_DB");
    if (!db || !*db) db = "build/default.tmdb";
    char err[1024];
    tm_app_config_t cfg = { .width = 1280, .height = 800, .db_path = db, .shadow_strength = 50 };
    assert_int_equal(tm_app_init(&app2, &cfg, err, sizeof err), 0);
    while (app2.db_checking) tm_app_tick(&app2, 1000);   /* the database's idle checks */
    if (!app2.hint.ready) { tm_app_shutdown(&app2); skip(); }
    assert_int_equal(app2.hint.engine.params.shadow_strength, 50 * 255 / 100);
    tm_app_shutdown(&app2);
    cfg.shadow_strength = 0;
    assert_int_equal(tm_app_init(&app2, &cfg, err, sizeof err), 0);
    while (app2.db_checking) tm_app_tick(&app2, 1000);
    assert_int_equal(app2.hint.engine.params.shadow_strength, TM_STATIC_HINT_SHADOW_STRENGTH);
    tm_app_shutdown(&app2);
}

/* The operator's hold on the title shows its progress as a bar under the
 * title, and the panel opens at TM_OPERATOR_HOLD_MS while the pen is still
 * down; a short press opens nothing. */
static void test_operator_hold_progress(void **st)
{
    (void)st;
    start(&app, NULL);
    pen_script_t ps;
    ps_init(&ps, &app, 1000);
    ps_render(&ps);
    tm_rect_t t = app_title_rect(&app);
    tm_event_t ev = { .type = TM_EV_PEN_DOWN, .x = (float)(t.x + 8), .y = (float)(t.y + 8), .pressure = 1 };
    tm_app_event(&app, &ev);
    ps_advance(&ps, 1500);
    ps_render(&ps);
    assert_false(app.kiosk.operator_panel);
    float hold = app_operator_hold(&app);
    assert_true(hold > 0.4f && hold < 0.6f);
    int w, h, bar = 0;
    const uint32_t *fb = tm_app_framebuffer(&app, &w, &h);
    for (int y = t.y; y < t.y + t.h; y++)
        for (int x = t.x; x < t.x + t.w; x++) bar += (fb[y * w + x] & 0xffffffu) == COL_BUTTON_ON;
    assert_true(bar > 20);
    ps_advance(&ps, 1600);
    assert_true(app.kiosk.operator_panel);   /* before the pen lifts */
    ev.type = TM_EV_PEN_UP;
    tm_app_event(&app, &ev);
    assert_true(app.kiosk.operator_panel);
    app.kiosk.operator_panel = 0;
    /* a short press: nothing opens, the bar goes away */
    ev.type = TM_EV_PEN_DOWN;
    tm_app_event(&app, &ev);
    ps_advance(&ps, 500);
    ev.type = TM_EV_PEN_UP;
    tm_app_event(&app, &ev);
    ps_advance(&ps, 3000);
    assert_false(app.kiosk.operator_panel);
    assert_true(app_operator_hold(&app) == 0.0f);
    tm_app_shutdown(&app);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_draw_undo_redo_buttons),
        cmocka_unit_test(test_eraser_tool_and_pen_end),
        cmocka_unit_test(test_frames_and_strip),
        cmocka_unit_test(test_playback_rate),
        cmocka_unit_test(test_dirty_rects_match_full_redraw),
        cmocka_unit_test(test_session_survives_restart),
        cmocka_unit_test(test_stroke_durable_quickly),
        cmocka_unit_test(test_corrupt_session_kept_aside),
        cmocka_unit_test(test_pen_vanishes_mid_stroke),
        cmocka_unit_test(test_full_frame_is_told),
        cmocka_unit_test(test_kiosk_idle_attract_fresh_start),
        cmocka_unit_test(test_kiosk_restarts),
        cmocka_unit_test(test_shadow_strength_setting),
        cmocka_unit_test(test_mark_targets_scale),
        cmocka_unit_test(test_operator_hold_progress),
    };
    return cmocka_run_group_tests_name("app", tests, NULL, NULL);
}
