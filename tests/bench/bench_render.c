/* bench_render.c — figures for the drawing station (`make bench`):
 *   - pen event → present latency through the headless path, the real
 *     libevdev read included (median, p99);
 *   - a full-screen redraw against a typical dirty-rectangle update, at
 *     1280×800 and 1920×1080, with a 200-stroke drawing and onion skins;
 *   - the coverage store's size for a 48-frame animation;
 *   - Bézier fitting throughput.
 * Figures only, never assertions.  `bench_render --only NAME --reps N` runs
 * one operation N times with no timing output, for instruction counting
 * (tests/bench/arm-insns-station.sh runs it under ../shared/tools/arm-insns
 * and prints what each row measures): move (a pen move with ink), frame /
 * frame1080 (a tap on Next or Prev with the layers kept), framefirst (the
 * first pass through 48 frames: each step also prepares a layer), jump /
 * jump1080 (three frames on, ten idle seconds after the drawing was
 * made), jumpcold / jumpcold1080 (the same with no idle frame before:
 * the new frame's layer drawn from its strokes, its neighbours' and the
 * new thumbnails left to the idle frames), jumpcoldidle (that, and the
 * four idle frames after each jump; --after N: N idle frames after each
 * jump of the jumpcold rows), layer (one frame's layer of 100
 * strokes drawn from them), undo / undosmall (undo and redo
 * of a stroke across the canvas / of a stroke like the drawing's: the
 * tap's display frame), undoidle (undo as undo, and the four idle frames
 * after it),
 * onion (onion skins off and on), play / play24 (a playback step with the
 * frames kept / with 24 frames, the next one prepared in idle frames),
 * full / full1080 (the whole screen with every cache emptied, a
 * 200-stroke frame current: a load, a resize), fullnew / fullnew1080 (the
 * same on a new, empty animation), fill (an
 * idle display frame while the store is filled after a load). */
#include <linux/input.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ui/app.h"
#include "ui/app_internal.h"
#include "doc/bezier.h"
#include "evdev/input_evdev.h"
#include "fake_evdev.h"
#include "platform.h"

static tm_app_t app;

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec / 1e3;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double percentile(double *v, int n, double p)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    int i = (int)(p * (n - 1) + 0.5);
    return v[i];
}

static void app_start(int w, int h)
{
    tm_app_config_t cfg = { .width = w, .height = h };
    char err[512];
    tm_app_init(&app, &cfg, err, sizeof err);
}

static void send(int type, float dx, float dy, float p, uint32_t t)
{
    tm_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.type = (uint8_t)type;
    ev.x = app.layout.to_screen.ox + dx * app.layout.to_screen.scale;
    ev.y = app.layout.to_screen.oy + dy * app.layout.to_screen.scale;
    ev.pressure = p;
    ev.time_ms = t;
    tm_app_event(&app, &ev);
}

/* A drawing of n wavy strokes spread over the canvas, on two frames. */
static void draw_scene(int n)
{
    uint32_t t = 1000;
    tm_rect_t rects[TM_MAX_DIRTY];
    for (int f = 0; f < 2; f++) {
        for (int s = 0; s < n / 2; s++) {
            float x0 = 40 + (float)((s * 97) % 500), y0 = 40 + (float)((s * 61) % 500);
            send(TM_EV_PEN_DOWN, x0, y0, 0.4f, t);
            for (int i = 1; i < 40; i++)
                send(TM_EV_PEN_MOVE, x0 + (float)i * 1.5f, y0 + 8 * sinf((float)i * 0.3f + (float)f), 0.4f + 0.015f * (float)i, t += 4);
            send(TM_EV_PEN_UP, x0 + 60, y0, 0, t += 4);
        }
        tm_app_tick(&app, t);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
        if (f == 0) {
            tm_event_t key = { .type = TM_EV_KEY, .key = TM_KEY_DUP_FRAME };
            tm_app_event(&app, &key);
        }
    }
    tm_app_render(&app, rects, TM_MAX_DIRTY);
}

