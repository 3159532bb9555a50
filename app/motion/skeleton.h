/* skeleton.h — the canonical skeleton every motion source is mapped onto.
 *
 * The paper's figure has 26 nodes; a kiosk visitor should not tap 26 points
 * (design §4.2), so TraceMove uses 16 joints: pelvis, chest, neck, head,
 * and shoulder/elbow/wrist, hip/knee/ankle on each side.  "Left" is always
 * the character's own left.  Bones are "child joint -> parent joint"; every
 * joint but the root is the child of exactly one bone, so bone i has child
 * joint i + 1 (TM_BONE_COUNT = TM_JOINT_COUNT - 1).
 *
 * Joint meaning, so every importer picks the same anatomical point:
 *   root      pelvis centre (BVH root / hips joint)
 *   spine     upper spine / chest, where the collar bones start
 *   neck      base of the neck
 *   head      centre of the head (midway between the head joint and the top
 *             of the head when the source has both)
 *   shoulder  the upper-arm (gleno-humeral) joint, not the collar bone
 *   wrist     the hand joint;  ankle: the foot joint.
 *
 * Pure data and arithmetic; no allocation; depends on nothing. */
#ifndef TM_SKELETON_H
#define TM_SKELETON_H

typedef enum {
    TM_JOINT_ROOT = 0,
    TM_JOINT_SPINE,
    TM_JOINT_NECK,
    TM_JOINT_HEAD,
    TM_JOINT_L_SHOULDER,
    TM_JOINT_L_ELBOW,
    TM_JOINT_L_WRIST,
    TM_JOINT_R_SHOULDER,
    TM_JOINT_R_ELBOW,
    TM_JOINT_R_WRIST,
    TM_JOINT_L_HIP,
    TM_JOINT_L_KNEE,
    TM_JOINT_L_ANKLE,
    TM_JOINT_R_HIP,
    TM_JOINT_R_KNEE,
    TM_JOINT_R_ANKLE,
    TM_JOINT_COUNT
} tm_joint_t;

#define TM_BONE_COUNT (TM_JOINT_COUNT - 1)

typedef struct {
    tm_joint_t child;
    tm_joint_t parent;
} tm_bone_t;

/* Parent of each joint; the root's parent is -1. Parents precede children
 * in enum order, so a loop over joints in order visits parents first. */
extern const int tm_skeleton_parent[TM_JOINT_COUNT];
/* Bone i: child joint i + 1 and its parent. */
extern const tm_bone_t tm_skeleton_bones[TM_BONE_COUNT];
/* Order in which the marking UI asks the visitor to tap the joints:
 * head and trunk first (easy to find), then arms, then legs. */
extern const tm_joint_t tm_skeleton_tap_order[TM_JOINT_COUNT];

/* Human-readable name for the marking UI: "head", "left elbow", ... */
const char *tm_skeleton_joint_name(tm_joint_t joint);
/* Short identifier: "root", "l_elbow", ... (file formats, logs). */
const char *tm_skeleton_joint_id(tm_joint_t joint);
/* The joint with the sides swapped (l_elbow <-> r_elbow); centre joints
 * map to themselves.  Used when a pose is mirrored. */
tm_joint_t tm_skeleton_joint_mirror(tm_joint_t joint);

/* A pose-independent body-size measure of one pose of TM_JOINT_COUNT joints
 * of dim (2 or 3) floats each: mean leg length (hip-knee-ankle, both sides)
 * plus the trunk chain root-spine-neck-head, times TM_SKELETON_STATURE_RATIO
 * so that it approximates standing height for a 3D pose.  Summing bone
 * lengths makes it independent of how the body bends (a crouch or a jump
 * does not change it); use it to normalise pose errors and to detect units.
 * Returns 0 for a degenerate pose. */
float tm_skeleton_height(const float *joints, int dim);

/* Drillis & Contini segment proportions (fractions of stature H): hip
 * joint 0.53 H, ankle 0.04 H, so the leg chain is ~0.49 H; pelvis centre
 * ~0.56 H to head centre ~0.93 H is ~0.37 H; the chain is ~0.86 H. */
#define TM_SKELETON_STATURE_RATIO 1.16f

#endif
