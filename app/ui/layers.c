/* layers.c — the canvas from cached layers.
 *
 * Each frame's ink is kept as coverage at canvas resolution (tm_layer_t):
 * the strokes' 8-bit masks folded in frame order with "over"
 * (c + a − c·a/255), once at full strength for the current frame's ink and
 * once at the onion skin's alpha for when the frame is a neighbour.  The
 * static hint's shadow is kept as blend alpha.  The canvas is then one pass
 * over the pixels: paper, the previous frame's onion, the next frame's,
 * the shadow, the ink, each blended where its coverage is not zero (eight
 * pixels at a time with Advanced SIMD on aarch64, the same arithmetic).  A
 * pixel one stroke covers is the colour the strokes blended one by one
 * give; where strokes overlap it differs from that by a unit or two of
 * rounding, and is the same whichever way the layer was brought up to date.
 *
 * A layer follows its frame's edits without redrawing the frame: strokes
 * appended are folded on top; otherwise only the 16-pixel tiles the
 * strokes that came or went pass through are drawn again (every stroke's
 * capsules that meet them, in order), which is what a redraw from scratch
 * gives there; the undo of the stroke last appended puts back the tiles it
 * was folded into, kept as they were before it.  Layers live in a pool of TM_CANVAS_LAYERS (least recently used
 * goes); the pool is emptied when the document is replaced
 * (tm_app_invalidate).  Idle display frames prepare the layers the next
 * step will want (playback's next frame, the current frame's neighbours),
 * TM_LAYER_SLICE_SAMPLES pen samples at a time.  The canvas always shows
 * the current frame's ink, drawn from its strokes if it must be; an onion
 * neighbour that would have to be drawn from its strokes beyond what the
 * render may still draw (px.now_budget, TM_RENDER_NOW_SAMPLES a render) is
 * left out and marked late: idle frames draw it first
 * (TM_ONION_LATE_SAMPLES each) and compose the canvas again when every one
 * left out is ready, so the screen settles on the full redraw.  No
 * allocation. */
#include "app_internal.h"

#include <math.h>
#include <string.h>

_Static_assert(TM_CANVAS_LAYERS >= 4, "the canvas uses three layers at once, and one is prepared");

void app_layers_flush(tm_app_t *app)
{
    /* ink over paper at each coverage, as the composition blends it */
    for (unsigned a = 0; a < 256; a++)
        app->px.ink_paper[a] = a == 0 ? COL_PAPER : a == 255 ? COL_INK : tm_render_blend(COL_PAPER, COL_INK, a);
    /* frame and stroke ids start again in a new document: the
     * thumbnails (strip.c) go too */
    for (int i = 0; i < TM_CANVAS_LAYERS; i++) app->px.layers[i].id = 0;
    for (int i = 0; i < TM_THUMB_CACHE; i++) app->px.thumbs[i].id = 0;
    app->px.shadow_side = 0;
    app_store_flush(app);
}

void app_shadow_stale(tm_app_t *app) { app->px.shadow_side = 0; }

static int canvas_side(const tm_app_t *app) { return app->layout.canvas.w; }

#define TILE_SHIFT 4
static int tiles_across(int side) { return (side + (1 << TILE_SHIFT) - 1) >> TILE_SHIFT; }

#if defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#define FOLD_SIMD 1
/* v / 255 rounded down, for v ≤ 65534: (v + 1 + (v >> 8)) >> 8. */
static inline uint8x8_t div255(uint16x8_t v)
{
    return vshrn_n_u16(vaddq_u16(vaddq_u16(v, vdupq_n_u16(1)), vshrq_n_u16(v, 8)), 8);
}

/* c + a − (c·a + 127) / 255 of sixteen bytes (the sum may wrap in 8 bits:
 * the result does not exceed 255, so the wrapped difference is exact). */
static inline uint8x16_t over16(uint8x16_t c, uint8x16_t a)
{
    uint16x8_t k = vdupq_n_u16(127);
    uint8x8_t lo = div255(vaddq_u16(vmull_u8(vget_low_u8(c), vget_low_u8(a)), k));
    uint8x8_t hi = div255(vaddq_u16(vmull_u8(vget_high_u8(c), vget_high_u8(a)), k));
    return vsubq_u8(vaddq_u8(c, a), vcombine_u8(lo, hi));
}

