/* test_moving_blend.c — the fitted blend of the moving hint's predictors
 * (app/motion/moving_blend.c, applied in moving_follow.c): the solver
 * finds known coefficients in synthetic rows (with outliers, which a
 * least-squares fit would follow), keeps the captures' weight and the
 * seen step's ≥ 0 and falls back to the captures as they are when the data cannot decide;
 * the fit, on a set of three sources of one walk, gives the captures
 * their full weight where they predict exactly and leaves a label of one
 * source unfitted, which borrows the mean of two fitted labels' (the
 * pool) and nothing from one; the cursor shows the drawn pose for a blend of (0, 0),
 * the captures' own prediction for (1, 0), carries the seen step on no
 * faster than it was drawn whatever its coefficient, and past the fitted
 * frames goes back to the captures' prediction. */
#include "tm_test.h"

#include <math.h>
#include <string.h>

#include "motion/moving_hint.h"
#include "motion/skeleton.h"

static uint32_t g_seed = 12345u;
static float frand(void)   /* uniform in [−1, 1) */
{
    g_seed = g_seed * 1664525u + 1013904223u;
    return (float)((g_seed >> 8) & 0xffffff) / 8388608.0f - 1.0f;
}

static void test_solve_known(void **state)
{
    (void)state;
    enum { N = 600 };
    static float dm[N][2], dv[N][2], y[N][2];
    for (int i = 0; i < N; i++)
        for (int d = 0; d < 2; d++) {
            dm[i][d] = frand();
            dv[i][d] = frand();
            y[i][d] = 0.6f * dm[i][d] + 0.3f * dv[i][d] + 0.01f * frand();
            /* one row in ten far off: the mean distance shrugs it off */
            if (i % 10 == 0) y[i][d] += 5.0f;
        }
    float a, b;
    tm_moving_blend_solve((const float (*)[2])dm, (const float (*)[2])dv, (const float (*)[2])y, N, &a, &b);
    if (fabsf(a - 0.6f) > 0.03f || fabsf(b - 0.3f) > 0.03f)
        fail_msg("solve: a %.3f b %.3f, want 0.6 and 0.3", (double)a, (double)b);

    /* The truth runs against the captures: their weight stays 0 and the
     * seen step takes what it can. */
    for (int i = 0; i < N; i++)
        for (int d = 0; d < 2; d++) y[i][d] = -dm[i][d] + 0.5f * dv[i][d];
    tm_moving_blend_solve((const float (*)[2])dm, (const float (*)[2])dv, (const float (*)[2])y, N, &a, &b);
    assert_true(a >= 0.0f);
    if (a > 0.05f || fabsf(b - 0.5f) > 0.1f) fail_msg("backwards: a %.3f b %.3f", (double)a, (double)b);

    /* The truth runs against the seen step: its weight stays 0 and the
     * captures take what they can (a step reversed does not carry over
     * from one capture to another). */
    for (int i = 0; i < N; i++)
        for (int d = 0; d < 2; d++) y[i][d] = 0.7f * dm[i][d] - 0.4f * dv[i][d];
    tm_moving_blend_solve((const float (*)[2])dm, (const float (*)[2])dv, (const float (*)[2])y, N, &a, &b);
    assert_true(b >= 0.0f);
    if (fabsf(a - 0.7f) > 0.1f || b > 0.05f) fail_msg("step reversed: a %.3f b %.3f", (double)a, (double)b);

    /* Nothing moves: the captures as they are. */
    memset(dm, 0, sizeof dm);
    memset(dv, 0, sizeof dv);
    tm_moving_blend_solve((const float (*)[2])dm, (const float (*)[2])dv, (const float (*)[2])y, N, &a, &b);
    assert_true(isfinite(a) && isfinite(b));
    if (fabsf(a - 1.0f) > 1e-3f || fabsf(b) > 1e-3f) fail_msg("degenerate: a %.3f b %.3f", (double)a, (double)b);
}

/* ---- a walk of three sources ------------------------------------------------ */
/* A 2D walker seen from the side (one view, yaw 90): legs and arms swing
 * by sin of the phase, the arms against the legs. */
