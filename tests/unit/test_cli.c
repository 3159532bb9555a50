/* test_cli.c — the headless commands as a user runs them: `tracemove hint`
 * on the four sketch kinds (PNG, SVG paths, Quick, Draw! ndjson, an evemu
 * recording), bad sketches refused with one line naming the file,
 * `tracemove predict` on a skeleton file, and `tracemove animate` on a
 * session whose frame carries a skeleton, and `--help` on the program and
 * on every subcommand. */
#include "tm_test.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "motion/animate.h"
#include "evemu_write.h"
#include "golden.h"
#include "doc/session.h"
#include "io/skelfile.h"

static char bin[600], db[600], dir[600];
static tm_db_t tdb;
static tm_animate_t anim;
static tm_doc_t doc;
static tm_session_scratch_t io;

static int setup(void **st)
{
    (void)st;
    const char *b = getenv("BUILD");
    snprintf(bin, sizeof bin, "%s/tracemove", b && *b ? b : "build");
    const char *tdb_env = getenv("TRACEMOVE_DB");
    if (tdb_env && *tdb_env) snprintf(db, sizeof db, "%s", tdb_env);
    else snprintf(db, sizeof db, "%s/default.tmdb", b && *b ? b : "build");
    snprintf(dir, sizeof dir, "%s", tm_test_tmpdir("cli"));
    return 0;
}

/* Runs a command; returns its exit status; its stdout and stderr land in
 * dir/out and dir/err. */
