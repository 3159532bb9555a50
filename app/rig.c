/* rig.c — automatic and manual rigging, binding matrices (paper eq. 3),
 * linear blend skinning with stretch, and frame deformation through the
 * document's undoable edits.  See rig.h.  No allocation, no state. */
#include "rig.h"

#include <math.h>
#include <string.h>

/* ---- weights ------------------------------------------------------------------ */
/* Squared distance from (x, y) to the segment a–b. */
static float seg_dist2(float x, float y, const float *a, const float *b)
{
    float ex = b[0] - a[0], ey = b[1] - a[1];
    float px = x - a[0], py = y - a[1];
    float ee = ex * ex + ey * ey;
    float t = ee > 0 ? (px * ex + py * ey) / ee : 0.0f;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    float dx = px - t * ex, dy = py - t * ey;
    return dx * dx + dy * dy;
}

/* 1 when bones i and k share a joint (parent with child, or siblings). */
static int bones_adjacent(int i, int k)
{
    int ci = tm_skeleton_bones[i].child, pi = tm_skeleton_bones[i].parent;
    int ck = tm_skeleton_bones[k].child, pk = tm_skeleton_bones[k].parent;
    return i != k && (pi == pk || ci == pk || pi == ck);
}

tm_rig_point_t tm_rig_point_weights(const float joints[TM_JOINT_COUNT][2],
                                    float eps, float x, float y)
{
    float d2[TM_BONE_COUNT];
    int k1 = 0;
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        d2[i] = seg_dist2(x, y, joints[tm_skeleton_bones[i].parent],
                          joints[tm_skeleton_bones[i].child]);
        if (d2[i] < d2[k1]) k1 = i;
    }
    /* The second bone is the nearest of those sharing a joint with the
     * nearest one: blending across unrelated limbs that happen to be close
     * (a hand on a thigh) would tear the stroke. */
    int k2 = -1;
    for (int i = 0; i < TM_BONE_COUNT; i++)
        if (bones_adjacent(k1, i) && (k2 < 0 || d2[i] < d2[k2])) k2 = i;
    tm_rig_point_t pt = { { (uint8_t)k1, (uint8_t)k1 }, 65535 };
    if (k2 < 0) return pt;
    /* w ∝ 1/(d² + ε²)²: inverse distance to the 4th power, softened so a
     * point on a bone does not divide by zero. */
    float e2 = eps * eps;
    float a = (d2[k1] + e2) * (d2[k1] + e2), b = (d2[k2] + e2) * (d2[k2] + e2);
    float w1 = b / (a + b); /* = (1/a) / (1/a + 1/b) */
    /* A second bone weighing under TM_RIG_SNAP is dropped: the point then
     * costs one bone instead of two at deformation, and the change is at
     * most that fraction of the distance between the two bones' images. */
    if (1.0f - w1 < TM_RIG_SNAP) return pt;
    long q = lrintf(w1 * 65535.0f);
    pt.bone[1] = (uint8_t)k2;
    pt.w = (uint16_t)(q < 0 ? 0 : q > 65535 ? 65535 : q);
    return pt;
}

/* ---- binding ------------------------------------------------------------------ */
static void bind_stroke(tm_rig_t *rig, const tm_doc_t *doc,
                        const tm_stroke_t *s, tm_rig_stroke_t *rs)
{
    const tm_sample_t *smp = tm_doc_stroke_samples(doc, s);
    const tm_vec2_t *cv = tm_doc_stroke_curve(doc, s);
    tm_rig_point_t *pt = rig->points + rs->off;
    float acc[TM_BONE_COUNT] = { 0 };
    int manual = s->bone >= 0 && s->bone < TM_BONE_COUNT;
    tm_rig_point_t rigid = { { (uint8_t)(manual ? s->bone : 0),
                               (uint8_t)(manual ? s->bone : 0) }, 65535 };
    for (uint32_t i = 0; i < rs->n_samples + rs->n_curve; i++) {
        float x = i < rs->n_samples ? smp[i].x : cv[i - rs->n_samples].x;
        float y = i < rs->n_samples ? smp[i].y : cv[i - rs->n_samples].y;
        pt[i] = manual ? rigid : tm_rig_point_weights(rig->bind, rig->eps, x, y);
        float w = pt[i].w * (1.0f / 65535.0f);
        acc[pt[i].bone[0]] += w;
        acc[pt[i].bone[1]] += 1.0f - w;
    }
    int best = 0;
    for (int k = 1; k < TM_BONE_COUNT; k++)
        if (acc[k] > acc[best]) best = k;
    rs->bone = manual ? s->bone : TM_STROKE_RIG_AUTO;
    rs->dominant = (uint8_t)(manual ? s->bone : best);
}

