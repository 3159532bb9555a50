/* doc.c — the document model: the stroke pool and its two arenas
 * (samples, Bézier control points) compacted in place when they fill,
 * frames and the animation's frame order, drawing a stroke with the pen,
 * and the consistency check.  See doc.h for the contract; the undo log is
 * undo.c, the eraser eraser.c (doc_internal.h is what they share).
 * Nothing here allocates.  Depends on bezier.c (curve fitting) and libm. */
#include "doc_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bezier.h"

const char *tm_doc_status_text(tm_doc_status_t s)
{
    switch (s) {
    case TM_DOC_OK: return "";
    case TM_DOC_FULL_STROKES: return "This drawing is full: it has as many strokes as it can hold. Delete a frame or erase to go on.";
    case TM_DOC_FULL_SAMPLES: return "This drawing is full: the pen strokes use all the memory they have. Delete a frame or erase to go on.";
    case TM_DOC_FULL_CURVES: return "This drawing is full: the stroke curves use all the memory they have. Delete a frame or erase to go on.";
    case TM_DOC_FULL_FRAME: return "This frame is full: it has as many strokes as a frame can hold. Erase some, or draw on a new frame.";
    case TM_DOC_FULL_FRAMES: return "This animation is full: it has as many frames as it can hold.";
    case TM_DOC_NOTHING: return "Nothing to do.";
    case TM_DOC_BAD_ARG: return "That cannot be done here.";
    }
    return "";
}

float tm_doc_ink_width(float width, float p)
{
    if (p < 0) p = 0;
    if (p > 1) p = 1;
    /* A slight curve: light touches stay thin, as with a real pen. */
    float k = sqrtf(p);
    float min = TM_INK_MIN_WIDTH < width ? TM_INK_MIN_WIDTH : width;
    return min + (width - min) * k;
}

/* ---- stroke pool and arenas -------------------------------------------- */
tm_stroke_t *tm_doc_stroke(tm_doc_t *doc, tm_stroke_id_t id)
{
    uint32_t slot = ID_SLOT(id);
    if (slot >= TM_MAX_STROKES || id == 0) return NULL;
    tm_stroke_t *s = &doc->strokes[slot];
    return s->gen == ID_GEN(id) && s->gen != 0 ? s : NULL;
}

const tm_stroke_t *tm_doc_stroke_c(const tm_doc_t *doc, tm_stroke_id_t id)
{
    return tm_doc_stroke((tm_doc_t *)doc, id);
}

static void arena_link_tail(tm_doc_t *doc, uint16_t slot)
{
    tm_stroke_t *s = &doc->strokes[slot];
    s->prev = doc->arena_tail;
    s->next = 0;
    if (doc->arena_tail) doc->strokes[doc->arena_tail - 1].next = (uint16_t)(slot + 1);
    else doc->arena_head = (uint16_t)(slot + 1);
    doc->arena_tail = (uint16_t)(slot + 1);
}

static void arena_unlink(tm_doc_t *doc, uint16_t slot)
{
    tm_stroke_t *s = &doc->strokes[slot];
    if (s->prev) doc->strokes[s->prev - 1].next = s->next;
    else doc->arena_head = s->next;
    if (s->next) doc->strokes[s->next - 1].prev = s->prev;
    else doc->arena_tail = s->prev;
    s->prev = s->next = 0;
}

/* Moves every live stroke's samples and curve points down over the holes
 * left by freed strokes, in arena order, so the free space is at the end.
 * The stroke being drawn is the arena's last run and moves with it. */
