/* test_input.c — pen input end to end through the REAL libevdev read path
 * (design §7, §9): emulated devices (tests/support/fake_evdev.c) answer
 * libevdev's ioctls and reads; recordings are written by evemu_write.c and
 * checked against libevemu's own parser; the replay backend is checked on
 * the same recordings and on broken ones.
 *
 * TRACEMOVE_REGEN_DATA=1 rewrites the committed samples in tests/data/. */
#include "tm_test.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <evemu.h>

#include "tm_config.h"
#include "alloc_count.h"
#include "evemu_write.h"
#include "fake_evdev.h"
#include "evdev/input_evdev.h"
#include "evdev/pen_decode.h"
#include "replay/input_replay.h"

#define SCREEN_W 1000
#define SCREEN_H 500
#define LOG_MAX 70000

/* Events collected from polls; static so that collecting never allocates. */
typedef struct {
    tm_event_t ev[LOG_MAX];
    int n;
} evlog_t;

static evlog_t g_log;

static tm_pen_map_t screen_map(int rotation)
{
    tm_pen_map_t m;
    tm_pen_map_default(&m, SCREEN_W, SCREEN_H);
    m.rotation = rotation;
    return m;
}

static tm_evdev_t *open_backend(const char *dir)
{
    tm_evdev_config_t cfg = { dir, screen_map(0) };
    tm_evdev_t *in = NULL;
    assert_int_equal(tm_evdev_open(&in, &cfg), 0);
    assert_non_null(in);
    return in;
}

/* Polls until a poll returns nothing; appends to the log. */
static int pump(tm_evdev_t *in, evlog_t *log, uint32_t now)
{
    int total = 0;
    for (;;) {
        tm_event_t evs[TM_MAX_EVENTS];
        int n = tm_evdev_poll(in, now, evs, TM_MAX_EVENTS);
        for (int i = 0; i < n && log->n < LOG_MAX; i++) log->ev[log->n++] = evs[i];
        total += n;
        if (n == 0) break;
    }
    return total;
}

static int count_type(const evlog_t *log, int type)
{
    int c = 0;
    for (int i = 0; i < log->n; i++) c += log->ev[i].type == type;
    return c;
}

static const tm_event_t *last_of(const evlog_t *log, int type)
{
    for (int i = log->n - 1; i >= 0; i--)
        if (log->ev[i].type == type) return &log->ev[i];
    return NULL;
}

static const tm_event_t *first_of(const evlog_t *log, int type)
{
    for (int i = 0; i < log->n; i++)
        if (log->ev[i].type == type) return &log->ev[i];
    return NULL;
}

static void log_reset(void) { g_log.n = 0; }

/* A pen on a fresh backend, its DEVICE (added) already consumed. */
static tm_evdev_t *pen_backend(fake_evdev_t **fake_out, const evemu_desc_t *d)
{
    fake_evdev_t *f = d ? fake_evdev_new_from_desc(d) : fake_evdev_new_pen();
    assert_non_null(f);
    tm_evdev_t *in = open_backend(NULL);
    int slot = tm_evdev_add_fd(in, fake_evdev_fd(f), "test pen");
    assert_true(slot >= 0);
    log_reset();
    pump(in, &g_log, 0);
    assert_int_equal(count_type(&g_log, TM_EV_DEVICE), 1);
    assert_true(g_log.ev[0].flags & TM_EVF_ADDED);
    log_reset();
    *fake_out = f;
    return in;
}

static void emit_frame(fake_evdev_t *f, int x, int y, int p)
{
    fake_evdev_emit(f, EV_ABS, ABS_X, x);
    fake_evdev_emit(f, EV_ABS, ABS_Y, y);
    if (p >= 0) fake_evdev_emit(f, EV_ABS, ABS_PRESSURE, p);
    fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
}

static void emit_key(fake_evdev_t *f, unsigned code, int v)
{
    fake_evdev_emit(f, EV_KEY, code, v);
}

static float px_of(int dev_x) { return (float)dev_x / 31496.0f * (SCREEN_W - 1); }
static float py_of(int dev_y) { return (float)dev_y / 19685.0f * (SCREEN_H - 1); }

static const char *tmp_path(const char *dir, const char *name)
{
    static char path[4][1024];
    static int k;
    k = (k + 1) % 4;
    snprintf(path[k], sizeof path[k], "%s/%s", dir, name);
    return path[k];
}

/* ---- recordings: our writer against libevemu's parser -------------------- */
static void test_writer_output_parses_with_libevemu(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("input");
    const char *path = tmp_path(dir, "w.evemu");
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    assert_non_null(w);
    evemu_writer_hover_f(w, 0.1f, 0.1f);
    evemu_writer_stroke_f(w, 0.1f, 0.1f, 0.9f, 0.5f, 20, 0.1f, 1.0f);
    evemu_writer_tool(w, BTN_TOOL_RUBBER);
    evemu_writer_stroke_f(w, 0.5f, 0.5f, 0.6f, 0.6f, 5, 0.5f, 0.5f);
    evemu_writer_syn_dropped(w);
    evemu_writer_move(w, -100, 40000, 3000);   /* out of range on purpose */
    evemu_writer_vanish(w);
    evemu_writer_leave(w);
    long written = evemu_writer_count(w);
    assert_int_equal(evemu_writer_close(w), 0);

    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    struct evemu_device *dev = evemu_new(NULL);
    assert_true(evemu_read(dev, fp) > 0);
    assert_string_equal(evemu_get_name(dev), "Wacom Intuos Pro M Pen");
    assert_int_equal(evemu_get_abs_maximum(dev, ABS_X), 31496);
    assert_int_equal(evemu_get_abs_maximum(dev, ABS_Y), 19685);
    assert_int_equal(evemu_get_abs_maximum(dev, ABS_PRESSURE), 2047);
    assert_int_equal(evemu_get_abs_minimum(dev, ABS_TILT_X), -64);
    assert_int_equal(evemu_get_abs_resolution(dev, ABS_X), 200);
    assert_true(evemu_has_event(dev, EV_KEY, BTN_TOOL_RUBBER));
    assert_true(evemu_has_event(dev, EV_KEY, BTN_STYLUS2));
    struct input_event ev;
    long read_back = 0;
    int saw_drop = 0, saw_negative = 0;
    while (evemu_read_event(fp, &ev) > 0) {
        read_back++;
        saw_drop |= ev.type == EV_SYN && ev.code == SYN_DROPPED;
        saw_negative |= ev.type == EV_ABS && ev.code == ABS_X && ev.value == -100;
    }
    assert_int_equal(read_back, written);
    assert_true(saw_drop);
    assert_true(saw_negative);
    evemu_delete(dev);
    fclose(fp);

    /* and our own replay loader takes it */
    tm_replay_t *r = NULL;
    char err[256] = "";
    tm_pen_map_t m = screen_map(0);
    assert_int_equal(tm_replay_open(&r, path, &m, err, sizeof err), 0);
    assert_int_equal(tm_replay_event_count(r), (int)written);
    tm_replay_close(r);
}

