/* test_skelfile.c — the skeleton JSON files of the headless CLI
 * (app/io/skelfile.c): a hand-written file parses to its numbers; a
 * skeleton written and read back is the same skeleton; the frames output
 * has the documented shape; a missing file, each missing joint, every kind
 * of bad number and bad syntax is refused with the status of its kind and
 * one line "NAME:LINE: what is wrong" (exact texts where they are short). */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/skelfile.h"
#include "motion/skeleton.h"

static void assert_near(double got, double want, double tol, const char *what)
{
    if (fabs(got - want) > tol)
        fail_msg("%s: got %.6f, want %.6f (tol %g)", what, got, want, tol);
}

static const char *good_json(void)
{
    return "{ \"name\": \"my character\", \"meta\": {\"taps\": [1, 2, {\"a\": null}], \"ok\": true},\n"
           "  \"joints\": {\"root\": [300, 400], \"spine\": [300, 330.5],\n"
           "   \"neck\": [300, 280], \"head\": [302, 250], \"l_shoulder\": [320, 285],\n"
           "   \"l_elbow\": [325, 330], \"l_wrist\": [328, 370], \"r_shoulder\": [280, 285],\n"
           "   \"r_elbow\": [275, 330], \"r_wrist\": [272, 370], \"l_hip\": [312, 402],\n"
           "   \"l_knee\": [315, 470], \"l_ankle\": [316, 540], \"r_hip\": [288, 402],\n"
           "   \"r_knee\": [285, 470], \"r_ankle\": [-2.5e1, 5.4E2]}}\n";
}

/* One line: every joint j at (10 j, 10 j + 1) except skip (−1: none);
 * the joint given as "override" (if not NULL) replaces joint 0's pair. */
static const char *line_json(int skip, const char *override)
{
    static char buf[2048];
    size_t n = (size_t)snprintf(buf, sizeof buf, "{\"joints\": {");
    int first = 1;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (j == skip) continue;
        char pair[200];
        if (j == 0 && override) snprintf(pair, sizeof pair, "%s", override);
        else snprintf(pair, sizeof pair, "[%d, %d]", 10 * j, 10 * j + 1);
        n += (size_t)snprintf(buf + n, sizeof buf - n, "%s\"%s\": %s", first ? "" : ", ",
                              tm_skeleton_joint_id((tm_joint_t)j), pair);
        first = 0;
    }
    snprintf(buf + n, sizeof buf - n, "}}");
    return buf;
}

static void expect_error(const char *json, tm_skelfile_status_t want,
                         const char *fragment)
{
    tm_sketch_skeleton_t s;
    char err[TM_SKELFILE_ERR_MAX];
    tm_skelfile_status_t st = tm_skelfile_parse(json, strlen(json), "pose.json", &s,
                                                err, sizeof err);
    if (st != want || !strstr(err, fragment) || strncmp(err, "pose.json:", 10) ||
        strchr(err, '\n'))
        fail_msg("status %d (want %d), error \"%s\" (want \"%s\")", st, want, err,
                 fragment);
    /* a refused file leaves nothing half-read */
    assert_false(tm_sketch_skeleton_complete(&s));
}

/* The whole message, for the one-line inputs of line_json. */
static void expect_exact(const char *json, tm_skelfile_status_t want, const char *message)
{
    tm_sketch_skeleton_t s;
    char err[TM_SKELFILE_ERR_MAX];
    tm_skelfile_status_t st = tm_skelfile_parse(json, strlen(json), "pose.json", &s,
                                                err, sizeof err);
    if (st != want || strcmp(err, message))
        fail_msg("status %d (want %d), error \"%s\" (want \"%s\")", st, want, err, message);
}

