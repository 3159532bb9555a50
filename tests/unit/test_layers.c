/* test_layers.c — the canvas's cached layers (app/ui/layers.c) against a
 * picture drawn from scratch.  Two stations get the same pen events; one
 * renders incrementally (its layers edited by each stroke, erase, undo,
 * redo, frame change, onion toggle, shadow change, playback and idle
 * preparation), the other empties every cache before each render.  After
 * every step the two screens must be identical, pixel for pixel.  The
 * coverage store (layer_store.c) likewise: long animations, a full store,
 * a session loaded, and each stored layer against its strokes.  Also: a
 * layer against its strokes' masks folded one pixel at a time, and onion
 * neighbours left for the idle frames (compared once both have settled). */
#include "tm_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ui/app.h"
#include "ui/app_internal.h"
#include "pen_script.h"

static tm_app_t inc, ref;
static pen_script_t pi, pr;

static void start(tm_app_t *a, pen_script_t *ps)
{
    tm_app_config_t cfg = { .width = 1280, .height = 800 };
    char err[1024];
    assert_int_equal(tm_app_init(a, &cfg, err, sizeof err), 0);
    ps_init(ps, a, 1000);
}

/* Idle display frames (the clock held) until nothing shown waits for
 * one: no onion skin left out, no thumbnail late; how many it took. */
static int settle(pen_script_t *ps)
{
    int n = 0;
    for (; n < 400 && (ps->app->px.onion_late || ps->app->px.thumb_late); n++) {
        tm_app_tick(ps->app, ps->now);
        ps_render(ps);
    }
    if (ps->app->px.onion_late || ps->app->px.thumb_late) fail_msg("the screen did not settle in %d idle frames", n);
    return n;
}

/* The two screens once settled: the incremental one after its idle
 * frames, the other drawn from scratch and then given its own. */
static void same(const char *step)
{
    ps_render(&pi);
    settle(&pi);
    tm_app_invalidate(&ref);
    ps_render(&pr);
    settle(&pr);
    long n = (long)inc.layout.w * inc.layout.h, differ = 0;
    for (long i = 0; i < n; i++) differ += inc.px.fb[i] != ref.px.fb[i];
    if (differ) fail_msg("after %s: %ld pixels differ from the picture drawn from scratch", step, differ);
}

static void line(float x0, float y0, float x1, float y1)
{
    ps_line(&pi, x0, y0, x1, y1);
    ps_line(&pr, x0, y0, x1, y1);
}

static void wave(float y, float p)
{
    float w[] = { 60, y, 160, y - 60, 260, y + 50, 360, y - 40, 460, y + 60, 560, y };
    ps_stroke(&pi, TM_DEVICE_TOOL_PEN, w, 6, 2.0f, 0.1f, p);
    ps_stroke(&pr, TM_DEVICE_TOOL_PEN, w, 6, 2.0f, 0.1f, p);
}

static void erase(float x0, float y0, float x1, float y1)
{
    float cut[4] = { x0, y0, x1, y1 };
    ps_stroke(&pi, TM_DEVICE_TOOL_ERASER, cut, 2, 2.0f, 1, 1);
    ps_stroke(&pr, TM_DEVICE_TOOL_ERASER, cut, 2, 2.0f, 1, 1);
}

static void tap(int button)
{
    ps_tap_button(&pi, button);
    ps_tap_button(&pr, button);
}

static void advance(uint32_t ms)
{
    ps_advance(&pi, ms);
    ps_advance(&pr, ms);
}

