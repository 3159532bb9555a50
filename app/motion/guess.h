/* guess.h — the skeleton guess: the canonical skeleton (skeleton.h, 16
 * joints) fitted to the ink of one frame, for the station's Guess skeleton
 * and `tracemove guess`.
 *
 * Method.  The ink is rasterised into a low-resolution mask over its
 * bounding box (TM_GUESS_GRID cells on the longer side), closed (dilation,
 * hole fill, erosion) and thinned to a one-cell medial axis, so the same
 * graph comes out of stick figures (one line a limb) and outlines (two
 * edges a limb: closing with a radius of about a limb's half-width merges
 * the two edges and the axis runs between them).  Both a small and a large
 * closing are tried; the large one is kept when it merges pairs of edges
 * and still finds the limbs.  On the axis: the head is the end inside the
 * widest blob near the top (a filled closed loop, also one left open by a
 * small gap, or a round blob raised arms cross), the legs the two lowest
 * ends, the pelvis where their paths part, the arms the longest remaining
 * branches off the trunk.  Junctions of strokes drawn from one point at a
 * small angle, which thinning merges and finds too far from the head, go
 * to the stroke ends there (strokes are kept for this; an image has none:
 * where the limbs' lines cross); an arm merged with the body is read back
 * from its strokes.  Shoulders and hips of outlines sit where a limb's
 * axis widens into the torso; elbows and knees at a clear bend of the
 * limb, else at the prior's length ratio; wrists and ankles at the limb
 * ends.
 *
 * Strokes also place what the axis merges: a limb's bend where two of its
 * strokes meet (nearest its axis), legs drawn close together from the
 * strokes that set off down from the pelvis, arms drawn from below a neck
 * placed inside a large head circle from theirs.
 *
 * Prior: the hint's blended pose when there is one, else a default
 * standing figure fitted to the ink's box (a side figure when the box is
 * narrow).  Limbs drawn apart are read facing the viewer: the character's
 * left on screen right (a back view draws the same lines as the mirrored
 * pose from the front, and the moving hint reads these labels as a front
 * view, so the two agree); on a stick figure, legs seen from the side (a
 * knee visibly bent) swing against the arms; limbs that overlap go to the
 * nearer limbs of the prior (tests/eval/README-guess.md).  The prior also
 * gives the proportions between found joints and places a limb that is not
 * found: such joints are flagged in guessed[] and named in one sentence.
 *
 * Cost: sliced like the static hint (tm_guess_step with a budget in units
 * of about 1000 aarch64 instructions, measured; each item's cost is
 * estimated before it runs, so a slice stays within its budget unless one
 * item alone exceeds it; no item exceeds TM_GUESS_ITEM_MAX_UNITS).
 * Visitor figures: 5–14 M instructions a guess (median 7.4 M), slices
 * ≤ 4.9 M at the default budget (tests/bench/arm-insns-station.sh).
 * Memory: everything in the caller's tm_guess_t
 * (≈ 0.5 MB with TM_GUESS_GRID 128); no allocation.
 * Limits: one figure per frame (several are joined into one); limbs drawn
 * over the body (a side view's near arm inside the torso) start where they
 * leave it; limbs thinning merges and no stroke separates are left to the
 * prior.
 * Depends on doc.h, skeleton.h, moving_hint.h (tm_sketch_skeleton_t), libm. */
#ifndef TM_GUESS_H
#define TM_GUESS_H

#include <stddef.h>
#include <stdint.h>
#include "tm_config.h"

#include "doc/doc.h"
#include "moving_hint.h"
#include "skeleton.h"

#define TM_GUESS_CELLS (TM_GUESS_GRID * TM_GUESS_GRID)
#define TM_GUESS_MAX_ENDS 32       /* axis ends considered                  */
#define TM_GUESS_MAX_PATH 1024     /* cells on one limb or trunk path       */
#define TM_GUESS_MAX_STROKE_ENDS 512 /* stroke ends kept (junction cues)     */
#define TM_GUESS_MAX_STROKE_PTS 8192 /* stroke points kept, a cell apart     */
/* The most units one work item costs (a budget this large is never
 * exceeded by a slice). */
#define TM_GUESS_ITEM_MAX_UNITS 3500

typedef enum {
    TM_GUESS_OK = 0,       /* every joint sits on the drawing                */
    TM_GUESS_PARTIAL,      /* some joints come from the prior (guessed[])    */
    TM_GUESS_NO_FIGURE,    /* no figure found: the prior fitted to the ink   */
    TM_GUESS_EMPTY,        /* the frame has no ink                           */
    TM_GUESS_BAD_ARG
} tm_guess_status_t;

/* One interpretation of the axis (one closing radius). */
typedef struct {
    int ok;
    int ends;                       /* axis ends after pruning            */
    int axis;                       /* cells on the axis                   */
    float joints[TM_JOINT_COUNT][2];/* document units                     */
    uint8_t guessed[TM_JOINT_COUNT];
    int arms_found, legs_found;     /* limb chains on the axis (0, 1, 2)  */
    int head_blob;                  /* the head is a filled loop          */
    int left_on_right;              /* the character's left on screen right */
} tm_guess_fit_t;

