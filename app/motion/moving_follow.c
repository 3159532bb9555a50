/* moving_follow.c — the moving hint's default next pose: the motion's change
 * of pose applied to the drawn skeleton as a change of each bone's angle
 * with a bounded length ratio from the mocap bone's own foreshortening,
 * computed from the drawn anchor (not step on step), averaged over the
 * best-matching frames of several clips (kNN regression: a track per
 * match), following the measured loops, continuations and live parts of
 * cyclic clips (moving_clips.c), and with the previous frame blended
 * with the figure's own step and its drawn pose by the label's fitted
 * coefficients (moving_blend.c).  See tm_moving_hint_cursor_t in
 * moving_hint.h.  Limits: up to TM_MOVING_HINT_NEAR_MAX tracks.
 * No allocation, no state beyond the caller's cursor; libm only. */
#include "moving_hint.h"
#include "moving_clips.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* A mocap bone foreshortened below this fraction of its longest
 * projection turns the drawn bone not at all; the weight rises smoothly to
 * 1 halfway from there to full length (a bone swinging in the picture
 * plane).  In a front view a walking shin is half foreshortened and its
 * projected angle swings wildly with small sideways offsets: copied onto a
 * full-length drawn shin, that is a leg kicking sideways. */
#ifndef TM_MOVING_HINT_ANGLE_FULL_FRAC
#define TM_MOVING_HINT_ANGLE_FULL_FRAC 0.3f
#endif
/* The smallest change of the drawn figure from one frame to the next on a
 * cyclic motion (largest joint displacement, × the drawn height), and how
 * many extra mocap frames a step may take to reach it. */
#ifndef TM_MOVING_HINT_MIN_STEP
#define TM_MOVING_HINT_MIN_STEP 0.004f
#endif
#ifndef TM_MOVING_HINT_MIN_STEP_MAX
#define TM_MOVING_HINT_MIN_STEP_MAX 3
#endif
/* Softening of the length ratio, × the bone's longest projection. */
#define FOLLOW_SOFT 0.2f

static void bone_vec(const float *q, int i, float *x, float *y)
{
    int c = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
    *x = q[2 * c] - q[2 * p];
    *y = q[2 * c + 1] - q[2 * p + 1];
}

static float bone_len(const float *q, int i)
{
    float x, y;
    bone_vec(q, i, &x, &y);
    return sqrtf(x * x + y * y);
}

static float wrap_pi(float a)
{
    while (a > (float)M_PI) a -= 2.0f * (float)M_PI;
    while (a < -(float)M_PI) a += 2.0f * (float)M_PI;
    return a;
}


/* The fade of the near matches' weights (tm_moving_hint_cursor_t). */
#ifndef TM_MOVING_HINT_NEAR_FADE
#define TM_MOVING_HINT_NEAR_FADE 24
#endif

/* as_matched: the match saw the figure's motion (the previous frame's
 * skeleton), so the frame is where it is in the motion: no replay. */
static void track_start(const tm_motion_set_t *set, int clip, int view, int frame, int as_matched,
                        tm_moving_hint_track_t *tr)
{
    tr->clip = clip;
    tr->view = view;
    tr->loops = tr->settled = 0;
    const tm_motion_ref_t *c = &set->clips[clip];
    int loop, live_end, label_loops;
    tm_moving_clip_measure(set, clip, &loop, &live_end, &label_loops);
    tr->t0 = tr->t = as_matched ? frame : tm_moving_play_from(c, loop, frame, view);
    tr->live = c->n_frames - 1;
    if (label_loops && !as_matched) {
        tr->live = tm_moving_live_part_end(c, tr->t0);
    } else if (label_loops) {
        /* matched in a stop with the figure's motion seen: the figure is
         * in that stop too, so the clip plays on through it, up to the end
         * of the live part after it */
        int f = tr->t0;
        float pace = tm_moving_clip_pace(c);
        while (f < c->n_frames - 1 && pace > 0 && !tm_moving_frame_live(c, f, pace)) f++;
        tr->live = f < c->n_frames - 1 ? tm_moving_live_part_end(c, f) : c->n_frames - 1;
    }
    const float *q = tm_motion_ref_joints(c, tr->t0, view);
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        float lr = 0;
        for (int v = 0; v < c->n_views; v++) {
            float l = bone_len(tm_motion_ref_joints(c, tr->t0, v), i);
            if (l > lr) lr = l;
        }
        tr->ang[i] = 0;
        tr->lref[i] = lr;
        tr->soft[i] = FOLLOW_SOFT * lr;
        tr->len0[i] = bone_len(q, i) + tr->soft[i];
    }
}

