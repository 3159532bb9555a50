/* test_moving_hint.c — the moving pose hint core (app/motion/moving_hint.c):
 * bone scale factors (eq. 1) and Algorithm 1 on a three-bone chain with
 * hand-worked numbers; matching (eq. 2) recovers a mocap frame given as a
 * scaled, moved sketch, with its view and mirror, and the prediction is that
 * clip's next frames; labels, bad input, clip ends; a frame in a view the
 * sketch reading rules out (marked misread) found by the coarse search; real capture from
 * ../shared/data when present.  The skeleton files are test_skelfile.c. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_count.h"
#include "io/bvh.h"
#include "io/motion_prep.h"
#include "motion/moving_hint.h"
#include "motion/skeleton.h"

static void assert_near(double got, double want, double tol, const char *what)
{
    if (fabs(got - want) > tol)
        fail_msg("%s: got %.6f, want %.6f (tol %g)", what, got, want, tol);
}

/* ---- a synthetic walker ---------------------------------------------------- */
/* 3D pose at time t (s) of a stylised walk facing +Z: legs swing ±0.4 rad
 * with a cycle of 1.1 s (not a multiple of the 12 fps frame time, so no two
 * animation frames repeat), arms counter-swing, the knees bend, the body
 * travels at 1.2 m/s, and the left wrist drifts up 5 cm/s so the figure is
 * not left-right symmetric (a mirrored frame is never the same pose). */
static void walker_pose(double t, float *p)
{
    double w = 2 * M_PI * t / 1.1;
    float a = (float)(0.4 * sin(w)), z = (float)(1.2 * t);
    float bend = (float)(0.35 * (1 + sin(w + 1.0)));
    float bend_r = (float)(0.35 * (1 + sin(w + 1.0 + M_PI)));
#define SET(j, x, y, zz) (p[(j) * 3] = (x), p[(j) * 3 + 1] = (y), p[(j) * 3 + 2] = (zz))
    SET(TM_JOINT_ROOT, 0, 1.0f, z);
    SET(TM_JOINT_SPINE, 0, 1.3f, z + 0.02f * a);
    SET(TM_JOINT_NECK, 0, 1.5f, z + 0.03f);
    SET(TM_JOINT_HEAD, 0, 1.7f, z + 0.06f);
    for (int side = 0; side < 2; side++) {
        float sx = side ? -0.2f : 0.2f, s = side ? -a : a;
        int sh = side ? TM_JOINT_R_SHOULDER : TM_JOINT_L_SHOULDER;
        SET(sh, sx, 1.45f, z);
        float ex = sx, ey = 1.45f - 0.3f * cosf(-0.6f * s), ez = z + 0.3f * sinf(-0.6f * s);
        SET(sh + 1, ex, ey, ez);
        float wy = ey - 0.25f * cosf(-0.6f * s + 0.4f), wz = ez + 0.25f * sinf(-0.6f * s + 0.4f);
        if (!side) wy += 0.05f * (float)t;
        SET(sh + 2, sx, wy, wz);
        float hx = side ? -0.1f : 0.1f;
        int hip = side ? TM_JOINT_R_HIP : TM_JOINT_L_HIP;
        float b = side ? bend_r : bend;
        SET(hip, hx, 0.95f, z);
        float ky = 0.95f - 0.45f * cosf(s), kz = z + 0.45f * sinf(s);
        SET(hip + 1, hx, ky, kz);
        SET(hip + 2, hx, ky - 0.45f * cosf(s - b), kz + 0.45f * sinf(s - b));
    }
#undef SET
}

static void make_walk_motion(tm_motion3d_t *m, int n, float fps, double t_off)
{
    assert_int_equal(tm_motion3d_alloc(m, n), 0);
    m->fps = fps;
    snprintf(m->name, sizeof m->name, "synthetic-walk");
    for (int i = 0; i < n; i++)
        walker_pose(t_off + i / (double)fps, m->pos + (size_t)i * TM_JOINT_COUNT * 3);
}

/* clips[0]: the walk, clips[1]: its mirror, clips[2]: a "jump" (the walk
 * again under another label, so label filtering is visible). */
typedef struct {
    tm_clip2d_t clip[3];
    tm_motion_ref_t ref[3];
    tm_motion_set_t set;
} fixture_t;

static void fixture_make(fixture_t *fx)
{
    tm_motion3d_t m;
    make_walk_motion(&m, 241, 60.0f, 0.0); /* 4 s: 49 frames at 12 fps */
    tm_motion_params_t par;
    tm_motion_params_default(&par);
    char err[256];
    tm_clip_range_t r = { "walk", "walk-a", 0, -1 };
    assert_int_equal(tm_motion_prepare(&m, &r, &par, &fx->clip[0], err, sizeof err), 0);
    assert_int_equal(tm_clip2d_mirror(&fx->clip[0], &fx->clip[1]), 0);
    tm_clip_range_t rj = { "jump", "jump-a", 0.5f, -1 };
    assert_int_equal(tm_motion_prepare(&m, &rj, &par, &fx->clip[2], err, sizeof err), 0);
    tm_motion3d_free(&m);
    for (int i = 0; i < 3; i++) tm_motion_ref_from_clip2d(&fx->clip[i], &fx->ref[i]);
    fx->set.clips = fx->ref;
    fx->set.n_clips = 3;
}