/* ---- pressure, position, tilt, buttons -------------------------------- */
static void test_pressure_is_normalised(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, NULL);

    emit_key(f, BTN_TOOL_PEN, 1);
    emit_frame(f, 15748, 9842, 0);               /* hover at the centre */
    fake_evdev_emit(f, EV_ABS, ABS_TILT_X, 30);
    emit_key(f, BTN_TOUCH, 1);
    emit_frame(f, 15748, 9842, 512);
    for (int i = 1; i <= 8; i++) emit_frame(f, 15748 + i * 100, 9842, 512 + i * 191);
    emit_key(f, BTN_STYLUS, 1);
    emit_frame(f, 17000, 9842, 2047);
    emit_key(f, BTN_TOUCH, 0);
    emit_frame(f, 17000, 9842, 0);
    pump(in, &g_log, 100);

    assert_int_equal(count_type(&g_log, TM_EV_HOVER), 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_MOVE), 9);
    const tm_event_t *d = first_of(&g_log, TM_EV_PEN_DOWN);
    assert_int_equal(d->tool, TM_DEVICE_TOOL_PEN);
    assert_true(d->flags & TM_EVF_HAS_PRESSURE);
    assert_float_equal(d->pressure, 512.0f / 2047.0f, 1e-4);
    assert_float_equal(d->x, px_of(15748), 0.01);
    assert_float_equal(d->y, py_of(9842), 0.01);
    assert_float_equal(d->tilt_x, 30.0f / 57.0f * 57.2957795f, 0.01);
    /* pressure rises with the recording, up to exactly 1 */
    float prev = d->pressure;
    for (int i = 0; i < g_log.n; i++) {
        if (g_log.ev[i].type != TM_EV_PEN_MOVE) continue;
        assert_true(g_log.ev[i].pressure > prev);
        assert_true(g_log.ev[i].pressure <= 1.0f);
        prev = g_log.ev[i].pressure;
    }
    const tm_event_t *last = last_of(&g_log, TM_EV_PEN_MOVE);
    assert_float_equal(last->pressure, 1.0f, 1e-6);
    assert_true(last->flags & TM_EVF_BARREL1);
    assert_false(last->flags & TM_EVF_BARREL2);
    const tm_event_t *up = last_of(&g_log, TM_EV_PEN_UP);
    assert_false(up->flags & TM_EVF_CANCELLED);
    assert_float_equal(up->x, px_of(17000), 0.01);

    tm_evdev_close(in);
    fake_evdev_free(f);
}

static void test_device_without_pressure_reports_one(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, evemu_desc_pen_no_pressure());
    emit_key(f, BTN_TOUCH, 1);
    emit_frame(f, 2048, 1024, -1);
    emit_frame(f, 4095, 4095, -1);
    emit_key(f, BTN_TOUCH, 0);
    fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
    pump(in, &g_log, 5);
    const tm_event_t *d = first_of(&g_log, TM_EV_PEN_DOWN);
    assert_non_null(d);
    assert_int_equal(d->tool, TM_DEVICE_TOOL_PEN);
    assert_float_equal(d->pressure, 1.0f, 0);
    assert_false(d->flags & TM_EVF_HAS_PRESSURE);
    assert_float_equal(d->x, 2048.0f / 4095.0f * (SCREEN_W - 1), 0.01);
    const tm_event_t *m = last_of(&g_log, TM_EV_PEN_MOVE);
    assert_float_equal(m->x, SCREEN_W - 1, 0.001);
    assert_float_equal(m->y, SCREEN_H - 1, 0.001);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

/* ---- eraser ------------------------------------------------------------ */
static void test_eraser_end_gives_eraser_tool(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("input");
    const char *path = tmp_path(dir, "eraser.evemu");
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    evemu_writer_stroke_f(w, 0.2f, 0.2f, 0.4f, 0.2f, 10, 0.5f, 0.5f);
    evemu_writer_leave(w);
    evemu_writer_tool(w, BTN_TOOL_RUBBER);    /* the visitor turns the pen over */
    evemu_writer_hover_f(w, 0.3f, 0.2f);
    evemu_writer_stroke_f(w, 0.3f, 0.2f, 0.3f, 0.4f, 10, 0.8f, 0.8f);
    evemu_writer_leave(w);
    evemu_writer_tool(w, BTN_TOOL_PEN);
    evemu_writer_stroke_f(w, 0.5f, 0.5f, 0.6f, 0.5f, 3, 0.5f, 0.5f);
    assert_int_equal(evemu_writer_close(w), 0);

    fake_evdev_t *f = fake_evdev_new_from_file(path);
    assert_non_null(f);
    tm_evdev_t *in = open_backend(NULL);
    assert_true(tm_evdev_add_fd(in, fake_evdev_fd(f), "pen") >= 0);
    log_reset();
    /* frame by frame, as a 60 Hz app would see it */
    for (uint32_t t = 0; !fake_evdev_play_done(f); t += 16) {
        fake_evdev_play(f, t);
        pump(in, &g_log, t);
    }
    int downs = 0;
    uint8_t tools[3] = { 0 };
    for (int i = 0; i < g_log.n; i++) {
        const tm_event_t *e = &g_log.ev[i];
        if (e->type == TM_EV_PEN_DOWN && downs < 3) tools[downs++] = e->tool;
        if (e->type == TM_EV_PEN_MOVE && downs == 2) assert_int_equal(e->tool, TM_DEVICE_TOOL_ERASER);
    }
    assert_int_equal(downs, 3);
    assert_int_equal(tools[0], TM_DEVICE_TOOL_PEN);
    assert_int_equal(tools[1], TM_DEVICE_TOOL_ERASER);
    assert_int_equal(tools[2], TM_DEVICE_TOOL_PEN);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 3);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