static void test_edits_match_scratch(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    line(50, 50, 550, 90);
    wave(300, 1.0f);
    same("two strokes");
    line(300, 40, 310, 560);           /* over both: overlapping coverage */
    same("a crossing stroke");
    tap(TM_BTN_DUP);
    same("duplicate frame");
    wave(420, 0.6f);
    same("a stroke on the second frame (onion under it)");
    tap(TM_BTN_ADD);
    line(100, 500, 500, 520);
    same("a third frame");
    advance(200);                      /* neighbours prepared in idle frames */
    tap(TM_BTN_PREV);
    same("back one frame (both onion skins)");
    erase(300, 250, 310, 350);
    same("erasing across strokes");
    tap(TM_BTN_UNDO);
    same("undo of the erase");
    tap(TM_BTN_UNDO);
    same("undo of a stroke");
    tap(TM_BTN_REDO);
    same("redo");
    float big[] = { 20, 20, 580, 120, 30, 300, 570, 420, 40, 580 };
    ps_stroke(&pi, TM_DEVICE_TOOL_PEN, big, 5, 2.0f, 1.0f, 1.0f);
    ps_stroke(&pr, TM_DEVICE_TOOL_PEN, big, 5, 2.0f, 1.0f, 1.0f);
    same("a stroke across the whole canvas");
    tap(TM_BTN_UNDO);
    same("its undo (only the tiles it passed through drawn again)");
    tap(TM_BTN_REDO);
    same("its redo");
    tap(TM_BTN_PREV);
    same("to the first frame");
    tap(TM_BTN_ONION);
    same("onion skins off");
    tap(TM_BTN_NEXT);
    tap(TM_BTN_ONION);
    same("onion skins on, on another frame");
    tap(TM_BTN_PLAY);
    advance(100);
    same("playback");
    advance(300);
    same("playback, frames later");
    tap(TM_BTN_PLAY);
    same("stopped");
    tap(TM_BTN_DEL);
    same("frame deleted");
}

/* The shadow as the hint engine leaves it: a new image, shown, then off. */
static void test_shadow_change_matches_scratch(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    wave(300, 1.0f);
    for (int k = 0; k < 2; k++) {
        for (tm_app_t *a = &inc; a; a = a == &inc ? &ref : NULL) {
            for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) a->hint.px[i] = (uint8_t)((i * (7 + k * 13)) % 251);
            a->hint.have = a->hint.show = 1;
            /* what app_hint_work does with a finished hint */
            app_shadow_stale(a);
            app_canvas_invalidate(a);
            app_dirty_add(a, a->layout.hint_box);
        }
        same(k ? "a second shadow" : "a shadow");
        line(100, 100, 500, 500);
        same("a stroke over the shadow");
    }
    tap(TM_BTN_SHOWHINT);
    same("shadow hidden");
}

/* More frames than the pool keeps: layers are reused and drawn again. */
static void test_pool_reuse_matches_scratch(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    int n = TM_CANVAS_LAYERS + 4;
    for (int f = 0; f < n; f++) {
        if (f) tap(TM_BTN_ADD);
        line(50 + 20 * (float)f, 100, 400, 100 + 25 * (float)f);
    }
    char what[64];
    for (int i = 0; i < n; i++) {
        tap(TM_BTN_PREV);
        advance(32);
        snprintf(what, sizeof what, "stepping back to frame %u", inc.doc.cur + 1);
        same(what);
    }
    /* a frame edited while its layer was out of the pool */
    line(30, 550, 570, 560);
    for (int i = 0; i < n; i++) tap(TM_BTN_NEXT);
    advance(64);
    for (int i = 0; i < n; i++) tap(TM_BTN_PREV);
    same("back to the edited frame after a trip through all");
}

/* Every layer plane of frame index as drawn from its strokes (the store
 * and the pool emptied first) against the one the station gives now. */
static void layer_from_store_exact(uint32_t index)
{
    static uint8_t ink[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H], onion[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H];
    int side = inc.layout.canvas.w;
    size_t n = (size_t)side * (size_t)side;
    for (int i = 0; i < TM_CANVAS_LAYERS; i++) inc.px.layers[i].id = 0;   /* the pool only */
    const tm_layer_t *L = app_layer_get(&inc, index);
    memcpy(ink, L->ink, n);
    memcpy(onion, L->onion, n);
    const tm_frame_t *f = tm_doc_frame_at(&inc.doc, index);
    assert_true(app_store_fresh(&inc, inc.doc.order[index], f->version, side));
    /* the same layer drawn from its strokes */
    for (int i = 0; i < TM_CANVAS_LAYERS; i++) inc.px.layers[i].id = 0;
    inc.px.store[(inc.doc.order[index] & 0xffffu) % TM_FRAME_SLOTS].id = 0;
    L = app_layer_get(&inc, index);
    if (memcmp(ink, L->ink, n) || memcmp(onion, L->onion, n))
        fail_msg("frame %u: the stored layer differs from the one drawn from its strokes", index + 1);
    app_store_put(&inc, L);
}