enum { NF = 60 };
static void walker(double ph, float *q)
{
#define P(j, x, y) (q[2 * (j)] = (float)(x), q[2 * (j) + 1] = (float)(y))
    P(TM_JOINT_ROOT, 0, 0);
    P(TM_JOINT_SPINE, 0, -0.25);
    P(TM_JOINT_NECK, 0, -0.5);
    P(TM_JOINT_HEAD, 0, -0.7);
    for (int s = 0; s < 2; s++) {
        double sw = (s ? -1 : 1) * 0.5 * sin(ph);
        int sh = s ? TM_JOINT_R_SHOULDER : TM_JOINT_L_SHOULDER, hip = s ? TM_JOINT_R_HIP : TM_JOINT_L_HIP;
        P(sh, 0.02 * (s ? -1 : 1), -0.48);
        P(sh + 1, q[2 * sh] - 0.25 * sin(sw), -0.48 + 0.25 * cos(sw));
        P(sh + 2, q[2 * (sh + 1)] - 0.25 * sin(sw * 1.3), q[2 * (sh + 1) + 1] + 0.25 * cos(sw * 1.3));
        P(hip, 0.03 * (s ? -1 : 1), 0.02);
        P(hip + 1, q[2 * hip] + 0.45 * sin(sw), 0.02 + 0.45 * cos(sw));
        P(hip + 2, q[2 * (hip + 1)] + 0.45 * sin(sw * 0.7), q[2 * (hip + 1) + 1] + 0.45 * cos(sw * 0.7));
    }
#undef P
}

typedef struct {
    float joints[4][NF][TM_JOINT_COUNT][2];
    float root[4][NF][2];
    float yaw;
    tm_motion_ref_t ref[4];
} walk_set_t;

static void walk_set_make(walk_set_t *w)
{
    static const char *const names[4] = { "srcA walk 0.0s-end", "srcB walk 0.0s-end", "srcC walk 0.0s-end",
                                          "solo jump 0.0s-end" };
    memset(w, 0, sizeof *w);
    w->yaw = 90;
    for (int c = 0; c < 4; c++) {
        for (int f = 0; f < NF; f++) walker(2.0 * M_PI * f / 15.0, &w->joints[c][f][0][0]);
        tm_motion_ref_t r = { names[c], c < 3 ? "walk" : "jump", 12, NF, 1, 0, 1.4f, &w->yaw,
                              &w->joints[c][0][0][0], &w->root[c][0][0], .measured = 0 };
        r.height = tm_skeleton_height(&w->joints[c][0][0][0], 2);
        w->ref[c] = r;
    }
    tm_moving_hint_measure_clips(w->ref, 4);
}

static void test_fit_sources(void **state)
{
    (void)state;
    static walk_set_t w;
    walk_set_make(&w);
    static tm_moving_blend_fit_t fit;
    tm_moving_blend_fit(&fit, w.ref, 4);
    /* Every source walks alike: the captures predict each exactly, so
     * they keep their whole weight and the seen step adds nothing. */
    for (int c = 0; c < 3; c++) {
        assert_int_equal(w.ref[c].blend_n, TM_MOVING_HINT_BLEND_K);
        for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
            if (fabsf(w.ref[c].blend[k][0] - 1.0f) > 0.05f || fabsf(w.ref[c].blend[k][1]) > 0.05f)
                fail_msg("clip %d frame %d: a %.3f b %.3f, want 1 and 0", c, k + 1, (double)w.ref[c].blend[k][0],
                         (double)w.ref[c].blend[k][1]);
    }
    /* one source: nothing to leave out, nothing fitted */
    assert_int_equal(w.ref[3].blend_n, 0);
    /* step by step gives the same */
    walk_set_make(&w);
    tm_moving_blend_fit_begin(&fit, w.ref, 4);
    int steps = 0;
    while (tm_moving_blend_fit_step(&fit)) steps++;
    assert_true(steps > TM_MOVING_HINT_BLEND_SAMPLES);
    assert_int_equal(w.ref[0].blend_n, TM_MOVING_HINT_BLEND_K);
}

/* Two fitted labels: the label of one source borrows the mean of their
 * coefficients; one fitted label lends nothing. */
