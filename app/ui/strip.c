/* strip.c — the frame strip under the canvas: "Frame 3 of 8", then one
 * thumbnail per frame, scrolled to keep the current frame shown.
 * Thumbnails are drawn on demand and cached (TM_THUMB_CACHE, least
 * recently used goes) by frame id and version; a frame's edit draws its
 * thumbnail again only where the strokes after the unchanged part of its
 * list lie (strokes appended: just on top); an edit that would draw more
 * than TM_THUMB_NOW_SAMPLES pen samples into a thumbnail leaves it as it
 * was for a display frame (the canvas is right at once, the thumbnail a
 * frame later).  Idle display frames draw
 * ahead the thumbnails of the frames on either side of those shown, as
 * many as the cache holds with the shown ones (app_strip_prepare).  A
 * thumbnail not drawn yet is drawn when the strip is shown only when it
 * fits in what the render may still draw (px.now_budget); otherwise its
 * cell shows paper and the next idle frame draws it. */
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

static tm_xform_t thumb_xform(void) { return (tm_xform_t){ (float)TM_THUMB_SIZE / TM_DOC_SIZE, 0, 0 }; }

/* Where a stroke can have pixels on a thumbnail: its box, grown by its
 * width (thumbnails draw it twice as wide), and two pixels. */
static tm_rect_t thumb_rect(const tm_stroke_t *s)
{
    float bb[4] = { s->bbox[0] - s->width, s->bbox[1] - s->width, s->bbox[2] + s->width, s->bbox[3] + s->width };
    return tm_render_doc_rect(bb, thumb_xform(), 2);
}

/* The strokes of the frame that meet clip onto its thumbnail, in order,
 * over paper there: what a thumbnail drawn whole has in clip. */
static void thumb_draw(tm_app_t *app, tm_thumb_t *t, const tm_frame_t *f, tm_rect_t clip)
{
    tm_image_t img = { t->px, TM_THUMB_SIZE, TM_THUMB_SIZE, TM_THUMB_SIZE };
    clip = tm_rect_intersect(clip, (tm_rect_t){ 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE });
    tm_render_fill(&img, clip, COL_PAPER);
    /* strokes at thumbnail scale, a little heavier so they stay visible */
    tm_xform_t xf = thumb_xform();
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[i]);
        if (s && !tm_rect_empty(tm_rect_intersect(thumb_rect(s), clip)))
            tm_render_stroke(&img, app->px.cache_mask, tm_doc_stroke_samples(&app->doc, s), s->n_samples,
                             s->width * 2.0f, xf, clip, COL_INK, 255);
    }
}

/* Brings a thumbnail drawn from an earlier version of the frame up to
 * date: strokes appended go on top; otherwise the rectangle of the strokes
 * after the part both lists share is drawn again (everywhere else the
 * same strokes cover each pixel in the same order). */
/* How thumbnail t differs from frame f: *k strokes both lists share
 * first, *dirty where the thumbnail's strokes after them lie; 1 when one
 * of those is gone from the document (the whole thumbnail is redrawn). */
static int thumb_diff(tm_app_t *app, const tm_thumb_t *t, const tm_frame_t *f, uint32_t *k, tm_rect_t *dirty)
{
    uint32_t n = 0;
    while (n < t->n && n < f->n && t->ids[n] == f->strokes[n]) n++;
    *k = n;
    *dirty = (tm_rect_t){ 0, 0, 0, 0 };
    for (uint32_t i = n; i < t->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, t->ids[i]);
        if (!s) return 1;
        *dirty = tm_rect_union(*dirty, thumb_rect(s));
    }
    return 0;
}

static void thumb_update(tm_app_t *app, tm_thumb_t *t, const tm_frame_t *f)
{
    uint32_t k;
    tm_rect_t dirty;
    int all = thumb_diff(app, t, f, &k, &dirty);
    tm_xform_t xf = thumb_xform();
    if (k == t->n && !all) {
        tm_image_t img = { t->px, TM_THUMB_SIZE, TM_THUMB_SIZE, TM_THUMB_SIZE };
        tm_rect_t whole = { 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE };
        for (uint32_t i = k; i < f->n; i++) {
            const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[i]);
            if (s) tm_render_stroke(&img, app->px.cache_mask, tm_doc_stroke_samples(&app->doc, s), s->n_samples,
                                    s->width * 2.0f, xf, whole, COL_INK, 255);
        }
    } else {
        for (uint32_t i = k; i < f->n; i++) {
            const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[i]);
            if (s) dirty = tm_rect_union(dirty, thumb_rect(s));
        }
        thumb_draw(app, t, f, all ? (tm_rect_t){ 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE } : dirty);
    }
}

