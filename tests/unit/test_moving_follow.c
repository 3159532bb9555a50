/* test_moving_follow.c — the moving hint's default next pose
 * (app/motion/moving_follow.c) and the view read from a drawn skeleton
 * (app/motion/sketch_view.c): on a three-bone chain with hand-worked
 * numbers, each drawn bone turns by the mocap bone's change of angle from
 * the anchor and takes its change of projected length, clamped at 1.15×
 * and (side view) 0.6×; a looping clip continues past its end without a
 * held or repeated frame and without a jump; a clip that comes to rest is
 * one-shot; a symmetric front figure reads as front (its mirror as back),
 * an overlapping one as side, and the matcher keeps to that view. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/motion_prep.h"
#include "motion/moving_hint.h"
#include "motion/skeleton.h"

static void assert_near(double got, double want, double tol, const char *what)
{
    if (fabs(got - want) > tol) fail_msg("%s: got %.6f, want %.6f (tol %g)", what, got, want, tol);
}

/* ---- the chain -------------------------------------------------------------- */
/* Mocap (one view), the chain root → l_hip → l_knee → l_ankle; the other
 * joints keep still:
 *   frame 0: hip (1, 0), knee (1, 4), ankle (1, 8):
 *            thigh (0, 4) at 90°, shin (0, 4)
 *   frame 1: knee = hip + (2, 2√3): the thigh turns to 60° (−30°), same
 *            length; shin (0, 6): 1.5× as long
 *   frame 2: thigh as in frame 1; shin (0, 1): a quarter as long
 * Softening: 0.2 × the shin's longest projection at frame 0 (4) = 0.8, so
 * the shin's ratio is (6 + 0.8)/(4 + 0.8) = 1.417 at frame 1, clamped to
 * 1.15, and (1 + 0.8)/4.8 = 0.375 at frame 2, clamped to 0.6 in a side view
 * and kept (above the 0.3 floor) in a front view.
 * Drawn: root (100, 200), hip (120, 200), the thigh out at 45° (length 40):
 * knee (120 + 20√2, 200 + 20√2), the shin straight down (length 60).
 *   frame 1: thigh turned −30° → (40 cos 15°, 40 sin 15°) = (38.637, 10.353),
 *            knee (158.637, 210.353); shin 60 × 1.15 = 69 down: ankle
 *            (158.637, 279.353)
 *   frame 2: the knee as in frame 1 (computed from the anchor, the angle is
 *            the same); shin 60 × 0.6 = 36: ankle (158.637, 246.353), or in
 *            a front view 60 × 0.375 = 22.5: ankle (158.637, 232.853). */
typedef struct {
    float joints[3][1][TM_JOINT_COUNT][2];
    float root[3][1][2];
    float yaw;
    tm_motion_ref_t ref;
    tm_motion_set_t set;
} chain_t;

static void chain_make(chain_t *c, float yaw)
{
    memset(c, 0, sizeof *c);
    for (int f = 0; f < 3; f++)
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            c->joints[f][0][j][0] = (float)(j % 4) - 1.5f;
            c->joints[f][0][j][1] = (float)(j / 4) - 2.0f;
        }
    float s3 = sqrtf(3.0f);
    float chain[3][3][2] = { { { 1, 0 }, { 1, 4 }, { 1, 8 } },
                             { { 1, 0 }, { 3, 2 * s3 }, { 3, 2 * s3 + 6 } },
                             { { 1, 0 }, { 3, 2 * s3 }, { 3, 2 * s3 + 1 } } };
    for (int f = 0; f < 3; f++) {
        c->joints[f][0][TM_JOINT_ROOT][0] = c->joints[f][0][TM_JOINT_ROOT][1] = 0;
        for (int k = 0; k < 3; k++) {
            c->joints[f][0][TM_JOINT_L_HIP + k][0] = chain[f][k][0];
            c->joints[f][0][TM_JOINT_L_HIP + k][1] = chain[f][k][1];
        }
    }
    c->yaw = yaw;
    tm_motion_ref_t r = { "chain", "test", 12, 3, 1, 0, 1.0f, &c->yaw, &c->joints[0][0][0][0], &c->root[0][0][0], .measured = 0 };
    c->ref = r;
    c->set.clips = &c->ref;
    c->set.n_clips = 1;
}