static void arena_compact(tm_doc_t *doc)
{
    uint32_t so = 0, co = 0;
    for (uint16_t s1 = doc->arena_head; s1; s1 = doc->strokes[s1 - 1].next) {
        tm_stroke_t *s = &doc->strokes[s1 - 1];
        if (s->sample_off != so)
            memmove(doc->samples + so, doc->samples + s->sample_off,
                    s->n_samples * sizeof *doc->samples);
        s->sample_off = so;
        so += s->n_samples;
        if (s->curve_off != co)
            memmove(doc->curve + co, doc->curve + s->curve_off,
                    s->n_curve * sizeof *doc->curve);
        s->curve_off = co;
        co += s->n_curve;
    }
    if (doc->drawing) {
        if (doc->draw_off != so)
            memmove(doc->samples + so, doc->samples + doc->draw_off,
                    doc->draw_n * sizeof *doc->samples);
        doc->draw_off = so;
        so += doc->draw_n;
    }
    doc->samples_used = so;
    doc->curve_used = co;
}

/* Room for n more samples at the arena's end (compacting if that helps). */
static int samples_reserve(tm_doc_t *doc, uint32_t n)
{
    if (doc->samples_used + n <= TM_MAX_SAMPLES) return 1;
    arena_compact(doc);
    return doc->samples_used + n <= TM_MAX_SAMPLES;
}

static int curve_reserve(tm_doc_t *doc, uint32_t n)
{
    if (doc->curve_used + n <= TM_MAX_CURVE_POINTS) return 1;
    arena_compact(doc);
    return doc->curve_used + n <= TM_MAX_CURVE_POINTS;
}

void doc_stroke_free(tm_doc_t *doc, uint16_t slot)
{
    tm_stroke_t *s = &doc->strokes[slot];
    doc->samples_live -= s->n_samples;
    doc->curve_live -= s->n_curve;
    arena_unlink(doc, slot);
    s->gen = next_gen(s->gen);
    s->refs = 0;
    s->n_samples = s->n_curve = 0;
    doc->stroke_free[doc->n_stroke_free++] = slot;
}

void doc_stroke_ref(tm_doc_t *doc, tm_stroke_id_t id)
{
    tm_stroke_t *s = tm_doc_stroke(doc, id);
    if (s) s->refs++;
}

void doc_stroke_unref(tm_doc_t *doc, tm_stroke_id_t id)
{
    tm_stroke_t *s = tm_doc_stroke(doc, id);
    if (!s || s->refs == 0) return;
    if (--s->refs == 0) doc_stroke_free(doc, (uint16_t)ID_SLOT(id));
}

static void bbox_of(const tm_sample_t *p, uint32_t n, float width, float *bb)
{
    bb[0] = bb[1] = INFINITY;
    bb[2] = bb[3] = -INFINITY;
    for (uint32_t i = 0; i < n; i++) {
        if (p[i].x < bb[0]) bb[0] = p[i].x;
        if (p[i].y < bb[1]) bb[1] = p[i].y;
        if (p[i].x > bb[2]) bb[2] = p[i].x;
        if (p[i].y > bb[3]) bb[3] = p[i].y;
    }
    float h = width * 0.5f + 1.0f;
    bb[0] -= h; bb[1] -= h; bb[2] += h; bb[3] += h;
}

/* Keeps v in [lo, hi]; NaN becomes lo.  Returns 1 when v changed. */
static int clamp_coord(float *v, float lo, float hi)
{
    if (*v >= lo && *v <= hi) return 0;
    *v = *v > hi ? hi : lo;
    return 1;
}

int tm_doc_bound_point(float *x, float *y)
{
    const float lo = -TM_DOC_COORD_MARGIN, hi = TM_DOC_SIZE + TM_DOC_COORD_MARGIN;
    int changed = clamp_coord(x, lo, hi);
    return clamp_coord(y, lo, hi) | changed;
}

/* Bounds a finished stroke's data by construction: samples and control
 * points onto the page plus TM_DOC_COORD_MARGIN, pressure onto [0, 1].
 * bbox, when given, comes from tm_doc_stroke_commit's caller: the samples'
 * exact extent, with pressures in [0, 1] (the deformation of a frame
 * writes every stroke that way, its pressures copied from strokes already
 * bounded).  Inside the bounds no sample can move, so only the control
 * points are looked at.  Returns 1 when a sample was clamped (the caller's
 * bbox is then stale). */
