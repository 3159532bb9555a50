/* guess_strokes.c — the skeleton guess, stroke side: limbs the axis of
 * guess.c merges or misses, read back from the strokes themselves (chains
 * of strokes drawn end to end from the trunk), and the sides of legs seen
 * from the side.  Used by guess_fit.c; an image (no strokes) leaves all
 * of this to the axis.  No allocation; libm only. */
#include <math.h>
#include <string.h>

#include "guess_internal.h"

/* Distance from p to the segment a–b. */
static float seg_dist(const float p[2], const float a[2], const float b[2])
{
    float dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy;
    float t = l2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    float q[2] = { a[0] + t * dx, a[1] + t * dy };
    return tm_guess_dist(p, q);
}

/* The chain of strokes drawn end to end from stroke end e0 (at most
 * three, each next the nearest end within gap cells): its far end, the first joint between two
 * of its strokes, its length.  Returns 1 when the chain has a joint. */
static int stroke_chain(const tm_guess_t *g, int e0, float gap, float far[2], float joint[2], float *len)
{
    int cur = e0, has_joint = 0;
    *len = 0;
    for (int step = 0; step < 3; step++) {
        int si = cur / 2, npt = g->stroke_npt[si];
        const float (*P)[2] = (const float (*)[2])&g->stroke_pts[g->stroke_pt0[si]];
        for (int q = 1; q < npt; q++) *len += tm_guess_dist(P[q - 1], P[q]);
        memcpy(far, g->stroke_ends[cur ^ 1], 2 * sizeof far[0]);
        int next = -1;
        float nd = gap * g->cell;
        for (int q = 0; q < g->n_stroke_ends; q++)
            if (q / 2 != si && q / 2 != e0 / 2 && tm_guess_dist(g->stroke_ends[q], far) < nd) {
                nd = tm_guess_dist(g->stroke_ends[q], far);
                next = q;
            }
        if (next < 0) break;
        if (!has_joint) { memcpy(joint, far, 2 * sizeof joint[0]); has_joint = 1; }
        cur = next;
    }
    return has_joint;
}

/* An arm that thinning merged with the body (hanging close to it), read
 * back from the strokes: the longest chain of strokes drawn end to end
 * from near the shoulder point x whose far end is clear of the trunk, the
 * head and the limbs already found (n of them in found[]).  Its bend is
 * where two of its strokes meet, else at ratio.  1 when found. */
int tm_guess_arm_from_strokes(tm_guess_t *g, const float x[2], const float down[2], const float (*J)[2],
                            const limb_t *found, int n, float ratio, limb_t *L)
{
    float H = g->height, best = 0;
    /* the arms leave the trunk near x, or a little down it (a neck
     * placed inside a large head circle) */
    float x2[2] = { x[0] + 0.12f * H * down[0], x[1] + 0.12f * H * down[1] };
    for (int e0 = 0; e0 < g->n_stroke_ends; e0++) {
        if (tm_guess_dist(g->stroke_ends[e0], x) > 0.05f * H && seg_dist(g->stroke_ends[e0], x, x2) > 0.02f * H) continue;
        float far[2], joint[2] = { 0, 0 }, len = 0;
        int has_joint = stroke_chain(g, e0, 1.5f, far, joint, &len);
        if (len < 0.15f * H || len > 0.7f * H || len <= best) continue;
        if (tm_guess_dist(far, x) < 0.1f * H || tm_guess_dist(far, J[TM_JOINT_HEAD]) < 0.1f * H) continue;
        if (seg_dist(far, J[TM_JOINT_NECK], J[TM_JOINT_ROOT]) < 0.04f * H) continue;
        int clash = 0;
        for (int i = 0; i < n; i++)
            if (tm_guess_dist(far, found[i].tip) < 0.05f * H || tm_guess_dist(far, found[i].mid) < 0.05f * H) clash = 1;
        if (clash) continue;
        best = len;
        memcpy(L->start, g->stroke_ends[e0], sizeof L->start);
        memcpy(L->tip, far, sizeof L->tip);
        const float *st = g->stroke_ends[e0];
        if (has_joint && tm_guess_dist(joint, st) > 0.2f * len && tm_guess_dist(joint, far) > 0.2f * len) {
            memcpy(L->mid, joint, sizeof L->mid);
        } else {
            L->mid[0] = st[0] + ratio * (far[0] - st[0]);
            L->mid[1] = st[1] + ratio * (far[1] - st[1]);
        }
        L->sharp = 1;
    }
    return best > 0;
}

/* Two legs that thinning merged into one line (drawn close together),
 * read back from their strokes: of the chains of strokes that set off
 * downwards from near the pelvis x, as long as a leg (and 0.7 of the
 * longest), the two whose far ends are farthest apart, when that is more than two cells and they
 * share no stroke.  Knees where two of a chain's strokes meet, else at
 * ratio.  1 when found (into L[0], L[1]). */
