/* moving_hint.c — scale factors (paper eq. 1), matching (eq. 2) and the next
 * skeleton (Algorithm 1) of the moving pose hint.  See moving_hint.h.
 * No allocation, no state; libm only. */
#include "moving_hint.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

#include "tm_status.h"

TM_STATUS_TEXT_DEFINE(tm_moving_hint_status_text, tm_moving_hint_status_t, TM_MOVING_HINT_STATUS_LIST)

int tm_sketch_skeleton_complete(const tm_sketch_skeleton_t *s)
{
    if (!s) return 0;
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        if (!s->placed[j]) return 0;
    return 1;
}

float tm_sketch_skeleton_height(const tm_sketch_skeleton_t *s)
{
    return s ? tm_skeleton_height(&s->joints[0][0], 2) : 0.0f;
}

void tm_motion_ref_from_clip2d(const tm_clip2d_t *clip, tm_motion_ref_t *ref)
{
    ref->name = clip->name;
    ref->label = clip->label;
    ref->fps = clip->fps;
    ref->n_frames = clip->n_frames;
    ref->n_views = clip->n_views;
    ref->mirrored = clip->mirrored;
    ref->height = clip->height;
    ref->yaw_deg = clip->yaw_deg;
    ref->joints = clip->joints;
    ref->root = clip->root;
    ref->measured = ref->loop = ref->live_end = ref->label_loops = 0;
    ref->pace = 0;
    ref->misread = NULL;
    ref->blend_n = 0;
}

/* ---- eq. 1 ------------------------------------------------------------------ */
static float bone_length(const float *pose, int i)
{
    int c = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
    float dx = pose[2 * c] - pose[2 * p], dy = pose[2 * c + 1] - pose[2 * p + 1];
    return sqrtf(dx * dx + dy * dy);
}

tm_moving_hint_status_t tm_moving_hint_bone_scale(const float *sketch, float sketch_h,
                                         const float *mocap, float mocap_h,
                                         float scale[TM_BONE_COUNT],
                                         float inv_scale[TM_BONE_COUNT])
{
    if (!sketch || !mocap || !scale || !inv_scale) return TM_MOVING_HINT_ERR_ARGUMENT;
    if (!(sketch_h > 0) || !(mocap_h > 0) || !isfinite(sketch_h) ||
        !isfinite(mocap_h))
        return TM_MOVING_HINT_ERR_DEGENERATE;
    float eps_s = TM_MOVING_HINT_MIN_BONE_FRAC * sketch_h;
    float eps_m = TM_MOVING_HINT_MIN_BONE_FRAC * mocap_h;
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        float ls = bone_length(sketch, i), lm = bone_length(mocap, i);
        if (ls < eps_s || lm < eps_m) {
            /* A bone without a reliable length on one side: its ratio would
             * be 0 or blow up, so it takes the ratio of the whole bodies. */
            scale[i] = mocap_h / sketch_h;
        } else {
            scale[i] = lm / ls;
        }
        inv_scale[i] = 1.0f / scale[i];
    }
    return TM_MOVING_HINT_OK;
}

/* ---- eq. 2 ------------------------------------------------------------------ */
/* Bones in the order the matcher sums them: legs first, because over a
 * motion they move the most, so a wrong frame's partial sum passes the best
 * sum soonest; then trunk and arms.  Every bone comes after its parent's
 * bone, as chaining from the root needs. */
static const uint8_t match_order[TM_BONE_COUNT] = {
    9, 10, 11, 12, 13, 14, 0, 1, 2, 3, 4, 5, 6, 7, 8,
};

/* Weight of the sketch's own bone lengths in eq. 2.  0 is eq. 1 as
 * published: every sketch bone takes the mocap frame's length, so only
 * directions decide, and frames that differ in foreshortening (a leg swung
 * towards the camera in a front view; a side view against a three-quarter
 * view) cost the same — the matcher then picks the wrong phase or view and
 * Algorithm 1 moves the limbs the wrong way.  With w > 0 a bone is placed
 * at (1 − w)·L^mocap + w·ρ·L^sketch, where ρ = (frame's 2D height) /
 * (sketch's 2D height); a scaled, moved copy of a frame still costs 0. */
#ifndef TM_MOVING_HINT_LENGTH_WEIGHT
#define TM_MOVING_HINT_LENGTH_WEIGHT 0.5f
#endif

/* 1: eq. 2's sum is divided by the mocap frame's own 2D height (the leg and
 * trunk sum below), so frames are compared in units of their own size; 0:
 * the sum in metres, as published.  In metres, a frame that projects small
 * (a crouch before a jump seen from the front: thighs towards the camera)
 * has every distance small and so wins against sketches of any pose — on
 * the jumps of the evaluation 2/3 of all sketches matched one such frame,
 * whose fast motion Algorithm 1 then copied onto a figure standing still.
 * Walk and run frames all project about the same size, so there it changes
 * little.  A scaled, moved copy of a frame still costs 0 either way.  With
 * TM_MOVING_HINT_LENGTH_WEIGHT 0 and this 0 the matcher is the paper's eq. 1–2. */
