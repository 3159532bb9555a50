/* test_motion.c — motion preparation (app/io/motion_prep.c): projection at yaw
 * views, mirroring, resampling to the project frame rate, root trajectory,
 * bone lengths, with hand-computed values on synthetic motion; then sanity
 * checks on real capture (walking speed, heights) from ../shared/data and
 * Debian's assimp-testmodels. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/bvh.h"
#include "io/motion_prep.h"
#include "motion/skeleton.h"

static void assert_near(double got, double want, double tol, const char *what)
{
    if (fabs(got - want) > tol)
        fail_msg("%s: got %.6f, want %.6f (tol %g)", what, got, want, tol);
}

/* A standing figure facing +Z (left = +X), root at (0, 1, 0), metres. */
static void standing_pose(float *p)
{
    static const float xyz[TM_JOINT_COUNT][3] = {
        [TM_JOINT_ROOT] = { 0, 1.0f, 0 },
        [TM_JOINT_SPINE] = { 0, 1.3f, 0 },
        [TM_JOINT_NECK] = { 0, 1.5f, 0 },
        [TM_JOINT_HEAD] = { 0, 1.7f, 0.05f },
        [TM_JOINT_L_SHOULDER] = { 0.2f, 1.45f, 0 },
        [TM_JOINT_L_ELBOW] = { 0.2f, 1.15f, 0 },
        [TM_JOINT_L_WRIST] = { 0.2f, 0.9f, 0.1f },
        [TM_JOINT_R_SHOULDER] = { -0.2f, 1.45f, 0 },
        [TM_JOINT_R_ELBOW] = { -0.2f, 1.15f, 0 },
        [TM_JOINT_R_WRIST] = { -0.2f, 0.9f, 0 },
        [TM_JOINT_L_HIP] = { 0.1f, 0.95f, 0 },
        [TM_JOINT_L_KNEE] = { 0.1f, 0.5f, 0.05f },
        [TM_JOINT_L_ANKLE] = { 0.1f, 0.1f, 0 },
        [TM_JOINT_R_HIP] = { -0.1f, 0.95f, 0 },
        [TM_JOINT_R_KNEE] = { -0.1f, 0.5f, 0 },
        [TM_JOINT_R_ANKLE] = { -0.1f, 0.1f, 0 },
    };
    memcpy(p, xyz, sizeof xyz);
}

/* n samples at fps; sample i moves the whole figure forward (+Z) by
 * speed * i / fps and the left wrist up by i mm (an easy signal to follow). */
static void make_walker(tm_motion3d_t *m, int n, float fps, float speed)
{
    assert_int_equal(tm_motion3d_alloc(m, n), 0);
    m->fps = fps;
    snprintf(m->name, sizeof m->name, "synthetic");
    for (int i = 0; i < n; i++) {
        float *p = m->pos + (size_t)i * TM_JOINT_COUNT * 3;
        standing_pose(p);
        for (int j = 0; j < TM_JOINT_COUNT; j++)
            p[j * 3 + 2] += speed * (float)i / fps;
        p[TM_JOINT_L_WRIST * 3 + 1] += 0.001f * (float)i;
    }
}

/* Turns a motion about +Y by deg (facing +Z becomes facing yaw deg). */
static void turn_motion(tm_motion3d_t *m, float deg)
{
    float c = cosf(deg * (float)M_PI / 180), s = sinf(deg * (float)M_PI / 180);
    for (size_t i = 0; i < (size_t)m->n_frames * TM_JOINT_COUNT; i++) {
        float *p = m->pos + i * 3, x = p[0], z = p[2];
        p[0] = c * x + s * z;
        p[2] = -s * x + c * z;
    }
}

