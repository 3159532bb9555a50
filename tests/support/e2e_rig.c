/* e2e_rig.c — see e2e_rig.h. */
#include "e2e_rig.h"

#include <linux/input.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "golden.h"
#include "headless/display_headless.h"
#include "tm_test.h"

void rig_open(rig_t *r, tm_app_t *app, const tm_app_config_t *cfg, const char *input_dir)
{
    memset(r, 0, sizeof *r);
    r->app = app;
    char err[1024];
    tm_display_config_t dc = { RIG_W, RIG_H, 0, "test" };
    assert_int_equal(tm_display_open(&r->disp, &dc, err, sizeof err), 0);
    tm_app_config_t ac = *cfg;
    ac.width = RIG_W;
    ac.height = RIG_H;
    assert_int_equal(tm_app_init(app, &ac, err, sizeof err), 0);
    /* the station a few seconds after power-on: the database's idle checks
     * have run (at this same time: they do not depend on the clock) */
    for (uint32_t k = 0; app->db_checking && k < 1000000; k++) tm_app_tick(app, 10000);
    tm_evdev_config_t ec;
    memset(&ec, 0, sizeof ec);
    ec.dir = input_dir ? input_dir : "/nonexistent-input-dir";
    tm_pen_map_default(&ec.map, RIG_W, RIG_H);
    r->fake = fake_evdev_new_pen();
    assert_non_null(r->fake);
    if (input_dir) {
        char node[700];
        snprintf(node, sizeof node, "%s/event0", input_dir);
        assert_int_equal(fake_evdev_create_node(r->fake, node), 0);
    }
    assert_int_equal(tm_evdev_open(&r->pens, &ec), 0);
    if (!input_dir) assert_true(tm_evdev_add_fd(r->pens, fake_evdev_fd(r->fake), "fake pen") >= 0);
    assert_int_equal(tm_evdev_count(r->pens), 1);
    r->now = 10000;
}

void rig_open_db(rig_t *r, tm_app_t *app, const tm_app_config_t *cfg)
{
    tm_app_config_t def = { .db_path = rig_default_db() };
    rig_open(r, app, cfg ? cfg : &def, NULL);
    if (!app->db_ok) fail_msg("the default database %s did not open: %s", rig_default_db(), tm_db_message(&app->db));
}

void rig_close(rig_t *r)
{
    tm_evdev_close(r->pens);
    fake_evdev_free(r->fake);
    tm_display_close(r->disp);
}

void rig_frame(rig_t *r)
{
    static tm_event_t evs[TM_MAX_EVENTS];
    static tm_rect_t rects[TM_MAX_DIRTY];
    int n = tm_evdev_poll(r->pens, r->now, evs, TM_MAX_EVENTS);
    for (int i = 0; i < n; i++) tm_app_event(r->app, &evs[i]);
    r->events += n;
    tm_app_tick(r->app, r->now);
    int nr = tm_app_render(r->app, rects, TM_MAX_DIRTY);
    tm_display_present(r->disp, r->app->px.fb, r->app->layout.w, rects, nr);
    r->now += 16;
}

void rig_load(rig_t *r, const char *recording)
{
    assert_int_equal(fake_evdev_load_recording(r->fake, recording), 0);
}

void rig_play_through(rig_t *r)
{
    uint32_t dur = fake_evdev_play_duration(r->fake);
    for (uint32_t t = 0; t <= dur + 32; t += 16) {
        fake_evdev_play(r->fake, t);
        rig_frame(r);
    }
}

void rig_play(rig_t *r)
{
    rig_play_through(r);
    for (int i = 0; i < 200; i++) rig_frame(r);   /* let autosave happen */
}

float rig_fx(const rig_t *r, float doc_x) { return (r->app->layout.to_screen.ox + doc_x * r->app->layout.to_screen.scale) / RIG_W; }
float rig_fy(const rig_t *r, float doc_y) { return (r->app->layout.to_screen.oy + doc_y * r->app->layout.to_screen.scale) / RIG_H; }