static void chain_sketch(tm_sketch_skeleton_t *sk)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk->joints[j][0] = 300 + 7.0f * j;
        sk->joints[j][1] = 100 + 3.0f * j;
        sk->placed[j] = 1;
    }
    float d = 20.0f * sqrtf(2.0f);
    sk->joints[TM_JOINT_ROOT][0] = 100; sk->joints[TM_JOINT_ROOT][1] = 200;
    sk->joints[TM_JOINT_L_HIP][0] = 120; sk->joints[TM_JOINT_L_HIP][1] = 200;
    sk->joints[TM_JOINT_L_KNEE][0] = 120 + d; sk->joints[TM_JOINT_L_KNEE][1] = 200 + d;
    sk->joints[TM_JOINT_L_ANKLE][0] = 120 + d; sk->joints[TM_JOINT_L_ANKLE][1] = 260 + d;
}

static void chain_match(tm_moving_match_t *m, float yaw)
{
    memset(m, 0, sizeof *m);
    m->clip = 0; m->frame = 0; m->view = 0;
    m->yaw_deg = yaw;
    m->view_class = tm_moving_hint_view_class(yaw);
    m->height_ratio = 1;
    for (int i = 0; i < TM_BONE_COUNT; i++) m->scale[i] = m->inv_scale[i] = 1;
}

