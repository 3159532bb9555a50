/* test_soak.c — the station run for a long time (design §3): a
 * scripted pen session of at least TM_SOAK_EVENTS pen events (default
 * 100,000 in make test; `make soak` sets 1,000,000) written into the fake
 * evdev pen and read through the real libevdev backend, over many display
 * frames and animation frames: strokes, the eraser end, frame adds,
 * duplicates and deletes, undo and redo, and taps on Hint throughout (the
 * static hint then follows every stroke), with autosave on.
 *
 * Asserts: no heap allocation after start-up (alloc_count; skipped under
 * AddressSanitizer, which owns malloc), the document consistent
 * (tm_doc_check) all along, every pool back to its start level after
 * deleting everything and forgetting history, and the anonymous resident
 * size (/proc/self/statm, resident − file-backed) not growing between the
 * end of the first quarter and the end.  The pools' full conditions (strokes
 * in one frame, frames) are reached on purpose and must show the on-screen
 * message.  Prints the figures: events, frames and CPU time, what was
 * done, peak pools, resident size, allocations after start-up.
 *
 * The events are generated on the fly (a seeded LCG; the same run every
 * time) and written with fake_evdev_write, which never allocates, rather
 * than loaded from an evemu file, which would.  Depends on the e2e rig and
 * the default database ($BUILD/default.tmdb). */
#include "tm_test.h"

#include <linux/input.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "alloc_count.h"
#include "ui/app.h"
#include "e2e_rig.h"

#define PEN_MAX_X 31496   /* evemu_desc_pen(): the device range */
#define PEN_MAX_Y 19685
#define PEN_MAX_P 2047
#define SAMPLES_PER_FRAME 6   /* a ~360 Hz pen over a 60 Hz display */

static tm_app_t app;
static rig_t rig;

/* ---- the run's state and figures ------------------------------------------------ */
static struct {
    uint32_t rng;
    int in_prox, touching;
    unsigned tool;                 /* BTN_TOOL_PEN or BTN_TOOL_RUBBER */
    int pending;                   /* samples written since the last display frame */
    long frames, hints, strokes, erases, taps, checks;
    int hint_was_wanted;
    tm_doc_usage_t peak;
} S;

static uint32_t rnd(void)
{
    S.rng = S.rng * 1664525u + 1013904223u;
    return S.rng >> 8;
}
static float rndf(void) { return (float)(rnd() & 0xffff) / 65536.0f; }

static void doc_check_now(void)
{
    char why[256];
    if (tm_doc_check(&app.doc, why, sizeof why) != 0) fail_msg("document inconsistent: %s", why);
    S.checks++;
}

static void peak_update(void)
{
    tm_doc_usage_t u;
    tm_doc_usage(&app.doc, &u);
#define PEAK(f) if (u.f > S.peak.f) S.peak.f = u.f
    PEAK(strokes_used); PEAK(samples_live); PEAK(samples_used); PEAK(curve_live);
    PEAK(curve_used); PEAK(frames_used); PEAK(undo_entries); PEAK(redo_entries);
#undef PEAK
}

/* One display frame; counts finished hints (hint_wanted goes 1 → 0 only
 * when tm_app_tick's slice completes one). */
static void frame(void)
{
    S.hint_was_wanted = app.hint.wanted;
    rig_frame(&rig);
    if (S.hint_was_wanted && !app.hint.wanted) S.hints++;
    S.frames++;
    S.pending = 0;
    if (S.frames % 64 == 0) peak_update();
    if (S.frames % 4096 == 0) doc_check_now();
}

static void idle(int n) { for (int i = 0; i < n; i++) frame(); }

/* ---- a pen, written straight into the fake device --------------------------------- */
static void ev(unsigned type, unsigned code, int value)
{
    struct input_event e;
    memset(&e, 0, sizeof e);
    e.type = (uint16_t)type;
    e.code = (uint16_t)code;
    e.value = value;
    assert_int_equal(fake_evdev_write(rig.fake, &e, 1), 1);
}

/* Ends an evdev frame; every SAMPLES_PER_FRAME of them a display frame runs. */
static void syn(void)
{
    ev(EV_SYN, SYN_REPORT, 0);
    if (++S.pending >= SAMPLES_PER_FRAME) frame();
}

static int dev_x(float sx) { return (int)(sx / RIG_W * PEN_MAX_X + 0.5f); }
static int dev_y(float sy) { return (int)(sy / RIG_H * PEN_MAX_Y + 0.5f); }

