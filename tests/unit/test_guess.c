/* test_guess.c — the skeleton guess (app/motion/guess.c, guess_fit.c) on
 * hand-made figures with known skeletons: stick figures (a line per bone,
 * a head circle) front with arms out and down and legs apart and
 * together, arms horizontal, side-on striding; outlines (two edges a limb,
 * an outlined torso) front and side; every joint within a tolerance of
 * the true one (5 % of the height for sticks; for outlines 10 %, 6 % on
 * average: a shoulder seen from the side is hidden in the torso), the
 * character's left on screen right in a front view, the two legs of a
 * stride on the two drawn legs; a figure without arms gets its arms from
 * the prior, flagged and named in the sentence; an empty frame and a lone
 * blob say so; a sliced guess is the one-call guess, within its budget;
 * the view the moving hint reads from a guess (sketch_view.c) is the view
 * the guess labelled: a back-view stick figure (the same lines as the
 * mirrored front view) reads as a front view, a walk seen from the side
 * as a side view, so guess and moving hint agree end to end.
 * A figure that fails is drawn to build/test-guess/<figure>.png (the
 * drawing grey, the truth green, the guess black on blue/red limbs). */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <sys/stat.h>

#include "doc/doc.h"
#include "draw/render.h"
#include "golden.h"
#include "motion/guess.h"
#include "../eval/visitor_figures.h"

static tm_doc_t doc;
static tm_guess_t g;

typedef float skel_t[TM_JOINT_COUNT][2];

static void add_poly(const float (*p)[2], int n)
{
    tm_sample_t s[1024];
    int k = 0;
    for (int i = 0; i + 1 < n; i++) {
        float dx = p[i + 1][0] - p[i][0], dy = p[i + 1][1] - p[i][1];
        int m = (int)(sqrtf(dx * dx + dy * dy) / 2.0f) + 1;
        for (int q = 0; q < m && k < 1023; q++, k++) {
            s[k] = (tm_sample_t){ p[i][0] + dx * (float)q / (float)m, p[i][1] + dy * (float)q / (float)m, 0.6f,
                                  (uint32_t)k * 5u };
        }
    }
    s[k] = (tm_sample_t){ p[n - 1][0], p[n - 1][1], 0.6f, (uint32_t)k * 5u };
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_stroke_create(&doc, s, (uint32_t)k + 1, NULL, 0, 3.0f, &id), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_append(&doc, doc.cur, id), TM_DOC_OK);
}

static void add_line(const float *a, const float *b)
{
    float p[2][2] = { { a[0], a[1] }, { b[0], b[1] } };
    add_poly((const float (*)[2])p, 2);
}

static void add_circle(const float *c, float r)
{
    float p[49][2];
    for (int i = 0; i <= 48; i++) {
        float a = (float)i / 48.0f * 6.2831853f;
        p[i][0] = c[0] + r * cosf(a);
        p[i][1] = c[1] + r * sinf(a);
    }
    add_poly((const float (*)[2])p, 49);
}

/* A stick figure: a line per bone (not neck→head), the head a circle;
 * without_arms leaves the arms out. */
static void draw_stick(const skel_t J, float head_r, int without_arms)
{
    tm_doc_init(&doc);
    add_circle(J[TM_JOINT_HEAD], head_r);
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        int c = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
        if (c == TM_JOINT_HEAD) continue;
        if (without_arms && c >= TM_JOINT_L_SHOULDER && c <= TM_JOINT_R_WRIST) continue;
        if (fabsf(J[c][0] - J[p][0]) + fabsf(J[c][1] - J[p][1]) < 1.0f) continue;
        add_line(J[p], J[c]);
    }
}

/* Two edges along a→b, w either side. */
static void add_edges(const float *a, const float *b, float w)
{
    float dx = b[0] - a[0], dy = b[1] - a[1], l = sqrtf(dx * dx + dy * dy);
    float nx = -dy / l * w, ny = dx / l * w;
    float e1[2][2] = { { a[0] + nx, a[1] + ny }, { b[0] + nx, b[1] + ny } };
    float e2[2][2] = { { a[0] - nx, a[1] - ny }, { b[0] - nx, b[1] - ny } };
    add_poly((const float (*)[2])e1, 2);
    add_poly((const float (*)[2])e2, 2);
}