/* ---- SYN_DROPPED -------------------------------------------------------- */
static void test_syn_dropped_mid_stroke_resyncs(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, NULL);

    /* a stroke in progress */
    emit_key(f, BTN_TOOL_PEN, 1);
    emit_key(f, BTN_TOUCH, 1);
    emit_frame(f, 1000, 1000, 800);
    emit_frame(f, 1100, 1000, 800);
    pump(in, &g_log, 10);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);

    /* the app stalls; the kernel's buffer overflows while the pen keeps
     * moving: everything queued is lost, the device state is not */
    for (int i = 0; i < 400; i++) emit_frame(f, 1200 + i * 10, 1000 + i * 5, 900);
    assert_true(fake_evdev_overflows(f) > 0);
    pump(in, &g_log, 20);
    assert_true(tm_evdev_resyncs(in) >= 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);   /* the same stroke */
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 0);
    const tm_event_t *m = last_of(&g_log, TM_EV_PEN_MOVE);
    assert_float_equal(m->x, px_of(1200 + 399 * 10), 0.01);
    assert_float_equal(m->y, py_of(1000 + 399 * 5), 0.01);

    /* the pen lifts and lands elsewhere while events are dropped: the
     * resync must end the stroke (a recorded SYN_DROPPED this time) */
    fake_evdev_emit(f, EV_SYN, SYN_DROPPED, 0);
    emit_key(f, BTN_TOUCH, 0);
    emit_frame(f, 9000, 9000, 0);
    pump(in, &g_log, 30);
    assert_true(tm_evdev_resyncs(in) >= 2);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    const tm_event_t *up = last_of(&g_log, TM_EV_PEN_UP);
    assert_false(up->flags & TM_EVF_CANCELLED);
    assert_float_equal(up->x, px_of(9000), 0.01);

    /* and the next stroke is an ordinary one */
    emit_key(f, BTN_TOUCH, 1);
    emit_frame(f, 9100, 9000, 700);
    emit_frame(f, 9200, 9000, 700);
    emit_key(f, BTN_TOUCH, 0);
    emit_frame(f, 9200, 9000, 0);
    pump(in, &g_log, 40);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 2);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 2);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

static void test_syn_dropped_in_recording_frame_by_frame(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("input");
    const char *path = tmp_path(dir, "dropped.evemu");
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    evemu_writer_down_f(w, 0.1f, 0.1f, 0.5f);
    for (int i = 1; i <= 10; i++) evemu_writer_move_f(w, 0.1f + i * 0.01f, 0.1f, 0.5f);
    evemu_writer_syn_dropped(w);
    for (int i = 11; i <= 20; i++) evemu_writer_move_f(w, 0.1f + i * 0.01f, 0.1f, 0.5f);
    evemu_writer_up(w);
    evemu_writer_leave(w);
    assert_int_equal(evemu_writer_close(w), 0);

    fake_evdev_t *f = fake_evdev_new_from_file(path);
    tm_evdev_t *in = open_backend(NULL);
    assert_true(tm_evdev_add_fd(in, fake_evdev_fd(f), "pen") >= 0);
    log_reset();
    for (uint32_t t = 0; !fake_evdev_play_done(f); t += 16) {
        fake_evdev_play(f, t);
        pump(in, &g_log, t);
    }
    assert_int_equal(tm_evdev_resyncs(in), 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    const tm_event_t *up = last_of(&g_log, TM_EV_PEN_UP);
    assert_float_equal(up->x, 0.30f * (SCREEN_W - 1), 0.1);
    tm_evdev_close(in);
    fake_evdev_free(f);

    /* the replay backend honours the recorded drop the kernel way */
    tm_replay_t *r;
    char err[256];
    tm_pen_map_t m = screen_map(0);
    assert_int_equal(tm_replay_open(&r, path, &m, err, sizeof err), 0);
    log_reset();
    tm_event_t evs[64];
    for (uint32_t t = 0; !tm_replay_done(r); t += 16) {
        int n;
        while ((n = tm_replay_poll(r, t, evs, 64)) > 0)
            for (int i = 0; i < n; i++) g_log.ev[g_log.n++] = evs[i];
    }
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    tm_replay_close(r);
}

/* ---- clamping and mapping ------------------------------------------------ */
static void test_out_of_range_coordinates_are_clamped(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, NULL);
    emit_key(f, BTN_TOOL_PEN, 1);
    emit_key(f, BTN_TOUCH, 1);
    emit_frame(f, -5000, -300, 3000);          /* beyond every minimum... */
    emit_frame(f, 40000, 25000, 5000);         /* ...and every maximum */
    emit_frame(f, 15748, 30000, 100);
    pump(in, &g_log, 5);
    assert_int_equal(g_log.n, 3);
    assert_float_equal(g_log.ev[0].x, 0.0f, 0);
    assert_float_equal(g_log.ev[0].y, 0.0f, 0);
    assert_float_equal(g_log.ev[0].pressure, 1.0f, 0);
    assert_float_equal(g_log.ev[1].x, SCREEN_W - 1, 0);
    assert_float_equal(g_log.ev[1].y, SCREEN_H - 1, 0);
    assert_float_equal(g_log.ev[2].x, px_of(15748), 0.01);
    assert_float_equal(g_log.ev[2].y, SCREEN_H - 1, 0);
    for (int i = 0; i < g_log.n; i++) {
        assert_true(g_log.ev[i].x >= 0 && g_log.ev[i].x <= SCREEN_W - 1);
        assert_true(g_log.ev[i].y >= 0 && g_log.ev[i].y <= SCREEN_H - 1);
        assert_true(g_log.ev[i].pressure >= 0 && g_log.ev[i].pressure <= 1);
    }
    tm_evdev_close(in);
    fake_evdev_free(f);
}