static void test_angle_chain(void **state)
{
    (void)state;
    static chain_t c;
    chain_make(&c, 90);
    tm_sketch_skeleton_t sk, out[3];
    chain_sketch(&sk);
    tm_moving_match_t m;
    chain_match(&m, 90);
    tm_moving_hint_options_t opt = { 0, TM_MOVING_HINT_END_STOP, TM_MOVING_HINT_METHOD_ANGLE };
    assert_int_equal(tm_moving_hint_predict(&c.set, &m, &sk, &opt, 3, out), 3);
    assert_near(out[0].joints[TM_JOINT_ROOT][0], 100, 1e-4, "root x");
    assert_near(out[0].joints[TM_JOINT_L_HIP][0], 120, 1e-4, "hip x");
    assert_near(out[0].joints[TM_JOINT_L_HIP][1], 200, 1e-4, "hip y");
    assert_near(out[0].joints[TM_JOINT_L_KNEE][0], 158.637, 2e-3, "knee x: the drawn 45° thigh turned by −30°");
    assert_near(out[0].joints[TM_JOINT_L_KNEE][1], 210.353, 2e-3, "knee y");
    assert_near(out[0].joints[TM_JOINT_L_ANKLE][0], 158.637, 2e-3, "ankle x");
    assert_near(out[0].joints[TM_JOINT_L_ANKLE][1], 279.353, 2e-3, "ankle y: shin 1.15x (clamped from 1.42x)");
    /* frame 2: the same angle from the anchor; the shin clamped at 0.6x */
    assert_near(out[1].joints[TM_JOINT_L_KNEE][0], 158.637, 2e-3, "knee x at frame 2");
    assert_near(out[1].joints[TM_JOINT_L_KNEE][1], 210.353, 2e-3, "knee y at frame 2");
    assert_near(out[1].joints[TM_JOINT_L_ANKLE][1], 246.353, 2e-3, "ankle y: shin 0.6x (side view floor)");
    /* past the end of a one-shot clip the pose holds */
    assert_memory_equal(&out[2], &out[1], sizeof out[1]);
    /* still mocap bones keep the drawn bones exactly */
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        if (i >= 9 && i <= 11) continue;
        int ch = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
        assert_near(out[1].joints[ch][0] - out[1].joints[p][0], sk.joints[ch][0] - sk.joints[p][0], 1e-4, "still bone x");
        assert_near(out[1].joints[ch][1] - out[1].joints[p][1], sk.joints[ch][1] - sk.joints[p][1], 1e-4, "still bone y");
    }
    /* The paper's Algorithm 1 on the same input stretches the drawn thigh:
     * (28.28, 28.28) + 1·(2, 2√3 − 4) = (30.28, 27.75) is 41.07 long — the
     * default does not. */
    tm_moving_hint_options_t paper = { 0, TM_MOVING_HINT_END_STOP, TM_MOVING_HINT_METHOD_PAPER };
    tm_sketch_skeleton_t pp[1];
    assert_int_equal(tm_moving_hint_predict(&c.set, &m, &sk, &paper, 1, pp), 1);
    float tx = pp[0].joints[TM_JOINT_L_KNEE][0] - pp[0].joints[TM_JOINT_L_HIP][0];
    float ty = pp[0].joints[TM_JOINT_L_KNEE][1] - pp[0].joints[TM_JOINT_L_HIP][1];
    assert_near(sqrtf(tx * tx + ty * ty), 41.075, 0.01, "Algorithm 1 thigh length");
    tx = out[0].joints[TM_JOINT_L_KNEE][0] - out[0].joints[TM_JOINT_L_HIP][0];
    ty = out[0].joints[TM_JOINT_L_KNEE][1] - out[0].joints[TM_JOINT_L_HIP][1];
    assert_near(sqrtf(tx * tx + ty * ty), 40.0, 1e-3, "default thigh length");

    /* A front view: no 0.6 floor (a leg may swing towards the camera). */
    chain_make(&c, 0);
    chain_match(&m, 0);
    assert_int_equal(tm_moving_hint_predict(&c.set, &m, &sk, &opt, 2, out), 2);
    assert_near(out[1].joints[TM_JOINT_L_ANKLE][1], 232.853, 2e-3, "ankle y: shin 0.375x in a front view");
    /* the cursor itself: start, step, and the settled flag at the end */
    tm_moving_hint_cursor_t cur;
    assert_int_equal(tm_moving_hint_cursor_start(&c.set, &m, &sk, &cur), 0);
    tm_sketch_skeleton_t one;
    assert_int_equal(tm_moving_hint_cursor_step(&c.set, &cur, 0, &one), 1);
    assert_int_equal(tm_moving_hint_cursor_step(&c.set, &cur, 0, &one), 2);
    assert_int_equal(cur.settled, 0);
    assert_int_equal(tm_moving_hint_cursor_step(&c.set, &cur, 0, &one), 2);
    assert_int_equal(cur.settled, 1);
    /* at half the tempo (a match that saw the figure move): a mocap frame
     * every second frame, the frame between half way there */
    tm_moving_match_t mh = m;
    mh.with_prev = 1;
    mh.tempo = 0.5f;
    tm_sketch_skeleton_t full[1], halfway;
    assert_int_equal(tm_moving_hint_predict(&c.set, &m, &sk, &opt, 1, full), 1);
    assert_int_equal(tm_moving_hint_cursor_start(&c.set, &mh, &sk, &cur), 0);
    assert_int_equal(tm_moving_hint_cursor_step(&c.set, &cur, 0, &halfway), 0);
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++)
            assert_near(halfway.joints[j][d], 0.5 * (sk.joints[j][d] + full[0].joints[j][d]), 1e-3, "half way");
    assert_int_equal(tm_moving_hint_cursor_step(&c.set, &cur, 0, &one), 1);
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        for (int d = 0; d < 2; d++) assert_near(one.joints[j][d], full[0].joints[j][d], 1e-3, "a whole frame on");
    m.clip = 3;
    assert_int_equal(tm_moving_hint_cursor_start(&c.set, &m, &sk, &cur), -1);
}

/* ---- looping ---------------------------------------------------------------- */
/* A walk with a 1.1 s cycle (not a whole number of 12 fps frames, so no
 * frame repeats another exactly) sampled for 4 s, side view. */
