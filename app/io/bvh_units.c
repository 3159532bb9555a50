/* bvh_units.c — from a parsed BVH to canonical 3D motion (tm_bvh_to_motion,
 * bvh.h): mapping, forward kinematics of every frame, units (metres) and
 * the up axis (+Y).
 *
 * Offline code: allocates the output (tm_motion3d_free releases it).
 * Depends on bvh_internal.h, motion_prep.h, skeleton.h, libc, libm. */
#include "bvh_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- units and up axis --------------------------------------------------- */

/* Canonical joints of one frame in file units. */
static void pose_canonical(const tm_bvh_t *b, const tm_bvh_map_t *map,
                           const float *pos, const float *end, float *out)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        int k = map->joint[j];
        for (int c = 0; c < 3; c++) out[j * 3 + c] = pos[k * 3 + c];
    }
    int h = map->joint[TM_JOINT_HEAD];
    if (b->joints[h].has_end)
        for (int c = 0; c < 3; c++)
            out[TM_JOINT_HEAD * 3 + c] = 0.5f * (pos[h * 3 + c] + end[h * 3 + c]);
}

float tm_bvh_unit_scale(float raw_height)
{
    /* metres per unit, in order of preference when two fit equally */
    static const float units[] = { 1.0f, 0.01f, 0.0254f / 0.45f, 0.0254f,
                                   0.001f };
    if (!(raw_height > 0.0f) || !isfinite(raw_height)) return 0.0f;
    float best = 0.0f, best_err = 1e30f;
    int near = 0;
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        float h = raw_height * units[i];
        if (h >= TM_MOTION_NOMINAL_HEIGHT / TM_BVH_UNIT_SPAN &&
            h <= TM_MOTION_NOMINAL_HEIGHT * TM_BVH_UNIT_SPAN)
            near = 1;
        if (h < TM_BVH_STATURE_MIN || h > TM_BVH_STATURE_MAX) continue;
        float e = fabsf(logf(h / TM_MOTION_NOMINAL_HEIGHT));
        if (e < best_err) best_err = e, best = units[i];
    }
    /* No known unit makes an adult of it, yet the body is within a few
     * times a stature in some unit: a rig of its own units (the
     * AnimatedDrawings "fair" clips), scaled to the nominal stature. */
    if (best == 0.0f && near) best = TM_MOTION_NOMINAL_HEIGHT / raw_height;
    return best;
}

/* Turns the motion so the body's up direction is +Y. */
static void fix_up_axis(tm_motion3d_t *m)
{
    double up[3] = { 0, 0, 0 };
    int step = m->n_frames > 64 ? m->n_frames / 64 : 1;
    for (int f = 0; f < m->n_frames; f += step) {
        const float *p = m->pos + (size_t)f * TM_JOINT_COUNT * 3;
        for (int c = 0; c < 3; c++)
            up[c] += p[TM_JOINT_HEAD * 3 + c] -
                     0.5 * (p[TM_JOINT_L_ANKLE * 3 + c] +
                            p[TM_JOINT_R_ANKLE * 3 + c]);
    }
    int axis = 0;
    for (int c = 1; c < 3; c++)
        if (fabs(up[c]) > fabs(up[axis])) axis = c;
    int neg = up[axis] < 0;
    if (axis == 1 && !neg) return;
    size_t n = (size_t)m->n_frames * TM_JOINT_COUNT;
    for (size_t i = 0; i < n; i++) {
        float *p = m->pos + i * 3;
        float x = p[0], y = p[1], z = p[2];
        /* proper rotations only (determinant +1), so left stays left */
        if (axis == 1) { p[1] = -y; p[2] = -z; }                 /* -Y up */
        else if (axis == 2 && !neg) { p[1] = z; p[2] = -y; }     /* +Z up */
        else if (axis == 2) { p[1] = -z; p[2] = y; }             /* -Z up */
        else if (!neg) { p[0] = -y; p[1] = x; }                  /* +X up */
        else { p[0] = y; p[1] = -x; }                            /* -X up */
    }
}

tm_bvh_status_t tm_bvh_to_motion(const tm_bvh_t *bvh,
                                 const tm_bvh_options_t *options,
                                 const char *name, tm_motion3d_t *out,
                                 char *err, size_t err_size)
{
    if (!name) name = "bvh";
    if (!out || !bvh || bvh->n_frames < 1)
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_ARGUMENT, name, 0,
                           "no motion to convert");
    memset(out, 0, sizeof *out);
    tm_bvh_map_t map;
    tm_bvh_status_t st = tm_bvh_map(bvh, &map, name, err, err_size);
    if (st) return st;
    float *pos = malloc((size_t)bvh->n_joints * 6 * sizeof *pos);
    if (!pos || tm_motion3d_alloc(out, bvh->n_frames)) {
        free(pos);
        return tm_bvh_fail(err, err_size, TM_BVH_ERR_NOMEM, name, 0, "out of memory");
    }
    float *end = pos + (size_t)bvh->n_joints * 3;
    for (int f = 0; f < bvh->n_frames; f++) {
        tm_bvh_pose(bvh, f, pos, end);
        pose_canonical(bvh, &map, pos, end,
                       out->pos + (size_t)f * TM_JOINT_COUNT * 3);
    }
    free(pos);

    float scale = options ? options->unit_scale : 0.0f;
    if (!(scale > 0.0f) || !isfinite(scale)) {
        /* Bone lengths do not change with the pose, so frame 0 suffices. */
        float raw = tm_skeleton_height(out->pos, 3);
        scale = tm_bvh_unit_scale(raw);
        if (scale == 0.0f) {
            tm_motion3d_free(out);
            return tm_bvh_fail(err, err_size, TM_BVH_ERR_UNITS, name, 0,
                               "body height is %g file units, which is no "
                               "plausible height in m, cm, mm, inches or CMU "
                               "units; give the unit scale explicitly", raw);
        }
    }
    size_t n = (size_t)bvh->n_frames * TM_JOINT_COUNT * 3;
    for (size_t i = 0; i < n; i++) out->pos[i] *= scale;
    out->unit_scale = scale;
    out->fps = (float)(1.0 / bvh->frame_time);
    out->n_frames = bvh->n_frames;
    tm_bvh_base_name(name, out->name, sizeof out->name);
    fix_up_axis(out);
    return TM_BVH_OK;
}

tm_bvh_status_t tm_bvh_load_motion(const char *path,
                                   const tm_bvh_options_t *options,
                                   tm_motion3d_t *out, char *err,
                                   size_t err_size)
{
    tm_bvh_t bvh;
    tm_bvh_status_t st = tm_bvh_load(&bvh, path, err, err_size);
    if (st) return st;
    st = tm_bvh_to_motion(&bvh, options, path, out, err, err_size);
    tm_bvh_free(&bvh);
    return st;
}
