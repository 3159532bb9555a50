/* bvh_fk.c — forward kinematics of one BVH frame (bvh.h):
 * M_local = T(t) · R(c1) · R(c2) · ..., rotations in the joint's CHANNELS
 * order, position channels replacing the offset's axes.
 *
 * Computes in double; allocates one transform per joint for the call.
 * Depends on bvh.h, libc, libm. */
#include "bvh_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- forward kinematics -------------------------------------------------- */

typedef struct {
    double r[3][3];
    double t[3];
} xform_t;

/* a = a · R_axis(deg) */
static void rotate_by(double a[3][3], int axis, double deg)
{
    double th = deg * (M_PI / 180.0), c = cos(th), s = sin(th);
    double m[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    switch (axis) {
    case 0: m[1][1] = c; m[1][2] = -s; m[2][1] = s; m[2][2] = c; break;
    case 1: m[0][0] = c; m[0][2] = s; m[2][0] = -s; m[2][2] = c; break;
    default: m[0][0] = c; m[0][1] = -s; m[1][0] = s; m[1][1] = c; break;
    }
    double out[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[i][j] = a[i][0] * m[0][j] + a[i][1] * m[1][j] +
                        a[i][2] * m[2][j];
    memcpy(a, out, sizeof out);
}

static void xform_point(const xform_t *x, const float p[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = x->r[i][0] * p[0] + x->r[i][1] * p[1] + x->r[i][2] * p[2] +
                 x->t[i];
}

void tm_bvh_pose(const tm_bvh_t *bvh, int frame, float *pos, float *end_pos)
{
    if (!bvh || bvh->n_joints <= 0 || !bvh->joints) return;
    if (frame >= bvh->n_frames) frame = bvh->n_frames - 1;
    if (frame < 0) frame = 0;
    const float *row = bvh->values && bvh->n_frames > 0
                           ? bvh->values + (size_t)frame * bvh->n_channels
                           : NULL;
    /* TM_BVH_MAX_JOINTS transforms = 48 KiB: too big for a small stack,
     * fine for this offline code on the heap. */
    xform_t *world = malloc((size_t)bvh->n_joints * sizeof *world);
    if (!world) return;
    for (int i = 0; i < bvh->n_joints; i++) {
        const tm_bvh_joint_t *j = &bvh->joints[i];
        float t[3] = { j->offset[0], j->offset[1], j->offset[2] };
        double r[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
        for (int c = 0; c < j->n_channels; c++) {
            double v = row ? row[j->first_channel + c] : 0.0;
            int ch = j->channel[c];
            if (ch <= TM_BVH_ZPOS) {
                if (row) t[ch] = (float)v; /* replaces the offset: bvh.h */
            } else {
                rotate_by(r, ch - TM_BVH_XROT, v);
            }
        }
        xform_t *w = &world[i];
        if (j->parent < 0 || j->parent >= i) {
            memcpy(w->r, r, sizeof r);
            for (int k = 0; k < 3; k++) w->t[k] = t[k];
        } else {
            const xform_t *p = &world[j->parent];
            xform_point(p, t, w->t);
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++)
                    w->r[a][b] = p->r[a][0] * r[0][b] + p->r[a][1] * r[1][b] +
                                 p->r[a][2] * r[2][b];
        }
        if (pos)
            for (int k = 0; k < 3; k++) pos[i * 3 + k] = (float)w->t[k];
        if (end_pos) {
            double e[3];
            if (j->has_end) xform_point(w, j->end_offset, e);
            else memcpy(e, w->t, sizeof e);
            for (int k = 0; k < 3; k++) end_pos[i * 3 + k] = (float)e[k];
        }
    }
    free(world);
}