/* (a · ONION_ALPHA + 127) / 255 of sixteen bytes. */
static inline uint8x16_t onion16(uint8x16_t a)
{
    uint16x8_t k = vdupq_n_u16(127);
    uint8x8_t al = vdup_n_u8((uint8_t)ONION_ALPHA);
    return vcombine_u8(div255(vaddq_u16(vmull_u8(vget_low_u8(a), al), k)),
                       div255(vaddq_u16(vmull_u8(vget_high_u8(a), al), k)));
}
#else
#define FOLD_SIMD 0
#endif

/* Folds mask pixels [x0, x1) of row y into the layer (both planes) and
 * clears them in the mask; sixteen at a time with Advanced SIMD (the same
 * arithmetic as the scalar loop). */
static void fold_span(tm_layer_t *L, uint8_t *mask, int y, int x0, int x1)
{
    size_t o = (size_t)y * (size_t)L->side;
    uint8_t *m = mask + o, *ink = L->ink + o, *on = L->onion + o;
#if FOLD_SIMD
    /* the last sixteen end at x1, over pixels already folded if need be:
     * their mask is zero by then, and folding zero changes nothing */
    if (x1 - x0 >= 16) {
        for (int x = x0, last = x1 - 16;; x = x + 16 < last ? x + 16 : last) {
            uint8x16_t a = vld1q_u8(m + x);
            if (vmaxvq_u8(a)) {
                vst1q_u8(ink + x, over16(vld1q_u8(ink + x), a));
                vst1q_u8(on + x, over16(vld1q_u8(on + x), onion16(a)));
                vst1q_u8(m + x, vdupq_n_u8(0));
            }
            if (x == last) return;
        }
    }
#endif
    for (int x = x0; x < x1; x++) {
        if (x + 8 <= x1) {
            uint64_t w;
            memcpy(&w, m + x, 8);
            if (!w) { x += 7; continue; }
        }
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

/* Folds mask over r; with tiles, only inside tiles that are on (the mask
 * is cleared over all of r). */
static void fold(tm_layer_t *L, uint8_t *mask, tm_rect_t r, const uint8_t *tiles)
{
    int tw = tiles_across(L->side);
    for (int y = r.y; y < r.y + r.h; y++) {
        if (!tiles) { fold_span(L, mask, y, r.x, r.x + r.w); continue; }
        const uint8_t *trow = tiles + (size_t)(y >> TILE_SHIFT) * (size_t)tw;
        for (int x = r.x; x < r.x + r.w;) {
            int end = ((x >> TILE_SHIFT) + 1) << TILE_SHIFT;
            if (end > r.x + r.w) end = r.x + r.w;
            if (trow[x >> TILE_SHIFT]) fold_span(L, mask, y, x, end);
            else memset(mask + (size_t)y * (size_t)L->side + x, 0, (size_t)(end - x));
            x = end;
        }
    }
}

/* Turns on the tiles r meets (canvas pixels, clipped). */
static void tiles_mark(tm_app_t *app, tm_rect_t r)
{
    int side = canvas_side(app), tw = tiles_across(side);
    r = tm_rect_intersect(r, (tm_rect_t){ 0, 0, side, side });
    if (tm_rect_empty(r)) return;
    for (int ty = r.y >> TILE_SHIFT; ty <= (r.y + r.h - 1) >> TILE_SHIFT; ty++)
        memset(app->px.tiles + (size_t)ty * (size_t)tw + (r.x >> TILE_SHIFT), 1,
               (size_t)(((r.x + r.w - 1) >> TILE_SHIFT) - (r.x >> TILE_SHIFT) + 1));
}

/* Turns on the tiles a stroke's capsules meet (each capsule's box as
 * render.c draws it, a pixel wider); a stroke no longer in the document:
 * its whole rectangle. */
static void tiles_mark_stroke(tm_app_t *app, const tm_stroke_t *s, tm_rect_t rect)
{
    if (!s) { tiles_mark(app, rect); return; }
    const tm_sample_t *p = tm_doc_stroke_samples(&app->doc, s);
    tm_xform_t xf = app->layout.to_cache;
    for (uint32_t i = 0; i < s->n_samples; i++) {
        uint32_t j = i + 1 < s->n_samples ? i + 1 : i;
        float ax = xf.ox + p[i].x * xf.scale, ay = xf.oy + p[i].y * xf.scale;
        float bx = xf.ox + p[j].x * xf.scale, by = xf.oy + p[j].y * xf.scale;
        float ra = tm_doc_ink_width(s->width, p[i].p), rb = tm_doc_ink_width(s->width, p[j].p);
        float rm = 0.5f * xf.scale * (ra > rb ? ra : rb) + 2.0f;
        int x0 = (int)floorf((ax < bx ? ax : bx) - rm), x1 = (int)ceilf((ax > bx ? ax : bx) + rm);
        int y0 = (int)floorf((ay < by ? ay : by) - rm), y1 = (int)ceilf((ay > by ? ay : by) + rm);
        tiles_mark(app, (tm_rect_t){ x0, y0, x1 - x0 + 1, y1 - y0 + 1 });
    }
}

static tm_rect_t stroke_rect(const tm_app_t *app, const tm_stroke_t *s)
{
    if (!s) return (tm_rect_t){ 0, 0, 0, 0 };
    tm_rect_t all = { 0, 0, canvas_side(app), canvas_side(app) };
    return tm_rect_intersect(tm_render_doc_rect(s->bbox, app->layout.to_cache, 2), all);
}

/* Draws stroke i of the layer's list into it, clipped (and with tiles,
 * only inside the tiles that are on); its sample count. */
static uint32_t draw_stroke(tm_app_t *app, tm_layer_t *L, uint32_t i, tm_rect_t clip, const uint8_t *tiles)
{
    const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, L->ids[i]);
    if (!s || tm_rect_empty(tm_rect_intersect(L->rects[i], clip))) return 1;
    int tw = tiles_across(L->side);
    tm_tiles_t t = { tiles, TILE_SHIFT, tw, tw };
    tm_rect_t r = tm_render_stroke_mask_tiles(app->px.cache_mask, L->side, tm_doc_stroke_samples(&app->doc, s),
                                              s->n_samples, s->width, app->layout.to_cache, clip,
                                              tiles ? &t : NULL);
    fold(L, app->px.cache_mask, r, tiles);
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
 * tiles the strokes that went or came pass through, turned on in
 * app->px.tiles.  Everywhere else the
 * strokes over each pixel are the same ones in the same order, as long as
 * the strokes both lists hold kept their order; when they did not, the
 * whole canvas.  app->px.diff_* is scratch indexed by stroke slot, left
 * cleared. */
static void list_diff(tm_app_t *app, const tm_layer_t *L, const tm_frame_t *f)
{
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
            tiles_mark_stroke(app, tm_doc_stroke_c(&app->doc, L->ids[i]), L->rects[i]);
        }
    }
    for (uint32_t j = 0; j < f->n; j++) {
        uint32_t k = (f->strokes[j] & 0xffffu) % TM_MAX_STROKES;
        if (ids[k] != f->strokes[j] || !(pos[k] & 0x80000000u)) {
            const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, f->strokes[j]);
            tiles_mark_stroke(app, s, stroke_rect(app, s));
        }
        ids[k] = 0;
        pos[k] = 0;
    }
    if (!ordered) tiles_mark(app, (tm_rect_t){ 0, 0, L->side, L->side });
}

