/* pen.c — the pen: what a press starts (the operator panel, the title's
 * hidden gesture, a button, a frame in the strip, or on the canvas a
 * stroke, the eraser, a joint, a rig fix), what moving does to it and what
 * lifting finishes.  The eraser end of the pen erases whatever tool is
 * chosen; a touch (a finger) draws too unless cfg.no_finger_drawing.
 * Drawing marks only the new segment dirty. */
#include "app_internal.h"

#include <math.h>

static tm_sample_t to_doc(const tm_app_t *app, const tm_event_t *ev)
{
    tm_sample_t s;
    s.x = (ev->x - app->layout.to_screen.ox) / app->layout.to_screen.scale;
    s.y = (ev->y - app->layout.to_screen.oy) / app->layout.to_screen.scale;
    s.p = ev->pressure < 0 ? 0 : ev->pressure > 1 ? 1 : ev->pressure;
    s.t = ev->time_ms;
    return s;
}

static void dirty_segment(tm_app_t *app, tm_sample_t a, tm_sample_t b, float width)
{
    float bb[4] = { fminf(a.x, b.x), fminf(a.y, b.y), fmaxf(a.x, b.x), fmaxf(a.y, b.y) };
    int pad = (int)ceilf(width * 0.5f * app->layout.to_screen.scale) + 2;
    app_dirty_add(app, tm_rect_intersect(tm_render_doc_rect(bb, app->layout.to_screen, pad), app->layout.canvas));
}

void app_ring_update(tm_app_t *app, const tm_event_t *ev, int show)
{
    if (!tm_rect_empty(app->pen.ring_drawn)) app_dirty_add(app, app->pen.ring_drawn);
    app->pen.hover_valid = show && tm_rect_contains(app->layout.canvas, (int)ev->x, (int)ev->y);
    app->pen.hover_x = ev->x;
    app->pen.hover_y = ev->y;
    if (app->pen.hover_valid && app->pen.tool == TM_UI_TOOL_ERASER) {
        int rr = (int)ceilf(TM_ERASER_RADIUS * app->layout.to_screen.scale) + 3;
        app->pen.ring_drawn = (tm_rect_t){ (int)ev->x - rr, (int)ev->y - rr, 2 * rr, 2 * rr };
        app_dirty_add(app, app->pen.ring_drawn);
    } else {
        app->pen.ring_drawn = (tm_rect_t){ 0, 0, 0, 0 };
    }
}

static void erase_at(tm_app_t *app, tm_sample_t s)
{
    float bb[4];
    tm_doc_status_t st;
    if (tm_doc_erase_at(&app->doc, s.x, s.y, TM_ERASER_RADIUS, bb, &st)) {
        app_canvas_dirty_doc(app, bb);
        app_strip_invalidate(app);
    }
    app_report(app, st);
}

static int hit_button(const tm_app_t *app, float x, float y)
{
    for (int i = 0; i < TM_BTN_COUNT; i++)
        if (tm_rect_contains(app->layout.buttons[i].r, (int)x, (int)y)) return i;
    return -1;
}

void app_pen_down(tm_app_t *app, const tm_event_t *ev)
{
    app->pen.down = 1;
    app->pen.last = *ev;
    if (app->kiosk.attract) { app_attract_end(app); app->pen.press = TM_PRESS_NONE; return; }
    if (app_operator_press(app, ev)) { app->pen.press = TM_PRESS_NONE; return; }
    if (app_chooser_press(app, ev)) { app->pen.press = TM_PRESS_NONE; return; }
    if (tm_rect_contains(app->layout.title, (int)ev->x, (int)ev->y) && ev->x < app->layout.canvas.x) {
        app->kiosk.title_down_ms = app->now ? app->now : 1;
        app->pen.press = TM_PRESS_TITLE;
        return;
    }
    int b = hit_button(app, ev->x, ev->y);
    if (b >= 0) {
        app->pen.press = TM_PRESS_BUTTON;
        app->pen.press_button = b;
        app->layout.buttons[b].pressed = 1;
        app_dirty_add(app, app->layout.buttons[b].r);
        return;
    }
    int f = app_strip_hit(app, ev->x, ev->y);
    if (f >= 0 && !app->play.playing) {
        app->pen.press = TM_PRESS_STRIP;
        tm_doc_frame_goto(&app->doc, (uint32_t)f);
        app_frame_changed(app);
        return;
    }
    if (!tm_rect_contains(app->layout.canvas, (int)ev->x, (int)ev->y)) { app->pen.press = TM_PRESS_NONE; return; }
    if (app->play.playing) { app_play_stop(app); app->pen.press = TM_PRESS_NONE; return; }
    if (ev->tool == TM_DEVICE_TOOL_TOUCH && app->cfg.no_finger_drawing) {
        /* fingers press buttons only; the canvas is the pen's */
        app->pen.press = TM_PRESS_NONE;
        return;
    }
    tm_sample_t s = to_doc(app, ev);
    if (app->pen.mode == TM_MODE_MARK) { app->pen.press = TM_PRESS_MARK; app_mark_press(app, s); return; }
    if (app->pen.mode == TM_MODE_FIXRIG) { app->pen.press = TM_PRESS_NONE; app_fixrig_press(app, s); return; }
    int erasing = ev->tool == TM_DEVICE_TOOL_ERASER || app->pen.tool == TM_UI_TOOL_ERASER;
    if (erasing) {
        app->pen.press = TM_PRESS_ERASE;
        tm_doc_erase_begin(&app->doc);
        erase_at(app, s);
        return;
    }
    tm_doc_status_t st = tm_doc_draw_begin(&app->doc, s, TM_INK_WIDTH);
    if (st != TM_DOC_OK) { app_report(app, st); app->pen.press = TM_PRESS_NONE; return; }
    app->pen.press = TM_PRESS_DRAW;
    dirty_segment(app, s, s, TM_INK_WIDTH);
}