static void test_parse_hand_written(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    char err[TM_SKELFILE_ERR_MAX];
    const char *g = good_json();
    assert_int_equal(tm_skelfile_parse(g, strlen(g), "pose.json", &s, err, sizeof err),
                     TM_SKELFILE_OK);
    assert_string_equal(err, "");
    assert_true(tm_sketch_skeleton_complete(&s));
    assert_near(s.joints[TM_JOINT_ROOT][0], 300, 0, "root x");
    assert_near(s.joints[TM_JOINT_ROOT][1], 400, 0, "root y");
    assert_near(s.joints[TM_JOINT_SPINE][1], 330.5, 1e-6, "spine y");
    assert_near(s.joints[TM_JOINT_R_ANKLE][0], -25, 1e-6, "exponent");
    assert_near(s.joints[TM_JOINT_R_ANKLE][1], 540, 1e-6, "exponent E");
    /* the generated one-line file: joint j at (10 j, 10 j + 1) */
    const char *l = line_json(-1, NULL);
    assert_int_equal(tm_skelfile_parse(l, strlen(l), "line", &s, err, sizeof err), TM_SKELFILE_OK);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_true(s.joints[j][0] == 10.0f * j);
        assert_true(s.joints[j][1] == 10.0f * j + 1);
    }
    /* the coordinate limit is ±1e7, inclusive */
    l = line_json(-1, "[-1e7, 10000000]");
    assert_int_equal(tm_skelfile_parse(l, strlen(l), "line", &s, err, sizeof err), TM_SKELFILE_OK);
    assert_true(s.joints[0][0] == -1e7f && s.joints[0][1] == 1e7f);
}

/* Written with three decimals and read back: the same skeleton (exactly,
 * for coordinates in eighths); the writer follows snprintf's rules. */
static void test_round_trip(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s, t;
    char err[TM_SKELFILE_ERR_MAX];
    memset(&s, 0, sizeof s);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        s.joints[j][0] = 100.125f + 7.5f * (float)j;
        s.joints[j][1] = -3.875f * (float)j;
        s.placed[j] = 1;
    }
    char buf[1024];
    size_t n = tm_skelfile_format_skeleton(buf, sizeof buf, &s);
    assert_true(n < sizeof buf);
    assert_int_equal(strlen(buf), n);
    assert_true(strncmp(buf, "{\"joints\": {\"root\": [100.125, -0.000], \"spine\": [107.625, -3.875]", 64) == 0);
    assert_int_equal(tm_skelfile_parse(buf, n, "out", &t, err, sizeof err), TM_SKELFILE_OK);
    assert_memory_equal(&t, &s, sizeof s);
    /* the hand-written file survives a round trip to within the decimals */
    const char *g = good_json();
    assert_int_equal(tm_skelfile_parse(g, strlen(g), "pose.json", &s, err, sizeof err), TM_SKELFILE_OK);
    n = tm_skelfile_format_skeleton(buf, sizeof buf, &s);
    assert_int_equal(tm_skelfile_parse(buf, n, "out", &t, err, sizeof err), TM_SKELFILE_OK);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_near(t.joints[j][0], s.joints[j][0], 1e-3, "rt x");
        assert_near(t.joints[j][1], s.joints[j][1], 1e-3, "rt y");
    }
    /* a short buffer: the length it needs, a cut, terminated copy */
    char small[16];
    assert_int_equal(tm_skelfile_format_skeleton(small, sizeof small, &s), n);
    assert_int_equal(strlen(small), sizeof small - 1);
    assert_memory_equal(small, buf, sizeof small - 1);
    assert_int_equal(tm_skelfile_format_skeleton(NULL, 0, &s), n);
}

