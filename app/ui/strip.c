/* strip.c — the frame strip under the canvas: "Frame 3 of 8", then one
 * thumbnail per frame, scrolled to keep the current frame shown.
 * Thumbnails are drawn on demand and cached (TM_THUMB_CACHE, least
 * recently used goes) by frame id and version; strokes appended to a
 * frame (its earlier strokes unchanged, by a hash of their ids) are drawn
 * on top of its thumbnail rather than the whole frame again. */
#include "app_internal.h"

#include <stdio.h>
#include <string.h>

static int strip_slots(const tm_app_t *app)
{
    int cell = TM_THUMB_SIZE + (int)(10 * app->layout.ui);
    int n = (app->layout.strip.x + app->layout.strip.w - app->layout.strip_thumbs_x) / cell;
    return n < 1 ? 1 : n;
}

static tm_rect_t strip_cell(const tm_app_t *app, int slot)
{
    int cell = TM_THUMB_SIZE + (int)(10 * app->layout.ui);
    int x0 = app->layout.strip_thumbs_x;
    return (tm_rect_t){ x0 + slot * cell, app->layout.strip.y + (app->layout.strip.h - TM_THUMB_SIZE) / 2,
                        TM_THUMB_SIZE, TM_THUMB_SIZE };
}

void app_strip_scroll(tm_app_t *app)
{
    int slots = strip_slots(app), cur = (int)app->doc.cur, first = app->layout.strip_first;
    if (cur < first) first = cur;
    if (cur >= first + slots) first = cur - slots + 1;
    int n = (int)tm_doc_frame_count(&app->doc);
    if (first > n - slots) first = n - slots;
    if (first < 0) first = 0;
    if (first != app->layout.strip_first) {
        app->layout.strip_first = first;
        app_strip_invalidate(app);
    }
}

/* FNV-1a over the first n stroke ids of a frame. */
static uint32_t list_hash(const tm_frame_t *f, uint32_t n)
{
    uint32_t h = 2166136261u;
    for (uint32_t i = 0; i < n; i++) h = (h ^ f->strokes[i]) * 16777619u;
    return h;
}

/* Strokes [from, f->n) of a frame onto its thumbnail, on top. */
static void thumb_strokes(tm_app_t *app, tm_thumb_t *t, const tm_frame_t *f, uint32_t from)
{
    tm_image_t img = { t->px, TM_THUMB_SIZE, TM_THUMB_SIZE, TM_THUMB_SIZE };
    tm_rect_t all = { 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE };
    /* strokes at thumbnail scale, a little heavier so they stay visible */
    tm_xform_t xf = { (float)TM_THUMB_SIZE / TM_DOC_SIZE, 0, 0 };
    for (uint32_t i = from; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[i]);
        if (s) tm_render_stroke(&img, app->px.cache_mask, tm_doc_stroke_samples(&app->doc, s), s->n_samples,
                                s->width * 2.0f, xf, all, COL_INK, 255);
    }
    t->version = f->version;
    t->n = f->n;
    t->list_hash = list_hash(f, f->n);
}

/* The thumbnail of a frame, drawn on demand and cached by frame version;
 * strokes appended since are drawn on top of it. */
static const uint32_t *thumb_get(tm_app_t *app, uint32_t index)
{
    tm_frame_t *f = tm_doc_frame_at(&app->doc, index);
    tm_frame_id_t id = app->doc.order[index];
    tm_thumb_t *free_slot = &app->px.thumbs[0];
    uint32_t oldest = UINT32_MAX;
    for (int i = 0; i < TM_THUMB_CACHE; i++) {
        tm_thumb_t *t = &app->px.thumbs[i];
        if (t->id == id) {
            t->n_frames_seen = (int)++app->px.thumb_clock;
            if (t->version != f->version) {
                if (f->n >= t->n && list_hash(f, t->n) == t->list_hash) thumb_strokes(app, t, f, t->n);
                else {
                    tm_image_t img = { t->px, TM_THUMB_SIZE, TM_THUMB_SIZE, TM_THUMB_SIZE };
                    tm_render_fill(&img, (tm_rect_t){ 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE }, COL_PAPER);
                    thumb_strokes(app, t, f, 0);
                }
            }
            return t->px;
        }
        if ((uint32_t)t->n_frames_seen < oldest) { oldest = (uint32_t)t->n_frames_seen; free_slot = t; }
    }
    tm_thumb_t *t = free_slot;
    t->id = id;
    t->n_frames_seen = (int)++app->px.thumb_clock;
    tm_image_t img = { t->px, TM_THUMB_SIZE, TM_THUMB_SIZE, TM_THUMB_SIZE };
    tm_render_fill(&img, (tm_rect_t){ 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE }, COL_PAPER);
    thumb_strokes(app, t, f, 0);
    return t->px;
}

void app_strip_draw(tm_app_t *app, tm_image_t *img, tm_rect_t clip)
{
    tm_rect_t r = tm_rect_intersect(app->layout.strip, clip);
    if (tm_rect_empty(r)) return;
    char label[64];
    snprintf(label, sizeof label, "Frame %u of %u", app->doc.cur + 1, tm_doc_frame_count(&app->doc));
    tm_text_draw_centred(&app->text, TM_FONT_PROMPT, label, app->layout.strip_label, COL_TEXT, img->px, img->stride, clip);
    int slots = strip_slots(app), n = (int)tm_doc_frame_count(&app->doc);
    for (int s = 0; s < slots && app->layout.strip_first + s < n; s++) {
        uint32_t index = (uint32_t)(app->layout.strip_first + s);
        tm_rect_t c = strip_cell(app, s);
        tm_rect_t outer = { c.x - 4, c.y - 4, c.w + 8, c.h + 8 };
        if (tm_rect_empty(tm_rect_intersect(outer, clip))) continue;
        const uint32_t *px = thumb_get(app, index);
        tm_rect_t ci = tm_rect_intersect(c, clip);
        for (int y = ci.y; y < ci.y + ci.h; y++)
            memcpy(img->px + (size_t)y * img->stride + ci.x,
                   px + (size_t)(y - c.y) * TM_THUMB_SIZE + (ci.x - c.x), (size_t)ci.w * 4);
        int cur = index == app->doc.cur;
        tm_render_frame_rect(img, outer, cur ? 4 : 1, cur ? COL_BUTTON_ON : COL_BORDER, clip);
    }
}

int app_strip_hit(const tm_app_t *app, float x, float y)
{
    int slots = strip_slots(app);
    for (int s = 0; s < slots; s++) {
        tm_rect_t c = strip_cell(app, s);
        tm_rect_t grow = { c.x - 5, c.y - 8, c.w + 10, c.h + 16 };
        if (tm_rect_contains(grow, (int)x, (int)y)) {
            int index = app->layout.strip_first + s;
            return index < (int)tm_doc_frame_count(&app->doc) ? index : -1;
        }
    }
    return -1;
}