static void walker2d(double t, float *q)
{
    double w = 2 * M_PI * t / 1.1;
    float a = (float)(0.45 * sin(w)), b = (float)(0.3 * (1 + sin(w + 1.0))), br = (float)(0.3 * (1 + sin(w + 1.0 + M_PI)));
#define P(j, x, y) (q[2 * (j)] = (x), q[2 * (j) + 1] = (y))
    P(TM_JOINT_ROOT, 0, 0);
    P(TM_JOINT_SPINE, 0.02f * a, -0.3f);
    P(TM_JOINT_NECK, 0.03f, -0.5f);
    P(TM_JOINT_HEAD, 0.05f, -0.68f);
    for (int s = 0; s < 2; s++) {
        float sw = s ? -a : a, bend = s ? br : b;
        int sh = s ? TM_JOINT_R_SHOULDER : TM_JOINT_L_SHOULDER, hip = s ? TM_JOINT_R_HIP : TM_JOINT_L_HIP;
        P(sh, 0.0f, -0.45f);
        P(sh + 1, -0.3f * sinf(-0.6f * sw), -0.45f + 0.3f * cosf(-0.6f * sw));
        P(sh + 2, -0.3f * sinf(-0.6f * sw) - 0.25f * sinf(-0.6f * sw + 0.4f),
          -0.45f + 0.3f * cosf(-0.6f * sw) + 0.25f * cosf(-0.6f * sw + 0.4f));
        P(hip, 0, 0.05f);
        float kx = -0.45f * sinf(sw), ky = 0.05f + 0.45f * cosf(sw);
        P(hip + 1, kx, ky);
        P(hip + 2, kx - 0.45f * sinf(sw - bend), ky + 0.45f * cosf(sw - bend));
    }
#undef P
}

