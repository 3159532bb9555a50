/* test_bvh.c — BVH and planar .3d import (app/io/bvh_*.c, joint_names.c,
 * tm3d.c), canonical mapping, units and up axis.  Forward kinematics is checked against positions
 * computed by hand; every bad-input class must give one line naming the
 * file and line; every clip in ../shared/data/mocap must import and map
 * (TM_NEED_SHARED_DATA), and Debian's assimp-testmodels CMU clips when
 * installed. */
#include "tm_test.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/bvh.h"
#include "io/motion_prep.h"
#include "motion/skeleton.h"

#define ERR_SIZE TM_BVH_ERR_MAX

static void assert_near(double got, double want, double tol, const char *what)
{
    if (fabs(got - want) > tol)
        fail_msg("%s: got %.6f, want %.6f (tol %g)", what, got, want, tol);
}

/* ---- forward kinematics on a tiny file ------------------------------------ */

/* Root with 6 channels, an arm whose rotations come in the non-trivial
 * order Xrot Zrot Yrot, and a hand with a position channel of its own. */
static const char tiny_bvh[] =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "  JOINT Arm\n"
    "  {\n"
    "    OFFSET 0 1 0\n"
    "    CHANNELS 3 Xrotation Zrotation Yrotation\n"
    "    JOINT Hand\n"
    "    {\n"
    "      OFFSET 1 0 0\n"
    "      CHANNELS 4 Yposition Xrotation Zrotation Yrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 0 1\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.5\n"
    "0 0 0 0 0 0  0 0 0  0 0 0 0\n"
    "10 20 30 90 0 0  90 90 0  5 0 90 0\n";

static void test_fk_tiny(void **state)
{
    (void)state;
    char err[ERR_SIZE];
    tm_bvh_t b;
    assert_int_equal(tm_bvh_parse(&b, tiny_bvh, strlen(tiny_bvh), "tiny.bvh",
                                  err, sizeof err), TM_BVH_OK);
    assert_int_equal(b.n_joints, 3);
    assert_int_equal(b.n_channels, 13);
    assert_int_equal(b.n_frames, 2);
    assert_int_equal(b.joints[2].first_channel, 9);
    assert_int_equal(b.joints[1].channel[0], TM_BVH_XROT);
    assert_int_equal(b.joints[1].channel[1], TM_BVH_ZROT);
    assert_int_equal(b.joints[2].channel[0], TM_BVH_YPOS);
    assert_near(b.frame_time, 0.5, 1e-12, "frame time");
    assert_int_equal(tm_bvh_find_joint(&b, "Hand"), 2);

    float pos[9], end[9];
    /* Frame 0: position channels (all 0) replace the offsets where given:
     * root (0,0,0), arm (0,1,0), hand (1,1,0), hand tip (1,1,1). */
    tm_bvh_pose(&b, 0, pos, end);
    const float want0[9] = { 0, 0, 0, 0, 1, 0, 1, 1, 0 };
    for (int i = 0; i < 9; i++) assert_near(pos[i], want0[i], 1e-5, "frame 0");
    assert_near(end[6], 1, 1e-5, "tip x");
    assert_near(end[7], 1, 1e-5, "tip y");
    assert_near(end[8], 1, 1e-5, "tip z");

    /* Frame 1, by hand (Rz90: (x,y,z) -> (-y,x,z); Rx90: -> (x,-z,y)):
     * root R = Rz90 at (10,20,30);
     * arm = root + Rz90 (0,1,0) = (9,20,30); arm R = Rz90 · Rx90 · Rz90;
     * hand t = (1,5,0) (Y replaced by its channel):
     *   Rz90 (1,5,0) = (-5,1,0); Rx90 -> (-5,0,1); Rz90 -> (0,-5,1)
     *   hand = (9,15,31);
     * tip (0,0,1) through hand Rz90, arm Rz90, Rx90, root Rz90:
     *   (0,0,1) (0,0,1) (0,-1,0) (1,0,0)  -> tip = (10,15,31).
     * (Applying the arm's rotations in the opposite order would put the
     * hand at (8,20,35).) */
    tm_bvh_pose(&b, 1, pos, end);
    const float want1[9] = { 10, 20, 30, 9, 20, 30, 9, 15, 31 };
    for (int i = 0; i < 9; i++) assert_near(pos[i], want1[i], 1e-4, "frame 1");
    assert_near(end[6], 10, 1e-4, "tip x");
    assert_near(end[7], 15, 1e-4, "tip y");
    assert_near(end[8], 31, 1e-4, "tip z");
    /* Joints without an End Site report themselves as their end. */
    assert_near(end[3], 9, 1e-4, "arm end");
    /* Out-of-range frames clamp. */
    tm_bvh_pose(&b, 99, pos, NULL);
    assert_near(pos[8], 31, 1e-4, "clamped");
    tm_bvh_free(&b);
}

