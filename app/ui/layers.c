/* layers.c — the canvas from cached layers.
 *
 * Each frame's ink is kept as coverage at canvas resolution (tm_layer_t):
 * the strokes' 8-bit masks folded in frame order with "over"
 * (c + a − c·a/255), once at full strength for the current frame's ink and
 * once at the onion skin's alpha for when the frame is a neighbour.  The
 * static hint's shadow is kept as blend alpha.  The canvas is then one pass
 * over the pixels: paper, the previous frame's onion, the next frame's,
 * the shadow, the ink, each blended where its coverage is not zero.  A
 * pixel one stroke covers is the colour the strokes blended one by one
 * give; where strokes overlap it differs from that by a unit or two of
 * rounding, and is the same whichever way the layer was brought up to date.
 *
 * A layer follows its frame's edits without redrawing the frame: strokes
 * appended are folded on top; otherwise only the pixels of the strokes
 * that came or went are drawn again (all strokes meeting that rectangle,
 * clipped to it, in order), which is what a redraw from scratch gives
 * there.  Layers live in a pool of TM_CANVAS_LAYERS (least recently used
 * goes); the pool is emptied when the document is replaced
 * (tm_app_invalidate).  Idle display frames prepare the layers the next
 * step will want (playback's next frame, the current frame's neighbours),
 * TM_LAYER_SLICE_SAMPLES pen samples at a time.  No allocation. */
#include "app_internal.h"

#include <string.h>

_Static_assert(TM_CANVAS_LAYERS >= 4, "the canvas uses three layers at once, and one is prepared");

void app_layers_flush(tm_app_t *app)
{
    for (int i = 0; i < TM_CANVAS_LAYERS; i++) app->px.layers[i].id = 0;
    app->px.shadow_side = 0;
}

void app_shadow_stale(tm_app_t *app) { app->px.shadow_side = 0; }

static int canvas_side(const tm_app_t *app) { return app->layout.canvas.w; }

/* Folds mask over r into the layer (both planes) and clears the mask. */
static void fold(tm_layer_t *L, uint8_t *mask, tm_rect_t r)
{
    for (int y = r.y; y < r.y + r.h; y++) {
        size_t o = (size_t)y * (size_t)L->side;
        uint8_t *m = mask + o, *ink = L->ink + o, *on = L->onion + o;
        for (int x = r.x; x < r.x + r.w; x++) {
            unsigned a = m[x];
            if (!a) continue;
            m[x] = 0;
            unsigned c = ink[x];
            ink[x] = (uint8_t)(c + a - (c * a + 127) / 255);
            unsigned b = (a * ONION_ALPHA + 127) / 255;
            c = on[x];
            on[x] = (uint8_t)(c + b - (c * b + 127) / 255);
        }
    }
}

static tm_rect_t stroke_rect(const tm_app_t *app, const tm_stroke_t *s)
{
    if (!s) return (tm_rect_t){ 0, 0, 0, 0 };
    tm_rect_t all = { 0, 0, canvas_side(app), canvas_side(app) };
    return tm_rect_intersect(tm_render_doc_rect(s->bbox, app->layout.to_cache, 2), all);
}

/* Draws stroke i of the layer's list into it, clipped; its sample count. */
static uint32_t draw_stroke(tm_app_t *app, tm_layer_t *L, uint32_t i, tm_rect_t clip)
{
    const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, L->ids[i]);
    if (!s || tm_rect_empty(tm_rect_intersect(L->rects[i], clip))) return 1;
    tm_rect_t t = tm_render_stroke_mask(app->px.cache_mask, L->side, tm_doc_stroke_samples(&app->doc, s),
                                        s->n_samples, s->width, app->layout.to_cache, clip);
    fold(L, app->px.cache_mask, t);
    return s->n_samples + 1;
}

static void take_list(tm_app_t *app, tm_layer_t *L, const tm_frame_t *f, uint32_t from)
{
    for (uint32_t i = from; i < f->n; i++) {
        L->ids[i] = f->strokes[i];
        L->rects[i] = stroke_rect(app, tm_doc_stroke_c(&app->doc, f->strokes[i]));
    }
    L->n = f->n;
    L->version = f->version;
}

