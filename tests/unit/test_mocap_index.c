/* test_mocap_index.c — the motion library's three rules: the unit rule
 * (tm_bvh_unit_scale, bvh.h), the lead-in rule that trims a prepended
 * T-pose and a standing start (tm_motion_lead_in, motion_prep.h), and the
 * motion index reader of db-builder (mocap_index_read, mocap.h), whose bad
 * lines give one sentence naming the file and the line.  With
 * ../shared/data (TM_NEED_SHARED_DATA): every clip of mocap/index.tsv is
 * read with its label and builds into one database with all 28 labels.
 * Links the builder library (libtmdb.a) and libtmcore. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "build.h"
#include "io/bvh.h"
#include "io/motion_prep.h"
#include "mocap.h"
#include "shadow/hintdb.h"

/* ---- the unit rule ------------------------------------------------------- */

static void test_unit_rule(void **state)
{
    (void)state;
    /* a 1.70 m body in each candidate unit gets that unit back */
    assert_float_equal(tm_bvh_unit_scale(1.70f), 1.0f, 1e-7);
    assert_float_equal(tm_bvh_unit_scale(170.0f), 0.01f, 1e-7);
    assert_float_equal(tm_bvh_unit_scale(1700.0f), 0.001f, 1e-7);
    assert_float_equal(tm_bvh_unit_scale(67.0f), 0.0254f, 1e-7);        /* inches */
    assert_float_equal(tm_bvh_unit_scale(27.0f), 0.0254f / 0.45f, 1e-7); /* CMU unit */
    /* a short adult in cm stays cm; the CMU unit wins over inches for a
     * CMU-sized body (27 units: 1.52 m CMU, 0.69 m inches) */
    assert_float_equal(tm_bvh_unit_scale(148.0f), 0.01f, 1e-7);
    /* the AnimatedDrawings "fair" rig, 48 units: 1.22 m in inches, 2.71 m
     * in CMU units, no adult either way: its own units, nominal stature */
    float s = tm_bvh_unit_scale(48.0f);
    assert_float_equal(s * 48.0f, TM_MOTION_NOMINAL_HEIGHT, 1e-5);
    s = tm_bvh_unit_scale(40.5f);
    assert_float_equal(s * 40.5f, TM_MOTION_NOMINAL_HEIGHT, 1e-5);
    /* every result is an adult height */
    for (float raw = 0.5f; raw < 6000.0f; raw *= 1.07f) {
        s = tm_bvh_unit_scale(raw);
        if (s == 0.0f) continue;
        float h = raw * s;
        if (!(h >= TM_BVH_STATURE_MIN - 1e-4f && h <= TM_BVH_STATURE_MAX + 1e-4f))
            fail_msg("raw height %g: scale %g gives %g m", raw, s, h);
    }
    /* nothing a body can be: refused */
    assert_float_equal(tm_bvh_unit_scale(0.0f), 0.0f, 0);
    assert_float_equal(tm_bvh_unit_scale(-3.0f), 0.0f, 0);
    assert_float_equal(tm_bvh_unit_scale(NAN), 0.0f, 0);
    assert_float_equal(tm_bvh_unit_scale(0.05f), 0.0f, 0);
    assert_float_equal(tm_bvh_unit_scale(1.7e6f), 0.0f, 0);
}

/* ---- the lead-in rule ----------------------------------------------------- */

/* A standing body (metres, +Y up), root at (x, 1, z); arms out when tpose,
 * else hanging; the left knee forward by swing metres. */