tm_rig_status_t tm_rig_bind_frame(tm_rig_t *rig, const tm_doc_t *doc,
                                  uint32_t frame_index,
                                  const tm_sketch_skeleton_t *skel)
{
    if (!rig || !doc || !skel || !tm_sketch_skeleton_complete(skel))
        return TM_RIG_ERR_ARGUMENT;
    const tm_frame_t *f = tm_doc_frame_at_c(doc, frame_index);
    if (!f) return TM_RIG_ERR_ARGUMENT;
    float h = tm_sketch_skeleton_height(skel);
    if (!(h > 0)) return TM_RIG_ERR_ARGUMENT;
    memcpy(rig->bind, skel->joints, sizeof rig->bind);
    rig->eps = TM_RIG_EPS_FRAC * h;
    rig->frame_index = frame_index;
    rig->n_strokes = rig->n_points = 0;
    for (uint32_t k = 0; k < f->n; k++) {
        const tm_stroke_t *s = tm_doc_stroke_c(doc, f->strokes[k]);
        tm_rig_stroke_t *rs = &rig->strokes[rig->n_strokes];
        rs->id = f->strokes[k];
        rs->off = rig->n_points;
        rs->n_samples = s ? s->n_samples : 0;
        rs->n_curve = s ? s->n_curve : 0;
        if ((uint64_t)rig->n_points + rs->n_samples + rs->n_curve > TM_RIG_MAX_POINTS) {
            rig->n_strokes = rig->n_points = 0;
            return TM_RIG_ERR_FULL;
        }
        if (s) bind_stroke(rig, doc, s, rs);
        else { rs->bone = TM_STROKE_RIG_AUTO; rs->dominant = 0; }
        rig->n_points += rs->n_samples + rs->n_curve;
        rig->n_strokes++;
    }
    return TM_RIG_OK;
}

tm_rig_status_t tm_rig_attach_stroke(tm_rig_t *rig, tm_doc_t *doc,
                                     uint32_t pos, int bone)
{
    if (!rig || !doc || pos >= rig->n_strokes ||
        (bone != TM_STROKE_RIG_AUTO && (bone < 0 || bone >= TM_BONE_COUNT)))
        return TM_RIG_ERR_ARGUMENT;
    tm_rig_stroke_t *rs = &rig->strokes[pos];
    tm_stroke_t *s = tm_doc_stroke(doc, rs->id);
    if (!s) return TM_RIG_ERR_ARGUMENT;
    s->bone = (int16_t)bone;
    bind_stroke(rig, doc, s, rs);
    return TM_RIG_OK;
}

int tm_rig_stroke_dominant_bone(const tm_rig_t *rig, uint32_t pos)
{
    if (!rig || pos >= rig->n_strokes) return -1;
    return rig->strokes[pos].dominant;
}

/* ---- eq. 3 --------------------------------------------------------------------- */
void tm_rig_binding_matrix(const float joints[TM_JOINT_COUNT][2], int bone,
                           float m[6])
{
    const float *p = joints[tm_skeleton_bones[bone].parent];
    const float *c = joints[tm_skeleton_bones[bone].child];
    float dx = c[0] - p[0], dy = c[1] - p[1];
    float len = sqrtf(dx * dx + dy * dy);
    float ux = len > 0 ? dx / len : 0.0f, uy = len > 0 ? dy / len : 1.0f;
    /* R(θ) turns u onto +Y; B = R(θ)·T(−J_p). */
    m[0] = uy;  m[1] = -ux; m[2] = -(uy * p[0] - ux * p[1]);
    m[3] = ux;  m[4] = uy;  m[5] = -(ux * p[0] + uy * p[1]);
}

