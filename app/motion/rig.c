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

/* The automatic rule over the bones in mask (bit i: bone i). */
static tm_rig_point_t point_weights_in(const float joints[TM_JOINT_COUNT][2], float eps, float x, float y,
                                       uint32_t mask)
{
    float d2[TM_BONE_COUNT];
    int k1 = -1;
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        if (!(mask >> i & 1u)) continue;
        d2[i] = seg_dist2(x, y, joints[tm_skeleton_bones[i].parent],
                          joints[tm_skeleton_bones[i].child]);
        if (k1 < 0 || d2[i] < d2[k1]) k1 = i;
    }
    if (k1 < 0) k1 = 0;
    /* The second bone is the nearest of those sharing a joint with the
     * nearest one: blending across unrelated limbs that happen to be close
     * (a hand on a thigh) would tear the stroke. */
    int k2 = -1;
    for (int i = 0; i < TM_BONE_COUNT; i++)
        if ((mask >> i & 1u) && bones_adjacent(k1, i) && (k2 < 0 || d2[i] < d2[k2])) k2 = i;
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

#define ALL_BONES ((1u << TM_BONE_COUNT) - 1u)

tm_rig_point_t tm_rig_point_weights(const float joints[TM_JOINT_COUNT][2],
                                    float eps, float x, float y)
{
    return point_weights_in(joints, eps, x, y, ALL_BONES);
}

/* The bones a stroke carried mostly by bone d may use: d's chain (trunk,
 * an arm or a leg: bones 0–2, 3–5, 6–8, 9–11, 12–14) and the bones sharing
 * a joint with it.  So a head circle that an arm raised beside it passes
 * near stays on the trunk, and a leg drawn over the other leg (a front
 * view of a stride) follows one leg instead of zig-zagging between two. */
static uint32_t stroke_bones(int d)
{
    int c = d < 3 ? 0 : (d - 3) / 3 + 1;
    int first = c ? 3 * c : 0, last = c ? 3 * c + 2 : 2;
    uint32_t m = 0;
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        int in = i >= first && i <= last;
        for (int k = first; k <= last && !in; k++) in = bones_adjacent(k, i);
        if (in) m |= 1u << i;
    }
    return m;
}

/* ---- eq. 3: binding matrices ------------------------------------------------- */
/* B_k = R(θ_k)·T(−J_p) for every bone of joints, R = [u_y −u_x; u_x u_y]
 * turning the bone direction u onto +Y.  A bone of no length has no
 * direction: B is then T(−J_p), and its points only follow the parent joint
 * (tm_rig_pose_make treats it the same way).  len: L_k (0 for such a bone). */
static void bind_matrices(const float joints[TM_JOINT_COUNT][2],
                          float b[TM_BONE_COUNT][6], float len[TM_BONE_COUNT])
{
    for (int k = 0; k < TM_BONE_COUNT; k++) {
        const float *p = joints[tm_skeleton_bones[k].parent];
        const float *c = joints[tm_skeleton_bones[k].child];
        float dx = c[0] - p[0], dy = c[1] - p[1];
        float l0 = sqrtf(dx * dx + dy * dy);
        float ux = 0.0f, uy = 1.0f;
        if (l0 < 1e-6f) l0 = 0.0f;
        else { ux = dx / l0; uy = dy / l0; }
        b[k][0] = uy;  b[k][1] = -ux; b[k][2] = -(uy * p[0] - ux * p[1]);
        b[k][3] = ux;  b[k][4] = uy;  b[k][5] = -(ux * p[0] + uy * p[1]);
        len[k] = l0;
    }
}

/* A point's coordinates in its bones' frames: (lx, ly) = B_k p (eq. 3). */
static inline tm_rig_local_t point_local(const float b[TM_BONE_COUNT][6],
                                         tm_rig_point_t pt, float x, float y)
{
    const float *b0 = b[pt.bone[0]], *b1 = b[pt.bone[1]];
    tm_rig_local_t l;
    l.x0 = b0[0] * x + b0[1] * y + b0[2];
    l.y0 = b0[3] * x + b0[4] * y + b0[5];
    l.x1 = b1[0] * x + b1[1] * y + b1[2];
    l.y1 = b1[3] * x + b1[4] * y + b1[5];
    return l;
}

/* Clamps without a branch where the target has min/max instructions
 * (fminnm/fmaxnm on aarch64); the same values as the comparisons. */