static void body(float *p, float x, float z, int tpose, float swing)
{
    static const float rest[TM_JOINT_COUNT][3] = {
        { 0, 1.00f, 0 },      { 0, 1.25f, 0 },      { 0, 1.45f, 0 },
        { 0, 1.60f, 0 },      { 0.18f, 1.42f, 0 },  { 0.20f, 1.15f, 0 },
        { 0.21f, 0.90f, 0 },  { -0.18f, 1.42f, 0 }, { -0.20f, 1.15f, 0 },
        { -0.21f, 0.90f, 0 }, { 0.10f, 0.95f, 0 },  { 0.10f, 0.50f, 0 },
        { 0.10f, 0.08f, 0 },  { -0.10f, 0.95f, 0 }, { -0.10f, 0.50f, 0 },
        { -0.10f, 0.08f, 0 },
    };
    memcpy(p, rest, sizeof rest);
    if (tpose) {
        p[TM_JOINT_L_ELBOW * 3 + 0] = 0.45f, p[TM_JOINT_L_ELBOW * 3 + 1] = 1.42f;
        p[TM_JOINT_L_WRIST * 3 + 0] = 0.70f, p[TM_JOINT_L_WRIST * 3 + 1] = 1.42f;
        p[TM_JOINT_R_ELBOW * 3 + 0] = -0.45f, p[TM_JOINT_R_ELBOW * 3 + 1] = 1.42f;
        p[TM_JOINT_R_WRIST * 3 + 0] = -0.70f, p[TM_JOINT_R_WRIST * 3 + 1] = 1.42f;
    }
    p[TM_JOINT_L_KNEE * 3 + 2] += swing;
    p[TM_JOINT_L_ANKLE * 3 + 2] += swing;
    for (int j = 0; j < TM_JOINT_COUNT; j++) p[j * 3] += x, p[j * 3 + 2] += z;
}

/* 60 fps: frame 0 a T-pose when tpose; then still_s seconds standing with
 * a small sway (2 cm); then a walk along +Z at 1 m/s. */
static void motion_make(tm_motion3d_t *m, int tpose, float still_s, float walk_s)
{
    const float fps = 60.0f;
    int n_still = (int)lroundf(still_s * fps), n_walk = (int)lroundf(walk_s * fps);
    int n = (tpose ? 1 : 0) + n_still + n_walk;
    assert_int_equal(tm_motion3d_alloc(m, n), 0);
    m->fps = fps;
    m->n_frames = n;
    int f = 0;
    if (tpose) body(m->pos, 0, 0, 1, 0), f++;
    for (int i = 0; i < n_still; i++, f++)
        body(m->pos + (size_t)f * TM_JOINT_COUNT * 3, 0.02f * sinf(i * 0.1f), 0, 0, 0);
    for (int i = 0; i < n_walk; i++, f++) {
        float t = i / fps;
        body(m->pos + (size_t)f * TM_JOINT_COUNT * 3, 0, t, 0, 0.3f * sinf(6.0f * t));
    }
}

static void test_lead_in_rule(void **state)
{
    (void)state;
    tm_motion3d_t m;
    /* a T-pose, 1 s standing, then walking: the clip starts just before the
     * walk departs from the standing pose (within a tenth of a second) */
    motion_make(&m, 1, 1.0f, 2.0f);
    float t = tm_motion_lead_in(&m);
    print_message("  T-pose + 1 s standing: lead-in %.3f s\n", t);
    assert_true(t > 0.9f && t < 1.1f);
    tm_motion3d_free(&m);
    /* a T-pose then walking at once: only the T-pose goes */
    motion_make(&m, 1, 0.0f, 2.0f);
    t = tm_motion_lead_in(&m);
    assert_float_equal(t, 1.0f / 60.0f, 1e-6);
    tm_motion3d_free(&m);
    /* a walk from the first sample: nothing goes */
    motion_make(&m, 0, 0.0f, 2.0f);
    assert_float_equal(tm_motion_lead_in(&m), 0.0f, 0);
    tm_motion3d_free(&m);
    /* a brief pause (under TM_MOTION_LEAD_MIN_STILL) is motion, kept */
    motion_make(&m, 0, 0.1f, 2.0f);
    assert_float_equal(tm_motion_lead_in(&m), 0.0f, 0);
    tm_motion3d_free(&m);
    /* mostly standing (3 s still, 1 s walk): never more than half is cut */
    motion_make(&m, 0, 3.0f, 1.0f);
    assert_float_equal(tm_motion_lead_in(&m), 0.0f, 0);
    tm_motion3d_free(&m);
    /* nothing to trim in degenerate input */
    assert_float_equal(tm_motion_lead_in(NULL), 0.0f, 0);
}

/* ---- the index reader ----------------------------------------------------- */