void tm_rig_pose_make(tm_rig_pose_t *pose,
                      const float old_joints[TM_JOINT_COUNT][2],
                      const float new_joints[TM_JOINT_COUNT][2])
{
    for (int k = 0; k < TM_BONE_COUNT; k++) {
        int c = tm_skeleton_bones[k].child, p = tm_skeleton_bones[k].parent;
        float dx = old_joints[c][0] - old_joints[p][0];
        float dy = old_joints[c][1] - old_joints[p][1];
        float nx = new_joints[c][0] - new_joints[p][0];
        float ny = new_joints[c][1] - new_joints[p][1];
        float l0 = sqrtf(dx * dx + dy * dy), l1 = sqrtf(nx * nx + ny * ny);
        float ux, uy, vx, vy;
        if (l0 < 1e-6f) {
            /* A bone of no length has no direction to follow: its points
             * only move with the parent joint. */
            ux = vx = 0.0f;
            uy = vy = 1.0f;
            l0 = l1 = 0.0f;
        } else {
            ux = dx / l0;
            uy = dy / l0;
            /* A bone shrunk to nothing keeps its old direction. */
            vx = l1 < 1e-6f ? ux : nx / l1;
            vy = l1 < 1e-6f ? uy : ny / l1;
        }
        float px = old_joints[p][0], py = old_joints[p][1];
        /* B_k = R(θ)·T(−J_p), R = [u_y −u_x; u_x u_y] (u onto +Y). */
        float b[6] = { uy, -ux, -(uy * px - ux * py), ux, uy, -(ux * px + uy * py) };
        /* M_k = T(J'_p)·R(θ')⁻¹, the inverse rotation being the transpose. */
        float m[6] = { vy, vx, new_joints[p][0], -vx, vy, new_joints[p][1] };
        float s = l0 > 0 ? l1 / l0 - 1.0f : 0.0f;
        /* A_k = M · diag(1, 1 + s) · B. */
        float *a = pose->a[k];
        float g = 1.0f + s;
        for (int r = 0; r < 2; r++) {
            float m0 = m[3 * r], m1 = m[3 * r + 1] * g;
            a[3 * r + 0] = m0 * b[0] + m1 * b[3];
            a[3 * r + 1] = m0 * b[1] + m1 * b[4];
            a[3 * r + 2] = m0 * b[2] + m1 * b[5] + m[3 * r + 2];
        }
        pose->along[k][0] = b[3];
        pose->along[k][1] = b[4];
        pose->along[k][2] = b[5];
        pose->len[k] = l0;
        pose->corr[k][0] = s * m[1];
        pose->corr[k][1] = s * m[4];
    }
}

/* M_k · S_k · B_k · p for one bone k (see tm_rig_pose_t). */
static inline void bone_move(const tm_rig_pose_t *pose, int k, float x, float y,
                             float *ox, float *oy)
{
    const float *a = pose->a[k], *r = pose->along[k];
    float ly = r[0] * x + r[1] * y + r[2];
    float c = ly < 0 ? 0 : ly > pose->len[k] ? pose->len[k] : ly;
    float e = ly - c;
    *ox = a[0] * x + a[1] * y + a[2] - e * pose->corr[k][0];
    *oy = a[3] * x + a[4] * y + a[5] - e * pose->corr[k][1];
}