/* ---- bad input: one line naming file and line ------------------------------- */

typedef struct {
    const char *what;
    const char *text;
    tm_bvh_status_t status;
    int line;
    const char *needle;
} bad_case_t;

#define HDR "HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n" \
            "  CHANNELS 3 Xrotation Yrotation Zrotation\n"
#define END_SITE "  End Site\n  {\n    OFFSET 0 1 0\n  }\n"
#define ONE_JOINT HDR END_SITE "}\n"

static const bad_case_t bad_cases[] = {
    { "empty", "", TM_BVH_ERR_TRUNCATED, 1, "empty file" },
    { "not bvh", "hello world\n", TM_BVH_ERR_SYNTAX, 1, "HIERARCHY" },
    { "missing brace", "HIERARCHY\nROOT a\n  OFFSET 0 0 0\n",
      TM_BVH_ERR_SYNTAX, 3, "expected '{'" },
    { "truncated hierarchy", HDR, TM_BVH_ERR_TRUNCATED, 5, "missing '}'" },
    { "unclosed before MOTION", HDR "MOTION\nFrames: 1\n",
      TM_BVH_ERR_SYNTAX, 6, "missing '}'" },
    { "extra brace", ONE_JOINT "}\nMOTION\n", TM_BVH_ERR_SYNTAX, 11,
      "unmatched" },
    { "no offset", "HIERARCHY\nROOT a\n{\n CHANNELS 1 Xrotation\n}\n",
      TM_BVH_ERR_SYNTAX, 5, "no OFFSET" },
    { "short offset", "HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}\n",
      TM_BVH_ERR_SYNTAX, 5, "OFFSET needs 3 numbers" },
    { "inf offset", "HIERARCHY\nROOT a\n{\n OFFSET 0 inf 0\n}\n",
      TM_BVH_ERR_VALUE, 4, "not a finite number" },
    { "unknown channel", "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n"
      " CHANNELS 2 Xrotation Wrotation\n}\n", TM_BVH_ERR_SYNTAX, 5,
      "unknown channel" },
    { "too many channels", "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n"
      " CHANNELS 13\n}\n", TM_BVH_ERR_LIMIT, 5, "13 channels" },
    { "no channels", "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n}\nMOTION\n",
      TM_BVH_ERR_COUNT, 5, "no CHANNELS" },
    { "missing MOTION", ONE_JOINT, TM_BVH_ERR_TRUNCATED, 10, "MOTION" },
    { "two roots", ONE_JOINT "ROOT b\n", TM_BVH_ERR_SYNTAX, 11,
      "second ROOT" },
    { "frames not a number", ONE_JOINT "MOTION\nFrames: many\n",
      TM_BVH_ERR_SYNTAX, 12, "whole number" },
    { "frames absurd", ONE_JOINT "MOTION\nFrames: 2000000\n",
      TM_BVH_ERR_LIMIT, 12, "above the limit" },
    { "frames zero", ONE_JOINT "MOTION\nFrames: 0\nFrame Time: 0.1\n",
      TM_BVH_ERR_COUNT, 12, "at least 1" },
    { "frame time zero", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: 0\n",
      TM_BVH_ERR_VALUE, 13, "Frame Time" },
    { "frame time nan", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: nan\n",
      TM_BVH_ERR_VALUE, 13, "Frame Time" },
    { "wrong count", ONE_JOINT "MOTION\nFrames: 2\nFrame Time: 0.1\n"
      "1 2 3\n4 5\n", TM_BVH_ERR_COUNT, 15,
      "frame 1 has 2 values, expected 3" },
    { "too many values", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: 0.1\n"
      "1 2 3 4\n", TM_BVH_ERR_COUNT, 14, "frame 0 has 4 values, expected 3" },
    { "nan value", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: 0.1\n"
      "1 nan 3\n", TM_BVH_ERR_VALUE, 14, "not a finite number" },
    { "huge value", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: 0.1\n"
      "1 1e300 3\n", TM_BVH_ERR_VALUE, 14, "value 2 '1e300' is out of range (beyond ±1e30)" },
    { "3e38 value", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: 0.1\n"
      "1 3e38 3\n", TM_BVH_ERR_VALUE, 14, "value 2 '3e38' is out of range (beyond ±1e30)" },
    { "word value", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: 0.1\n"
      "1 x 3\n", TM_BVH_ERR_VALUE, 14, "not a number" },
    { "truncated motion", ONE_JOINT "MOTION\nFrames: 5\nFrame Time: 0.1\n"
      "1 2 3\n4 5 6\n", TM_BVH_ERR_TRUNCATED, 15,
      "file ends after 2 of 5 frames" },
    { "junk after frames", ONE_JOINT "MOTION\nFrames: 1\nFrame Time: 0.1\n"
      "1 2 3\nthe end\n", TM_BVH_ERR_COUNT, 15, "after the 1 frames" },
    { "junk after frame time", ONE_JOINT "MOTION\nFrames: 1\n"
      "Frame Time: 0.1 x\n1 2 3\n", TM_BVH_ERR_SYNTAX, 13,
      "after the frame time" },
    { "bad end site", HDR "  End Sight\n", TM_BVH_ERR_SYNTAX, 6,
      "End Site" },
};