static int run(const char *fmt, ...)
{
    char args[2400], cmd[4400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    const char *runner = getenv("RUNNER");   /* qemu, for the board's binary */
    snprintf(cmd, sizeof cmd, "%s %s %s >'%s/out' 2>'%s/err'", runner ? runner : "", bin, args, dir, dir);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static int slurp(const char *name, char *buf, size_t len)
{
    char p[700];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "r");
    if (!f) return -1;
    size_t n = fread(buf, 1, len - 1, f);
    fclose(f);
    buf[n] = 0;
    int lines = 0;
    for (size_t i = 0; i < n; i++) lines += buf[i] == '\n';
    return lines;
}

static long size_of(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

static void expect_hint(const char *sketch, const char *extra, int want_matches)
{
    static char out[1 << 16];
    char png[700];
    snprintf(png, sizeof png, "%s/hint.png", dir);
    unlink(png);
    int rc = run("hint --db '%s' --sketch '%s' %s --json --out '%s'", db, sketch, extra, png);
    slurp("err", out, sizeof out);
    if (rc != 0) fail_msg("tracemove hint %s failed: %s", sketch, out);
    assert_true(size_of(png) > 1000);
    assert_true(slurp("out", out, sizeof out) >= 1);
    assert_non_null(strstr(out, "\"matches\""));
    if (want_matches) assert_non_null(strstr(out, "\"translation\""));
}

static void test_hint_four_sketch_kinds(void **st)
{
    (void)st;
    char p[700];
    /* SVG: a stick figure with curves */
    snprintf(p, sizeof p, "%s/figure.svg", dir);
    FILE *f = fopen(p, "w");
    fputs("<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 100 200\">\n"
          "<path d=\"M50 20 c10 0 10 20 0 20 s-10 -20 0 -20 z\"/>\n"
          "<path d=\"M50 40 L50 110 M50 60 l-20 30 M50 60 L70 90 M50 110 L35 190 M50 110 Q60 150 65 190\"/>\n"
          "</svg>\n", f);
    fclose(f);
    expect_hint(p, "", 1);
    /* ndjson: a Quick, Draw! line of our own (the shared yoga file below) */
    snprintf(p, sizeof p, "%s/own.ndjson", dir);
    f = fopen(p, "w");
    fputs("{\"word\":\"person\",\"drawing\":[[[100,120,140,120,100],[20,0,20,40,20]],[[120,120],[40,160]],"
          "[[120,90],[70,120]],[[120,150],[70,120]],[[120,100],[160,255]],[[120,140],[160,255]]]}\n", f);
    fclose(f);
    expect_hint(p, "", 1);
    /* PNG: the figure rendered as an image */
    static uint32_t px[300 * 300];
    for (int i = 0; i < 300 * 300; i++) px[i] = 0xffffff;
    for (int y = 40; y < 260; y++) px[y * 300 + 150] = px[y * 300 + 151] = 0x202020;
    for (int x = 110; x < 190; x++) px[100 * 300 + x] = 0x202020;
    for (int k = 0; k < 60; k++) { px[(180 + k) * 300 + 150 - k / 2] = 0x202020; px[(180 + k) * 300 + 150 + k / 2] = 0x202020; }
    snprintf(p, sizeof p, "%s/figure.png", dir);
    assert_int_equal(golden_write_png(p, px, 300, 300, 300), 0);
    expect_hint(p, "", 0);
    /* evemu: the figure drawn with a pen on a 600×600 area */
    snprintf(p, sizeof p, "%s/figure.evemu", dir);
    evemu_writer_t *w = evemu_writer_open(p, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    evemu_writer_stroke_f(w, 0.5f, 0.2f, 0.5f, 0.55f, 40, 0.5f, 0.8f);
    evemu_writer_stroke_f(w, 0.5f, 0.55f, 0.42f, 0.85f, 30, 0.6f, 0.6f);
    evemu_writer_stroke_f(w, 0.5f, 0.55f, 0.58f, 0.85f, 30, 0.6f, 0.6f);
    evemu_writer_stroke_f(w, 0.5f, 0.3f, 0.4f, 0.45f, 20, 0.6f, 0.6f);
    evemu_writer_stroke_f(w, 0.5f, 0.3f, 0.6f, 0.45f, 20, 0.6f, 0.6f);
    assert_int_equal(evemu_writer_close(w), 0);
    expect_hint(p, "", 0);
}

static void test_hint_quickdraw_yoga(void **st)
{
    (void)st;
    TM_NEED_SHARED_DATA();
    const char *q = tm_test_shared_path("sketches/quickdraw/yoga_15.ndjson");
    for (int line = 0; line < 15; line += 7) {
        char extra[32];
        snprintf(extra, sizeof extra, "--line %d", line);
        expect_hint(q, extra, 0);
    }
    /* a drawing number the file does not have */
    assert_int_equal(run("hint --db '%s' --sketch '%s' --line 99", db, q), 1);
}

static void test_hint_bad_sketches(void **st)
{
    (void)st;
    static char err[4096];
    const char *bad[][2] = {
        { "arc.svg", "<svg><path d=\"M0 0 A 10 10 0 0 1 20 20\"/></svg>" },
        { "nopath.svg", "<svg><circle r=\"4\"/></svg>" },
        { "nan.svg", "<svg><path d=\"M0 0 L 1e99 4\"/></svg>" },
        { "broken.ndjson", "{\"drawing\":[[[1,2,3],[4,5]]]}" },
        { "notjson.ndjson", "hello" },
        { "text.png", "not a png" },
        { "x.txt", "whatever" },
    };
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char p[700];
        snprintf(p, sizeof p, "%s/%s", dir, bad[i][0]);
        FILE *f = fopen(p, "w");
        fputs(bad[i][1], f);
        fclose(f);
        assert_int_equal(run("hint --db '%s' --sketch '%s'", db, p), 1);
        int lines = slurp("err", err, sizeof err);
        if (lines != 1 || !strstr(err, bad[i][0])) fail_msg("%s: expected one line naming the file, got: %s", bad[i][0], err);
    }
    assert_int_equal(run("hint --db /nonexistent.tmdb --sketch x.svg"), 1);
    slurp("err", err, sizeof err);
    assert_non_null(strstr(err, "/nonexistent.tmdb"));
}

/* A walking pose from the database as a sketch skeleton. */
static void walk_skeleton(tm_sketch_skeleton_t *sk, int frame)
{
    assert_int_equal(tm_db_open(&tdb, db, NULL), TM_DB_OK);
    tm_animate_init(&anim, &tdb);
    const tm_motion_ref_t *c = &anim.clips[0];
    assert_string_equal(c->label, "walk");
    const float *j = tm_motion_ref_joints(c, frame, 2);
    float s = 300.0f / tm_skeleton_height(j, 2);
    for (int k = 0; k < TM_JOINT_COUNT; k++) {
        sk->joints[k][0] = 300 + j[2 * k] * s;
        sk->joints[k][1] = 300 + j[2 * k + 1] * s;
        sk->placed[k] = 1;
    }
}

static void test_predict(void **st)
{
    (void)st;
    tm_sketch_skeleton_t sk;
    walk_skeleton(&sk, 5);
    char p[700], text[4096];
    snprintf(p, sizeof p, "%s/skeleton.json", dir);
    tm_skelfile_format_skeleton(text, sizeof text, &sk);
    FILE *f = fopen(p, "w");
    fputs(text, f);
    fclose(f);
    assert_int_equal(run("predict --db '%s' --motion walk --skeleton '%s' --frames 4", db, p), 0);
    static char out[1 << 16];
    slurp("out", out, sizeof out);
    assert_non_null(strstr(out, "\"label\": \"walk\""));
    assert_non_null(strstr(out, "\"frame\": 5"));     /* the pose found is the one it came from */
    int frames = 0;
    for (char *q = out; (q = strstr(q, "\"joints\"")); q++) frames++;
    assert_int_equal(frames, 4);
    assert_non_null(strstr(out, "\"drawn_view\": "));   /* the view read from the skeleton */
    /* the paper's Algorithm 1 on request: the same match, four frames */
    assert_int_equal(run("predict --db '%s' --motion walk --skeleton '%s' --frames 4 --paper", db, p), 0);
    slurp("out", out, sizeof out);
    assert_non_null(strstr(out, "\"frame\": 5"));
    frames = 0;
    for (char *q = out; (q = strstr(q, "\"joints\"")); q++) frames++;
    assert_int_equal(frames, 4);
    /* an unknown motion names the ones there are */
    assert_int_equal(run("predict --db '%s' --motion tango --skeleton '%s'", db, p), 1);
    slurp("err", out, sizeof out);
    assert_non_null(strstr(out, "walk"));
    tm_db_close(&tdb);
}

static void test_animate_session(void **st)
{
    (void)st;
    tm_sketch_skeleton_t sk;
    walk_skeleton(&sk, 8);
    /* a session: strokes along the legs and trunk, and the skeleton */
    tm_doc_init(&doc);
    const int segs[][2] = { { TM_JOINT_ROOT, TM_JOINT_NECK }, { TM_JOINT_L_HIP, TM_JOINT_L_KNEE },
                            { TM_JOINT_L_KNEE, TM_JOINT_L_ANKLE }, { TM_JOINT_R_HIP, TM_JOINT_R_KNEE },
                            { TM_JOINT_R_KNEE, TM_JOINT_R_ANKLE } };
    for (int k = 0; k < 5; k++) {
        tm_sample_t s[20];
        for (int i = 0; i < 20; i++) {
            float t = (float)i / 19;
            s[i] = (tm_sample_t){ sk.joints[segs[k][0]][0] + t * (sk.joints[segs[k][1]][0] - sk.joints[segs[k][0]][0]),
                                  sk.joints[segs[k][0]][1] + t * (sk.joints[segs[k][1]][1] - sk.joints[segs[k][0]][1]),
                                  0.6f, (uint32_t)i };
        }
        tm_stroke_id_t id;
        assert_int_equal(tm_doc_stroke_create(&doc, s, 20, NULL, 0, 4, &id), TM_DOC_OK);
        assert_int_equal(tm_doc_frame_append(&doc, 0, id), TM_DOC_OK);
    }
    memset(&io.skel, 0, sizeof io.skel);
    io.skel.has[0] = 1;
    io.skel.placed[0] = 0xffff;
    memcpy(io.skel.joints[0], sk.joints, sizeof sk.joints);
    char sess[700], outdir[700], err[512];
    snprintf(sess, sizeof sess, "%s/walk.tmsn", dir);
    snprintf(outdir, sizeof outdir, "%s/frames", dir);
    assert_int_equal(tm_session_save(sess, &doc, &tm_fs_posix, &io, err, sizeof err), TM_SESSION_OK);
    int rc = run("animate --db '%s' --session '%s' --frames 4 --out '%s'", db, sess, outdir);
    static char out[4096];
    slurp("err", out, sizeof out);
    if (rc != 0) fail_msg("animate failed: %s", out);
    for (int k = 0; k <= 4; k++) {
        char p[800];
        snprintf(p, sizeof p, "%s/frame-%03d.png", outdir, k);
        assert_true(size_of(p) > 500);
    }
    /* consecutive frames differ (the legs moved) */
    uint32_t *a, *b;
    int w, h;
    char p0[800], p4[800];
    snprintf(p0, sizeof p0, "%s/frame-000.png", outdir);
    snprintf(p4, sizeof p4, "%s/frame-004.png", outdir);
    assert_int_equal(golden_read_png(p0, &a, &w, &h), 0);
    assert_int_equal(golden_read_png(p4, &b, &w, &h), 0);
    int differ = 0;
    for (int i = 0; i < w * h; i++) differ += (a[i] & 0xff) != (b[i] & 0xff);
    free(a);
    free(b);
    assert_true(differ > 200);
    /* without a skeleton: the sentence says to mark one */
    memset(&io.skel, 0, sizeof io.skel);
    assert_int_equal(tm_session_save(sess, &doc, &tm_fs_posix, &io, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(run("animate --db '%s' --session '%s' --frames 2 --out '%s'", db, sess, outdir), 1);
    slurp("err", out, sizeof out);
    assert_non_null(strstr(out, "skeleton"));
    tm_db_close(&tdb);
}

/* `tracemove --help` lists the subcommands; `tracemove SUB --help` prints
 * that subcommand's usage on stdout and exits 0, before any argument is
 * checked; a missing argument still fails with one sentence. */
static void test_help(void **st)
{
    (void)st;
    char out[4096];
    assert_int_equal(run("--help"), 0);
    slurp("out", out, sizeof out);
    static const char *const subs[] = { "hint", "predict", "animate", "guess" };
    for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++) {
        char want[64];
        snprintf(want, sizeof want, "tracemove %s --", subs[i]);
        assert_non_null(strstr(out, want));
    }
    for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++) {
        assert_int_equal(run("%s --help", subs[i]), 0);
        slurp("out", out, sizeof out);
        char want[64];
        snprintf(want, sizeof want, "usage: tracemove %s ", subs[i]);
        assert_non_null(strstr(out, want));
        assert_int_equal(run("%s --db /nonexistent -h", subs[i]), 0);
    }
    char err[1024];
    assert_int_equal(run("predict --db %s", db), 2);
    slurp("err", err, sizeof err);
    assert_non_null(strstr(err, "--motion NAME and --skeleton FILE are needed."));
}

/* An evemu recording with one event 49.7 days after a valid stroke: the
 * stroke counts (the duration does not wrap the 32-bit clock), at once. */
static void test_evemu_long_gap(void **st)
{
    (void)st;
    if (access(db, R_OK)) { print_message("skipped: no default database\n"); skip(); }
    char p[700];
    snprintf(p, sizeof p, "%s/late.evemu", dir);
    evemu_writer_t *w = evemu_writer_open(p, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    evemu_writer_stroke_f(w, 0.5f, 0.2f, 0.5f, 0.55f, 40, 0.5f, 0.8f);
    evemu_writer_stroke_f(w, 0.5f, 0.55f, 0.42f, 0.85f, 30, 0.6f, 0.6f);
    assert_int_equal(evemu_writer_close(w), 0);
    /* one event 2^32 − 96 ms after the first: within 100 ms of the wrap */
    FILE *f = fopen(p, "r+");
    assert_non_null(f);
    char line[256];
    unsigned long sec = 0, usec = 0;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "E: ", 3)) { sscanf(line + 3, "%lu.%lu", &sec, &usec); break; }
    unsigned long long us = (unsigned long long)sec * 1000000u + usec + (4294967296ull - 96) * 1000u;
    fseek(f, 0, SEEK_END);
    fprintf(f, "E: %llu.%06llu 0003 0000 100\nE: %llu.%06llu 0000 0000 0\n", us / 1000000u, us % 1000000u,
            us / 1000000u, us % 1000000u);
    fclose(f);
    static char err[4096];
    time_t t0 = time(NULL);
    int rc = run("hint --db '%s' --sketch '%s' --json", db, p);
    slurp("err", err, sizeof err);
    if (rc != 0) fail_msg("tracemove hint on a recording with a 49-day gap failed: %s", err);
    assert_true(time(NULL) - t0 < 20);
}

/* The station itself (SDL's dummy video driver, a replayed pen): the
 * settings file's fps is the new animation's, every bad line is reported
 * with its number, and --config naming a folder says so. */
static void test_station_settings(void **st)
{
    (void)st;
    setenv("SDL_VIDEODRIVER", "dummy", 1);
    char conf[700], rec[700], sess[700];
    snprintf(conf, sizeof conf, "%s/station.conf", dir);
    snprintf(rec, sizeof rec, "%s/station.evemu", dir);
    snprintf(sess, sizeof sess, "%s/station.tmsn", dir);
    unlink(sess);
    FILE *f = fopen(conf, "w");
    fputs("fps = 24\nkiosk = no\nwhat\ncolour = red\nfps = 99\n", f);
    fclose(f);
    evemu_writer_t *w = evemu_writer_open(rec, evemu_desc_pen());
    evemu_writer_set_frame_ms(w, 5);
    evemu_writer_stroke_f(w, 0.3f, 0.3f, 0.6f, 0.5f, 40, 0.5f, 0.8f);
    assert_int_equal(evemu_writer_close(w), 0);
    run("--no-evdev --config '%s' --session '%s' --replay '%s' --exit-after 1500", conf, sess, rec);
    static char err[8192];
    slurp("err", err, sizeof err);
    char want[3000];
    snprintf(want, sizeof want, "tracemove: %s:3: \"what\" is not of the form key = value.\n"
             "tracemove: %s:4: \"colour\" is not a setting TraceMove knows.\n"
             "tracemove: %s:5: \"fps\" needs a frame rate from 1 to 60.\n", conf, conf, conf);
    if (!strstr(err, want)) fail_msg("stderr was: %s", err);
    char why[600];
    tm_doc_init(&doc);
    if (tm_session_load(sess, &doc, &tm_fs_posix, &io, why, sizeof why) != TM_SESSION_OK) fail_msg("%s (%s)", why, err);
    assert_int_equal(doc.fps, 24);
    assert_true(tm_doc_frame_at_c(&doc, 0)->n >= 1);
    /* --config naming a folder */
    run("--no-evdev --config '%s' --session '%s' --exit-after 100", dir, sess);
    slurp("err", err, sizeof err);
    snprintf(want, sizeof want, "tracemove: The settings file %s is a folder, not a file; it was not used.\n", dir);
    if (!strstr(err, want)) fail_msg("stderr was: %s", err);
    /* a bad database and a bad session: both are told */
    char baddb[700], badsess[700];
    snprintf(baddb, sizeof baddb, "%s/bad.tmdb", dir);
    snprintf(badsess, sizeof badsess, "%s/bad.tmsn", dir);
    f = fopen(baddb, "w"); fputs("not a database, but long enough to have a header of 128 bytes ........................................................................................", f); fclose(f);
    f = fopen(badsess, "w"); fputs("not a session file at all, 32 bytes or more", f); fclose(f);
    run("--no-evdev --config '%s' --db '%s' --session '%s' --exit-after 100", conf, baddb, badsess);
    slurp("err", err, sizeof err);
    snprintf(want, sizeof want, "tracemove: %s is not a TraceMove hint database", baddb);
    if (!strstr(err, want)) fail_msg("the database's problem is not told: %s", err);
    snprintf(want, sizeof want, "tracemove: The file %s is not a TraceMove session.", badsess);
    if (!strstr(err, want)) fail_msg("the session's problem is not told: %s", err);
}

/* hint --json writes paths as JSON strings: a quote in the file name is escaped. */
static void test_hint_json_escapes(void **st)
{
    (void)st;
    if (access(db, R_OK)) { print_message("skipped: no default database\n"); skip(); }
    char p[700];
    snprintf(p, sizeof p, "%s/say \"hi\".svg", dir);
    FILE *f = fopen(p, "w");
    fputs("<svg><path d=\"M50 40 L50 110 M50 60 l-20 30 M50 60 L70 90 M50 110 L35 190 M50 110 L65 190\"/></svg>\n", f);
    fclose(f);
    assert_int_equal(run("hint --db '%s' --sketch '%s' --json", db, p), 0);
    static char out[1 << 16];
    slurp("out", out, sizeof out);
    char want[800];
    snprintf(want, sizeof want, "{\"sketch\": \"%s/say \\\"hi\\\".svg\", ", dir);
    if (strncmp(out, want, strlen(want))) fail_msg("printed: %.300s", out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_hint_four_sketch_kinds, setup),
        cmocka_unit_test_setup(test_hint_quickdraw_yoga, setup),
        cmocka_unit_test_setup(test_hint_bad_sketches, setup),
        cmocka_unit_test_setup(test_predict, setup),
        cmocka_unit_test_setup(test_animate_session, setup),
        cmocka_unit_test_setup(test_evemu_long_gap, setup),
        cmocka_unit_test_setup(test_station_settings, setup),
        cmocka_unit_test_setup(test_hint_json_escapes, setup),
        cmocka_unit_test_setup(test_help, setup),
    };
    return cmocka_run_group_tests_name("cli", tests, NULL, NULL);
}