static int track_usable(const tm_motion_set_t *set, int clip, int view, int t)
{
    if (clip < 0 || clip >= set->n_clips) return 0;
    const tm_motion_ref_t *c = &set->clips[clip];
    return c->joints && c->n_frames > 0 && view >= 0 && view < c->n_views && t >= 0 && t < c->n_frames;
}

static void cursor_sync(tm_moving_hint_cursor_t *cur)
{
    const tm_moving_hint_track_t *tr = &cur->track[0];
    cur->clip = tr->clip;
    cur->view = tr->view;
    cur->t0 = tr->t0;
    cur->t = tr->t;
    cur->loops = tr->loops;
    cur->settled = tr->settled;
}

static void track_step(const tm_motion_set_t *set, tm_moving_hint_track_t *tr, int *from_out, int *next_out);

/* How the near matches' changes combine, measured on their joints'
 * motion over the next TM_MOVING_HINT_NEAR_AGREE frames (each in its own
 * view, × 1/height).  A cyclic motion always moves, so matches that
 * disagree with the best one disagree about its phase (which leg a
 * front-view figure lifts first), not about whether it moves: averaged,
 * opposite phases cancel and the figure stands; each other track's
 * weight is multiplied by the cosine of its motion with track 0's (none
 * below 0).  For a one-shot gesture (and off a gait: cursor_gait)
 * disagreement is the doubt whether and where it moves: the mean change is shown damped by the agreement (the
 * length of the weighted mean motion over the weighted mean length, to
 * the power TM_MOVING_HINT_NEAR_DAMP; 1 when all move alike). */
#ifndef TM_MOVING_HINT_NEAR_AGREE
#define TM_MOVING_HINT_NEAR_AGREE 2
#endif
#ifndef TM_MOVING_HINT_NEAR_DAMP
#define TM_MOVING_HINT_NEAR_DAMP 1
#endif
/* 1 when track 0 goes on in a gait: its label loops and, with the
 * figure's motion seen, the legs keep their pace at the matched frame (a
 * looping label's clip whose legs hold there, a wave or a punch, is a
 * gesture at that frame). */
static int cursor_gait(const tm_motion_set_t *set, const tm_moving_hint_cursor_t *cur, int label_loops)
{
    if (!label_loops || !cur->as_matched) return label_loops;
    const tm_motion_ref_t *c0 = &set->clips[cur->track[0].clip];
    float pace = tm_moving_clip_pace(c0);
    return !(pace > 0) || tm_moving_frame_live(c0, cur->track[0].t0, pace);
}

