/* moving_clips.c — what the moving hint measures on a clip: where it
 * loops (tm_moving_hint_loop_frame), where it comes to rest at its end,
 * the live part of a cyclic clip (where its legs' cycle stops or the
 * figure turns), where a clip that does not loop goes on in another clip
 * of its label, and where a one-shot clip matched near its end plays
 * from; tm_moving_hint_measure_clips caches them once at start-up.  Used
 * by the default next pose (moving_follow.c) through moving_clips.h.
 * Limits: a clip's measurements assume its views 0 and n/4 are a quarter
 * turn apart (motion.h's standard views).
 * No allocation, no state; libm only. */
#include "moving_hint.h"
#include "moving_clips.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

/* Loop measurement (tm_moving_hint_loop_frame). */
#ifndef TM_MOVING_HINT_LOOP_GAP
#define TM_MOVING_HINT_LOOP_GAP 8        /* frames (2/3 s at 12 fps): a shorter loop jitters */
#endif
#ifndef TM_MOVING_HINT_LOOP_DIST
#define TM_MOVING_HINT_LOOP_DIST 0.06f   /* mean joint distance, × clip height       */
#endif
#ifndef TM_MOVING_HINT_LOOP_REST
#define TM_MOVING_HINT_LOOP_REST 0.004f  /* mean joint speed per frame, × height,
                                 * below which a clip has come to rest     */
#endif
#ifndef TM_MOVING_HINT_LOOP_REST_FRAMES
#define TM_MOVING_HINT_LOOP_REST_FRAMES 4 /* a rest inside a loop lasts this long   */
#endif
/* A one-shot clip matched less than this many frames before its end plays
 * from the earlier frame nearest the matched pose. */
#ifndef TM_MOVING_HINT_PLAY_MIN
#define TM_MOVING_HINT_PLAY_MIN 12
#endif

static float wrap_pi(float a)
{
    while (a > (float)M_PI) a -= 2.0f * (float)M_PI;
    while (a < -(float)M_PI) a += 2.0f * (float)M_PI;
    return a;
}

/* Mean distance of the joints of frame a of clip ca and frame b of clip cb
 * (and of their velocities a→a+1, b→b+1 when vel), over views v0 and v1. */
static float pose_dist2(const tm_motion_ref_t *ca, int a, const tm_motion_ref_t *cb, int b, int v0, int v1,
                        int vel)
{
    float sum = 0;
    int nv = v1 != v0 ? 2 : 1;
    for (int k = 0; k < nv; k++) {
        int v = k ? v1 : v0;
        const float *qa = tm_motion_ref_joints(ca, a, v), *qb = tm_motion_ref_joints(cb, b, v);
        const float *ra = vel ? tm_motion_ref_joints(ca, a + 1, v) : qa;
        const float *rb = vel ? tm_motion_ref_joints(cb, b + 1, v) : qb;
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            float dx = qa[2 * j] - qb[2 * j], dy = qa[2 * j + 1] - qb[2 * j + 1];
            sum += sqrtf(dx * dx + dy * dy);
            if (vel) {
                float ux = (ra[2 * j] - qa[2 * j]) - (rb[2 * j] - qb[2 * j]);
                float uy = (ra[2 * j + 1] - qa[2 * j + 1]) - (rb[2 * j + 1] - qb[2 * j + 1]);
                sum += sqrtf(ux * ux + uy * uy);
            }
        }
    }
    return sum / (float)(nv * TM_JOINT_COUNT);
}

static float pose_dist(const tm_motion_ref_t *c, int a, int b, int v0, int v1, int vel)
{
    return pose_dist2(c, a, c, b, v0, v1, vel);
}

float tm_moving_clip_height(const tm_motion_ref_t *c)
{
    return c->height > 0 ? c->height : tm_skeleton_height(tm_motion_ref_joints(c, c->n_frames - 1, 0), 2);
}

/* 1 when the clip has come to rest at its end (its last three steps): a
 * one-shot motion that has played through. */