/* The pixels where the frame's picture may differ from the layer's: the
 * rectangles of the strokes that went or came.  Everywhere else the
 * strokes over each pixel are the same ones in the same order, as long as
 * the strokes both lists hold kept their order; when they did not, the
 * whole canvas.  app->px.diff_* is scratch indexed by stroke slot, left
 * cleared. */
static tm_rect_t list_diff(tm_app_t *app, const tm_layer_t *L, const tm_frame_t *f)
{
    tm_rect_t dirty = { 0, 0, 0, 0 };
    uint32_t *pos = app->px.diff_pos;
    tm_stroke_id_t *ids = app->px.diff_ids;
    for (uint32_t j = 0; j < f->n; j++) {
        uint32_t k = (f->strokes[j] & 0xffffu) % TM_MAX_STROKES;
        ids[k] = f->strokes[j];
        pos[k] = j + 1;
    }
    uint32_t last = 0;
    int ordered = 1;
    for (uint32_t i = 0; i < L->n; i++) {
        uint32_t k = (L->ids[i] & 0xffffu) % TM_MAX_STROKES;
        if (ids[k] == L->ids[i] && !(pos[k] & 0x80000000u)) {
            if (pos[k] <= last) ordered = 0;
            last = pos[k];
            pos[k] |= 0x80000000u;
        } else {
            dirty = tm_rect_union(dirty, L->rects[i]);
        }
    }
    for (uint32_t j = 0; j < f->n; j++) {
        uint32_t k = (f->strokes[j] & 0xffffu) % TM_MAX_STROKES;
        if (ids[k] != f->strokes[j] || !(pos[k] & 0x80000000u))
            dirty = tm_rect_union(dirty, stroke_rect(app, tm_doc_stroke_c(&app->doc, f->strokes[j])));
        ids[k] = 0;
        pos[k] = 0;
    }
    if (!ordered) dirty = (tm_rect_t){ 0, 0, L->side, L->side };
    return dirty;
}

/* Brings L up to date with frame f (id), spending about budget samples on
 * a layer drawn from the start; a layer that only needs a part redrawn is
 * finished at once.  1: complete. */
static int layer_sync(tm_app_t *app, tm_layer_t *L, const tm_frame_t *f, tm_frame_id_t id, long *budget)
{
    int side = canvas_side(app);
    if (L->id != id || L->side != side || (L->version != f->version && L->built < L->n)) {
        L->id = id;
        L->side = side;
        L->built = 0;
        take_list(app, L, f, 0);
        memset(L->ink, 0, (size_t)side * (size_t)side);
        memset(L->onion, 0, (size_t)side * (size_t)side);
    } else if (L->version != f->version) {
        uint32_t k = 0;
        while (k < L->n && k < f->n && L->ids[k] == f->strokes[k]) k++;
        if (k == L->n) {
            /* strokes appended: they go on top */
            take_list(app, L, f, k);
            L->built = k;
        } else {
            tm_rect_t dirty = list_diff(app, L, f);
            take_list(app, L, f, 0);
            L->built = L->n;
            for (int y = dirty.y; y < dirty.y + dirty.h; y++) {
                memset(L->ink + (size_t)y * (size_t)side + dirty.x, 0, (size_t)dirty.w);
                memset(L->onion + (size_t)y * (size_t)side + dirty.x, 0, (size_t)dirty.w);
            }
            if (!tm_rect_empty(dirty))
                for (uint32_t i = 0; i < L->n; i++) draw_stroke(app, L, i, dirty);
        }
    }
    tm_rect_t all = { 0, 0, side, side };
    while (L->built < L->n && *budget > 0) *budget -= (long)draw_stroke(app, L, L->built++, all);
    return L->built == L->n;
}

/* The slot holding frame id, or a free / least recently used one. */
static tm_layer_t *layer_slot(tm_app_t *app, tm_frame_id_t id)
{
    tm_layer_t *pick = NULL;
    for (int i = 0; i < TM_CANVAS_LAYERS && !pick; i++)
        if (app->px.layers[i].id == id) pick = &app->px.layers[i];
    for (int i = 0; i < TM_CANVAS_LAYERS && !pick; i++)
        if (!app->px.layers[i].id) pick = &app->px.layers[i];
    if (!pick) {
        pick = &app->px.layers[0];
        for (int i = 1; i < TM_CANVAS_LAYERS; i++)
            if (app->px.layers[i].used < pick->used) pick = &app->px.layers[i];
        pick->id = 0;   /* drawn from the start by layer_sync */
    }
    pick->used = ++app->px.layer_clock;
    return pick;
}