typedef struct {
    /* ---- result (valid once tm_guess_step returned 1) ---- */
    tm_guess_status_t status;
    float joints[TM_JOINT_COUNT][2];
    uint8_t guessed[TM_JOINT_COUNT];   /* 1: placed from the prior          */
    int outline;                       /* 1: read as an outline drawing     */
    int left_on_right;                 /* 1: the character's left limbs are
                                          on screen right (front-like view)  */

    /* ---- input ---- */
    float prior[TM_JOINT_COUNT][2];
    int has_prior;                     /* 1: the caller's prior (the hint)  */
    float bbox[4];                     /* ink box, document units           */
    float height;                      /* ink box height, document units    */

    /* where strokes start and end (document units): junctions of strokes
     * drawn from one point; none for an image */
    float stroke_ends[TM_GUESS_MAX_STROKE_ENDS][2];
    float stroke_dirs[TM_GUESS_MAX_STROKE_ENDS][2]; /* the way each leaves */
    int n_stroke_ends;                 /* ends 2i and 2i + 1: stroke i      */
    /* the strokes themselves, a cell between points: stroke i is points
     * [stroke_pt0[i], stroke_pt0[i] + stroke_npt[i]) (a limb thinning
     * merged with the body can be read back from its stroke) */
    float stroke_pts[TM_GUESS_MAX_STROKE_PTS][2];
    uint16_t stroke_pt0[TM_GUESS_MAX_STROKE_ENDS / 2], stroke_npt[TM_GUESS_MAX_STROKE_ENDS / 2];
    uint32_t n_stroke_pts;

    /* ---- grid ---- */
    int gw, gh;
    float ox, oy, cell;                /* cell (0,0) corner, cell size      */
    int radius[2];                     /* closing radius of each pass       */

    /* ---- work queue ---- */
    int stage, pass, changed;
    uint32_t units;                    /* work done in the current slice    */
    uint32_t max_slice_units, slices;  /* statistics                        */

    /* ---- scratch ---- */
    uint8_t ink[TM_GUESS_CELLS];
    uint8_t mask[TM_GUESS_CELLS];
    uint8_t tmp[TM_GUESS_CELLS];
    uint8_t mark[TM_GUESS_CELLS];
    uint16_t dt[TM_GUESS_CELLS];       /* chamfer distance, 3 per cell      */
    int16_t par[TM_GUESS_CELLS];       /* axis tree parent (-1: root)       */
    uint16_t hops[TM_GUESS_CELLS];
    float dist[TM_GUESS_CELLS];        /* path length from the head, cells  */
    float reach[TM_GUESS_CELLS];       /* longest path below a cell, cells  */
    float reach2[TM_GUESS_CELLS];      /* … through another child           */
    int16_t reach_child[TM_GUESS_CELLS];/* the child of the longest one     */
    uint16_t list[TM_GUESS_CELLS];     /* on cells (thinning), BFS order    */
    uint32_t n_list;
    uint16_t ends[TM_GUESS_MAX_ENDS];
    int n_ends;
    float path[TM_GUESS_MAX_PATH][2];
    uint16_t pcell[TM_GUESS_MAX_PATH];
    tm_guess_fit_t fit[2];
} tm_guess_t;

/* ---- sliced use (the station) ---------------------------------------------- */
/* Starts a guess on the strokes of frame frame_index of doc.  prior: the
 * hint's pose in document units, or NULL.  Cheap: no work is done. */
tm_guess_status_t tm_guess_begin(tm_guess_t *g, const tm_doc_t *doc, uint32_t frame_index,
                                 const float (*prior)[2]);
/* The same on a 300×300 grey image (255 = paper; one pixel is
 * TM_DOC_SIZE / 300 document units), e.g. a PNG sketch. */
tm_guess_status_t tm_guess_begin_image(tm_guess_t *g, const uint8_t *grey, int size,
                                       const float (*prior)[2]);
/* Runs work items until budget_units would be exceeded (at least one
 * runs).  Returns 1 when the guess is complete. */
int tm_guess_step(tm_guess_t *g, uint32_t budget_units);
/* Copies the result: every joint placed.  msg gets one sentence for the
 * person (which limbs are guesses, or what to do).  Returns the status. */
tm_guess_status_t tm_guess_result(const tm_guess_t *g, tm_sketch_skeleton_t *out, char *msg,
                                  size_t msg_size);

/* ---- one call ------------------------------------------------------------- */
/* begin + every step + result: what Guess skeleton does when the budget of
 * one frame does not matter (the CLI, tests). */
tm_guess_status_t tm_guess_skeleton(const tm_doc_t *doc, uint32_t frame_index,
                                    const float (*prior)[2], tm_guess_t *scratch,
                                    tm_sketch_skeleton_t *out, char *msg, size_t msg_size);

/* The default standing figure (no hint) fitted to an ink box x0, y0, x1,
 * y1: a side figure when the box is narrower than a third of its height. */
void tm_guess_default_prior(const float bbox[4], float out[TM_JOINT_COUNT][2]);

#endif