#ifndef TM_MOVING_HINT_SCALE_FREE
#define TM_MOVING_HINT_SCALE_FREE 1
#endif

/* The sketch as the matcher needs it: per bone the unit direction u_i, so
 * that S_i · b_i = L_i^mocap · u_i (eq. 1 with this frame's length), the
 * bone's length times TM_MOVING_HINT_LENGTH_WEIGHT, and the inverse of its height
 * sum (tm_skeleton_height without the stature ratio, which cancels). */
typedef struct {
    float ux[TM_BONE_COUNT], uy[TM_BONE_COUNT];
    float wlen[TM_BONE_COUNT];
    float inv_hsum;
    int has_vel;                   /* 1: the previous frame's skeleton given */
    float vel[TM_JOINT_COUNT][2];  /* its root-centred joint motion, × the
                                    * motion weight                        */
} match_sketch_t;

/* Weight of the motion term of eq. 2 with the previous frame's skeleton
 * (tm_moving_hint_match2): the sum over the joints of the distance
 * between the drawn root-centred motion (scaled to the frame as the bones
 * are) and the frame's own step into it, in the units of the pose term.
 * A step is a fraction of a pose's spread, so it weighs more: a figure
 * drawn on the way down is not matched to the same pose on the way up. */
#ifndef TM_MOVING_HINT_MOTION_WEIGHT
#define TM_MOVING_HINT_MOTION_WEIGHT 4.0f
#endif

/* Eq. 2 for one mocap pose q (root-centred), divided by the frame's 2D
 * height when TM_MOVING_HINT_SCALE_FREE, stopping as soon as the result reaches
 * limit (limit is then returned); with step (ms->has_vel) the motion
 * term follows the pose term.  Unrolled
 * in match_order with constant joint indices, so the chained joints stay in
 * registers: this loop is most of the matcher's cost.  The leg and trunk
 * lengths are taken first: they give this frame's height (hence ρ) and are
 * the chain's first nine bones anyway. */