static int bound_stroke(tm_sample_t *p, uint32_t n, tm_vec2_t *c, uint32_t nc, const float *bbox)
{
    const float lo = -TM_DOC_COORD_MARGIN, hi = TM_DOC_SIZE + TM_DOC_COORD_MARGIN;
    int changed = 0;
    if (!(bbox && bbox[0] >= lo && bbox[1] >= lo && bbox[2] <= hi && bbox[3] <= hi)) {
        for (uint32_t i = 0; i < n; i++) {
            changed |= tm_doc_bound_point(&p[i].x, &p[i].y);
            float q = p[i].p;
            p[i].p = q >= 0.0f ? (q <= 1.0f ? q : 1.0f) : 0.0f;   /* NaN becomes 0 */
        }
    }
    for (uint32_t i = 0; i < nc; i++) tm_doc_bound_point(&c[i].x, &c[i].y);
    return changed;
}

/* Worst case of a fit: 3 points per sample pair, plus one. */
static uint32_t fit_need(uint32_t n) { return 3 * (n > 1 ? n - 1 : 1) + 1; }

/* Makes sure of a free stroke slot and of need control points at the curve
 * arena's end, giving up the oldest undo steps if it must.  On failure the
 * pending run is released (doc->drawing cleared, its samples given back). */
static tm_doc_status_t pending_reserve(tm_doc_t *doc, uint32_t need)
{
    tm_doc_status_t st = TM_DOC_OK;
    while (doc->n_stroke_free == 0 && st == TM_DOC_OK)
        if (!doc_undo_drop_oldest(doc)) st = TM_DOC_FULL_STROKES;
    while (st == TM_DOC_OK && !curve_reserve(doc, need))
        if (!doc_undo_drop_oldest(doc)) st = TM_DOC_FULL_CURVES;
    if (st != TM_DOC_OK) {
        doc->drawing = 0;
        doc->samples_used = doc->draw_off;
        return doc->last_full = st;
    }
    return TM_DOC_OK;
}

/* The pending run becomes a stroke; room was made by pending_reserve.
 * in_place: its n_curve control points are already at the curve arena's end.
 * bbox: the samples' exact extent, or NULL to compute it. */
static tm_stroke_id_t pending_commit(tm_doc_t *doc, const tm_vec2_t *curve,
                                     uint32_t n_curve, int in_place,
                                     const float *bbox, float width)
{
    uint32_t n = doc->draw_n;
    doc->drawing = 0;
    if (!(width > 0.0f)) width = TM_INK_MIN_WIDTH;
    if (width > TM_DOC_MAX_WIDTH) width = TM_DOC_MAX_WIDTH;
    uint16_t slot = doc->stroke_free[--doc->n_stroke_free];
    tm_stroke_t *s = &doc->strokes[slot];
    uint16_t gen = s->gen ? s->gen : 1;
    memset(s, 0, sizeof *s);
    s->gen = gen;
    s->bone = TM_STROKE_RIG_AUTO;
    s->sample_off = doc->draw_off;
    s->n_samples = n;
    s->width = width;
    s->curve_off = doc->curve_used;
    if (in_place) {
        s->n_curve = n_curve;
    } else if (curve) {
        memcpy(doc->curve + s->curve_off, curve, n_curve * sizeof *curve);
        s->n_curve = n_curve;
    } else {
        int k = tm_bezier_fit(doc->samples + s->sample_off, n, TM_BEZIER_TOLERANCE,
                              doc->curve + s->curve_off, fit_need(n), doc->fit_u);
        s->n_curve = k > 0 ? (uint32_t)k : 0;
    }
    if (bound_stroke(doc->samples + s->sample_off, n, doc->curve + s->curve_off, s->n_curve, bbox))
        bbox = NULL;
    doc->curve_used += s->n_curve;
    doc->curve_live += s->n_curve;
    doc->samples_live += n;
    if (bbox) {
        float h = width * 0.5f + 1.0f;
        s->bbox[0] = bbox[0] - h;
        s->bbox[1] = bbox[1] - h;
        s->bbox[2] = bbox[2] + h;
        s->bbox[3] = bbox[3] + h;
    } else {
        bbox_of(doc->samples + s->sample_off, n, width, s->bbox);
    }
    arena_link_tail(doc, slot);
    return MAKE_ID(s->gen, slot);
}