static void test_project_views(void **state)
{
    (void)state;
    float p[TM_JOINT_COUNT * 3], q[TM_JOINT_COUNT * 2];
    standing_pose(p);
    /* Front (0°): x = X, y = -Y; the left wrist is on screen right. */
    tm_motion_project(p, 0, q);
    assert_near(q[TM_JOINT_L_WRIST * 2], 0.2, 1e-6, "front x");
    assert_near(q[TM_JOINT_L_WRIST * 2 + 1], -0.9, 1e-6, "front y down");
    assert_near(q[TM_JOINT_HEAD * 2 + 1], -1.7, 1e-6, "head above");
    /* Side (90°): x = -Z; the head (z = 0.05, forward) is left of the neck:
     * the figure faces screen left. */
    tm_motion_project(p, 90, q);
    assert_near(q[TM_JOINT_HEAD * 2], -0.05, 1e-6, "side x");
    assert_near(q[TM_JOINT_L_WRIST * 2], -0.1, 1e-6, "side wrist");
    assert_near(q[TM_JOINT_L_SHOULDER * 2], 0.0, 1e-6, "shoulders overlap");
    /* Back (180°): x = -X. */
    tm_motion_project(p, 180, q);
    assert_near(q[TM_JOINT_L_WRIST * 2], -0.2, 1e-6, "back x");
    /* 270°: x = Z, facing right. */
    tm_motion_project(p, 270, q);
    assert_near(q[TM_JOINT_HEAD * 2], 0.05, 1e-6, "facing right");
    /* 45°: x = (X - Z) / sqrt 2. */
    tm_motion_project(p, 45, q);
    assert_near(q[TM_JOINT_L_WRIST * 2], (0.2 - 0.1) / sqrt(2.0), 1e-6, "45");
}

/* 120 fps to 12 fps: animation frame k is exactly mocap sample 10 k. */
static void test_resample_120_to_12(void **state)
{
    (void)state;
    tm_motion3d_t m;
    make_walker(&m, 121, 120.0f, 1.2f); /* 1 s */
    tm_motion_params_t par;
    tm_motion_params_default(&par);
    assert_near(par.fps, 12, 0, "default fps");
    assert_int_equal(par.n_views, 8);
    tm_clip2d_t c;
    char err[256];
    tm_clip_range_t r = { "walk", "w", 0.0f, -1.0f };
    assert_int_equal(tm_motion_prepare(&m, &r, &par, &c, err, sizeof err),
                     TM_MOTION_OK);
    assert_int_equal(c.n_frames, 13);
    assert_int_equal(c.n_views, 8);
    assert_string_equal(c.label, "walk");
    assert_string_equal(c.name, "w");
    assert_near(c.t1, 1.0, 1e-6, "t1");
    for (int k = 0; k < 13; k++) {
        /* Left wrist rose 1 mm per sample: 10 mm per animation frame,
         * relative to the root (the root does not move vertically). */
        const float *j = tm_clip2d_joints(&c, k, 0);
        assert_near(j[TM_JOINT_ROOT * 2], 0, 1e-6, "root-centred x");
        assert_near(j[TM_JOINT_ROOT * 2 + 1], 0, 1e-6, "root-centred y");
        assert_near(j[TM_JOINT_L_WRIST * 2 + 1], -(0.9 + 0.01 * k - 1.0), 1e-5,
                    "wrist y at frame k");
        /* Side view 90° (view 2): walking forward = moving screen left at
         * 1.2 m/s = 0.1 m per animation frame. */
        assert_near(c.root[(k * 8 + 2) * 2], -0.1 * k, 1e-5, "travel 90");
        assert_near(c.root[(k * 8 + 6) * 2], 0.1 * k, 1e-5, "travel 270");
        assert_near(c.root[(k * 8 + 0) * 2], 0.0, 1e-5, "front: no x travel");
    }
    float step[2];
    tm_clip2d_root_step(&c, 3, 2, step);
    assert_near(step[0], -0.1, 1e-5, "root step");
    assert_near(step[1], 0.0, 1e-6, "root step y");
    tm_clip2d_root_step(&c, 12, 2, step);
    assert_near(step[0], 0.0, 0, "no step after the last frame");
    /* View yaws every 45°. */
    for (int v = 0; v < 8; v++) assert_near(c.yaw_deg[v], 45.0 * v, 1e-5, "yaw");
    tm_clip2d_free(&c);

    /* A sub-range: 0.25 s to 0.75 s = samples 30..90 → 7 frames. */
    tm_clip_range_t r2 = { "walk", NULL, 0.25f, 0.75f };
    assert_int_equal(tm_motion_prepare(&m, &r2, &par, &c, err, sizeof err), 0);
    assert_int_equal(c.n_frames, 7);
    assert_string_equal(c.name, "synthetic@0.2");
    const float *j0 = tm_clip2d_joints(&c, 0, 0);
    assert_near(j0[TM_JOINT_L_WRIST * 2 + 1], -(0.9 + 0.030 - 1.0), 1e-5,
                "sample 30");
    const float *j6 = tm_clip2d_joints(&c, 6, 0);
    assert_near(j6[TM_JOINT_L_WRIST * 2 + 1], -(0.9 + 0.090 - 1.0), 1e-5,
                "sample 90");
    tm_clip2d_free(&c);
    tm_motion3d_free(&m);
}