const tm_layer_t *app_layer_get(tm_app_t *app, uint32_t index)
{
    tm_frame_t *f = tm_doc_frame_at(&app->doc, index);
    tm_frame_id_t id = app->doc.order[index];
    tm_layer_t *L = layer_slot(app, id);
    long unbounded = 1L << 40;
    layer_sync(app, L, f, id, &unbounded);
    return L;
}

/* The layers the next step will want, drawn a slice at a time: the next
 * frame while playing, else the current frame's neighbours two deep. */
void app_layers_prepare(tm_app_t *app)
{
    tm_doc_t *d = &app->doc;
    uint32_t n = d->n_frames, want[4];
    int k = 0;
    if (n < 2 || app->kiosk.attract) return;
    if (app->play.playing) want[k++] = (d->cur + 1) % n;
    else {
        if (d->cur + 1 < n) want[k++] = d->cur + 1;
        if (d->cur > 0) want[k++] = d->cur - 1;
        if (d->cur + 2 < n) want[k++] = d->cur + 2;
        if (d->cur > 1) want[k++] = d->cur - 2;
    }
    long budget = TM_LAYER_SLICE_SAMPLES;
    for (int i = 0; i < k && budget > 0; i++) {
        tm_frame_t *f = tm_doc_frame_at(d, want[i]);
        tm_frame_id_t id = d->order[want[i]];
        tm_layer_t *L = layer_slot(app, id);
        layer_sync(app, L, f, id, &budget);
    }
}

static const uint8_t *shadow_get(tm_app_t *app)
{
    int side = canvas_side(app);
    if (app->px.shadow_side != side) {
        app_hint_shadow(app, app->px.shadow, side);
        app->px.shadow_side = side;
    }
    return app->px.shadow;
}

void app_canvas_layers(tm_app_t *app, tm_image_t *img, tm_rect_t r, int with_ink)
{
    static const uint8_t zero[TM_MAX_SCREEN_H];
    tm_doc_t *d = &app->doc;
    const uint8_t *op = NULL, *on = NULL, *sh = NULL, *ik = NULL;
    int onion = app->pen.onion && !app->play.playing;
    if (onion && d->cur > 0) op = app_layer_get(app, d->cur - 1)->onion;
    if (onion && d->cur + 1 < d->n_frames) on = app_layer_get(app, d->cur + 1)->onion;
    if (app->hint.show && app->hint.have && !app->play.playing) sh = shadow_get(app);
    if (with_ink) ik = app_layer_get(app, d->cur)->ink;
    int side = canvas_side(app);
    for (int y = r.y; y < r.y + r.h; y++) {
        size_t o = (size_t)y * (size_t)side;
        const uint8_t *a = op ? op + o : zero, *b = on ? on + o : zero;
        const uint8_t *s = sh ? sh + o : zero, *k = ik ? ik + o : zero;
        uint32_t *row = img->px + (size_t)y * img->stride;
        int x = r.x;
        while (x < r.x + r.w) {
            /* eight pixels no layer covers at a time */
            if (x + 8 <= r.x + r.w) {
                uint64_t wa, wb, ws, wk;
                memcpy(&wa, a + x, 8); memcpy(&wb, b + x, 8);
                memcpy(&ws, s + x, 8); memcpy(&wk, k + x, 8);
                if (!(wa | wb | ws | wk)) {
                    for (int i = 0; i < 8; i++) row[x + i] = COL_PAPER;
                    x += 8;
                    continue;
                }
            }
            unsigned pa = a[x], pb = b[x], ps = s[x], pk = k[x];
            uint32_t c = COL_PAPER;
            if (pa | pb | ps | pk) {
                if (pa) c = tm_render_blend(c, COL_ONION_PREV, pa);
                if (pb) c = tm_render_blend(c, COL_ONION_NEXT, pb);
                if (ps) c = tm_render_blend(c, COL_HINT, ps);
                if (pk) c = pk == 255 ? COL_INK : tm_render_blend(c, COL_INK, pk);
            }
            row[x++] = c;
        }
    }
}