void rec_poly(const rig_t *r, evemu_writer_t *w, const float *xy, int n, float p0, float p1)
{
    evemu_writer_hover_f(w, rig_fx(r, xy[0]), rig_fy(r, xy[1]));
    evemu_writer_down_f(w, rig_fx(r, xy[0]), rig_fy(r, xy[1]), p0);
    for (int i = 1; i < n; i++) {
        float ax = xy[2 * i - 2], ay = xy[2 * i - 1], bx = xy[2 * i], by = xy[2 * i + 1];
        int steps = (int)ceilf(hypotf(bx - ax, by - ay) / 3.0f);
        for (int k = 1; k <= steps; k++) {
            float t = (float)k / (float)steps, along = ((float)(i - 1) + t) / (float)(n - 1);
            evemu_writer_move_f(w, rig_fx(r, ax + (bx - ax) * t), rig_fy(r, ay + (by - ay) * t),
                                p0 + (p1 - p0) * along);
        }
    }
    evemu_writer_up(w);
    evemu_writer_leave(w);
    evemu_writer_wait(w, 40);
}

void rec_circle(const rig_t *r, evemu_writer_t *w, float cx, float cy, float radius, float p0, float p1)
{
    float xy[2 * 41];
    for (int i = 0; i <= 40; i++) {
        xy[2 * i] = cx + radius * cosf((float)i * 6.2831853f / 40.0f);
        xy[2 * i + 1] = cy + radius * sinf((float)i * 6.2831853f / 40.0f);
    }
    rec_poly(r, w, xy, 41, p0, p1);
}

/* A tap at (fx, fy) in the recording's 0..1 units, pressure p. */
static void rec_tap_at(evemu_writer_t *w, float fx, float fy, float p)
{
    evemu_writer_hover_f(w, fx, fy);
    evemu_writer_down_f(w, fx, fy, p);
    evemu_writer_up(w);
    evemu_writer_leave(w);
    evemu_writer_wait(w, 60);
}

void rec_tap(const rig_t *r, evemu_writer_t *w, int button)
{
    tm_rect_t b = r->app->layout.buttons[button].r;
    rec_tap_at(w, ((float)b.x + (float)b.w / 2) / RIG_W, ((float)b.y + (float)b.h / 2) / RIG_H, 0.6f);
}

void rec_tap_doc(const rig_t *r, evemu_writer_t *w, float doc_x, float doc_y)
{
    rec_tap_at(w, rig_fx(r, doc_x), rig_fy(r, doc_y), 0.5f);
}

void rec_erase(const rig_t *r, evemu_writer_t *w, const float *xy, int n)
{
    evemu_writer_tool(w, BTN_TOOL_RUBBER);
    rec_poly(r, w, xy, n, 0.7f, 0.7f);
    evemu_writer_tool(w, BTN_TOOL_PEN);
}

const char *rig_default_db(void)
{
    static char p[600];
    const char *env = getenv("TRACEMOVE_DB");
    const char *b = getenv("BUILD");
    if (env && *env) return env;
    snprintf(p, sizeof p, "%s/default.tmdb", b && *b ? b : "build");
    return p;
}

void rig_db_pose(const rig_t *r, const char *label, int frame, float yaw, float joints[TM_JOINT_COUNT][2])
{
    const tm_animate_t *a = &r->app->moving.anim;
    int clip = -1;
    for (int c = 0; c < a->set.n_clips; c++)
        if (!strcmp(a->clips[c].label, label) && !a->clips[c].mirrored) { clip = c; break; }
    assert_true(clip >= 0);
    const tm_motion_ref_t *m = &a->clips[clip];
    int view = 0;
    for (int v = 0; v < m->n_views; v++)
        if (fabsf(m->yaw_deg[v] - yaw) < fabsf(m->yaw_deg[view] - yaw)) view = v;
    const float *j = tm_motion_ref_joints(m, frame % m->n_frames, view);
    float s = 360.0f / tm_skeleton_height(j, 2);
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        joints[k][0] = 300 + j[2 * k] * s;
        joints[k][1] = 300 + j[2 * k + 1] * s;
    }
}