static void fixture_free(fixture_t *fx)
{
    for (int i = 0; i < 3; i++) tm_clip2d_free(&fx->clip[i]);
}

/* The sketch = k · pose + (ox, oy), every joint placed. */
static void sketch_from_pose(tm_sketch_skeleton_t *s, const float *q, float k,
                             float ox, float oy)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        s->joints[j][0] = k * q[2 * j] + ox;
        s->joints[j][1] = k * q[2 * j + 1] + oy;
        s->placed[j] = 1;
    }
}

static void assert_skeleton_is(const tm_sketch_skeleton_t *s, const float *q,
                               float k, float ox, float oy, double tol,
                               const char *what)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        double ex = k * q[2 * j] + ox, ey = k * q[2 * j + 1] + oy;
        if (fabs(s->joints[j][0] - ex) > tol || fabs(s->joints[j][1] - ey) > tol)
            fail_msg("%s: joint %s at (%.4f, %.4f), want (%.4f, %.4f)", what,
                     tm_skeleton_joint_id((tm_joint_t)j), s->joints[j][0],
                     s->joints[j][1], ex, ey);
    }
}

/* ---- eq. 1 ------------------------------------------------------------------ */
static void test_bone_scale(void **state)
{
    (void)state;
    /* A mocap pose and a sketch of it twice as large (2D heights in the
     * same ratio), except:  the sketch's spine bone (root→spine) is 3×
     * (sketch 90 vs mocap 30), and its left shoulder is tapped on the neck
     * (length 0): that bone falls back to the height ratio. */
    float q[TM_JOINT_COUNT * 2] = { 0 }, s[TM_JOINT_COUNT * 2];
    static const float pose[TM_JOINT_COUNT][2] = {
        { 0, 0 }, { 0, -30 }, { 0, -50 }, { 0, -70 },          /* trunk  */
        { 20, -48 }, { 20, -20 }, { 20, 0 },                   /* L arm  */
        { -20, -48 }, { -20, -20 }, { -20, 0 },                /* R arm  */
        { 10, 0 }, { 10, 45 }, { 10, 90 },                     /* L leg  */
        { -10, 0 }, { -10, 45 }, { -10, 90 },                  /* R leg  */
    };
    memcpy(q, pose, sizeof q);
    for (int i = 0; i < TM_JOINT_COUNT * 2; i++) s[i] = 2 * q[i];
    s[TM_JOINT_L_SHOULDER * 2] = s[TM_JOINT_NECK * 2];
    s[TM_JOINT_L_SHOULDER * 2 + 1] = s[TM_JOINT_NECK * 2 + 1];
    float S[TM_BONE_COUNT], IS[TM_BONE_COUNT];
    float hq = tm_skeleton_height(q, 2), hs = 2 * hq;
    assert_int_equal(tm_moving_hint_bone_scale(s, hs, q, hq, S, IS), TM_MOVING_HINT_OK);
    /* Leg bones: mocap 45, sketch 90 -> S = 0.5, IS = 2. */
    assert_near(S[10], 0.5, 1e-6, "S thigh");
    assert_near(IS[10], 2.0, 1e-6, "IS thigh");
    /* Left shoulder (bone 3): sketch length 0 -> S = hq / hs = 0.5. */
    assert_near(S[3], 0.5, 1e-6, "S degenerate shoulder");
    assert_near(IS[3], 2.0, 1e-6, "IS degenerate shoulder");
    /* Left elbow bone (shoulder→elbow): sketch (40,-40)-(40,-96)? No: the
     * elbow is untouched at 2·(20,-20) = (40,-40); the moved shoulder is at
     * (0,-100): length sqrt(40² + 60²) = 72.111; mocap 28 -> S = 0.38829. */
    assert_near(S[4], 28.0 / sqrt(40.0 * 40 + 60 * 60), 1e-5, "S moved elbow bone");
    /* Spine bone made 3×: sketch 90 (root (0,0), spine (0,-90)). */
    s[TM_JOINT_SPINE * 2 + 1] = -90;
    assert_int_equal(tm_moving_hint_bone_scale(s, hs, q, hq, S, IS), TM_MOVING_HINT_OK);
    assert_near(S[0], 30.0 / 90.0, 1e-6, "S spine");
    assert_near(IS[0], 3.0, 1e-5, "IS spine");
    assert_int_equal(tm_moving_hint_bone_scale(s, 0, q, hq, S, IS), TM_MOVING_HINT_ERR_DEGENERATE);
    assert_int_equal(tm_moving_hint_bone_scale(NULL, hs, q, hq, S, IS), TM_MOVING_HINT_ERR_ARGUMENT);
}