/* An outline figure: the torso a closed quadrilateral through shoulders
 * and hips (widened by torso_w when they coincide, as from the side), a
 * neck line, a head circle, two edges a limb segment. */
static void draw_outline(const skel_t J, float head_r, float w, float torso_w)
{
    tm_doc_init(&doc);
    add_circle(J[TM_JOINT_HEAD], head_r);
    float t[5][2] = { { J[TM_JOINT_L_SHOULDER][0] + torso_w, J[TM_JOINT_L_SHOULDER][1] },
                      { J[TM_JOINT_R_SHOULDER][0] - torso_w, J[TM_JOINT_R_SHOULDER][1] },
                      { J[TM_JOINT_R_HIP][0] - torso_w, J[TM_JOINT_R_HIP][1] },
                      { J[TM_JOINT_L_HIP][0] + torso_w, J[TM_JOINT_L_HIP][1] },
                      { J[TM_JOINT_L_SHOULDER][0] + torso_w, J[TM_JOINT_L_SHOULDER][1] } };
    add_poly((const float (*)[2])t, 5);
    add_line(J[TM_JOINT_NECK], J[TM_JOINT_HEAD]);
    static const int seg[8][2] = {
        { TM_JOINT_L_SHOULDER, TM_JOINT_L_ELBOW }, { TM_JOINT_L_ELBOW, TM_JOINT_L_WRIST },
        { TM_JOINT_R_SHOULDER, TM_JOINT_R_ELBOW }, { TM_JOINT_R_ELBOW, TM_JOINT_R_WRIST },
        { TM_JOINT_L_HIP, TM_JOINT_L_KNEE },       { TM_JOINT_L_KNEE, TM_JOINT_L_ANKLE },
        { TM_JOINT_R_HIP, TM_JOINT_R_KNEE },       { TM_JOINT_R_KNEE, TM_JOINT_R_ANKLE },
    };
    for (int i = 0; i < 8; i++) add_edges(J[seg[i][0]], J[seg[i][1]], w);
}

static float height_of(const skel_t J, float head_r)
{
    float top = J[TM_JOINT_HEAD][1] - head_r, bot = J[TM_JOINT_L_ANKLE][1];
    if (J[TM_JOINT_R_ANKLE][1] > bot) bot = J[TM_JOINT_R_ANKLE][1];
    return bot - top;
}

static uint32_t px[600 * 600];
static uint8_t pmask[600 * 600];

static void seg(tm_image_t *img, const float *a, const float *b, float w, uint32_t c)
{
    tm_sample_t sm[2] = { { a[0], a[1], 1, 0 }, { b[0], b[1], 1, 1 } };
    tm_render_stroke(img, pmask, sm, 2, w, (tm_xform_t){ 1, 0, 0 }, (tm_rect_t){ 0, 0, 600, 600 }, c, 255);
}

static void picture(const char *what, const skel_t truth, const tm_sketch_skeleton_t *s)
{
    tm_image_t img = { px, 600, 600, 600 };
    tm_render_fill(&img, (tm_rect_t){ 0, 0, 600, 600 }, 0xffffffu);
    tm_render_frame_strokes(&img, pmask, &doc, tm_doc_frame_at(&doc, doc.cur), (tm_xform_t){ 1, 0, 0 },
                            (tm_rect_t){ 0, 0, 600, 600 }, 0xa0a0a0u, 255);
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        int c = tm_skeleton_bones[i].child, p = tm_skeleton_bones[i].parent;
        seg(&img, truth[p], truth[c], 1.5f, 0x2fa84fu);
        uint32_t col = (c >= TM_JOINT_L_SHOULDER && c <= TM_JOINT_L_WRIST) || (c >= TM_JOINT_L_HIP && c <= TM_JOINT_L_ANKLE)
                           ? 0x2f5fd0u : c >= TM_JOINT_R_SHOULDER ? 0xd03030u : 0x802080u;
        seg(&img, s->joints[p], s->joints[c], 1.2f, col);
    }
    for (int j = 0; j < TM_JOINT_COUNT; j++) seg(&img, s->joints[j], s->joints[j], 5, 0x202020u);
    char path[256], name[128];
    snprintf(name, sizeof name, "%s", what);
    for (char *c = name; *c; c++)
        if (*c == ' ' || *c == ',') *c = '-';
    mkdir("build", 0755);
    mkdir("build/test-guess", 0755);
    snprintf(path, sizeof path, "build/test-guess/%s.png", name);
    golden_write_png(path, px, 600, 600, 600);
}