/* ---- latency ------------------------------------------------------------- */
static void bench_latency(int reps, int quiet)
{
    static double lat[20000];
    if (reps > 20000) reps = 20000;
    app_start(1280, 800);
    draw_scene(200);
    tm_display_t *disp;
    char err[256];
    tm_display_config_t dc = { 1280, 800, 0, "bench" };
    tm_display_open(&disp, &dc, err, sizeof err);
    tm_evdev_t *pens;
    tm_evdev_config_t ec;
    memset(&ec, 0, sizeof ec);
    ec.dir = "/nonexistent";
    tm_pen_map_default(&ec.map, 1280, 800);
    tm_evdev_open(&pens, &ec);
    fake_evdev_t *fake = fake_evdev_new_pen();
    tm_evdev_add_fd(pens, fake_evdev_fd(fake), "bench pen");
    static tm_event_t evs[TM_MAX_EVENTS];
    static tm_rect_t rects[TM_MAX_DIRTY];
    /* device units of the canvas centre */
    float cx = (float)(app.layout.canvas.x + app.layout.canvas.w / 2) / 1280.0f, cy = (float)(app.layout.canvas.y + app.layout.canvas.h / 2) / 800.0f;
    fake_evdev_emit(fake, EV_KEY, BTN_TOOL_PEN, 1);
    fake_evdev_emit(fake, EV_ABS, ABS_X, (int)(cx * 31496));
    fake_evdev_emit(fake, EV_ABS, ABS_Y, (int)(cy * 19685));
    fake_evdev_emit(fake, EV_ABS, ABS_PRESSURE, 900);
    fake_evdev_emit(fake, EV_KEY, BTN_TOUCH, 1);
    fake_evdev_emit(fake, EV_SYN, SYN_REPORT, 0);
    uint32_t t = 5000;
    for (int i = 0; i < reps; i++) {
        /* a stroke that wanders over the canvas, a new stroke every 400 moves */
        float a = (float)i * 0.05f;
        float fx = cx + 0.15f * cosf(a * 0.37f) * sinf(a), fy = cy + 0.2f * sinf(a * 0.23f);
        double t0 = now_us();
        fake_evdev_emit(fake, EV_ABS, ABS_X, (int)(fx * 31496));
        fake_evdev_emit(fake, EV_ABS, ABS_Y, (int)(fy * 19685));
        fake_evdev_emit(fake, EV_ABS, ABS_PRESSURE, 600 + (i % 800));
        fake_evdev_emit(fake, EV_SYN, SYN_REPORT, 0);
        int n = tm_evdev_poll(pens, t, evs, TM_MAX_EVENTS);
        for (int k = 0; k < n; k++) tm_app_event(&app, &evs[k]);
        tm_app_tick(&app, t);
        int nr = tm_app_render(&app, rects, TM_MAX_DIRTY);
        tm_display_present(disp, app.px.fb, app.layout.w, rects, nr);
        lat[i] = now_us() - t0;
        t += 5;
        if (i % 400 == 399) {
            fake_evdev_emit(fake, EV_KEY, BTN_TOUCH, 0);
            fake_evdev_emit(fake, EV_SYN, SYN_REPORT, 0);
            fake_evdev_emit(fake, EV_KEY, BTN_TOUCH, 1);
            fake_evdev_emit(fake, EV_SYN, SYN_REPORT, 0);
        }
    }
    if (!quiet)
        printf("pen move -> present (libevdev, 1280x800, 200 strokes): median %.1f us, p99 %.1f us (%d moves)\n",
               percentile(lat, reps, 0.5), percentile(lat, reps, 0.99), reps);
    tm_evdev_close(pens);
    fake_evdev_free(fake);
    tm_display_close(disp);
}

/* ---- redraws ------------------------------------------------------------- */
static void bench_redraw(int w, int h, int reps, int quiet)
{
    static double full[200], part[2000];
    tm_rect_t rects[TM_MAX_DIRTY];
    app_start(w, h);
    draw_scene(200);
    if (reps > 200) reps = 200;
    for (int i = 0; i < reps; i++) {
        double t0 = now_us();
        tm_app_invalidate(&app);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
        full[i] = now_us() - t0;
    }
    /* a typical update: one pen move of a stroke in progress */
    send(TM_EV_PEN_DOWN, 300, 300, 0.5f, 90000);
    tm_app_render(&app, rects, TM_MAX_DIRTY);
    int np = reps * 10;
    for (int i = 0; i < np; i++) {
        float a = (float)i * 0.08f;
        double t0 = now_us();
        send(TM_EV_PEN_MOVE, 300 + 120 * sinf(a * 0.5f), 300 + 120 * sinf(a * 0.31f), 0.6f, 90000 + (uint32_t)i * 5);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
        part[i] = now_us() - t0;
    }
    send(TM_EV_PEN_UP, 300, 300, 0, 99999999);
    if (!quiet)
        printf("redraw %dx%d: full screen median %.0f us; pen-move dirty update median %.1f us (%.0fx less)\n",
               w, h, percentile(full, reps, 0.5), percentile(part, np, 0.5),
               percentile(full, reps, 0.5) / percentile(part, np, 0.5));
}