static void cursor_agree(const tm_motion_set_t *set, tm_moving_hint_cursor_t *cur)
{
    int loop, live_end, label_loops;
    tm_moving_clip_measure(set, cur->track[0].clip, &loop, &live_end, &label_loops);
    if (cur->n_tracks < 2) return;
    float d[TM_MOVING_HINT_NEAR_MAX][2 * TM_JOINT_COUNT], nn[TM_MOVING_HINT_NEAR_MAX];
    for (int n = 0; n < cur->n_tracks; n++) {
        tm_moving_hint_track_t tr = cur->track[n];
        const tm_motion_ref_t *c0 = &set->clips[tr.clip];
        const float *q0 = tm_motion_ref_joints(c0, tr.t, tr.view);
        float h = tm_moving_clip_height(c0);
        int from, next;
        for (int s = 0; s < TM_MOVING_HINT_NEAR_AGREE; s++) track_step(set, &tr, &from, &next);
        const float *q1 = tm_motion_ref_joints(&set->clips[tr.clip], tr.t, tr.view);
        nn[n] = 0;
        for (int j = 0; j < 2 * TM_JOINT_COUNT; j++) {
            d[n][j] = h > 0 ? (q1[j] - q0[j]) / h : 0;
            nn[n] += d[n][j] * d[n][j];
        }
    }
    if (!cursor_gait(set, cur, label_loops)) {
        float sum[2 * TM_JOINT_COUNT] = { 0 }, len = 0, res = 0;
        for (int n = 0; n < cur->n_tracks; n++) {
            len += cur->weight[n] * sqrtf(nn[n]);
            for (int j = 0; j < 2 * TM_JOINT_COUNT; j++) sum[j] += cur->weight[n] * d[n][j];
        }
        for (int j = 0; j < 2 * TM_JOINT_COUNT; j++) res += sum[j] * sum[j];
        if (len > 1e-6f) cur->damp = powf(sqrtf(res) / len, TM_MOVING_HINT_NEAR_DAMP);
        return;
    }
    if (!(nn[0] > 1e-10f)) return;
    for (int n = 1; n < cur->n_tracks; n++) {
        float dot = 0;
        for (int j = 0; j < 2 * TM_JOINT_COUNT; j++) dot += d[n][j] * d[0][j];
        float a = nn[n] > 1e-10f ? dot / sqrtf(nn[n] * nn[0]) : 0;
        cur->weight[n] *= a > 0 ? a : 0;
    }
}

/* With the figure's motion seen (the match's motion, prev → sketch): how
 * each track's capture moved into its matched frame agrees with it, as
 * the cosine of the root-centred joint motions (none below 0).  A capture
 * that came into the pose another way (an arm on its way down, the figure
 * on its way up) or at a stand while the figure moves, is in another
 * phase or timing: its weight is multiplied by the agreement, and the
 * mean change is shown damped by the tracks' mean agreement (the less any
 * capture moved like the figure, the nearer the prediction stays to the
 * drawn pose). */
static void cursor_agree_seen(const tm_motion_set_t *set, const tm_moving_match_t *m, tm_moving_hint_cursor_t *cur)
{
    float oo = 0;
    for (int j = 1; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++) oo += m->motion[j][d] * m->motion[j][d];
    if (!(oo > 1e-8f)) return;
    float wsum = 0, asum = 0;
    float mean[2 * TM_JOINT_COUNT] = { 0 }, msum = 0;
    int loop, live_end, label_loops;
    tm_moving_clip_measure(set, cur->track[0].clip, &loop, &live_end, &label_loops);
    int gait = cursor_gait(set, cur, label_loops);
    for (int n = 0; n < cur->n_tracks; n++) {
        const tm_moving_hint_track_t *tr = &cur->track[n];
        const tm_motion_ref_t *c = &set->clips[tr->clip];
        if (c->n_frames < 2) continue;
        int a = tr->t0 > 0 ? tr->t0 - 1 : 0, b = tr->t0 > 0 ? tr->t0 : 1;
        const float *qa = tm_motion_ref_joints(c, a, tr->view), *qb = tm_motion_ref_joints(c, b, tr->view);
        float om = 0, mm = 0;
        for (int j = 1; j < TM_JOINT_COUNT; j++)
            for (int d = 0; d < 2; d++) {
                float mv = (qb[2 * j + d] - qb[d]) - (qa[2 * j + d] - qa[d]);
                om += m->motion[j][d] * mv;
                mm += mv * mv;
            }
        float ag = mm > 1e-12f ? om / sqrtf(oo * mm) : 0;
        if (ag < 0) ag = 0;
        wsum += cur->weight[n];
        asum += cur->weight[n] * ag;
        /* on a gait track 0 keeps its weight: it carries the motion on;
         * off one (cursor_gait) its weight too counts its agreement, kept
         * at 0.05 at least so the weights never all vanish */
        if (n > 0) cur->weight[n] *= ag;
        else if (!gait) cur->weight[0] *= ag > 0.05f ? ag : 0.05f;
        float h = tm_moving_clip_height(c);
        if (h > 0 && cur->weight[n] > 0) {
            for (int j = 1; j < TM_JOINT_COUNT; j++)
                for (int d = 0; d < 2; d++)
                    mean[2 * j + d] += cur->weight[n] * ((qb[2 * j + d] - qb[d]) - (qa[2 * j + d] - qa[d])) / h;
            msum += cur->weight[n];
        }
    }
    if (wsum > 0) cur->damp *= asum / wsum;
    /* The tempo against the tracks' mean step (what the prediction moves
     * at): the least-squares factor of the figure's motion over it (both
     * in heights), shrunk towards 1 by the share it explains, bounded. */
    float hs = tm_sketch_skeleton_height(&cur->anchor);
    if (!(msum > 0) || !(hs > 0)) return;
    float om = 0, mm = 0;
    for (int j = 1; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++) {
            float mv = mean[2 * j + d] / msum, o = m->motion[j][d] / hs;
            om += o * mv;
            mm += mv * mv;
        }
    if (!(mm > 1e-12f)) return;
    float r = om / mm, r2 = om * om / (mm * oo / (hs * hs));
    cur->seen_fit = r2;
    float t = 1.0f + (r - 1.0f) * r2;
    cur->rate = t < 0.5f ? 0.5f : t > 2.0f ? 2.0f : t;
}