static void test_pool_lent(void **state)
{
    (void)state;
    static tm_moving_blend_fit_t fit;
    memset(&fit, 0, sizeof fit);
    float pool[TM_MOVING_HINT_BLEND_K][2];
    /* no label fitted: the captures as they are */
    assert_int_equal(tm_moving_blend_pool(&fit, pool), 0);
    assert_true(pool[0][0] == 1.0f && pool[0][1] == 0.0f);
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++) {
        fit.pool_sum[k][0] = 1.0 + 0.4;   /* labels of a 1.0 and 0.4 */
        fit.pool_sum[k][1] = 0.0 + 0.6;   /* and of b 0.0 and 0.6    */
    }
    fit.pool_n = 2;
    assert_int_equal(tm_moving_blend_pool(&fit, pool), 2);
    assert_true(fabsf(pool[3][0] - 0.7f) < 1e-6f && fabsf(pool[3][1] - 0.3f) < 1e-6f);
    static walk_set_t w;
    walk_set_make(&w);
    w.ref[1].blend_n = TM_MOVING_HINT_BLEND_K;   /* fitted: left as it is */
    assert_int_equal(tm_moving_blend_lend(w.ref, 4, (const float (*)[2])pool), 3);
    assert_int_equal(w.ref[3].blend_n, TM_MOVING_HINT_BLEND_K);
    assert_true(w.ref[3].blend[2][0] == pool[2][0] && w.ref[3].blend[2][1] == pool[2][1]);
    assert_true(w.ref[1].blend[0][0] == 0.0f);

    /* the whole fit: walks of three sources and of three more, a jump of
     * one: the jump borrows the two walks' mean */
    static walk_set_t v;
    walk_set_make(&w);
    walk_set_make(&v);
    static tm_motion_ref_t refs[7];
    static const char *const names[3] = { "srcD stroll 0.0s-end", "srcE stroll 0.0s-end", "srcF stroll 0.0s-end" };
    for (int c = 0; c < 4; c++) refs[c] = w.ref[c];
    for (int c = 0; c < 3; c++) {
        /* a slower walk: a cycle of 21 frames */
        for (int f = 0; f < NF; f++) walker(2.0 * M_PI * f / 21.0, &v.joints[c][f][0][0]);
        refs[4 + c] = v.ref[c];
        refs[4 + c].name = names[c];
        refs[4 + c].label = "stroll";
    }
    tm_moving_hint_measure_clips(refs, 7);
    tm_moving_blend_fit(&fit, refs, 7);
    assert_int_equal(fit.pool_n, 2);
    assert_int_equal(refs[3].blend_n, TM_MOVING_HINT_BLEND_K);
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
        for (int d = 0; d < 2; d++) {
            float want = 0.5f * (refs[0].blend[k][d] + refs[4].blend[k][d]);
            if (fabsf(refs[3].blend[k][d] - want) > 1e-5f)
                fail_msg("lent frame %d coefficient %d: %.4f, want %.4f", k + 1, d, (double)refs[3].blend[k][d],
                         (double)want);
        }
}

/* The sketch of frame t (and t − 1) of clip c, 300 units per metre. */
static void sketch_of(const walk_set_t *w, int c, int t, tm_sketch_skeleton_t *sk)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk->joints[j][0] = 400 + 300 * w->joints[c][t][j][0];
        sk->joints[j][1] = 300 + 300 * w->joints[c][t][j][1];
        sk->placed[j] = 1;
    }
}

static float pose_dist(const tm_sketch_skeleton_t *a, const tm_sketch_skeleton_t *b)
{
    float e = 0;
    for (int j = 1; j < TM_JOINT_COUNT; j++)
        e += hypotf((a->joints[j][0] - a->joints[0][0]) - (b->joints[j][0] - b->joints[0][0]),
                    (a->joints[j][1] - a->joints[0][1]) - (b->joints[j][1] - b->joints[0][1]));
    return e / (TM_JOINT_COUNT - 1);
}