/* ---- Bézier fitting -------------------------------------------------------- */
static void bench_bezier(int reps, int quiet)
{
    static tm_sample_t pts[400];
    static tm_vec2_t out[1300];
    static float u[400];
    srand(3);
    float x = 300, y = 300, a = 0;
    for (int i = 0; i < 400; i++) {
        a += ((float)rand() / (float)RAND_MAX - 0.5f) * 0.4f;
        x += cosf(a) * 1.5f;
        y += sinf(a) * 1.5f;
        pts[i] = (tm_sample_t){ x, y, 1, (uint32_t)i };
    }
    double t0 = now_us();
    int segs = 0;
    for (int r = 0; r < reps; r++) segs += (tm_bezier_fit(pts, 400, TM_BEZIER_TOLERANCE, out, 1300, u) - 1) / 3;
    double dt = now_us() - t0;
    if (!quiet)
        printf("bezier fit: %.2f M samples/s (400-sample strokes, tolerance %.2f, %.1f segments each)\n",
               400.0 * reps / dt, (double)TM_BEZIER_TOLERANCE, (double)segs / reps);
}

static uint32_t clock_ms = 100000;

/* n display frames at 60 Hz with nothing new from the pen. */
static void idle(int n)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    for (int i = 0; i < n; i++) {
        tm_app_tick(&app, clock_ms += 17);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
    }
}

/* ---- instruction-count modes: one operation N times, no output ----------- */
/* Pen moves with ink over the 200-stroke drawing, after a second of idle
 * frames (the onion neighbour drawn, as on a station). */
static void count_move(int reps)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    app_start(1280, 800);
    draw_scene(200);
    idle(60);
    send(TM_EV_PEN_DOWN, 300, 300, 0.5f, 90000);
    tm_app_render(&app, rects, TM_MAX_DIRTY);
    for (int i = 0; i < reps; i++) {
        float a = (float)i * 0.08f;
        send(TM_EV_PEN_MOVE, 300 + 120 * sinf(a * 0.5f), 300 + 120 * sinf(a * 0.31f), 0.6f, 90000 + (uint32_t)i * 5);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
    }
}

static void key(int k)
{
    tm_event_t ev = { .type = TM_EV_KEY, .key = k };
    tm_app_event(&app, &ev);
}

/* n_frames frames of per_frame wavy strokes each (a little apart from
 * frame to frame, as an animation is), the first frame current. */
static void draw_frames(int n_frames, int per_frame)
{
    uint32_t t = 1000;
    tm_rect_t rects[TM_MAX_DIRTY];
    for (int f = 0; f < n_frames; f++) {
        if (f) key(TM_KEY_ADD_FRAME);
        for (int s = 0; s < per_frame; s++) {
            float x0 = 40 + (float)((s * 97) % 500) + (float)f, y0 = 40 + (float)((s * 61) % 500);
            send(TM_EV_PEN_DOWN, x0, y0, 0.4f, t);
            for (int i = 1; i < 40; i++)
                send(TM_EV_PEN_MOVE, x0 + (float)i * 1.5f, y0 + 8 * sinf((float)i * 0.3f + (float)f), 0.4f + 0.015f * (float)i, t += 4);
            send(TM_EV_PEN_UP, x0 + 60, y0, 0, t += 4);
        }
    }
    while (app.doc.cur > 0) key(TM_KEY_PREV_FRAME);
    tm_app_render(&app, rects, TM_MAX_DIRTY);
}

/* The whole screen from nothing with the 200-stroke drawing current (a
 * session loaded, a resize): every cache emptied, the screen drawn again
 * (the current frame's ink from its strokes; its onion neighbour and the
 * thumbnails wait for idle frames, and none come between the reps). */
static void count_full(int reps, int w, int h)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    app_start(w, h);
    draw_scene(200);
    for (int i = 0; i < reps; i++) {
        tm_app_invalidate(&app);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
    }
}

/* The whole screen of a new, empty animation (the next visitor's). */
static void count_full_new(int reps, int w, int h)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    app_start(w, h);
    tm_app_render(&app, rects, TM_MAX_DIRTY);
    for (int i = 0; i < reps; i++) {
        tm_app_invalidate(&app);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
    }
}

/* A tap on Next (back with Prev at the end) in a 12-frame animation of
 * 100 strokes a frame, onion skins on, then the four idle display frames
 * before the next tap.  first 0: after a sweep through every frame, so
 * the layers are kept (the tap's own cost: the canvas composed from
 * them, the strip, the buttons); first 1: the first pass forward through
 * 48 frames, so each step's idle frames also prepare the layer of the
 * frame two on (TM_LAYER_SLICE_SAMPLES a display frame). */