static inline tm_vec2_t deform_point(const tm_rig_pose_t *pose, tm_rig_point_t pt,
                                     float x, float y)
{
    tm_vec2_t r;
    bone_move(pose, pt.bone[0], x, y, &r.x, &r.y);
    if (pt.w == 65535 || pt.bone[0] == pt.bone[1]) return r;
    float bx, by;
    bone_move(pose, pt.bone[1], x, y, &bx, &by);
    float w = (float)pt.w * (1.0f / 65535.0f);
    r.x = bx + w * (r.x - bx);
    r.y = by + w * (r.y - by);
    return r;
}

tm_vec2_t tm_rig_deform_point(const tm_rig_pose_t *pose, tm_rig_point_t pt,
                              float x, float y)
{
    return deform_point(pose, pt, x, y);
}

/* ---- frame deformation ----------------------------------------------------------- */
/* The rig entry of stroke id, expected at position k. */
static const tm_rig_stroke_t *rig_find(const tm_rig_t *rig, uint32_t k,
                                       tm_stroke_id_t id)
{
    if (k < rig->n_strokes && rig->strokes[k].id == id) return &rig->strokes[k];
    for (uint32_t i = 0; i < rig->n_strokes; i++)
        if (rig->strokes[i].id == id) return &rig->strokes[i];
    return NULL;
}

/* Deforms stroke s into the rig's scratch; returns the control-point count
 * to pass on (0: let the document fit the curve). */
static uint32_t deform_stroke(tm_rig_t *rig, const tm_doc_t *doc,
                              const tm_rig_pose_t *pose, const tm_stroke_t *s,
                              const tm_rig_stroke_t *rs)
{
    const tm_sample_t *smp = tm_doc_stroke_samples(doc, s);
    const tm_vec2_t *cv = tm_doc_stroke_curve(doc, s);
    uint32_t ns = s->n_samples, nc = s->n_curve;
    if (nc > TM_RIG_MAX_STROKE_CURVE) nc = 0;
    int known = rs && rs->n_samples == ns && rs->n_curve == s->n_curve;
    const tm_rig_point_t *pt = known ? rig->points + rs->off : NULL;
    int manual = s->bone >= 0 && s->bone < TM_BONE_COUNT;
    tm_rig_point_t rigid = { { (uint8_t)(manual ? s->bone : 0),
                               (uint8_t)(manual ? s->bone : 0) }, 65535 };
    if (pt) {
        /* The common case: every point's weights were stored at binding. */
        for (uint32_t i = 0; i < ns; i++) {
            tm_vec2_t q = deform_point(pose, pt[i], smp[i].x, smp[i].y);
            rig->tmp_samples[i].x = q.x;
            rig->tmp_samples[i].y = q.y;
            rig->tmp_samples[i].p = smp[i].p;
            rig->tmp_samples[i].t = smp[i].t;
        }
        for (uint32_t i = 0; i < nc; i++)
            rig->tmp_curve[i] = deform_point(pose, pt[ns + i], cv[i].x, cv[i].y);
        return nc >= 4 ? nc : 0;
    }
    /* A stroke the rig does not know: weights on the fly. */
    for (uint32_t i = 0; i < ns; i++) {
        tm_rig_point_t w = manual ? rigid
                         : tm_rig_point_weights(rig->bind, rig->eps, smp[i].x, smp[i].y);
        tm_vec2_t q = deform_point(pose, w, smp[i].x, smp[i].y);
        rig->tmp_samples[i] = smp[i];
        rig->tmp_samples[i].x = q.x;
        rig->tmp_samples[i].y = q.y;
    }
    for (uint32_t i = 0; i < nc; i++) {
        tm_rig_point_t w = manual ? rigid
                         : tm_rig_point_weights(rig->bind, rig->eps, cv[i].x, cv[i].y);
        rig->tmp_curve[i] = deform_point(pose, w, cv[i].x, cv[i].y);
    }
    return nc >= 4 ? nc : 0;
}