/* Opens a pending run of n samples at the end of the arena (the oldest
 * undo steps give way when it is full); its samples are the caller's to
 * write. */
static tm_doc_status_t run_begin(tm_doc_t *doc, uint32_t n)
{
    if (doc->drawing) return TM_DOC_BAD_ARG;
    while (!samples_reserve(doc, n))
        if (!doc_undo_drop_oldest(doc)) return doc->last_full = TM_DOC_FULL_SAMPLES;
    doc->draw_off = doc->samples_used;
    doc->draw_n = n;
    doc->samples_used += n;
    doc->drawing = 1;
    return TM_DOC_OK;
}

/* Turns the pending run — the samples at the arena's end described by
 * draw_off/draw_n with doc->drawing set, so that a compaction moves them —
 * into a stroke, fitting its curves (or copying the given chain).  On a full
 * pool the oldest undo steps are given up first.  Whatever the outcome the
 * run is not pending afterwards; on failure its samples are released. */
static tm_doc_status_t stroke_finish(tm_doc_t *doc, const tm_vec2_t *curve,
                                     uint32_t n_curve, float width, tm_stroke_id_t *out)
{
    *out = 0;
    tm_doc_status_t st = pending_reserve(doc, curve ? n_curve : fit_need(doc->draw_n));
    if (st != TM_DOC_OK) return st;
    *out = pending_commit(doc, curve, n_curve, 0, NULL, width);
    return TM_DOC_OK;
}

tm_doc_status_t tm_doc_stroke_create(tm_doc_t *doc, const tm_sample_t *p, uint32_t n,
                                     const tm_vec2_t *curve, uint32_t n_curve,
                                     float width, tm_stroke_id_t *out)
{
    *out = 0;
    if (n == 0 || n > TM_MAX_STROKE_SAMPLES || (curve && n_curve < 4))
        return TM_DOC_BAD_ARG;
    tm_doc_status_t st = run_begin(doc, n);
    if (st != TM_DOC_OK) return st;
    memcpy(doc->samples + doc->draw_off, p, n * sizeof *p);
    return stroke_finish(doc, curve, n_curve, width, out);
}

tm_doc_status_t tm_doc_stroke_reserve(tm_doc_t *doc, uint32_t n, uint32_t n_curve,
                                      tm_sample_t **samples, tm_vec2_t **curve)
{
    if (samples) *samples = NULL;
    if (curve) *curve = NULL;
    if (!samples || n == 0 || n > TM_MAX_STROKE_SAMPLES ||
        (n_curve && (n_curve < 4 || !curve)))
        return TM_DOC_BAD_ARG;
    /* A pending run, as in tm_doc_stroke_create, so that making room for
     * the curve (a compaction) moves the samples with the rest. */
    tm_doc_status_t st = run_begin(doc, n);
    if (st != TM_DOC_OK) return st;
    st = pending_reserve(doc, n_curve ? n_curve : fit_need(n));
    if (st != TM_DOC_OK) return st;
    doc->reserved = 1;
    doc->reserved_curve = n_curve;
    *samples = doc->samples + doc->draw_off;
    if (curve && n_curve) *curve = doc->curve + doc->curve_used;
    return TM_DOC_OK;
}

tm_doc_status_t tm_doc_stroke_commit(tm_doc_t *doc, const float bbox[4], float width,
                                     tm_stroke_id_t *out)
{
    *out = 0;
    if (!doc->reserved || !doc->drawing) return TM_DOC_BAD_ARG;
    doc->reserved = 0;
    uint32_t nc = doc->reserved_curve;
    *out = pending_commit(doc, NULL, nc, nc > 0, bbox, width);
    return TM_DOC_OK;
}