/* 30 fps to 12 fps: frame k is at sample 2.5 k, so odd frames are halfway
 * between two samples; 120 fps to 7 fps interpolates at fractions. */
static void test_resample_interpolates(void **state)
{
    (void)state;
    tm_motion3d_t m;
    make_walker(&m, 31, 30.0f, 0.0f);
    tm_motion_params_t par = { 12.0f, 1, 0.0f };
    tm_clip2d_t c;
    char err[256];
    assert_int_equal(tm_motion_prepare(&m, NULL, &par, &c, err, sizeof err), 0);
    assert_int_equal(c.n_frames, 13);
    for (int k = 0; k < 13; k++) {
        const float *j = tm_clip2d_joints(&c, k, 0);
        assert_near(j[TM_JOINT_L_WRIST * 2 + 1], 0.1 - 0.001 * 2.5 * k, 1e-5,
                    "halfway samples");
    }
    tm_clip2d_free(&c);
    tm_motion3d_free(&m);

    make_walker(&m, 121, 120.0f, 0.0f);
    par.fps = 7.0f;
    assert_int_equal(tm_motion_prepare(&m, NULL, &par, &c, err, sizeof err), 0);
    assert_int_equal(c.n_frames, 8); /* t = 0, 1/7, ..., 7/7 */
    const float *j = tm_clip2d_joints(&c, 1, 0);
    /* sample 120/7 = 17.142857: 17 + 0.142857 → wrist y 0.9 + 0.0171429 */
    assert_near(j[TM_JOINT_L_WRIST * 2 + 1], -(0.9 + 0.0171429 - 1.0), 1e-5,
                "fractional sample");
    tm_clip2d_free(&c);

    /* tm_motion_sample directly, and clamping at both ends. */
    float p[TM_JOINT_COUNT * 3];
    tm_motion_sample(&m, 0.5 / 120.0, p);
    assert_near(p[TM_JOINT_L_WRIST * 3 + 1], 0.9005, 1e-6, "half sample");
    tm_motion_sample(&m, -1.0, p);
    assert_near(p[TM_JOINT_L_WRIST * 3 + 1], 0.9, 1e-6, "clamp low");
    tm_motion_sample(&m, 5.0, p);
    assert_near(p[TM_JOINT_L_WRIST * 3 + 1], 1.02, 1e-5, "clamp high");
    tm_motion3d_free(&m);
}

/* A figure facing +X walks along +X: alignment turns it to face +Z, so the
 * 90° view still shows it walking to the screen's left. */
static void test_alignment(void **state)
{
    (void)state;
    tm_motion3d_t m;
    make_walker(&m, 121, 120.0f, 1.2f);
    turn_motion(&m, 90.0f);
    assert_near(tm_motion_facing_yaw(&m, 0, 1), 90.0, 1e-3, "facing +X");
    tm_motion_params_t par = { 12.0f, 4, 0.0f };
    tm_clip2d_t c;
    char err[256];
    assert_int_equal(tm_motion_prepare(&m, NULL, &par, &c, err, sizeof err), 0);
    assert_near(c.root[(12 * 4 + 1) * 2], -1.2, 1e-4, "walks left at 90°");
    assert_near(c.root[(12 * 4 + 0) * 2], 0.0, 1e-4, "no x travel at 0°");
    /* Front view: left wrist on screen right of the root. */
    assert_near(tm_clip2d_joints(&c, 0, 0)[TM_JOINT_L_WRIST * 2], 0.2, 1e-4,
                "front left");
    tm_clip2d_free(&c);
    tm_motion3d_free(&m);
}