/* The pen samples thumb_update would draw: the strokes appended, or every
 * stroke that meets the rectangle drawn again. */
static long thumb_update_cost(tm_app_t *app, const tm_thumb_t *t, const tm_frame_t *f)
{
    uint32_t k;
    tm_rect_t dirty;
    int all = thumb_diff(app, t, f, &k, &dirty);
    int appended = k == t->n && !all;
    long cost = 0;
    if (!appended)
        for (uint32_t i = k; i < f->n; i++) {
            const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[i]);
            if (s) dirty = tm_rect_union(dirty, thumb_rect(s));
        }
    for (uint32_t i = appended ? k : 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[i]);
        if (s && (appended || all || !tm_rect_empty(tm_rect_intersect(thumb_rect(s), dirty))))
            cost += (long)s->n_samples + 1;
    }
    return cost;
}

static void thumb_keep(tm_thumb_t *t, const tm_frame_t *f)
{
    t->version = f->version;
    t->n = f->n;
    memcpy(t->ids, f->strokes, sizeof t->ids[0] * f->n);
}

/* The thumbnail of a frame, drawn on demand and cached by frame id and
 * version; a changed frame's thumbnail is brought up to date, unless that
 * would draw more than limit pen samples: then it is shown as it was and
 * app->px.thumb_late is set (an idle display frame brings it up to date,
 * app_strip_prepare). */
static const uint32_t *thumb_get(tm_app_t *app, uint32_t index, long limit)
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
                if (thumb_update_cost(app, t, f) > limit) {
                    app->px.thumb_late = 1;
                    return t->px;
                }
                thumb_update(app, t, f);
                thumb_keep(t, f);
            }
            return t->px;
        }
        if ((uint32_t)t->n_frames_seen < oldest) { oldest = (uint32_t)t->n_frames_seen; free_slot = t; }
    }
    tm_thumb_t *t = free_slot;
    t->id = id;
    t->n_frames_seen = (int)++app->px.thumb_clock;
    thumb_draw(app, t, f, (tm_rect_t){ 0, 0, TM_THUMB_SIZE, TM_THUMB_SIZE });
    thumb_keep(t, f);
    return t->px;
}

/* The pen samples a thumbnail of f drawn whole costs. */
static long frame_cost(const tm_app_t *app, const tm_frame_t *f)
{
    return 1 + app_strokes_cost(app, f->strokes, 0, f->n);
}

void app_strip_prepare(tm_app_t *app, long *budget)
{
    int slots = strip_slots(app), n = (int)tm_doc_frame_count(&app->doc), first = app->layout.strip_first;
    int reach = n < TM_THUMB_CACHE ? n : TM_THUMB_CACHE;
    app->px.thumb_late = 0;
    /* the shown frames first, then outward, as many as the cache holds */
    for (int k = 0, seen = 0; seen < reach && k < 2 * n + slots; k++) {
        int index = k < slots ? first + k : (k - slots) & 1 ? first - 1 - (k - slots) / 2 : first + slots + (k - slots) / 2;
        if (index < 0 || index >= n) continue;
        seen++;
        const tm_frame_t *f = tm_doc_frame_at_c(&app->doc, (uint32_t)index);
        tm_frame_id_t id = app->doc.order[index];
        int fresh = 0;
        for (int i = 0; i < TM_THUMB_CACHE && !fresh; i++)
            fresh = app->px.thumbs[i].id == id && app->px.thumbs[i].version == f->version;
        if (fresh) continue;
        long cost = frame_cost(app, f);
        thumb_get(app, (uint32_t)index, 1L << 40);
        *budget -= cost;
        if (k < slots) app_strip_invalidate(app);
        return;
    }
}

/* The thumbnail to show for frame index, or NULL: it has none yet and
 * drawing it would take more than the render may still draw
 * (px.now_budget); then the cell shows paper and an idle frame draws it
 * (app_strip_prepare). */
static const uint32_t *thumb_shown(tm_app_t *app, uint32_t index)
{
    tm_frame_id_t id = app->doc.order[index];
    for (int i = 0; i < TM_THUMB_CACHE; i++)
        if (app->px.thumbs[i].id == id) return thumb_get(app, index, TM_THUMB_NOW_SAMPLES);
    long cost = frame_cost(app, tm_doc_frame_at_c(&app->doc, index));
    if (cost > app->px.now_budget) {
        app->px.thumb_late = 1;
        return NULL;
    }
    app->px.now_budget -= cost;
    return thumb_get(app, index, TM_THUMB_NOW_SAMPLES);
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
        const uint32_t *px = thumb_shown(app, index);
        tm_rect_t ci = tm_rect_intersect(c, clip);
        if (!px) tm_render_fill(img, ci, COL_PAPER);
        else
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