static float match_cost(const match_sketch_t *ms, const float *q, long step, float limit)
{
    float P[TM_JOINT_COUNT * 2];
    float L[TM_BONE_COUNT];
    float sum = 0.0f;
#define MH_LEN(k, c, p)                                                       \
    do {                                                                      \
        float mx_ = q[2 * (c)] - q[2 * (p)], my_ = q[2 * (c) + 1] - q[2 * (p) + 1]; \
        L[k] = sqrtf(mx_ * mx_ + my_ * my_);                                  \
    } while (0)
    MH_LEN(0, TM_JOINT_L_HIP, TM_JOINT_ROOT);
    MH_LEN(1, TM_JOINT_L_KNEE, TM_JOINT_L_HIP);
    MH_LEN(2, TM_JOINT_L_ANKLE, TM_JOINT_L_KNEE);
    MH_LEN(3, TM_JOINT_R_HIP, TM_JOINT_ROOT);
    MH_LEN(4, TM_JOINT_R_KNEE, TM_JOINT_R_HIP);
    MH_LEN(5, TM_JOINT_R_ANKLE, TM_JOINT_R_KNEE);
    MH_LEN(6, TM_JOINT_SPINE, TM_JOINT_ROOT);
    MH_LEN(7, TM_JOINT_NECK, TM_JOINT_SPINE);
    MH_LEN(8, TM_JOINT_HEAD, TM_JOINT_NECK);
    float hq = 0.5f * (L[1] + L[2] + L[4] + L[5]) + L[6] + L[7] + L[8];
    float rho = hq * ms->inv_hsum;
#if TM_MOVING_HINT_SCALE_FREE
    /* Compared in units of the frame's height: the bound scales with it. */
    if (!(hq > 0)) return FLT_MAX;
    float lim = limit * hq;
#else
    float lim = limit;
    hq = 1.0f;
#endif
    P[0] = q[0];
    P[1] = q[1];
#define MH_BONE(k, c, p)                                                      \
    do {                                                                      \
        float len_ = (1.0f - TM_MOVING_HINT_LENGTH_WEIGHT) * L[k] + rho * ms->wlen[k];  \
        P[2 * (c)] = P[2 * (p)] + len_ * ms->ux[k];                           \
        P[2 * (c) + 1] = P[2 * (p) + 1] + len_ * ms->uy[k];                   \
        float dx_ = P[2 * (c)] - q[2 * (c)], dy_ = P[2 * (c) + 1] - q[2 * (c) + 1]; \
        sum += sqrtf(dx_ * dx_ + dy_ * dy_);                                  \
        if (sum >= lim) return limit;                                         \
    } while (0)
    /* k is the position in match_order; (child, parent) from skeleton.h. */
    MH_BONE(0, TM_JOINT_L_HIP, TM_JOINT_ROOT);
    MH_BONE(1, TM_JOINT_L_KNEE, TM_JOINT_L_HIP);
    MH_BONE(2, TM_JOINT_L_ANKLE, TM_JOINT_L_KNEE);
    MH_BONE(3, TM_JOINT_R_HIP, TM_JOINT_ROOT);
    MH_BONE(4, TM_JOINT_R_KNEE, TM_JOINT_R_HIP);
    MH_BONE(5, TM_JOINT_R_ANKLE, TM_JOINT_R_KNEE);
    MH_BONE(6, TM_JOINT_SPINE, TM_JOINT_ROOT);
    MH_BONE(7, TM_JOINT_NECK, TM_JOINT_SPINE);
    MH_BONE(8, TM_JOINT_HEAD, TM_JOINT_NECK);
    MH_LEN(9, TM_JOINT_L_SHOULDER, TM_JOINT_NECK);
    MH_BONE(9, TM_JOINT_L_SHOULDER, TM_JOINT_NECK);
    MH_LEN(10, TM_JOINT_L_ELBOW, TM_JOINT_L_SHOULDER);
    MH_BONE(10, TM_JOINT_L_ELBOW, TM_JOINT_L_SHOULDER);
    MH_LEN(11, TM_JOINT_L_WRIST, TM_JOINT_L_ELBOW);
    MH_BONE(11, TM_JOINT_L_WRIST, TM_JOINT_L_ELBOW);
    MH_LEN(12, TM_JOINT_R_SHOULDER, TM_JOINT_NECK);
    MH_BONE(12, TM_JOINT_R_SHOULDER, TM_JOINT_NECK);
    MH_LEN(13, TM_JOINT_R_ELBOW, TM_JOINT_R_SHOULDER);
    MH_BONE(13, TM_JOINT_R_ELBOW, TM_JOINT_R_SHOULDER);
    MH_LEN(14, TM_JOINT_R_WRIST, TM_JOINT_R_ELBOW);
    MH_BONE(14, TM_JOINT_R_WRIST, TM_JOINT_R_ELBOW);
#undef MH_BONE
#undef MH_LEN
    if (step) {
        /* the step into this frame: step is the floats from the frame
         * before to this one (negative at a clip's first frame: the step
         * out of it, turned round) */
        const float *r = q - step;
        float sg = step > 0 ? 1.0f : -1.0f;
        for (int j = 1; j < TM_JOINT_COUNT; j++) {
            float mx = sg * ((q[2 * j] - q[0]) - (r[2 * j] - r[0]));
            float my = sg * ((q[2 * j + 1] - q[1]) - (r[2 * j + 1] - r[1]));
            float dx_ = rho * ms->vel[j][0] - TM_MOVING_HINT_MOTION_WEIGHT * mx;
            float dy_ = rho * ms->vel[j][1] - TM_MOVING_HINT_MOTION_WEIGHT * my;
            sum += sqrtf(dx_ * dx_ + dy_ * dy_);
            if (sum >= lim) return limit;
        }
    }
    return sum / hq;
}

static int label_matches(const tm_motion_ref_t *c, const char *label)
{
    if (!label) return 1;
    const char *a = c->label ? c->label : "";
    for (; *a && *label; a++, label++)
        if (*a != *label) return 0;
    return *a == *label;
}

static int clip_usable(const tm_motion_ref_t *c)
{
    return c->joints && c->n_frames > 0 && c->n_views > 0 &&
           c->n_views <= TM_MOTION_MAX_VIEWS;
}

tm_moving_hint_view_class_t tm_moving_hint_view_class(float yaw)
{
    float a = fmodf(yaw, 360.0f);
    if (a < 0) a += 360.0f;
    if (a > 180.0f) a = 360.0f - a;
    if (a < 22.5f) return TM_MOVING_HINT_VIEW_FRONT;
    if (a < 67.5f) return TM_MOVING_HINT_VIEW_THREE_QUARTER;
    if (a < 112.5f) return TM_MOVING_HINT_VIEW_SIDE;
    if (a < 157.5f) return TM_MOVING_HINT_VIEW_BACK_THREE_QUARTER;
    return TM_MOVING_HINT_VIEW_BACK;
}

const char *tm_moving_hint_view_name(tm_moving_hint_view_class_t view_class)
{
    switch (view_class) {
    case TM_MOVING_HINT_VIEW_FRONT: return "front";
    case TM_MOVING_HINT_VIEW_THREE_QUARTER: return "three-quarter";
    case TM_MOVING_HINT_VIEW_SIDE: return "side";
    case TM_MOVING_HINT_VIEW_BACK_THREE_QUARTER: return "three-quarter back";
    case TM_MOVING_HINT_VIEW_BACK: return "back";
    }
    return "?";
}

/* Eq. 2's cost of a view that disagrees with the view read from the
 * sketch is multiplied by TM_MOVING_HINT_VIEW_FACTOR when the guess is sure,
 * TM_MOVING_HINT_VIEW_FACTOR_UNSURE when it is not: a drawn figure in its own view
 * then wins unless another view fits that many times better, and a frame
 * drawn exactly (cost 0) is still found in any view — the reading is a
 * preference, not a rule, since real poses break it (a side-view walker
 * whose arms and legs both swing to one side reads as a front view). */
