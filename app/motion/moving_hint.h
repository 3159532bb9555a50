/* moving_hint.h — the computational core of the moving pose hint (design
 * §4.2, issue 5 parts 2–3): the sketch skeleton, per-bone scale factors
 * (paper eq. 1), matching the sketch against motion-capture frames over all
 * views and mirrors (eq. 2), and the next skeleton (Algorithm 1), in place
 * or travelling, N frames ahead.
 *
 * Coordinates: the sketch skeleton is in document units (y down, like the
 * clips' screen space, so no flip is needed).  Clips are tm_clip2d_t-shaped
 * (motion.h): root-centred 2D joints per frame and view, in metres, one
 * entry per animation frame at the project frame rate, so "the next frame"
 * is the next entry.
 *
 * tm_motion_set_t is a read-only view of clips (pointers and counts), so the
 * matcher works the same on malloc'd tm_clip2d_t data (tests, CLI) and on a
 * mapped database later; it owns nothing.
 *
 * Limits: TM_MOVING_HINT_MAX_CLIPS clips in a set.  No allocation, no global state;
 * every function works in the caller's structs.  Depends on skeleton.h,
 * motion.h (only for tm_clip2d_t in tm_motion_ref_from_clip2d) and libm. */
#ifndef TM_MOVING_HINT_H
#define TM_MOVING_HINT_H

#include <stdint.h>
#include "tm_config.h"

#include "io/motion_prep.h"
#include "skeleton.h"

/* A bone shorter than this fraction of its skeleton's height has no
 * reliable length (a shoulder seen from the side, a joint tapped twice):
 * its scale factor falls back to the ratio of the heights. */
#ifndef TM_MOVING_HINT_MIN_BONE_FRAC
#define TM_MOVING_HINT_MIN_BONE_FRAC 0.02f
#endif

#define TM_MOVING_HINT_STATUS_LIST(X)                                                \
    X(TM_MOVING_HINT_OK, "ok")                                                       \
    X(TM_MOVING_HINT_ERR_ARGUMENT, "bad argument")                                   \
    X(TM_MOVING_HINT_ERR_INCOMPLETE, "place every joint of the skeleton first")      \
    X(TM_MOVING_HINT_ERR_DEGENERATE, "the skeleton is too small; spread the joints") \
    X(TM_MOVING_HINT_ERR_NO_MOTION, "no motion of that kind in the database")

typedef enum {
#define TM_X(id, text) id,
    TM_MOVING_HINT_STATUS_LIST(TM_X)
#undef TM_X
} tm_moving_hint_status_t;

/* A sentence for the person (or a log line). */
const char *tm_moving_hint_status_text(tm_moving_hint_status_t status);

/* ---- sketch skeleton ------------------------------------------------------ */
/* The skeleton the visitor marked: joint j at joints[j], document units.
 * placed[j] is 1 once the joint has been tapped (the marking UI fills it). */
typedef struct {
    float joints[TM_JOINT_COUNT][2];
    uint8_t placed[TM_JOINT_COUNT];
} tm_sketch_skeleton_t;

/* 1 when every joint is placed. */
int tm_sketch_skeleton_complete(const tm_sketch_skeleton_t *s);
/* Height measure of the sketch (tm_skeleton_height in 2D). */
float tm_sketch_skeleton_height(const tm_sketch_skeleton_t *s);

/* ---- motion set ----------------------------------------------------------- */
/* One clip, read-only.  joints: [n_frames][n_views][TM_JOINT_COUNT][2],
 * root: [n_frames][n_views][2], yaw_deg: [n_views] (motion.h conventions). */
typedef struct {
    const char *name;
    const char *label;            /* walk, run, jump, ...                  */
    float fps;
    int n_frames, n_views;
    int mirrored;                 /* 1: left/right swapped (motion.h)      */
    float height;                 /* mean skeleton height, metres          */
    const float *yaw_deg;
    const float *joints;
    const float *root;
} tm_motion_ref_t;

typedef struct {
    const tm_motion_ref_t *clips;
    int n_clips;
} tm_motion_set_t;

/* Points ref at clip's arrays (the clip must outlive ref). */
void tm_motion_ref_from_clip2d(const tm_clip2d_t *clip, tm_motion_ref_t *ref);

static inline const float *tm_motion_ref_joints(const tm_motion_ref_t *c,
                                                int f, int v)
{
    return c->joints + ((long)f * c->n_views + v) * (TM_JOINT_COUNT * 2);
}

/* ---- eq. 1: bone scale factors -------------------------------------------- */
/* S_i = L_i^mocap / L_i^sketch and IS_i = L_i^sketch / L_i^mocap for bone i
 * (tm_skeleton_bones[i]) between a sketch pose and a mocap pose
 * ([TM_JOINT_COUNT][2] each).  A bone shorter than TM_MOVING_HINT_MIN_BONE_FRAC of
 * its skeleton's height (sketch_h, mocap_h) on either side gets the height
 * ratio instead (S = mocap_h / sketch_h), so no factor is 0 or infinite.
 * Returns TM_MOVING_HINT_ERR_DEGENERATE when a height is not positive. */
tm_moving_hint_status_t tm_moving_hint_bone_scale(const float *sketch, float sketch_h,
                                         const float *mocap, float mocap_h,
                                         float scale[TM_BONE_COUNT],
                                         float inv_scale[TM_BONE_COUNT]);

