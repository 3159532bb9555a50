/* compose.c — the screen from dirty rectangles (style.md §3).
 *
 * The canvas is composed into a cache (paper, onion skins, the static
 * hint's shadow, the current frame's finished strokes) from the layers of
 * layers.c; the framebuffer gets the cache plus the stroke being drawn
 * plus the interface.  A pen move therefore redraws only the rectangle
 * around its new segment.  Finishing a stroke re-composes the cache
 * around it (its layer folds it on top); undo, frame changes and playback
 * re-compose the whole cache from the layers.  Dirty rectangles whose
 * union wastes little are merged; more than TM_MAX_DIRTY fold into one.
 *
 * Everything on screen is drawn here but the frame strip (strip.c): the
 * buttons, the message, the canvas, and the overlays of the other parts
 * (the skeleton and the figure naming the next joint, drawn by
 * skeleton_ui.c; the static hint's window, the operator panel), whose
 * checks run for every rectangle. */
#include "app_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void app_dirty_add(tm_app_t *app, tm_rect_t r)
{
    r = tm_rect_intersect(r, (tm_rect_t){ 0, 0, app->layout.w, app->layout.h });
    if (tm_rect_empty(r)) return;
    /* Merge with a rectangle when the union wastes little over the area
     * the two cover (overlapping ones too: the canvas and the strip that
     * overlaps its border are not one screen-wide rectangle). */
    for (int i = 0; i < app->dirty.n; i++) {
        tm_rect_t u = tm_rect_union(app->dirty.rects[i], r);
        tm_rect_t ov = tm_rect_intersect(app->dirty.rects[i], r);
        long area = (long)u.w * u.h;
        long sum = (long)app->dirty.rects[i].w * app->dirty.rects[i].h + (long)r.w * r.h;
        if (!tm_rect_empty(ov)) sum -= (long)ov.w * ov.h;
        if (area <= sum * 5 / 4) {
            app->dirty.rects[i] = u;
            return;
        }
    }
    if (app->dirty.n < TM_MAX_DIRTY) {
        app->dirty.rects[app->dirty.n++] = r;
        return;
    }
    /* Too many: fold everything into one. */
    for (int i = 1; i < app->dirty.n; i++) app->dirty.rects[0] = tm_rect_union(app->dirty.rects[0], app->dirty.rects[i]);
    app->dirty.rects[0] = tm_rect_union(app->dirty.rects[0], r);
    app->dirty.n = 1;
}

void tm_app_invalidate(tm_app_t *app)
{
    app_layers_flush(app);
    app->dirty.n = 0;
    app_dirty_add(app, (tm_rect_t){ 0, 0, app->layout.w, app->layout.h });
    app->dirty.canvas_stale = 1;
    app->dirty.strip_stale = 1;
}

void app_screen_invalidate(tm_app_t *app)
{
    app_dirty_add(app, (tm_rect_t){ 0, 0, app->layout.w, app->layout.h });
}

void app_canvas_invalidate(tm_app_t *app)
{
    app->dirty.canvas_stale = 1;
    app_dirty_add(app, app->layout.canvas);
}

/* What of the strip changes with the frame shown: its label and the
 * thumbnails (the frame buttons between them repaint themselves when
 * their state changes, app_buttons_update). */
static void strip_dirty(tm_app_t *app)
{
    tm_rect_t s = app->layout.strip;
    int x0 = app->layout.strip_thumbs_x - 5;   /* the current frame's 4-pixel outline */
    app_dirty_add(app, app->layout.strip_label);
    app_dirty_add(app, (tm_rect_t){ x0, s.y, s.x + s.w - x0, s.h });
}

void app_strip_invalidate(tm_app_t *app)
{
    app->dirty.strip_stale = 1;
    strip_dirty(app);
}

void app_buttons_invalidate(tm_app_t *app)
{
    for (int i = 0; i < TM_BTN_COUNT; i++) app_dirty_add(app, app->layout.buttons[i].r);
}