static int rests_at_end(const tm_motion_ref_t *c, int v0, int v1, float h)
{
    int last = c->n_frames - 1;
    if (last < 3) return 1;
    float speed = 0;
    for (int f = last - 3; f < last; f++) speed += pose_dist(c, f, f + 1, v0, v1, 0);
    return speed / 3.0f < TM_MOVING_HINT_LOOP_REST * h;
}

int tm_moving_hint_loop_frame(const tm_motion_ref_t *c)
{
    if (!c || !c->joints || c->n_views < 1) return -1;
    int last = c->n_frames - 1;
    if (last < 2 * TM_MOVING_HINT_LOOP_GAP) return -1;
    int v0 = 0, v1 = c->n_views >= 4 ? c->n_views / 4 : 0;
    float h = tm_moving_clip_height(c);
    if (!(h > 0) || rests_at_end(c, v0, v1, h)) return -1;
    int best = -1;
    float best_d = 0;
    for (int j = 0; j + 1 <= last - TM_MOVING_HINT_LOOP_GAP; j++) {
        float d = pose_dist(c, j, last - 1, v0, v1, 1);
        if (best < 0 || d < best_d) {
            best = j;
            best_d = d;
        }
    }
    if (best < 0) return -1;
    /* best matches frame last−1 with its step to last: the loop goes on
     * from best + 1, whose pose is the last frame's. */
    if (pose_dist(c, best + 1, last, v0, v1, 0) >= TM_MOVING_HINT_LOOP_DIST * h) return -1;
    /* A cycle keeps moving: a loop through a rest (standing between two
     * jumps, a bow's end) is a series of one-shot motions. */
    for (int f = best + 1; f + TM_MOVING_HINT_LOOP_REST_FRAMES <= last; f++) {
        float sp = 0;
        for (int g = f; g < f + TM_MOVING_HINT_LOOP_REST_FRAMES; g++) sp += pose_dist(c, g, g + 1, v0, v1, 0);
        if (sp < TM_MOVING_HINT_LOOP_REST_FRAMES * TM_MOVING_HINT_LOOP_REST * h) return -1;
    }
    return best + 1;
}

/* The last frame before a clip that rests at its end slows down: walking
 * back from the end while a step is under half the clip's mean step. */
static int live_end_of(const tm_motion_ref_t *c)
{
    int last = c->n_frames - 1;
    int v1 = c->n_views >= 4 ? c->n_views / 4 : 0;
    float h = tm_moving_clip_height(c);
    if (last < 2 || !(h > 0) || !rests_at_end(c, 0, v1, h)) return last;
    float mean = 0;
    for (int f = 0; f < last; f++) mean += pose_dist(c, f, f + 1, 0, v1, 0);
    mean /= (float)last;
    int e = last;
    while (e > last / 2 && pose_dist(c, e - 1, e, 0, v1, 0) < 0.5f * mean) e--;
    return e;
}

/* ---- the live part of a clip of a cyclic motion ----------------------------
 * A clip of a cyclic label may stop, turn round or shuffle somewhere (the
 * default database's walk segments do): its cycle is only where it moves
 * at its own pace, facing one way.  A track on such a clip leaves it where
 * that part ends and goes on in a live frame of another clip. */
#ifndef TM_MOVING_HINT_LIVE_SPEED
#define TM_MOVING_HINT_LIVE_SPEED 0.45f  /* × pace: slower is a stop        */
#endif
#ifndef TM_MOVING_HINT_LIVE_TURN
#define TM_MOVING_HINT_LIVE_TURN 0.8f    /* radians (about 45°) of turning  */
#endif

/* How fast the legs' posture changes from frame f to f + 1, whichever way
 * the figure faces: the change of 3D distances between ankles, knees and
 * hips (the front view gives x and y, the quarter-turn view depth), so a
 * figure turning on the spot or shuffling while its arms move does not
 * count as going on with its gait (the cyclic motions — walks, runs,
 * dashes, dribbling — are carried by the legs, each clip measured against
 * its own pace); without 4 views, the 2D step. */