static void count_frame(int reps, int w, int h, int first)
{
    app_start(w, h);
    draw_frames(first ? 48 : 12, 100);
    idle(40);
    if (!first)
        for (int i = 0; i < 2 * 12; i++) {
            key(i < 12 ? TM_KEY_NEXT_FRAME : TM_KEY_PREV_FRAME);
            idle(5);
        }
    int dir = 1;
    for (int i = 0; i < reps; i++) {
        if (app.doc.cur + 1 >= app.doc.n_frames) dir = -1;
        if (app.doc.cur == 0) dir = 1;
        key(dir > 0 ? TM_KEY_NEXT_FRAME : TM_KEY_PREV_FRAME);
        idle(5);
    }
}

/* The display frames a station is left idle after drawing or loading
 * before the first tap the cold rows measure: ten seconds at 60 Hz. */
#define SETTLE_FRAMES 600

/* The worst frame change: a jump three frames on, 48 frames of 100
 * strokes, onion skins on, no idle frames between the jumps.  settle 1:
 * after SETTLE_FRAMES idle display frames (the station's idle time keeps
 * every frame's layer in the store); settle 0: right after the drawing
 * is made (as right after a session is loaded), so the new frame is drawn
 * from its strokes (its neighbours wait for idle frames: TM_RENDER_NOW_
 * SAMPLES).  after: idle display frames after each jump. */
static void count_jump(int reps, int w, int h, int settle, int after)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    app_start(w, h);
    draw_frames(48, 100);
    if (settle) idle(SETTLE_FRAMES);
    if (reps > 15) reps = 15;
    for (int i = 0; i < reps; i++) {
        key(TM_KEY_NEXT_FRAME);
        key(TM_KEY_NEXT_FRAME);
        key(TM_KEY_NEXT_FRAME);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
        idle(after);
    }
}

/* Undo and redo, in turn, on the 200-stroke drawing, of a stroke that
 * crosses the whole canvas (big 1: every stroke under it is drawn again
 * where it passed) or of a stroke like the drawing's (big 0): the tap's
 * display frame; with_idle 1: and the four idle display frames after it
 * (where a thumbnail left for later is drawn).  A second of idle frames
 * after the drawing first, as a station has (the onion neighbour drawn). */
static void count_undo(int reps, int big, int with_idle)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    app_start(1280, 800);
    draw_scene(200);
    idle(60);
    uint32_t t = 50000;
    if (big) {
        send(TM_EV_PEN_DOWN, 5, 5, 0.8f, t);
        for (int i = 1; i <= 400; i++)
            send(TM_EV_PEN_MOVE, 5 + (float)i * 1.45f, 300 + 290 * sinf((float)i * 0.05f), 0.8f, t += 4);
        send(TM_EV_PEN_UP, 590, 300, 0, t += 4);
    } else {
        send(TM_EV_PEN_DOWN, 250, 260, 0.4f, t);
        for (int i = 1; i < 40; i++)
            send(TM_EV_PEN_MOVE, 250 + (float)i * 1.5f, 260 + 8 * sinf((float)i * 0.3f), 0.4f + 0.015f * (float)i, t += 4);
        send(TM_EV_PEN_UP, 310, 260, 0, t += 4);
    }
    tm_app_render(&app, rects, TM_MAX_DIRTY);
    for (int i = 0; i < reps; i++) {
        key(i % 2 ? TM_KEY_REDO : TM_KEY_UNDO);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
        if (with_idle) idle(4);
    }
}

/* A mode change: onion skins off and on, in turn (after a second of idle
 * frames: the neighbour's layer drawn, as on a station). */
static void count_onion(int reps)
{
    tm_rect_t rects[TM_MAX_DIRTY];
    app_start(1280, 800);
    draw_scene(200);
    idle(60);
    for (int i = 0; i < reps; i++) {
        key(TM_KEY_ONION);
        tm_app_render(&app, rects, TM_MAX_DIRTY);
    }
}

/* Playback at 12 fps on a 60 Hz display, started ten idle seconds after
 * the drawing was made: per step the next frame is shown and four idle
 * display frames follow (where the frame after it is prepared when it is
 * not kept).  n_frames 0: the 200-stroke drawing. */