int tm_moving_hint_cursor_start(const tm_motion_set_t *set, const tm_moving_match_t *m,
                                const tm_sketch_skeleton_t *anchor, tm_moving_hint_cursor_t *cur)
{
    if (!set || !m || !anchor || !cur || !set->clips) return -1;
    if (!track_usable(set, m->clip, m->view, m->frame)) return -1;
    cur->anchor = *anchor;
    cur->k = 0;
    int side = m->view_class == TM_MOVING_HINT_VIEW_SIDE;
    cur->lo = side ? TM_MOVING_HINT_LEN_SIDE_MIN : TM_MOVING_HINT_LEN_FLOOR;
    cur->hi = TM_MOVING_HINT_LEN_MAX;
    cur->height_ratio = m->height_ratio > 0 ? m->height_ratio : 1.0f;
    cur->root[0] = cur->root[1] = 0;
    cur->damp = 1.0f;
    cur->rate = m->with_prev && m->tempo > 0 ? m->tempo : 1.0f;
    cur->as_matched = m->with_prev;
    cur->phase = 0;
    cur->has_seen = m->with_prev;
    memcpy(cur->seen, m->motion, sizeof cur->seen);
    const tm_motion_ref_t *mc = &set->clips[m->clip];
    cur->blend_n = m->with_prev && mc->blend_n > 0 && mc->blend_n <= TM_MOVING_HINT_BLEND_K ? mc->blend_n : 0;
    memcpy(cur->blend, mc->blend, sizeof cur->blend);
    cur->seen_fit = 0;
    track_start(set, m->clip, m->view, m->frame, m->with_prev, &cur->track[0]);
    cur->weight[0] = 1.0f;
    cur->n_tracks = 1;
    /* the near list counts only when it belongs to this very match (a
     * caller may move the frame) */
    int own = m->n_near > 1 && m->n_near <= TM_MOVING_HINT_NEAR_MAX && m->near[0].clip == m->clip &&
              m->near[0].frame == m->frame && m->near[0].view == m->view;
    float c0 = own ? m->near[0].cost : 0, bw = c0 + TM_MOVING_HINT_NEAR_EPS;
    for (int k = 1; own && k < m->n_near; k++) {
        const tm_moving_near_t *nr = &m->near[k];
        if (!track_usable(set, nr->clip, nr->view, nr->frame)) continue;
        float w = expf(-(nr->cost - c0) / bw);
        if (!(w > TM_MOVING_HINT_NEAR_WMIN)) continue;
        track_start(set, nr->clip, nr->view, nr->frame, m->with_prev, &cur->track[cur->n_tracks]);
        cur->weight[cur->n_tracks++] = w;
    }
    cursor_agree(set, cur);
    if (m->with_prev) cursor_agree_seen(set, m, cur);
    cursor_sync(cur);
    return 0;
}