/* A long animation (far more frames than the pool): idle frames keep every
 * frame in the store; jumps and playback compose from it; an edit to a
 * kept frame is kept again; each stored layer is the one its strokes give. */
static void test_store_long_animation(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    int n = 3 * TM_CANVAS_LAYERS;
    for (int f = 0; f < n; f++) {
        if (f) tap(TM_BTN_ADD);
        line(40 + 10 * (float)f, 80, 520 - 5 * (float)f, 120 + 12 * (float)f);
        if (f % 3 == 0) wave(200 + 8 * (float)f, 0.8f);
    }
    advance(4000);   /* idle frames: every frame kept */
    uint32_t kept = 0;
    assert_true(app_store_live(&inc, &kept) > 0);
    assert_int_equal(kept, (uint32_t)n);
    assert_false(inc.px.store_full);
    char what[64];
    for (int i = 0; i < n; i += 3) {
        tap(TM_BTN_PREV);
        tap(TM_BTN_PREV);
        tap(TM_BTN_PREV);
        snprintf(what, sizeof what, "jumping back to frame %u", inc.doc.cur + 1);
        same(what);
    }
    line(30, 550, 570, 560);                     /* a kept frame edited */
    advance(200);
    for (int i = 0; i < 5; i++) tap(TM_BTN_NEXT);
    same("five frames on");
    for (int i = 0; i < 5; i++) tap(TM_BTN_PREV);
    same("back to the edited frame");
    tap(TM_BTN_PLAY);
    for (int i = 0; i < n + 2; i++) {
        advance(84);
        snprintf(what, sizeof what, "playback step %d", i);
        same(what);
    }
    tap(TM_BTN_PLAY);
    for (uint32_t i = 0; i < (uint32_t)n; i += 5) layer_from_store_exact(i);
    tap(TM_BTN_DEL);                             /* frames deleted and brought back */
    advance(200);
    same("a kept frame deleted");
    tap(TM_BTN_UNDO);
    same("its delete undone");
    advance(200);
    for (int i = 0; i < 4; i++) tap(TM_BTN_NEXT);
    for (int i = 0; i < 4; i++) tap(TM_BTN_PREV);
    same("back to the frame brought back");
}

/* A store too small for every frame: the frames kept come from it, the
 * others are drawn from their strokes; the picture is the same. */
static void test_store_full_falls_back(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    int n = 2 * TM_CANVAS_LAYERS;
    for (int f = 0; f < n; f++) {
        if (f) tap(TM_BTN_ADD);
        wave(150 + 12 * (float)f, 0.9f);
        line(60, 60 + 15 * (float)f, 540, 500 - 10 * (float)f);
    }
    advance(100);
    uint32_t some = 0, one = app_store_live(&inc, &some);
    assert_true(some > 0);
    one /= some;                                 /* bytes a frame, about */
    app_store_flush(&inc);
    inc.px.store_cap = 4 * one;                  /* room for about four frames */
    advance(4000);
    uint32_t kept = 0;
    app_store_live(&inc, &kept);
    assert_true(inc.px.store_full);
    assert_true(kept >= 2 && kept < (uint32_t)n);
    char what[64];
    for (int i = 0; i < n; i += 2) {
        tap(TM_BTN_PREV);
        tap(TM_BTN_PREV);
        snprintf(what, sizeof what, "a full store, back to frame %u", inc.doc.cur + 1);
        same(what);
    }
    line(100, 300, 500, 320);                    /* edits go on with a full store */
    tap(TM_BTN_UNDO);
    advance(500);
    for (int i = 0; i < n; i++) tap(TM_BTN_NEXT);
    same("a full store, to the last frame");
    inc.px.store_cap = 0;
}

