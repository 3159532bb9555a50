/* moving_hint.h — the computational core of the moving pose hint (design
 * §4.2): the sketch skeleton, per-bone scale factors (paper eq. 1), the
 * view read from a drawn skeleton, matching the sketch against
 * motion-capture frames over all views and mirrors (eq. 2; with the
 * previous frame's skeleton too, a two-frame window), and the next
 * skeleton — by default each drawn bone turned by the mocap bone's change
 * of angle from the drawn anchor (moving_follow.c), or the paper's
 * Algorithm 1 — in place or travelling, N frames ahead.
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
/* Frames ahead the blend of predictors is fitted for (moving_blend.c). */
#ifndef TM_MOVING_HINT_BLEND_K
#define TM_MOVING_HINT_BLEND_K 4
#endif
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
    /* Filled by tm_moving_hint_measure_clips (0 = not measured: the next
     * pose then measures on the fly, which costs more at a clip's end). */
    int measured;
    int loop;                     /* tm_moving_hint_loop_frame, or −1     */
    int live_end;                 /* last frame before the clip slows to a
                                   * rest at its end (n_frames − 1 if it
                                   * does not)                             */
    int label_loops;              /* 1: some clip of the same label loops */
    float pace;                   /* mean step of the clip's faster half
                                   * (moving_clips.c: where a cyclic
                                   * motion stops or turns inside a clip) */
    /* Filled by tm_moving_hint_mark_misread ([n_views][n_frames], then
     * [n_views] masks; NULL: not marked): 1 + the view
     * (tm_moving_hint_sketch_view_t) a frame's own skeleton reads as where
     * that reading is sure and rules the frame's view out, else 0 — the
     * poses whose view the reading gets wrong, which the coarse search
     * samples in views it otherwise skips; a view's mask has bit g set
     * when some frame of it reads as g so. */
    const uint8_t *misread;
    /* Filled by the blend's fit (moving_blend.c; blend_n 0: not fitted,
     * the captures' prediction as it is): frame k's prediction with the
     * previous frame is the drawn pose + blend[k−1][0] × the captures'
     * change + blend[k−1][1] × the seen step carried on k frames, the
     * same for every clip of a label. */
    int blend_n;
    float blend[TM_MOVING_HINT_BLEND_K][2];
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

/* The view a drawn figure shows, read from the skeleton itself
 * (tm_moving_hint_sketch_view): limbs spread left and right of the trunk
 * are a front or back view — front when the character's own left joints
 * (as marked) are on screen right — and overlapping arms, or arms and legs
 * swinging to opposite sides (a walk seen from the side), a side view. */
typedef enum {
    TM_MOVING_HINT_SKETCH_UNSURE = 0,
    TM_MOVING_HINT_SKETCH_FRONT,
    TM_MOVING_HINT_SKETCH_BACK,
    TM_MOVING_HINT_SKETCH_SIDE
} tm_moving_hint_sketch_view_t;

typedef struct {
    tm_moving_hint_sketch_view_t view;      /* best guess (UNSURE: no lean at all)  */
    int unsure;                    /* 1: the features barely decide        */
    float arm, leg;                /* signed spreads (left − right, across
                                    * the trunk, × 1/height; > 0: left on
                                    * screen right)                        */
    float asym;                    /* mean |left + right offset| of elbows,
                                    * wrists, knees, ankles, × 1/height: 0
                                    * for a mirror-symmetric figure        */
} tm_moving_hint_view_guess_t;

/* Reads the view from a complete sketch skeleton (see above).  The arm
 * spread is the mean over shoulder, elbow and wrist of the left joint's
 * offset from the trunk line (root → neck) minus the right one's, the leg
 * spread the same over hip, knee and ankle, both divided by the height:
 *   |arm| < TM_MOVING_HINT_SPREAD_ARM                → SIDE (arms overlap);
 *   arm and leg beyond their thresholds with opposite signs → SIDE
 *                                             (counter-swinging limbs);
 *   |leg| < TM_MOVING_HINT_SPREAD_LEG_OVERLAP         → SIDE, unsure (legs on one
 *                                             line, arms swinging);
 *   otherwise arm > 0 → FRONT, arm < 0 → BACK.
 * unsure is also set when |arm| is under 1.2× its threshold for FRONT and
 * BACK, within 2× of it for SIDE, and for the counter-swing rule when the
 * legs barely pass theirs.  A three-quarter figure reads as FRONT or BACK
 * (its limbs spread less); the matcher then finds the yaw. */