/* ---- Algorithm 1 on a three-bone chain ---------------------------------------- */
/* The chain root → l_hip → l_knee → l_ankle (bones 9, 10, 11); every other
 * joint of the clip keeps still between the two frames.
 *
 *   mocap frame 0: hip (1, 0), knee (1, 4), ankle (1, 8)
 *                  bones: hip (1, 0), thigh (0, 4), shin (0, 4)
 *   mocap frame 1: hip (1, 0), knee (4, 4), ankle (8, 7)
 *                  bones: hip (1, 0), thigh (3, 4), shin (4, 3)
 *   changes:       hip (0, 0), thigh (3, 0), shin (4, −1)
 *   sketch:        root (100, 200), hip (120, 200), knee (120, 240),
 *                  ankle (120, 300); bones (20, 0), (0, 40), (0, 60)
 *   IS (by hand):  hip 20, thigh 10, shin 15
 *
 *   root'  = (100, 200)                              (in place)
 *   hip'   = root' + (20, 0) + 20·(0, 0)   = (120, 200)
 *   knee'  = hip'  + (0, 40) + 10·(3, 0)   = (150, 240)
 *   ankle' = knee' + (0, 60) + 15·(4, −1)  = (210, 285)
 *
 * Travel: the clip root moves (0, 0) → (0.5, −0.1); height ratio 100 moves
 * every joint by (50, −10). */
static void test_algorithm1_chain(void **state)
{
    (void)state;
    float joints[2][1][TM_JOINT_COUNT][2];
    float root[2][1][2] = { { { 0, 0 } }, { { 0.5f, -0.1f } } };
    float yaw = 90;
    memset(joints, 0, sizeof joints);
    for (int f = 0; f < 2; f++)
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            joints[f][0][j][0] = (float)(j % 4) - 1.5f; /* still, arbitrary */
            joints[f][0][j][1] = (float)(j / 4) - 2.0f;
        }
    float chain[2][3][2] = { { { 1, 0 }, { 1, 4 }, { 1, 8 } },
                             { { 1, 0 }, { 4, 4 }, { 8, 7 } } };
    for (int f = 0; f < 2; f++) {
        joints[f][0][TM_JOINT_ROOT][0] = joints[f][0][TM_JOINT_ROOT][1] = 0;
        for (int k = 0; k < 3; k++) {
            joints[f][0][TM_JOINT_L_HIP + k][0] = chain[f][k][0];
            joints[f][0][TM_JOINT_L_HIP + k][1] = chain[f][k][1];
        }
    }
    tm_motion_ref_t ref = { "chain", "test", 12, 2, 1, 0, 1.0f, &yaw,
                            &joints[0][0][0][0], &root[0][0][0], .measured = 0 };
    tm_motion_set_t set = { &ref, 1 };
    tm_moving_match_t m;
    memset(&m, 0, sizeof m);
    m.clip = 0; m.frame = 0; m.view = 0;
    for (int i = 0; i < TM_BONE_COUNT; i++) m.inv_scale[i] = 1;
    m.inv_scale[9] = 20; m.inv_scale[10] = 10; m.inv_scale[11] = 15;
    m.height_ratio = 100;

    tm_sketch_skeleton_t sk, out;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk.joints[j][0] = 300 + 7.0f * j;    /* the rest: anywhere */
        sk.joints[j][1] = 100 + 3.0f * j;
        sk.placed[j] = 1;
    }
    sk.joints[TM_JOINT_ROOT][0] = 100; sk.joints[TM_JOINT_ROOT][1] = 200;
    sk.joints[TM_JOINT_L_HIP][0] = 120; sk.joints[TM_JOINT_L_HIP][1] = 200;
    sk.joints[TM_JOINT_L_KNEE][0] = 120; sk.joints[TM_JOINT_L_KNEE][1] = 240;
    sk.joints[TM_JOINT_L_ANKLE][0] = 120; sk.joints[TM_JOINT_L_ANKLE][1] = 300;

    tm_moving_hint_options_t opt = { 0, TM_MOVING_HINT_END_STOP, TM_MOVING_HINT_METHOD_PAPER };
    assert_int_equal(tm_moving_hint_next(&set, &m, 0, &opt, &sk, &out), 1);
    assert_near(out.joints[TM_JOINT_ROOT][0], 100, 1e-4, "root x");
    assert_near(out.joints[TM_JOINT_ROOT][1], 200, 1e-4, "root y");
    assert_near(out.joints[TM_JOINT_L_HIP][0], 120, 1e-4, "hip x");
    assert_near(out.joints[TM_JOINT_L_HIP][1], 200, 1e-4, "hip y");
    assert_near(out.joints[TM_JOINT_L_KNEE][0], 150, 1e-4, "knee x");
    assert_near(out.joints[TM_JOINT_L_KNEE][1], 240, 1e-4, "knee y");
    assert_near(out.joints[TM_JOINT_L_ANKLE][0], 210, 1e-4, "ankle x");
    assert_near(out.joints[TM_JOINT_L_ANKLE][1], 285, 1e-4, "ankle y");
    /* Bones whose mocap vector did not change keep the sketch's vector. */
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        if (i >= 9 && i <= 11) continue;
        int c = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
        assert_near(out.joints[c][0] - out.joints[p][0],
                    sk.joints[c][0] - sk.joints[p][0], 1e-4, "still bone x");
        assert_near(out.joints[c][1] - out.joints[p][1],
                    sk.joints[c][1] - sk.joints[p][1], 1e-4, "still bone y");
    }

    /* Travel: everything moves by (50, -10). */
    opt.travel = 1;
    tm_sketch_skeleton_t tr;
    assert_int_equal(tm_moving_hint_next(&set, &m, 0, &opt, &sk, &tr), 1);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_near(tr.joints[j][0], out.joints[j][0] + 50, 1e-3, "travel x");
        assert_near(tr.joints[j][1], out.joints[j][1] - 10, 1e-3, "travel y");
    }

    /* At the clip's end: STOP holds the pose and stays at frame 1. */
    opt.travel = 1;
    tm_sketch_skeleton_t st;
    assert_int_equal(tm_moving_hint_next(&set, &m, 1, &opt, &out, &st), 1);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_near(st.joints[j][0], out.joints[j][0], 1e-5, "stop x");
        assert_near(st.joints[j][1], out.joints[j][1], 1e-5, "stop y");
    }
    /* WRAP goes back to frame 0 with the change 1 -> 0, which undoes the
     * step: from out we are back at the sketch (in place). */
    opt.travel = 0;
    opt.end = TM_MOVING_HINT_END_WRAP;
    assert_int_equal(tm_moving_hint_next(&set, &m, 1, &opt, &out, &st), 0);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_near(st.joints[j][0], sk.joints[j][0], 1e-4, "wrap x");
        assert_near(st.joints[j][1], sk.joints[j][1], 1e-4, "wrap y");
    }
    /* In place of out: cur and out may be the same struct. */
    tm_sketch_skeleton_t same = sk;
    opt.end = TM_MOVING_HINT_END_STOP;
    tm_moving_hint_next(&set, &m, 0, &opt, &same, &same);
    assert_memory_equal(&same, &out, sizeof same);
    /* Bad arguments. */
    assert_int_equal(tm_moving_hint_next(&set, &m, 2, &opt, &sk, &st), -1);
    m.clip = 1;
    assert_int_equal(tm_moving_hint_next(&set, &m, 0, &opt, &sk, &st), -1);
}