void app_pen_move(tm_app_t *app, const tm_event_t *ev)
{
    if (!app->pen.down) return;
    tm_sample_t s = to_doc(app, ev);
    switch (app->pen.press) {
    case TM_PRESS_DRAW: {
        uint32_t n;
        const tm_sample_t *p = tm_doc_draw_samples(&app->doc, &n);
        tm_sample_t last = n ? p[n - 1] : s;
        int added;
        tm_doc_status_t st = tm_doc_draw_add(&app->doc, s, &added);
        if (st != TM_DOC_OK) {
            /* The pool filled: the stroke so far was kept; stop here. */
            app_report(app, st);
            app->pen.press = TM_PRESS_NONE;
            app_canvas_invalidate(app);
            app_strip_invalidate(app);
            break;
        }
        if (added || s.p > last.p) dirty_segment(app, last, s, TM_INK_WIDTH);
        break;
    }
    case TM_PRESS_ERASE:
        erase_at(app, s);
        app_ring_update(app, ev, 1);
        break;
    case TM_PRESS_MARK: app_mark_drag(app, s); break;
    case TM_PRESS_BUTTON: {
        int inside = tm_rect_contains(app->layout.buttons[app->pen.press_button].r, (int)ev->x, (int)ev->y);
        if (inside != app->layout.buttons[app->pen.press_button].pressed) {
            app->layout.buttons[app->pen.press_button].pressed = (uint8_t)inside;
            app_dirty_add(app, app->layout.buttons[app->pen.press_button].r);
        }
        break;
    }
    default: break;
    }
    app->pen.last = *ev;
}

void app_pen_up(tm_app_t *app, const tm_event_t *ev)
{
    if (!app->pen.down) return;
    app->pen.down = 0;
    switch (app->pen.press) {
    case TM_PRESS_DRAW: {
        tm_stroke_id_t id;
        tm_doc_status_t st = tm_doc_draw_end(&app->doc, &id);
        app_report(app, st);
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, id);
        if (s) {
            /* the new stroke is folded on top of the frame's layer and
             * the cache composed again around it */
            app_canvas_dirty_doc(app, s->bbox);
            if (app->cfg.hint_live || app->hint.have || app->hint.show) app_hint_request(app, s->bbox);
        } else {
            app_canvas_invalidate(app);
        }
        app_strip_invalidate(app);
        break;
    }
    case TM_PRESS_ERASE:
        tm_doc_erase_end(&app->doc);
        if (app->cfg.hint_live || app->hint.have || app->hint.show) app_hint_request(app, NULL);
        break;
    case TM_PRESS_MARK: app_mark_release(app); break;
    case TM_PRESS_TITLE:
        /* the hidden operator gesture: the panel opened during the hold
         * (app_operator_hold); a shorter press only clears its progress */
        app_dirty_add(app, app_title_rect(app));
        break;
    case TM_PRESS_BUTTON: {
        tm_button_t *b = &app->layout.buttons[app->pen.press_button];
        int inside = tm_rect_contains(b->r, (int)ev->x, (int)ev->y) && !(ev->flags & TM_EVF_CANCELLED);
        b->pressed = 0;
        app_dirty_add(app, b->r);
        if (inside) app_button_activate(app, app->pen.press_button);
        break;
    }
    default: break;
    }
    app->pen.press = TM_PRESS_NONE;
}