/* Clears the layer in the tiles that are on and draws there again every
 * stroke that meets them, in order; the tiles are left off. */
static void redraw_tiles(tm_app_t *app, tm_layer_t *L)
{
    int side = L->side, tw = tiles_across(side);
    uint8_t *on = app->px.tiles;
    tm_rect_t bb = { 0, 0, 0, 0 };   /* the tiles that are on, together */
    for (int ty = 0; ty < tw; ty++)
        for (int tx = 0; tx < tw; tx++) {
            if (!on[ty * tw + tx]) continue;
            tm_rect_t t = tm_rect_intersect((tm_rect_t){ tx << TILE_SHIFT, ty << TILE_SHIFT, 1 << TILE_SHIFT, 1 << TILE_SHIFT },
                                            (tm_rect_t){ 0, 0, side, side });
            bb = tm_rect_union(bb, t);
            for (int y = t.y; y < t.y + t.h; y++) {
                memset(L->ink + (size_t)y * (size_t)side + t.x, 0, (size_t)t.w);
                memset(L->onion + (size_t)y * (size_t)side + t.x, 0, (size_t)t.w);
            }
        }
    if (!tm_rect_empty(bb))
        for (uint32_t i = 0; i < L->n; i++) draw_stroke(app, L, i, bb, on);
    memset(on, 0, (size_t)tw * (size_t)tw);
}