static void canvas_compose(tm_app_t *app, tm_rect_t r)
{
    tm_image_t img = app_cache_image(app);
    r = tm_rect_intersect(r, (tm_rect_t){ 0, 0, img.w, img.h });
    if (tm_rect_empty(r)) return;
    tm_doc_t *d = &app->doc;
    const tm_frame_t *f = tm_doc_frame_at(d, d->cur);
    if (app->moving.rig_view && app->moving.anim.rig.frame_index == d->cur && app->moving.anim.rig.n_strokes) {
        /* the Rig view: each stroke in the colour of the bone that moves it */
        app_canvas_layers(app, &img, r, 0);
        for (uint32_t i = 0; i < f->n; i++) {
            const tm_stroke_t *st = tm_doc_stroke_c(d, f->strokes[i]);
            int bone = tm_rig_stroke_dominant_bone(&app->moving.anim.rig, i);
            uint32_t col = i == (uint32_t)app->moving.fix_stroke ? 0xff2020u : bone >= 0 ? app_bone_colour(bone) : COL_INK;
            tm_render_stroke(&img, app->px.cache_mask, tm_doc_stroke_samples(d, st), st->n_samples, st->width,
                             app->layout.to_cache, r, col, 255);
        }
    } else {
        app_canvas_layers(app, &img, r, 1);
    }
}

void app_canvas_dirty_doc(tm_app_t *app, const float *bb)
{
    tm_rect_t r = tm_render_doc_rect(bb, app->layout.to_cache, 2);
    app->dirty.canvas = tm_rect_union(app->dirty.canvas, r);
}

static void canvas_update(tm_app_t *app)
{
    if (app->dirty.canvas_stale) {
        canvas_compose(app, (tm_rect_t){ 0, 0, app->layout.canvas.w, app->layout.canvas.h });
        app->dirty.canvas_stale = 0;
        app->dirty.canvas = (tm_rect_t){ 0, 0, 0, 0 };
        app_dirty_add(app, app->layout.canvas);
    } else if (!tm_rect_empty(app->dirty.canvas)) {
        canvas_compose(app, app->dirty.canvas);
        tm_rect_t s = app->dirty.canvas;
        s.x += app->layout.canvas.x;
        s.y += app->layout.canvas.y;
        app_dirty_add(app, s);
        app->dirty.canvas = (tm_rect_t){ 0, 0, 0, 0 };
    }
}

/* Off: a raised white face; on: blue with white text; disabled: flat,
 * grey text (muted blue when it is also on); busy: amber. */
static void button_draw(tm_app_t *app, tm_image_t *img, const tm_button_t *b, tm_rect_t clip)
{
    if (tm_rect_empty(tm_rect_intersect(b->r, clip))) return;
    int rad = (int)(12 * app->layout.ui);
    tm_rect_t in = { b->r.x + 2, b->r.y + 2, b->r.w - 4, b->r.h - 4 };
    uint32_t fill, tc;
    if (b->busy) { fill = COL_BUSY; tc = COL_TEXT; }
    else if (!b->enabled) { fill = b->toggled ? COL_BUTTON_MUTED : COL_BUTTON_OFF; tc = b->toggled ? 0xf4f6f9u : COL_TEXT_OFF; }
    else if (b->toggled) { fill = COL_BUTTON_ON; tc = 0xffffffu; }
    else { fill = b->pressed ? COL_BUTTON_DOWN : COL_BUTTON; tc = COL_TEXT; }
    if (b->enabled || b->busy) tm_render_round_rect(img, b->r, rad, COL_BORDER, clip);
    else in = b->r;
    tm_render_round_rect(img, in, b->enabled || b->busy ? rad - 2 : rad, fill, clip);
    tm_text_draw_centred(&app->text, TM_FONT_LABEL, b->label, b->r, tc, img->px, img->stride, clip);
}

/* The last static hint, small, beside the canvas (not while marking). */
static void hint_box_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    tm_rect_t b = app->layout.hint_box;
    if (app->pen.mode == TM_MODE_MARK || tm_rect_empty(b) || !app->hint.have) return;
    tm_rect_t c = tm_rect_intersect(b, clip);
    if (tm_rect_empty(c)) return;
    for (int y = c.y; y < c.y + c.h; y++) {
        uint32_t *row = img->px + (size_t)y * img->stride;
        int hy = (y - b.y) * TM_STATIC_HINT_SIZE / b.h;
        for (int x = c.x; x < c.x + c.w; x++) {
            int hx = (x - b.x) * TM_STATIC_HINT_SIZE / b.w;
            unsigned v = app->hint.px[hy * TM_STATIC_HINT_SIZE + hx];
            row[x] = tm_render_blend(COL_PAPER, COL_HINT, v);
        }
    }
    tm_render_frame_rect(img, b, 1, COL_BORDER, clip);
}

static const char *const operator_labels[4] = { "Close", "Save now", "Next visitor", "Quit TraceMove" };