static void check_one_line_error(const char *err, const char *file, int line,
                                 const char *needle, const char *what)
{
    char prefix[64];
    snprintf(prefix, sizeof prefix, "%s:%d: ", file, line);
    if (strncmp(err, prefix, strlen(prefix)) != 0)
        fail_msg("%s: message '%s' does not start with '%s'", what, err,
                 prefix);
    if (!strstr(err, needle))
        fail_msg("%s: message '%s' lacks '%s'", what, err, needle);
    if (strchr(err, '\n')) fail_msg("%s: message has a newline", what);
}

static void test_bad_inputs(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const bad_case_t *c = &bad_cases[i];
        char err[ERR_SIZE] = "";
        tm_bvh_t b;
        tm_bvh_status_t st = tm_bvh_parse(&b, c->text, strlen(c->text),
                                          "bad.bvh", err, sizeof err);
        if (st != c->status)
            fail_msg("%s: status %s, want %s (%s)", c->what,
                     tm_bvh_status_text(st), tm_bvh_status_text(c->status),
                     err);
        check_one_line_error(err, "bad.bvh", c->line, c->needle, c->what);
        assert_null(b.joints); /* left empty on failure */
        assert_null(b.values);
        tm_bvh_free(&b);
    }
}

/* A buffer that is not NUL-terminated, cut at every length: never a crash,
 * never a read past the end (ASan in the fuzz build checks the latter). */
static void test_truncation_sweep(void **state)
{
    (void)state;
    size_t n = strlen(tiny_bvh);
    for (size_t len = 0; len < n; len++) {
        char *copy = malloc(len ? len : 1);
        assert_non_null(copy);
        memcpy(copy, tiny_bvh, len);
        char err[ERR_SIZE] = "";
        tm_bvh_t b;
        tm_bvh_status_t st = tm_bvh_parse(&b, copy, len, "cut.bvh", err,
                                          sizeof err);
        /* Only a cut inside the last line's trailing newline can succeed. */
        if (st == TM_BVH_OK) assert_true(len >= n - 1);
        else assert_true(strncmp(err, "cut.bvh:", 8) == 0);
        tm_bvh_free(&b);
        free(copy);
    }
}