static float posture_step(const tm_motion_ref_t *c, int f)
{
    static const uint8_t pairs[][2] = {
        { TM_JOINT_L_ANKLE, TM_JOINT_R_ANKLE }, { TM_JOINT_L_KNEE, TM_JOINT_R_KNEE },
        { TM_JOINT_L_ANKLE, TM_JOINT_ROOT },    { TM_JOINT_R_ANKLE, TM_JOINT_ROOT },
        { TM_JOINT_L_ANKLE, TM_JOINT_R_HIP },   { TM_JOINT_R_ANKLE, TM_JOINT_L_HIP },
    };
    int n = (int)(sizeof pairs / sizeof pairs[0]);
    if (c->n_views < 4) return pose_dist(c, f, f + 1, 0, 0, 0);
    int v1 = c->n_views / 4;
    float sum = 0;
    for (int k = 0; k < n; k++) {
        float d[2];
        for (int g = 0; g < 2; g++) {
            const float *a = tm_motion_ref_joints(c, f + g, 0), *b = tm_motion_ref_joints(c, f + g, v1);
            int p = pairs[k][0], q = pairs[k][1];
            float dx = a[2 * p] - a[2 * q], dy = a[2 * p + 1] - a[2 * q + 1], dz = b[2 * p] - b[2 * q];
            d[g] = sqrtf(dx * dx + dy * dy + dz * dz);
        }
        sum += fabsf(d[1] - d[0]);
    }
    return sum / (float)n;
}

static float pace_of(const tm_motion_ref_t *c)
{
    float mean = 0, pace = 0;
    int n = 0;
    if (c->n_frames < 2) return 0;
    for (int f = 0; f + 1 < c->n_frames; f++) mean += posture_step(c, f);
    mean /= (float)(c->n_frames - 1);
    for (int f = 0; f + 1 < c->n_frames; f++) {
        float d = posture_step(c, f);
        if (d >= mean) {
            pace += d;
            n++;
        }
    }
    return n ? pace / (float)n : mean;
}

float tm_moving_clip_pace(const tm_motion_ref_t *c)
{
    return c->measured ? c->pace : pace_of(c);
}

/* 1 when the steps from frame f on (TM_MOVING_HINT_LOOP_REST_FRAMES of
 * them) keep up at least TM_MOVING_HINT_LIVE_SPEED of the clip's pace. */
int tm_moving_frame_live(const tm_motion_ref_t *c, int f, float pace)
{
    int f1 = f + TM_MOVING_HINT_LOOP_REST_FRAMES;
    if (f1 > c->n_frames - 1) f1 = c->n_frames - 1;
    if (f1 <= f) return 1;
    float sp = 0;
    for (int g = f; g < f1; g++) sp += posture_step(c, g);
    return sp >= TM_MOVING_HINT_LIVE_SPEED * pace * (float)(f1 - f);
}

/* The way the figure faces at frame f, on the ground: the left-right
 * vector of hips and shoulders has its sideways part in the front view
 * (view 0) and its depth in the quarter-turn view. */
static float facing_at(const tm_motion_ref_t *c, int f)
{
    int v1 = c->n_views / 4;
    const float *q0 = tm_motion_ref_joints(c, f, 0), *q1 = tm_motion_ref_joints(c, f, v1);
    float a = q0[2 * TM_JOINT_L_HIP] - q0[2 * TM_JOINT_R_HIP] + q0[2 * TM_JOINT_L_SHOULDER] - q0[2 * TM_JOINT_R_SHOULDER];
    float b = q1[2 * TM_JOINT_L_HIP] - q1[2 * TM_JOINT_R_HIP] + q1[2 * TM_JOINT_L_SHOULDER] - q1[2 * TM_JOINT_R_SHOULDER];
    return atan2f(b, a);
}

/* The last frame of the live part that frame t is in: the frame before
 * the clip slows under its pace or the figure has turned
 * TM_MOVING_HINT_LIVE_TURN from its way at t; t itself when t is in a
 * stop (the gait goes on at once where another clip has its cycle). */
/* tm_moving_frame_live over successive frames f, each step measured once: the
 * steps g in [lo, hi) are in ring (at g % TM_MOVING_HINT_LOOP_REST_FRAMES). */