void rec_figure(const rig_t *r, evemu_writer_t *w, const float J[TM_JOINT_COUNT][2])
{
    rec_circle(r, w, J[TM_JOINT_HEAD][0], J[TM_JOINT_HEAD][1], 28, 0.6f, 0.8f);
    const int segs[][3] = { { TM_JOINT_NECK, TM_JOINT_SPINE, TM_JOINT_ROOT },
                            { TM_JOINT_L_SHOULDER, TM_JOINT_L_ELBOW, TM_JOINT_L_WRIST },
                            { TM_JOINT_R_SHOULDER, TM_JOINT_R_ELBOW, TM_JOINT_R_WRIST },
                            { TM_JOINT_L_HIP, TM_JOINT_L_KNEE, TM_JOINT_L_ANKLE },
                            { TM_JOINT_R_HIP, TM_JOINT_R_KNEE, TM_JOINT_R_ANKLE } };
    for (int k = 0; k < 5; k++) {
        float xy[6] = { J[segs[k][0]][0], J[segs[k][0]][1], J[segs[k][1]][0], J[segs[k][1]][1],
                        J[segs[k][2]][0], J[segs[k][2]][1] };
        rec_poly(r, w, xy, 3, 0.7f, 0.7f);
    }
}

void rig_tap_screen(rig_t *r, float x, float y)
{
    tm_event_t e;
    memset(&e, 0, sizeof e);
    e.type = TM_EV_PEN_DOWN;
    e.x = x;
    e.y = y;
    e.pressure = 0.6f;
    e.time_ms = r->now;
    tm_app_event(r->app, &e);
    e.type = TM_EV_PEN_UP;
    e.pressure = 0;
    tm_app_event(r->app, &e);
    rig_frame(r);
}

void rig_tap_button(rig_t *r, int id)
{
    tm_rect_t b = r->app->layout.buttons[id].r;
    rig_tap_screen(r, (float)b.x + (float)b.w / 2, (float)b.y + (float)b.h / 2);
}

void rig_tap_doc(rig_t *r, float doc_x, float doc_y)
{
    const tm_app_t *app = r->app;
    rig_tap_screen(r, app->layout.to_screen.ox + doc_x * app->layout.to_screen.scale,
                   app->layout.to_screen.oy + doc_y * app->layout.to_screen.scale);
}

void rig_settle(rig_t *r)
{
    for (int i = 0; i < 400 && (r->app->hint.wanted || r->app->export.running); i++) rig_frame(r);
    rig_frame(r);
}

void rig_draw_figure(rig_t *r, const char *dir, const float J[TM_JOINT_COUNT][2])
{
    char rec[600];
    snprintf(rec, sizeof rec, "%s/figure.evemu", dir);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    rec_figure(r, w, J);
    assert_int_equal(evemu_writer_close(w), 0);
    rig_load(r, rec);
    rig_play(r);
}

void rec_mark_joints(const rig_t *r, evemu_writer_t *w, const float J[TM_JOINT_COUNT][2])
{
    rec_tap(r, w, TM_BTN_SKELETON);
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        int j = tm_skeleton_tap_order[k];
        rec_tap_doc(r, w, J[j][0], J[j][1]);
    }
}

void rig_mark_joints(rig_t *r, const float J[TM_JOINT_COUNT][2])
{
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        int j = tm_skeleton_tap_order[k];
        rig_tap_doc(r, J[j][0], J[j][1]);
    }
}

void rig_golden_check(rig_t *r, const char *name)
{
    int gw, gh;
    const uint32_t *px = tm_headless_pixels(r->disp, &gw, &gh);
    golden_diff_t diff;
    char why[256];
    if (golden_check(name, px, gw, gh, gw, 24, 60, &diff, why, sizeof why) != 0) fail_msg("%s", why);
}
