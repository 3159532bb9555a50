/* joint_names.c — maps a BVH skeleton onto the canonical joints
 * (tm_bvh_map, bvh.h): limb joints by name aliases of the CMU
 * MotionBuilder and 3dsMax conventions, Daz, Bandai, iClone, Mixamo and
 * AnimatedDrawings, checked against the hierarchy; the trunk joints by the
 * structure (where the arms and the legs branch).
 *
 * Names compare case-insensitively without "prefix:" and punctuation.
 * Depends on bvh_internal.h, skeleton.h (joint names for messages), libc. */
#include "bvh_internal.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- mapping onto the canonical skeleton ---------------------------------- */

/* Lower case, without a "namespace:" prefix and without '_', '-', '.', ' ',
 * so "mixamorig:LeftArm", "UpperArm_L" and "CC_Base_L_Upperarm" compare as
 * "leftarm", "upperarml", "ccbaselupperarm". */
static void name_normalise(const char *in, char *out, size_t size)
{
    const char *colon = strrchr(in, ':');
    if (colon && colon[1]) in = colon + 1;
    size_t n = 0;
    for (; *in && n + 1 < size; in++) {
        unsigned char c = (unsigned char)*in;
        if (isalnum(c)) out[n++] = (char)tolower(c);
    }
    out[n] = '\0';
}

/* Aliases per limb joint, most specific first.  Order resolves the one real
 * clash: in CMU MotionBuilder files "LeftShoulder" is the collar bone and
 * "LeftArm" the shoulder joint; in 3dsMax files "LeftCollar" is the collar
 * and "LeftShoulder" the shoulder.  "leftarm" is tried first, so a file
 * with both names is read the MotionBuilder way and "leftshoulder" is used
 * only where no "LeftArm" exists; the chain check (each limb joint must
 * descend from the previous one) rejects any other mix-up. */
static const char *const alias_l_shoulder[] = {
    "leftarm", "leftupperarm", "upperarml", "lupperarm", "ccbaselupperarm",
    "lshldr", "leftshoulder", NULL };
static const char *const alias_l_elbow[] = {
    "leftforearm", "leftelbow", "leftlowerarm", "lowerarml", "lforearm",
    "ccbaselforearm", "lelbow", NULL };
static const char *const alias_l_wrist[] = {
    "lefthand", "leftwrist", "handl", "ccbaselhand", "lhand", "lwrist", NULL };
static const char *const alias_l_hip[] = {
    "leftupleg", "leftthigh", "leftupperleg", "upperlegl", "lthigh",
    "ccbaselthigh", "lefthip", "lhip", NULL };
static const char *const alias_l_knee[] = {
    "leftleg", "leftknee", "leftlowerleg", "leftshin", "lowerlegl", "lshin",
    "ccbaselcalf", "lcalf", "lknee", NULL };
static const char *const alias_l_ankle[] = {
    "leftfoot", "leftankle", "footl", "lfoot", "ccbaselfoot", "lankle", NULL };
static const char *const alias_r_shoulder[] = {
    "rightarm", "rightupperarm", "upperarmr", "rupperarm", "ccbaserupperarm",
    "rshldr", "rightshoulder", NULL };
static const char *const alias_r_elbow[] = {
    "rightforearm", "rightelbow", "rightlowerarm", "lowerarmr", "rforearm",
    "ccbaserforearm", "relbow", NULL };
static const char *const alias_r_wrist[] = {
    "righthand", "rightwrist", "handr", "ccbaserhand", "rhand", "rwrist",
    NULL };
static const char *const alias_r_hip[] = {
    "rightupleg", "rightthigh", "rightupperleg", "upperlegr", "rthigh",
    "ccbaserthigh", "righthip", "rhip", NULL };
static const char *const alias_r_knee[] = {
    "rightleg", "rightknee", "rightlowerleg", "rightshin", "lowerlegr",
    "rshin", "ccbasercalf", "rcalf", "rknee", NULL };
static const char *const alias_r_ankle[] = {
    "rightfoot", "rightankle", "footr", "rfoot", "ccbaserfoot", "rankle",
    NULL };
static const char *const alias_head[] = { "head", "ccbasehead", NULL };

static int is_ancestor(const tm_bvh_t *b, int anc, int j)
{
    for (int k = 0; j >= 0 && k <= TM_BVH_MAX_JOINTS; k++) {
        j = b->joints[j].parent;
        if (j == anc) return 1;
    }
    return 0;
}

static int find_alias(const tm_bvh_t *b, const char *const *aliases,
                      const char (*norm)[TM_BVH_NAME_MAX], int must_descend)
{
    for (int a = 0; aliases[a]; a++)
        for (int i = 0; i < b->n_joints; i++)
            if (strcmp(norm[i], aliases[a]) == 0 &&
                (must_descend < 0 || is_ancestor(b, must_descend, i)))
                return i;
    return -1;
}

/* A three-joint limb chain: the first alias of the upper joint for which a
 * middle and lower joint exist below it. */