static void test_rotation_and_area_mapping(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, NULL);
    /* the device point (u, v) = (0.25, 0.1) */
    const int dx = 7874, dy = 1969;
    const float u = 7874.0f / 31496.0f, v = 1969.0f / 19685.0f;
    const struct { int rot; float sx, sy; } want[] = {
        { 0, u, v }, { 90, 1 - v, u }, { 180, 1 - u, 1 - v }, { 270, v, 1 - u },
        { -90, v, 1 - u }, { 450, 1 - v, u },
    };
    emit_key(f, BTN_TOOL_PEN, 1);
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        tm_pen_map_t m = screen_map(want[k].rot);
        tm_evdev_set_map(in, &m);
        log_reset();
        emit_frame(f, dx + (int)(k % 2), dy, 0);      /* a change, so a HOVER */
        pump(in, &g_log, 1);
        assert_int_equal(g_log.n, 1);
        assert_int_equal(g_log.ev[0].type, TM_EV_HOVER);
        assert_float_equal(g_log.ev[0].x, want[k].sx * (SCREEN_W - 1), 0.05);
        assert_float_equal(g_log.ev[0].y, want[k].sy * (SCREEN_H - 1), 0.05);
    }
    /* a sub-rectangle: the right half of the screen's top half */
    tm_pen_map_t m = screen_map(0);
    m.area[0] = 0.5f; m.area[1] = 0.0f; m.area[2] = 1.0f; m.area[3] = 0.5f;
    tm_evdev_set_map(in, &m);
    log_reset();
    emit_frame(f, 31496, 19685, 0);
    emit_frame(f, 0, 0, 0);
    pump(in, &g_log, 2);
    assert_int_equal(g_log.n, 2);
    assert_float_equal(g_log.ev[0].x, SCREEN_W - 1, 0.01);
    assert_float_equal(g_log.ev[0].y, SCREEN_H / 2 - 1, 0.01);
    assert_float_equal(g_log.ev[1].x, SCREEN_W / 2, 0.01);
    assert_float_equal(g_log.ev[1].y, 0, 0.01);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

/* ---- floods ---------------------------------------------------------------- */
static void test_flood_keeps_final_state(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, NULL);
    emit_key(f, BTN_TOOL_PEN, 1);
    emit_key(f, BTN_TOUCH, 1);
    /* 50,000 events (12,500 frames of x, y, pressure, SYN) with nobody
     * reading: the buffer overflows again and again */
    int x = 0, y = 0, p = 0;
    for (int i = 0; i < 12500; i++) {
        x = 100 + i * 2; y = 100 + i; p = 100 + i % 1900;
        emit_frame(f, x, y, p);
    }
    assert_true(fake_evdev_overflows(f) > 10);
    pump(in, &g_log, 1000);
    assert_true(tm_evdev_resyncs(in) >= 1);
    /* everything before the resync was lost, so the stroke may start
     * there: one PEN_DOWN, and the last pen event is the last position */
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 0);
    const tm_event_t *m = &g_log.ev[g_log.n - 1];
    assert_true(m->type == TM_EV_PEN_MOVE || m->type == TM_EV_PEN_DOWN);
    assert_float_equal(m->x, px_of(x), 0.01);
    assert_float_equal(m->y, py_of(y), 0.01);
    assert_float_equal(m->pressure, p / 2047.0f, 1e-4);

    /* the same flood read at the pace of a 60 Hz loop loses nothing */
    log_reset();
    long overflows = fake_evdev_overflows(f);
    int frames = 0;
    for (int i = 0; i < 12500; i++) {
        emit_frame(f, 100 + (i + 1) * 3, 200 + i, 500 + i % 1000);
        frames++;
        if (i % 40 == 39) pump(in, &g_log, 2000 + (uint32_t)i);
    }
    pump(in, &g_log, 20000);
    assert_int_equal(fake_evdev_overflows(f), overflows);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_MOVE), frames);
    emit_key(f, BTN_TOUCH, 0);
    fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
    pump(in, &g_log, 20001);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

/* ---- unplug and replug ------------------------------------------------------ */
static void test_vanish_mid_stroke_cancels_and_continues(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, NULL);
    fake_evdev_t *other = fake_evdev_new_pen();
    assert_true(tm_evdev_add_fd(in, fake_evdev_fd(other), "second pen") >= 0);
    pump(in, &g_log, 0);
    log_reset();
    assert_int_equal(tm_evdev_count(in), 2);

    emit_key(f, BTN_TOOL_PEN, 1);
    emit_key(f, BTN_TOUCH, 1);
    emit_frame(f, 3000, 3000, 1000);
    emit_frame(f, 3500, 3200, 1000);
    pump(in, &g_log, 10);
    fake_evdev_vanish(f);
    pump(in, &g_log, 20);

    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    const tm_event_t *up = last_of(&g_log, TM_EV_PEN_UP);
    assert_true(up->flags & TM_EVF_CANCELLED);
    assert_float_equal(up->x, px_of(3500), 0.01);
    assert_float_equal(up->y, py_of(3200), 0.01);
    const tm_event_t *gone = last_of(&g_log, TM_EV_DEVICE);
    assert_non_null(gone);
    assert_false(gone->flags & TM_EVF_ADDED);
    assert_true(gone > up);                  /* the stroke ends first */
    assert_int_equal(tm_evdev_count(in), 1);

    /* polling goes on, and the other pen still draws */
    log_reset();
    assert_int_equal(pump(in, &g_log, 30), 0);
    emit_key(other, BTN_TOUCH, 1);
    emit_frame(other, 100, 100, 100);
    pump(in, &g_log, 40);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);
    tm_evdev_close(in);
    fake_evdev_free(f);
    fake_evdev_free(other);
}