tm_rig_status_t tm_rig_deform_frame(tm_rig_t *rig, tm_doc_t *doc,
                                    const float new_joints[TM_JOINT_COUNT][2],
                                    uint32_t dst_index,
                                    tm_doc_status_t *doc_status)
{
    if (doc_status) *doc_status = TM_DOC_OK;
    if (!rig || !doc || !new_joints || doc->drawing || doc->change_open)
        return TM_RIG_ERR_ARGUMENT;
    uint32_t src = rig->frame_index;
    const tm_frame_t *f = tm_doc_frame_at(doc, src);
    if (!f || (dst_index != TM_RIG_NEW_FRAME && dst_index >= doc->n_frames))
        return TM_RIG_ERR_ARGUMENT;
    tm_rig_pose_t pose;
    tm_rig_pose_make(&pose, rig->bind, new_joints);
    uint32_t n = f->n;
    memcpy(rig->tmp_ids, f->strokes, n * sizeof f->strokes[0]);

    int fresh = dst_index == TM_RIG_NEW_FRAME;
    uint32_t dst = dst_index, undo_slot = 0;
    /* Originals of a replaced frame, kept to restore it on failure (the
     * open undo entry holds references, so they stay alive). */
    tm_stroke_id_t *orig = NULL;
    uint32_t n_orig = 0;
    tm_doc_status_t st;
    if (fresh) {
        /* A new frame is one ORDER undo step; the strokes then go into it
         * without a step of their own, so undo takes the frame and its
         * drawing away together. */
        st = tm_doc_frame_add(doc);
        if (st != TM_DOC_OK) {
            if (doc_status) *doc_status = st;
            return TM_RIG_ERR_DOC;
        }
        dst = doc->cur;
        /* A frame inserted before the rigged one moves it along. */
        if (dst <= rig->frame_index) rig->frame_index++;
        undo_slot = (doc->undo_head + doc->n_undo - 1) % TM_UNDO_DEPTH;
    } else {
        tm_doc_change_begin(doc, dst);
        tm_frame_t *d = tm_doc_frame_at(doc, dst);
        /* The replaced strokes are parked at the end of the undo entry's
         * snapshot; its ids[] already lists them. */
        tm_undo_entry_t *e = &doc->undo[(doc->undo_head + doc->n_undo - 1) % TM_UNDO_DEPTH];
        orig = e->ids;
        n_orig = d->n;
        while (d->n) tm_doc_frame_remove(doc, dst, d->n - 1);
    }

    st = TM_DOC_OK;
    for (uint32_t k = 0; k < n && st == TM_DOC_OK; k++) {
        const tm_stroke_t *s = tm_doc_stroke_c(doc, rig->tmp_ids[k]);
        if (!s) continue;
        uint32_t nc = deform_stroke(rig, doc, &pose, s, rig_find(rig, k, rig->tmp_ids[k]));
        int16_t bone = s->bone;
        float width = s->width;
        tm_stroke_id_t id;
        st = tm_doc_stroke_create(doc, rig->tmp_samples, s->n_samples,
                                  nc ? rig->tmp_curve : NULL, nc, width, &id);
        if (st != TM_DOC_OK) break;
        tm_doc_stroke(doc, id)->bone = bone;
        st = tm_doc_frame_append(doc, dst, id);
    }
    if (st == TM_DOC_OK) {
        if (!fresh) tm_doc_change_end(doc);
        return TM_RIG_OK;
    }

    /* A pool filled: put everything back. */
    if (doc_status) *doc_status = st;
    tm_frame_t *d = tm_doc_frame_at(doc, dst);
    while (d && d->n) tm_doc_frame_remove(doc, dst, d->n - 1);
    if (fresh) {
        if (dst < rig->frame_index) rig->frame_index--;
        if (doc->n_undo > 0 &&
            (doc->undo_head + doc->n_undo - 1) % TM_UNDO_DEPTH == undo_slot)
            tm_doc_undo(doc);
        else
            tm_doc_frame_delete(doc);
    } else {
        for (uint32_t i = 0; i < n_orig; i++) tm_doc_frame_append(doc, dst, orig[i]);
        tm_doc_change_end(doc);   /* unchanged: leaves no undo step */
    }
    return TM_RIG_ERR_DOC;
}