/* One temporary folder for the test's files. */
static const char *tmp_dir(void)
{
    static char dir[1024];
    if (!dir[0]) snprintf(dir, sizeof dir, "%s", tm_test_tmpdir("mocap-index"));
    return dir;
}

static const char *write_file(const char *name, const char *text)
{
    static char path[4][1100];
    static int k;
    char *p = path[k++ % 4];
    snprintf(p, sizeof path[0], "%s/%s", tmp_dir(), name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return p;
}

/* The reader refuses text with one line: "PATH:LINE: ..." and no newline. */
static void expect_bad(const char *text, int line, const char *what)
{
    const char *path = write_file("bad.tsv", text);
    tm_mocap_spec_t *specs = (tm_mocap_spec_t *)1;
    int n = -1;
    char err[512], want[1200];
    assert_int_equal(mocap_index_read(path, &specs, &n, err, sizeof err), -1);
    assert_null(specs);
    assert_int_equal(n, 0);
    snprintf(want, sizeof want, "%s:%d: ", path, line);
    if (strncmp(err, want, strlen(want)) != 0 || !strstr(err, what) || strchr(err, '\n'))
        fail_msg("expected \"%s...%s\", got \"%s\"", want, what, err);
    print_message("  %s\n", err + strlen(path));
}

static void test_index_reader(void **state)
{
    (void)state;
    const char *path = write_file("index.tsv",
        "file\tlabel\tframes\tfps\tdescription\n"
        "cmu/02_01_walk.bvh\twalk\t343\t120.0\twalk\n"
        "\n"
        "tracemove/walk.3drun\trun\t230\t30.0\tthe authors' run\r\n"
        "/abs/dance_rokoko.bvh\tdance\t1007\t100.0\tfree dance\n");
    tm_mocap_spec_t *s;
    int n;
    char err[512];
    if (mocap_index_read(path, &s, &n, err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(n, 3);
    char dir[1100];
    snprintf(dir, sizeof dir, "%s/cmu/02_01_walk.bvh", tmp_dir());
    assert_string_equal(s[0].path, dir);
    assert_string_equal(s[0].label, "walk");
    assert_int_equal(s[0].kind, TM_MOCAP_BVH);
    assert_true(strstr(s[1].path, "/tracemove/walk.3drun") != NULL);
    assert_string_equal(s[1].label, "run");
    assert_int_equal(s[1].kind, TM_MOCAP_PLANAR);
    assert_string_equal(s[2].path, "/abs/dance_rokoko.bvh");
    for (int i = 0; i < n; i++) {
        assert_true(s[i].auto_start);
        assert_true(s[i].t1 < 0);      /* whole clips */
        assert_string_equal(s[i].name, "");
    }
    free(s);
    /* the columns are found by the header, in any order */
    path = write_file("swapped.tsv", "label\tfile\nhop\tcmu/131_03.bvh\n");
    if (mocap_index_read(path, &s, &n, err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(n, 1);
    assert_string_equal(s[0].label, "hop");
    free(s);

    expect_bad("file\tlabel\na.bvh\twalk\nb.bvh\n", 3, "\"file\" and \"label\" columns");
    expect_bad("file\tlabel\na.bvh\twalk\n\tjump\n", 3, "separated by tabs");
    expect_bad("file\tlabel\na.bvh walk\n", 2, "separated by tabs");
    expect_bad("file\tlabel\na.bvh\ta label with spaces\n", 2, "separated by tabs");
    expect_bad("file\tlabel\na.bvh\tan-extremely-long-motion-label-name\n", 2, "longer than 31 characters");
    expect_bad("path\tmotion\na.bvh\twalk\n", 1, "header does not name");
    expect_bad("", 1, "is empty");
    path = write_file("empty.tsv", "file\tlabel\n\n");
    assert_int_equal(mocap_index_read(path, &s, &n, err, sizeof err), -1);
    assert_non_null(strstr(err, "lists no clips"));
    assert_int_equal(mocap_index_read("/nonexistent/index.tsv", &s, &n, err, sizeof err), -1);
    assert_non_null(strstr(err, "/nonexistent/index.tsv cannot be read"));
}

/* T0 "auto" in a --bvh spec is the lead-in rule; T1 cannot be auto. */
static void test_spec_auto(void **state)
{
    (void)state;
    tm_mocap_spec_t s;
    char err[512];
    assert_int_equal(mocap_spec_parse("x/Boxing_Toes.bvh:boxing:auto:end", TM_MOCAP_BVH, &s, err, sizeof err), 0);
    assert_string_equal(s.path, "x/Boxing_Toes.bvh");
    assert_string_equal(s.label, "boxing");
    assert_true(s.auto_start);
    assert_float_equal(s.t0, 0.0f, 0);
    assert_true(s.t1 < 0);
    assert_int_equal(mocap_spec_parse("a.bvh:walk:0:2.5", TM_MOCAP_BVH, &s, err, sizeof err), 0);
    assert_false(s.auto_start);
    /* "auto" is no end time: the fields are then read as a label */
    assert_int_equal(mocap_spec_parse("a.bvh:walk:0:auto", TM_MOCAP_BVH, &s, err, sizeof err), 0);
    assert_false(s.auto_start);
    assert_string_equal(s.label, "auto");
    /* an existing FILE with a time that is not one: that time is named */
    char f[700], arg[900], want[1400];
    snprintf(f, sizeof f, "%s/clip.bvh", tm_test_tmpdir("spec"));
    FILE *fp = fopen(f, "w");
    assert_non_null(fp);
    fclose(fp);
    const char *times[][3] = { { "-1:1", "start", "-1" }, { "nan:1", "start", "nan" }, { "x:y", "start", "x" },
                               { "0:1e308", "end", "1e308" } };
    for (int k = 0; k < 4; k++) {
        snprintf(arg, sizeof arg, "%s:walk:%s", f, times[k][0]);
        assert_int_equal(mocap_spec_parse(arg, TM_MOCAP_BVH, &s, err, sizeof err), -1);
        snprintf(want, sizeof want, "the clip \"%s\" has the %s time \"%s\", which is not seconds from 0 to "
                 "10000000 (nor %s)", arg, times[k][1], times[k][2], k < 3 ? "auto" : "end");
        assert_string_equal(err, want);
    }
}

/* ---- the shared index ---------------------------------------------------- */

static void test_shared_index(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    char index[1100];
    snprintf(index, sizeof index, "%s", tm_test_shared_path("mocap/index.tsv"));
    tm_mocap_spec_t *s;
    int n;
    char err[512];
    if (mocap_index_read(index, &s, &n, err, sizeof err)) fail_msg("%s", err);
    assert_true(n >= 191);
    free(s);
    tm_build_options_t o;
    memset(&o, 0, sizeof o);
    char out[1100];
    snprintf(out, sizeof out, "%s/shared-index.tmdb", tmp_dir());
    o.out_path = out;
    o.fps = 12;
    o.quiet = 1;
    o.workers = 2;
    o.sources[0].kind = TM_SOURCE_INDEX;
    o.sources[0].path = index;
    o.source_count = 1;
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    if (tm_db_open(&db, out, NULL) != TM_DB_OK) fail_msg("%s", tm_db_message(&db));
    assert_int_equal(tm_db_clip_count(&db), 2u * (uint32_t)n);
    print_message("  %u clips, %u labels\n", tm_db_clip_count(&db), tm_db_label_count(&db));
    assert_true(tm_db_label_count(&db) >= 28);
    /* every clip long enough to animate, and every label a real one */
    for (uint32_t c = 0; c < tm_db_clip_count(&db); c++) {
        tm_db_clip_t cl;
        assert_int_equal(tm_db_clip_get(&db, c, &cl), 0);
        assert_true(cl.frame_count >= 8);
        assert_true(strcmp(cl.label, "motion") != 0 && strcmp(cl.label, "label") != 0);
    }
    tm_db_close(&db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unit_rule),
        cmocka_unit_test(test_lead_in_rule),
        cmocka_unit_test(test_index_reader),
        cmocka_unit_test(test_spec_auto),
        cmocka_unit_test(test_shared_index),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
