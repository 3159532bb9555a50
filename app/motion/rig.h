/* rig.h — binding a frame's strokes to the sketch skeleton and deforming
 * them to a new skeleton (design §4.2).
 *
 * Automatic rigging: every pen sample and every Bézier control point of a
 * stroke is bound to at most two bones — the nearest bone and the nearest of
 * the bones that share a joint with it — with weights w ∝ 1/(d² + ε²)²
 * (inverse distance to the 4th power, ε = TM_RIG_EPS_FRAC of the skeleton
 * height), normalised to sum to one; a second bone weighing under
 * TM_RIG_SNAP is dropped (invisible, and it halves that point's cost).  So a point near a joint shares that
 * joint's two bones, a point along a limb follows that limb, and a hand
 * resting on a thigh still follows the forearm, not the thigh.  A stroke
 * keeps to one limb: its points bind only to the chain (trunk, an arm, a
 * leg) of the bone that carries most of the stroke and the bones sharing a
 * joint with that chain, so a leg drawn over the other leg follows one of
 * them, and a closed stroke around the head joint (the head's outline)
 * counts as the head's even where raised arms pass nearer.  A stroke with
 * a manual binding (tm_stroke_t.bone ≥ 0) is bound rigidly to it.
 *
 * Binding (paper eq. 3): B_k = R(θ_k)·T(−J_p), the frame of bone k with its
 * parent joint J_p at the origin and the bone along +Y, where R(θ_k) turns
 * the bone direction u onto +Y: R = [[u_y, −u_x], [u_x, u_y]].  The new bone
 * frame M_k = T(J'_p)·R(θ'_k)⁻¹.  A point moves to Σ_k w_k M_k S_k B_k p
 * (linear blend skinning in 2D), where S_k stretches the part of the point
 * along the bone: in bone coordinates y' = y·L'/L for 0 ≤ y ≤ L, y + L' − L
 * beyond the child joint, y behind the parent joint — so a point at the
 * child joint lands on the new child joint and limbs stay joined.
 *
 * Memory: a tm_rig_t is one fixed block (~5.3 MB at the defaults) with room
 * for TM_MAX_FRAME_STROKES strokes and TM_RIG_MAX_POINTS points, 20 bytes a
 * point: its bones and weight, and its coordinates in both bones' frames
 * (B_k p of eq. 3, computed once at binding, so deforming a point is only
 * M_k S_k of the new pose).  Deformed strokes are written straight into the
 * document's arenas (tm_doc_stroke_reserve).  Nothing allocates.
 * Depends on doc.h, skeleton.h, moving_hint.h (tm_sketch_skeleton_t), libm. */
#ifndef TM_RIG_H
#define TM_RIG_H

#include <stdint.h>

#include "doc/doc.h"
#include "moving_hint.h"
#include "skeleton.h"
#include "tm_config.h"

#ifndef TM_RIG_SNAP
#define TM_RIG_SNAP (1.0f / 256.0f)   /* lighter second bones are dropped   */
#endif
#ifndef TM_RIG_EPS_FRAC
#define TM_RIG_EPS_FRAC 0.01f         /* weight softening, × skeleton height */
#endif
/* Control points of one stroke: a fit gives at most 3 per sample pair + 1. */
#define TM_RIG_MAX_STROKE_CURVE (3u * TM_MAX_STROKE_SAMPLES + 1u)
/* dst_index of tm_rig_deform_frame: make a new frame after the source. */
#define TM_RIG_NEW_FRAME UINT32_MAX

typedef enum {
    TM_RIG_OK = 0,
    TM_RIG_ERR_ARGUMENT,   /* bad frame index, bone index or skeleton     */
    TM_RIG_ERR_FULL,       /* more points than TM_RIG_MAX_POINTS          */
    TM_RIG_ERR_DOC         /* the document is full; see *doc_status       */
} tm_rig_status_t;

/* One bound point: bones bone[0] and bone[1] (equal when rigid) with
 * weights w/65535 and 1 − w/65535 — they sum to one by construction. */
typedef struct {
    uint8_t bone[2];
    uint16_t w;
} tm_rig_point_t;

typedef struct {
    tm_stroke_id_t id;
    uint32_t off;                  /* first point in tm_rig_t.points      */
    uint32_t n_samples, n_curve;   /* samples first, then control points  */
    int16_t bone;                  /* manual binding, or TM_STROKE_RIG_AUTO */
    uint8_t dominant;              /* bone with the most weight (Rig view) */
} tm_rig_stroke_t;

/* A bound point's coordinates in its bones' frames (eq. 3):
 * (x0, y0) = B_bone[0] p and (x1, y1) = B_bone[1] p. */
typedef struct {
    float x0, y0, x1, y1;
} tm_rig_local_t;