static void operator_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    if (!app->kiosk.operator_panel) return;
    tm_rect_t box = app_operator_rect(app, 0);
    box.x -= 20; box.y -= 70; box.w += 40; box.h = app_operator_rect(app, 3).y + app_operator_rect(app, 3).h + 20 - box.y;
    tm_render_round_rect(img, box, 14, 0x30343au, clip);
    tm_rect_t t = { box.x, box.y + 10, box.w, 50 };
    char line[160];
    snprintf(line, sizeof line, "Operator  \xc2\xb7  hints %s  \xc2\xb7  export %s", app->db_ok ? "on" : "off",
             app->cfg.export_folder ? app->cfg.export_folder : "off");
    tm_text_draw_wrapped(&app->text, TM_FONT_SMALL, line, t, 0xffffffu, img->px, img->stride, clip);
    for (int i = 0; i < 4; i++) {
        tm_rect_t r = app_operator_rect(app, i);
        tm_render_round_rect(img, r, 10, COL_BUTTON, clip);
        tm_text_draw_centred(&app->text, TM_FONT_LABEL, operator_labels[i], r, COL_TEXT, img->px, img->stride, clip);
    }
}

/* The first-stroke prompt: on an empty animation, until the pen draws. */
static int first_prompt_shown(const tm_app_t *app)
{
    return app->pen.mode == TM_MODE_DRAW && !app->play.playing && !app->kiosk.attract &&
           !app->moving.chooser.open && !app->kiosk.operator_panel && !app_doc_has_ink(app);
}

/* Parts drawn from the state rather than from an edit: when what they
 * show changes, whatever changed it, they are repainted whole (a mode
 * change that forgot to mark the side panel dirty would otherwise leave
 * the old figure and a cut prompt behind). */
static void shown_check(tm_app_t *app)
{
    uint32_t panel = (uint32_t)app->pen.mode | (uint32_t)(app->moving.rig_view != 0) << 2 |
                     (uint32_t)(app->moving.fix_stroke >= 0) << 3 | (uint32_t)(app_next_joint(app) + 1) << 4 |
                     (uint32_t)(app->hint.have != 0) << 10;
    if (panel != app->shown.panel) {
        app->shown.panel = panel;
        app_dirty_add(app, app->layout.figure_box);
        app_dirty_add(app, app->layout.hint_box);
    }
    uint32_t canvas = (uint32_t)first_prompt_shown(app) | (uint32_t)(app->pen.mode != TM_MODE_DRAW || app->moving.rig_view) << 1 |
                      (uint32_t)(app->moving.chooser.open != 0) << 2;
    if (canvas != app->shown.canvas) {
        app->shown.canvas = canvas;
        app_dirty_add(app, app->layout.canvas);
    }
    const char *bar = app->msg.text[0] ? "" : app_status_text(app);
    if (!bar) bar = "-";
    /* shown.bar keeps its first sizeof - 1 bytes; compared without a copy
     * (this runs at every render, pen moves included) */
    if (strncmp(bar, app->shown.bar, sizeof app->shown.bar - 1) != 0) {
        snprintf(app->shown.bar, sizeof app->shown.bar, "%s", bar);
        app_dirty_add(app, app->layout.message_bar);
    }
}