/* Copies the tiles that are on between the layer and app->px.under_px
 * (save 1: into it), in tile order; turns them off. */
static void under_copy(tm_app_t *app, tm_layer_t *L, const uint8_t *on, int save)
{
    int side = L->side, tw = tiles_across(side);
    uint8_t *buf = app->px.under_px;
    for (int ty = 0; ty < tw; ty++)
        for (int tx = 0; tx < tw; tx++) {
            if (!on[ty * tw + tx]) continue;
            tm_rect_t t = tm_rect_intersect((tm_rect_t){ tx << TILE_SHIFT, ty << TILE_SHIFT, 1 << TILE_SHIFT, 1 << TILE_SHIFT },
                                            (tm_rect_t){ 0, 0, side, side });
            for (int y = t.y; y < t.y + t.h; y++) {
                size_t o = (size_t)y * (size_t)side + (size_t)t.x;
                if (save) {
                    memcpy(buf, L->ink + o, (size_t)t.w);
                    memcpy(buf + 16, L->onion + o, (size_t)t.w);
                } else {
                    memcpy(L->ink + o, buf, (size_t)t.w);
                    memcpy(L->onion + o, buf + 16, (size_t)t.w);
                }
                buf += 32;
            }
            buf += (size_t)(16 - t.h) * 32;
        }
    memset(app->px.tiles, 0, (size_t)tw * (size_t)tw);
}

/* Before stroke index of L (the one appended, not folded yet) is folded:
 * keeps the tiles it will be folded into as they are. */
static void under_save(tm_app_t *app, tm_layer_t *L, uint32_t index)
{
    int tw = tiles_across(L->side);
    tiles_mark_stroke(app, tm_doc_stroke_c(&app->doc, L->ids[index]), L->rects[index]);
    memcpy(app->px.under_on, app->px.tiles, (size_t)tw * (size_t)tw);
    under_copy(app, L, app->px.under_on, 1);
    app->px.under_frame = L->id;
    app->px.under_version = L->version;
    app->px.under_stroke = L->ids[index];
    app->px.under_side = L->side;
}

/* 1 when f is L's list without its last stroke, the one under_save kept
 * the tiles under (and nothing else changed since): those tiles put back. */
static int under_restore(tm_app_t *app, tm_layer_t *L, const tm_frame_t *f)
{
    if (app->px.under_frame != L->id || app->px.under_version != L->version || app->px.under_side != L->side ||
        L->n != (uint32_t)f->n + 1 || L->ids[f->n] != app->px.under_stroke ||
        memcmp(L->ids, f->strokes, sizeof L->ids[0] * f->n))
        return 0;
    under_copy(app, L, app->px.under_on, 0);
    app->px.under_frame = 0;
    return 1;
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
        if (app_store_load(app, L, id, f->version, side)) {
            L->built = L->n;
        } else {
            memset(L->ink, 0, (size_t)side * (size_t)side);
            memset(L->onion, 0, (size_t)side * (size_t)side);
        }
    } else if (L->version != f->version) {
        uint32_t k = 0;
        while (k < L->n && k < f->n && L->ids[k] == f->strokes[k]) k++;
        if (k == L->n) {
            /* strokes appended: they go on top (one alone: what it covers
             * kept for its undo) */
            take_list(app, L, f, k);
            L->built = k;
            if (f->n == k + 1) under_save(app, L, k);
        } else if (under_restore(app, L, f)) {
            take_list(app, L, f, 0);
            L->built = L->n;
        } else {
            list_diff(app, L, f);
            take_list(app, L, f, 0);
            L->built = L->n;
            redraw_tiles(app, L);
        }
    }
    tm_rect_t all = { 0, 0, side, side };
    while (L->built < L->n && *budget > 0) *budget -= (long)draw_stroke(app, L, L->built++, all, NULL);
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