static void pen_at(float sx, float sy, float p)
{
    if (!S.in_prox) { ev(EV_KEY, S.tool, 1); S.in_prox = 1; }
    ev(EV_ABS, ABS_X, dev_x(sx));
    ev(EV_ABS, ABS_Y, dev_y(sy));
    ev(EV_ABS, ABS_PRESSURE, (int)(p * PEN_MAX_P));
    if (p > 0 && !S.touching) { ev(EV_KEY, BTN_TOUCH, 1); S.touching = 1; }
    if (p <= 0 && S.touching) { ev(EV_KEY, BTN_TOUCH, 0); S.touching = 0; }
    syn();
}

static void pen_leave(void)
{
    if (S.touching) pen_at(0, 0, 0);   /* never happens mid-stroke: pen_up first */
    if (S.in_prox) { ev(EV_KEY, S.tool, 0); S.in_prox = 0; syn(); }
}

static void pen_tool(unsigned tool)
{
    if (S.tool == tool) return;
    pen_leave();
    S.tool = tool;
}

/* Screen position of document point (x, y). */
static float scr_x(float x) { return app.layout.to_screen.ox + x * app.layout.to_screen.scale; }
static float scr_y(float y) { return app.layout.to_screen.oy + y * app.layout.to_screen.scale; }

/* A wandering stroke of n samples from (x, y), document units. */
static void stroke(float x, float y, int n, unsigned tool)
{
    pen_tool(tool);
    float dx = (rndf() - 0.5f) * 6, dy = (rndf() - 0.5f) * 6;
    pen_at(scr_x(x), scr_y(y), 0);                      /* hover in */
    for (int i = 0; i < n; i++) {
        dx += (rndf() - 0.5f) * 1.5f;
        dy += (rndf() - 0.5f) * 1.5f;
        dx = fmaxf(-4, fminf(4, dx));
        dy = fmaxf(-4, fminf(4, dy));
        x += dx; y += dy;
        if (x < 10 || x > TM_DOC_SIZE - 10) { dx = -dx; x += 2 * dx; }
        if (y < 10 || y > TM_DOC_SIZE - 10) { dy = -dy; y += 2 * dy; }
        pen_at(scr_x(x), scr_y(y), 0.3f + 0.6f * rndf());
    }
    pen_at(scr_x(x), scr_y(y), 0);                      /* lift, still hovering */
    pen_leave();
    if (tool == BTN_TOOL_PEN) S.strokes++;
    else S.erases++;
}

static void tap(int button)
{
    pen_tool(BTN_TOOL_PEN);
    tm_rect_t b = app.layout.buttons[button].r;
    float x = (float)b.x + (float)b.w / 2, y = (float)b.y + (float)b.h / 2;
    pen_at(x, y, 0);
    pen_at(x, y, 0.6f);
    pen_at(x, y, 0);
    pen_leave();
    frame();        /* the tap lands before the next decision reads the layout */
    S.taps++;
}

/* ---- the pools' full conditions, on purpose ----------------------------------------- */
static int message_says_full(void) { return strstr(app.msg.text, "full") != NULL; }

static void fill_one_frame(void)
{
    tap(TM_BTN_ADD);
    const tm_frame_t *f = tm_doc_frame_at_c(&app.doc, app.doc.cur);
    assert_int_equal(f->n, 0);
    int saw_full = 0;
    for (int i = 0; i < TM_MAX_FRAME_STROKES + 8; i++) {
        app.msg.text[0] = 0;
        float x = 20 + (float)(i % 32) * 17, y = 20 + (float)(i / 32 % 32) * 17;
        stroke(x, y, 2, BTN_TOOL_PEN);
        idle(1);
        if (i >= TM_MAX_FRAME_STROKES && message_says_full()) saw_full++;
    }
    f = tm_doc_frame_at_c(&app.doc, app.doc.cur);
    assert_int_equal(f->n, TM_MAX_FRAME_STROKES);
    if (!saw_full) fail_msg("a full frame showed no message (last: \"%s\")", app.msg.text);
    printf("soak: frame full at %d strokes: \"%s\"\n", (int)f->n, app.msg.text);
    doc_check_now();
    peak_update();
    tap(TM_BTN_DEL);
}