static void compose(tm_app_t *app, tm_rect_t r)
{
    tm_image_t img = app_fb_image(app);
    /* the background around the canvas (the canvas copy covers the rest) */
    tm_rect_t cv = tm_rect_intersect(app->layout.canvas, r);
    if (tm_rect_empty(cv)) tm_render_fill(&img, r, COL_BG);
    else {
        tm_render_fill(&img, (tm_rect_t){ r.x, r.y, r.w, cv.y - r.y }, COL_BG);
        tm_render_fill(&img, (tm_rect_t){ r.x, cv.y + cv.h, r.w, r.y + r.h - cv.y - cv.h }, COL_BG);
        tm_render_fill(&img, (tm_rect_t){ r.x, cv.y, cv.x - r.x, cv.h }, COL_BG);
        tm_render_fill(&img, (tm_rect_t){ cv.x + cv.w, cv.y, r.x + r.w - cv.x - cv.w, cv.h }, COL_BG);
    }
    /* title and message */
    tm_rect_t brand = app_title_rect(app);
    tm_text_draw_centred(&app->text, TM_FONT_TITLE, "TraceMove", brand, COL_TEXT, img.px, img.stride, r);
    float hold = app_operator_hold(app);
    if (hold > 0.0f) {   /* the operator's hold: a bar fills under the title */
        int bh = (int)(6 * app->layout.ui) + 1;
        tm_rect_t bar_r = { brand.x, brand.y + brand.h - bh - 2, (int)((float)brand.w * hold), bh };
        tm_render_fill(&img, tm_rect_intersect(bar_r, r), COL_BUTTON_ON);
    }
    const char *bar = app->msg.text[0] ? app->msg.text : app_status_text(app);
    if (bar) {
        tm_rect_t mb = { app->layout.message_bar.x, app->layout.message_bar.y + 4, app->layout.message_bar.w, app->layout.message_bar.h - 8 };
        tm_render_round_rect(&img, mb, 8, COL_MSG_BG, r);
        tm_text_draw_wrapped(&app->text, TM_FONT_PROMPT, bar, mb, COL_TEXT, img.px, img.stride, r);
    }
    for (int i = 0; i < TM_BTN_COUNT; i++) button_draw(app, &img, &app->layout.buttons[i], r);
    /* the canvas: cache, then the stroke being drawn, then the eraser ring */
    tm_rect_t c = tm_rect_intersect(app->layout.canvas, r);
    if (!tm_rect_empty(c)) {
        for (int y = c.y; y < c.y + c.h; y++)
            memcpy(img.px + (size_t)y * img.stride + c.x,
                   app->px.cache + (size_t)(y - app->layout.canvas.y) * app->layout.canvas.w + (c.x - app->layout.canvas.x),
                   (size_t)c.w * 4);
        uint32_t n;
        const tm_sample_t *s = tm_doc_draw_samples(&app->doc, &n);
        if (n) tm_render_stroke(&img, app->px.mask, s, n, app->doc.draw_width, app->layout.to_screen, c, COL_INK, 255);
        if (app->pen.hover_valid && app->pen.tool == TM_UI_TOOL_ERASER) {
            float rr = TM_ERASER_RADIUS * app->layout.to_screen.scale;
            tm_sample_t ring[33];
            for (int k = 0; k <= 32; k++) {
                float a = (float)k * 6.2831853f / 32.0f;
                ring[k] = (tm_sample_t){ (app->pen.hover_x + rr * cosf(a) - app->layout.to_screen.ox) / app->layout.to_screen.scale,
                                         (app->pen.hover_y + rr * sinf(a) - app->layout.to_screen.oy) / app->layout.to_screen.scale, 0, 0 };
            }
            tm_render_stroke(&img, app->px.mask, ring, 33, TM_INK_MIN_WIDTH * 1.2f, app->layout.to_screen, c, 0x808080u, 200);
        }
        if (first_prompt_shown(app)) {
            tm_rect_t pr = { app->layout.canvas.x, app->layout.canvas.y + app->layout.canvas.h / 3,
                             app->layout.canvas.w, (int)(60 * app->layout.ui) };
            tm_text_draw_centred(&app->text, TM_FONT_TITLE, "Draw a person with the pen", pr, COL_PROMPT,
                                 img.px, img.stride, c);
        }
        app_skeleton_draw(app, &img, c);
        app_chooser_draw(app, &img, c);
    }
    app_joint_figure_draw(app, &img, r);
    hint_box_draw(app, &img, r);
    operator_draw(app, &img, r);
    tm_rect_t border = { app->layout.canvas.x - 1, app->layout.canvas.y - 1, app->layout.canvas.w + 2, app->layout.canvas.h + 2 };
    tm_render_frame_rect(&img, border, 1, COL_BORDER, r);
    app_strip_draw(app, &img, r);
}

int tm_app_render(tm_app_t *app, tm_rect_t *rects, int max)
{
    app->px.now_budget = TM_RENDER_NOW_SAMPLES;
    app_buttons_update(app);
    app_strip_scroll(app);
    shown_check(app);
    canvas_update(app);
    if (app->dirty.strip_stale) { strip_dirty(app); app->dirty.strip_stale = 0; }
    int n = 0;
    for (int i = 0; i < app->dirty.n; i++) {
        compose(app, app->dirty.rects[i]);
        if (n < max) rects[n++] = app->dirty.rects[i];
        else rects[max - 1] = tm_rect_union(rects[max - 1], app->dirty.rects[i]);
    }
    app->dirty.n = 0;
    if (n) app->frames_rendered++;
    return n;
}