void tm_doc_stroke_cancel(tm_doc_t *doc)
{
    if (!doc->reserved || !doc->drawing) return;
    doc->reserved = 0;
    doc->drawing = 0;
    doc->samples_used = doc->draw_off;
}

/* ---- frames -------------------------------------------------------------- */
tm_frame_t *doc_frame_get(tm_doc_t *doc, tm_frame_id_t id)
{
    uint32_t slot = ID_SLOT(id);
    if (id == 0 || slot >= TM_FRAME_SLOTS) return NULL;
    tm_frame_t *f = &doc->frames[slot];
    return f->gen == ID_GEN(id) && f->gen ? f : NULL;
}

tm_frame_t *tm_doc_frame_at(tm_doc_t *doc, uint32_t index)
{
    return index < doc->n_frames ? doc_frame_get(doc, doc->order[index]) : NULL;
}

const tm_frame_t *tm_doc_frame_at_c(const tm_doc_t *doc, uint32_t index)
{
    return tm_doc_frame_at((tm_doc_t *)doc, index);
}

static tm_frame_id_t frame_new(tm_doc_t *doc)
{
    while (doc->n_frame_free == 0)
        if (!doc_undo_drop_oldest(doc)) return 0;
    uint16_t slot = doc->frame_free[--doc->n_frame_free];
    tm_frame_t *f = &doc->frames[slot];
    uint16_t gen = f->gen ? f->gen : 1;
    f->gen = gen;
    f->refs = 0;
    f->n = 0;
    f->version++;
    return MAKE_ID(gen, slot);
}

void doc_frame_ref(tm_doc_t *doc, tm_frame_id_t id)
{
    tm_frame_t *f = doc_frame_get(doc, id);
    if (f) f->refs++;
}

void doc_frame_unref(tm_doc_t *doc, tm_frame_id_t id)
{
    tm_frame_t *f = doc_frame_get(doc, id);
    if (!f || f->refs == 0) return;
    if (--f->refs) return;
    for (uint32_t i = 0; i < f->n; i++) doc_stroke_unref(doc, f->strokes[i]);
    f->n = 0;
    f->gen = next_gen(f->gen);
    doc->frame_free[doc->n_frame_free++] = (uint16_t)ID_SLOT(id);
}

/* ---- one frame's stroke list (the caller opens the undo step) ------------ */
tm_doc_status_t tm_doc_frame_append(tm_doc_t *doc, uint32_t frame_index, tm_stroke_id_t id)
{
    tm_frame_t *f = tm_doc_frame_at(doc, frame_index);
    if (!f || !tm_doc_stroke(doc, id)) return TM_DOC_BAD_ARG;
    if (f->n >= TM_MAX_FRAME_STROKES) return doc->last_full = TM_DOC_FULL_FRAME;
    f->strokes[f->n++] = id;
    doc_stroke_ref(doc, id);
    f->version++;
    doc->changes++;
    return TM_DOC_OK;
}

void tm_doc_frame_remove(tm_doc_t *doc, uint32_t frame_index, uint32_t pos)
{
    tm_frame_t *f = tm_doc_frame_at(doc, frame_index);
    if (!f || pos >= f->n) return;
    tm_stroke_id_t id = f->strokes[pos];
    memmove(f->strokes + pos, f->strokes + pos + 1, (f->n - pos - 1) * sizeof f->strokes[0]);
    f->n--;
    f->version++;
    doc->changes++;
    doc_stroke_unref(doc, id);
}