/* ---- eq. 2: a scaled, moved mocap frame is found again ------------------------ */
static void check_roundtrip(const fixture_t *fx, int clip, int frame, int view,
                            float k, float ox, float oy)
{
    const tm_clip2d_t *c = &fx->clip[clip];
    tm_sketch_skeleton_t sk;
    sketch_from_pose(&sk, tm_clip2d_joints(c, frame, view), k, ox, oy);
    tm_moving_match_t m;
    assert_int_equal(tm_moving_hint_match(&fx->set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    if (m.clip != clip || m.frame != frame || m.view != view)
        fail_msg("matched clip %d frame %d view %d (cost %g), want %d %d %d",
                 m.clip, m.frame, m.view, m.cost, clip, frame, view);
    assert_true(m.cost < 1e-4);
    assert_int_equal(m.mirrored, c->mirrored);
    assert_near(m.yaw_deg, c->yaw_deg[view], 1e-6, "yaw");
    assert_near(m.height_ratio, k, 1e-3 * k, "height ratio");
    for (int i = 0; i < TM_BONE_COUNT; i++)
        assert_near(m.inv_scale[i], k, 1e-3 * k, "IS = k for a scaled copy");
    assert_true(m.candidates > 0 && m.evaluated <= m.candidates);

    /* Prediction by Algorithm 1 = the clip's next frames, scaled and moved
     * back, exactly. */
    tm_sketch_skeleton_t pred[3];
    tm_moving_hint_options_t opt = { 0, TM_MOVING_HINT_END_STOP, TM_MOVING_HINT_METHOD_PAPER };
    assert_int_equal(tm_moving_hint_predict(&fx->set, &m, &sk, &opt, 3, pred), 3);
    for (int s = 0; s < 3; s++) {
        int f = frame + 1 + s < c->n_frames ? frame + 1 + s : c->n_frames - 1;
        assert_skeleton_is(&pred[s], tm_clip2d_joints(c, f, view), k, ox, oy,
                           1e-3, "predicted frame");
    }
    /* The default (angle change, softened length ratio) comes within 1.5 %
     * of the clip's height per joint. */
    opt.method = TM_MOVING_HINT_METHOD_ANGLE;
    assert_int_equal(tm_moving_hint_predict(&fx->set, &m, &sk, &opt, 3, pred), 3);
    for (int s = 0; s < 3; s++)
        assert_skeleton_is(&pred[s], tm_clip2d_joints(c, frame + 1 + s, view), k, ox, oy,
                           0.015 * k * c->height, "predicted frame (angle)");
    opt.method = TM_MOVING_HINT_METHOD_PAPER;
    /* Travel: the root follows the clip's trajectory scaled by k. */
    opt.travel = 1;
    assert_int_equal(tm_moving_hint_predict(&fx->set, &m, &sk, &opt, 1, pred), 1);
    const float *r0 = c->root + ((size_t)frame * c->n_views + view) * 2;
    const float *r1 = c->root + ((size_t)(frame + 1) * c->n_views + view) * 2;
    assert_skeleton_is(&pred[0], tm_clip2d_joints(c, frame + 1, view), k,
                       ox + k * (r1[0] - r0[0]), oy + k * (r1[1] - r0[1]),
                       1e-3, "travel");
}

static void test_match_finds_scaled_frame(void **state)
{
    (void)state;
    static fixture_t fx;
    fixture_make(&fx);
    assert_int_equal(fx.clip[0].n_frames, 49);
    assert_int_equal(fx.clip[0].n_views, 8);
    /* Side view facing left, mirrored side view, front, three-quarter,
     * back; various scales and offsets. */
    check_roundtrip(&fx, 0, 7, 2, 300, 300, 350);
    check_roundtrip(&fx, 1, 20, 2, 250, 120, 400);
    check_roundtrip(&fx, 0, 33, 3, 180, 300, 300);
    check_roundtrip(&fx, 1, 12, 1, 330, 290, 310);
    check_roundtrip(&fx, 0, 40, 5, 300, 280, 320);
    check_roundtrip(&fx, 0, 0, 6, 310, 250, 300);

    /* What the UI shows. */
    tm_sketch_skeleton_t sk;
    tm_moving_match_t m;
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 5, 2), 300, 300, 300);
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.view_class, TM_MOVING_HINT_VIEW_SIDE);
    assert_string_equal(tm_moving_hint_view_name(m.view_class), "side");
    assert_int_equal(m.facing_right, 0);      /* 90°: faces screen left */
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 5, 6), 300, 300, 300);
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.facing_right, 1);      /* 270° */
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 5, 1), 300, 300, 300);
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.view_class, TM_MOVING_HINT_VIEW_THREE_QUARTER);
    /* Seen from the front this walker only changes its bones' projected
     * lengths, which eq. 1 scales away: every frame of the front view fits
     * equally (cost 0), so only the view is asserted. */
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 33, 0), 300, 300, 300);
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.view_class, TM_MOVING_HINT_VIEW_FRONT);
    assert_true(m.cost < 1e-4);

    /* The label chooses the motion: the same pose under "jump" is found in
     * the jump clip (it starts 0.5 s = 6 frames later), and NULL takes any
     * label. */
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 10, 2), 300, 300, 300);
    assert_int_equal(tm_moving_hint_match(&fx.set, "jump", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.clip, 2);
    assert_int_equal(m.frame, 4);
    assert_int_equal(tm_moving_hint_match(&fx.set, NULL, &sk, &m), TM_MOVING_HINT_OK);
    assert_true(m.cost < 1e-4);
    assert_int_equal(tm_moving_hint_match(&fx.set, "swim", &sk, &m), TM_MOVING_HINT_ERR_NO_MOTION);
    assert_string_equal(tm_moving_hint_status_text(TM_MOVING_HINT_ERR_NO_MOTION),
                        "no motion of that kind in the database");

    /* A small jitter (about 1 % of the height) still finds the frame. */
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 17, 2), 300, 300, 300);
    for (int j = 1; j < TM_JOINT_COUNT; j++) {
        sk.joints[j][0] += (float)((j * 37) % 11 - 5);
        sk.joints[j][1] += (float)((j * 53) % 11 - 5);
    }
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.clip, 0);
    assert_int_equal(m.view, 2);
    assert_true(abs(m.frame - 17) <= 1);

    /* Matching allocates nothing. */
    if (alloc_count_available()) {
        tm_sketch_skeleton_t pred[4];
        tm_moving_hint_options_t opt = { 1, TM_MOVING_HINT_END_WRAP, TM_MOVING_HINT_METHOD_PAPER };
        alloc_count_arm();
        tm_moving_hint_match(&fx.set, "walk", &sk, &m);
        tm_moving_hint_predict(&fx.set, &m, &sk, &opt, 4, pred);
        opt.method = TM_MOVING_HINT_METHOD_ANGLE;
        tm_moving_hint_predict(&fx.set, &m, &sk, &opt, 4, pred);
        alloc_count_disarm();
        assert_int_equal(alloc_count_get(), 0);
    }
    fixture_free(&fx);
}