/* Every joint of the guess within tol · height of the truth; with
 * either_side, a pair may be matched swapped as a whole chain (side views,
 * where the drawing cannot tell near from far). */
static void expect_fit(const char *what, const skel_t truth, float head_r, float tol, float mean_tol,
                       int either_side, tm_sketch_skeleton_t *out)
{
    float sum = 0;
    char msg[256];
    tm_guess_status_t st = tm_guess_skeleton(&doc, doc.cur, NULL, &g, out, msg, sizeof msg);
    assert_int_equal(st, TM_GUESS_OK);
    float h = height_of(truth, head_r);
    for (int j = 0; j < TM_JOINT_COUNT; j++) assert_int_equal(out->placed[j], 1);
    static const int chains[4] = { TM_JOINT_L_SHOULDER, TM_JOINT_L_HIP, -1, -1 };
    int swapped[2] = { 0, 0 };
    if (either_side)
        for (int c = 0; c < 2; c++) {
            int a = chains[c];
            float same = 0, swap = 0;
            for (int q = 0; q < 3; q++) {
                same += hypotf(out->joints[a + q][0] - truth[a + q][0], out->joints[a + q][1] - truth[a + q][1]);
                swap += hypotf(out->joints[a + q][0] - truth[a + 3 + q][0], out->joints[a + q][1] - truth[a + 3 + q][1]);
            }
            swapped[c] = swap < same;
        }
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        int t = j;
        if ((j >= TM_JOINT_L_SHOULDER && j <= TM_JOINT_R_WRIST && swapped[0]) ||
            (j >= TM_JOINT_L_HIP && swapped[1]))
            t = (int)tm_skeleton_joint_mirror((tm_joint_t)j);
        float e = hypotf(out->joints[j][0] - truth[t][0], out->joints[j][1] - truth[t][1]) / h;
        sum += e;
        if (e > tol) {
            picture(what, truth, out);
            print_message("readings: stick ok %d ends %d arms %d legs %d; outline ok %d ends %d arms %d legs %d\n",
                          g.fit[0].ok, g.fit[0].ends, g.fit[0].arms_found, g.fit[0].legs_found, g.fit[1].ok,
                          g.fit[1].ends, g.fit[1].arms_found, g.fit[1].legs_found);
        }
        if (e > tol)
            fail_msg("%s: %s at (%.1f, %.1f), true (%.1f, %.1f): %.1f %% of the height (tolerance %.0f %%)", what,
                     tm_skeleton_joint_name((tm_joint_t)j), out->joints[j][0], out->joints[j][1], truth[t][0],
                     truth[t][1], 100 * e, 100 * tol);
        assert_int_equal(g.guessed[j], 0);
    }
    if (sum / TM_JOINT_COUNT > mean_tol) {
        picture(what, truth, out);
        fail_msg("%s: mean error %.1f %% of the height (tolerance %.0f %%)", what, 100 * sum / TM_JOINT_COUNT,
                 100 * mean_tol);
    }
}

/* Front view, arms out 45°, legs apart. */
static const skel_t front_45 = {
    [TM_JOINT_ROOT] = { 300, 300 },        [TM_JOINT_SPINE] = { 300, 235 },      [TM_JOINT_NECK] = { 300, 185 },
    [TM_JOINT_HEAD] = { 300, 150 },        [TM_JOINT_L_SHOULDER] = { 300, 188 }, [TM_JOINT_L_ELBOW] = { 343, 229 },
    [TM_JOINT_L_WRIST] = { 384, 273 },     [TM_JOINT_R_SHOULDER] = { 300, 188 }, [TM_JOINT_R_ELBOW] = { 257, 229 },
    [TM_JOINT_R_WRIST] = { 216, 273 },     [TM_JOINT_L_HIP] = { 300, 300 },      [TM_JOINT_L_KNEE] = { 322, 380 },
    [TM_JOINT_L_ANKLE] = { 342, 460 },     [TM_JOINT_R_HIP] = { 300, 300 },      [TM_JOINT_R_KNEE] = { 278, 380 },
    [TM_JOINT_R_ANKLE] = { 258, 460 },
};