/* ---- life ------------------------------------------------------------------ */
void tm_doc_clear(tm_doc_t *doc)
{
    memset(doc->strokes, 0, sizeof doc->strokes);
    for (uint32_t i = 0; i < TM_MAX_STROKES; i++)
        doc->stroke_free[i] = (uint16_t)(TM_MAX_STROKES - 1 - i);
    doc->n_stroke_free = TM_MAX_STROKES;
    doc->arena_head = doc->arena_tail = 0;
    doc->samples_used = doc->samples_live = 0;
    doc->curve_used = doc->curve_live = 0;
    for (uint32_t i = 0; i < TM_FRAME_SLOTS; i++) {
        uint32_t v = doc->frames[i].version;
        doc->frames[i].gen = 0;
        doc->frames[i].refs = 0;
        doc->frames[i].n = 0;
        doc->frames[i].version = v + 1;
        doc->frame_free[i] = (uint16_t)(TM_FRAME_SLOTS - 1 - i);
    }
    doc->n_frame_free = TM_FRAME_SLOTS;
    memset(doc->undo, 0, sizeof doc->undo);
    doc->undo_head = doc->n_undo = doc->n_redo = 0;
    doc->change_open = 0;
    doc->drawing = 0;
    doc->reserved = 0;
    doc->n_frames = 0;
    doc->cur = 0;
    doc->last_full = TM_DOC_OK;
    doc->changes++;
    tm_doc_frame_push(doc);
}

void tm_doc_init(tm_doc_t *doc)
{
    memset(doc, 0, offsetof(tm_doc_t, samples));
    doc->fps = TM_DEFAULT_FPS;
    tm_doc_clear(doc);
    doc->changes = 0;
}

tm_doc_status_t tm_doc_frame_push(tm_doc_t *doc)
{
    if (doc->n_frames >= TM_MAX_FRAMES) return doc->last_full = TM_DOC_FULL_FRAMES;
    tm_frame_id_t id = frame_new(doc);
    if (!id) return doc->last_full = TM_DOC_FULL_FRAMES;
    doc_frame_ref(doc, id);
    doc->order[doc->n_frames++] = id;
    return TM_DOC_OK;
}

/* ---- frame operations (one ORDER undo step each) -------------------------- */
static tm_doc_status_t frame_insert_after_cur(tm_doc_t *doc, int copy)
{
    if (doc->drawing || doc->change_open) return TM_DOC_BAD_ARG;
    if (doc->n_frames >= TM_MAX_FRAMES) return doc->last_full = TM_DOC_FULL_FRAMES;
    tm_undo_entry_t *e = doc_undo_push(doc);
    doc_undo_snapshot_order(doc, e);
    tm_frame_id_t id = frame_new(doc);
    if (!id) {
        doc_undo_release(doc, e);
        doc->n_undo--;
        return doc->last_full = TM_DOC_FULL_FRAMES;
    }
    tm_frame_t *nf = doc_frame_get(doc, id);
    if (copy) {
        tm_frame_t *src = tm_doc_frame_at(doc, doc->cur);
        for (uint32_t i = 0; i < src->n; i++) {
            nf->strokes[i] = src->strokes[i];
            doc_stroke_ref(doc, src->strokes[i]);
        }
        nf->n = src->n;
    }
    doc_frame_ref(doc, id);
    uint32_t at = doc->cur + 1;
    memmove(doc->order + at + 1, doc->order + at, (doc->n_frames - at) * sizeof doc->order[0]);
    doc->order[at] = id;
    doc->n_frames++;
    doc->cur = at;
    doc->changes++;
    return TM_DOC_OK;
}

tm_doc_status_t tm_doc_frame_add(tm_doc_t *doc) { return frame_insert_after_cur(doc, 0); }
tm_doc_status_t tm_doc_frame_duplicate(tm_doc_t *doc) { return frame_insert_after_cur(doc, 1); }