#if defined(__aarch64__)
#define RIG_MIN(a, b) fminf(a, b)
#define RIG_MAX(a, b) fmaxf(a, b)
#else
#define RIG_MIN(a, b) ((a) < (b) ? (a) : (b))
#define RIG_MAX(a, b) ((a) > (b) ? (a) : (b))
#endif

/* ---- binding ------------------------------------------------------------------ */
/* A closed stroke around the head joint, smaller than the skeleton's
 * height: the head's outline.  It belongs to the head even where raised
 * arms, drawn from the neck, pass closer to its points than the short
 * neck→head bone does.  (Cartoon heads are big: up to the height.) */
static int is_head_outline(const tm_rig_t *rig, const tm_stroke_t *s, const tm_sample_t *smp)
{
    if (s->n_samples < 8) return 0;
    float x0 = smp[0].x, x1 = x0, y0 = smp[0].y, y1 = y0;
    for (uint32_t i = 1; i < s->n_samples; i++) {
        x0 = RIG_MIN(x0, smp[i].x); x1 = RIG_MAX(x1, smp[i].x);
        y0 = RIG_MIN(y0, smp[i].y); y1 = RIG_MAX(y1, smp[i].y);
    }
    const float *h = rig->bind[TM_JOINT_HEAD];
    float diag = sqrtf((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0));
    float gap = hypotf(smp[s->n_samples - 1].x - smp[0].x, smp[s->n_samples - 1].y - smp[0].y);
    float height = rig->eps / TM_RIG_EPS_FRAC;
    return gap < 0.25f * diag && diag < height && h[0] > x0 && h[0] < x1 && h[1] > y0 && h[1] < y1;
}

static void bind_stroke(tm_rig_t *rig, const tm_doc_t *doc,
                        const float b[TM_BONE_COUNT][6],
                        const tm_stroke_t *s, tm_rig_stroke_t *rs)
{
    const tm_sample_t *smp = tm_doc_stroke_samples(doc, s);
    const tm_vec2_t *cv = tm_doc_stroke_curve(doc, s);
    tm_rig_point_t *pt = rig->points + rs->off;
    tm_rig_local_t *loc = rig->local + rs->off;
    float acc[TM_BONE_COUNT] = { 0 };
    int manual = s->bone >= 0 && s->bone < TM_BONE_COUNT;
    tm_rig_point_t rigid = { { (uint8_t)(manual ? s->bone : 0),
                               (uint8_t)(manual ? s->bone : 0) }, 65535 };
    for (uint32_t i = 0; i < rs->n_samples + rs->n_curve; i++) {
        float x = i < rs->n_samples ? smp[i].x : cv[i - rs->n_samples].x;
        float y = i < rs->n_samples ? smp[i].y : cv[i - rs->n_samples].y;
        pt[i] = manual ? rigid : tm_rig_point_weights(rig->bind, rig->eps, x, y);
        loc[i] = point_local(b, pt[i], x, y);
        float w = pt[i].w * (1.0f / 65535.0f);
        acc[pt[i].bone[0]] += w;
        acc[pt[i].bone[1]] += 1.0f - w;
    }
    int best = 0;
    for (int k = 1; k < TM_BONE_COUNT; k++)
        if (acc[k] > acc[best]) best = k;
    if (!manual && is_head_outline(rig, s, smp)) best = TM_JOINT_HEAD - 1;
    if (!manual) {
        /* Points that reached bones outside the stroke's own chain are
         * bound again within it. */
        uint32_t mask = stroke_bones(best);
        for (uint32_t i = 0; i < rs->n_samples + rs->n_curve; i++) {
            if ((mask >> pt[i].bone[0] & 1u) && (mask >> pt[i].bone[1] & 1u)) continue;
            float x = i < rs->n_samples ? smp[i].x : cv[i - rs->n_samples].x;
            float y = i < rs->n_samples ? smp[i].y : cv[i - rs->n_samples].y;
            pt[i] = point_weights_in(rig->bind, rig->eps, x, y, mask);
            loc[i] = point_local(b, pt[i], x, y);
        }
    }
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
    float b[TM_BONE_COUNT][6], len[TM_BONE_COUNT];
    bind_matrices(rig->bind, b, len);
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
        if (s) bind_stroke(rig, doc, (const float (*)[6])b, s, rs);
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
    float b[TM_BONE_COUNT][6], len[TM_BONE_COUNT];
    bind_matrices(rig->bind, b, len);
    bind_stroke(rig, doc, (const float (*)[6])b, s, rs);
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
    float len[TM_BONE_COUNT];
    bind_matrices(old_joints, pose->bind, len);
    for (int k = 0; k < TM_BONE_COUNT; k++) {
        int c = tm_skeleton_bones[k].child, p = tm_skeleton_bones[k].parent;
        float nx = new_joints[c][0] - new_joints[p][0];
        float ny = new_joints[c][1] - new_joints[p][1];
        float l0 = len[k], l1 = sqrtf(nx * nx + ny * ny);
        /* The old direction u is row 2 of B_k. */
        float ux = pose->bind[k][3], uy = pose->bind[k][4];
        float vx, vy;
        if (l0 == 0.0f) {
            /* A bone of no length has no direction to follow: its points
             * only move with the parent joint. */
            vx = 0.0f;
            vy = 1.0f;
            l1 = 0.0f;
        } else {
            /* A bone shrunk to nothing keeps its old direction. */
            vx = l1 < 1e-6f ? ux : nx / l1;
            vy = l1 < 1e-6f ? uy : ny / l1;
        }
        /* M_k = T(J'_p)·R(θ'_k)⁻¹ (the inverse rotation is the transpose),
         * S_k the stretch along the bone. */
        float *f = pose->frame[k];
        f[0] = new_joints[p][0];
        f[1] = new_joints[p][1];
        f[2] = vy;  f[3] = -vx;     /* c0: where the bone's x axis goes */
        f[4] = vx;  f[5] = vy;      /* c1: where the bone's y axis goes */
        f[6] = l0 > 0 ? l1 / l0 - 1.0f : 0.0f;
        f[7] = l0;
    }
}