static void test_limits(void **state)
{
    (void)state;
    char err[ERR_SIZE];
    tm_bvh_t b;
    /* Nesting deeper than TM_BVH_MAX_DEPTH: refused at the joint's line. */
    size_t cap = 64 * 1024;
    char *s = malloc(cap);
    assert_non_null(s);
    size_t n = (size_t)snprintf(s, cap, "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n"
                                "CHANNELS 1 Xrotation\n");
    for (int d = 1; d < 80; d++)
        n += (size_t)snprintf(s + n, cap - n, "JOINT j%d\n{\nOFFSET 0 1 0\n", d);
    assert_int_equal(tm_bvh_parse(&b, s, n, "deep.bvh", err, sizeof err),
                     TM_BVH_ERR_LIMIT);
    /* j64 is depth 65; its JOINT keyword is on line 6 + 3 * 63. */
    check_one_line_error(err, "deep.bvh", 6 + 3 * 63, "nested deeper than 64",
                         "deep");

    /* More than TM_BVH_MAX_JOINTS joints. */
    cap = 1 << 20;
    s = realloc(s, cap);
    assert_non_null(s);
    n = (size_t)snprintf(s, cap, "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n"
                         "CHANNELS 1 Xrotation\n");
    for (int k = 1; k <= TM_BVH_MAX_JOINTS; k++)
        n += (size_t)snprintf(s + n, cap - n, "JOINT j%d\n{\nOFFSET 0 1 0\n}\n",
                              k);
    assert_int_equal(tm_bvh_parse(&b, s, n, "wide.bvh", err, sizeof err),
                     TM_BVH_ERR_LIMIT);
    check_one_line_error(err, "wide.bvh", 6 + 4 * (TM_BVH_MAX_JOINTS - 1),
                         "more than 512 joints", "wide");

    /* A line longer than TM_BVH_MAX_LINE. */
    cap = TM_BVH_MAX_LINE + 64;
    s = realloc(s, cap);
    assert_non_null(s);
    memcpy(s, "HIERARCHY\n", 10);
    memset(s + 10, 'x', cap - 10);
    assert_int_equal(tm_bvh_parse(&b, s, cap, "long.bvh", err, sizeof err),
                     TM_BVH_ERR_LIMIT);
    check_one_line_error(err, "long.bvh", 2, "longer than", "long line");

    /* A NUL byte. */
    static const char nul[] = "HIERARCHY\nROOT a\0{\n";
    assert_int_equal(tm_bvh_parse(&b, nul, sizeof nul - 1, "nul.bvh", err,
                                  sizeof err), TM_BVH_ERR_SYNTAX);
    check_one_line_error(err, "nul.bvh", 2, "NUL", "nul");

    /* A header claiming many frames over a few bytes does not allocate for
     * the claim, and says where the file ends. */
    static const char few[] = ONE_JOINT "MOTION\nFrames: 999999\n"
                              "Frame Time: 0.1\n1 2 3\n";
    assert_int_equal(tm_bvh_parse(&b, few, sizeof few - 1, "few.bvh", err,
                                  sizeof err), TM_BVH_ERR_TRUNCATED);
    check_one_line_error(err, "few.bvh", 14, "after 1 of 999999", "few");
    free(s);

    /* One complete extra frame (as in assimp's Boxing_Toes.bvh) is accepted
     * and counted, not used. */
    static const char extra[] = ONE_JOINT "MOTION\nFrames: 1\n"
                                "Frame Time: 0.1\n1 2 3\n4 5 6\n";
    assert_int_equal(tm_bvh_parse(&b, extra, sizeof extra - 1, "x.bvh", err,
                                  sizeof err), TM_BVH_OK);
    assert_int_equal(b.n_frames, 1);
    assert_int_equal(b.extra_frames, 1);
    tm_bvh_free(&b);

    /* A file that cannot be opened. */
    assert_int_equal(tm_bvh_load(&b, "/nonexistent/x.bvh", err, sizeof err),
                     TM_BVH_ERR_IO);
    assert_non_null(strstr(err, "/nonexistent/x.bvh: cannot open"));
}

/* ---- mapping on synthetic humanoids ---------------------------------------- */

enum { N_ROOT, N_LHIP, N_LKNEE, N_LANKLE, N_RHIP, N_RKNEE, N_RANKLE, N_SPINE,
       N_CHEST, N_NECK, N_HEAD, N_LCOL, N_LSH, N_LEL, N_LWR, N_RCOL, N_RSH,
       N_REL, N_RWR, N_NAMES };

/* A humanoid in cm, standing, facing +Z, one frame of zeros. */
static char *humanoid_bvh(const char *const names[N_NAMES])
{
    size_t cap = 16384, n = 0;
    char *s = malloc(cap);
    if (!s) return NULL;
#define P(...) n += (size_t)snprintf(s + n, cap - n, __VA_ARGS__)
#define J(id, x, y, z) P("JOINT %s\n{\nOFFSET %d %d %d\nCHANNELS 3 Zrotation " \
                         "Yrotation Xrotation\n", names[id], x, y, z)
#define E(x, y, z) P("End Site\n{\nOFFSET %d %d %d\n}\n", x, y, z)
    P("HIERARCHY\nROOT %s\n{\nOFFSET 0 100 0\nCHANNELS 6 Xposition "
      "Yposition Zposition Zrotation Yrotation Xrotation\n", names[N_ROOT]);
    J(N_LHIP, 10, -5, 0); J(N_LKNEE, 0, -45, 0); J(N_LANKLE, 0, -45, 0);
    E(0, -5, 10); P("}\n}\n}\n");
    J(N_RHIP, -10, -5, 0); J(N_RKNEE, 0, -45, 0); J(N_RANKLE, 0, -45, 0);
    E(0, -5, 10); P("}\n}\n}\n");
    J(N_SPINE, 0, 10, 0); J(N_CHEST, 0, 20, 0);
    J(N_NECK, 0, 20, 0); J(N_HEAD, 0, 10, 0); E(0, 15, 0); P("}\n}\n");
    J(N_LCOL, 5, 15, 0); J(N_LSH, 12, 0, 0); J(N_LEL, 28, 0, 0);
    J(N_LWR, 25, 0, 0); E(8, 0, 0); P("}\n}\n}\n}\n");
    J(N_RCOL, -5, 15, 0); J(N_RSH, -12, 0, 0); J(N_REL, -28, 0, 0);
    J(N_RWR, -25, 0, 0); E(-8, 0, 0); P("}\n}\n}\n}\n");
    P("}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.0083333\n");
    int channels = 6 + 3 * (N_NAMES - 1);
    for (int i = 0; i < channels; i++) P("0 ");
    P("\n");