#ifndef TM_MOVING_HINT_SPREAD_ARM
#define TM_MOVING_HINT_SPREAD_ARM 0.05f
#endif
#ifndef TM_MOVING_HINT_SPREAD_LEG
#define TM_MOVING_HINT_SPREAD_LEG 0.05f
#endif
#ifndef TM_MOVING_HINT_SPREAD_LEG_OVERLAP
#define TM_MOVING_HINT_SPREAD_LEG_OVERLAP 0.015f
#endif
tm_moving_hint_view_guess_t tm_moving_hint_sketch_view(const tm_sketch_skeleton_t *s);
/* 1 when a view of yaw (degrees) agrees with a sketch view guess: FRONT
 * takes |yaw| ≤ 45° (front and front three-quarter), BACK the same around
 * 180°, SIDE every view but the straight front and back; UNSURE all. */
int tm_moving_hint_view_fits(tm_moving_hint_sketch_view_t guess, float yaw_deg);
const char *tm_moving_hint_sketch_view_name(tm_moving_hint_sketch_view_t v);
/* Marks the misread frames of clips[0..n) (tm_motion_ref_t misread) in
 * pool (cap bytes, one per frame and view and one per view); a clip that does not fit is
 * left unmarked (misread NULL).  Returns the bytes used.  Start-up work:
 * one view reading per frame and view. */
long tm_moving_hint_mark_misread(tm_motion_ref_t *clips, int n, uint8_t *pool, long cap);
/* The same for one clip, into pool (cap bytes left): the bytes used, 0
 * when it does not fit (left unmarked). */
long tm_moving_hint_mark_clip(tm_motion_ref_t *c, uint8_t *pool, long cap);
/* Its parts, for a caller that marks a clip a few views at a time: the
 * bytes a clip's marks take (0: nothing to mark), and views [v0, v1) of
 * them written into pool (the clip's misread is the caller's to set once
 * every view is written). */
long tm_moving_hint_mark_clip_size(const tm_motion_ref_t *c);
void tm_moving_hint_mark_views(const tm_motion_ref_t *c, uint8_t *pool, int v0, int v1);

/* The matches the default next pose averages over (kNN regression): the
 * best frame of each of up to TM_MOVING_HINT_NEAR_MAX clips of the label, best
 * first, with eq. 2's cost (view factor included).  A prediction from one
 * match copies that capture's own quirks; the mean change of several
 * near-equal matches is the motion they share, and where they disagree
 * (a gesture that may go either way, or hold) it moves less. */
#ifndef TM_MOVING_HINT_NEAR_MAX
#define TM_MOVING_HINT_NEAR_MAX 8
#endif
/* A near match's weight is exp(−(cost − best) / (best + NEAR_EPS)) (eq. 2's
 * relative units: a sum over the joints of distances over the frame's
 * height); under NEAR_WMIN it does not count, so the matcher need not
 * look further than where the weight reaches it. */
#ifndef TM_MOVING_HINT_NEAR_EPS
#define TM_MOVING_HINT_NEAR_EPS 0.05f
#endif
#ifndef TM_MOVING_HINT_NEAR_WMIN
#define TM_MOVING_HINT_NEAR_WMIN 0.05f
#endif
typedef struct {
    int clip, frame, view;
    float cost;                    /* eq. 2, relative to the frame's height,
                                    * times the view factor              */
} tm_moving_near_t;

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
    tm_moving_hint_view_guess_t sketch_view;/* the view read from the skeleton     */
    int view_unsure;               /* 1: say "unsure" — the guess barely
                                    * decides, or no view it allows fitted */
    int with_prev;                 /* 1: matched with the previous frame's
                                    * skeleton (tm_moving_hint_match2)    */
    float motion[TM_JOINT_COUNT][2];/* with_prev: the drawn root-centred
                                    * motion prev → sketch (document units) */
    float tempo;                   /* with_prev: the drawn motion's pace
                                    * over the matched clip's at the
                                    * frame; 1 otherwise (the cursor
                                    * measures its rate against its near
                                    * matches' mean step)               */
    int n_near;                    /* near[0] is (clip, frame, view) above */
    tm_moving_near_t near[TM_MOVING_HINT_NEAR_MAX];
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
 * clips of their own in the set).  A candidate is dropped as soon as its
 * partial sum (legs first, which move most) reaches the bound so far; the
 * search is exact up to TM_MOVING_HINT_COARSE_MAX frames × views of the
 * label, coarse to fine beyond (tm_moving_hint_match2).  The last frame of a clip is skipped when the
 * clip has more than one frame, since it has no next frame.
 * Views that disagree with the view read from the sketch skeleton
 * (tm_moving_hint_sketch_view) have eq. 2's cost multiplied (by
 * TM_MOVING_HINT_VIEW_FACTOR when the reading is sure, less when not; see
 * moving_hint.c), so a drawn figure keeps to its own view unless another
 * fits several times better; an exact copy of a frame is still found.
 * The best frame of each of the next-best clips (up to
 * TM_MOVING_HINT_NEAR_MAX, none that would weigh under
 * TM_MOVING_HINT_NEAR_WMIN) goes to out->near for the default next pose;
 * searching for them prunes less than for the best alone.
 * Limitation (of eq. 1 itself): scaling every bone to the mocap length
 * removes the sketch's bone lengths, so frames that differ only in
 * projected lengths (a walk seen from the front or back: the legs swing
 * towards the camera) fit equally; the first of equal costs wins. */