/* Bone i's change on track tr at its frame: the angle and length ratio. */
static float track_ratio(const tm_motion_ref_t *c, const tm_moving_hint_track_t *tr, int i)
{
    const float *q = tm_motion_ref_joints(c, tr->t, tr->view);
    return tr->len0[i] > 0 ? (bone_len(q, i) + tr->soft[i]) / tr->len0[i] : 1.0f;
}

/* The pose of the cursor: the anchor's bones turned and scaled by the
 * tracks' weighted mean change, root out. */
static void cursor_pose(const tm_motion_set_t *set, const tm_moving_hint_cursor_t *cur,
                        tm_sketch_skeleton_t *out)
{
    const tm_sketch_skeleton_t *a = &cur->anchor;
    float w[TM_MOVING_HINT_NEAR_MAX], wsum = 0;
    float fade = 1.0f - (float)cur->k / (float)TM_MOVING_HINT_NEAR_FADE;
    if (fade < 0) fade = 0;
    for (int n = 0; n < cur->n_tracks; n++) {
        w[n] = n == 0 ? cur->weight[0] : cur->weight[n] * fade;
        wsum += w[n];
    }
    float damp = 1.0f - (1.0f - cur->damp) * fade;
    out->joints[0][0] = a->joints[0][0] + cur->root[0];
    out->joints[0][1] = a->joints[0][1] + cur->root[1];
    /* tm_skeleton_bones order: a parent is placed before its children. */
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        int ch = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
        float bx = a->joints[ch][0] - a->joints[p][0];
        float by = a->joints[ch][1] - a->joints[p][1];
        float ang = 0, r = 0;
        for (int n = 0; n < cur->n_tracks; n++) {
            if (!(w[n] > 0)) continue;
            const tm_moving_hint_track_t *tr = &cur->track[n];
            ang += w[n] * tr->ang[i];
            r += w[n] * track_ratio(&set->clips[tr->clip], tr, i);
        }
        ang = ang / wsum * damp;
        r = 1.0f + (r / wsum - 1.0f) * damp;
        /* The head keeps its distance from the neck: a drawn head is a
         * circle about its joint, and the rig would squash it with a
         * nodding head's foreshortening. */
        if (ch == TM_JOINT_HEAD) r = 1.0f;
        if (r < cur->lo) r = cur->lo;
        if (r > cur->hi) r = cur->hi;
        float cs = cosf(ang) * r, sn = sinf(ang) * r;
        out->joints[ch][0] = out->joints[p][0] + cs * bx - sn * by;
        out->joints[ch][1] = out->joints[p][1] + sn * bx + cs * by;
    }
    for (int j = 0; j < TM_JOINT_COUNT; j++) out->placed[j] = a->placed[j];
}

/* Weight of one step's angle change of bone i: its projected angle means
 * little while the bone points at the camera. */
static float angle_weight(const tm_moving_hint_track_t *tr, int i, float l0, float l1)
{
    if (!(tr->lref[i] > 0)) return 0;
    float l = (l0 < l1 ? l0 : l1) / tr->lref[i];
    float w = (l - TM_MOVING_HINT_ANGLE_FULL_FRAC) / (1.0f - TM_MOVING_HINT_ANGLE_FULL_FRAC) * 2.0f;
    w = w < 0 ? 0 : w > 1 ? 1 : w;
    return w * w * (3.0f - 2.0f * w);
}

/* One frame on along one track: past its clip's end it loops, continues
 * in another clip or settles (see tm_moving_hint_cursor_t).  *from and
 * *next are the frames of the step taken (equal when settled). */