static void test_blend_applied(void **state)
{
    (void)state;
    static walk_set_t w;
    walk_set_make(&w);
    /* the set the figure is matched in: the walk of source B alone; the
     * figure: a slower walk (every other frame of A's), so the captures'
     * prediction and the drawn pose differ */
    tm_motion_set_t set = { &w.ref[1], 1 };
    tm_sketch_skeleton_t sk, pk;
    sketch_of(&w, 0, 21, &sk);
    sketch_of(&w, 0, 20, &pk);
    enum { N = 30 };
    static tm_sketch_skeleton_t raw[N], out[N];
    tm_moving_match_t m;
    assert_int_equal(tm_moving_hint_match2(&set, "walk", &sk, &pk, &m), TM_MOVING_HINT_OK);
    assert_int_equal(m.with_prev, 1);
    assert_int_equal(tm_moving_hint_predict(&set, &m, &sk, NULL, N, raw), N);
    float moved = pose_dist(&raw[1], &sk);
    assert_true(moved > 1.0f);
    /* (1, 0): the captures as they are */
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++) w.ref[1].blend[k][0] = 1, w.ref[1].blend[k][1] = 0;
    w.ref[1].blend_n = TM_MOVING_HINT_BLEND_K;
    assert_int_equal(tm_moving_hint_predict(&set, &m, &sk, NULL, N, out), N);
    for (int k = 0; k < N; k++) assert_true(pose_dist(&out[k], &raw[k]) < 1e-3f);
    /* (0, 0): still, over the fitted frames; then back to the captures */
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++) w.ref[1].blend[k][0] = 0;
    assert_int_equal(tm_moving_hint_predict(&set, &m, &sk, NULL, N, out), N);
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
        if (pose_dist(&out[k], &sk) > 1e-3f) fail_msg("frame %d moved %.3f units", k + 1, (double)pose_dist(&out[k], &sk));
    float d_mid = pose_dist(&out[12], &raw[12]), d_last = pose_dist(&out[N - 1], &raw[N - 1]);
    assert_true(pose_dist(&out[TM_MOVING_HINT_BLEND_K], &sk) > 0.0f);
    if (d_last > 1e-3f) fail_msg("frame %d: %.3f units from the captures' own pose", N, (double)d_last);
    assert_true(d_mid < pose_dist(&raw[12], &sk));
    /* however large the seen step's coefficient, it is carried on no
     * faster than it was drawn: frame k within k seen steps of the drawn
     * pose, joint by joint (the captures' weight 0) */
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++) w.ref[1].blend[k][1] = 1000.0f;
    assert_int_equal(tm_moving_hint_predict(&set, &m, &sk, NULL, TM_MOVING_HINT_BLEND_K, out), TM_MOVING_HINT_BLEND_K);
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
        for (int j = 1; j < TM_JOINT_COUNT; j++) {
            float dx = (out[k].joints[j][0] - out[k].joints[0][0]) - (sk.joints[j][0] - sk.joints[0][0]);
            float dy = (out[k].joints[j][1] - out[k].joints[0][1]) - (sk.joints[j][1] - sk.joints[0][1]);
            float sx = (sk.joints[j][0] - sk.joints[0][0]) - (pk.joints[j][0] - pk.joints[0][0]);
            float sy = (sk.joints[j][1] - sk.joints[0][1]) - (pk.joints[j][1] - pk.joints[0][1]);
            if (hypotf(dx, dy) > (float)(k + 1) * hypotf(sx, sy) + 1e-3f)
                fail_msg("frame %d joint %d moved %.3f, more than %d seen steps of %.3f", k + 1, j,
                         (double)hypotf(dx, dy), k + 1, (double)hypotf(sx, sy));
        }
    /* without the previous frame the blend does not apply */
    tm_moving_match_t m1;
    assert_int_equal(tm_moving_hint_match(&set, "walk", &sk, &m1), TM_MOVING_HINT_OK);
    assert_int_equal(tm_moving_hint_predict(&set, &m1, &sk, NULL, 2, out), 2);
    assert_true(pose_dist(&out[0], &sk) > 0.5f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_solve_known),
        cmocka_unit_test(test_fit_sources),
        cmocka_unit_test(test_pool_lent),
        cmocka_unit_test(test_blend_applied),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
