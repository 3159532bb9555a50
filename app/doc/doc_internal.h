/* doc_internal.h — what the document's own files share (doc.c, undo.c,
 * eraser.c): handle packing, reference counting of strokes and frames, and
 * the undo log's entry points the edits call.  Not for use outside
 * app/doc/: the public contract is doc.h.
 *
 * Reference counts: a stroke is held by every frame and every undo entry
 * that lists it, a frame by the animation order and by every undo entry
 * that names it; the last release frees the slot (and, for a stroke, its
 * arena data).  Depends on doc.h only. */
#ifndef TM_DOC_INTERNAL_H
#define TM_DOC_INTERNAL_H

#include "doc.h"

/* ---- handles: generation << 16 | slot; generation 0 is never live ------- */
#define ID_SLOT(id) ((id) & 0xffffu)
#define ID_GEN(id) ((id) >> 16)
#define MAKE_ID(gen, slot) (((uint32_t)(gen) << 16) | (uint32_t)(slot))

static inline uint16_t next_gen(uint16_t g) { g++; return g ? g : 1; }

/* ---- strokes (doc.c) ---------------------------------------------------- */
/* Frees the slot and its arena data whatever its reference count. */
void doc_stroke_free(tm_doc_t *doc, uint16_t slot);
void doc_stroke_ref(tm_doc_t *doc, tm_stroke_id_t id);
/* Drops one reference; the last one frees the stroke. */
void doc_stroke_unref(tm_doc_t *doc, tm_stroke_id_t id);

/* ---- frames (doc.c) ----------------------------------------------------- */
tm_frame_t *doc_frame_get(tm_doc_t *doc, tm_frame_id_t id);   /* NULL if stale */
void doc_frame_ref(tm_doc_t *doc, tm_frame_id_t id);
/* Drops one reference; the last one releases the frame's strokes and slot. */
void doc_frame_unref(tm_doc_t *doc, tm_frame_id_t id);

/* ---- undo log (undo.c) -------------------------------------------------- */
/* Gives up the oldest undo step to free memory; 0 when there is none to
 * give (never the entry an open gesture is filling). */
int doc_undo_drop_oldest(tm_doc_t *doc);
/* A new empty entry at the top of the undo stack (the redo branch is
 * given up; at full depth the oldest step is). */
tm_undo_entry_t *doc_undo_push(tm_doc_t *doc);
/* Fills e with frame fid's stroke list (CONTENT) or with the animation's
 * frame order (ORDER), taking a reference on everything it lists. */
void doc_undo_snapshot_content(tm_doc_t *doc, tm_undo_entry_t *e, tm_frame_id_t fid);
void doc_undo_snapshot_order(tm_doc_t *doc, tm_undo_entry_t *e);
/* Releases what e holds and empties it. */
void doc_undo_release(tm_doc_t *doc, tm_undo_entry_t *e);

#endif