/* M_k · S_k of the new pose applied to a bone-frame point (lx, ly) = B_k p
 * (eq. 3 with the stretch; see tm_rig_pose_t). */
static inline void bone_apply(const float *restrict f, float lx, float ly,
                              float *ox, float *oy)
{
    float c = RIG_MIN(RIG_MAX(ly, 0.0f), f[7]);
    float ly2 = ly + f[6] * c;
    *ox = f[0] + lx * f[2] + ly2 * f[4];
    *oy = f[1] + lx * f[3] + ly2 * f[5];
}

/* Σ_k w_k M_k S_k B_k p over the point's (at most two) bones: linear blend
 * skinning, from the point's bone-frame coordinates. */
static inline tm_vec2_t deform_local(const tm_rig_pose_t *restrict pose,
                                     tm_rig_point_t pt, tm_rig_local_t l)
{
    tm_vec2_t r;
    bone_apply(pose->frame[pt.bone[0]], l.x0, l.y0, &r.x, &r.y);
    if (pt.w == 65535 || pt.bone[0] == pt.bone[1]) return r;
    float bx, by;
    bone_apply(pose->frame[pt.bone[1]], l.x1, l.y1, &bx, &by);
    float w = (float)pt.w * (1.0f / 65535.0f);
    r.x = bx + w * (r.x - bx);
    r.y = by + w * (r.y - by);
    return r;
}

tm_vec2_t tm_rig_deform_point(const tm_rig_pose_t *pose, tm_rig_point_t pt,
                              float x, float y)
{
    return deform_local(pose, pt, point_local(pose->bind, pt, x, y));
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

/* Deformed samples straight into the document (dst), pressure and time
 * kept, and their exact extent in bb (for tm_doc_stroke_commit). */
static void deform_samples(const tm_rig_pose_t *restrict pose,
                           const tm_rig_point_t *restrict pt,
                           const tm_rig_local_t *restrict loc,
                           const tm_sample_t *restrict src,
                           tm_sample_t *restrict dst, uint32_t n, float bb[4])
{
    float lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
    for (uint32_t i = 0; i < n; i++) {
        tm_vec2_t q = deform_local(pose, pt[i], loc[i]);
        tm_sample_t o = src[i];     /* pressure and time kept */
        o.x = q.x;
        o.y = q.y;
        dst[i] = o;
        /* the extent in the same pass (x and y side by side) */
        lo[0] = RIG_MIN(lo[0], q.x);
        lo[1] = RIG_MIN(lo[1], q.y);
        hi[0] = RIG_MAX(hi[0], q.x);
        hi[1] = RIG_MAX(hi[1], q.y);
    }
    bb[0] = lo[0]; bb[1] = lo[1]; bb[2] = hi[0]; bb[3] = hi[1];
}

static void deform_curve(const tm_rig_pose_t *restrict pose,
                         const tm_rig_point_t *restrict pt,
                         const tm_rig_local_t *restrict loc,
                         tm_vec2_t *restrict dst, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) dst[i] = deform_local(pose, pt[i], loc[i]);
}