static void test_stick_front_arms_out(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    draw_stick(front_45, 24, 0);
    expect_fit("stick, front, arms out", front_45, 24, 0.05f, 0.03f, 0, &s);
    /* the character's left on screen right */
    assert_true(s.joints[TM_JOINT_L_WRIST][0] > s.joints[TM_JOINT_R_WRIST][0] + 100);
    assert_true(s.joints[TM_JOINT_L_ANKLE][0] > s.joints[TM_JOINT_R_ANKLE][0] + 50);
    assert_int_equal(g.left_on_right, 1);
    assert_int_equal(g.outline, 0);
}

/* Arms hanging close to the body, legs nearly together: strokes that
 * leave one point at a small angle. */
static const skel_t front_down = {
    [TM_JOINT_ROOT] = { 300, 300 },        [TM_JOINT_SPINE] = { 300, 235 },      [TM_JOINT_NECK] = { 300, 185 },
    [TM_JOINT_HEAD] = { 300, 150 },        [TM_JOINT_L_SHOULDER] = { 300, 188 }, [TM_JOINT_L_ELBOW] = { 314, 243 },
    [TM_JOINT_L_WRIST] = { 326, 295 },     [TM_JOINT_R_SHOULDER] = { 300, 188 }, [TM_JOINT_R_ELBOW] = { 286, 243 },
    [TM_JOINT_R_WRIST] = { 274, 295 },     [TM_JOINT_L_HIP] = { 300, 300 },      [TM_JOINT_L_KNEE] = { 306, 380 },
    [TM_JOINT_L_ANKLE] = { 312, 460 },     [TM_JOINT_R_HIP] = { 300, 300 },      [TM_JOINT_R_KNEE] = { 294, 380 },
    [TM_JOINT_R_ANKLE] = { 288, 460 },
};

static void test_stick_front_arms_down(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    draw_stick(front_down, 24, 0);
    expect_fit("stick, front, arms down, legs together", front_down, 24, 0.05f, 0.03f, 0, &s);
    assert_true(s.joints[TM_JOINT_L_WRIST][0] > s.joints[TM_JOINT_R_WRIST][0]);
    /* paired joints stay apart where the drawing has them apart */
    assert_true(fabsf(s.joints[TM_JOINT_L_ANKLE][0] - s.joints[TM_JOINT_R_ANKLE][0]) > 15);
}

/* Arms horizontal, legs apart. */
static const skel_t front_horizontal = {
    [TM_JOINT_ROOT] = { 300, 300 },        [TM_JOINT_SPINE] = { 300, 235 },      [TM_JOINT_NECK] = { 300, 185 },
    [TM_JOINT_HEAD] = { 300, 150 },        [TM_JOINT_L_SHOULDER] = { 300, 190 }, [TM_JOINT_L_ELBOW] = { 355, 192 },
    [TM_JOINT_L_WRIST] = { 405, 194 },     [TM_JOINT_R_SHOULDER] = { 300, 190 }, [TM_JOINT_R_ELBOW] = { 245, 192 },
    [TM_JOINT_R_WRIST] = { 195, 194 },     [TM_JOINT_L_HIP] = { 300, 300 },      [TM_JOINT_L_KNEE] = { 318, 380 },
    [TM_JOINT_L_ANKLE] = { 336, 460 },     [TM_JOINT_R_HIP] = { 300, 300 },      [TM_JOINT_R_KNEE] = { 282, 380 },
    [TM_JOINT_R_ANKLE] = { 264, 460 },
};

static void test_stick_arms_horizontal(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    draw_stick(front_horizontal, 24, 0);
    expect_fit("stick, front, arms horizontal", front_horizontal, 24, 0.05f, 0.03f, 0, &s);
}

/* Side view, striding: the front leg straight, the back knee bent, the
 * arms swinging the other way. */
