/* test_roundtrip.c — whatever the station saves, it loads: for every motion
 * of the default database (TRACEMOVE_DB, else $BUILD/default.tmdb), and of
 * the shared mocap library when ../shared/data is here (a motions-only
 * database built into the test's folder by $BUILD/tracemove-db), a figure
 * is drawn over one of the motion's poses, its skeleton placed, the drawing
 * rigged and "Fill" pressed until the animation holds 240 frames, with
 * Travel off and on; the station is shut down (it saves), started again on
 * the same session, and the reloaded animation must equal the saved one
 * sample for sample, skeleton for skeleton (the shared library's part is
 * skipped under a cross build's RUNNER).  Also: every coordinate stays
 * within the page plus TM_DOC_COORD_MARGIN.  Depends on the app (ui/app.h)
 * and pen_script (button taps). */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pen_script.h"
#include "motion/skeleton.h"
#include "ui/app.h"

static tm_app_t app, app2;

static const char *default_db(void)
{
    const char *p = getenv("TRACEMOVE_DB");
    static char buf[600];
    if (p && *p) return p;
    snprintf(buf, sizeof buf, "%s/default.tmdb", getenv("BUILD") ? getenv("BUILD") : "build");
    return buf;
}

/* Frames one press of Fill makes: the station's default (4) with the
 * default database; 60 with the shared library's 28 motions (the same
 * calls, fewer screen updates, to keep the suite quick). */
static int fill_frames;

static void start(tm_app_t *a, const char *db, const char *session)
{
    tm_app_config_t cfg = { .width = 1280, .height = 800, .session_path = session, .db_path = db,
                            .fill_frames = fill_frames };
    char err[1024];
    assert_int_equal(tm_app_init(a, &cfg, err, sizeof err), 0);
}

/* A side-view pose of the label's first clip, 360 units tall on the page. */
static int motion_pose(const tm_app_t *a, int label, float J[TM_JOINT_COUNT][2])
{
    const tm_animate_t *an = &a->moving.anim;
    for (int c = 0; c < an->set.n_clips; c++) {
        const tm_motion_ref_t *m = &an->clips[c];
        if (strcmp(m->label, an->labels[label]) != 0) continue;
        int view = 0;
        for (int v = 0; v < m->n_views; v++)
            if (fabsf(m->yaw_deg[v] - 90) < fabsf(m->yaw_deg[view] - 90)) view = v;
        const float *j = tm_motion_ref_joints(m, 0, view);
        float h = tm_skeleton_height(j, 2);
        float s = h > 1e-6f ? 360.0f / h : 1.0f;
        for (int k = 0; k < TM_JOINT_COUNT; k++) {
            J[k][0] = 300 + j[2 * k] * s;
            J[k][1] = 300 + j[2 * k + 1] * s;
        }
        return 1;
    }
    return 0;
}

/* A stroke along a polyline through joints a, b, c (20 samples a piece). */
static void add_limb(tm_doc_t *d, const float J[TM_JOINT_COUNT][2], int a, int b, int c)
{
    tm_sample_t s[40];
    const int seg[3] = { a, b, c };
    for (int i = 0; i < 40; i++) {
        int k = i / 20;
        float t = (float)(i % 20) / 20.0f + (i == 39 ? 0.05f : 0.0f);
        const float *p = J[seg[k]], *q = J[seg[k + 1]];
        s[i] = (tm_sample_t){ p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), 0.7f, (uint32_t)(10 * i) };
    }
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_stroke_create(d, s, 40, NULL, 0, TM_INK_WIDTH, &id), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_append(d, 0, id), TM_DOC_OK);
}

static void compare_docs(const tm_app_t *a, const tm_app_t *b, const char *what)
{
    const tm_doc_t *x = &a->doc, *y = &b->doc;
    if (x->n_frames != y->n_frames || x->cur != y->cur || x->fps != y->fps)
        fail_msg("%s: %u frames (current %u, %d fps) saved, %u (current %u, %d fps) loaded; the station said: %s",
                 what, x->n_frames, x->cur, x->fps, y->n_frames, y->cur, y->fps, b->msg.text);
    const float lo = -TM_DOC_COORD_MARGIN, hi = TM_DOC_SIZE + TM_DOC_COORD_MARGIN;
    for (uint32_t f = 0; f < x->n_frames; f++) {
        const tm_frame_t *fx = tm_doc_frame_at_c(x, f), *fy = tm_doc_frame_at_c(y, f);
        if (fx->n != fy->n) fail_msg("%s: frame %u has %u strokes saved, %u loaded", what, f, fx->n, fy->n);
        for (uint32_t i = 0; i < fx->n; i++) {
            const tm_stroke_t *sx = tm_doc_stroke_c(x, fx->strokes[i]), *sy = tm_doc_stroke_c(y, fy->strokes[i]);
            assert_non_null(sx);
            assert_non_null(sy);
            if (sx->n_samples != sy->n_samples || sx->n_curve != sy->n_curve || sx->width != sy->width ||
                sx->bone != sy->bone)
                fail_msg("%s: frame %u stroke %u differs after reloading", what, f, i);
            const tm_sample_t *px = tm_doc_stroke_samples(x, sx), *py = tm_doc_stroke_samples(y, sy);
            if (memcmp(px, py, sx->n_samples * sizeof *px) != 0)
                fail_msg("%s: frame %u stroke %u: samples differ after reloading", what, f, i);
            if (memcmp(tm_doc_stroke_curve(x, sx), tm_doc_stroke_curve(y, sy), sx->n_curve * sizeof(tm_vec2_t)))
                fail_msg("%s: frame %u stroke %u: curve differs after reloading", what, f, i);
            for (uint32_t k = 0; k < sx->n_samples; k++)
                if (!(px[k].x >= lo && px[k].x <= hi && px[k].y >= lo && px[k].y <= hi))
                    fail_msg("%s: frame %u stroke %u sample %u at (%g, %g), off the page plus margin", what, f, i,
                             k, px[k].x, px[k].y);
        }
        tm_sketch_skeleton_t *kx = tm_animate_skeleton((tm_animate_t *)&a->moving.anim, x, f);
        tm_sketch_skeleton_t *ky = tm_animate_skeleton((tm_animate_t *)&b->moving.anim, y, f);
        if (!kx != !ky) fail_msg("%s: frame %u's skeleton %s after reloading", what, f, kx ? "is lost" : "appeared");
        if (kx && (memcmp(kx->joints, ky->joints, sizeof kx->joints) || memcmp(kx->placed, ky->placed, sizeof kx->placed)))
            fail_msg("%s: frame %u's skeleton differs after reloading", what, f);
    }
}

