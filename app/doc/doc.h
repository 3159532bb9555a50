/* doc.h — the document: an animation of frames, each an ordered list of
 * strokes; bounded undo and redo.
 *
 * Memory: a tm_doc_t is one fixed block (sizes in tm_config.h); it never
 * allocates.  Strokes are immutable once finished and shared by handle and
 * reference count, so duplicating a frame or keeping a deleted stroke for
 * undo copies no samples.  Pen samples and Bézier control points live in two
 * arenas that are compacted in place when they fill; a stroke's data are
 * contiguous.  Every full condition returns TM_DOC_FULL_* and leaves the
 * document as it was (the stroke being drawn is finished, not dropped).
 *
 * Coordinates are document units in [0, TM_DOC_SIZE) (design §3); the
 * renderer maps them to the screen.  A finished stroke is bounded by
 * construction: its samples and control points are clamped onto the page
 * plus TM_DOC_COORD_MARGIN, its pressure onto [0, 1] and its width onto
 * (0, TM_DOC_MAX_WIDTH], so whatever a tool makes, the session saves and
 * loads it.  Implemented by doc.c (pools, arenas,
 * frames, drawing), undo.c (the undo log) and eraser.c. */
#ifndef TM_DOC_H
#define TM_DOC_H

#include <stddef.h>
#include <stdint.h>
#include "tm_config.h"

typedef uint32_t tm_stroke_id_t;     /* generation << 16 | slot; 0 = none  */
typedef uint32_t tm_frame_id_t;      /* generation << 16 | slot; 0 = none  */

typedef struct { float x, y; } tm_vec2_t;

typedef struct {
    float x, y;         /* document units                                  */
    float p;            /* pressure 0..1                                   */
    uint32_t t;         /* milliseconds since the stroke began             */
} tm_sample_t;

enum { TM_STROKE_RIG_AUTO = -1 };

typedef struct {
    uint32_t sample_off, n_samples;
    uint32_t curve_off, n_curve;   /* cubic Bézier chain: 3·segments + 1 points */
    float bbox[4];                 /* x0, y0, x1, y1 including the ink width */
    float width;                   /* width at full pressure, doc units     */
    uint16_t gen, refs;
    int16_t bone;                  /* manual rig: bone index, or TM_STROKE_RIG_AUTO */
    uint16_t prev, next;           /* arena order list (slot + 1; 0 = end)  */
} tm_stroke_t;

typedef struct {
    uint16_t gen, refs;
    uint16_t n;
    uint32_t version;              /* bumps on every change (thumbnails)    */
    tm_stroke_id_t strokes[TM_MAX_FRAME_STROKES];
} tm_frame_t;

typedef enum {
    TM_DOC_OK = 0,
    TM_DOC_FULL_STROKES,    /* stroke pool                                  */
    TM_DOC_FULL_SAMPLES,    /* sample arena                                 */
    TM_DOC_FULL_CURVES,     /* control-point arena                          */
    TM_DOC_FULL_FRAME,      /* strokes in one frame                         */
    TM_DOC_FULL_FRAMES,     /* frames in the animation                      */
    TM_DOC_NOTHING,         /* nothing to undo / redo / erase               */
    TM_DOC_BAD_ARG
} tm_doc_status_t;

/* Pools sized so that undo can hold deleted frames beside the live ones. */
#define TM_FRAME_SLOTS (TM_MAX_FRAMES + TM_UNDO_DEPTH + 2)

typedef enum { TM_UNDO_CONTENT = 1, TM_UNDO_ORDER, TM_UNDO_NOTE } tm_undo_kind_t;

/* Exchanges n bytes saved by tm_doc_note_push with the owner's state for
 * frame frame_index, in place (tm_doc_note_hook). */
typedef void (*tm_doc_note_swap_fn)(void *ctx, uint32_t frame_index, void *bytes, uint32_t n);

typedef struct {
    uint8_t kind;
    tm_frame_id_t frame;           /* CONTENT: the frame that changed       */
    uint16_t cur;                  /* current frame index to go back to     */
    uint16_t n;
    uint32_t ids[TM_MAX_FRAME_STROKES > TM_MAX_FRAMES ? TM_MAX_FRAME_STROKES
                                                      : TM_MAX_FRAMES];
} tm_undo_entry_t;

