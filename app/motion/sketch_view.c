/* sketch_view.c — the view a drawn figure shows, read from its skeleton:
 * the signed spread of the arms and legs across the trunk line, for the
 * matcher to leave out views that disagree (moving_hint.h,
 * tm_moving_hint_sketch_view).  It sees only the skeleton, not the strokes:
 * a stick figure with arms hanging straight down along the trunk in a
 * front view reads as a side view, and says so only as a lean.
 * tm_moving_hint_mark_misread reads every frame of a clip set the same
 * way (tm_moving_hint_mark_clip one clip of it) into a pool the caller
 * owns.
 * No allocation, no state; libm only. */
#include "moving_hint.h"

#include <math.h>

const char *tm_moving_hint_sketch_view_name(tm_moving_hint_sketch_view_t v)
{
    switch (v) {
    case TM_MOVING_HINT_SKETCH_FRONT: return "front";
    case TM_MOVING_HINT_SKETCH_BACK: return "back";
    case TM_MOVING_HINT_SKETCH_SIDE: return "side";
    case TM_MOVING_HINT_SKETCH_UNSURE: break;
    }
    return "unsure";
}

/* Mean over the three joints of a limb pair of (left offset − right
 * offset) from the trunk line, along its screen-right normal. */
static float pair_spread(const tm_sketch_skeleton_t *s, int left0, int right0, float nx, float ny)
{
    float sum = 0;
    for (int k = 0; k < 3; k++) {
        const float *l = s->joints[left0 + k], *r = s->joints[right0 + k];
        sum += (l[0] - r[0]) * nx + (l[1] - r[1]) * ny;
    }
    return sum / 3.0f;
}

tm_moving_hint_view_guess_t tm_moving_hint_sketch_view(const tm_sketch_skeleton_t *s)
{
    tm_moving_hint_view_guess_t g = { TM_MOVING_HINT_SKETCH_UNSURE, 1, 0, 0, 0 };
    if (!s || !tm_sketch_skeleton_complete(s)) return g;
    float h = tm_sketch_skeleton_height(s);
    float ux = s->joints[TM_JOINT_NECK][0] - s->joints[TM_JOINT_ROOT][0];
    float uy = s->joints[TM_JOINT_NECK][1] - s->joints[TM_JOINT_ROOT][1];
    float ul = sqrtf(ux * ux + uy * uy);
    if (!(h > 0) || !(ul > 0)) return g;
    /* The trunk points up the screen (−y); its normal (−u_y, u_x) then
     * points to screen right. */
    float nx = -uy / ul, ny = ux / ul;
    float asym = 0;
    static const int pairs[4][2] = { { TM_JOINT_L_ELBOW, TM_JOINT_R_ELBOW }, { TM_JOINT_L_WRIST, TM_JOINT_R_WRIST },
                                     { TM_JOINT_L_KNEE, TM_JOINT_R_KNEE }, { TM_JOINT_L_ANKLE, TM_JOINT_R_ANKLE } };
    const float *o = s->joints[TM_JOINT_ROOT];
    for (int k = 0; k < 4; k++) {
        const float *l = s->joints[pairs[k][0]], *r = s->joints[pairs[k][1]];
        asym += fabsf((l[0] - o[0] + r[0] - o[0]) * nx + (l[1] - o[1] + r[1] - o[1]) * ny);
    }
    g.asym = asym / (4.0f * h);
    g.arm = pair_spread(s, TM_JOINT_L_SHOULDER, TM_JOINT_R_SHOULDER, nx, ny) / h;
    g.leg = pair_spread(s, TM_JOINT_L_HIP, TM_JOINT_R_HIP, nx, ny) / h;
    float a = fabsf(g.arm), l = fabsf(g.leg);
    if (a < TM_MOVING_HINT_SPREAD_ARM) {
        g.view = TM_MOVING_HINT_SKETCH_SIDE;
        g.unsure = a > 0.5f * TM_MOVING_HINT_SPREAD_ARM;
    } else if (l > TM_MOVING_HINT_SPREAD_LEG && (g.arm > 0) != (g.leg > 0)) {
        g.view = TM_MOVING_HINT_SKETCH_SIDE;
        g.unsure = l < 2.0f * TM_MOVING_HINT_SPREAD_LEG || a < 2.0f * TM_MOVING_HINT_SPREAD_ARM;
    } else if (l < TM_MOVING_HINT_SPREAD_LEG_OVERLAP) {
        /* legs on one line: seen from the side, the arms spread by their
         * swing; a front figure drawn with one line for both legs looks
         * the same, hence unsure */
        g.view = TM_MOVING_HINT_SKETCH_SIDE;
        g.unsure = 1;
    } else {
        g.view = g.arm > 0 ? TM_MOVING_HINT_SKETCH_FRONT : TM_MOVING_HINT_SKETCH_BACK;
        g.unsure = a < 1.2f * TM_MOVING_HINT_SPREAD_ARM;
    }
    return g;
}