#undef P
#undef J
#undef E
    return s;
}

static void check_mapping(const char *const names[N_NAMES], const char *file)
{
    char *text = humanoid_bvh(names);
    assert_non_null(text);
    char err[ERR_SIZE];
    tm_bvh_t b;
    if (tm_bvh_parse(&b, text, strlen(text), file, err, sizeof err))
        fail_msg("%s", err);
    tm_bvh_map_t map;
    if (tm_bvh_map(&b, &map, file, err, sizeof err)) fail_msg("%s", err);
    static const struct { tm_joint_t j; int n; } want[] = {
        { TM_JOINT_ROOT, N_ROOT }, { TM_JOINT_SPINE, N_CHEST },
        { TM_JOINT_NECK, N_NECK }, { TM_JOINT_HEAD, N_HEAD },
        { TM_JOINT_L_SHOULDER, N_LSH }, { TM_JOINT_L_ELBOW, N_LEL },
        { TM_JOINT_L_WRIST, N_LWR }, { TM_JOINT_R_SHOULDER, N_RSH },
        { TM_JOINT_R_ELBOW, N_REL }, { TM_JOINT_R_WRIST, N_RWR },
        { TM_JOINT_L_HIP, N_LHIP }, { TM_JOINT_L_KNEE, N_LKNEE },
        { TM_JOINT_L_ANKLE, N_LANKLE }, { TM_JOINT_R_HIP, N_RHIP },
        { TM_JOINT_R_KNEE, N_RKNEE }, { TM_JOINT_R_ANKLE, N_RANKLE },
    };
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        int k = map.joint[want[i].j];
        if (k < 0 || strcmp(b.joints[k].name, names[want[i].n]) != 0)
            fail_msg("%s: %s mapped to '%s', want '%s'", file,
                     tm_skeleton_joint_id(want[i].j),
                     k >= 0 ? b.joints[k].name : "(none)", names[want[i].n]);
    }
    /* Units: this body is in cm; head centre = neck + 10 + 15/2. */
    tm_motion3d_t m;
    if (tm_bvh_to_motion(&b, NULL, file, &m, err, sizeof err))
        fail_msg("%s", err);
    assert_near(m.unit_scale, 0.01, 1e-6, "cm detected");
        /* The root's zero position channels replace its offset (0,100,0). */
    assert_near(m.pos[TM_JOINT_HEAD * 3 + 1], 0.675, 1e-4, "head centre y");
    assert_near(m.pos[TM_JOINT_L_WRIST * 3 + 0], 0.70, 1e-4, "left is +x");
    tm_motion3d_free(&m);
    tm_bvh_free(&b);
    free(text);
}