/* Eq. 2 compares a frame in units of its own size (TM_MOVING_HINT_SCALE_FREE): a
 * frame that projects small — a crouch seen from the front — must not win
 * for a sketch of another pose just because all its distances are small. */
static void test_match_scale_free(void **state)
{
    (void)state;
    static fixture_t fx;
    fixture_make(&fx);
    enum { NJ2 = TM_JOINT_COUNT * 2 };
    /* P: a side-view walk frame; Q: another pose (front view), shrunk to a
     * 30th. */
    const float *P = tm_clip2d_joints(&fx.clip[0], 7, 2);
    const float *Q = tm_clip2d_joints(&fx.clip[0], 30, 0);
    static float only_p[2][NJ2], only_q[2][NJ2], both[3][NJ2];
    for (int k = 0; k < NJ2; k++) {
        only_p[0][k] = only_p[1][k] = both[0][k] = both[2][k] = P[k];
        only_q[0][k] = only_q[1][k] = both[1][k] = 0.03f * Q[k];
    }
    float yaw = 90.0f;
    tm_motion_ref_t refs[3] = {
        { "p", "p", 12, 2, 1, 0, 1.7f, &yaw, &only_p[0][0], NULL, .measured = 0 },
        { "q", "q", 12, 2, 1, 0, 1.7f, &yaw, &only_q[0][0], NULL, .measured = 0 },
        { "pq", "pq", 12, 3, 1, 0, 1.7f, &yaw, &both[0][0], NULL, .measured = 0 },
    };
    tm_motion_set_t set = { refs, 3 };
    /* The sketch: P, 300 units tall, every joint off by ~3 % of height. */
    tm_sketch_skeleton_t sk;
    sketch_from_pose(&sk, P, 300, 300, 300);
    for (int j = 1; j < TM_JOINT_COUNT; j++) {
        sk.joints[j][0] += (float)((j * 37) % 13 - 6);
        sk.joints[j][1] += (float)((j * 53) % 13 - 6);
    }
    tm_moving_match_t mp, mq, m;
    assert_int_equal(tm_moving_hint_match(&set, "p", &sk, &mp), TM_MOVING_HINT_OK);
    assert_int_equal(tm_moving_hint_match(&set, "q", &sk, &mq), TM_MOVING_HINT_OK);
    assert_int_equal(tm_moving_hint_match(&set, "pq", &sk, &m), TM_MOVING_HINT_OK);
    /* In metres the shrunk frame is nearer (so the published sum would
     * take it); relative to each frame's size, P is. */
    assert_true(mq.cost < mp.cost);
    assert_true(mq.cost / 0.03f > mp.cost);
#if !defined(TM_MOVING_HINT_SCALE_FREE) || TM_MOVING_HINT_SCALE_FREE
    assert_int_equal(m.frame, 0);
    assert_near(m.cost, mp.cost, 1e-4, "cost in metres of the matched frame");
#endif
    fixture_free(&fx);
}