static void test_cyclic_continuation(void **state)
{
    (void)state;
    enum { N = 48 };
    static float joints[N][TM_JOINT_COUNT][2], root[N][2];
    for (int f = 0; f < N; f++) {
        walker2d(f / 12.0, &joints[f][0][0]);
        root[f][0] = -1.2f * f / 12.0f;   /* walks to screen left */
        root[f][1] = 0;
    }
    float yaw = 90;
    tm_motion_ref_t ref = { "walk2d", "walk", 12, N, 1, 0, 1.6f, &yaw, &joints[0][0][0], &root[0][0], .measured = 0 };
    tm_motion_set_t set = { &ref, 1 };
    int j = tm_moving_hint_loop_frame(&ref);
    if (j < 8 || j > N - 9) fail_msg("loop frame %d: want one at least 8 frames from either end", j);
    /* The sketch: frame 40, scaled 300 and moved; 30 frames from there
     * cross the clip's end (47) at least once. */
    tm_sketch_skeleton_t sk;
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        sk.joints[k][0] = 300 + 300 * joints[40][k][0];
        sk.joints[k][1] = 300 + 300 * joints[40][k][1];
        sk.placed[k] = 1;
    }
    tm_moving_match_t m;
    assert_int_equal(tm_moving_hint_match(&set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.frame, 40);
    tm_moving_hint_cursor_t cur;
    assert_int_equal(tm_moving_hint_cursor_start(&set, &m, &sk, &cur), 0);
    static tm_sketch_skeleton_t out[31];
    out[0] = sk;
    float steps[31];
    for (int k = 1; k <= 30; k++) {
        assert_true(tm_moving_hint_cursor_step(&set, &cur, 0, &out[k]) >= 0);
        float mv = 0;
        for (int q = 0; q < TM_JOINT_COUNT; q++) {
            float d = hypotf(out[k].joints[q][0] - out[k - 1].joints[q][0], out[k].joints[q][1] - out[k - 1].joints[q][1]);
            if (d > mv) mv = d;
        }
        steps[k] = mv;
        /* never a held (or repeated) frame */
        if (mv < 1.0f) fail_msg("frame %d barely moves (%.3f units) at mocap frame %d", k, mv, cur.t);
    }
    assert_true(cur.loops >= 1);
    assert_int_equal(cur.settled, 0);
    /* and no jump at the seams: no step more than twice the largest step
     * the clip itself makes, scaled */
    float clip_max = 0;
    for (int f = 1; f < N; f++)
        for (int q = 0; q < TM_JOINT_COUNT; q++) {
            float d = 300 * hypotf(joints[f][q][0] - joints[f - 1][q][0], joints[f][q][1] - joints[f - 1][q][1]);
            if (d > clip_max) clip_max = d;
        }
    for (int k = 1; k <= 30; k++)
        if (steps[k] > 2.0f * clip_max) fail_msg("frame %d jumps %.1f units (clip steps up to %.1f)", k, steps[k], clip_max);

    /* A short segment of the same walk (too short to loop) goes on in
     * the walk's other clip at its end, without a held frame. */
    tm_motion_ref_t two[2] = { ref, ref };
    two[0].n_frames = 14;
    two[0].name = "walk2d-short";
    tm_motion_set_t set2 = { two, 2 };
    tm_moving_hint_measure_clips(two, 2);
    assert_int_equal(two[0].loop, -1);
    assert_int_equal(two[0].label_loops, 1);
    tm_moving_match_t m2 = m;
    m2.clip = 0;
    m2.frame = 5;
    assert_int_equal(tm_moving_hint_cursor_start(&set2, &m2, &sk, &cur), 0);
    tm_sketch_skeleton_t prev = sk, now;
    for (int k = 1; k <= 20; k++) {
        assert_true(tm_moving_hint_cursor_step(&set2, &cur, 0, &now) >= 0);
        float mv = 0;
        for (int q = 0; q < TM_JOINT_COUNT; q++) {
            float d = hypotf(now.joints[q][0] - prev.joints[q][0], now.joints[q][1] - prev.joints[q][1]);
            if (d > mv) mv = d;
        }
        if (mv < 1.0f) fail_msg("frame %d on the short segment barely moves (%.3f units)", k, mv);
        prev = now;
    }
    assert_int_equal(cur.clip, 1);
    assert_int_equal(cur.settled, 0);

    /* A clip that comes to rest is one-shot: the same walk, its last 12
     * frames holding one pose. */
    static float rest[N][TM_JOINT_COUNT][2];
    memcpy(rest, joints, sizeof rest);
    for (int f = N - 12; f < N; f++) memcpy(rest[f], joints[N - 13], sizeof rest[f]);
    tm_motion_ref_t r2 = ref;
    r2.joints = &rest[0][0][0];
    assert_int_equal(tm_moving_hint_loop_frame(&r2), -1);
}

/* ---- the view of a drawn figure ------------------------------------------------- */
/* A stick figure as people draw one: arms from the neck at arm_deg from
 * hanging down, legs from the pelvis leg_deg apart.  sx = +1: the
 * character's left on screen right (front view). */
static void stick_figure(tm_sketch_skeleton_t *s, float sx, float arm_deg, float leg_deg)
{
    float a = arm_deg * (float)M_PI / 180, l = leg_deg * (float)M_PI / 180;
    float J[TM_JOINT_COUNT][2] = {
        { 300, 400 }, { 300, 340 }, { 300, 300 }, { 300, 270 },
        { 300, 300 }, { 300 + 50 * sinf(a), 300 + 50 * cosf(a) }, { 300 + 100 * sinf(a), 300 + 100 * cosf(a) },
        { 300, 300 }, { 300 - 50 * sinf(a), 300 + 50 * cosf(a) }, { 300 - 100 * sinf(a), 300 + 100 * cosf(a) },
        { 300, 400 }, { 300 + 60 * sinf(l), 400 + 60 * cosf(l) }, { 300 + 120 * sinf(l), 400 + 120 * cosf(l) },
        { 300, 400 }, { 300 - 60 * sinf(l), 400 + 60 * cosf(l) }, { 300 - 120 * sinf(l), 400 + 120 * cosf(l) },
    };
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        s->joints[j][0] = 300 + sx * (J[j][0] - 300);
        s->joints[j][1] = J[j][1];
        s->placed[j] = 1;
    }
}