static void test_map_conventions(void **state)
{
    (void)state;
    static const char *const motionbuilder[N_NAMES] = {
        "Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg",
        "RightFoot", "LowerBack", "Spine1", "Neck", "Head", "LeftShoulder",
        "LeftArm", "LeftForeArm", "LeftHand", "RightShoulder", "RightArm",
        "RightForeArm", "RightHand" };
    static const char *const max3ds[N_NAMES] = {
        "Hips", "LeftHip", "LeftKnee", "LeftAnkle", "RightHip", "RightKnee",
        "RightAnkle", "lowerback", "Chest2", "lowerneck", "Head",
        "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist",
        "RightCollar", "RightShoulder", "RightElbow", "RightWrist" };
    static const char *const daz[N_NAMES] = {
        "hip", "lThigh", "lShin", "lFoot", "rThigh", "rShin", "rFoot",
        "abdomen", "chest", "neck", "head", "lCollar", "lShldr", "lForeArm",
        "lHand", "rCollar", "rShldr", "rForeArm", "rHand" };
    static const char *const bandai[N_NAMES] = {
        "Hips", "UpperLeg_L", "LowerLeg_L", "Foot_L", "UpperLeg_R",
        "LowerLeg_R", "Foot_R", "Spine", "Chest", "Neck", "Head",
        "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", "Shoulder_R",
        "UpperArm_R", "LowerArm_R", "Hand_R" };
    static const char *const iclone[N_NAMES] = {
        "CC_Base_Hip", "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot",
        "CC_Base_R_Thigh", "CC_Base_R_Calf", "CC_Base_R_Foot",
        "CC_Base_Waist", "CC_Base_Spine02", "CC_Base_NeckTwist01",
        "CC_Base_Head", "CC_Base_L_Clavicle", "CC_Base_L_Upperarm",
        "CC_Base_L_Forearm", "CC_Base_L_Hand", "CC_Base_R_Clavicle",
        "CC_Base_R_Upperarm", "CC_Base_R_Forearm", "CC_Base_R_Hand" };
    static const char *const mixamo[N_NAMES] = {
        "mixamorig:Hips", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg",
        "mixamorig:LeftFoot", "mixamorig:RightUpLeg", "mixamorig:RightLeg",
        "mixamorig:RightFoot", "mixamorig:Spine", "mixamorig:Spine2",
        "mixamorig:Neck", "mixamorig:Head", "mixamorig:LeftShoulder",
        "mixamorig:LeftArm", "mixamorig:LeftForeArm", "mixamorig:LeftHand",
        "mixamorig:RightShoulder", "mixamorig:RightArm",
        "mixamorig:RightForeArm", "mixamorig:RightHand" };
    check_mapping(motionbuilder, "mb.bvh");
    check_mapping(max3ds, "3dsmax.bvh");
    check_mapping(daz, "daz.bvh");
    check_mapping(bandai, "bandai.bvh");
    check_mapping(iclone, "iclone.bvh");
    check_mapping(mixamo, "mixamo.bvh");
}

static void test_map_missing(void **state)
{
    (void)state;
    static const char *const names[N_NAMES] = {
        "Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg",
        "RightFoot", "LowerBack", "Spine1", "Neck", "Head", "LeftShoulder",
        "LeftArm", "LeftElbowTwist", "LeftPalm", "RightShoulder", "RightArm",
        "RightForeArm", "RightHand" };
    char *text = humanoid_bvh(names);
    char err[ERR_SIZE];
    tm_bvh_t b;
    assert_int_equal(tm_bvh_parse(&b, text, strlen(text), "odd.bvh", err,
                                  sizeof err), TM_BVH_OK);
    tm_motion3d_t m;
    assert_int_equal(tm_bvh_to_motion(&b, NULL, "odd.bvh", &m, err,
                                      sizeof err), TM_BVH_ERR_MAPPING);
    assert_non_null(strstr(err, "odd.bvh: "));
    assert_non_null(strstr(err, "left elbow, left wrist"));
    assert_null(strstr(err, "right"));
    assert_null(strchr(err, '\n'));
    assert_null(m.pos);
    tm_bvh_free(&b);
    free(text);
}

static void test_units_override_and_up_axis(void **state)
{
    (void)state;
    static const char *const names[N_NAMES] = {
        "Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg",
        "RightFoot", "LowerBack", "Spine1", "Neck", "Head", "LeftShoulder",
        "LeftArm", "LeftForeArm", "LeftHand", "RightShoulder", "RightArm",
        "RightForeArm", "RightHand" };
    char *text = humanoid_bvh(names);
    /* Lay the body on its back (Z up) by rotating the root -90° about X:
     * the importer must stand it up again. */
    char *motion = strstr(text, "Frame Time: 0.0083333\n");
    assert_non_null(motion);
    motion += strlen("Frame Time: 0.0083333\n");
    size_t used = (size_t)(motion - text), cap = strlen(text) + 16;
    text = realloc(text, cap);
    assert_non_null(text);
    size_t n = used + (size_t)snprintf(text + used, cap - used, "0 0 0 0 0 -90");
    for (int i = 6; i < 6 + 3 * (N_NAMES - 1); i++)
        n += (size_t)snprintf(text + n, cap - n, " 0");
    snprintf(text + n, cap - n, "\n");
    char err[ERR_SIZE];
    tm_bvh_t b;
    assert_int_equal(tm_bvh_parse(&b, text, strlen(text), "lying.bvh", err,
                                  sizeof err), TM_BVH_OK);
    tm_motion3d_t m;
    tm_bvh_options_t opt = { 0.02f };
    assert_int_equal(tm_bvh_to_motion(&b, &opt, "lying.bvh", &m, err,
                                      sizeof err), TM_BVH_OK);
    assert_near(m.unit_scale, 0.02, 1e-7, "explicit scale");
    /* Root offset (0,100,0) is replaced by its zero position channels; the
     * head is 67.5 cm above the root, so 1.35 m at 0.02 m/unit. */
    assert_near(m.pos[TM_JOINT_HEAD * 3 + 1] - m.pos[1], 1.35, 1e-4, "up");
    assert_near(m.pos[TM_JOINT_L_WRIST * 3 + 0], 1.40, 1e-4, "left +x");
    tm_motion3d_free(&m);

    /* A body of implausible size is refused with a clear message. */
    opt.unit_scale = 0.0f;
    float save = b.joints[0].offset[1];
    for (int i = 0; i < b.n_joints; i++)
        for (int c = 0; c < 3; c++) b.joints[i].offset[c] *= 1000.0f;
    assert_int_equal(tm_bvh_to_motion(&b, &opt, "giant.bvh", &m, err,
                                      sizeof err), TM_BVH_ERR_UNITS);
    assert_non_null(strstr(err, "giant.bvh: body height"));
    (void)save;
    tm_bvh_free(&b);
    free(text);
}