tm_doc_status_t tm_doc_frame_delete(tm_doc_t *doc)
{
    if (doc->drawing || doc->change_open) return TM_DOC_BAD_ARG;
    if (doc->n_frames == 1) {
        /* The last frame stays; deleting it empties it (one undo step). */
        tm_frame_t *f = tm_doc_frame_at(doc, 0);
        if (f->n == 0) return TM_DOC_NOTHING;
        tm_doc_change_begin(doc, 0);
        while (f->n) tm_doc_frame_remove(doc, 0, f->n - 1);
        tm_doc_change_end(doc);
        return TM_DOC_OK;
    }
    tm_undo_entry_t *e = doc_undo_push(doc);
    doc_undo_snapshot_order(doc, e);
    tm_frame_id_t id = doc->order[doc->cur];
    memmove(doc->order + doc->cur, doc->order + doc->cur + 1,
            (doc->n_frames - doc->cur - 1) * sizeof doc->order[0]);
    doc->n_frames--;
    if (doc->cur >= doc->n_frames) doc->cur = doc->n_frames - 1;
    doc_frame_unref(doc, id);
    doc->changes++;
    return TM_DOC_OK;
}

void tm_doc_frame_goto(tm_doc_t *doc, uint32_t index)
{
    if (doc->drawing || doc->change_open) return;
    if (index < doc->n_frames) doc->cur = index;
}

/* ---- drawing --------------------------------------------------------------- */
tm_doc_status_t tm_doc_draw_begin(tm_doc_t *doc, tm_sample_t first, float width)
{
    if (doc->drawing || doc->change_open) return TM_DOC_BAD_ARG;
    tm_frame_t *f = tm_doc_frame_at(doc, doc->cur);
    if (f->n >= TM_MAX_FRAME_STROKES) return doc->last_full = TM_DOC_FULL_FRAME;
    while (!samples_reserve(doc, 1))
        if (!doc_undo_drop_oldest(doc)) return doc->last_full = TM_DOC_FULL_SAMPLES;
    doc->drawing = 1;
    doc->draw_off = doc->samples_used;
    doc->draw_n = 1;
    doc->draw_width = width;
    doc->draw_t0 = first.t;
    first.t = 0;
    doc->samples[doc->draw_off] = first;
    doc->samples_used++;
    return TM_DOC_OK;
}

/* Ends the stroke in progress, keeping it (one undo step). */
static tm_doc_status_t draw_commit(tm_doc_t *doc, tm_stroke_id_t *out)
{
    *out = 0;
    tm_undo_entry_t *e = doc_undo_push(doc);
    doc_undo_snapshot_content(doc, e, doc->order[doc->cur]);
    doc->change_open = 1;
    tm_doc_status_t st = stroke_finish(doc, NULL, 0, doc->draw_width, out);
    if (st == TM_DOC_OK) {
        st = tm_doc_frame_append(doc, doc->cur, *out);
        if (st != TM_DOC_OK) {
            doc_stroke_free(doc, (uint16_t)ID_SLOT(*out));
            *out = 0;
        }
    }
    tm_doc_change_end(doc);
    return st;
}

tm_doc_status_t tm_doc_draw_add(tm_doc_t *doc, tm_sample_t s, int *added)
{
    *added = 0;
    if (!doc->drawing) return TM_DOC_BAD_ARG;
    uint32_t t_abs = s.t;
    s.t -= doc->draw_t0;
    tm_sample_t *last = &doc->samples[doc->draw_off + doc->draw_n - 1];
    float dx = s.x - last->x, dy = s.y - last->y;
    if (dx * dx + dy * dy < TM_SAMPLE_MIN_DIST * TM_SAMPLE_MIN_DIST) {
        /* Too close to matter for the line; keep the heavier pressure so a
         * press in place still shows. */
        if (s.p > last->p) last->p = s.p;
        return TM_DOC_OK;
    }
    if (doc->draw_n >= TM_MAX_STROKE_SAMPLES) {
        /* A very long stroke goes on as a new stroke from the same point. */
        tm_sample_t prev = *last;
        prev.t += doc->draw_t0;
        float w = doc->draw_width;
        tm_stroke_id_t id;
        tm_doc_status_t st = draw_commit(doc, &id);
        if (st != TM_DOC_OK) return st;
        st = tm_doc_draw_begin(doc, prev, w);
        if (st != TM_DOC_OK) return st;
        s.t = t_abs - doc->draw_t0;
    }
    if (!samples_reserve(doc, 1)) {
        tm_stroke_id_t id;
        draw_commit(doc, &id);
        return doc->last_full = TM_DOC_FULL_SAMPLES;
    }
    doc->samples[doc->samples_used++] = s;
    doc->draw_n++;
    *added = 1;
    return TM_DOC_OK;
}