static void find_limb(const tm_bvh_t *b, const char (*norm)[TM_BVH_NAME_MAX],
                      const char *const *up, const char *const *mid,
                      const char *const *low, int out[3])
{
    out[0] = out[1] = out[2] = -1;
    int first_up = -1;
    for (int a = 0; up[a]; a++)
        for (int i = 0; i < b->n_joints; i++) {
            if (strcmp(norm[i], up[a]) != 0) continue;
            if (first_up < 0) first_up = i;
            int m = find_alias(b, mid, norm, i);
            int l = m >= 0 ? find_alias(b, low, norm, m) : -1;
            if (m >= 0 && l >= 0) {
                out[0] = i, out[1] = m, out[2] = l;
                return;
            }
        }
    /* Report what exists, so the message names only the missing joints. */
    out[0] = first_up;
    out[1] = find_alias(b, mid, norm, first_up >= 0 ? first_up : -1);
    out[2] = find_alias(b, low, norm, out[1] >= 0 ? out[1] : -1);
}

static int common_ancestor(const tm_bvh_t *b, int x, int y)
{
    if (x < 0) return y;
    if (y < 0) return x;
    for (int a = x; a >= 0; a = b->joints[a].parent)
        if (a == y || is_ancestor(b, a, y)) return a;
    return -1;
}

tm_bvh_status_t tm_bvh_map(const tm_bvh_t *bvh, tm_bvh_map_t *map,
                           const char *name, char *err, size_t err_size)
{
    if (!name) name = "bvh";
    if (!bvh || !map || bvh->n_joints <= 0)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                           "no skeleton to map");
    char (*norm)[TM_BVH_NAME_MAX] = malloc((size_t)bvh->n_joints *
                                           sizeof *norm);
    if (!norm)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_NOMEM, name, 0, "out of memory");
    for (int i = 0; i < bvh->n_joints; i++)
        name_normalise(bvh->joints[i].name, norm[i], TM_BVH_NAME_MAX);

    int *m = map->joint;
    for (int j = 0; j < TM_JOINT_COUNT; j++) m[j] = -1;
    int limb[3];
    find_limb(bvh, norm, alias_l_shoulder, alias_l_elbow, alias_l_wrist, limb);
    m[TM_JOINT_L_SHOULDER] = limb[0], m[TM_JOINT_L_ELBOW] = limb[1],
    m[TM_JOINT_L_WRIST] = limb[2];
    find_limb(bvh, norm, alias_r_shoulder, alias_r_elbow, alias_r_wrist, limb);
    m[TM_JOINT_R_SHOULDER] = limb[0], m[TM_JOINT_R_ELBOW] = limb[1],
    m[TM_JOINT_R_WRIST] = limb[2];
    find_limb(bvh, norm, alias_l_hip, alias_l_knee, alias_l_ankle, limb);
    m[TM_JOINT_L_HIP] = limb[0], m[TM_JOINT_L_KNEE] = limb[1],
    m[TM_JOINT_L_ANKLE] = limb[2];
    find_limb(bvh, norm, alias_r_hip, alias_r_knee, alias_r_ankle, limb);
    m[TM_JOINT_R_HIP] = limb[0], m[TM_JOINT_R_KNEE] = limb[1],
    m[TM_JOINT_R_ANKLE] = limb[2];
    m[TM_JOINT_HEAD] = find_alias(bvh, alias_head, norm, -1);
    free(norm);

    /* The trunk is named in too many ways (Spine1, Chest2, abdomen, Waist,
     * Spine02 ...) to list, but its structure is the same everywhere:
     * the chest is where the two arms branch, the pelvis where the legs and
     * the spine branch, the neck the first joint above the chest on the way
     * to the head. */
    int ls = m[TM_JOINT_L_SHOULDER], rs = m[TM_JOINT_R_SHOULDER];
    int lh = m[TM_JOINT_L_HIP], rh = m[TM_JOINT_R_HIP], hd = m[TM_JOINT_HEAD];
    if (ls >= 0 && rs >= 0) {
        int chest = common_ancestor(bvh, ls, rs);
        if (chest >= 0 && hd >= 0 && (chest == hd || !is_ancestor(bvh, chest, hd)))
            chest = -1; /* arms must branch below the head */
        m[TM_JOINT_SPINE] = chest;
    }
    if (m[TM_JOINT_SPINE] >= 0 && lh >= 0 && rh >= 0) {
        int pelvis = common_ancestor(bvh, common_ancestor(bvh, lh, rh),
                                     m[TM_JOINT_SPINE]);
        if (pelvis == m[TM_JOINT_SPINE]) pelvis = -1; /* legs from chest? */
        m[TM_JOINT_ROOT] = pelvis;
    }
    if (m[TM_JOINT_SPINE] >= 0 && hd >= 0) {
        int k = hd;
        while (k >= 0 && bvh->joints[k].parent != m[TM_JOINT_SPINE])
            k = bvh->joints[k].parent;
        m[TM_JOINT_NECK] = (k >= 0 && k != hd) ? k : -1;
    }

    char missing[200];
    size_t n = 0;
    missing[0] = '\0';
    int n_missing = 0;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (m[j] >= 0) continue;
        int w = snprintf(missing + n, sizeof missing - n, "%s%s",
                         n_missing ? ", " : "",
                         tm_skeleton_joint_name((tm_joint_t)j));
        if (w > 0 && (size_t)w < sizeof missing - n) n += (size_t)w;
        n_missing++;
    }
    if (n_missing)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_MAPPING, name, 0,
                           "cannot map to the canonical skeleton: no joint found "
                           "for %s (see app/io/joint_names.c for the names understood)", missing);
    return TM_BVH_OK;
}