static void test_hotplug_folder_finds_and_reopens(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("devinput");
    char node[1100], kbd_node[1100];
    snprintf(node, sizeof node, "%s/event3", dir);
    snprintf(kbd_node, sizeof kbd_node, "%s/event1", dir);
    fake_evdev_t *pen = fake_evdev_new_pen();
    fake_evdev_t *kbd = fake_evdev_new_from_desc(evemu_desc_keyboard());
    assert_int_equal(fake_evdev_create_node(pen, node), 0);
    assert_int_equal(fake_evdev_create_node(kbd, kbd_node), 0);

    tm_evdev_t *in = open_backend(dir);
    assert_int_equal(tm_evdev_count(in), 1);          /* the keyboard is skipped */
    log_reset();
    pump(in, &g_log, 0);
    assert_int_equal(count_type(&g_log, TM_EV_DEVICE), 1);
    int fds[4];
    assert_int_equal(tm_evdev_fds(in, fds, 4), 2);     /* inotify + the pen */

    /* unplug mid-stroke; udev removes the node */
    emit_key(pen, BTN_TOOL_PEN, 1);
    emit_key(pen, BTN_TOUCH, 1);
    emit_frame(pen, 1000, 1000, 500);
    pump(in, &g_log, 5);
    fake_evdev_vanish(pen);
    unlink(node);
    pump(in, &g_log, 10);
    assert_int_equal(tm_evdev_count(in), 0);
    assert_true(last_of(&g_log, TM_EV_PEN_UP)->flags & TM_EVF_CANCELLED);

    /* plugged back: the node reappears and the pen is reopened */
    log_reset();
    assert_int_equal(fake_evdev_replug(pen, node), 0);
    pump(in, &g_log, 20);
    assert_int_equal(tm_evdev_count(in), 1);
    const tm_event_t *added = last_of(&g_log, TM_EV_DEVICE);
    assert_non_null(added);
    assert_true(added->flags & TM_EVF_ADDED);
    emit_key(pen, BTN_TOOL_PEN, 1);
    emit_key(pen, BTN_TOUCH, 1);
    emit_frame(pen, 2000, 2000, 500);
    pump(in, &g_log, 30);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);

    tm_evdev_close(in);
    fake_evdev_free(pen);
    fake_evdev_free(kbd);
    unlink(node);
    unlink(kbd_node);
    rmdir(dir);
}

static void test_non_pens_are_skipped(void **state)
{
    (void)state;
    tm_evdev_t *in = open_backend(NULL);
    fake_evdev_t *kbd = fake_evdev_new_from_desc(evemu_desc_keyboard());
    fake_evdev_t *mouse = fake_evdev_new_from_desc(evemu_desc_mouse());
    int fd = fake_evdev_fd(kbd);
    assert_int_equal(tm_evdev_add_fd(in, fd, "kbd"), -ENOTSUP);
    close(fd);
    fd = fake_evdev_fd(mouse);
    assert_int_equal(tm_evdev_add_fd(in, fd, "mouse"), -ENOTSUP);
    close(fd);
    assert_int_equal(tm_evdev_count(in), 0);
    /* an empty folder: open succeeds with nothing */
    tm_evdev_t *none = open_backend("/nonexistent/input");
    assert_int_equal(tm_evdev_count(none), 0);
    tm_event_t evs[8];
    assert_int_equal(tm_evdev_poll(none, 0, evs, 8), 0);
    tm_evdev_close(none);
    tm_evdev_close(in);
    fake_evdev_free(kbd);
    fake_evdev_free(mouse);
}

static void test_touchscreen_single_touch(void **state)
{
    (void)state;
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, evemu_desc_touchscreen());
    fake_evdev_emit(f, EV_ABS, ABS_MT_SLOT, 0);
    fake_evdev_emit(f, EV_ABS, ABS_MT_TRACKING_ID, 7);
    fake_evdev_emit(f, EV_ABS, ABS_MT_POSITION_X, 1024);
    fake_evdev_emit(f, EV_ABS, ABS_MT_POSITION_Y, 2048);
    emit_key(f, BTN_TOUCH, 1);
    fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
    /* a second finger must not move the stroke */
    fake_evdev_emit(f, EV_ABS, ABS_MT_SLOT, 1);
    fake_evdev_emit(f, EV_ABS, ABS_MT_TRACKING_ID, 8);
    fake_evdev_emit(f, EV_ABS, ABS_MT_POSITION_X, 4000);
    fake_evdev_emit(f, EV_ABS, ABS_MT_POSITION_Y, 4000);
    fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
    fake_evdev_emit(f, EV_ABS, ABS_MT_SLOT, 0);
    fake_evdev_emit(f, EV_ABS, ABS_MT_POSITION_X, 2048);
    fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
    fake_evdev_emit(f, EV_ABS, ABS_MT_TRACKING_ID, -1);
    fake_evdev_emit(f, EV_ABS, ABS_MT_SLOT, 1);
    fake_evdev_emit(f, EV_ABS, ABS_MT_TRACKING_ID, -1);
    emit_key(f, BTN_TOUCH, 0);
    fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
    pump(in, &g_log, 3);
    const tm_event_t *d = first_of(&g_log, TM_EV_PEN_DOWN);
    assert_non_null(d);
    assert_int_equal(d->tool, TM_DEVICE_TOOL_TOUCH);
    assert_float_equal(d->x, 1024.0f / 4095.0f * (SCREEN_W - 1), 0.01);
    assert_float_equal(d->y, 2048.0f / 4095.0f * (SCREEN_H - 1), 0.01);
    for (int i = 0; i < g_log.n; i++)
        assert_true(g_log.ev[i].x < 0.6f * SCREEN_W);
    const tm_event_t *m = last_of(&g_log, TM_EV_PEN_MOVE);
    assert_float_equal(m->x, 2048.0f / 4095.0f * (SCREEN_W - 1), 0.01);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 1);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