typedef struct {
    /* stroke pool and the two arenas */
    tm_stroke_t strokes[TM_MAX_STROKES];
    uint16_t stroke_free[TM_MAX_STROKES];
    uint32_t n_stroke_free;
    uint16_t arena_head, arena_tail;   /* strokes in arena order (slot + 1) */
    tm_sample_t samples[TM_MAX_SAMPLES];
    uint32_t samples_used, samples_live;
    tm_vec2_t curve[TM_MAX_CURVE_POINTS];
    uint32_t curve_used, curve_live;

    /* frames */
    tm_frame_t frames[TM_FRAME_SLOTS];
    uint16_t frame_free[TM_FRAME_SLOTS];
    uint32_t n_frame_free;
    tm_frame_id_t order[TM_MAX_FRAMES];
    uint32_t n_frames, cur;

    /* undo: entries [0, n_undo) are undoable (oldest first in ring order),
     * then n_redo redoable ones */
    tm_undo_entry_t undo[TM_UNDO_DEPTH];
    uint32_t undo_head, n_undo, n_redo;
    int change_open;                   /* a begin_change not yet ended     */
    tm_doc_note_swap_fn note_swap;     /* NOTE entries' owner (or NULL)     */
    void *note_ctx;

    /* the stroke being drawn (its samples are the arena's last) */
    int drawing;
    uint32_t draw_off, draw_n;
    float draw_width;
    uint32_t draw_t0;
    /* tm_doc_stroke_reserve: a stroke being written in place (drawing is
     * set too, so a compaction moves its samples); its control points are
     * the reserved_curve points at the curve arena's end. */
    int reserved;
    uint32_t reserved_curve;

    int fps;
    uint32_t changes;                  /* bumps on every edit (autosave)   */
    tm_doc_status_t last_full;         /* the last full condition met      */

    /* scratch for curve fitting and the eraser (fixed, no allocation) */
    float fit_u[TM_MAX_STROKE_SAMPLES];
    tm_sample_t scratch[TM_MAX_STROKE_SAMPLES * 2];
} tm_doc_t;

/* ---- life ------------------------------------------------------------- */
void tm_doc_init(tm_doc_t *doc);          /* one empty frame, TM_DEFAULT_FPS */
void tm_doc_clear(tm_doc_t *doc);         /* back to one empty frame, no undo */
const char *tm_doc_status_text(tm_doc_status_t s); /* a sentence for the person */

/* ---- strokes ----------------------------------------------------------- */
tm_stroke_t *tm_doc_stroke(tm_doc_t *doc, tm_stroke_id_t id);   /* NULL if stale */
const tm_stroke_t *tm_doc_stroke_c(const tm_doc_t *doc, tm_stroke_id_t id);
static inline const tm_sample_t *tm_doc_stroke_samples(const tm_doc_t *doc,
                                                       const tm_stroke_t *s)
{ return doc->samples + s->sample_off; }
static inline const tm_vec2_t *tm_doc_stroke_curve(const tm_doc_t *doc,
                                                   const tm_stroke_t *s)
{ return doc->curve + s->curve_off; }
/* Clamps a point onto the page plus TM_DOC_COORD_MARGIN (NaN goes to the
 * low border); returns 1 when it moved.  Finished strokes are bounded with
 * it, and whatever else is saved with the document (skeletons) should be. */
int tm_doc_bound_point(float *x, float *y);
/* Width of the ink at pressure p. */
float tm_doc_ink_width(float width, float p);

/* Creates a finished stroke from samples (and a Bézier chain, or NULL to
 * fit one).  The stroke is in no frame yet and has no reference; add it with
 * tm_doc_frame_append or it is freed at the next tm_doc_collect. */
tm_doc_status_t tm_doc_stroke_create(tm_doc_t *doc, const tm_sample_t *s, uint32_t n,
                                     const tm_vec2_t *curve, uint32_t n_curve,
                                     float width, tm_stroke_id_t *out);

/* The same, without the copy: a stroke written in place.
 * tm_doc_stroke_reserve makes room at the arenas' ends for n samples and
 * n_curve Bézier control points (0: the curve is fitted at commit; else
 * at least 4) and a stroke slot — giving up the oldest undo steps if it must,
 * like tm_doc_stroke_create — and returns where to write them.  The caller
 * fills every sample (and control point), then tm_doc_stroke_commit makes the
 * stroke exactly as tm_doc_stroke_create would have from the same data: no
 * reference, in no frame.  commit cannot fail after a successful reserve.
 *   bbox: NULL, or the exact x0, y0, x1, y1 of the written samples (min and
 *   max of x and y, e.g. computed while writing them); the stroke's bbox then
 *   gets the ink margin as usual.  With a bbox the pressures must be in
 *   [0, 1] already (copied from a stroke, as the deformation does): only
 *   positions outside the page plus TM_DOC_COORD_MARGIN are then clamped.
 * Between the two calls nothing else may be called on doc except reading
 * (tm_doc_stroke_c, tm_doc_stroke_samples, …); the reservation may have
 * compacted the arenas, so pointers to other strokes' samples and curves
 * taken before it must be fetched again.  tm_doc_stroke_cancel gives the
 * room back instead.  On a full pool reserve returns TM_DOC_FULL_* with
 * nothing reserved (undo steps may have been given up, as with create). */
tm_doc_status_t tm_doc_stroke_reserve(tm_doc_t *doc, uint32_t n, uint32_t n_curve,
                                      tm_sample_t **samples, tm_vec2_t **curve);
tm_doc_status_t tm_doc_stroke_commit(tm_doc_t *doc, const float bbox[4], float width,
                                     tm_stroke_id_t *out);