static void fill_frames(void)
{
    int saw_full = 0;
    while (tm_doc_frame_count(&app.doc) < TM_MAX_FRAMES) tap(TM_BTN_ADD);
    for (int i = 0; i < 3; i++) {
        app.msg.text[0] = 0;
        tap(TM_BTN_ADD);
        saw_full += message_says_full();
    }
    assert_int_equal(tm_doc_frame_count(&app.doc), TM_MAX_FRAMES);
    if (!saw_full) fail_msg("a full animation showed no message (last: \"%s\")", app.msg.text);
    printf("soak: animation full at %u frames: \"%s\"\n", tm_doc_frame_count(&app.doc), app.msg.text);
    doc_check_now();
    peak_update();
    while (tm_doc_frame_count(&app.doc) > 4) tap(TM_BTN_DEL);
}

/* ---- resident size ------------------------------------------------------------------- */
typedef struct { long total_kb, anon_kb; } rss_t;

static rss_t rss_now(void)
{
    rss_t r = { 0, 0 };
    long size, res, shared;
    FILE *f = fopen("/proc/self/statm", "r");   /* stdio's buffer: outside the armed part */
    if (!f) return r;
    if (fscanf(f, "%ld %ld %ld", &size, &res, &shared) == 3) {
        long kb = sysconf(_SC_PAGESIZE) / 1024;
        r.total_kb = res * kb;
        r.anon_kb = (res - shared) * kb;
    }
    fclose(f);
    return r;
}

/* ---- the soak ------------------------------------------------------------------------- */
static long soak_target(void)
{
    const char *e = getenv("TM_SOAK_EVENTS");
    long n = e && *e ? atol(e) : 0;
    return n > 0 ? n : 100000;
}

/* One decision of the scripted person. */
static void step(void)
{
    const tm_frame_t *f = tm_doc_frame_at_c(&app.doc, app.doc.cur);
    uint32_t nf = tm_doc_frame_count(&app.doc);
    /* Keep the drawing the size a visitor makes: erase or drop busy frames. */
    if (f->n > 120) {
        tap(TM_BTN_DEL);
        return;
    }
    if (nf > 16) {
        tap(TM_BTN_DEL);
        return;
    }
    uint32_t r = rnd() % 100;
    if (r < 58) stroke(40 + rndf() * 520, 40 + rndf() * 520, 10 + (int)(rnd() % 140), BTN_TOOL_PEN);
    else if (r < 66) stroke(40 + rndf() * 520, 40 + rndf() * 520, 20 + (int)(rnd() % 60), BTN_TOOL_RUBBER);
    else if (r < 73) tap(TM_BTN_UNDO);
    else if (r < 77) tap(TM_BTN_REDO);
    else if (r < 81) tap(TM_BTN_ADD);
    else if (r < 83) tap(TM_BTN_DUP);
    else if (r < 86) tap(TM_BTN_DEL);
    else if (r < 90) tap(TM_BTN_PREV);
    else if (r < 94) tap(TM_BTN_NEXT);
    else if (r < 97) tap(TM_BTN_HINT);
    else idle(1 + (int)(rnd() % 100));   /* a pause: autosave runs */
}

