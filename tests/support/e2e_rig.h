/* e2e_rig.h — the emulated-input rig every end-to-end test drives: the
 * headless display, the real libevdev backend reading a fake evdev device
 * (fake_evdev.h), and the core, stepped one display frame at a time like
 * platform/main.c.  Recordings are written in document terms (evemu_write.h
 * with the app's layout) and played frame by frame.  Also the steps the
 * screen tests share: direct taps, settling, a recorded figure and its
 * joints marked, the screen against a golden image (golden.h).
 * Links only into tests/e2e/ programs and benches. */
#ifndef TM_E2E_RIG_H
#define TM_E2E_RIG_H

#include "ui/app.h"
#include "evdev/input_evdev.h"
#include "evemu_write.h"
#include "fake_evdev.h"
#include "platform.h"

#define RIG_W 1280
#define RIG_H 800

typedef struct {
    tm_app_t *app;
    tm_display_t *disp;
    tm_evdev_t *pens;
    fake_evdev_t *fake;
    uint32_t now;
    long events;
} rig_t;

/* Opens display, app (with cfg; width and height forced to RIG_W×RIG_H)
 * and pen.  With input_dir the fake pen is a node in that folder and the
 * backend finds it (and finds it again after a replug) by itself.  With a
 * database it returns once the station's idle checks of it have run (as a
 * few seconds after power-on), so its hints are available. */
void rig_open(rig_t *r, tm_app_t *app, const tm_app_config_t *cfg, const char *input_dir);
/* rig_open with the pen on a descriptor (no input_dir) for a test that
 * needs the database: cfg, or NULL for only db_path = rig_default_db();
 * fails the test when the database did not open. */
void rig_open_db(rig_t *r, tm_app_t *app, const tm_app_config_t *cfg);
void rig_close(rig_t *r);
void rig_frame(rig_t *r);                     /* one display frame */
void rig_load(rig_t *r, const char *recording);
void rig_play_through(rig_t *r);              /* the whole recording, a frame each 16 ms */
void rig_play(rig_t *r);                      /* the same, then 200 idle frames */

/* Recording helpers in document units of r->app's canvas. */
float rig_fx(const rig_t *r, float doc_x);
float rig_fy(const rig_t *r, float doc_y);
void rec_poly(const rig_t *r, evemu_writer_t *w, const float *xy, int n, float p0, float p1);
void rec_circle(const rig_t *r, evemu_writer_t *w, float cx, float cy, float radius, float p0, float p1);
void rec_tap(const rig_t *r, evemu_writer_t *w, int button);
void rec_tap_doc(const rig_t *r, evemu_writer_t *w, float doc_x, float doc_y);   /* a tap on the canvas */
void rec_erase(const rig_t *r, evemu_writer_t *w, const float *xy, int n);

/* Helpers for the hint tests: a pose of the database's motion `label`
 * (frame, view nearest yaw), placed on the canvas 360 units tall; and a
 * recording of a simple figure drawn over such a pose (a head and one
 * stroke per limb and the trunk: 6 strokes). */
#include "motion/skeleton.h"
const char *rig_default_db(void);
void rig_db_pose(const rig_t *r, const char *label, int frame, float yaw, float joints[TM_JOINT_COUNT][2]);
void rec_figure(const rig_t *r, evemu_writer_t *w, const float joints[TM_JOINT_COUNT][2]);
/* Skeleton, then a tap on every joint in the order the screen asks
 * (marking stays on). */
void rec_mark_joints(const rig_t *r, evemu_writer_t *w, const float joints[TM_JOINT_COUNT][2]);

/* Station steps for the screen tests.  Taps go straight to tm_app_event
 * (pen down and up, no device), then one frame: at a screen point, at a
 * button's centre, at a document point. */
void rig_tap_screen(rig_t *r, float x, float y);
void rig_tap_button(rig_t *r, int id);
void rig_tap_doc(rig_t *r, float doc_x, float doc_y);
/* Frames (at most 400) until the hint engine and an export are idle, then
 * one more. */
void rig_settle(rig_t *r);
/* rec_figure of joints recorded to dir/figure.evemu and played. */
void rig_draw_figure(rig_t *r, const char *dir, const float joints[TM_JOINT_COUNT][2]);
/* Taps every joint in the order Skeleton mode asks for them. */
void rig_mark_joints(rig_t *r, const float joints[TM_JOINT_COUNT][2]);
/* The screen against tests/golden/<name>.png (golden.h; channel tolerance
 * 24, at most 60 pixels off); fails the test with golden's reason. */
void rig_golden_check(rig_t *r, const char *name);

#endif
