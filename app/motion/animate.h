/* animate.h — the moving pose hint as the station uses it (design §1 steps
 * 3–5): the motion database, the skeleton of each frame, rigging, and
 * "Next frame" / "Fill", built on moving_hint.c (matching, Algorithm 1)
 * and rig.c (binding, eq. 3 deformation).
 *
 * The skeleton is marked once; every frame made by Next frame carries its
 * predicted skeleton and the cursor that made it (the drawn anchor skeleton,
 * the matched clip, view and frame t0, and the motion's progress), and the
 * prediction goes on from that anchor (t0+k+1, …) as long as the visitor
 * leaves that skeleton alone; moving a joint makes the next press match
 * again, with the edited skeleton as the new anchor; a match made anew
 * takes the previous frame's skeleton too when that frame has one (the
 * figure's motion into this frame: tm_moving_hint_match2).  Skeletons are kept
 * per frame (by frame handle) and saved in the session file; the cursors
 * are not, so after loading a session the next press matches again from
 * the loaded skeleton.
 *
 * No allocation: the motion clips point into the mmapped database. */
#ifndef TM_ANIMATE_H
#define TM_ANIMATE_H

#include <stdint.h>

#include "doc/doc.h"
#include "shadow/hintdb.h"
#include "moving_hint.h"
#include "rig.h"
#include "tm_config.h"


typedef struct {
    tm_frame_id_t frame;           /* the frame this belongs to (0: none)  */
    tm_sketch_skeleton_t skel;
    /* where the skeleton came from: the clip position that predicted it */
    uint8_t predicted;
    int clip, view, t;
    tm_moving_match_t match;
    /* the default method's state after this frame: the anchor (the drawn
     * skeleton and matched t0) and how far the motion has gone from it */
    tm_moving_hint_cursor_t cursor;
} tm_animate_frame_t;

typedef struct {
    const tm_db_t *db;             /* NULL: no motions (the app says so)   */
    tm_motion_ref_t clips[TM_MOVING_HINT_MAX_CLIPS];
    float clip_root[1];            /* (unused: roots point into the db)    */
    tm_motion_set_t set;
    const char *labels[TM_ANIMATE_MAX_LABELS];
    int n_labels, label;
    int travel;
    tm_moving_hint_method_t method;         /* ANGLE (default) or the paper's       */
    tm_animate_frame_t frames[TM_FRAME_SLOTS];
    tm_rig_t rig;
    tm_sketch_skeleton_t scratch[TM_MOVING_HINT_PREDICT_MAX];
    uint8_t misread[TM_ANIMATE_MISREAD_MAX];   /* tm_moving_hint_mark_misread */
    int mark_next, mark_view;      /* the next clip and view to mark (tm_animate_mark_step) */
    long mark_used;                /* bytes of misread in use               */
    tm_moving_blend_fit_t fit;     /* the blend of predictors, fitted after
                                    * the marking (tm_animate_mark_step)  */
    int fitting;                   /* 1 while the fit has work left       */
} tm_animate_t;

typedef enum {
    TM_ANIMATE_OK = 0,
    TM_ANIMATE_NO_SKELETON,   /* mark the skeleton first                  */
    TM_ANIMATE_NO_MOTION,     /* the database has no clips of that motion */
    TM_ANIMATE_MATCH_FAILED,
    TM_ANIMATE_RIG_FAILED,
    TM_ANIMATE_DOC_FULL
} tm_animate_status_t;

const char *tm_animate_status_text(tm_animate_status_t s);

/* Takes the clips of db (NULL: none) and lists their motion labels. */
void tm_animate_init(tm_animate_t *a, const tm_db_t *db);
/* The same, leaving the marking of the poses the sketch reading gets wrong
 * (tm_moving_hint_mark_misread) to tm_animate_mark_step, for a caller that
 * must not wait for it (the station at start-up).  Until a clip is marked
 * the match searches it as an unmarked clip. */
void tm_animate_init_deferred(tm_animate_t *a, const tm_db_t *db);
/* Marks clips until about `frame_views` frames × views are read (at least
 * one clip); 1 while clips are left, 0 when all are marked. */
int tm_animate_mark_step(tm_animate_t *a, long frame_views);
/* Fits the blend of the moving hint's predictors (tm_moving_blend_fit_step,
 * after the marking: the fit matches as the station will) for about
 * `frame_views` frames × views' worth of marking (a step counts as
 * TM_ANIMATE_MARK_SLICE; at least one); 1 while work is left.  Until a
 * label is fitted its prediction is the captures' own.  tm_animate_init
 * does it all; tm_animate_init_deferred leaves it to the caller too. */
int tm_animate_fit_step(tm_animate_t *a, long frame_views);
const char *tm_animate_label(const tm_animate_t *a);     /* current motion, or "" */
void tm_animate_next_label(tm_animate_t *a);

/* The skeleton of frame index i (NULL if none). */
tm_sketch_skeleton_t *tm_animate_skeleton(tm_animate_t *a, const tm_doc_t *doc, uint32_t i);
/* Starts an empty skeleton for frame i (marking). */
tm_sketch_skeleton_t *tm_animate_skeleton_new(tm_animate_t *a, const tm_doc_t *doc, uint32_t i);
/* The visitor moved a joint: the next press matches again. */
void tm_animate_skeleton_edited(tm_animate_t *a, const tm_doc_t *doc, uint32_t i);
void tm_animate_forget(tm_animate_t *a);

/* Binds the current frame's strokes to its skeleton (Rig). */
tm_animate_status_t tm_animate_rig(tm_animate_t *a, tm_doc_t *doc);
/* Makes n new frames after the current one from the motion (Next frame:
 * n = 1; Fill: n > 1).  The last new frame becomes current.  *view_out
 * (optional) gets the view the match found, for the screen. */
tm_animate_status_t tm_animate_next_frames(tm_animate_t *a, tm_doc_t *doc, int n, tm_doc_status_t *doc_status,
                                     tm_moving_match_t *match_out);

#endif