static void track_step(const tm_motion_set_t *set, tm_moving_hint_track_t *tr, int *from_out, int *next_out)
{
    const tm_motion_ref_t *c = &set->clips[tr->clip];
    int from = tr->t, next = tr->t + 1;
    int loop, live_end, label_loops;
    tm_moving_clip_measure(set, tr->clip, &loop, &live_end, &label_loops);
    /* a clip of a looping label that slows to a rest is left at its live end */
    int end = loop < 0 && label_loops && live_end > tr->t0 ? live_end : c->n_frames - 1;
    /* the cycle's live part ends first (once past it, the clip's own end) */
    if (label_loops && tr->live < end && tr->t <= tr->live) end = tr->live;
    if (!tr->settled && next > end) {
        int nc = tr->clip;
        int j = end == c->n_frames - 1 ? loop : -1;
        if (j < 0) j = tm_moving_continue_elsewhere(set, tr->clip, from, tr->view, label_loops, &nc);
        const tm_motion_ref_t *cn = &set->clips[nc];
        if (j < 0 || j + 1 >= cn->n_frames) {
            if (next < c->n_frames) {
                j = -2;   /* no way on from the live end: play to the end */
            } else {
                tr->settled = 1;   /* a one-shot motion has played through */
            }
        }
        if (j >= 0 && j + 1 < cn->n_frames) {
            /* Re-base the lengths so the ratio goes on from frame j as it
             * stood at the last frame; the angles simply go on adding. */
            const float *ql = tm_motion_ref_joints(c, from, tr->view);
            const float *qj = tm_motion_ref_joints(cn, j, tr->view);
            for (int i = 0; i < TM_BONE_COUNT; i++) {
                float den = bone_len(ql, i) + tr->soft[i];
                if (den > 0) tr->len0[i] *= (bone_len(qj, i) + tr->soft[i]) / den;
            }
            from = j;
            next = j + 1;
            tr->loops++;
            tr->clip = nc;
            c = cn;
            tr->live = label_loops ? tm_moving_live_part_end(c, j) : c->n_frames - 1;
        }
    }
    *from_out = *next_out = tr->t;
    if (tr->settled) return;
    const float *q0 = tm_motion_ref_joints(c, from, tr->view);
    const float *q1 = tm_motion_ref_joints(c, next, tr->view);
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        float x0, y0, x1, y1;
        bone_vec(q0, i, &x0, &y0);
        bone_vec(q1, i, &x1, &y1);
        float w = angle_weight(tr, i, sqrtf(x0 * x0 + y0 * y0), sqrtf(x1 * x1 + y1 * y1));
        if (w > 0) tr->ang[i] += w * wrap_pi(atan2f(y1, x1) - atan2f(y0, x0));
    }
    tr->t = next;
    *from_out = from;
    *next_out = next;
}

/* Every track one frame on; the root follows track 0 (travel). */
static void cursor_advance(const tm_motion_set_t *set, tm_moving_hint_cursor_t *cur, int travel)
{
    for (int n = 0; n < cur->n_tracks; n++) {
        int from, next;
        track_step(set, &cur->track[n], &from, &next);
        const tm_motion_ref_t *c = &set->clips[cur->track[n].clip];
        if (n == 0 && travel && c->root && next != from) {
            const float *r0 = c->root + ((long)from * c->n_views + cur->track[0].view) * 2;
            const float *r1 = c->root + ((long)next * c->n_views + cur->track[0].view) * 2;
            cur->root[0] += (r1[0] - r0[0]) * cur->height_ratio;
            cur->root[1] += (r1[1] - r0[1]) * cur->height_ratio;
        }
    }
}

/* Largest joint displacement between two poses. */
static float pose_move(const tm_sketch_skeleton_t *a, const tm_sketch_skeleton_t *b)
{
    float mv = 0;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        float dx = a->joints[j][0] - b->joints[j][0], dy = a->joints[j][1] - b->joints[j][1];
        float d = dx * dx + dy * dy;
        if (d > mv) mv = d;
    }
    return sqrtf(mv);
}

/* With the figure's motion seen and the label's blend fitted
 * (tm_moving_blend_fit): frame k is the drawn pose plus a_k × the
 * captures' change plus b_k × k × the seen step, the seen step counted by
 * the cube of the share of it the captures' mean step explains (seen_fit:
 * a drawn step that is mostly tap noise counts little).  Past the fitted
 * frames the coefficients go back to (1, 0) over TM_MOVING_HINT_NEAR_FADE
 * frames, the seen step held at its last fitted reach meanwhile: far
 * ahead the captures carry the motion.  Root-centred. */