static void stick_front(tm_sketch_skeleton_t *s, float sx)
{
    static const float J[TM_JOINT_COUNT][2] = {
        { 300, 400 }, { 300, 340 }, { 300, 300 }, { 300, 270 },   /* trunk, head      */
        { 300, 300 }, { 335, 335 }, { 370, 370 },                 /* left arm, 45°   */
        { 300, 300 }, { 265, 335 }, { 230, 370 },                 /* right arm        */
        { 300, 400 }, { 320, 460 }, { 340, 520 },                 /* left leg, apart  */
        { 300, 400 }, { 280, 460 }, { 260, 520 },                 /* right leg        */
    };
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        s->joints[j][0] = 300 + sx * (J[j][0] - 300);
        s->joints[j][1] = J[j][1];
        s->placed[j] = 1;
    }
}

static void test_sketch_view(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    stick_front(&s, 1);
    tm_moving_hint_view_guess_t g = tm_moving_hint_sketch_view(&s);
    assert_int_equal(g.view, TM_MOVING_HINT_SKETCH_FRONT);
    assert_int_equal(g.unsure, 0);
    assert_true(g.arm > 0.1f && g.leg > 0.05f);
    assert_true(g.asym < 0.01f);   /* mirror-symmetric */
    stick_front(&s, -1);           /* the character's left on screen left */
    g = tm_moving_hint_sketch_view(&s);
    assert_int_equal(g.view, TM_MOVING_HINT_SKETCH_BACK);
    assert_int_equal(g.unsure, 0);
    /* Side view, mid-stride: the limbs overlap the trunk line but for the
     * stride, the right arm forward against the left leg. */
    static const float side[TM_JOINT_COUNT][2] = {
        { 300, 400 }, { 302, 340 }, { 304, 300 }, { 306, 270 },
        { 304, 305 }, { 300, 350 }, { 295, 395 },     /* left arm back (screen right is forward) */
        { 304, 305 }, { 312, 350 }, { 322, 392 },     /* right arm forward */
        { 300, 400 }, { 325, 460 }, { 345, 520 },     /* left leg forward */
        { 300, 400 }, { 285, 460 }, { 262, 515 },     /* right leg back */
    };
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        s.joints[j][0] = side[j][0];
        s.joints[j][1] = side[j][1];
    }
    g = tm_moving_hint_sketch_view(&s);
    assert_int_equal(g.view, TM_MOVING_HINT_SKETCH_SIDE);
    /* Arms hanging on the trunk line, legs together: side. */
    for (int j = TM_JOINT_L_SHOULDER; j <= TM_JOINT_R_WRIST; j++) s.joints[j][0] = 304;
    for (int j = TM_JOINT_L_HIP; j <= TM_JOINT_R_ANKLE; j++) s.joints[j][0] = 300;
    g = tm_moving_hint_sketch_view(&s);
    assert_int_equal(g.view, TM_MOVING_HINT_SKETCH_SIDE);
    assert_int_equal(g.unsure, 0);
    /* incomplete: unsure */
    s.placed[TM_JOINT_HEAD] = 0;
    g = tm_moving_hint_sketch_view(&s);
    assert_int_equal(g.view, TM_MOVING_HINT_SKETCH_UNSURE);
    assert_int_equal(g.unsure, 1);
    /* The views a guess allows. */
    assert_true(tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_FRONT, 0) && tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_FRONT, 315));
    assert_false(tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_FRONT, 90) || tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_FRONT, 180));
    assert_true(tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_BACK, 180) && !tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_BACK, 0));
    assert_true(tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_SIDE, 90) && !tm_moving_hint_view_fits(TM_MOVING_HINT_SKETCH_SIDE, 0));
    assert_string_equal(tm_moving_hint_sketch_view_name(TM_MOVING_HINT_SKETCH_SIDE), "side");
}

