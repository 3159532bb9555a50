/* undo.c — the document's bounded undo log: a ring of TM_UNDO_DEPTH
 * entries, each a snapshot of one frame's stroke list (CONTENT), of the
 * animation's frame order (ORDER), or of a frame's state kept by another
 * module (NOTE: bytes its hook exchanges, e.g. the skeleton).  An entry holds references on what it
 * lists, so undoing swaps handles and copies no samples; when a pool fills,
 * the oldest entries are given up first (doc_undo_drop_oldest).  Undo and
 * redo are the same exchange of the document's state with an entry's.
 * Nothing here allocates.  Depends on doc.c's reference counting
 * (doc_internal.h). */
#include "doc_internal.h"

#include <string.h>

/* Entry k of the log, counted from the oldest. */
static tm_undo_entry_t *undo_slot(tm_doc_t *doc, uint32_t k)
{
    return &doc->undo[(doc->undo_head + k) % TM_UNDO_DEPTH];
}

void doc_undo_release(tm_doc_t *doc, tm_undo_entry_t *e)
{
    if (e->kind == TM_UNDO_CONTENT) {
        for (uint32_t i = 0; i < e->n; i++) doc_stroke_unref(doc, e->ids[i]);
        doc_frame_unref(doc, e->frame);
    } else if (e->kind == TM_UNDO_ORDER) {
        for (uint32_t i = 0; i < e->n; i++) doc_frame_unref(doc, e->ids[i]);
    }
    e->kind = 0;
    e->n = 0;
}

static void redo_clear(tm_doc_t *doc)
{
    while (doc->n_redo) {
        doc_undo_release(doc, undo_slot(doc, doc->n_undo + doc->n_redo - 1));
        doc->n_redo--;
    }
}

int doc_undo_drop_oldest(tm_doc_t *doc)
{
    /* Never drop the entry a gesture is still filling. */
    if (doc->n_undo == 0 || (doc->change_open && doc->n_undo == 1)) return 0;
    doc_undo_release(doc, undo_slot(doc, 0));
    doc->undo_head = (doc->undo_head + 1) % TM_UNDO_DEPTH;
    doc->n_undo--;
    return 1;
}

/* A new entry at the top of the undo stack (the redo branch is given up). */
tm_undo_entry_t *doc_undo_push(tm_doc_t *doc)
{
    redo_clear(doc);
    if (doc->n_undo == TM_UNDO_DEPTH) doc_undo_drop_oldest(doc);
    tm_undo_entry_t *e = undo_slot(doc, doc->n_undo++);
    e->kind = 0;
    e->n = 0;
    e->cur = (uint16_t)doc->cur;
    return e;
}

void doc_undo_snapshot_content(tm_doc_t *doc, tm_undo_entry_t *e, tm_frame_id_t fid)
{
    tm_frame_t *f = doc_frame_get(doc, fid);
    e->kind = TM_UNDO_CONTENT;
    e->frame = fid;
    doc_frame_ref(doc, fid);
    e->n = f->n;
    for (uint32_t i = 0; i < f->n; i++) {
        e->ids[i] = f->strokes[i];
        doc_stroke_ref(doc, f->strokes[i]);
    }
}

void doc_undo_snapshot_order(tm_doc_t *doc, tm_undo_entry_t *e)
{
    e->kind = TM_UNDO_ORDER;
    e->n = (uint16_t)doc->n_frames;
    for (uint32_t i = 0; i < doc->n_frames; i++) {
        e->ids[i] = doc->order[i];
        doc_frame_ref(doc, doc->order[i]);
    }
}

static int frame_index_of(const tm_doc_t *doc, tm_frame_id_t id)
{
    for (uint32_t i = 0; i < doc->n_frames; i++)
        if (doc->order[i] == id) return (int)i;
    return -1;
}