static void cursor_blend(tm_moving_hint_cursor_t *cur, tm_sketch_skeleton_t *out)
{
    if (!cur->has_seen || cur->blend_n < 1 || cur->k < 1) return;
    int kk = cur->k <= cur->blend_n ? cur->k : cur->blend_n;
    float g = cur->seen_fit * cur->seen_fit * cur->seen_fit;
    /* the seen step is carried on no faster than it was drawn (the
     * velocity baseline's pace), whatever the coefficient */
    float a = cur->blend[kk - 1][0], w = cur->blend[kk - 1][1] * g;
    w = w > 1.0f ? 1.0f : w < -1.0f ? -1.0f : w;
    float b = w * (float)kk;
    if (cur->k > cur->blend_n) {
        float f = TM_MOVING_HINT_NEAR_FADE > cur->blend_n
                      ? (float)(TM_MOVING_HINT_NEAR_FADE - cur->k) / (float)(TM_MOVING_HINT_NEAR_FADE - cur->blend_n)
                      : 0.0f;
        if (f < 0) f = 0;
        a = 1.0f + (a - 1.0f) * f;
        b *= f;
    }
    const tm_sketch_skeleton_t *an = &cur->anchor;
    for (int j = 1; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++) {
            float s = an->joints[j][d] - an->joints[0][d];
            float m = out->joints[j][d] - out->joints[0][d];
            out->joints[j][d] = out->joints[0][d] + s + a * (m - s) + b * cur->seen[j][d];
        }
}

int tm_moving_hint_cursor_step(const tm_motion_set_t *set, tm_moving_hint_cursor_t *cur,
                               int travel, tm_sketch_skeleton_t *out)
{
    if (!set || !cur || !out || !set->clips || cur->n_tracks < 1 || cur->n_tracks > TM_MOVING_HINT_NEAR_MAX)
        return -1;
    for (int n = 0; n < cur->n_tracks; n++) {
        const tm_moving_hint_track_t *tr = &cur->track[n];
        if (!track_usable(set, tr->clip, tr->view, tr->t)) return -1;
    }
    if (cur->rate != 1.0f) {
        /* At the visitor's tempo: whole mocap frames, then the pose a
         * fraction of the way to the next one. */
        cur->phase += cur->rate;
        for (; cur->phase >= 1.0f; cur->phase -= 1.0f) cursor_advance(set, cur, travel);
        cur->k++;
        cursor_pose(set, cur, out);
        if (cur->phase > 1e-3f) {
            tm_moving_hint_cursor_t ahead = *cur;
            tm_sketch_skeleton_t b;
            cursor_advance(set, &ahead, travel);
            cursor_pose(set, &ahead, &b);
            for (int j = 0; j < TM_JOINT_COUNT; j++)
                for (int d = 0; d < 2; d++) out->joints[j][d] += cur->phase * (b.joints[j][d] - out->joints[j][d]);
        }
        cursor_blend(cur, out);
        cursor_sync(cur);
        return cur->t;
    }
    /* A cyclic motion never holds: where the captures move too slowly for
     * the drawn figure to change visibly (a shuffling walk), the clips go
     * on, up to TM_MOVING_HINT_MIN_STEP_MAX frames more, until it does. */
    int loop, live_end, label_loops;
    tm_moving_clip_measure(set, cur->track[0].clip, &loop, &live_end, &label_loops);
    /* (not when the match saw the figure's motion: a stop is then the
     * figure's own) */
    if (cur->as_matched) label_loops = 0;
    tm_sketch_skeleton_t before;
    if (label_loops) cursor_pose(set, cur, &before);
    cursor_advance(set, cur, travel);
    cur->k++;
    cursor_pose(set, cur, out);
    float min_move = TM_MOVING_HINT_MIN_STEP * tm_sketch_skeleton_height(&cur->anchor);
    for (int e = 0; label_loops && e < TM_MOVING_HINT_MIN_STEP_MAX && pose_move(out, &before) < min_move; e++) {
        cursor_advance(set, cur, travel);
        cursor_pose(set, cur, out);
    }
    cursor_blend(cur, out);
    cursor_sync(cur);
    return cur->t;
}