/* ---- eq. 2: matching ------------------------------------------------------- */
/* Coarse viewpoint classes for the UI. */
typedef enum {
    TM_MOVING_HINT_VIEW_FRONT,        /* |yaw| < 22.5°                              */
    TM_MOVING_HINT_VIEW_THREE_QUARTER,/* front three-quarter                        */
    TM_MOVING_HINT_VIEW_SIDE,
    TM_MOVING_HINT_VIEW_BACK_THREE_QUARTER,
    TM_MOVING_HINT_VIEW_BACK
} tm_moving_hint_view_class_t;

typedef struct {
    int clip;                      /* index into the set                   */
    int frame;                     /* best frame t                         */
    int view;                      /* view index within the clip           */
    int mirrored;                  /* that clip's mirrored flag            */
    float yaw_deg;                 /* that view's yaw                      */
    tm_moving_hint_view_class_t view_class;
    int facing_right;              /* 1: the figure faces screen right     */
    float cost;                    /* eq. 2 sum of joint distances, metres
                                    * of the matched frame                 */
    float cost_rel;                /* cost / (TM_JOINT_COUNT × height)     */
    float scale[TM_BONE_COUNT];    /* S_i at the match                     */
    float inv_scale[TM_BONE_COUNT];/* IS_i at the match (Algorithm 1)      */
    float height_ratio;            /* sketch height / mocap height         */
    long candidates;               /* frames × views considered            */
    long evaluated;                /* of those, summed to the end (unpruned) */
} tm_moving_match_t;

/* Finds the (clip, frame, view) of the motion labelled label (NULL: any)
 * whose root-centred joints are nearest to the sketch's scaled joints
 * (eq. 2).  The sketch is scaled per bone: each sketch bone vector times
 * S_i (eq. 1, computed against the frame being compared) and chained from
 * the root, so only the bones' directions decide and the mocap frame's own
 * lengths apply — a uniformly scaled, moved copy of a mocap frame matches
 * it with cost 0.  The sum is compared relative to each frame's 2D
 * height (TM_MOVING_HINT_SCALE_FREE in moving_hint.c; 0: in metres, as published),
 * so a frame that projects small (a crouch seen from the front) does not
 * win by its size.  Every view of every clip is tried (mirrored clips are
 * clips of their own in the set).  The search is exact: a candidate is
 * dropped as soon as its partial sum (legs first, which move most) reaches
 * the best full sum so far.  The last frame of a clip is skipped when the
 * clip has more than one frame, since it has no next frame.
 * Limitation (of eq. 1 itself): scaling every bone to the mocap length
 * removes the sketch's bone lengths, so frames that differ only in
 * projected lengths (a walk seen from the front or back: the legs swing
 * towards the camera) fit equally; the first of equal costs wins. */
tm_moving_hint_status_t tm_moving_hint_match(const tm_motion_set_t *set,
                                    const char *label,
                                    const tm_sketch_skeleton_t *sketch,
                                    tm_moving_match_t *out);

/* The class of a view yaw (degrees; 0 = front, 90 = side). */
tm_moving_hint_view_class_t tm_moving_hint_view_class(float yaw);
const char *tm_moving_hint_view_name(tm_moving_hint_view_class_t view_class);

/* ---- Algorithm 1: next skeleton ------------------------------------------- */
/* What happens at the clip's last frame:
 *   STOP  the pose holds (no bone or root change) — safe for any clip;
 *   WRAP  the clip loops: the step after frame n−1 goes to frame 0, using
 *         the change from frame n−1 to frame 0.  Meant for clips cut to
 *         whole cycles (a walk loop); on other clips it jumps. */
typedef enum { TM_MOVING_HINT_END_STOP = 0, TM_MOVING_HINT_END_WRAP } tm_moving_hint_end_t;

typedef struct {
    int travel;          /* 1: move the root along the clip's trajectory   */
    tm_moving_hint_end_t end;
} tm_moving_hint_options_t;

/* One step of Algorithm 1: from mocap frame t of the matched clip/view to
 * frame t + 1.  For each bone root outwards,
 *     b'_i = b_i + IS_i · (m_i(t+1) − m_i(t)),    J'_child = J'_parent + b'_i
 * where b_i is the sketch bone vector and m_i the mocap bone vector.  The
 * root stays (in place) or moves by the clip's root step times the height
 * ratio (travel).  cur and out may be the same struct.  Returns the new
 * mocap frame index (t + 1, 0 after a wrap, t when stopped at the end). */
int tm_moving_hint_next(const tm_motion_set_t *set, const tm_moving_match_t *m,
                        int t, const tm_moving_hint_options_t *opt,
                        const tm_sketch_skeleton_t *cur,
                        tm_sketch_skeleton_t *out);

/* n frames ahead (n ≤ TM_MOVING_HINT_PREDICT_MAX) by iterating the step above from
 * the matched frame: out[k] is the skeleton k + 1 frames after sketch.
 * Returns the number written (n, or 0 on a bad argument). */
int tm_moving_hint_predict(const tm_motion_set_t *set,
                           const tm_moving_match_t *m,
                           const tm_sketch_skeleton_t *sketch,
                           const tm_moving_hint_options_t *opt, int n,
                           tm_sketch_skeleton_t *out);

#endif