/* A session loaded at start-up: the first frames shown are drawn from the
 * strokes (nothing kept yet), then idle frames keep every frame. */
static void test_store_after_session_load(void **st)
{
    (void)st;
    start(&inc, &pi);
    int n = TM_CANVAS_LAYERS + 6;
    for (int f = 0; f < n; f++) {
        if (f) ps_tap_button(&pi, TM_BTN_ADD);
        ps_line(&pi, 50 + 15 * (float)f, 90, 450, 100 + 20 * (float)f);
    }
    char path[256], err[512];
    snprintf(path, sizeof path, "%s/test_layers_session.tmsession", getenv("BUILD") ? getenv("BUILD") : "build");
    static tm_session_scratch_t io;
    assert_int_equal(tm_session_save(path, &inc.doc, &tm_fs_posix, &io, err, sizeof err), TM_SESSION_OK);
    tm_app_config_t cfg = { .width = 1280, .height = 800, .session_path = path };
    assert_int_equal(tm_app_init(&inc, &cfg, err, sizeof err), 0);
    assert_int_equal(tm_app_init(&ref, &cfg, err, sizeof err), 0);
    uint32_t kept = 1;
    app_store_live(&inc, &kept);
    assert_int_equal(kept, 0);                   /* the old document's store went */
    ps_init(&pi, &inc, 1000);
    ps_init(&pr, &ref, 1000);
    assert_int_equal(tm_doc_frame_count(&inc.doc), (uint32_t)n);
    same("the loaded session");
    for (int i = 0; i < 4; i++) tap(TM_BTN_NEXT);
    same("four frames on, nothing kept yet");
    advance(3000);
    app_store_live(&inc, &kept);
    assert_int_equal(kept, (uint32_t)n);
    for (int i = 0; i < n; i++) tap(TM_BTN_NEXT);
    same("to the last frame from the store");
    remove(path);
}

/* The canvas pixels where inc's screen differs from ref's. */
static long canvas_differ(void)
{
    tm_rect_t c = inc.layout.canvas;
    long differ = 0;
    for (int y = c.y; y < c.y + c.h; y++)
        for (int x = c.x; x < c.x + c.w; x++)
            differ += inc.px.fb[(size_t)y * inc.layout.w + x] != ref.px.fb[(size_t)y * ref.layout.w + x];
    return differ;
}

/* The canvas alone (the strip may wait a display frame). */
static void same_canvas(const char *step)
{
    ps_render(&pi);
    tm_app_invalidate(&ref);
    ps_render(&pr);
    settle(&pr);
    long differ = canvas_differ();
    if (differ) fail_msg("after %s: %ld canvas pixels differ from the picture drawn from scratch", step, differ);
}

/* The canvas of inc as rendered now (nothing settled) against ref's. */
static void same_canvas_now(const char *step)
{
    ps_render(&pi);
    long differ = canvas_differ();
    if (differ) fail_msg("after %s: %ld canvas pixels differ", step, differ);
}

/* A frame whose thumbnail edit is too long for the tap's display frame:
 * the canvas is right at once, the thumbnail after one idle frame. */
static void test_late_thumbnail(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    long samples = 0;
    for (int i = 0; samples <= 2 * TM_THUMB_NOW_SAMPLES; i++) {
        wave(60 + (float)((i * 37) % 480), 0.5f + 0.1f * (float)(i % 5));
        const tm_frame_t *f = tm_doc_frame_at(&inc.doc, inc.doc.cur);
        samples = 0;
        for (uint32_t k = 0; k < f->n; k++) samples += tm_doc_stroke_c(&inc.doc, f->strokes[k])->n_samples;
    }
    float big[] = { 20, 20, 580, 120, 30, 300, 570, 420, 40, 580 };
    ps_stroke(&pi, TM_DEVICE_TOOL_PEN, big, 5, 2.0f, 1.0f, 1.0f);
    ps_stroke(&pr, TM_DEVICE_TOOL_PEN, big, 5, 2.0f, 1.0f, 1.0f);
    same("a stroke over a busy frame (appended: drawn at once)");
    for (int k = 0; k < 2; k++) {
        tap(TM_BTN_UNDO);
        same_canvas("undo over a busy frame");
        assert_true(inc.px.thumb_late);          /* every stroke under it drawn again */
        advance(16);
        assert_false(inc.px.thumb_late);
        same("the undo's thumbnail a frame later");
        tap(TM_BTN_REDO);                        /* appended again: on top, at once */
        same("its redo");
    }
}