/* ---- no heap allocation while reading --------------------------------------- */
static void test_reading_10000_events_allocates_nothing(void **state)
{
    (void)state;
    if (!alloc_count_available()) {
        print_message("skipped: allocations cannot be counted in this build\n");
        skip();
    }
    fake_evdev_t *f;
    tm_evdev_t *in = pen_backend(&f, NULL);
    emit_key(f, BTN_TOOL_PEN, 1);
    emit_key(f, BTN_TOUCH, 1);
    emit_frame(f, 10, 10, 10);
    pump(in, &g_log, 0);                  /* start-up is over */
    log_reset();

    alloc_count_arm();
    long events = 0;
    for (int i = 0; i < 3000; i++) {      /* 12,000 events */
        emit_frame(f, 20 + i * 3, 30 + i * 2, 10 + i % 2000);
        events += 4;
        if (i % 30 == 29) pump(in, &g_log, (uint32_t)i);
        if (i % 500 == 499) {            /* strokes end and start, too */
            emit_key(f, BTN_TOUCH, 0);
            fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
            emit_key(f, BTN_TOUCH, 1);
            fake_evdev_emit(f, EV_SYN, SYN_REPORT, 0);
            events += 4;
        }
    }
    /* a resync goes through the same no-allocation path */
    fake_evdev_emit(f, EV_SYN, SYN_DROPPED, 0);
    emit_frame(f, 7, 7, 7);
    pump(in, &g_log, 5000);
    alloc_count_disarm();

    assert_true(events >= 10000);
    assert_int_equal(alloc_count_get(), 0);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 6);
    assert_true(count_type(&g_log, TM_EV_PEN_MOVE) >= 2990);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

static void test_replay_poll_allocates_nothing(void **state)
{
    (void)state;
    if (!alloc_count_available()) skip();
    const char *dir = tm_test_tmpdir("input");
    const char *path = tmp_path(dir, "long.evemu");
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    for (int s = 0; s < 10; s++)
        evemu_writer_stroke_f(w, 0.1f, 0.1f * s, 0.9f, 0.1f * s + 0.05f, 300, 0.2f, 0.9f);
    long written = evemu_writer_count(w);
    assert_int_equal(evemu_writer_close(w), 0);
    assert_true(written >= 10000);

    tm_replay_t *r;
    char err[256];
    tm_pen_map_t m = screen_map(0);
    assert_int_equal(tm_replay_open(&r, path, &m, err, sizeof err), 0);
    log_reset();
    tm_event_t evs[TM_MAX_EVENTS];
    alloc_count_arm();
    for (uint32_t t = 0; !tm_replay_done(r); t += 16) {
        int n;
        while ((n = tm_replay_poll(r, t, evs, TM_MAX_EVENTS)) > 0)
            for (int i = 0; i < n && g_log.n < LOG_MAX; i++) g_log.ev[g_log.n++] = evs[i];
    }
    alloc_count_disarm();
    assert_int_equal(alloc_count_get(), 0);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 10);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_UP), 10);
    tm_replay_close(r);
}

/* ---- replay timing and vanish --------------------------------------------- */
static void test_replay_plays_by_recorded_time(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("input");
    const char *path = tmp_path(dir, "timed.evemu");
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 10);
    evemu_writer_down_f(w, 0.5f, 0.5f, 0.5f);            /* t = 0 */
    evemu_writer_move_f(w, 0.6f, 0.5f, 0.5f);            /* t = 10 */
    evemu_writer_wait(w, 1000);
    evemu_writer_move_f(w, 0.7f, 0.5f, 0.5f);            /* t = 1020 */
    evemu_writer_vanish(w);                              /* unplugged here */
    evemu_writer_wait(w, 500);
    evemu_writer_down_f(w, 0.1f, 0.1f, 0.5f);            /* back, t = 1530 */
    evemu_writer_up(w);
    assert_int_equal(evemu_writer_close(w), 0);

    tm_replay_t *r;
    char err[256];
    tm_pen_map_t m = screen_map(0);
    assert_int_equal(tm_replay_open(&r, path, &m, err, sizeof err), 0);
    assert_int_equal(tm_replay_duration_ms(r), 1540);
    tm_event_t evs[16];
    int n = tm_replay_poll(r, 5000, evs, 16);           /* first poll is time 0 */
    assert_int_equal(n, 2);
    assert_int_equal(evs[0].type, TM_EV_DEVICE);
    assert_true(evs[0].flags & TM_EVF_ADDED);
    assert_int_equal(evs[1].type, TM_EV_PEN_DOWN);
    assert_int_equal(evs[1].time_ms, 5000);
    n = tm_replay_poll(r, 5500, evs, 16);
    assert_int_equal(n, 1);
    assert_int_equal(evs[0].type, TM_EV_PEN_MOVE);
    assert_int_equal(evs[0].time_ms, 5010);
    assert_int_equal(tm_replay_poll(r, 6000, evs, 16), 0);
    n = tm_replay_poll(r, 6100, evs, 16);
    assert_int_equal(n, 3);
    assert_int_equal(evs[0].type, TM_EV_PEN_MOVE);
    assert_int_equal(evs[1].type, TM_EV_PEN_UP);
    assert_true(evs[1].flags & TM_EVF_CANCELLED);
    assert_float_equal(evs[1].x, 0.7f * (SCREEN_W - 1), 0.1);
    assert_int_equal(evs[2].type, TM_EV_DEVICE);
    assert_false(evs[2].flags & TM_EVF_ADDED);
    assert_false(tm_replay_done(r));
    n = tm_replay_poll(r, 7000, evs, 16);
    assert_int_equal(n, 3);
    assert_int_equal(evs[0].type, TM_EV_DEVICE);
    assert_true(evs[0].flags & TM_EVF_ADDED);
    assert_int_equal(evs[1].type, TM_EV_PEN_DOWN);
    assert_int_equal(evs[2].type, TM_EV_PEN_UP);
    assert_true(tm_replay_done(r));
    tm_replay_close(r);

    /* through the fake and libevdev, the marker is an unplug */
    fake_evdev_t *f = fake_evdev_new_from_file(path);
    tm_evdev_t *in = open_backend(NULL);
    assert_true(tm_evdev_add_fd(in, fake_evdev_fd(f), "pen") >= 0);
    log_reset();
    fake_evdev_play(f, 1000);
    pump(in, &g_log, 50);
    assert_int_equal(count_type(&g_log, TM_EV_PEN_DOWN), 1);
    fake_evdev_play(f, 2000);      /* unread events are lost with the device */
    assert_true(fake_evdev_vanished(f));
    pump(in, &g_log, 100);
    assert_true(last_of(&g_log, TM_EV_PEN_UP)->flags & TM_EVF_CANCELLED);
    assert_int_equal(tm_evdev_count(in), 0);
    tm_evdev_close(in);
    fake_evdev_free(f);
}

