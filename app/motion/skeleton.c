/* skeleton.c — tables and the height measure of the canonical skeleton.
 * See skeleton.h for the meaning of each joint. No state, no allocation. */
#include "skeleton.h"

#include <math.h>
#include <stddef.h>

const int tm_skeleton_parent[TM_JOINT_COUNT] = {
    [TM_JOINT_ROOT] = -1,
    [TM_JOINT_SPINE] = TM_JOINT_ROOT,
    [TM_JOINT_NECK] = TM_JOINT_SPINE,
    [TM_JOINT_HEAD] = TM_JOINT_NECK,
    /* Arms hang from the neck base, as in the paper's figure (node 4). */
    [TM_JOINT_L_SHOULDER] = TM_JOINT_NECK,
    [TM_JOINT_L_ELBOW] = TM_JOINT_L_SHOULDER,
    [TM_JOINT_L_WRIST] = TM_JOINT_L_ELBOW,
    [TM_JOINT_R_SHOULDER] = TM_JOINT_NECK,
    [TM_JOINT_R_ELBOW] = TM_JOINT_R_SHOULDER,
    [TM_JOINT_R_WRIST] = TM_JOINT_R_ELBOW,
    [TM_JOINT_L_HIP] = TM_JOINT_ROOT,
    [TM_JOINT_L_KNEE] = TM_JOINT_L_HIP,
    [TM_JOINT_L_ANKLE] = TM_JOINT_L_KNEE,
    [TM_JOINT_R_HIP] = TM_JOINT_ROOT,
    [TM_JOINT_R_KNEE] = TM_JOINT_R_HIP,
    [TM_JOINT_R_ANKLE] = TM_JOINT_R_KNEE,
};

const tm_bone_t tm_skeleton_bones[TM_BONE_COUNT] = {
    { TM_JOINT_SPINE, TM_JOINT_ROOT },
    { TM_JOINT_NECK, TM_JOINT_SPINE },
    { TM_JOINT_HEAD, TM_JOINT_NECK },
    { TM_JOINT_L_SHOULDER, TM_JOINT_NECK },
    { TM_JOINT_L_ELBOW, TM_JOINT_L_SHOULDER },
    { TM_JOINT_L_WRIST, TM_JOINT_L_ELBOW },
    { TM_JOINT_R_SHOULDER, TM_JOINT_NECK },
    { TM_JOINT_R_ELBOW, TM_JOINT_R_SHOULDER },
    { TM_JOINT_R_WRIST, TM_JOINT_R_ELBOW },
    { TM_JOINT_L_HIP, TM_JOINT_ROOT },
    { TM_JOINT_L_KNEE, TM_JOINT_L_HIP },
    { TM_JOINT_L_ANKLE, TM_JOINT_L_KNEE },
    { TM_JOINT_R_HIP, TM_JOINT_ROOT },
    { TM_JOINT_R_KNEE, TM_JOINT_R_HIP },
    { TM_JOINT_R_ANKLE, TM_JOINT_R_KNEE },
};

const tm_joint_t tm_skeleton_tap_order[TM_JOINT_COUNT] = {
    TM_JOINT_HEAD,       TM_JOINT_NECK,       TM_JOINT_SPINE,
    TM_JOINT_ROOT,       TM_JOINT_L_SHOULDER, TM_JOINT_L_ELBOW,
    TM_JOINT_L_WRIST,    TM_JOINT_R_SHOULDER, TM_JOINT_R_ELBOW,
    TM_JOINT_R_WRIST,    TM_JOINT_L_HIP,      TM_JOINT_L_KNEE,
    TM_JOINT_L_ANKLE,    TM_JOINT_R_HIP,      TM_JOINT_R_KNEE,
    TM_JOINT_R_ANKLE,
};

static const char *const joint_names[TM_JOINT_COUNT] = {
    "pelvis",         "chest",         "neck",          "head",
    "left shoulder",  "left elbow",    "left wrist",    "right shoulder",
    "right elbow",    "right wrist",   "left hip",      "left knee",
    "left ankle",     "right hip",     "right knee",    "right ankle",
};

static const char *const joint_ids[TM_JOINT_COUNT] = {
    "root",       "spine",   "neck",    "head",    "l_shoulder", "l_elbow",
    "l_wrist",    "r_shoulder", "r_elbow", "r_wrist", "l_hip",   "l_knee",
    "l_ankle",    "r_hip",   "r_knee",  "r_ankle",
};

const char *tm_skeleton_joint_name(tm_joint_t joint)
{
    if ((int)joint < 0 || joint >= TM_JOINT_COUNT) return "?";
    return joint_names[joint];
}

const char *tm_skeleton_joint_id(tm_joint_t joint)
{
    if ((int)joint < 0 || joint >= TM_JOINT_COUNT) return "?";
    return joint_ids[joint];
}

tm_joint_t tm_skeleton_joint_mirror(tm_joint_t joint)
{
    /* Left and right blocks are laid out in parallel: L_SHOULDER..L_WRIST
     * mirror R_SHOULDER..R_WRIST (offset 3), L_HIP..L_ANKLE R_HIP..R_ANKLE. */
    switch (joint) {
    case TM_JOINT_L_SHOULDER: case TM_JOINT_L_ELBOW: case TM_JOINT_L_WRIST:
    case TM_JOINT_L_HIP: case TM_JOINT_L_KNEE: case TM_JOINT_L_ANKLE:
        return (tm_joint_t)(joint + 3);
    case TM_JOINT_R_SHOULDER: case TM_JOINT_R_ELBOW: case TM_JOINT_R_WRIST:
    case TM_JOINT_R_HIP: case TM_JOINT_R_KNEE: case TM_JOINT_R_ANKLE:
        return (tm_joint_t)(joint - 3);
    default:
        return joint;
    }
}

static float joint_dist(const float *joints, int dim, tm_joint_t a, tm_joint_t b)
{
    float s = 0.0f;
    for (int i = 0; i < dim; i++) {
        float d = joints[a * dim + i] - joints[b * dim + i];
        s += d * d;
    }
    return sqrtf(s);
}

float tm_skeleton_height(const float *joints, int dim)
{
    if (!joints || dim < 2 || dim > 3) return 0.0f;
    float leg_l = joint_dist(joints, dim, TM_JOINT_L_HIP, TM_JOINT_L_KNEE) +
                  joint_dist(joints, dim, TM_JOINT_L_KNEE, TM_JOINT_L_ANKLE);
    float leg_r = joint_dist(joints, dim, TM_JOINT_R_HIP, TM_JOINT_R_KNEE) +
                  joint_dist(joints, dim, TM_JOINT_R_KNEE, TM_JOINT_R_ANKLE);
    float trunk = joint_dist(joints, dim, TM_JOINT_ROOT, TM_JOINT_SPINE) +
                  joint_dist(joints, dim, TM_JOINT_SPINE, TM_JOINT_NECK) +
                  joint_dist(joints, dim, TM_JOINT_NECK, TM_JOINT_HEAD);
    float h = (0.5f * (leg_l + leg_r) + trunk) * TM_SKELETON_STATURE_RATIO;
    return isfinite(h) ? h : 0.0f;
}