static void test_soak(void **state)
{
    (void)state;
    const char *dir = tm_test_tmpdir("soak");
    static char session[600];
    snprintf(session, sizeof session, "%s/session.tmsn", dir);
    if (access(rig_default_db(), R_OK) != 0)
        fail_msg("the default database %s is missing: run make (it builds it)", rig_default_db());
    /* Touch the whole station block first, as a station that zeroes its
     * memory at start-up would: first touches of fixed pools are not growth. */
    memset(&app, 0, sizeof app);
    tm_app_config_t ac = { .session_path = session, .autosave = 1, .db_path = rig_default_db() };
    rig_open(&rig, &app, &ac, NULL);
    assert_true(app.hint.ready);
    memset(&S, 0, sizeof S);
    S.rng = 20240607u;
    S.tool = BTN_TOOL_PEN;
    long target = soak_target();

    /* start-up: the first frames, the pen announced, the first hint */
    idle(8);
    stroke(300, 300, 40, BTN_TOOL_PEN);
    tap(TM_BTN_HINT);
    for (int i = 0; i < 2000 && app.hint.wanted; i++) frame();
    assert_true(app.hint.have);
    tap(TM_BTN_UNDO);
    idle(120);                       /* the autosave of start-up */
    tm_doc_usage_t start;
    /* the start level: one empty frame, nothing in history */
    tm_doc_forget_history(&app.doc);
    tm_doc_usage(&app.doc, &start);
    assert_int_equal(start.strokes_used, 0);
    rss_t rss0 = rss_now(), rss_q = rss0, rss_end;
    long quarter = target / 4;
    int filled = 0, have_q = 0;
    clock_t c0 = clock();
    long ev0 = rig.events, allocs = 0;

    alloc_count_arm();
    while (rig.events - ev0 < target) {
        step();
        if (!filled && rig.events - ev0 >= target / 10) {
            /* early, so the first-quarter figure already includes the peaks */
            fill_one_frame();
            fill_frames();
            filled = 1;
        }
        if (!have_q && rig.events - ev0 >= quarter) {
            alloc_count_disarm();        /* fopen's FILE is not the app's */
            allocs += alloc_count_get();
            rss_q = rss_now();
            alloc_count_arm();
            have_q = 1;
        }
    }
    pen_leave();
    idle(200);                           /* the last autosave */
    alloc_count_disarm();
    allocs += alloc_count_get();
    rss_end = rss_now();
    double secs = (double)(clock() - c0) / CLOCKS_PER_SEC;
    doc_check_now();
    peak_update();

    /* everything deleted through the UI, history forgotten: back to start */
    while (tm_doc_frame_count(&app.doc) > 1) tap(TM_BTN_DEL);
    tap(TM_BTN_DEL);                     /* the last frame is cleared */
    idle(4);
    tm_doc_forget_history(&app.doc);
    tm_doc_usage_t end;
    tm_doc_usage(&app.doc, &end);
    doc_check_now();

    printf("soak: %ld pen events (app events) in %ld display frames, %.1f s CPU\n",
           rig.events - ev0, S.frames, secs);
    printf("soak: %ld strokes, %ld eraser gestures, %ld taps, %ld hints computed, %ld consistency checks\n",
           S.strokes, S.erases, S.taps, S.hints, S.checks);
    printf("soak: peak pools: strokes %u/%u, samples live %u/%u (arena %u), curve points live %u/%u "
           "(arena %u), frames %u/%u, undo %u, redo %u\n",
           S.peak.strokes_used, (unsigned)TM_MAX_STROKES, S.peak.samples_live, (unsigned)TM_MAX_SAMPLES,
           S.peak.samples_used, S.peak.curve_live, (unsigned)TM_MAX_CURVE_POINTS, S.peak.curve_used,
           S.peak.frames_used, (unsigned)TM_FRAME_SLOTS, S.peak.undo_entries, S.peak.redo_entries);
    printf("soak: resident %ld KiB at start, %ld KiB after the first quarter, %ld KiB at the end "
           "(anonymous %ld / %ld / %ld KiB)\n",
           rss0.total_kb, rss_q.total_kb, rss_end.total_kb, rss0.anon_kb, rss_q.anon_kb, rss_end.anon_kb);
    printf("soak: heap allocations after start-up: %ld%s\n", allocs,
           alloc_count_available() ? "" : " (not counted: sanitizer build)");
    printf("soak: pools at the end: strokes %u, samples live %u, curve live %u, frames %u (start %u/%u/%u/%u)\n",
           end.strokes_used, end.samples_live, end.curve_live, end.frames_used, start.strokes_used,
           start.samples_live, start.curve_live, start.frames_used);

    assert_true(rig.events - ev0 >= target);
    assert_true(S.hints >= 10);
    if (alloc_count_available()) assert_int_equal(allocs, 0);
    assert_int_equal(end.strokes_used, start.strokes_used);
    assert_int_equal(end.samples_live, start.samples_live);
    assert_int_equal(end.curve_live, start.curve_live);
    assert_int_equal(end.frames_used, start.frames_used);
    assert_int_equal(end.undo_entries, 0);
    assert_int_equal(end.redo_entries, 0);
    /* 1 MiB of slack for stdio and the kernel's own accounting */
    long slack = alloc_count_available() ? 1024 : 8192;
    if (rss_end.anon_kb > rss_q.anon_kb + slack)
        fail_msg("resident size grew: %ld KiB after the first quarter, %ld KiB at the end",
                 rss_q.anon_kb, rss_end.anon_kb);
    rig_close(&rig);
}

int main(void)
{
    const struct CMUnitTest tests[] = { cmocka_unit_test(test_soak) };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