typedef struct {
    float ring[TM_MOVING_HINT_LOOP_REST_FRAMES];
    float sum;
    int lo, hi;
} live_window_t;

static int window_live(const tm_motion_ref_t *c, live_window_t *w, int f, float pace)
{
    enum { W = TM_MOVING_HINT_LOOP_REST_FRAMES };
    int f1 = f + W;
    if (f1 > c->n_frames - 1) f1 = c->n_frames - 1;
    if (f1 <= f) return 1;
    if (w->lo < f && w->hi <= f) w->lo = w->hi = f, w->sum = 0;
    for (; w->lo < f; w->lo++) w->sum -= w->ring[w->lo % W];
    for (; w->hi < f1; w->hi++) {
        w->ring[w->hi % W] = posture_step(c, w->hi);
        w->sum += w->ring[w->hi % W];
    }
    return w->sum >= TM_MOVING_HINT_LIVE_SPEED * pace * (float)(f1 - f);
}

int tm_moving_live_part_end(const tm_motion_ref_t *c, int t)
{
    int last = c->n_frames - 1;
    float pace = tm_moving_clip_pace(c);
    if (!(pace > 0)) return last;
    int f = t;
    live_window_t w = { { 0 }, 0, t, t };
    if (!window_live(c, &w, f, pace)) return t;   /* matched in a stop: leave at once */
    int turns = c->n_views >= 4;
    float face = turns ? facing_at(c, f) : 0;
    for (; f < last; f++) {
        if (!window_live(c, &w, f, pace)) return f > t ? f : t + 1;
        if (turns && fabsf(wrap_pi(facing_at(c, f) - face)) > TM_MOVING_HINT_LIVE_TURN) return f > t ? f : t + 1;
    }
    return last;
}

static int labels_equal(const tm_motion_ref_t *a, const tm_motion_ref_t *b)
{
    return a->label && b->label && !strcmp(a->label, b->label);
}

void tm_moving_hint_measure_clips(tm_motion_ref_t *clips, int n)
{
    for (int i = 0; i < n; i++) {
        clips[i].loop = tm_moving_hint_loop_frame(&clips[i]);
        clips[i].live_end = live_end_of(&clips[i]);
        clips[i].pace = pace_of(&clips[i]);
    }
    for (int i = 0; i < n; i++) {
        clips[i].label_loops = 0;
        for (int k = 0; k < n && !clips[i].label_loops; k++)
            clips[i].label_loops = clips[k].loop >= 0 && labels_equal(&clips[i], &clips[k]);
        clips[i].measured = 1;
    }
}

/* A clip's measurements, from the cache or on the fly. */
void tm_moving_clip_measure(const tm_motion_set_t *set, int ci, int *loop, int *live_end, int *label_loops)
{
    const tm_motion_ref_t *c = &set->clips[ci];
    if (c->measured) {
        *loop = c->loop;
        *live_end = c->live_end;
        *label_loops = c->label_loops;
        return;
    }
    *loop = tm_moving_hint_loop_frame(c);
    *live_end = live_end_of(c);
    *label_loops = *loop >= 0;
    for (int k = 0; k < set->n_clips && !*label_loops; k++)
        *label_loops = k != ci && labels_equal(c, &set->clips[k]) && tm_moving_hint_loop_frame(&set->clips[k]) >= 0;
}

/* Where a clip goes on from frame last (its end, or its live end) when it
 * does not loop itself: the frame of another clip of the same label
 * (mirrors included) whose pose and velocity are nearest its step into
 * last, with room to go on after it, accepted under TM_MOVING_HINT_LOOP_DIST (a
 * walk segment cut mid-stride goes on in another segment of the walk).
 * When at_rest_too (the label loops) a clip goes on even from a rest at
 * its end, and the best frame is taken however near.  Returns the frame
 * and sets *clip_out, or returns −1. */