#ifndef TM_MOVING_HINT_VIEW_FACTOR
#define TM_MOVING_HINT_VIEW_FACTOR 4.0f
#endif
#ifndef TM_MOVING_HINT_VIEW_FACTOR_UNSURE
#define TM_MOVING_HINT_VIEW_FACTOR_UNSURE 2.0f
#endif

/* Within the views a guess allows, the straight one (front, back, side)
 * is preferred to the three-quarter ones by a factor of up to
 * TM_MOVING_HINT_VIEW_FACTOR_NEAR for a mirror-symmetric figure, falling to 1 at an
 * asymmetry of TM_MOVING_HINT_ASYM_FULL: a symmetric stick figure fits a
 * three-quarter view about as well, but people draw straight views; a
 * three-quarter view shows as limbs offset to one side (in front and back
 * views; a side view's stride is asymmetric anyway). */
#ifndef TM_MOVING_HINT_ASYM_FULL
#define TM_MOVING_HINT_ASYM_FULL 0.05f
#endif
#ifndef TM_MOVING_HINT_VIEW_FACTOR_NEAR
#define TM_MOVING_HINT_VIEW_FACTOR_NEAR 1.6f
#endif

static float view_factor(const tm_moving_hint_view_guess_t *g, float yaw)
{
    if (g->view == TM_MOVING_HINT_SKETCH_UNSURE) return 1.0f;
    if (!tm_moving_hint_view_fits(g->view, yaw))
        return g->unsure ? TM_MOVING_HINT_VIEW_FACTOR_UNSURE : TM_MOVING_HINT_VIEW_FACTOR;
    float c = fabsf(cosf(yaw * (float)M_PI / 180.0f));
    int straight = g->view == TM_MOVING_HINT_SKETCH_SIDE ? c < 0.38f : c > 0.92f;
    if (straight) return 1.0f;
    /* a side view's stride is asymmetric by nature: there it does not count */
    float sym = g->view == TM_MOVING_HINT_SKETCH_SIDE ? 1.0f : 1.0f - g->asym / TM_MOVING_HINT_ASYM_FULL;
    return sym > 0 ? 1.0f + sym * (TM_MOVING_HINT_VIEW_FACTOR_NEAR - 1.0f) : 1.0f;
}

/* The best entries of a search, best first, at most one per key (a clip,
 * or a clip's view), as the matcher finds them: tm_moving_near_t plus the
 * view factor.  A candidate of a key in the list must beat that key's
 * entry, any other the last entry once the list is full; of equal costs
 * the first found stays first, so e[0] is exactly the single best. */
#define MATCH_LIST_MAX 32
typedef struct {
    tm_moving_near_t e[MATCH_LIST_MAX];
    float fac[MATCH_LIST_MAX];
    int key[MATCH_LIST_MAX];
    int n, cap;
    float cut_scale;               /* the weight cut-off's reach (below)   */
    unsigned version;              /* counts the offers: a cached bound is
                                    * good while it stays                 */
} near_list_t;

/* The bound a candidate of key must beat (a weighted cost). */
static float near_bound(const near_list_t *nl, int key)
{
    if (nl->n == 0) return FLT_MAX;
    /* beyond this a match weighs under TM_MOVING_HINT_NEAR_WMIN */
    float c0 = nl->e[0].cost;
    float cut = c0 - nl->cut_scale * logf(TM_MOVING_HINT_NEAR_WMIN) * (c0 + TM_MOVING_HINT_NEAR_EPS);
    float b = nl->n < nl->cap ? FLT_MAX : nl->e[nl->n - 1].cost;
    for (int k = 0; k < nl->n; k++)
        if (nl->key[k] == key) b = nl->e[k].cost;
    return b < cut ? b : cut;
}

static void near_offer(near_list_t *nl, int key, int clip, int frame, int view, float cost, float fac)
{
    int k = 0;
    while (k < nl->n && nl->key[k] != key) k++;
    if (k == nl->n) {
        if (nl->n < nl->cap) nl->n++;
        k = nl->n - 1;   /* a new key takes the last place (or a free one) */
    }
    /* move up past every entry that costs more */
    while (k > 0 && nl->e[k - 1].cost > cost) {
        nl->e[k] = nl->e[k - 1];
        nl->fac[k] = nl->fac[k - 1];
        nl->key[k] = nl->key[k - 1];
        k--;
    }
    nl->version++;
    nl->key[k] = key;
    nl->e[k].clip = clip;
    nl->e[k].frame = frame;
    nl->e[k].view = view;
    nl->e[k].cost = cost;
    nl->fac[k] = fac;
}

/* Frames of a clip worth matching: all but the last, which has no next. */
static int match_frames(const tm_motion_ref_t *c)
{
    return c->n_frames > 1 ? c->n_frames - 1 : c->n_frames;
}