/* Exchanges the document's state with the entry's: undo and redo alike. */
static void entry_swap(tm_doc_t *doc, tm_undo_entry_t *e)
{
    uint16_t cur = e->cur;
    e->cur = (uint16_t)doc->cur;
    if (e->kind == TM_UNDO_CONTENT) {
        tm_frame_t *f = doc_frame_get(doc, e->frame);
        if (!f) return;
        uint32_t n = f->n > e->n ? f->n : e->n;
        for (uint32_t i = 0; i < n; i++) {
            uint32_t t = f->strokes[i];
            f->strokes[i] = e->ids[i];
            e->ids[i] = t;
        }
        uint16_t tn = f->n;
        f->n = e->n;
        e->n = tn;
        f->version++;
        int idx = frame_index_of(doc, e->frame);
        doc->cur = idx >= 0 ? (uint32_t)idx : cur;
    } else if (e->kind == TM_UNDO_NOTE) {
        int idx = frame_index_of(doc, e->frame);
        doc->cur = idx >= 0 ? (uint32_t)idx : cur;   /* the owner sees the frame it edited as current */
        if (idx >= 0 && doc->note_swap) doc->note_swap(doc->note_ctx, (uint32_t)idx, e->ids, e->n);
    } else {
        uint32_t n = doc->n_frames > e->n ? doc->n_frames : e->n;
        for (uint32_t i = 0; i < n; i++) {
            uint32_t t = doc->order[i];
            doc->order[i] = e->ids[i];
            e->ids[i] = t;
        }
        uint32_t tn = doc->n_frames;
        doc->n_frames = e->n;
        e->n = (uint16_t)tn;
        doc->cur = cur;
    }
    if (doc->cur >= doc->n_frames) doc->cur = doc->n_frames - 1;
    doc->changes++;
}

tm_doc_status_t tm_doc_undo(tm_doc_t *doc)
{
    if (doc->drawing || doc->change_open || doc->n_undo == 0) return TM_DOC_NOTHING;
    doc->n_undo--;
    doc->n_redo++;
    entry_swap(doc, undo_slot(doc, doc->n_undo));
    return TM_DOC_OK;
}

tm_doc_status_t tm_doc_redo(tm_doc_t *doc)
{
    if (doc->drawing || doc->change_open || doc->n_redo == 0) return TM_DOC_NOTHING;
    entry_swap(doc, undo_slot(doc, doc->n_undo));
    doc->n_undo++;
    doc->n_redo--;
    return TM_DOC_OK;
}

void tm_doc_forget_history(tm_doc_t *doc)
{
    redo_clear(doc);
    while (doc->n_undo) {
        doc_undo_release(doc, undo_slot(doc, 0));
        doc->undo_head = (doc->undo_head + 1) % TM_UNDO_DEPTH;
        doc->n_undo--;
    }
    doc->change_open = 0;
}

/* ---- state kept elsewhere ------------------------------------------------ */
void tm_doc_note_hook(tm_doc_t *doc, tm_doc_note_swap_fn swap, void *ctx)
{
    doc->note_swap = swap;
    doc->note_ctx = ctx;
}

tm_doc_status_t tm_doc_note_push(tm_doc_t *doc, uint32_t frame_index, const void *bytes, uint32_t n)
{
    if (!bytes || n > TM_DOC_NOTE_BYTES || frame_index >= doc->n_frames || doc->drawing || doc->change_open)
        return TM_DOC_BAD_ARG;
    tm_undo_entry_t *e = doc_undo_push(doc);
    e->kind = TM_UNDO_NOTE;
    e->frame = doc->order[frame_index];
    e->n = (uint16_t)n;
    memcpy(e->ids, bytes, n);
    return TM_DOC_OK;
}

/* ---- one frame's edits as one undo step ----------------------------------- */
void tm_doc_change_begin(tm_doc_t *doc, uint32_t frame_index)
{
    if (frame_index >= doc->n_frames || doc->change_open) return;
    tm_undo_entry_t *e = doc_undo_push(doc);
    doc_undo_snapshot_content(doc, e, doc->order[frame_index]);
    doc->change_open = 1;
}

static int entry_equals_frame(tm_doc_t *doc, const tm_undo_entry_t *e)
{
    tm_frame_t *f = doc_frame_get(doc, e->frame);
    if (!f || f->n != e->n) return 0;
    return memcmp(f->strokes, e->ids, f->n * sizeof f->strokes[0]) == 0;
}

void tm_doc_change_end(tm_doc_t *doc)
{
    if (!doc->change_open) return;
    doc->change_open = 0;
    tm_undo_entry_t *top = undo_slot(doc, doc->n_undo - 1);
    /* A gesture that changed nothing leaves no undo step. */
    if (entry_equals_frame(doc, top)) {
        doc_undo_release(doc, top);
        doc->n_undo--;
    }
}