int tm_guess_legs_from_strokes(tm_guess_t *g, const float x[2], float ratio, limb_t L[2])
{
    float H = g->height, best = 2.0f * g->cell;
    float far[TM_GUESS_MAX_ENDS][2], joint[TM_GUESS_MAX_ENDS][2], lens[TM_GUESS_MAX_ENDS], longest = 0;
    int e0s[TM_GUESS_MAX_ENDS], has_j[TM_GUESS_MAX_ENDS], n = 0, bi = -1, bj = -1;
    for (int e0 = 0; e0 < g->n_stroke_ends && n < TM_GUESS_MAX_ENDS; e0++) {
        if (tm_guess_dist(g->stroke_ends[e0], x) > 0.05f * H || g->stroke_dirs[e0][1] < 0.5f) continue;
        has_j[n] = stroke_chain(g, e0, 3.0f, far[n], joint[n], &lens[n]);
        if (lens[n] < 0.15f * H || lens[n] > 0.8f * H || far[n][1] < x[1] + 0.12f * H) continue;
        if (lens[n] > longest) longest = lens[n];
        e0s[n++] = e0;
    }
    /* whole legs, not a thigh whose shin stroke starts apart */
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            float d = tm_guess_dist(far[i], far[j]);
            if (lens[i] < 0.7f * longest || lens[j] < 0.7f * longest) continue;
            if (e0s[i] / 2 != e0s[j] / 2 && d > best) { best = d; bi = i; bj = j; }
        }
    if (bi < 0) return 0;
    const int pick[2] = { bi, bj };
    for (int k = 0; k < 2; k++) {
        int i = pick[k];
        memset(&L[k], 0, sizeof L[k]);
        memcpy(L[k].start, x, sizeof L[k].start);
        memcpy(L[k].tip, far[i], sizeof L[k].tip);
        if (has_j[i] && tm_guess_dist(joint[i], x) > 0.2f * H * 0.3f && tm_guess_dist(joint[i], far[i]) > 0.2f * H * 0.3f) {
            memcpy(L[k].mid, joint[i], sizeof L[k].mid);
        } else {
            L[k].mid[0] = x[0] + ratio * (far[i][0] - x[0]);
            L[k].mid[1] = x[1] + ratio * (far[i][1] - x[1]);
        }
        L[k].sharp = 1;
    }
    g->units += (uint32_t)g->n_stroke_ends / 4u;
    return 1;
}

/* Signed offset of joint j0 + 1 (a knee) from the line of j0 and j0 + 2,
 * screen x of the perpendicular, over the height. */
static float bend_offset(const float (*J)[2], int j0, float h)
{
    const float *a = J[j0], *m = J[j0 + 1], *b = J[j0 + 2];
    float dx = b[0] - a[0], dy = b[1] - a[1], l = sqrtf(dx * dx + dy * dy);
    if (l < 1e-3f) return 0;
    float cr = ((m[0] - a[0]) * dy - (m[1] - a[1]) * dx) / l;   /* > 0: the knee on the chord's screen right, legs down */
    return (dy >= 0 ? cr : -cr) / h;
}

/* Legs seen from the side: a knee bent clearly (a bend is visible only
 * across the line of sight; seen from the front the knee bends towards
 * the viewer), and not both knees bent to opposite sides (a frontal squat
 * or bow legs, mirror images).  Walking, the arms swing against the
 * legs: the arm ahead is on the other side from the leg ahead.  So when
 * the legs show from the side and the arms are apart, the leg on the same
 * screen side as the left arm is the right leg (either way round is the
 * same drawing of a walk and of its mirror; the moving hint then reads a
 * side view from the opposite swings, sketch_view.c).  Used on the stick
 * reading only: a stick figure's legs start at one point and nothing else
 * tells their sides, an outline's start at two hips, which do.  Real
 * walks do not always swing against the legs (arms lag; some captures
 * swing one side together at some phases), so this is a preference, not
 * a certainty.  half_width: the legs' half-width over the height. */
void tm_guess_legs_against_arms(const tm_guess_t *g, tm_guess_fit_t *F, float half_width)
{
    float (*J)[2] = F->joints, H = g->height;
    float b0 = bend_offset((const float (*)[2])J, TM_JOINT_L_HIP, H), b1 = bend_offset((const float (*)[2])J, TM_JOINT_R_HIP, H);
    /* an outline's axis wavers by about its half-width where the limb
     * meets the body */
    const float thr = TM_GUESS_KNEE_BEND > half_width ? TM_GUESS_KNEE_BEND : half_width;
    int bent0 = fabsf(b0) > thr, bent1 = fabsf(b1) > thr;
    if (!bent0 && !bent1) return;
    if (bent0 && bent1 && (b0 > 0) != (b1 > 0)) return;
    float arm = J[TM_JOINT_L_ELBOW][0] + J[TM_JOINT_L_WRIST][0] - J[TM_JOINT_R_ELBOW][0] - J[TM_JOINT_R_WRIST][0];
    float leg = J[TM_JOINT_L_KNEE][0] + J[TM_JOINT_L_ANKLE][0] - J[TM_JOINT_R_KNEE][0] - J[TM_JOINT_R_ANKLE][0];
    if (fabsf(arm) < 0.05f * H || fabsf(leg) < 0.05f * H || (arm > 0) != (leg > 0)) return;
    for (int j = TM_JOINT_L_HIP; j < TM_JOINT_L_HIP + 3; j++) {
        float t[2] = { J[j][0], J[j][1] };
        memcpy(J[j], J[j + 3], sizeof t);
        memcpy(J[j + 3], t, sizeof t);
        uint8_t q = F->guessed[j];
        F->guessed[j] = F->guessed[j + 3];
        F->guessed[j + 3] = q;
    }
    F->left_on_right = 0;
}