/* The pool's layer of frame id, or NULL. */
static tm_layer_t *layer_find(tm_app_t *app, tm_frame_id_t id)
{
    for (int i = 0; i < TM_CANVAS_LAYERS; i++)
        if (app->px.layers[i].id == id) return &app->px.layers[i];
    return NULL;
}

/* Keeps one frame in the store whose stored copy is missing or stale,
 * nearest the current frame first: copied from its layer when the pool
 * holds it complete, else its layer drawn (within budget) in a pool slot
 * that is given back once kept.  Not while the pen is down (the current
 * frame changes stroke by stroke). */
static void store_work(tm_app_t *app, long *budget)
{
    tm_doc_t *d = &app->doc;
    int side = canvas_side(app), n = (int)d->n_frames;
    if (app->pen.down || side <= 0) return;
    for (int k = 0; k < 2 * n; k++) {
        int index = (int)d->cur + (k & 1 ? -(k + 1) / 2 : k / 2);
        if (index < 0 || index >= n) continue;
        tm_frame_t *f = tm_doc_frame_at(d, (uint32_t)index);
        tm_frame_id_t id = d->order[index];
        if (app_store_fresh(app, id, f->version, side)) continue;
        if (app->px.store_full && !app_store_has(app, id)) continue;
        tm_layer_t *L = layer_find(app, id);
        if (!L || L->side != side || L->version != f->version || L->built < L->n) {
            L = layer_slot(app, id);
            if (!layer_sync(app, L, f, id, budget)) return;
        }
        app_store_put(app, L);
        if (index + 2 < (int)d->cur || index > (int)d->cur + 2)
            L->used = 0;   /* wanted by nothing on screen: goes first */
        return;
    }
}

long app_strokes_cost(const tm_app_t *app, const tm_stroke_id_t *ids, uint32_t from, uint32_t n)
{
    long cost = 0;
    for (uint32_t i = from; i < n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(&app->doc, ids[i]);
        cost += s ? (long)s->n_samples + 1 : 1;
    }
    return cost;
}

/* 1 when the layer of frame index is complete and up to date. */
static int layer_ready(tm_app_t *app, uint32_t index)
{
    const tm_frame_t *f = tm_doc_frame_at_c(&app->doc, index);
    const tm_layer_t *L = layer_find(app, app->doc.order[index]);
    return L && L->side == canvas_side(app) && L->version == f->version && L->built == L->n;
}

/* The layers the next step will want, drawn a slice at a time: the next
 * frame while playing, else the current frame's neighbours two deep; with
 * what the slice has left, a thumbnail of the strip drawn ahead, then one
 * frame kept in the store.  A thumbnail shown out of date goes first. */