/* A stroke the rig does not know (drawn after rigging): weights and
 * bone-frame coordinates on the fly, by the automatic rule (or its manual
 * bone).  Samples from src into dst; curve (may be NULL) in place. */
static void deform_unbound(const tm_rig_t *rig, const tm_rig_pose_t *pose,
                           const tm_stroke_t *s, const tm_sample_t *src,
                           tm_sample_t *dst, const tm_vec2_t *cv, tm_vec2_t *dcv,
                           uint32_t nc, float bb[4])
{
    int manual = s->bone >= 0 && s->bone < TM_BONE_COUNT;
    tm_rig_point_t rigid = { { (uint8_t)(manual ? s->bone : 0),
                               (uint8_t)(manual ? s->bone : 0) }, 65535 };
    bb[0] = bb[1] = INFINITY;
    bb[2] = bb[3] = -INFINITY;
    for (uint32_t i = 0; i < s->n_samples + nc; i++) {
        float x = i < s->n_samples ? src[i].x : cv[i - s->n_samples].x;
        float y = i < s->n_samples ? src[i].y : cv[i - s->n_samples].y;
        tm_rig_point_t w = manual ? rigid : tm_rig_point_weights(rig->bind, rig->eps, x, y);
        tm_vec2_t q = tm_rig_deform_point(pose, w, x, y);
        if (i < s->n_samples) {
            dst[i] = src[i];
            dst[i].x = q.x;
            dst[i].y = q.y;
            bb[0] = RIG_MIN(bb[0], q.x);
            bb[1] = RIG_MIN(bb[1], q.y);
            bb[2] = RIG_MAX(bb[2], q.x);
            bb[3] = RIG_MAX(bb[3], q.y);
        } else {
            dcv[i - s->n_samples] = q;
        }
    }
}

/* Deforms stroke s into a new stroke of the document, written in place
 * (tm_doc_stroke_reserve/commit): samples and control points moved, the
 * curve kept (no refit) when it has one. */
static tm_doc_status_t deform_stroke(const tm_rig_t *rig, tm_doc_t *doc,
                                     const tm_rig_pose_t *pose, const tm_stroke_t *s,
                                     const tm_rig_stroke_t *rs, tm_stroke_id_t *id)
{
    uint32_t ns = s->n_samples, nc = s->n_curve >= 4 ? s->n_curve : 0;
    tm_sample_t *dst;
    tm_vec2_t *dcv;
    tm_doc_status_t st = tm_doc_stroke_reserve(doc, ns, nc, &dst, &dcv);
    if (st != TM_DOC_OK) return st;
    /* The reservation may have compacted the arenas: the source's data are
     * fetched after it. */
    const tm_sample_t *smp = tm_doc_stroke_samples(doc, s);
    const tm_vec2_t *cv = tm_doc_stroke_curve(doc, s);
    float bb[4];
    if (rs && rs->n_samples == ns && rs->n_curve == s->n_curve) {
        /* The common case: every point's weights and bone-frame
         * coordinates were stored at binding. */
        const tm_rig_point_t *pt = rig->points + rs->off;
        const tm_rig_local_t *loc = rig->local + rs->off;
        deform_samples(pose, pt, loc, smp, dst, ns, bb);
        deform_curve(pose, pt + ns, loc + ns, dcv, nc);
    } else {
        deform_unbound(rig, pose, s, smp, dst, cv, dcv, nc, bb);
    }
    return tm_doc_stroke_commit(doc, bb, s->width, id);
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
        tm_stroke_id_t id;
        st = deform_stroke(rig, doc, &pose, s, rig_find(rig, k, rig->tmp_ids[k]), &id);
        if (st != TM_DOC_OK) break;
        tm_doc_stroke(doc, id)->bone = s->bone;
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