tm_moving_hint_status_t tm_moving_hint_match(const tm_motion_set_t *set,
                                    const char *label,
                                    const tm_sketch_skeleton_t *sketch,
                                    tm_moving_match_t *out);

/* The same with the previous frame's skeleton when the visitor's
 * animation has one (prev; NULL or incomplete: as tm_moving_hint_match):
 * eq. 2 over a two-frame window, the pose plus the distance between the
 * drawn root-centred motion prev → sketch (scaled to the frame) and the
 * frame's own step into it (TM_MOVING_HINT_MOTION_WEIGHT in
 * moving_hint.c).  One pose says where a figure is in a motion but not
 * which way it goes nor how fast: an arm rising or falling, a walk
 * forwards or backwards, a stand before a bow or after it; its motion
 * does.  The result says so (with_prev), and the default next pose then
 * goes on from the matched frame as it is (no replay of a clip's start;
 * see tm_moving_hint_cursor_t).
 * Both search a label of more than TM_MOVING_HINT_COARSE_MAX frames ×
 * views coarse to fine (moving_hint.c): the result is then the best of
 * the frames next to the best samples, not always the exact best. */
tm_moving_hint_status_t tm_moving_hint_match2(const tm_motion_set_t *set, const char *label,
                                              const tm_sketch_skeleton_t *sketch,
                                              const tm_sketch_skeleton_t *prev, tm_moving_match_t *out);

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

/* How the motion's change of pose reaches the drawn skeleton:
 *   ANGLE (default)  each drawn bone turns by the mocap bone's change of
 *                    angle since the matched frame and takes the mocap
 *                    bone's change of projected length (foreshortening),
 *                    bounded; the pose is computed from the drawn anchor,
 *                    so a drawn arm keeps its own direction and length as
 *                    its starting point (moving_follow.c);
 *   PAPER            Algorithm 1 as published: each mocap bone's vector
 *                    change, inverse-scaled, is added to the drawn bone. */
typedef enum { TM_MOVING_HINT_METHOD_ANGLE = 0, TM_MOVING_HINT_METHOD_PAPER } tm_moving_hint_method_t;