/* A layer's two planes against its strokes' masks folded one pixel at a
 * time with the plain formula (on aarch64 the fold takes sixteen bytes at
 * a time with Advanced SIMD: run under qemu-aarch64). */
static void test_layer_matches_plain_fold(void **st)
{
    (void)st;
    static uint8_t mask[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H], ink[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H],
        onion[TM_MAX_SCREEN_H * TM_MAX_SCREEN_H];
    start(&inc, &pi);
    for (int i = 0; i < 12; i++) {
        ps_line(&pi, 30 + 40 * (float)i, 40, 560 - 30 * (float)i, 560);
        float w[] = { 40, 100 + 35 * (float)i, 200, 60 + 30 * (float)i, 380, 140 + 32 * (float)i, 570, 90 + 36 * (float)i };
        ps_stroke(&pi, TM_DEVICE_TOOL_PEN, w, 4, 1.5f, 0.1f + 0.07f * (float)i, 1.0f);
    }
    int side = inc.layout.canvas.w;
    size_t n = (size_t)side * (size_t)side;
    memset(ink, 0, n);
    memset(onion, 0, n);
    const tm_frame_t *f = tm_doc_frame_at(&inc.doc, inc.doc.cur);
    for (uint32_t k = 0; k < f->n; k++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&inc.doc, f->strokes[k]);
        memset(mask, 0, n);
        tm_render_stroke_mask(mask, side, tm_doc_stroke_samples(&inc.doc, s), s->n_samples, s->width,
                              inc.layout.to_cache, (tm_rect_t){ 0, 0, side, side });
        for (size_t i = 0; i < n; i++) {
            unsigned a = mask[i], c = ink[i], b = (a * ONION_ALPHA + 127) / 255, o = onion[i];
            ink[i] = (uint8_t)(c + a - (c * a + 127) / 255);
            onion[i] = (uint8_t)(o + b - (o * b + 127) / 255);
        }
    }
    app_layers_flush(&inc);
    const tm_layer_t *L = app_layer_get(&inc, inc.doc.cur);
    long covered = 0, differ = 0;
    for (size_t i = 0; i < n; i++) {
        covered += ink[i] != 0;
        differ += L->ink[i] != ink[i] || L->onion[i] != onion[i];
    }
    assert_true(covered > 5000);
    if (differ) fail_msg("%ld layer pixels differ from the plain fold", differ);
}

/* Pen samples in frame index of a station. */
static long frame_samples(tm_app_t *a, uint32_t index)
{
    const tm_frame_t *f = tm_doc_frame_at(&a->doc, index);
    long n = 0;
    for (uint32_t k = 0; k < f->n; k++) n += tm_doc_stroke_c(&a->doc, f->strokes[k])->n_samples;
    return n;
}

/* Onion neighbours too long to draw in the display frame that needs them
 * (every cache emptied, as after a load): that frame shows the current
 * frame's ink exactly as a station with onion skins off does, a stroke
 * drawn meanwhile leaves them out too, and a few idle frames later the
 * screen is the one drawn whole, byte for byte. */