void tm_doc_stroke_cancel(tm_doc_t *doc);

/* ---- drawing (the current frame) --------------------------------------- */
tm_doc_status_t tm_doc_draw_begin(tm_doc_t *doc, tm_sample_t first, float width);
/* Adds a sample; returns TM_DOC_OK, or a full status (the stroke so far was
 * kept as a finished stroke).  *added is 0 when the sample was merged. */
tm_doc_status_t tm_doc_draw_add(tm_doc_t *doc, tm_sample_t s, int *added);
/* Finishes the stroke: fits its curves, adds it to the current frame as one
 * undo step.  *id gets the new stroke (0 if nothing was kept). */
tm_doc_status_t tm_doc_draw_end(tm_doc_t *doc, tm_stroke_id_t *id);
static inline const tm_sample_t *tm_doc_draw_samples(const tm_doc_t *doc, uint32_t *n)
{ *n = doc->drawing ? doc->draw_n : 0; return doc->samples + doc->draw_off; }

/* ---- erasing (the current frame) -------------------------------------- */
/* One eraser gesture is one undo step: begin, erase at each pen position,
 * end.  tm_doc_erase_at cuts the strokes the disc touches (removing the
 * covered parts, keeping the rest as new strokes) and returns in bbox the
 * document area that changed; 0 when nothing was touched. */
void tm_doc_erase_begin(tm_doc_t *doc);
int  tm_doc_erase_at(tm_doc_t *doc, float x, float y, float r, float bbox[4],
                     tm_doc_status_t *status);
void tm_doc_erase_end(tm_doc_t *doc);

/* ---- frames ------------------------------------------------------------ */
static inline uint32_t tm_doc_frame_count(const tm_doc_t *doc) { return doc->n_frames; }
tm_frame_t *tm_doc_frame_at(tm_doc_t *doc, uint32_t index);
const tm_frame_t *tm_doc_frame_at_c(const tm_doc_t *doc, uint32_t index);
tm_doc_status_t tm_doc_frame_add(tm_doc_t *doc);        /* empty, after current */
tm_doc_status_t tm_doc_frame_duplicate(tm_doc_t *doc);  /* copy, after current  */
tm_doc_status_t tm_doc_frame_delete(tm_doc_t *doc);     /* last one: cleared    */
void tm_doc_frame_goto(tm_doc_t *doc, uint32_t index);

/* Generic edits of one frame's stroke list as one undo step (for tools
 * beyond pen and eraser, e.g. deformation, rigging). */
void tm_doc_change_begin(tm_doc_t *doc, uint32_t frame_index);
tm_doc_status_t tm_doc_frame_append(tm_doc_t *doc, uint32_t frame_index, tm_stroke_id_t id);
void tm_doc_frame_remove(tm_doc_t *doc, uint32_t frame_index, uint32_t pos);
void tm_doc_change_end(tm_doc_t *doc);
/* Appends an empty frame at the end without an undo step (loading). */
tm_doc_status_t tm_doc_frame_push(tm_doc_t *doc);

/* ---- undo -------------------------------------------------------------- */
tm_doc_status_t tm_doc_undo(tm_doc_t *doc);
tm_doc_status_t tm_doc_redo(tm_doc_t *doc);
static inline int tm_doc_can_undo(const tm_doc_t *doc) { return doc->n_undo > 0; }
static inline int tm_doc_can_redo(const tm_doc_t *doc) { return doc->n_redo > 0; }
void tm_doc_forget_history(tm_doc_t *doc);

/* Edits of state the document does not own (a frame's skeleton) as undo
 * steps among the others: the owner registers once (kept by
 * tm_doc_clear, not by tm_doc_init) and pushes its state before each edit;
 * undoing that step, and redoing it, calls swap with the saved bytes,
 * which exchanges them with its current state.  A step whose frame was
 * deleted since is skipped over as a no-op.  At most TM_DOC_NOTE_BYTES
 * bytes; BAD_ARG beyond, or while a stroke or a change is open. */
#define TM_DOC_NOTE_BYTES (sizeof(((tm_undo_entry_t *)0)->ids))
void tm_doc_note_hook(tm_doc_t *doc, tm_doc_note_swap_fn swap, void *ctx);
tm_doc_status_t tm_doc_note_push(tm_doc_t *doc, uint32_t frame_index, const void *bytes, uint32_t n);

/* ---- accounting (tests, the soak, the on-screen meter) ----------------- */
typedef struct {
    uint32_t strokes_used, samples_live, samples_used, curve_live, curve_used;
    uint32_t frames_used, undo_entries, redo_entries;
} tm_doc_usage_t;
void tm_doc_usage(const tm_doc_t *doc, tm_doc_usage_t *u);
/* Checks every reference count and list; returns 0 when consistent (tests). */
int tm_doc_check(const tm_doc_t *doc, char *why, size_t len);

#endif