static const skel_t side_stride = {
    [TM_JOINT_ROOT] = { 300, 300 },        [TM_JOINT_SPINE] = { 298, 235 },      [TM_JOINT_NECK] = { 296, 185 },
    [TM_JOINT_HEAD] = { 294, 150 },        [TM_JOINT_L_SHOULDER] = { 296, 188 }, [TM_JOINT_L_ELBOW] = { 318, 238 },
    [TM_JOINT_L_WRIST] = { 345, 280 },     [TM_JOINT_R_SHOULDER] = { 296, 188 }, [TM_JOINT_R_ELBOW] = { 276, 240 },
    [TM_JOINT_R_WRIST] = { 262, 290 },     [TM_JOINT_L_HIP] = { 300, 300 },      [TM_JOINT_L_KNEE] = { 268, 378 },
    [TM_JOINT_L_ANKLE] = { 245, 460 },     [TM_JOINT_R_HIP] = { 300, 300 },      [TM_JOINT_R_KNEE] = { 322, 382 },
    [TM_JOINT_R_ANKLE] = { 370, 452 },
};

static void test_stick_side_striding(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    draw_stick(side_stride, 24, 0);
    expect_fit("stick, side, striding", side_stride, 24, 0.05f, 0.03f, 1, &s);
    /* the two legs on the two drawn legs, each knee with its own ankle */
    assert_true(fabsf(s.joints[TM_JOINT_L_ANKLE][0] - s.joints[TM_JOINT_R_ANKLE][0]) > 80);
    int l_front = s.joints[TM_JOINT_L_ANKLE][0] < 300;
    assert_int_equal(s.joints[TM_JOINT_L_KNEE][0] < 300, l_front);
}

/* Outline, front, arms out, legs apart. */
static const skel_t outline_front = {
    [TM_JOINT_ROOT] = { 300, 300 },        [TM_JOINT_SPINE] = { 300, 245 },      [TM_JOINT_NECK] = { 300, 190 },
    [TM_JOINT_HEAD] = { 300, 152 },        [TM_JOINT_L_SHOULDER] = { 335, 200 }, [TM_JOINT_L_ELBOW] = { 372, 238 },
    [TM_JOINT_L_WRIST] = { 405, 278 },     [TM_JOINT_R_SHOULDER] = { 265, 200 }, [TM_JOINT_R_ELBOW] = { 228, 238 },
    [TM_JOINT_R_WRIST] = { 195, 278 },     [TM_JOINT_L_HIP] = { 322, 300 },      [TM_JOINT_L_KNEE] = { 335, 380 },
    [TM_JOINT_L_ANKLE] = { 345, 460 },     [TM_JOINT_R_HIP] = { 278, 300 },      [TM_JOINT_R_KNEE] = { 265, 380 },
    [TM_JOINT_R_ANKLE] = { 255, 460 },
};

static void test_outline_front(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    draw_outline(outline_front, 24, 7, 0);
    expect_fit("outline, front", outline_front, 24, 0.10f, 0.06f, 0, &s);
    assert_int_equal(g.outline, 1);
    assert_true(s.joints[TM_JOINT_L_WRIST][0] > s.joints[TM_JOINT_R_WRIST][0]);
}

/* Outline, side view, striding, arms swinging clear of the body. */
static const skel_t outline_side = {
    [TM_JOINT_ROOT] = { 300, 300 },        [TM_JOINT_SPINE] = { 300, 245 },      [TM_JOINT_NECK] = { 300, 190 },
    [TM_JOINT_HEAD] = { 298, 152 },        [TM_JOINT_L_SHOULDER] = { 300, 200 }, [TM_JOINT_L_ELBOW] = { 335, 240 },
    [TM_JOINT_L_WRIST] = { 372, 268 },     [TM_JOINT_R_SHOULDER] = { 300, 200 }, [TM_JOINT_R_ELBOW] = { 265, 242 },
    [TM_JOINT_R_WRIST] = { 232, 275 },     [TM_JOINT_L_HIP] = { 300, 300 },      [TM_JOINT_L_KNEE] = { 270, 380 },
    [TM_JOINT_L_ANKLE] = { 250, 460 },     [TM_JOINT_R_HIP] = { 300, 300 },      [TM_JOINT_R_KNEE] = { 330, 380 },
    [TM_JOINT_R_ANKLE] = { 350, 460 },
};