/* With the previous frame's skeleton the match tells a pose on its way
 * forward from the same pose on its way back: a clip that swings
 * P0 P1 P2 P1 P0 matched with P1 drawn after P0 is at frame 1, after P2
 * at frame 3; the pose alone cannot tell (the first of equal costs). */
static void test_match_with_prev(void **state)
{
    (void)state;
    static fixture_t fx;
    fixture_make(&fx);
    enum { NJ2 = TM_JOINT_COUNT * 2 };
    static float swing[5][NJ2];
    static const int order[5] = { 0, 1, 2, 1, 0 };
    for (int f = 0; f < 5; f++)
        memcpy(swing[f], tm_clip2d_joints(&fx.clip[0], 30 + 2 * order[f], 0), sizeof swing[f]);
    float yaw = 90.0f;
    tm_motion_ref_t ref = { "swing", "swing", 12, 5, 1, 0, 1.7f, &yaw, &swing[0][0], NULL, .measured = 0 };
    tm_motion_set_t set = { &ref, 1 };
    tm_sketch_skeleton_t sk, p0, p2;
    sketch_from_pose(&sk, swing[1], 300, 300, 300);
    sketch_from_pose(&p0, swing[0], 300, 300, 300);
    sketch_from_pose(&p2, swing[2], 300, 300, 300);
    tm_moving_match_t m;
    assert_int_equal(tm_moving_hint_match2(&set, "swing", &sk, NULL, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.frame, 1);
    assert_int_equal(m.with_prev, 0);
    assert_int_equal(tm_moving_hint_match2(&set, "swing", &sk, &p0, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.frame, 1);
    assert_int_equal(m.with_prev, 1);
    assert_near(m.tempo, 1.0, 0.05, "the figure moves as the clip does");
    /* half the clip's step (the walker's frame between): half the tempo */
    tm_sketch_skeleton_t half;
    sketch_from_pose(&half, tm_clip2d_joints(&fx.clip[0], 31, 0), 300, 300, 300);
    assert_int_equal(tm_moving_hint_match2(&set, "swing", &sk, &half, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.frame, 1);
    assert_true(m.tempo > 0.4f && m.tempo < 0.7f);
    assert_int_equal(tm_moving_hint_match2(&set, "swing", &sk, &p2, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.frame, 3);
    /* an incomplete previous skeleton counts as none */
    p2.placed[TM_JOINT_HEAD] = 0;
    assert_int_equal(tm_moving_hint_match2(&set, "swing", &sk, &p2, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.frame, 1);
    assert_int_equal(m.with_prev, 0);
    fixture_free(&fx);
}

static void test_match_bad_input(void **state)
{
    (void)state;
    static fixture_t fx;
    fixture_make(&fx);
    tm_sketch_skeleton_t sk;
    tm_moving_match_t m;
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 3, 2), 300, 300, 300);
    sk.placed[TM_JOINT_R_KNEE] = 0;
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_ERR_INCOMPLETE);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk.joints[j][0] = sk.joints[j][1] = 42;
        sk.placed[j] = 1;
    }
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_ERR_DEGENERATE);
    assert_int_equal(tm_moving_hint_match(NULL, "walk", &sk, &m), TM_MOVING_HINT_ERR_ARGUMENT);
    tm_motion_set_t empty = { NULL, 0 };
    sketch_from_pose(&sk, tm_clip2d_joints(&fx.clip[0], 20, 2), 300, 300, 300);
    assert_int_equal(tm_moving_hint_match(&empty, "walk", &sk, &m), TM_MOVING_HINT_ERR_NO_MOTION);
    /* A zero-length sketch bone (a joint tapped twice) does not break the
     * match: the rest of the body still finds the frame. */
    sk.joints[TM_JOINT_L_WRIST][0] = sk.joints[TM_JOINT_L_ELBOW][0];
    sk.joints[TM_JOINT_L_WRIST][1] = sk.joints[TM_JOINT_L_ELBOW][1];
    assert_int_equal(tm_moving_hint_match(&fx.set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.frame, 20);
    for (int i = 0; i < TM_BONE_COUNT; i++)
        assert_true(isfinite(m.inv_scale[i]) && m.inv_scale[i] > 0);
    assert_int_equal(tm_moving_hint_predict(&fx.set, &m, &sk, NULL, TM_MOVING_HINT_PREDICT_MAX + 1,
                                            NULL), 0);
    fixture_free(&fx);
}

/* ---- real capture ------------------------------------------------------------- */
static void test_shared_walk_roundtrip(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    char err[TM_BVH_ERR_MAX];
    tm_motion3d_t m;
    if (tm_bvh_load_motion(tm_test_shared_path("mocap/cmu/02_01_walk.bvh"), NULL,
                           &m, err, sizeof err))
        fail_msg("%s", err);
    tm_motion_params_t par;
    tm_motion_params_default(&par);
    tm_clip2d_t c[2];
    tm_clip_range_t r = { "walk", "02_01", 0, -1 };
    if (tm_motion_prepare(&m, &r, &par, &c[0], err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(tm_clip2d_mirror(&c[0], &c[1]), 0);
    tm_motion3d_free(&m);
    tm_motion_ref_t ref[2];
    tm_motion_ref_from_clip2d(&c[0], &ref[0]);
    tm_motion_ref_from_clip2d(&c[1], &ref[1]);
    tm_motion_set_t set = { ref, 2 };
    print_message("  02_01: %d frames x %d views x 2 mirrors\n", c[0].n_frames,
                  c[0].n_views);
    static const int probes[][3] = { { 0, 10, 2 }, { 1, 25, 6 }, { 0, 30, 1 } };
    for (size_t i = 0; i < sizeof probes / sizeof probes[0]; i++) {
        int ci = probes[i][0], f = probes[i][1], v = probes[i][2];
        if (f + 1 >= c[ci].n_frames) f = c[ci].n_frames / 2;
        tm_sketch_skeleton_t sk;
        sketch_from_pose(&sk, tm_clip2d_joints(&c[ci], f, v), 300, 310, 280);
        tm_moving_match_t mt;
        assert_int_equal(tm_moving_hint_match(&set, "walk", &sk, &mt), TM_MOVING_HINT_OK);
        print_message("  probe clip %d frame %d view %d -> clip %d frame %d view %d"
                      " (%s%s), cost %.2g, %ld of %ld summed in full\n",
                      ci, f, v, mt.clip, mt.frame, mt.view,
                      tm_moving_hint_view_name(mt.view_class),
                      mt.mirrored ? ", mirrored" : "", mt.cost, mt.evaluated,
                      mt.candidates);
        assert_int_equal(mt.clip, ci);
        assert_int_equal(mt.frame, f);
        assert_int_equal(mt.view, v);
        tm_sketch_skeleton_t next;
        tm_moving_hint_options_t opt = { 0, TM_MOVING_HINT_END_STOP, TM_MOVING_HINT_METHOD_PAPER };
        assert_int_equal(tm_moving_hint_predict(&set, &mt, &sk, &opt, 1, &next), 1);
        assert_skeleton_is(&next, tm_clip2d_joints(&c[ci], f + 1, v), 300, 310, 280,
                           1e-3, "real next frame");
        opt.method = TM_MOVING_HINT_METHOD_ANGLE;
        assert_int_equal(tm_moving_hint_predict(&set, &mt, &sk, &opt, 1, &next), 1);
        assert_skeleton_is(&next, tm_clip2d_joints(&c[ci], f + 1, v), 300, 310, 280,
                           0.015 * 300 * c[ci].height, "real next frame (angle)");
    }
    tm_clip2d_free(&c[0]);
    tm_clip2d_free(&c[1]);
}

/* ---- a pose whose view the reading gets wrong ------------------------------- */
/* A front-looking figure (arms out, legs apart: left limbs on screen right)
 * with arm raise a and leg spread b, in screen units (y down). */
static void front_pose(float *q, float a, float b)
{
    static const float base[TM_JOINT_COUNT][2] = {
        { 0, 0 }, { 0, -0.25f }, { 0, -0.5f }, { 0, -0.65f },
        { 0.15f, -0.5f }, { 0.3f, -0.4f }, { 0.45f, -0.3f },
        { -0.15f, -0.5f }, { -0.3f, -0.4f }, { -0.45f, -0.3f },
        { 0.1f, 0 }, { 0.15f, 0.25f }, { 0.2f, 0.5f },
        { -0.1f, 0 }, { -0.15f, 0.25f }, { -0.2f, 0.5f },
    };
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        q[2 * j] = base[j][0];
        q[2 * j + 1] = base[j][1];
    }
    for (int k = 0; k < 2; k++) {   /* elbows, wrists: raised by a, a·2 */
        q[2 * (TM_JOINT_L_ELBOW + k) + 1] -= a * (k + 1);
        q[2 * (TM_JOINT_R_ELBOW + k) + 1] -= a * (k + 1);
        q[2 * (TM_JOINT_L_KNEE + k)] += b * (k + 1);
        q[2 * (TM_JOINT_R_KNEE + k)] -= b * (k + 1);
    }
}

/* A clip large enough for the coarse search, whose side view (yaw 90)
 * shows front-looking poses: the reading surely says front there, so the
 * view is one the coarse pass skips — but those frames are marked misread,
 * and an exact copy of one of them (between two coarse samples) is found
 * in its own view. */
#define MIS_FRAMES 2000
static float mis_joints[MIS_FRAMES][2][TM_JOINT_COUNT * 2];
static uint8_t mis_pool[(MIS_FRAMES + 1) * 2];

static void test_match_misread_view(void **state)
{
    (void)state;
    static const float yaw[2] = { 0, 90 };
    for (int f = 0; f < MIS_FRAMES; f++) {
        float a = 0.1f * sinf(0.05f * (float)f), b = 0.05f * cosf(0.031f * (float)f);
        front_pose(mis_joints[f][0], a + 0.3f, b);   /* the front view: arms higher */
        front_pose(mis_joints[f][1], a, b);
    }
    tm_motion_ref_t ref;
    memset(&ref, 0, sizeof ref);
    ref.name = "misread";
    ref.label = "walk";
    ref.fps = 12;
    ref.n_frames = MIS_FRAMES;
    ref.n_views = 2;
    ref.height = 1.15f;
    ref.yaw_deg = yaw;
    ref.joints = &mis_joints[0][0][0];
    ref.loop = -1;
    tm_motion_set_t set = { &ref, 1 };
    int f0 = 777;
    tm_sketch_skeleton_t sk;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk.joints[j][0] = 400 + 300 * mis_joints[f0][1][2 * j];
        sk.joints[j][1] = 300 + 300 * mis_joints[f0][1][2 * j + 1];
        sk.placed[j] = 1;
    }
    tm_moving_hint_view_guess_t g = tm_moving_hint_sketch_view(&sk);
    assert_int_equal(g.view, TM_MOVING_HINT_SKETCH_FRONT);
    assert_false(g.unsure);

    long used = tm_moving_hint_mark_misread(&ref, 1, mis_pool, (long)sizeof mis_pool);
    assert_int_equal(used, (long)sizeof mis_pool);
    assert_non_null(ref.misread);
    assert_int_equal(ref.misread[f0], 0);                                  /* front view: read right */
    assert_int_equal(ref.misread[MIS_FRAMES + f0], 1 + TM_MOVING_HINT_SKETCH_FRONT);
    tm_moving_match_t m;
    assert_int_equal(tm_moving_hint_match(&set, "walk", &sk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.view, 1);
    assert_int_equal(m.frame, f0);

    /* a pool too small leaves the clip unmarked */
    assert_int_equal(tm_moving_hint_mark_misread(&ref, 1, mis_pool, 10), 0);
    assert_null(ref.misread);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bone_scale),
        cmocka_unit_test(test_algorithm1_chain),
        cmocka_unit_test(test_match_finds_scaled_frame),
        cmocka_unit_test(test_match_scale_free),
        cmocka_unit_test(test_match_with_prev),
        cmocka_unit_test(test_match_bad_input),
        cmocka_unit_test(test_shared_walk_roundtrip),
        cmocka_unit_test(test_match_misread_view),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