/* The coarse search of a large label: every TM_MOVING_HINT_COARSE_MAX-th
 * share of its frames first.  A label of more frames × views than
 * TM_MOVING_HINT_COARSE_MAX is searched at every s-th frame (s the
 * smallest stride that keeps it under), keeping the best sampled frame of
 * each of the TM_MOVING_HINT_COARSE_KEEP best (clip, view) pairs (in a
 * view the sketch surely does not show, only the frames that read as the
 * sketch does — tm_motion_ref_t misread, every one of them — so a frame
 * drawn in a view the reading gets wrong is still found; an unmarked clip's
 * such views are not sampled at all), and then descends
 * from each of those to the best frame near it; a smaller label is
 * searched exactly, frame by frame.  Poses change little from one frame to the
 * next (12 fps), so the best frame of a good pair lies next to its best
 * sample; what the coarse pass can miss is a pair whose best pose falls
 * between two poor samples, which the near list's other clips make up for. */
#ifndef TM_MOVING_HINT_COARSE_MAX
#define TM_MOVING_HINT_COARSE_MAX 3584
#endif
#ifndef TM_MOVING_HINT_COARSE_KEEP
#define TM_MOVING_HINT_COARSE_KEEP 16
#endif

typedef struct {
    const tm_motion_set_t *set;
    const char *label;
    const match_sketch_t *ms;
    const tm_moving_hint_view_guess_t *guess;
    int motion;                    /* 0: the pose term only (coarse pass)  */
    long candidates, evaluated;
} match_ctx_t;

/* The bound of one key, recomputed only when the list has changed. */
typedef struct {
    float lim;
    unsigned version;
    int valid;
} bound_cache_t;

/* One candidate (clip ci, frame f, view v, view factor fac) against the
 * list under key (the same key for every call with one cache). */
static float match_try(match_ctx_t *cx, near_list_t *nl, bound_cache_t *bc, int key, int ci, int f, int v,
                       float fac, int counted)
{
    const tm_motion_ref_t *c = &cx->set->clips[ci];
    long fl = (long)c->n_views * (TM_JOINT_COUNT * 2);
    long step = !cx->ms->has_vel || !cx->motion || c->n_frames < 2 ? 0 : f > 0 ? fl : -fl;
    if (!bc->valid || bc->version != nl->version) {
        float bound = near_bound(nl, key);
        /* the bound is a weighted cost: this view must beat it / fac */
        bc->lim = fac == 1.0f ? bound : bound / fac;
        bc->version = nl->version;
        bc->valid = 1;
    }
    float lim = bc->lim;
    if (counted) cx->candidates++;
    float cost = match_cost(cx->ms, tm_motion_ref_joints(c, f, v), step, lim);
    if (!(cost < lim)) return FLT_MAX;
    if (counted) cx->evaluated++;
    near_offer(nl, key, ci, f, v, cost * fac, fac);
    return cost;
}

static float clip_view_factor(const match_ctx_t *cx, const tm_motion_ref_t *c, int v)
{
    return view_factor(cx->guess, c->yaw_deg ? c->yaw_deg[v] : 0.0f);
}