/* ---- broken recordings ------------------------------------------------- */
static void write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
}

static void assert_one_sentence(const char *err, const char *path)
{
    assert_non_null(strstr(err, path));
    assert_null(strchr(err, '\n'));
    size_t n = strlen(err);
    assert_true(n > strlen(path) + 10);
    assert_int_equal(err[n - 1], '.');
}

static void test_malformed_recording_is_refused(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("input");
    static const char desc[] =
        "# EVEMU 1.3\nN: Pen\nI: 0003 056a 0357 0110\nP: 00 00 00 00 00 00 00 00\n"
        "B: 00 0b 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 03 1c 00 00 00 00 00 00\n"   /* BTN_TOOL_PEN, _RUBBER, BTN_TOUCH, STYLUS, STYLUS2 */
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 01 00 00 00 00 00 00 00 00\n"
        "B: 03 03 00 00 01 00 00 00 00\n"
        "A: 00 0 31496 4 0 200\nA: 01 0 19685 4 0 200\nA: 18 0 2047 0 0 0\n";
    char text[4096];
    const struct { const char *name, *body, *says; } cases[] = {
        { "empty.evemu", "", "empty" },
        { "garbage.evemu", "this is not a recording\nat all\n", "description" },
        { "nul.evemu", NULL, "NUL" },
        { "no-events.evemu", desc, "no events" },
        { "bad-line.evemu", "E: 0.000000 0003 0000 100\nE: 0.010000 0003 zz 5\n", "line 23" },
        { "bad-type.evemu", "E: 0.000000 0009 0000 100\n", "type 0x9" },
        { "bad-code.evemu", "E: 0.000000 0003 0fff 100\n", "code 0xfff" },
        { "stray.evemu", "E: 0.000000 0003 0000 100\nhello\n", "line 23" },
        { "keyboard.evemu", "", "not a pen" },
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const char *path = tmp_path(dir, cases[k].name);
        if (strcmp(cases[k].name, "nul.evemu") == 0) {
            FILE *fp = fopen(path, "w");
            fwrite(desc, 1, sizeof desc - 1, fp);
            fwrite("E: 0.0\0 0 0 0\n", 1, 14, fp);
            fclose(fp);
        } else if (strcmp(cases[k].name, "keyboard.evemu") == 0) {
            evemu_writer_t *w = evemu_writer_open(path, evemu_desc_keyboard());
            evemu_writer_event(w, EV_KEY, KEY_A, 1);
            evemu_writer_syn(w);
            evemu_writer_close(w);
        } else if (cases[k].body == desc || cases[k].body[0] != 'E') {
            write_text(path, cases[k].body);
        } else {
            snprintf(text, sizeof text, "%s%s", desc, cases[k].body);
            write_text(path, text);
        }
        tm_replay_t *r = NULL;
        char err[512] = "";
        tm_pen_map_t m = screen_map(0);
        int rc = tm_replay_open(&r, path, &m, err, sizeof err);
        if (rc != -1 || !strstr(err, cases[k].says))
            fail_msg("%s: rc %d, message \"%s\"", cases[k].name, rc, err);
        assert_null(r);
        assert_one_sentence(err, path);
    }
    /* a missing file, and the committed broken sample */
    char err[512] = "";
    tm_replay_t *r = NULL;
    assert_int_equal(tm_replay_open(&r, "/nonexistent/pen.evemu", NULL, err, sizeof err), -1);
    assert_one_sentence(err, "/nonexistent/pen.evemu");
    assert_int_equal(tm_replay_open(&r, "tests/data/broken-event.evemu", NULL, err, sizeof err), -1);
    assert_one_sentence(err, "tests/data/broken-event.evemu");
}

/* ---- the committed samples ------------------------------------------------ */
/* Three drawings (animation frames) of two pressure-varying strokes and an
 * eraser stroke each, half a second apart. */
static void write_sample_3frames(const char *path)
{
    evemu_writer_t *w = evemu_writer_open(path, evemu_desc_pen());
    assert_non_null(w);
    for (int fr = 0; fr < 3; fr++) {
        char c[64];
        snprintf(c, sizeof c, "frame %d: two strokes, one eraser stroke", fr + 1);
        evemu_writer_comment(w, c);
        float dx = 0.05f * (float)fr;
        evemu_writer_tool(w, BTN_TOOL_PEN);
        evemu_writer_hover_f(w, 0.30f + dx, 0.20f);
        evemu_writer_stroke_f(w, 0.30f + dx, 0.20f, 0.35f + dx, 0.70f, 12, 0.15f, 0.85f);
        evemu_writer_stroke_f(w, 0.20f + dx, 0.40f, 0.50f + dx, 0.40f, 12, 0.90f, 0.30f);
        evemu_writer_leave(w);
        evemu_writer_tool(w, BTN_TOOL_RUBBER);
        evemu_writer_hover_f(w, 0.45f + dx, 0.35f);
        evemu_writer_stroke_f(w, 0.45f + dx, 0.35f, 0.45f + dx, 0.45f, 6, 0.60f, 0.60f);
        evemu_writer_leave(w);
        evemu_writer_wait(w, 500);
    }
    assert_int_equal(evemu_writer_close(w), 0);
}