static void test_outline_side(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    draw_outline(outline_side, 24, 7, 14);
    expect_fit("outline, side, striding", outline_side, 24, 0.10f, 0.06f, 1, &s);
    assert_true(fabsf(s.joints[TM_JOINT_L_ANKLE][0] - s.joints[TM_JOINT_R_ANKLE][0]) > 60);
}

/* No arms drawn: they come from the prior, flagged, and the sentence
 * names them; head, trunk and legs are on the drawing. */
static void test_no_arms_flagged(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    char msg[256];
    draw_stick(front_45, 24, 1);
    assert_int_equal(tm_guess_skeleton(&doc, doc.cur, NULL, &g, &s, msg, sizeof msg), TM_GUESS_PARTIAL);
    for (int j = TM_JOINT_L_SHOULDER; j <= TM_JOINT_R_WRIST; j++) assert_int_equal(g.guessed[j], 1);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        if (j >= TM_JOINT_L_SHOULDER && j <= TM_JOINT_R_WRIST) continue;
        assert_int_equal(g.guessed[j], 0);
        float e = hypotf(s.joints[j][0] - front_45[j][0], s.joints[j][1] - front_45[j][1]);
        if (e > 0.05f * 336) picture("no arms", front_45, &s);
        if (e > 0.05f * 336) fail_msg("%s is %.1f units off", tm_skeleton_joint_name((tm_joint_t)j), e);
    }
    assert_non_null(strstr(msg, "left arm"));
    assert_non_null(strstr(msg, "right arm"));
    assert_non_null(strstr(msg, "guess"));
    /* the guessed arms hang from the found trunk, apart */
    assert_true(s.joints[TM_JOINT_L_WRIST][0] > s.joints[TM_JOINT_R_WRIST][0] + 20);
    assert_true(s.joints[TM_JOINT_L_SHOULDER][1] < s.joints[TM_JOINT_ROOT][1]);
}

static void test_empty_and_blob(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    char msg[256];
    tm_doc_init(&doc);
    assert_int_equal(tm_guess_skeleton(&doc, doc.cur, NULL, &g, &s, msg, sizeof msg), TM_GUESS_EMPTY);
    assert_non_null(strstr(msg, "Draw a figure"));
    assert_true(tm_sketch_skeleton_complete(&s));
    /* a lone circle is no figure: the prior fitted to it, all flagged */
    float c[2] = { 300, 300 };
    add_circle(c, 40);
    tm_guess_status_t st = tm_guess_skeleton(&doc, doc.cur, NULL, &g, &s, msg, sizeof msg);
    assert_true(st == TM_GUESS_NO_FIGURE);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        assert_int_equal(g.guessed[j], 1);
        assert_true(s.joints[j][0] > 250 && s.joints[j][0] < 350 && s.joints[j][1] > 250 && s.joints[j][1] < 350);
    }
    assert_non_null(strstr(msg, "No figure"));
    assert_int_equal(tm_guess_skeleton(&doc, 5, NULL, &g, &s, msg, sizeof msg), TM_GUESS_BAD_ARG);
}

/* Small slices give the one-call result; no slice goes far past its
 * budget (one work item at most). */
static void test_sliced(void **state)
{
    (void)state;
    tm_sketch_skeleton_t one, sliced;
    char msg[256];
    draw_outline(outline_front, 24, 7, 0);
    tm_guess_skeleton(&doc, doc.cur, NULL, &g, &one, msg, sizeof msg);
    assert_int_equal(tm_guess_begin(&g, &doc, doc.cur, NULL), TM_GUESS_OK);
    int n = 0;
    while (!tm_guess_step(&g, 200)) n++;
    assert_true(n >= 3);
    assert_true(g.max_slice_units <= 200 + TM_GUESS_ITEM_MAX_UNITS);
    tm_guess_result(&g, &sliced, msg, sizeof msg);
    assert_memory_equal(one.joints, sliced.joints, sizeof one.joints);
}