void app_layers_prepare(tm_app_t *app)
{
    tm_doc_t *d = &app->doc;
    uint32_t n = d->n_frames, want[4];
    int k = 0;
    if (app->kiosk.attract) return;
    if (app->play.playing) want[k++] = (d->cur + 1) % n;
    else {
        if (d->cur + 1 < n) want[k++] = d->cur + 1;
        if (d->cur > 0) want[k++] = d->cur - 1;
        if (d->cur + 2 < n) want[k++] = d->cur + 2;
        if (d->cur > 1) want[k++] = d->cur - 2;
    }
    long budget = TM_LAYER_SLICE_SAMPLES;
    if (n < 2) k = 0;
    if (app->px.onion_late) {
        /* an onion skin left out of the canvas shown: its layer first
         * (the next frame's, then the previous one's), and the canvas
         * composed again once every one left out is ready */
        budget = TM_ONION_LATE_SAMPLES;
        for (int i = 0; i < 2 && budget > 0; i++) {
            unsigned bit = i == 0 ? 2u : 1u;
            if (!(app->px.onion_late & bit)) continue;
            uint32_t index = i == 0 ? d->cur + 1 : d->cur - 1;
            if (index >= n) { app->px.onion_late &= ~bit; continue; }
            tm_layer_t *L = layer_slot(app, d->order[index]);
            layer_sync(app, L, tm_doc_frame_at(d, index), d->order[index], &budget);
        }
        int ready = 1;
        if ((app->px.onion_late & 1u) && !layer_ready(app, d->cur - 1)) ready = 0;
        if ((app->px.onion_late & 2u) && !layer_ready(app, d->cur + 1)) ready = 0;
        if (ready) {
            app->px.onion_late = 0;
            app_canvas_invalidate(app);
        }
        if (budget <= 0) return;
    }
    if (app->px.thumb_late) app_strip_prepare(app, &budget);   /* shown out of date: first */
    for (int i = 0; i < k && budget > 0; i++) {
        tm_frame_t *f = tm_doc_frame_at(d, want[i]);
        tm_frame_id_t id = d->order[want[i]];
        tm_layer_t *L = layer_slot(app, id);
        layer_sync(app, L, f, id, &budget);
    }
    if (budget > 0 && !app->pen.down && !app->play.playing) app_strip_prepare(app, &budget);
    if (budget > 0) store_work(app, &budget);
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

#if defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
/* tm_render_blend on eight pixels held as 16-bit channels: per channel
 * (s·a + d·(255 − a) + 128), then (v + (v >> 8)) >> 8, which is what
 * the packed form computes field by field (and d itself where a is 0). */
static inline uint16x8_t blend8(uint16x8_t d, uint16x8_t a, uint16x8_t ia, uint16_t s)
{
    uint16x8_t v = vaddq_u16(vmlaq_n_u16(vmulq_u16(d, ia), a, s), vdupq_n_u16(128));
    return vshrq_n_u16(vsraq_n_u16(v, v, 8), 8);
}

static inline void layer8(uint16x8_t *c, uint8x8_t a8, uint32_t col)
{
    uint16x8_t a = vmovl_u8(a8), ia = vsubq_u16(vdupq_n_u16(255), a);
    c[0] = blend8(c[0], a, ia, (uint16_t)(col & 0xff));
    c[1] = blend8(c[1], a, ia, (uint16_t)(col >> 8 & 0xff));
    c[2] = blend8(c[2], a, ia, (uint16_t)(col >> 16 & 0xff));
}

/* Eight canvas pixels from the four planes, as the scalar loop below
 * composes them. */
static inline void compose8(uint32_t *row, const uint8_t *a, const uint8_t *b, const uint8_t *s, const uint8_t *k)
{
    uint16x8_t c[3] = { vdupq_n_u16(COL_PAPER & 0xff), vdupq_n_u16(COL_PAPER >> 8 & 0xff),
                        vdupq_n_u16(COL_PAPER >> 16 & 0xff) };
    layer8(c, vld1_u8(a), COL_ONION_PREV);
    layer8(c, vld1_u8(b), COL_ONION_NEXT);
    layer8(c, vld1_u8(s), COL_HINT);
    layer8(c, vld1_u8(k), COL_INK);
    uint8x8x4_t px = { { vmovn_u16(c[0]), vmovn_u16(c[1]), vmovn_u16(c[2]), vdup_n_u8(0) } };
    vst4_u8((uint8_t *)row, px);
}
#define COMPOSE_SIMD 1
#else
#define COMPOSE_SIMD 0
#endif

/* The onion plane of neighbour index (bit: its bit in px.onion_late) for
 * a composition of the whole canvas (whole 1) or of a part of it.  Its
 * layer is used when it is complete or made so without drawing strokes
 * (the store, a part redrawn), or when drawing the rest fits in what the
 * render may still draw (px.now_budget); otherwise the neighbour is left
 * out and marked late, and the idle frames draw it (app_layers_prepare),
 * then compose the canvas again.  A part of the canvas shows what the
 * whole canvas shown shows, so the picture stays one picture: it leaves
 * out a neighbour left out there, and draws one shown there whatever that
 * costs (its layer gone from the pool and the store meanwhile). */
static const uint8_t *onion_plane(tm_app_t *app, uint32_t index, unsigned bit, int whole)
{
    if (!whole) {
        if (app->px.onion_late & bit) return NULL;
        return app_layer_get(app, index)->onion;
    }
    tm_frame_t *f = tm_doc_frame_at(&app->doc, index);
    tm_frame_id_t id = app->doc.order[index];
    int side = canvas_side(app);
    const tm_layer_t *K = layer_find(app, id);
    if (!(K && K->side == side) && !app_store_fresh(app, id, f->version, side)) {
        /* drawn from the start: no slot is taken (and cleared) for it
         * unless it is drawn now */
        if (app_strokes_cost(app, f->strokes, 0, f->n) > app->px.now_budget) {
            app->px.onion_late |= bit;
            return NULL;
        }
    }
    tm_layer_t *L = layer_slot(app, id);
    long none = 0;
    if (layer_sync(app, L, f, id, &none)) return L->onion;
    if (app_strokes_cost(app, L->ids, L->built, L->n) <= app->px.now_budget) {
        layer_sync(app, L, f, id, &app->px.now_budget);
        return L->onion;
    }
    app->px.onion_late |= bit;
    return NULL;
}

/* The canvas pixels r when the ink is the only layer shown (playback,
 * onion skins off or not ready, no shadow): each pixel the colour of its
 * coverage over paper, from a table of the 256 the blend gives. */
static void ink_only(tm_app_t *app, tm_image_t *img, tm_rect_t r, const uint8_t *ik)
{
    const uint32_t *tab = app->px.ink_paper;
    int side = canvas_side(app);
    for (int y = r.y; y < r.y + r.h; y++) {
        const uint8_t *k = ik + (size_t)y * (size_t)side;
        uint32_t *row = img->px + (size_t)y * img->stride;
        int x = r.x;
        for (; x + 16 <= r.x + r.w; x += 16) {
            uint64_t w0, w1;
            memcpy(&w0, k + x, 8);
            memcpy(&w1, k + x + 8, 8);
            if (!(w0 | w1)) {
                for (int i = 0; i < 16; i++) row[x + i] = COL_PAPER;
                continue;
            }
            for (int i = 0; i < 16; i++) row[x + i] = tab[k[x + i]];
        }
        for (; x < r.x + r.w; x++) row[x] = tab[k[x]];
    }
}

void app_canvas_layers(tm_app_t *app, tm_image_t *img, tm_rect_t r, int with_ink)
{
    static const uint8_t zero[TM_MAX_SCREEN_H];
    tm_doc_t *d = &app->doc;
    const uint8_t *op = NULL, *on = NULL, *sh = NULL, *ik = NULL;
    int onion = app->pen.onion && !app->play.playing;
    int side = canvas_side(app);
    int whole = r.x == 0 && r.y == 0 && r.w >= side && r.h >= side;
    if (whole) app->px.onion_late = 0;
    /* the current frame's ink first: it is drawn whatever it costs */
    if (with_ink) ik = app_layer_get(app, d->cur)->ink;
    if (onion && d->cur > 0) op = onion_plane(app, d->cur - 1, 1u, whole);
    if (onion && d->cur + 1 < d->n_frames) on = onion_plane(app, d->cur + 1, 2u, whole);
    if (app->hint.show && app->hint.have && !app->play.playing) sh = shadow_get(app);
    if (ik && !op && !on && !sh) {
        ink_only(app, img, r, ik);
        return;
    }
    for (int y = r.y; y < r.y + r.h; y++) {
        size_t o = (size_t)y * (size_t)side;
        const uint8_t *a = op ? op + o : zero, *b = on ? on + o : zero;
        const uint8_t *s = sh ? sh + o : zero, *k = ik ? ik + o : zero;
        uint32_t *row = img->px + (size_t)y * img->stride;
        int x = r.x;
        while (x < r.x + r.w) {
#if COMPOSE_SIMD
            /* sixteen pixels no layer covers at a time */
            if (x + 16 <= r.x + r.w) {
                uint8x16_t any = vorrq_u8(vorrq_u8(vld1q_u8(a + x), vld1q_u8(b + x)),
                                          vorrq_u8(vld1q_u8(s + x), vld1q_u8(k + x)));
                if (!vmaxvq_u8(any)) {
                    uint32x4_t paper = vdupq_n_u32(COL_PAPER);
                    vst1q_u32(row + x, paper); vst1q_u32(row + x + 4, paper);
                    vst1q_u32(row + x + 8, paper); vst1q_u32(row + x + 12, paper);
                    x += 16;
                    continue;
                }
            }
#endif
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
#if COMPOSE_SIMD
                compose8(row + x, a + x, b + x, s + x, k + x);
                x += 8;
                continue;
#endif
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