typedef struct {
    int travel;          /* 1: move the root along the clip's trajectory   */
    tm_moving_hint_end_t end;     /* PAPER only: what happens at the clip's end; the
                          * ANGLE method decides by measuring the clip     */
    tm_moving_hint_method_t method;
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

/* n frames ahead (n ≤ TM_MOVING_HINT_PREDICT_MAX) from the matched frame: out[k] is
 * the skeleton k + 1 frames after sketch, by opt->method (NULL options:
 * in place, ANGLE) — ANGLE through a cursor (below), PAPER by iterating the
 * step above.  Returns the number written (n, or 0 on a bad argument). */
int tm_moving_hint_predict(const tm_motion_set_t *set,
                           const tm_moving_match_t *m,
                           const tm_sketch_skeleton_t *sketch,
                           const tm_moving_hint_options_t *opt, int n,
                           tm_sketch_skeleton_t *out);

/* ---- the default method: angle change from the drawn anchor ----------------- */
/* Bounds of a drawn bone's length, as a ratio of its drawn length.  In a
 * side view the limbs swing in the picture plane, so foreshortening there
 * is small and a shorter bone is a matching error: [SIDE_MIN, MAX].  In
 * front, back and three-quarter views a leg swinging towards the camera
 * really shortens; the floor only keeps a bone from collapsing to a point. */
#ifndef TM_MOVING_HINT_LEN_MAX
#define TM_MOVING_HINT_LEN_MAX 1.15f
#endif
#ifndef TM_MOVING_HINT_LEN_SIDE_MIN
#define TM_MOVING_HINT_LEN_SIDE_MIN 0.6f
#endif
#ifndef TM_MOVING_HINT_LEN_FLOOR
#define TM_MOVING_HINT_LEN_FLOOR 0.3f
#endif

/* Where the ANGLE method stands in a motion: per track (one capture
 * followed; the cursor below averages several).  The anchor is the drawn
 * skeleton and the matched clip/view/frame t0; every output pose is made
 * from the anchor and this state only:
 *   bone i's direction = drawn direction turned by ang[i] (the mocap bone's
 *     unwrapped change of angle since t0; a step counts less while the
 *     mocap bone is foreshortened below 65 % of lref[i], and not at all
 *     under 30 %, since its projected angle is then mostly noise),
 *   its length = drawn length × clamp((|m_i(t)| + soft[i]) / len0[i], lo,
 *     hi) — 1 at t0, the mocap bone's own change of projected length
 *     (the neck→head bone keeps its drawn length, so a head circle stays
 *     round),
 *   the root = anchor root + root[] (travel; 0 in place).
 * A cyclic clip (measured: tm_moving_hint_loop_frame) continues past its
 * last frame into its best-matching earlier frame j; a clip that ends in
 * motion without looping (a walk segment cut mid-stride), or that slows to
 * a rest while other clips of its label loop (a walk that stops: it goes
 * on from its live end), continues into the best-matching frame of another
 * clip of the same label (clip changes).  On a cyclic motion a track also
 * leaves its clip where the clip's cycle stops or turns round (live), for
 * a frame of another clip with a cycle ahead.
 * Either way ang and len0 are re-based there (the change j → j+1 is added,
 * len0 takes the ratio |m(j)| / |m(last)|), so the pose goes on without a
 * jump.  A one-shot clip (one that comes to rest) plays to its end and then
 * holds (settled = 1).  A clip that does not loop, matched in its last
 * TM_MOVING_HINT_PLAY_MIN frames (a standing figure fits the pose a jump lands in),
 * starts instead where the clip's motion begins (two frames before the
 * first whose mean joint speed passes twice TM_MOVING_HINT_LOOP_REST) when the rest
 * before it is near the matched pose, else at the earlier frame nearest
 * the matched pose (t0 moves there), so the motion plays through first —
 * unless the match saw the figure's motion (with_prev: the previous
 * frame's skeleton), which tells a stand before a motion from one after
 * it: the clip then goes on from the matched frame. */
/* One capture the cursor follows: where it stands in its clip and the
 * change of each bone since its own matched frame t0. */
typedef struct {
    int clip, view, t0;            /* clip: the one playing now            */
    int t;                         /* mocap frame of the last output pose  */
    int loops;                     /* times the clip continued past its end */
    int settled;                   /* 1: a one-shot clip ended; pose holds */
    int live;                      /* a cyclic motion's clip is left after
                                    * this frame, where its cycle stops or
                                    * turns (moving_follow.c)            */
    float ang[TM_BONE_COUNT];
    float len0[TM_BONE_COUNT];     /* |m_i(t0)| + soft[i], re-based at loops */
    float soft[TM_BONE_COUNT];     /* softening: a bone foreshortened at t0
                                    * does not make the ratio blow up    */
    float lref[TM_BONE_COUNT];     /* longest projection of the bone at t0
                                    * over the clip's views              */
} tm_moving_hint_track_t;

/* The pose is the weighted mean of the tracks' changes (angles and length
 * ratios): track 0 follows the match itself, the others the match's near
 * list (tm_moving_near_t), weighted by exp(−(cost − best) / (best +
 * TM_MOVING_HINT_NEAR_EPS)), so matches as good as the best count fully
 * and an exact frame has its own motion alone.  On a cyclic motion the
 * weights also count how the tracks' motion agrees with track 0's (phases
 * must not cancel); on a one-shot gesture the mean change is damped by the
 * tracks' agreement (damp; moving_follow.c).  Over a long animation the
 * captures drift out of phase (their cycles differ), so the others'
 * weights and the damping fade out over TM_MOVING_HINT_NEAR_FADE frames
 * and the best match carries the motion on.  A cyclic motion's frame that
 * would not change the drawn figure visibly takes up to
 * TM_MOVING_HINT_MIN_STEP_MAX more mocap frames (a slow shuffle).
 * The fields clip … settled repeat track 0's for the caller. */
typedef struct {
    tm_sketch_skeleton_t anchor;
    int clip, view, t0;            /* track 0's                            */
    int t;
    int k;                         /* output frames made since the anchor */
    int loops;
    int settled;
    float lo, hi;                  /* length bounds for the matched view   */
    float height_ratio;            /* sketch height / mocap frame height   */
    float root[2];
    int as_matched;                /* the match saw the figure's motion
                                    * (with_prev): no replay of a clip's
                                    * start, a stop in the matched clip
                                    * plays through, no extra frames     */
    float rate, phase;             /* mocap frames per output frame (the
                                    * visitor's tempo, with the previous
                                    * frame; else 1) and the fraction of
                                    * a frame the pose stands past t     */
    float damp;                    /* one-shot gestures: the share of the
                                    * mean change shown, the agreement of
                                    * the tracks (1: all move alike)     */
    int has_seen;                  /* with_prev: seen holds the figure's
                                    * root-centred motion prev → anchor */
    float seen[TM_JOINT_COUNT][2];
    float seen_fit;                /* the share of seen the captures' mean
                                    * step explains (R^2; 0 unknown)   */
    int blend_n;                   /* with_prev: the matched label's fitted
                                    * blend (tm_motion_ref_t blend), else 0 */
    float blend[TM_MOVING_HINT_BLEND_K][2];
    int n_tracks;
    float weight[TM_MOVING_HINT_NEAR_MAX];
    tm_moving_hint_track_t track[TM_MOVING_HINT_NEAR_MAX];
} tm_moving_hint_cursor_t;

/* Starts a cursor at the match m with anchor (the drawn skeleton).
 * Returns 0, or −1 on a bad argument. */
int tm_moving_hint_cursor_start(const tm_motion_set_t *set,
                                const tm_moving_match_t *m,
                                const tm_sketch_skeleton_t *anchor,
                                tm_moving_hint_cursor_t *cur);
/* One animation frame on: advances the cursor and writes its pose to out.
 * Returns the mocap frame now shown, or −1 on a bad argument. */
int tm_moving_hint_cursor_step(const tm_motion_set_t *set, tm_moving_hint_cursor_t *cur,
                               int travel, tm_sketch_skeleton_t *out);

/* The frame where a clip goes on after its last frame when the clip is
 * cyclic, measured on the clip itself (views 0 and a quarter turn, so depth
 * counts): the earlier frame j (at least TM_MOVING_HINT_LOOP_GAP frames before the
 * end) whose pose and velocity are nearest the last frame's, accepted when
 * the mean joint distance is under TM_MOVING_HINT_LOOP_DIST of the clip's height and
 * the clip moves at its end and all through the loop (a one-shot motion
 * comes to rest; a series of jumps rests between them).
 * Returns j, or −1 for a one-shot clip. */
int tm_moving_hint_loop_frame(const tm_motion_ref_t *c);

/* Measures every clip once (loop, live_end, label_loops above), at
 * start-up: a walk segment that slows to a stop is left at its live end
 * for the best-matching frame of the label's other clips, since a walk
 * never stops on its own; a one-shot label's clips play to their rest. */
void tm_moving_hint_measure_clips(tm_motion_ref_t *clips, int n);

/* ---- the fitted blend of predictors (moving_blend.c) ------------------------
 * With the previous frame's skeleton three guesses of frame k exist: the
 * captures' change of pose (the default next pose above), the figure's
 * own step carried on (the velocity baseline) and no change (still).
 * Which to trust how much differs by motion and horizon (a steady gait:
 * the captures; a gesture whose captures move at other times: less of
 * them, more of the seen step), so the data decide: per label and frame
 * k ≤ TM_MOVING_HINT_BLEND_K the prediction is
 *     drawn + a_k · (captures' pose − drawn) + b_k · k · g · (drawn − prev)
 * (root-centred; g = seen_fit³, the share of the seen step the captures
 * explain, so a step that is mostly tap noise counts little; b_k·g at
 * most 1: the step is never carried on faster than it was drawn), with
 * (a_k, b_k) minimising the mean joint distance to the true frames over
 * samples of the label's own clips, each matched against the clips of
 * the other sources (leave one source out; a clip's source is its name
 * up to the first space: the file it was cut from, mirrors included).
 * Still and velocity lie inside the span, so in-sample the blend does no
 * worse than either.  Beyond k = BLEND_K the coefficients return to the
 * captures' motion over TM_MOVING_HINT_NEAR_FADE frames.  Both a_k and
 * b_k are kept ≥ 0: neither guess is ever taken backwards (a seen step
 * reversed, like a capture's motion reversed, is a timing that does not
 * carry over from one capture to another).  A label with one source
 * cannot be fitted and borrows the pool of the fitted labels
 * (tm_moving_blend_pool). */
#ifndef TM_MOVING_HINT_BLEND_SAMPLES
#define TM_MOVING_HINT_BLEND_SAMPLES 256  /* training sketches per label        */
#endif
typedef struct {
    tm_motion_ref_t *clips;
    int n_clips;
    int label;                     /* first clip of the label being fitted */
    int next;                      /* its next sample                       */
    int n_samples;                 /* samples taken                         */
    int fold[TM_MOVING_HINT_BLEND_SAMPLES];   /* each sample's source, as a
                                    * fold of the coefficients' own check */
    double cv[TM_MOVING_HINT_BLEND_K][3];   /* the models' errors on the folds */
    float coef[TM_MOVING_HINT_BLEND_K][2];
    double pool_sum[TM_MOVING_HINT_BLEND_K][2];  /* fitted labels' coefficients summed */
    int pool_n;                    /* labels fitted                         */
    tm_motion_ref_t sub[TM_MOVING_HINT_MAX_CLIPS];  /* the other sources   */
    /* per frame ahead, a row per sample and non-root joint, in heights */
    float dm[TM_MOVING_HINT_BLEND_K][TM_MOVING_HINT_BLEND_SAMPLES * (TM_JOINT_COUNT - 1)][2]; /* captures − drawn */
    float dv[TM_MOVING_HINT_BLEND_K][TM_MOVING_HINT_BLEND_SAMPLES * (TM_JOINT_COUNT - 1)][2]; /* k·g·seen step    */
    float y[TM_MOVING_HINT_BLEND_K][TM_MOVING_HINT_BLEND_SAMPLES * (TM_JOINT_COUNT - 1)][2];  /* truth − drawn    */
} tm_moving_blend_fit_t;

/* Starts fitting the blend of clips[0..n) (measured first:
 * tm_moving_hint_measure_clips); every clip's blend is cleared. */
void tm_moving_blend_fit_begin(tm_moving_blend_fit_t *fit, tm_motion_ref_t *clips, int n);
/* One piece of the work: a training sample (a match and 4 frames), or a
 * piece of a label's solve (one model fitted without one fold).  Which predictors count is decided
 * by the data too: the captures as they are, a_k alone, or a_k and b_k,
 * whichever predicts the samples of each source best when fitted on the
 * other sources' (TM_MOVING_HINT_BLEND_FOLDS groups of sources), so a
 * coefficient that does not carry over from one capture to another (the
 * seen step four frames on, for a wave whose pace differs by person) is
 * left out.  1 while work is left, 0 when every label is fitted. */
#ifndef TM_MOVING_HINT_BLEND_FOLDS
#define TM_MOVING_HINT_BLEND_FOLDS 6
#endif
int tm_moving_blend_fit_step(tm_moving_blend_fit_t *fit);
/* Both at once. */
void tm_moving_blend_fit(tm_moving_blend_fit_t *fit, tm_motion_ref_t *clips, int n);
/* The pool: the mean of the fitted labels' coefficients, each label
 * counted once (an empirical prior: what a motion's blend is, not knowing
 * which motion).  A label that cannot be fitted (one source, so no
 * sketch of it can be matched against another capture) borrows it: the
 * last step of the fit lends it to every clip left unfitted, when two
 * labels or more are pooled (one label's mean is that label).  Returns the
 * number of labels pooled; with none, pool is the captures as they are. */
int tm_moving_blend_pool(const tm_moving_blend_fit_t *fit, float pool[TM_MOVING_HINT_BLEND_K][2]);
/* pool onto every clip of clips[0..n) whose blend_n is 0; returns how
 * many. */
int tm_moving_blend_lend(tm_motion_ref_t *clips, int n, const float pool[TM_MOVING_HINT_BLEND_K][2]);
/* The coefficients (a, b) minimising sum_i |y_i − a·dm_i − b·dv_i| over n
 * 2D residuals (iteratively reweighted least squares); (1, 0) when the
 * data cannot decide.  a is kept ≥ 0 (the captures' motion never runs
 * backwards). */
void tm_moving_blend_solve(const float (*dm)[2], const float (*dv)[2], const float (*y)[2], int n,
                           float *a, float *b);

#endif