/* An image (the PNG path of the CLI) reads like the strokes. */
static void test_image(void **state)
{
    (void)state;
    static uint8_t grey[300 * 300];
    memset(grey, 255, sizeof grey);
    draw_stick(front_45, 24, 0);
    const tm_frame_t *f = tm_doc_frame_at_c(&doc, doc.cur);
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *st = tm_doc_stroke_c(&doc, f->strokes[i]);
        const tm_sample_t *p = tm_doc_stroke_samples(&doc, st);
        for (uint32_t k = 0; k < st->n_samples; k++) {
            int x = (int)(p[k].x / 2), y = (int)(p[k].y / 2);
            grey[y * 300 + x] = 0;
        }
    }
    tm_sketch_skeleton_t s;
    char msg[256];
    assert_int_equal(tm_guess_begin_image(&g, grey, 300, NULL), TM_GUESS_OK);
    while (!tm_guess_step(&g, TM_GUESS_SLICE_UNITS)) {}
    assert_int_equal(tm_guess_result(&g, &s, msg, sizeof msg), TM_GUESS_OK);
    float h = height_of(front_45, 24);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        float e = hypotf(s.joints[j][0] - front_45[j][0], s.joints[j][1] - front_45[j][1]) / h;
        /* no stroke ends in an image: junctions of strokes at a small
         * angle are less sharp */
        if (e > 0.08f) fail_msg("image: %s %.1f %% off", tm_skeleton_joint_name((tm_joint_t)j), 100 * e);
    }
}

/* The view the moving hint reads from the guess of a visitor figure. */
static tm_moving_hint_sketch_view_t view_of_guess(vf_view_t v, vf_arms_t a, vf_legs_t l, int *left_on_right)
{
    vf_spec_t sp = { v, a, l, VF_ADULT, VF_STICK };
    vf_figure_t fig;
    vf_make(&sp, 320, 300, 310, &fig);
    vf_hand = (vf_hand_t){ 0.006f, 0.012f, fig.height, 4242u + (unsigned)v * 31u + (unsigned)a * 7u + (unsigned)l, 0 };
    tm_doc_init(&doc);
    assert_int_equal(vf_draw(&doc, &sp, &fig), 0);
    vf_hand = (vf_hand_t){ 0 };
    tm_sketch_skeleton_t sk;
    char msg[200];
    tm_guess_skeleton(&doc, doc.cur, NULL, &g, &sk, msg, sizeof msg);
    *left_on_right = sk.joints[TM_JOINT_L_WRIST][0] > sk.joints[TM_JOINT_R_WRIST][0];
    return tm_moving_hint_sketch_view(&sk).view;
}

static void test_view_agrees_with_moving_hint(void **st)
{
    (void)st;
    int lr;
    /* front, and back (the same lines mirrored): both read facing us */
    assert_int_equal(view_of_guess(VF_FRONT, VF_ARMS_OUT, VF_LEGS_APART, &lr), TM_MOVING_HINT_SKETCH_FRONT);
    assert_true(lr);
    assert_int_equal(view_of_guess(VF_BACK, VF_ARMS_OUT, VF_LEGS_APART, &lr), TM_MOVING_HINT_SKETCH_FRONT);
    assert_true(lr);
    assert_int_equal(view_of_guess(VF_BACK, VF_ARMS_45, VF_LEGS_APART, &lr), TM_MOVING_HINT_SKETCH_FRONT);
    /* a walk from the side, either way: the legs swing against the arms */
    assert_int_equal(view_of_guess(VF_SIDE_LEFT, VF_ARMS_45, VF_LEGS_STRIDE, &lr), TM_MOVING_HINT_SKETCH_SIDE);
    assert_int_equal(view_of_guess(VF_SIDE_RIGHT, VF_ARMS_OUT, VF_LEGS_STRIDE, &lr), TM_MOVING_HINT_SKETCH_SIDE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stick_front_arms_out), cmocka_unit_test(test_stick_front_arms_down),
        cmocka_unit_test(test_stick_arms_horizontal), cmocka_unit_test(test_stick_side_striding),
        cmocka_unit_test(test_outline_front),        cmocka_unit_test(test_outline_side),
        cmocka_unit_test(test_no_arms_flagged),      cmocka_unit_test(test_empty_and_blob),
        cmocka_unit_test(test_sliced),               cmocka_unit_test(test_image),
        cmocka_unit_test(test_view_agrees_with_moving_hint),
    };
    return cmocka_run_group_tests_name("guess", tests, NULL, NULL);
}