static void test_mirror_and_bones(void **state)
{
    (void)state;
    tm_motion3d_t m;
    make_walker(&m, 13, 12.0f, 1.2f);
    tm_motion_params_t par = { 12.0f, 8, 0.0f };
    tm_clip2d_t c, mc, mmc;
    char err[256];
    assert_int_equal(tm_motion_prepare(&m, NULL, &par, &c, err, sizeof err), 0);
    /* 3D bone lengths: shoulder-elbow 0.3, elbow-wrist sqrt(0.25²+0.1²) at
     * frame 0 (the wrist rises 1 mm a frame: mean over 13 frames). */
    int b_lel = TM_JOINT_L_ELBOW - 1, b_lwr = TM_JOINT_L_WRIST - 1;
    assert_near(c.bone_len3d[b_lel], 0.3, 1e-5, "upper arm 3D");
    double mean = 0;
    for (int k = 0; k < 13; k++)
        mean += sqrt(pow(0.25 - 0.001 * k, 2) + 0.01);
    assert_near(c.bone_len3d[b_lwr], mean / 13, 1e-5, "forearm 3D");
    /* 2D front view: the forearm's z does not show. */
    assert_near(c.bone_len2d[0][b_lwr], 0.25 - 0.006, 1e-5, "forearm 2D");
    /* Side view: the thigh (0.1, 0.45, 0.05 in front) shows sqrt(.45²+.05²). */
    assert_near(c.bone_len2d[2][TM_JOINT_L_KNEE - 1], sqrt(0.2025 + 0.0025),
                1e-5, "thigh side");
    /* Height of the standing figure: (leg 0.85... by the formula). */
    float p[TM_JOINT_COUNT * 3];
    standing_pose(p);
    assert_near(c.height, tm_skeleton_height(p, 3), 0.01, "height");

    assert_int_equal(tm_clip2d_mirror(&c, &mc), TM_MOTION_OK);
    assert_true(mc.mirrored);
    assert_string_equal(mc.name, "synthetic@0.0~m");
    assert_near(mc.yaw_deg[2], 270, 1e-4, "90 mirrors to 270");
    assert_near(mc.yaw_deg[0], 0, 1e-4, "front stays front");
    for (int k = 0; k < c.n_frames; k++)
        for (int v = 0; v < 8; v++) {
            const float *a = tm_clip2d_joints(&c, k, v);
            const float *b = tm_clip2d_joints(&mc, k, v);
            /* the mirrored right wrist is the original left one, x negated */
            assert_near(b[TM_JOINT_R_WRIST * 2], -a[TM_JOINT_L_WRIST * 2], 1e-6,
                        "mirror x");
            assert_near(b[TM_JOINT_R_WRIST * 2 + 1], a[TM_JOINT_L_WRIST * 2 + 1],
                        1e-6, "mirror y");
            assert_near(mc.root[(k * 8 + v) * 2], -c.root[(k * 8 + v) * 2],
                        1e-6, "mirror root");
        }
    assert_near(mc.bone_len3d[TM_JOINT_R_WRIST - 1], c.bone_len3d[b_lwr], 0,
                "bones swap sides");
    /* Mirroring twice gives the original back. */
    assert_int_equal(tm_clip2d_mirror(&mc, &mmc), TM_MOTION_OK);
    assert_false(mmc.mirrored);
    assert_memory_equal(mmc.joints, c.joints,
                        (size_t)c.n_frames * 8 * TM_JOINT_COUNT * 2 *
                            sizeof(float));
    tm_clip2d_free(&c);
    tm_clip2d_free(&mc);
    tm_clip2d_free(&mmc);
    tm_motion3d_free(&m);
}

static void test_errors(void **state)
{
    (void)state;
    tm_motion3d_t m;
    make_walker(&m, 13, 12.0f, 1.0f);
    tm_clip2d_t c;
    char err[256];
    tm_clip_range_t late = { "walk", NULL, 5.0f, 6.0f };
    assert_int_equal(tm_motion_prepare(&m, &late, NULL, &c, err, sizeof err),
                     TM_MOTION_ERR_RANGE);
    assert_non_null(strstr(err, "synthetic: time range"));
    assert_null(c.joints);
    tm_motion_params_t bad = { 12.0f, TM_MOTION_MAX_VIEWS + 1, 0 };
    assert_int_equal(tm_motion_prepare(&m, NULL, &bad, &c, err, sizeof err),
                     TM_MOTION_ERR_ARGUMENT);
    bad.n_views = 1;
    bad.fps = 0;
    assert_int_equal(tm_motion_prepare(&m, NULL, &bad, &c, err, sizeof err),
                     TM_MOTION_ERR_ARGUMENT);
    assert_int_equal(tm_clip2d_mirror(NULL, &c), TM_MOTION_ERR_ARGUMENT);
    tm_motion3d_free(&m);
}

/* ---- real capture ---------------------------------------------------------- */

/* Mean horizontal root speed over a clip, m/s, from the 90° view's root
 * path (a 12 fps clip; the side view shows the travel along the facing). */