tm_doc_status_t tm_doc_draw_end(tm_doc_t *doc, tm_stroke_id_t *id)
{
    *id = 0;
    if (!doc->drawing) return TM_DOC_NOTHING;
    return draw_commit(doc, id);
}

/* ---- accounting --------------------------------------------------------------- */
void tm_doc_usage(const tm_doc_t *doc, tm_doc_usage_t *u)
{
    u->strokes_used = TM_MAX_STROKES - doc->n_stroke_free;
    u->samples_live = doc->samples_live;
    u->samples_used = doc->samples_used;
    u->curve_live = doc->curve_live;
    u->curve_used = doc->curve_used;
    u->frames_used = TM_FRAME_SLOTS - doc->n_frame_free;
    u->undo_entries = doc->n_undo;
    u->redo_entries = doc->n_redo;
}

int tm_doc_check(const tm_doc_t *doc, char *why, size_t len)
{
    static uint32_t stroke_refs[TM_MAX_STROKES];
    static uint32_t frame_refs[TM_FRAME_SLOTS];
    memset(stroke_refs, 0, sizeof stroke_refs);
    memset(frame_refs, 0, sizeof frame_refs);
    for (uint32_t i = 0; i < doc->n_frames; i++) frame_refs[ID_SLOT(doc->order[i])]++;
    for (uint32_t k = 0; k < doc->n_undo + doc->n_redo; k++) {
        const tm_undo_entry_t *e = &doc->undo[(doc->undo_head + k) % TM_UNDO_DEPTH];
        if (e->kind == TM_UNDO_CONTENT) {
            frame_refs[ID_SLOT(e->frame)]++;
            for (uint32_t i = 0; i < e->n; i++) stroke_refs[ID_SLOT(e->ids[i])]++;
        } else if (e->kind == TM_UNDO_ORDER) {
            for (uint32_t i = 0; i < e->n; i++) frame_refs[ID_SLOT(e->ids[i])]++;
        }
    }
    for (uint32_t s = 0; s < TM_FRAME_SLOTS; s++) {
        const tm_frame_t *f = &doc->frames[s];
        if (f->refs != frame_refs[s]) {
            snprintf(why, len, "frame slot %u has %u references, expected %u", s, f->refs, frame_refs[s]);
            return -1;
        }
        if (f->refs)
            for (uint32_t i = 0; i < f->n; i++) stroke_refs[ID_SLOT(f->strokes[i])]++;
    }
    uint32_t live = 0, samples = 0, curves = 0;
    for (uint32_t s = 0; s < TM_MAX_STROKES; s++) {
        const tm_stroke_t *st = &doc->strokes[s];
        if (st->refs != stroke_refs[s]) {
            snprintf(why, len, "stroke slot %u has %u references, expected %u", s, st->refs, stroke_refs[s]);
            return -1;
        }
        if (st->refs) { live++; samples += st->n_samples; curves += st->n_curve; }
    }
    if (live != TM_MAX_STROKES - doc->n_stroke_free) {
        snprintf(why, len, "%u live strokes but %u slots in use", live, TM_MAX_STROKES - doc->n_stroke_free);
        return -1;
    }
    if (samples != doc->samples_live || curves != doc->curve_live) {
        snprintf(why, len, "arena accounting: %u/%u samples, %u/%u curve points",
                 samples, doc->samples_live, curves, doc->curve_live);
        return -1;
    }
    uint32_t walked = 0;
    for (uint16_t s1 = doc->arena_head; s1 && walked <= TM_MAX_STROKES; s1 = doc->strokes[s1 - 1].next) walked++;
    if (walked != live) {
        snprintf(why, len, "arena list has %u strokes, %u are live", walked, live);
        return -1;
    }
    return 0;
}