static void test_deferred_onion_converges(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    for (int f = 0; f < 3; f++) {
        if (f) tap(TM_BTN_ADD);
        for (int i = 0; frame_samples(&inc, inc.doc.cur) <= TM_RENDER_NOW_SAMPLES + 200; i++)
            wave(60 + (float)((i * 37 + f * 11) % 480), 0.5f + 0.1f * (float)(i % 5));
    }
    tap(TM_BTN_PREV);                            /* the middle frame: two neighbours */
    same("three busy frames");
    ps_tap_button(&pr, TM_BTN_ONION);            /* the other station: onion skins off */
    ps_render(&pr);
    settle(&pr);
    tm_app_invalidate(&inc);
    ps_render(&pi);
    assert_int_equal(inc.px.onion_late, 3u);
    assert_true(inc.px.thumb_late);
    same_canvas_now("the display frame after every cache was emptied");
    line(80, 500, 520, 520);                     /* drawn while the onion skins wait */
    assert_int_equal(inc.px.onion_late, 3u);
    same_canvas_now("a stroke drawn while the onion skins wait");
    ps_tap_button(&pr, TM_BTN_ONION);            /* back on: both stations alike */
    ps_render(&pr);
    long need = frame_samples(&inc, inc.doc.cur - 1) + frame_samples(&inc, inc.doc.cur + 1);
    int frames = settle(&pi);
    assert_true(frames >= 2);
    assert_true(frames <= 4 + (int)(need / TM_ONION_LATE_SAMPLES) + TM_THUMB_CACHE);
    same("the idle frames after it");
}

/* The canvas composed from the layers against the same blends done one
 * pixel at a time with tm_render_blend (on aarch64 the composition takes
 * eight pixels at a time with Advanced SIMD: run under qemu-aarch64). */
static void test_compose_matches_blends(void **st)
{
    (void)st;
    start(&inc, &pi);
    start(&ref, &pr);
    line(50, 50, 550, 90);
    wave(300, 1.0f);
    tap(TM_BTN_DUP);
    wave(340, 0.7f);
    line(300, 40, 310, 560);
    tap(TM_BTN_DUP);
    wave(380, 0.5f);
    tap(TM_BTN_PREV);
    for (int i = 0; i < TM_STATIC_HINT_PIXELS; i++) inc.hint.px[i] = (uint8_t)((i * 7) % 251);
    inc.hint.have = inc.hint.show = 1;
    app_shadow_stale(&inc);
    app_canvas_invalidate(&inc);
    ps_render(&pi);
    int side = inc.layout.canvas.w;
    const uint8_t *ink = app_layer_get(&inc, inc.doc.cur)->ink;
    const uint8_t *prev = app_layer_get(&inc, inc.doc.cur - 1)->onion;
    const uint8_t *next = app_layer_get(&inc, inc.doc.cur + 1)->onion;
    long differ = 0, covered = 0;
    for (long i = 0; i < (long)side * side; i++) {
        uint32_t c = COL_PAPER;
        c = tm_render_blend(c, COL_ONION_PREV, prev[i]);
        c = tm_render_blend(c, COL_ONION_NEXT, next[i]);
        c = tm_render_blend(c, COL_HINT, inc.px.shadow[i]);
        c = tm_render_blend(c, COL_INK, ink[i]);
        differ += c != inc.px.cache[i];
        covered += (prev[i] | next[i] | ink[i]) != 0;
    }
    assert_true(covered > 1000);
    if (differ) fail_msg("%ld canvas pixels differ from blending the layers one by one", differ);
    /* the ink alone (onion skins off, no shadow): its own path */
    inc.hint.show = 0;
    ps_tap_button(&pi, TM_BTN_ONION);
    ps_render(&pi);
    assert_false(inc.pen.onion);
    differ = 0;
    for (long i = 0; i < (long)side * side; i++)
        differ += (ink[i] ? tm_render_blend(COL_PAPER, COL_INK, ink[i]) : COL_PAPER) != inc.px.cache[i];
    if (differ) fail_msg("%ld canvas pixels of the ink alone differ from blending it", differ);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edits_match_scratch),
        cmocka_unit_test(test_shadow_change_matches_scratch),
        cmocka_unit_test(test_pool_reuse_matches_scratch),
        cmocka_unit_test(test_compose_matches_blends),
        cmocka_unit_test(test_store_long_animation),
        cmocka_unit_test(test_store_full_falls_back),
        cmocka_unit_test(test_store_after_session_load),
        cmocka_unit_test(test_late_thumbnail),
        cmocka_unit_test(test_deferred_onion_converges),
        cmocka_unit_test(test_layer_matches_plain_fold),
    };
    return cmocka_run_group_tests_name("layers", tests, NULL, NULL);
}