static void count_play(int reps, int n_frames)
{
    app_start(1280, 800);
    if (n_frames) draw_frames(n_frames, 100);
    else draw_scene(200);
    idle(SETTLE_FRAMES);
    key(TM_KEY_PLAY);
    idle(30);
    for (int i = 0; i < reps; i++) idle(5);
}

/* Idle display frames right after a 48-frame animation was made (or
 * loaded), while the store is being filled: what one idle frame costs. */
static void count_fill(int reps)
{
    app_start(1280, 800);
    draw_frames(48, 100);
    idle(reps);
}

/* One frame's layer drawn from its 100 strokes (the pool and the store
 * emptied first): what the rasteriser and the fold cost a frame. */
static void count_layer(int reps, int w, int h)
{
    app_start(w, h);
    draw_frames(2, 100);
    for (int i = 0; i < reps; i++) {
        app_layers_flush(&app);
        app_layer_get(&app, 0);
    }
}

/* The coverage store's size once the idle frames have kept every frame of
 * the 48-frame, 100-strokes-a-frame animation. */
static void bench_store(int w, int h)
{
    app_start(w, h);
    draw_frames(48, 100);
    idle(SETTLE_FRAMES);
    uint32_t frames = 0, bytes = app_store_live(&app, &frames);
    printf("coverage store %dx%d (canvas %d px): %u frames kept in %.1f MB (%.0f KB a frame; pool %.0f MB)\n", w, h,
           app.layout.canvas.w, frames, bytes / 1e6, frames ? bytes / 1e3 / frames : 0.0, TM_LAYER_STORE_BYTES / 1e6);
}

int main(int argc, char **argv)
{
    const char *only = NULL;
    int reps = 0, after = 0;   /* --after: idle frames after each cold jump */
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--only")) only = argv[i + 1];
        else if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--after")) after = atoi(argv[i + 1]);
    }
    int quiet = only != NULL;
    if (only && !strcmp(only, "move")) { count_move(reps); return 0; }
    if (only && !strcmp(only, "full")) { count_full(reps, 1280, 800); return 0; }
    if (only && !strcmp(only, "full1080")) { count_full(reps, 1920, 1080); return 0; }
    if (only && !strcmp(only, "frame")) { count_frame(reps, 1280, 800, 0); return 0; }
    if (only && !strcmp(only, "frame1080")) { count_frame(reps, 1920, 1080, 0); return 0; }
    if (only && !strcmp(only, "framefirst")) { count_frame(reps, 1280, 800, 1); return 0; }
    if (only && !strcmp(only, "jump")) { count_jump(reps, 1280, 800, 1, 0); return 0; }
    if (only && !strcmp(only, "jump1080")) { count_jump(reps, 1920, 1080, 1, 0); return 0; }
    if (only && !strcmp(only, "jumpcold")) { count_jump(reps, 1280, 800, 0, after); return 0; }
    if (only && !strcmp(only, "jumpcold1080")) { count_jump(reps, 1920, 1080, 0, after); return 0; }
    if (only && !strcmp(only, "jumpcoldidle")) { count_jump(reps, 1280, 800, 0, 4); return 0; }
    if (only && !strcmp(only, "fullnew")) { count_full_new(reps, 1280, 800); return 0; }
    if (only && !strcmp(only, "fullnew1080")) { count_full_new(reps, 1920, 1080); return 0; }
    if (only && !strcmp(only, "undo")) { count_undo(reps, 1, 0); return 0; }
    if (only && !strcmp(only, "undoidle")) { count_undo(reps, 1, 1); return 0; }
    if (only && !strcmp(only, "undosmall")) { count_undo(reps, 0, 0); return 0; }
    if (only && !strcmp(only, "layer")) { count_layer(reps, 1280, 800); return 0; }
    if (only && !strcmp(only, "fill")) { count_fill(reps); return 0; }
    if (only && !strcmp(only, "onion")) { count_onion(reps); return 0; }
    if (only && !strcmp(only, "play")) { count_play(reps, 0); return 0; }
    if (only && !strcmp(only, "play24")) { count_play(reps, 24); return 0; }
    if (!only || !strcmp(only, "latency")) bench_latency(reps ? reps : 5000, quiet);
    if (!only || !strcmp(only, "redraw")) {
        bench_redraw(1280, 800, reps ? reps : 30, quiet);
        if (!only) bench_redraw(1920, 1080, 30, quiet);
    }
    if (!only || !strcmp(only, "store")) {
        bench_store(1280, 800);
        bench_store(1920, 1080);
    }
    if (!only || !strcmp(only, "bezier")) bench_bezier(reps ? reps : 2000, quiet);
    return 0;
}