typedef struct {
    float bind[TM_JOINT_COUNT][2]; /* the skeleton the strokes are bound to */
    float eps;                     /* weight softening, document units     */
    uint32_t frame_index;          /* the frame that was rigged            */
    uint32_t n_strokes, n_points;
    tm_rig_stroke_t strokes[TM_MAX_FRAME_STROKES];
    tm_rig_point_t points[TM_RIG_MAX_POINTS];
    tm_rig_local_t local[TM_RIG_MAX_POINTS];  /* B_k p of each point's bones */
    /* scratch for deformation: the source frame's ids */
    tm_stroke_id_t tmp_ids[TM_MAX_FRAME_STROKES];
} tm_rig_t;

/* Weights of one point (x, y) against the joints (automatic rule above).
 * eps: softening distance (document units, > 0). */
tm_rig_point_t tm_rig_point_weights(const float joints[TM_JOINT_COUNT][2],
                                    float eps, float x, float y);

/* Binds every stroke of frame frame_index to skel (which must be
 * complete). */
tm_rig_status_t tm_rig_bind_frame(tm_rig_t *rig, const tm_doc_t *doc,
                                  uint32_t frame_index,
                                  const tm_sketch_skeleton_t *skel);

/* Manual rig mode: re-attaches the stroke at position pos of the rigged
 * frame to bone (0..TM_BONE_COUNT−1), or back to automatic with
 * TM_STROKE_RIG_AUTO.  Sets tm_stroke_t.bone in the document (the binding
 * travels with the stroke into the frames made from it) and rebinds its
 * points in the rig. */
tm_rig_status_t tm_rig_attach_stroke(tm_rig_t *rig, tm_doc_t *doc,
                                     uint32_t pos, int bone);

/* The bone that carries most of the stroke at position pos (its manual
 * bone if it has one), for colouring strokes by bone; −1 if no such
 * stroke. */
int tm_rig_stroke_dominant_bone(const tm_rig_t *rig, uint32_t pos);

/* Per-bone transforms from the bind skeleton to a new one (eq. 3 with the
 * stretch); a point is moved by tm_rig_deform_point.  With B_k the binding
 * matrix, the bone-frame point is (lx, ly) = B_k p and the stretch is
 *   ly' = ly + s_k · clamp(ly, 0, L_k),   s_k = L'_k / L_k − 1
 * (the part between the joints scales, what lies beyond the child joint
 * shifts, what lies behind the parent joint stays); then
 *   M_k S_k B_k p = J'_p + lx · c0_k + ly' · c1_k
 * with c0_k, c1_k the columns of R(θ'_k)⁻¹: c0 = (v_y, −v_x), c1 = (v_x, v_y)
 * for the new bone direction v.  Rigged points carry (lx, ly) from binding
 * (tm_rig_local_t), so a bone costs a clamp and three multiply-adds. */
typedef struct {
    /* per bone: J'_p x, y; c0 x, y; c1 x, y; s_k; L_k */
    float frame[TM_BONE_COUNT][8];
    float bind[TM_BONE_COUNT][6];   /* B_k, 2×3 row-major (lx row, ly row) */
} tm_rig_pose_t;

void tm_rig_pose_make(tm_rig_pose_t *pose,
                      const float old_joints[TM_JOINT_COUNT][2],
                      const float new_joints[TM_JOINT_COUNT][2]);

/* The binding matrix B_k of eq. 3 for bone k of joints, as a 2×3 affine
 * [a b c; d e f] (x' = a x + b y + c, y' = d x + e y + f). */
void tm_rig_binding_matrix(const float joints[TM_JOINT_COUNT][2], int bone,
                           float m[6]);

/* Moves one point bound by pt. */
tm_vec2_t tm_rig_deform_point(const tm_rig_pose_t *pose, tm_rig_point_t pt,
                              float x, float y);

/* Deforms the rigged frame (rig->frame_index) from the bind skeleton to
 * new_skel and writes the deformed strokes — samples and control points
 * moved, pressure, time, width and manual bone kept — as new editable
 * strokes:
 *   dst_index == TM_RIG_NEW_FRAME: into a new frame inserted after the
 *     current frame (as tm_doc_frame_add), which becomes current — so
 *     "Fill" is: go to the rigged frame, then deform to skeleton 1, 2, …
 *     (rig->frame_index follows if the insertion moves the rigged frame);
 *   otherwise: replacing the content of frame dst_index (may be the source).
 * Either way it is one undo step.  Strokes of the frame that the rig does
 * not know (drawn after rigging) are bound on the fly by the automatic
 * rule.  On a full document nothing changes (a new frame is taken back
 * with tm_doc_undo, so it sits on the redo stack), TM_RIG_ERR_DOC is
 * returned and *doc_status (optional) says which pool filled. */
tm_rig_status_t tm_rig_deform_frame(tm_rig_t *rig, tm_doc_t *doc,
                                    const float new_joints[TM_JOINT_COUNT][2],
                                    uint32_t dst_index,
                                    tm_doc_status_t *doc_status);

#endif