/* The matcher keeps a drawn front figure in the front view: the walk seen
 * from the side has frames whose directions fit the drawn limbs too (legs
 * apart as in a stride), but a front drawing is not a side view. */
static void test_match_keeps_drawn_view(void **state)
{
    (void)state;
    /* A 3D walker projected at 8 views, so front and side views exist. */
    enum { N = 30 };
    tm_motion3d_t m3;
    assert_int_equal(tm_motion3d_alloc(&m3, N * 5), 0);
    m3.fps = 60;
    snprintf(m3.name, sizeof m3.name, "walk3d");
    for (int i = 0; i < N * 5; i++) {
        float *p = m3.pos + (size_t)i * TM_JOINT_COUNT * 3;
        float q[TM_JOINT_COUNT * 2];
        walker2d(i / 60.0, q);
        /* the 2D walker is a side view facing −x: its x is the 3D Z */
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            int left = (j >= TM_JOINT_L_SHOULDER && j <= TM_JOINT_L_WRIST) || (j >= TM_JOINT_L_HIP && j <= TM_JOINT_L_ANKLE);
            int right = (j >= TM_JOINT_R_SHOULDER && j <= TM_JOINT_R_WRIST) || (j >= TM_JOINT_R_HIP && j <= TM_JOINT_R_ANKLE);
            int is_sh = j == TM_JOINT_L_SHOULDER || j == TM_JOINT_R_SHOULDER;
            float w = is_sh ? 0.18f : (j == TM_JOINT_L_HIP || j == TM_JOINT_R_HIP) ? 0.1f : 0.12f;
            p[3 * j] = left ? w : right ? -w : 0;
            p[3 * j + 1] = 1.0f - q[2 * j + 1];
            p[3 * j + 2] = -q[2 * j] + 0.02f * i;
        }
    }
    tm_motion_params_t par;
    tm_motion_params_default(&par);
    tm_clip2d_t c;
    char err[256];
    tm_clip_range_t r = { "walk", "walk3d", 0, -1 };
    assert_int_equal(tm_motion_prepare(&m3, &r, &par, &c, err, sizeof err), 0);
    tm_motion3d_free(&m3);
    tm_motion_ref_t ref;
    tm_motion_ref_from_clip2d(&c, &ref);
    tm_motion_set_t set = { &ref, 1 };
    tm_sketch_skeleton_t s;
    tm_moving_match_t m;
    static const float poses[][2] = { { 45, 18 }, { 20, 18 }, { 20, 8 }, { 90, 12 }, { 160, 18 } };
    for (size_t i = 0; i < sizeof poses / sizeof poses[0]; i++) {
        stick_figure(&s, 1, poses[i][0], poses[i][1]);
        assert_int_equal(tm_moving_hint_match(&set, "walk", &s, &m), TM_MOVING_HINT_OK);
        if (m.view_class != TM_MOVING_HINT_VIEW_FRONT)
            fail_msg("a front stick figure (arms %.0f°, legs %.0f°) matched the %s view (yaw %.0f)",
                     (double)poses[i][0], (double)poses[i][1], tm_moving_hint_view_name(m.view_class),
                     (double)m.yaw_deg);
        assert_int_equal(m.sketch_view.view, TM_MOVING_HINT_SKETCH_FRONT);
    }
    stick_front(&s, 1);
    assert_int_equal(tm_moving_hint_match(&set, "walk", &s, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.view_unsure, 0);
    stick_front(&s, -1);
    assert_int_equal(tm_moving_hint_match(&set, "walk", &s, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.view_class, TM_MOVING_HINT_VIEW_BACK);
    tm_clip2d_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_angle_chain),
        cmocka_unit_test(test_cyclic_continuation),
        cmocka_unit_test(test_sketch_view),
        cmocka_unit_test(test_match_keeps_drawn_view),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