int tm_moving_hint_view_fits(tm_moving_hint_sketch_view_t guess, float yaw_deg)
{
    float c = cosf(yaw_deg * (float)M_PI / 180.0f);
    switch (guess) {
    case TM_MOVING_HINT_SKETCH_FRONT: return c > 0.7f;
    case TM_MOVING_HINT_SKETCH_BACK: return c < -0.7f;
    case TM_MOVING_HINT_SKETCH_SIDE: return fabsf(c) < 0.9f;
    case TM_MOVING_HINT_SKETCH_UNSURE: break;
    }
    return 1;
}

long tm_moving_hint_mark_clip_size(const tm_motion_ref_t *c)
{
    if (!c->joints || c->n_frames < 1 || c->n_views < 1) return 0;
    return (long)(c->n_frames + 1) * c->n_views;
}

void tm_moving_hint_mark_views(const tm_motion_ref_t *c, uint8_t *pool, int v0, int v1)
{
    tm_sketch_skeleton_t sk;
    for (int j = 0; j < TM_JOINT_COUNT; j++) sk.placed[j] = 1;
    uint8_t *any = pool + (long)c->n_frames * c->n_views;
    for (int v = v0; v < v1 && v < c->n_views; v++) {
        float yaw = c->yaw_deg ? c->yaw_deg[v] : 0.0f;
        any[v] = 0;
        for (int f = 0; f < c->n_frames; f++) {
            const float *q = tm_motion_ref_joints(c, f, v);
            for (int j = 0; j < TM_JOINT_COUNT; j++) {
                /* screen y grows downwards as in a drawing */
                sk.joints[j][0] = q[2 * j];
                sk.joints[j][1] = q[2 * j + 1];
            }
            tm_moving_hint_view_guess_t g = tm_moving_hint_sketch_view(&sk);
            int wrong = g.view != TM_MOVING_HINT_SKETCH_UNSURE && !g.unsure && !tm_moving_hint_view_fits(g.view, yaw);
            pool[(long)v * c->n_frames + f] = wrong ? (uint8_t)(1 + g.view) : 0;
            if (wrong) any[v] |= (uint8_t)(1u << g.view);
        }
    }
}

long tm_moving_hint_mark_clip(tm_motion_ref_t *c, uint8_t *pool, long cap)
{
    long need = tm_moving_hint_mark_clip_size(c);
    c->misread = NULL;
    if (need == 0 || need > cap) return 0;
    tm_moving_hint_mark_views(c, pool, 0, c->n_views);
    c->misread = pool;
    return need;
}

long tm_moving_hint_mark_misread(tm_motion_ref_t *clips, int n, uint8_t *pool, long cap)
{
    long used = 0;
    for (int i = 0; i < n; i++) used += tm_moving_hint_mark_clip(&clips[i], pool + used, cap - used);
    return used;
}