static double clip_speed(const char *path, float t0, float t1, int is3d,
                         double *height)
{
    char err[TM_BVH_ERR_MAX];
    tm_motion3d_t m;
    tm_bvh_status_t st = is3d ? tm_tm3d_load(path, 30, &m, err, sizeof err)
                              : tm_bvh_load_motion(path, NULL, &m, err,
                                                   sizeof err);
    if (st) fail_msg("%s", err);
    tm_motion_params_t par;
    tm_motion_params_default(&par);
    tm_clip2d_t c;
    tm_clip_range_t r = { "walk", NULL, t0, t1 };
    if (tm_motion_prepare(&m, &r, &par, &c, err, sizeof err)) fail_msg("%s", err);
    /* Path length in 3D from two orthogonal views (0° gives X, 90° gives
     * -Z after alignment), frame by frame, so turns do not hide distance. */
    double dist = 0;
    for (int k = 0; k + 1 < c.n_frames; k++) {
        float s0[2], s2[2];
        tm_clip2d_root_step(&c, k, 0, s0);
        tm_clip2d_root_step(&c, k, 2, s2);
        dist += hypot(s0[0], s2[0]);
    }
    double speed = dist / (c.t1 - c.t0);
    if (height) *height = c.height;
    print_message("  %-40s %.1f-%.1f s: %.2f m/s, height %.2f m\n", m.name,
                  c.t0, c.t1, speed, c.height);
    tm_clip2d_free(&c);
    tm_motion3d_free(&m);
    return speed;
}

static void test_shared_walking_speed(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    static const char *const walks[] = {
        "mocap/cmu/02_01_walk.bvh",
        "mocap/bandai/dataset-1_walk_normal_001.bvh",
        "mocap/bandai/dataset-1_walk_normal_002.bvh",
        "mocap/bandai/dataset-1_walk-back_normal_001.bvh",
        "mocap/tracemove/walk.bvh",
    };
    for (size_t i = 0; i < sizeof walks / sizeof walks[0]; i++) {
        double h;
        double v = clip_speed(tm_test_shared_path(walks[i]), 0, -1, 0, &h);
        if (!(v > 0.8 && v < 1.6)) fail_msg("%s: %.2f m/s", walks[i], v);
        if (!(h > 1.4 && h < 2.0)) fail_msg("%s: height %.2f", walks[i], h);
    }
    /* Runs are faster than walks. */
    double run = clip_speed(tm_test_shared_path(
                                "mocap/bandai/dataset-1_run_normal_001.bvh"),
                            0, -1, 0, NULL);
    assert_true(run > 2.0 && run < 6.0);

    /* The planar files have no travel (root-centred) and give one view. */
    char err[TM_BVH_ERR_MAX];
    tm_motion3d_t m;
    if (tm_tm3d_load(tm_test_shared_path("mocap/tracemove/walk.3d"), 30, &m,
                     err, sizeof err))
        fail_msg("%s", err);
    tm_clip2d_t c;
    assert_int_equal(tm_motion_prepare(&m, NULL, NULL, &c, err, sizeof err), 0);
    assert_int_equal(c.n_views, 1);
    assert_true(c.planar);
    assert_int_equal(c.n_frames, (int)floor((228 / 30.0) * 12 + 1e-6) + 1);
    assert_near(c.root[(c.n_frames - 1) * 2], 0, 1e-6, "no travel");
    tm_clip2d_free(&c);
    tm_motion3d_free(&m);
}

/* Design §6: CMU 01_03 walks at about 0.8 m/s during 0-2.5 s. */
static void test_debian_walk_range(void **state)
{
    (void)state;
    const char *path = "/usr/share/assimp/models/BVH/01_03.bvh";
    FILE *f = fopen(path, "rb");
    if (!f) {
        print_message("skipped: assimp-testmodels is not installed\n");
        skip();
    }
    fclose(f);
    double h;
    double v = clip_speed(path, 0.0f, 2.5f, 0, &h);
    assert_true(v > 0.6 && v < 1.1);
    assert_true(h > 1.4 && h < 2.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_project_views),
        cmocka_unit_test(test_resample_120_to_12),
        cmocka_unit_test(test_resample_interpolates),
        cmocka_unit_test(test_alignment),
        cmocka_unit_test(test_mirror_and_bones),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_shared_walking_speed),
        cmocka_unit_test(test_debian_walk_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