int tm_moving_continue_elsewhere(const tm_motion_set_t *set, int ci, int last, int view, int at_rest_too,
                                 int *clip_out)
{
    const tm_motion_ref_t *c = &set->clips[ci];
    int v1 = c->n_views >= 4 ? (view + c->n_views / 4) % c->n_views : view;
    float h = tm_moving_clip_height(c);
    if (last < 1 || !(h > 0)) return -1;
    if (!at_rest_too && last == c->n_frames - 1 && rests_at_end(c, view, v1, h)) return -1;
    int best_c = -1, best_j = -1;
    float best_d = 0;
    /* Every 2nd frame in the shown view first (a database of the whole
     * library holds dozens of walks), then the best one's neighbours in
     * both views. */
    for (int k = 0; k < set->n_clips; k++) {
        const tm_motion_ref_t *o = &set->clips[k];
        if (k == ci || !o->joints || o->n_views != c->n_views || !labels_equal(o, c)) continue;
        float pace = at_rest_too ? tm_moving_clip_pace(o) : 0;
        for (int j = 0; j + 1 <= o->n_frames - 1 - TM_MOVING_HINT_LOOP_GAP; j += 2) {
            /* a cyclic motion goes on where the other clip is in its cycle */
            if (pace > 0 && !tm_moving_frame_live(o, j, pace)) continue;
            float d = pose_dist2(o, j, c, last - 1, view, view, 1);
            /* and where a cycle lies ahead, not the last steps before a stop */
            if ((best_c < 0 || d < best_d) &&
                (pace <= 0 || tm_moving_live_part_end(o, j) - j >= TM_MOVING_HINT_LOOP_GAP)) {
                best_c = k;
                best_j = j;
                best_d = d;
            }
        }
    }
    if (best_c < 0) return -1;
    const tm_motion_ref_t *o = &set->clips[best_c];
    int j0 = best_j;
    best_d = -1;
    for (int j = j0 > 0 ? j0 - 1 : 0; j <= j0 + 1 && j + 1 <= o->n_frames - 1 - TM_MOVING_HINT_LOOP_GAP; j++) {
        float d = pose_dist2(o, j, c, last - 1, view, v1, 1);
        if (best_d < 0 || d < best_d) {
            best_j = j;
            best_d = d;
        }
    }
    /* The re-basing keeps the drawn pose continuous whatever frame is
     * chosen, so a looping label (a walk never stops) takes the best frame
     * even when it is not near; a motion of another kind only a near one. */
    if (!at_rest_too && pose_dist2(&set->clips[best_c], best_j + 1, c, last, view, v1, 0) >= TM_MOVING_HINT_LOOP_DIST * h)
        return -1;
    *clip_out = best_c;
    return best_j + 1;
}

/* The frame a clip that does not loop plays from when it was matched
 * within its last TM_MOVING_HINT_PLAY_MIN frames (a standing figure matches the
 * pose a jump lands in as well as the one it starts from): two frames
 * before its motion begins, when the rest before the motion is near the
 * matched pose; else (a clip that starts in another pose, such as a
 * T-pose) the earlier frame nearest the matched pose. */
int tm_moving_play_from(const tm_motion_ref_t *c, int loop, int t0, int view)
{
    int last = c->n_frames - 1;
    int v1 = c->n_views >= 4 ? (view + c->n_views / 4) % c->n_views : view;
    float h = tm_moving_clip_height(c);
    if (loop >= 0 || last - t0 >= TM_MOVING_HINT_PLAY_MIN || last <= 2 * TM_MOVING_HINT_PLAY_MIN || !(h > 0)) return t0;
    int start = 0;
    while (start < last - TM_MOVING_HINT_PLAY_MIN && pose_dist(c, start, start + 1, view, v1, 0) < 2.0f * TM_MOVING_HINT_LOOP_REST * h)
        start++;
    float near_start = -1, near_any = -1;
    int j_any = t0;
    for (int j = 0; j <= last - TM_MOVING_HINT_PLAY_MIN; j++) {
        float d = pose_dist(c, j, t0, view, v1, 0);
        if (j <= start && (near_start < 0 || d < near_start)) near_start = d;
        if (near_any < 0 || d < near_any) {
            near_any = d;
            j_any = j;
        }
    }
    if (near_start >= 0 && near_start < 2.0f * TM_MOVING_HINT_LOOP_DIST * h) return start > 2 ? start - 2 : 0;
    return j_any;
}