/* Fills nl (keyed by clip) with the best frame of each of the best clips. */
static void match_search(match_ctx_t *cx, near_list_t *nl)
{
    const tm_motion_set_t *set = cx->set;
    long total = 0;
    for (int ci = 0; ci < set->n_clips; ci++) {
        const tm_motion_ref_t *c = &set->clips[ci];
        if (clip_usable(c) && label_matches(c, cx->label)) total += (long)match_frames(c) * c->n_views;
    }
    int s = (int)((total + TM_MOVING_HINT_COARSE_MAX - 1) / TM_MOVING_HINT_COARSE_MAX);
    if (s <= 1) {
        /* Exact.  Pass 1 looks at every 4th frame only, to find good
         * bounds early; pass 2 at every frame, pruned by them. */
        for (int pass = 0; pass < 2; pass++) {
            int stride = pass == 0 ? 4 : 1;
            for (int ci = 0; ci < set->n_clips; ci++) {
                const tm_motion_ref_t *c = &set->clips[ci];
                if (!clip_usable(c) || !label_matches(c, cx->label)) continue;
                int nf = match_frames(c);
                for (int v = 0; v < c->n_views; v++) {
                    float fac = clip_view_factor(cx, c, v);
                    bound_cache_t bc = { 0, 0, 0 };
                    for (int f = 0; f < nf; f += stride) match_try(cx, nl, &bc, ci, ci, f, v, fac, pass == 1);
                }
            }
        }
        return;
    }
    /* Coarse: the best sample of each of the best (clip, view) pairs; the
     * weight cut-off reaches twice as far, as a sample is not its pair's
     * best frame. */
    near_list_t coarse;
    coarse.n = 0;
    coarse.version = 0;
    coarse.cap = TM_MOVING_HINT_COARSE_KEEP;
    coarse.cut_scale = 0.5f;
    /* Two rounds: every 4th sample first, for bounds that prune early,
     * then the others; the pose alone picks the pairs, the motion term
     * (with the previous frame) counts in the fine pass. */
    cx->motion = 0;
    for (int pass = 0; pass < 2; pass++) {
        for (int ci = 0; ci < set->n_clips; ci++) {
            const tm_motion_ref_t *c = &set->clips[ci];
            if (!clip_usable(c) || !label_matches(c, cx->label)) continue;
            int nf = match_frames(c);
            for (int v = 0; v < c->n_views; v++) {
                float fac = clip_view_factor(cx, c, v);
                bound_cache_t bc = { 0, 0, 0 };
                if (fac >= TM_MOVING_HINT_VIEW_FACTOR) {
                    /* a view the sketch surely does not show would have to
                     * fit several times better than its own: only its
                     * frames that read as the sketch reads (misread, so
                     * the reading cannot rule them out) are tried, every
                     * one of them, in the first round */
                    const uint8_t *m = c->misread;
                    if (!m || pass || !(m[(long)c->n_frames * c->n_views + v] >> cx->guess->view & 1)) continue;
                    m += (long)v * c->n_frames;
                    uint8_t want = (uint8_t)(1 + cx->guess->view);
                    for (int f = 0; f < nf; f++)
                        if (m[f] == want) match_try(cx, &coarse, &bc, ci * TM_MOTION_MAX_VIEWS + v, ci, f, v, fac, 1);
                    continue;
                }
                /* the samples of successive views and clips interleave */
                int f = (ci * 5 + v * (s / 2 + 1)) % s;
                for (int n = 0; f < nf; f += s, n++)
                    if ((n % 4 == 0) == (pass == 0))
                        match_try(cx, &coarse, &bc, ci * TM_MOTION_MAX_VIEWS + v, ci, f, v, fac, 1);
            }
        }
    }
    /* Fine: from each of those samples a descent to the best frame near
     * it (steps of s/2, s/4, … 1 frame), into the list of clips. */
    cx->motion = 1;
    for (int k = 0; k < coarse.n; k++) {
        const tm_moving_near_t *e = &coarse.e[k];
        const tm_motion_ref_t *c = &set->clips[e->clip];
        int nf = match_frames(c);
        bound_cache_t bc = { 0, 0, 0 };
        int f = e->frame;
        float best = match_try(cx, nl, &bc, e->clip, e->clip, f, e->view, coarse.fac[k], 0);
        for (int h = (s + 1) / 2; h >= 1; h /= 2) {
            int fb = f;
            for (int sg = -1; sg <= 1; sg += 2) {
                int g = f + sg * h;
                if (g < 0 || g >= nf) continue;
                float cg = match_try(cx, nl, &bc, e->clip, e->clip, g, e->view, coarse.fac[k], 0);
                if (cg < best) {
                    best = cg;
                    fb = g;
                }
            }
            f = fb;
        }
    }
}

/* The visitor's tempo against the matched clip's (tm_moving_match_t
 * tempo): the least-squares factor r of drawn motion ≈ r × the frame's
 * own step (root-centred, the drawn motion in metres of the frame),
 * shrunk towards 1 by how much of the drawn motion that explains (R²:
 * tap noise is no tempo), bounded to [TEMPO_MIN, TEMPO_MAX]. */
#define TEMPO_MIN 0.5f
#define TEMPO_MAX 2.0f
static float match_tempo(const tm_motion_ref_t *c, int f, int v, const tm_sketch_skeleton_t *sk,
                         const tm_sketch_skeleton_t *prev, float height_ratio)
{
    if (c->n_frames < 2 || !(height_ratio > 0)) return 1.0f;
    int a = f > 0 ? f - 1 : f, b = f > 0 ? f : f + 1;
    const float *qa = tm_motion_ref_joints(c, a, v), *qb = tm_motion_ref_joints(c, b, v);
    double om = 0, mm = 0, oo = 0;
    for (int j = 1; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++) {
            double m = (qb[2 * j + d] - qb[d]) - (qa[2 * j + d] - qa[d]);
            double o = ((sk->joints[j][d] - sk->joints[0][d]) - (prev->joints[j][d] - prev->joints[0][d])) /
                       height_ratio;
            om += o * m;
            mm += m * m;
            oo += o * o;
        }
    if (!(mm > 1e-12) || !(oo > 1e-12)) return 1.0f;
    double r = om / mm;
    double r2 = om * om / (mm * oo);   /* share of the drawn motion explained */
    double t = 1.0 + (r - 1.0) * r2;
    return t < TEMPO_MIN ? TEMPO_MIN : t > TEMPO_MAX ? TEMPO_MAX : (float)t;
}

tm_moving_hint_status_t tm_moving_hint_match(const tm_motion_set_t *set,
                                    const char *label,
                                    const tm_sketch_skeleton_t *sketch,
                                    tm_moving_match_t *out)
{
    return tm_moving_hint_match2(set, label, sketch, NULL, out);
}