static void test_write_frames(void **state)
{
    (void)state;
    tm_sketch_skeleton_t fr[2];
    char err[TM_SKELFILE_ERR_MAX];
    const char *g = good_json();
    assert_int_equal(tm_skelfile_parse(g, strlen(g), "pose.json", &fr[0], err, sizeof err), TM_SKELFILE_OK);
    fr[1] = fr[0];
    fr[1].joints[TM_JOINT_ROOT][0] = 1.5f;
    const char *dir = tm_test_tmpdir("skelfile");
    char path[512];
    snprintf(path, sizeof path, "%s/frames.json", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(tm_skelfile_write_frames(f, fr, 2), 0);
    fclose(f);
    f = fopen(path, "r");
    char text[4096];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = 0;
    assert_true(strncmp(text, "{\"frames\": [\n  {\"joints\": {\"root\": [300.000, 400.000]", 50) == 0);
    assert_non_null(strstr(text, "]}},\n  {\"joints\": {\"root\": [1.500, 400.000]"));
    assert_non_null(strstr(text, "]}}\n]}\n"));
    /* one frame a line: the opening line, two frames, the closing line */
    int lines = 0;
    for (size_t i = 0; i < len; i++) lines += text[i] == '\n';
    assert_int_equal(lines, 4);
    /* no frames, and bad arguments */
    f = fopen(path, "w");
    assert_int_equal(tm_skelfile_write_frames(f, fr, 0), 0);
    fclose(f);
    f = fopen(path, "r");
    len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = 0;
    assert_string_equal(text, "{\"frames\": []}\n");
    assert_int_equal(tm_skelfile_write_frames(NULL, fr, 1), -1);
    assert_int_equal(tm_skelfile_write_frames(stdout, NULL, 1), -1);
    assert_int_equal(tm_skelfile_write_frames(stdout, fr, -1), -1);
}

static void test_load_file(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s, t;
    char err[TM_SKELFILE_ERR_MAX];
    const char *g = good_json();
    assert_int_equal(tm_skelfile_parse(g, strlen(g), "pose.json", &s, err, sizeof err), TM_SKELFILE_OK);
    const char *dir = tm_test_tmpdir("skelfile");
    char path[512];
    snprintf(path, sizeof path, "%s/pose.json", dir);
    FILE *f = fopen(path, "w");
    fputs(g, f);
    fclose(f);
    assert_int_equal(tm_skelfile_load(path, &t, err, sizeof err), TM_SKELFILE_OK);
    assert_memory_equal(&t, &s, sizeof s);
    /* errors in a loaded file name its path */
    f = fopen(path, "w");
    fputs("{\"joints\": {}}", f);
    fclose(f);
    assert_int_equal(tm_skelfile_load(path, &t, err, sizeof err), TM_SKELFILE_ERR_JOINT);
    char want[700];
    snprintf(want, sizeof want, "%s:1: joint \"root\" is missing", path);
    assert_string_equal(err, want);
    snprintf(path, sizeof path, "%s/none.json", dir);
    assert_int_equal(tm_skelfile_load(path, &t, err, sizeof err), TM_SKELFILE_ERR_IO);
    assert_non_null(strstr(err, "none.json: cannot open"));
}

/* Each joint left out in turn is named, with the line of the file's end. */
static void test_missing_joint(void **state)
{
    (void)state;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        char want[200];
        snprintf(want, sizeof want, "pose.json:1: joint \"%s\" is missing",
                 tm_skeleton_joint_id((tm_joint_t)j));
        expect_exact(line_json(j, NULL), TM_SKELFILE_ERR_JOINT, want);
    }
    expect_exact("{\"joints\": {\"root\": [1, 2]}}", TM_SKELFILE_ERR_JOINT,
                 "pose.json:1: joint \"spine\" is missing");
    expect_exact("{\"joints\": {}\n\n}\n", TM_SKELFILE_ERR_JOINT,
                 "pose.json:4: joint \"root\" is missing");
    expect_exact("{}", TM_SKELFILE_ERR_JOINT, "pose.json:1: no \"joints\" object");
    expect_error("{\"joints\": {\"root\": [1, 2], \"tail\": [1, 2]}}",
                 TM_SKELFILE_ERR_JOINT, "unknown joint \"tail\"");
    expect_error("{\"joints\": {\"root\": [1, 2], \"root\": [1, 2]}}",
                 TM_SKELFILE_ERR_JOINT, "given twice");
}