static void write_sample_broken(const char *path)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    evemu_desc_write(evemu_desc_pen(), fp);
    fputs("E: 0.000000 0001 0140 0001\n"
          "E: 0.000000 0003 0000 15000\n"
          "E: 0.000000 0000 0000 0000\n"
          "E: 0.005000 0003 zzzz 15100\n", fp);
    fclose(fp);
}

static void test_committed_samples(void **state)
{
    (void)state;
    const char *env = getenv("TRACEMOVE_REGEN_DATA");
    if (env && strcmp(env, "1") == 0) {
        write_sample_3frames("tests/data/pen-3frames.evemu");
        write_sample_broken("tests/data/broken-event.evemu");
        print_message("rewrote tests/data/pen-3frames.evemu and broken-event.evemu\n");
    }
    /* the committed file is what the generator writes today */
    const char *dir = tm_test_tmpdir("input");
    const char *fresh = tmp_path(dir, "fresh.evemu");
    write_sample_3frames(fresh);
    static char a[1 << 18], b[1 << 18];
    FILE *fa = fopen("tests/data/pen-3frames.evemu", "r"), *fb = fopen(fresh, "r");
    assert_non_null(fa);
    assert_non_null(fb);
    size_t na = fread(a, 1, sizeof a, fa), nb = fread(b, 1, sizeof b, fb);
    fclose(fa);
    fclose(fb);
    if (na != nb || memcmp(a, b, na) != 0)
        fail_msg("tests/data/pen-3frames.evemu differs from the generator; "
                 "rerun with TRACEMOVE_REGEN_DATA=1 if the change is intended");

    /* the replay and the live path decode it identically */
    tm_replay_t *r;
    char err[256];
    tm_pen_map_t m = screen_map(0);
    assert_int_equal(tm_replay_open(&r, "tests/data/pen-3frames.evemu", &m, err, sizeof err), 0);
    static evlog_t replayed;
    replayed.n = 0;
    tm_event_t evs[64];
    for (uint32_t t = 0; !tm_replay_done(r); t += 16) {
        int n;
        while ((n = tm_replay_poll(r, t, evs, 64)) > 0)
            for (int i = 0; i < n; i++) replayed.ev[replayed.n++] = evs[i];
    }
    tm_replay_close(r);
    assert_int_equal(count_type(&replayed, TM_EV_PEN_DOWN), 9);
    assert_int_equal(count_type(&replayed, TM_EV_PEN_UP), 9);
    int erasers = 0;
    for (int i = 0; i < replayed.n; i++)
        erasers += replayed.ev[i].type == TM_EV_PEN_DOWN && replayed.ev[i].tool == TM_DEVICE_TOOL_ERASER;
    assert_int_equal(erasers, 3);

    fake_evdev_t *f = fake_evdev_new_from_file("tests/data/pen-3frames.evemu");
    assert_non_null(f);
    tm_evdev_t *in = open_backend(NULL);
    assert_true(tm_evdev_add_fd(in, fake_evdev_fd(f), "pen") >= 0);
    log_reset();
    for (uint32_t t = 0; !fake_evdev_play_done(f); t += 16) {
        fake_evdev_play(f, t);
        pump(in, &g_log, t);
    }
    /* same pen events (the live path adds its DEVICE event first) */
    int j = 0;
    for (int i = 0; i < g_log.n; i++) {
        if (g_log.ev[i].type == TM_EV_DEVICE) continue;
        while (j < replayed.n && replayed.ev[j].type == TM_EV_DEVICE) j++;
        assert_true(j < replayed.n);
        assert_int_equal(g_log.ev[i].type, replayed.ev[j].type);
        assert_int_equal(g_log.ev[i].tool, replayed.ev[j].tool);
        assert_float_equal(g_log.ev[i].x, replayed.ev[j].x, 1e-3);
        assert_float_equal(g_log.ev[i].y, replayed.ev[j].y, 1e-3);
        assert_float_equal(g_log.ev[i].pressure, replayed.ev[j].pressure, 1e-5);
        j++;
    }
    tm_evdev_close(in);
    fake_evdev_free(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_writer_output_parses_with_libevemu),
        cmocka_unit_test(test_pressure_is_normalised),
        cmocka_unit_test(test_device_without_pressure_reports_one),
        cmocka_unit_test(test_eraser_end_gives_eraser_tool),
        cmocka_unit_test(test_syn_dropped_mid_stroke_resyncs),
        cmocka_unit_test(test_syn_dropped_in_recording_frame_by_frame),
        cmocka_unit_test(test_out_of_range_coordinates_are_clamped),
        cmocka_unit_test(test_rotation_and_area_mapping),
        cmocka_unit_test(test_flood_keeps_final_state),
        cmocka_unit_test(test_vanish_mid_stroke_cancels_and_continues),
        cmocka_unit_test(test_hotplug_folder_finds_and_reopens),
        cmocka_unit_test(test_non_pens_are_skipped),
        cmocka_unit_test(test_touchscreen_single_touch),
        cmocka_unit_test(test_reading_10000_events_allocates_nothing),
        cmocka_unit_test(test_replay_poll_allocates_nothing),
        cmocka_unit_test(test_replay_plays_by_recorded_time),
        cmocka_unit_test(test_malformed_recording_is_refused),
        cmocka_unit_test(test_committed_samples),
    };
    return cmocka_run_group_tests_name("input", tests, NULL, NULL);
}