/* ---- the planar .3d format ------------------------------------------------ */

static void test_tm3d_small(void **state)
{
    (void)state;
    /* Node k (1-based) at x = k, y = 100 - k (y up, head top node 6 high). */
    char text[4096];
    size_t n = 0;
    for (int f = 0; f < 2; f++) {
        for (int k = 1; k <= TM_TM3D_NODES; k++)
            n += (size_t)snprintf(text + n, sizeof text - n, "%d %d 0 ", k + f,
                                  k <= 6 ? 10 * k : -10 * k);
        n += (size_t)snprintf(text + n, sizeof text - n, "\n");
    }
    tm_motion3d_t m;
    char err[ERR_SIZE];
    assert_int_equal(tm_tm3d_parse(text, n, "w.3d", 0.0f, &m, err, sizeof err),
                     TM_BVH_OK);
    assert_int_equal(m.n_frames, 2);
    assert_true(m.planar);
    assert_near(m.fps, 30.0, 1e-6, "default fps");
    float s = m.unit_scale;
    assert_near(m.pos[TM_JOINT_L_ELBOW * 3 + 0], 9 * s, 1e-5, "node 9");
    assert_near(m.pos[TM_JOINT_R_WRIST * 3 + 0], 15 * s, 1e-5, "node 15");
    assert_near(m.pos[TM_JOINT_R_ANKLE * 3 + 0], 24 * s, 1e-5, "node 24");
    assert_near(m.pos[TM_JOINT_HEAD * 3 + 0], 5.5 * s, 1e-5, "nodes 5,6");
    assert_near(m.pos[TM_JOINT_HEAD * 3 + 1], 55 * s, 1e-5, "head y up");
    assert_near(tm_skeleton_height(m.pos, 3), TM_MOTION_NOMINAL_HEIGHT, 0.2,
                "nominal height");
    tm_motion3d_free(&m);

    /* Bad lines. */
    static const char short_line[] = "1 2 3\n";
    assert_int_equal(tm_tm3d_parse(short_line, sizeof short_line - 1, "s.3d",
                                   30, &m, err, sizeof err), TM_BVH_ERR_COUNT);
    check_one_line_error(err, "s.3d", 1, "has 3 values, expected 78", "3d");
    char bad[4096];
    memcpy(bad, text, n);
    memcpy(bad + n - 3, "nan\n", 4);  /* last value of line 2 */
    assert_int_equal(tm_tm3d_parse(bad, n + 1, "n.3d", 30, &m, err, sizeof err),
                     TM_BVH_ERR_VALUE);
    check_one_line_error(err, "n.3d", 2, "not a finite number", "3d nan");
    assert_int_equal(tm_tm3d_parse("", 0, "e.3d", 30, &m, err, sizeof err),
                     TM_BVH_ERR_TRUNCATED);
}

/* ---- real data -------------------------------------------------------------- */

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

static int is_3d_name(const char *s)
{
    return strstr(s, ".3d") != NULL && !ends_with(s, ".png");
}

static void import_check(const char *path, int *count)
{
    char err[ERR_SIZE];
    tm_motion3d_t m;
    tm_bvh_status_t st = is_3d_name(path)
                             ? tm_tm3d_load(path, TM_TM3D_DEFAULT_FPS, &m, err,
                                            sizeof err)
                             : tm_bvh_load_motion(path, NULL, &m, err,
                                                  sizeof err);
    if (st) fail_msg("%s", err);
    assert_true(m.n_frames > 0);
    float h = tm_skeleton_height(m.pos, 3);
    if (!(h > 1.4f && h < 2.0f))
        fail_msg("%s: skeleton height %.3f m after scaling %.4f", path, h,
                 m.unit_scale);
    /* Upright: the head is above the ankles in most frames. */
    int up = 0;
    for (int f = 0; f < m.n_frames; f++) {
        const float *p = m.pos + (size_t)f * TM_JOINT_COUNT * 3;
        if (p[TM_JOINT_HEAD * 3 + 1] > p[TM_JOINT_L_ANKLE * 3 + 1] + 0.5f) up++;
    }
    if (up < m.n_frames * 3 / 4) fail_msg("%s: not upright", path);
    print_message("  %-45s %5d frames %6.1f fps, %.4f m/unit, height %.2f m\n",
                  m.name, m.n_frames, m.fps, m.unit_scale, h);
    tm_motion3d_free(&m);
    (*count)++;
}