/* Bad numbers in the first joint's pair: what the reader says of each. */
static void test_bad_numbers(void **state)
{
    (void)state;
    static const struct { const char *pair, *message; } cases[] = {
        { "[1e999, 2]", "pose.json:1: bad number '1e999'" },
        { "[1-2, 2]", "pose.json:1: bad number '1-2'" },
        { "[1.5.5, 2]", "pose.json:1: bad number '1.5.5'" },
        { "[2, --3]", "pose.json:1: bad number '--3'" },
        { "[1e9, 2]", "pose.json:1: coordinate 1e9 out of range" },
        { "[0, -10000001]", "pose.json:1: coordinate -10000001 out of range" },
        { "[NaN, 2]", "pose.json:1: expected a number" },
        { "[inf, 2]", "pose.json:1: expected a number" },
        { "[\"1\", 2]", "pose.json:1: expected a number" },
        { "[, 2]", "pose.json:1: expected a number" },
        { "[0x10, 2]", "pose.json:1: expected ',' between x and y, found 'x'" },
    };
    for (unsigned i = 0; i < sizeof cases / sizeof cases[0]; i++)
        expect_exact(line_json(-1, cases[i].pair),
                     strstr(cases[i].message, "found") ? TM_SKELFILE_ERR_SYNTAX : TM_SKELFILE_ERR_VALUE,
                     cases[i].message);
    /* a number longer than the reader's token */
    char pair[200];
    memset(pair, 0, sizeof pair);
    pair[0] = '[';
    memset(pair + 1, '1', 80);
    strcat(pair, ", 2]");
    expect_exact(line_json(-1, pair), TM_SKELFILE_ERR_VALUE, "pose.json:1: number too long");
    /* the line of the bad number is counted */
    expect_error("{\"joints\": {\"root\": \n\n[\"1\", 2]}}", TM_SKELFILE_ERR_VALUE,
                 "pose.json:3: expected a number");
}

static void test_bad_syntax_and_limits(void **state)
{
    (void)state;
    tm_sketch_skeleton_t t;
    char err[TM_SKELFILE_ERR_MAX];
    const char *g = good_json();
    expect_error("", TM_SKELFILE_ERR_SYNTAX, "file ends");
    expect_error("[]", TM_SKELFILE_ERR_SYNTAX, "expected '{'");
    expect_error("{\"joints\": {\"root\": [1, 2, 3]}}", TM_SKELFILE_ERR_SYNTAX,
                 "two coordinates");
    expect_error("{\"joints\": {\"root\": [1]}}", TM_SKELFILE_ERR_SYNTAX, "between x and y");
    expect_error("{\"joints\": {\"root\": [1, 2]", TM_SKELFILE_ERR_SYNTAX, "file ends");
    expect_error("{\"joints\": {\"ro", TM_SKELFILE_ERR_SYNTAX, "inside a string");
    expect_error("{\"x\": [[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]}", TM_SKELFILE_ERR_LIMIT,
                 "too deep");
    char twice[4096];
    snprintf(twice, sizeof twice, "{\"joints\": {}, %s", strchr(g, '"'));
    expect_error(twice, TM_SKELFILE_ERR_SYNTAX, "\"joints\" given twice");
    char trailing[2048];
    snprintf(trailing, sizeof trailing, "%s x", g);
    expect_error(trailing, TM_SKELFILE_ERR_SYNTAX, "after the end");
    /* not NUL-terminated: the reader stops at size */
    assert_int_equal(tm_skelfile_parse(g, strlen(g) - 3, "cut", &t, err, sizeof err),
                     TM_SKELFILE_ERR_SYNTAX);
    assert_false(tm_sketch_skeleton_complete(&t));
    static char big[TM_SKELFILE_MAX_BYTES + 2];
    memset(big, ' ', sizeof big);
    assert_int_equal(tm_skelfile_parse(big, sizeof big, "big", &t, err, sizeof err),
                     TM_SKELFILE_ERR_LIMIT);
    assert_non_null(strstr(err, "big:1: file larger than"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_hand_written),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_write_frames),
        cmocka_unit_test(test_load_file),
        cmocka_unit_test(test_missing_joint),
        cmocka_unit_test(test_bad_numbers),
        cmocka_unit_test(test_bad_syntax_and_limits),
    };
    return cmocka_run_group_tests_name("skelfile", tests, NULL, NULL);
}