tm_moving_hint_status_t tm_moving_hint_match2(const tm_motion_set_t *set, const char *label,
                                              const tm_sketch_skeleton_t *sketch,
                                              const tm_sketch_skeleton_t *prev, tm_moving_match_t *out)
{
    if (!set || !sketch || !out || set->n_clips < 0 ||
        set->n_clips > TM_MOVING_HINT_MAX_CLIPS || (set->n_clips && !set->clips))
        return TM_MOVING_HINT_ERR_ARGUMENT;
    if (!tm_sketch_skeleton_complete(sketch)) return TM_MOVING_HINT_ERR_INCOMPLETE;
    const float *s = &sketch->joints[0][0];
    float hs = tm_skeleton_height(s, 2);
    if (!(hs > 0)) return TM_MOVING_HINT_ERR_DEGENERATE;

    match_sketch_t ms;
    for (int k = 0; k < TM_BONE_COUNT; k++) {
        int i = match_order[k];
        int c = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
        float bx = s[2 * c] - s[2 * p], by = s[2 * c + 1] - s[2 * p + 1];
        float len = sqrtf(bx * bx + by * by);
        /* S_i · b_i = (L^mocap / L^sketch) · b_i.  Only a bone of no length
         * at all has no direction; its scaled vector is 0 whatever S_i. */
        float inv = len > 1e-6f * hs ? 1.0f / len : 0.0f;
        ms.ux[k] = bx * inv;
        ms.uy[k] = by * inv;
        ms.wlen[k] = TM_MOVING_HINT_LENGTH_WEIGHT * len;
    }
    /* Height sum in match_order positions: legs 1, 2, 4, 5; trunk 6–8. */
    float hsum = 0.5f * (ms.wlen[1] + ms.wlen[2] + ms.wlen[4] + ms.wlen[5]) +
                 ms.wlen[6] + ms.wlen[7] + ms.wlen[8];
    ms.inv_hsum = hsum > 0 ? TM_MOVING_HINT_LENGTH_WEIGHT / hsum : 0.0f;
    /* The previous frame's motion, root-centred, in sketch units (the
     * matcher scales it to each frame by the ratio of the heights). */
    ms.has_vel = prev && tm_sketch_skeleton_complete(prev);
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++)
            ms.vel[j][d] = ms.has_vel ? TM_MOVING_HINT_MOTION_WEIGHT *
                                            ((sketch->joints[j][d] - sketch->joints[0][d]) -
                                             (prev->joints[j][d] - prev->joints[0][d]))
                                      : 0.0f;

    tm_moving_hint_view_guess_t guess = tm_moving_hint_sketch_view(sketch);
    near_list_t nl;
    nl.n = 0;
    nl.version = 0;
    nl.cap = TM_MOVING_HINT_NEAR_MAX;
    nl.cut_scale = 1.0f;
    match_ctx_t cx = { set, label, &ms, &guess, 1, 0, 0 };
    match_search(&cx, &nl);
    long candidates = cx.candidates, evaluated = cx.evaluated;
    if (nl.n == 0) return TM_MOVING_HINT_ERR_NO_MOTION;
    int best_c = nl.e[0].clip, best_f = nl.e[0].frame, best_v = nl.e[0].view;
    float best = nl.e[0].cost, best_fac = nl.fac[0];
    out->n_near = nl.n;
    for (int k = 0; k < nl.n; k++) out->near[k] = nl.e[k];
    out->with_prev = ms.has_vel;
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++) out->motion[j][d] = ms.vel[j][d] / TM_MOVING_HINT_MOTION_WEIGHT;

    const tm_motion_ref_t *c = &set->clips[best_c];
    const float *q = tm_motion_ref_joints(c, best_f, best_v);
    float hm = tm_skeleton_height(q, 2);
    out->clip = best_c;
    out->frame = best_f;
    out->view = best_v;
    out->mirrored = c->mirrored;
    out->yaw_deg = c->yaw_deg ? c->yaw_deg[best_v] : 0.0f;
    out->view_class = tm_moving_hint_view_class(out->yaw_deg);
    out->sketch_view = guess;
    out->view_unsure = guess.unsure || !tm_moving_hint_view_fits(guess.view, out->yaw_deg);
    best /= best_fac;
    /* Facing +Z projects to screen x = −sin θ (motion.h). */
    out->facing_right = sinf(out->yaw_deg * (float)M_PI / 180.0f) < -0.1f;
#if TM_MOVING_HINT_SCALE_FREE
    /* Back to metres of the matched frame (the height match_cost divides
     * by: tm_skeleton_height without the stature ratio). */
    out->cost = best * (hm / TM_SKELETON_STATURE_RATIO);
#else
    out->cost = best;