static void walk_dir(const char *dir, int *count)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char path[2048];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        DIR *sub = opendir(path);
        if (sub) {
            closedir(sub);
            walk_dir(path, count);
        } else if (ends_with(e->d_name, ".bvh") || is_3d_name(e->d_name)) {
            import_check(path, count);
        }
    }
    closedir(d);
}

static void test_shared_all_import(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    int count = 0;
    walk_dir(tm_test_shared_path("mocap"), &count);
    /* At least the clips the shared data held when this test was written. */
    assert_true(count >= 17);
}

/* The authors' walk.3d was made from their walk.bvh: in the side view the
 * left/right assignment of the 26 nodes must match the BVH far better than
 * the swapped one (this is how tm3d.c's node table was checked). */
static void test_tm3d_matches_bvh(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    char err[ERR_SIZE];
    tm_motion3d_t b, t;
    if (tm_bvh_load_motion(tm_test_shared_path("mocap/tracemove/walk.bvh"),
                           NULL, &b, err, sizeof err))
        fail_msg("%s", err);
    if (tm_tm3d_load(tm_test_shared_path("mocap/tracemove/walk.3d"), 30, &t,
                     err, sizeof err))
        fail_msg("%s", err);
    tm_motion_params_t p = { 30.0f, 1, 270.0f }; /* they face screen right */
    tm_clip2d_t cb, ct;
    assert_int_equal(tm_motion_prepare(&b, NULL, &p, &cb, err, sizeof err), 0);
    assert_int_equal(tm_motion_prepare(&t, NULL, &p, &ct, err, sizeof err), 0);
    double same = 0, swapped = 0;
    int n = ct.n_frames < cb.n_frames ? ct.n_frames : cb.n_frames;
    for (int f = 0; f < n; f++) {
        const float *jb = tm_clip2d_joints(&cb, f, 0);
        const float *jt = tm_clip2d_joints(&ct, f, 0);
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            int m = tm_skeleton_joint_mirror((tm_joint_t)j);
            same += hypot(jb[j * 2] - jt[j * 2], jb[j * 2 + 1] - jt[j * 2 + 1]);
            swapped += hypot(jb[m * 2] - jt[j * 2],
                             jb[m * 2 + 1] - jt[j * 2 + 1]);
        }
    }
    same /= n * TM_JOINT_COUNT;
    swapped /= n * TM_JOINT_COUNT;
    print_message("  walk.3d vs walk.bvh: %.3f m per joint, swapped %.3f\n",
                  same, swapped);
    assert_true(same < 0.12);
    assert_true(same * 1.5 < swapped);
    tm_clip2d_free(&cb);
    tm_clip2d_free(&ct);
    tm_motion3d_free(&b);
    tm_motion3d_free(&t);
}

/* Debian's assimp-testmodels CMU clips: the default database's sources. */
static void test_debian_assimp_clips(void **state)
{
    (void)state;
    static const char *const paths[] = {
        "/usr/share/assimp/models/BVH/01_01.bvh",
        "/usr/share/assimp/models/BVH/01_03.bvh" };
    int found = 0, count = 0;
    for (int i = 0; i < 2; i++) {
        FILE *f = fopen(paths[i], "rb");
        if (!f) continue;
        fclose(f);
        found++;
        import_check(paths[i], &count);
    }
    if (!found) {
        print_message("skipped: assimp-testmodels is not installed "
                      "(apt-get install assimp-testmodels)\n");
        skip();
    }
    assert_int_equal(count, found);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fk_tiny),
        cmocka_unit_test(test_bad_inputs),
        cmocka_unit_test(test_truncation_sweep),
        cmocka_unit_test(test_limits),
        cmocka_unit_test(test_map_conventions),
        cmocka_unit_test(test_map_missing),
        cmocka_unit_test(test_units_override_and_up_axis),
        cmocka_unit_test(test_tm3d_small),
        cmocka_unit_test(test_shared_all_import),
        cmocka_unit_test(test_tm3d_matches_bvh),
        cmocka_unit_test(test_debian_assimp_clips),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