/* One motion, travel on or off: fill to 240 frames, save, reload, compare. */
static void round_trip(const char *db, int label, int travel, const char *session)
{
    unlink(session);
    start(&app, db, session);
    assert_true(app.db_ok);
    float J[TM_JOINT_COUNT][2];
    assert_true(motion_pose(&app, label, J));
    char what[160];
    snprintf(what, sizeof what, "%s, %s", app.moving.anim.labels[label], travel ? "Travel" : "In place");
    tm_doc_t *d = &app.doc;
    add_limb(d, J, TM_JOINT_HEAD, TM_JOINT_NECK, TM_JOINT_SPINE);
    add_limb(d, J, TM_JOINT_NECK, TM_JOINT_SPINE, TM_JOINT_ROOT);
    add_limb(d, J, TM_JOINT_L_SHOULDER, TM_JOINT_L_ELBOW, TM_JOINT_L_WRIST);
    add_limb(d, J, TM_JOINT_R_SHOULDER, TM_JOINT_R_ELBOW, TM_JOINT_R_WRIST);
    add_limb(d, J, TM_JOINT_L_HIP, TM_JOINT_L_KNEE, TM_JOINT_L_ANKLE);
    add_limb(d, J, TM_JOINT_R_HIP, TM_JOINT_R_KNEE, TM_JOINT_R_ANKLE);
    d->changes++;
    tm_sketch_skeleton_t *sk = tm_animate_skeleton_new(&app.moving.anim, d, 0);
    assert_non_null(sk);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk->joints[j][0] = J[j][0];
        sk->joints[j][1] = J[j][1];
        sk->placed[j] = 1;
    }
    app.moving.anim.label = label;
    app.moving.anim.travel = travel;
    pen_script_t ps;
    ps_init(&ps, &app, 1000);
    ps_tap_button(&ps, TM_BTN_RIG);
    for (int press = 0; press < 120 && d->n_frames < TM_MAX_FRAMES; press++) {
        uint32_t before = d->n_frames;
        ps_tap_button(&ps, TM_BTN_FILL);
        if (d->n_frames == before) fail_msg("%s: Fill made no frame at %u frames: %s", what, before, app.msg.text);
    }
    assert_int_equal(d->n_frames, TM_MAX_FRAMES);
    char why[256];
    if (tm_doc_check(d, why, sizeof why)) fail_msg("%s: %s", what, why);
    tm_app_shutdown(&app);
    start(&app2, db, session);
    compare_docs(&app, &app2, what);
    tm_app_shutdown(&app2);
}

static void every_motion(const char *db, const char *dir)
{
    char session[700];
    snprintf(session, sizeof session, "%s/rt.tmsn", dir);
    start(&app, db, NULL);
    if (!app.db_ok) fail_msg("the database %s did not open: %s", db, tm_db_message(&app.db));
    int n = app.moving.anim.n_labels;
    assert_true(n >= 1);
    tm_app_shutdown(&app);
    for (int l = 0; l < n; l++)
        for (int travel = 0; travel < 2; travel++) round_trip(db, l, travel, session);
    print_message("%d motions, each 240 frames in place and travelling, saved and reloaded\n", n);
}

static void test_default_db_round_trip(void **st)
{
    (void)st;
    if (access(default_db(), R_OK) != 0) { print_message("skipped: no default database\n"); skip(); }
    fill_frames = 0;
    every_motion(default_db(), tm_test_tmpdir("roundtrip"));
}

static void test_shared_library_round_trip(void **st)
{
    (void)st;
    TM_NEED_SHARED_DATA();
    /* under a cross build's RUNNER (qemu) the 56 runs would take minutes;
     * the board's run covers the default database */
    if (getenv("RUNNER") && *getenv("RUNNER")) { print_message("skipped under RUNNER\n"); skip(); }
    const char *dir = tm_test_tmpdir("roundtrip-shared");
    const char *build = getenv("BUILD") ? getenv("BUILD") : "build";
    char db[700], cmd[2200];
    snprintf(db, sizeof db, "%s/motions.tmdb", dir);
    snprintf(cmd, sizeof cmd, "%s/tracemove-db build -q -o %s --mocap-index %s", build, db,
             tm_test_shared_path("mocap/index.tsv"));
    if (system(cmd) != 0) fail_msg("could not build the shared motions: %s", cmd);
    fill_frames = 60;
    every_motion(db, dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_db_round_trip),
        cmocka_unit_test(test_shared_library_round_trip),
    };
    return cmocka_run_group_tests_name("roundtrip", tests, NULL, NULL);
}