#endif
    float h_ref = c->height > 0 ? c->height : hm;
    out->cost_rel = h_ref > 0 ? out->cost / (TM_JOINT_COUNT * h_ref) : 0.0f;
    out->candidates = candidates;
    out->evaluated = evaluated;
    /* Algorithm 1 needs IS_i of this frame; the 2D heights of the same
     * frame make the fallback ratio exact for a scaled copy. */
    if (tm_moving_hint_bone_scale(s, hs, q, hm > 0 ? hm : h_ref, out->scale,
                                  out->inv_scale) != TM_MOVING_HINT_OK) {
        for (int i = 0; i < TM_BONE_COUNT; i++)
            out->scale[i] = out->inv_scale[i] = 1.0f;
        out->height_ratio = 1.0f;
    } else {
        out->height_ratio = hs / (hm > 0 ? hm : h_ref);
    }
    out->tempo = ms.has_vel ? match_tempo(c, best_f, best_v, sketch, prev, out->height_ratio) : 1.0f;
    return TM_MOVING_HINT_OK;
}

/* ---- Algorithm 1 ------------------------------------------------------------- */
int tm_moving_hint_next(const tm_motion_set_t *set, const tm_moving_match_t *m,
                        int t, const tm_moving_hint_options_t *opt,
                        const tm_sketch_skeleton_t *cur,
                        tm_sketch_skeleton_t *out)
{
    if (!set || !m || !cur || !out || m->clip < 0 || m->clip >= set->n_clips)
        return -1;
    const tm_motion_ref_t *c = &set->clips[m->clip];
    if (!clip_usable(c) || m->view < 0 || m->view >= c->n_views || t < 0 ||
        t >= c->n_frames)
        return -1;
    int travel = opt ? opt->travel : 0;
    tm_moving_hint_end_t end = opt ? opt->end : TM_MOVING_HINT_END_STOP;

    int t1 = t + 1;
    int wrapped = 0;
    if (t1 >= c->n_frames) {
        if (end == TM_MOVING_HINT_END_WRAP && c->n_frames > 1) {
            t1 = 0;
            wrapped = 1;
        } else {
            t1 = t;   /* stop: the change below is zero, the pose holds */
        }
    }

    const float *q0 = tm_motion_ref_joints(c, t, m->view);
    const float *q1 = tm_motion_ref_joints(c, t1, m->view);
    /* cur and out may alias: read the old pose first. */
    tm_sketch_skeleton_t old = *cur;

    float rx = 0.0f, ry = 0.0f;
    if (travel && c->root && t1 != t) {
        /* The root's displacement, scaled to the sketch by the height
         * ratio.  After a wrap the clip's jump back to its start is not a
         * step; the last real step is repeated instead. */
        int a = wrapped ? c->n_frames - 2 : t, b = wrapped ? c->n_frames - 1 : t1;
        const float *r0 = c->root + ((long)a * c->n_views + m->view) * 2;
        const float *r1 = c->root + ((long)b * c->n_views + m->view) * 2;
        rx = (r1[0] - r0[0]) * m->height_ratio;
        ry = (r1[1] - r0[1]) * m->height_ratio;
    }
    out->joints[0][0] = old.joints[0][0] + rx;
    out->joints[0][1] = old.joints[0][1] + ry;
    /* Bones in tm_skeleton_bones order: parents are placed before children
     * (skeleton.h), so J'_parent is final when bone i is reached. */
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        int ch = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
        float bx = old.joints[ch][0] - old.joints[p][0];
        float by = old.joints[ch][1] - old.joints[p][1];
        float dmx = (q1[2 * ch] - q1[2 * p]) - (q0[2 * ch] - q0[2 * p]);
        float dmy = (q1[2 * ch + 1] - q1[2 * p + 1]) - (q0[2 * ch + 1] - q0[2 * p + 1]);
        out->joints[ch][0] = out->joints[p][0] + bx + m->inv_scale[i] * dmx;
        out->joints[ch][1] = out->joints[p][1] + by + m->inv_scale[i] * dmy;
    }
    for (int j = 0; j < TM_JOINT_COUNT; j++) out->placed[j] = old.placed[j];
    return t1;
}

int tm_moving_hint_predict(const tm_motion_set_t *set,
                           const tm_moving_match_t *m,
                           const tm_sketch_skeleton_t *sketch,
                           const tm_moving_hint_options_t *opt, int n,
                           tm_sketch_skeleton_t *out)
{
    if (!set || !m || !sketch || !out || n < 0 || n > TM_MOVING_HINT_PREDICT_MAX)
        return 0;
    if (!opt || opt->method == TM_MOVING_HINT_METHOD_ANGLE) {
        tm_moving_hint_cursor_t cur;
        if (tm_moving_hint_cursor_start(set, m, sketch, &cur) != 0) return 0;
        for (int k = 0; k < n; k++)
            if (tm_moving_hint_cursor_step(set, &cur, opt ? opt->travel : 0, &out[k]) < 0) return 0;
        return n;
    }
    int t = m->frame;
    const tm_sketch_skeleton_t *cur = sketch;
    for (int k = 0; k < n; k++) {
        t = tm_moving_hint_next(set, m, t, opt, cur, &out[k]);
        if (t < 0) return 0;
        cur = &out[k];
    }
    return n;
}
