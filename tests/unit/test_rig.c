/* test_rig.c — rigging and deformation (app/motion/rig.c): binding matrices of
 * eq. 3 with the numbers written out, the automatic weights, partition of
 * unity (a rigid motion of the whole skeleton moves every point rigidly), a
 * stroke on a bone turning by 90°, stretching that keeps a limb joined,
 * manual re-attachment, and frame deformation through the document: counts
 * kept, pressure and time kept, one undo step, no allocation. */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_count.h"
#include "doc/doc.h"
#include "motion/rig.h"
#include "motion/skeleton.h"

static tm_doc_t g_doc;
static tm_rig_t g_rig;

static void assert_near(double got, double want, double tol, const char *what)
{
    if (fabs(got - want) > tol)
        fail_msg("%s: got %.6f, want %.6f (tol %g)", what, got, want, tol);
}

/* A standing figure, document units, y down. */
static void figure(tm_sketch_skeleton_t *s)
{
    static const float j[TM_JOINT_COUNT][2] = {
        { 300, 300 }, { 300, 240 }, { 300, 190 }, { 300, 160 },
        { 330, 195 }, { 360, 250 }, { 390, 300 },
        { 270, 195 }, { 240, 250 }, { 210, 300 },
        { 320, 305 }, { 325, 400 }, { 330, 490 },
        { 280, 305 }, { 275, 400 }, { 270, 490 },
    };
    memcpy(s->joints, j, sizeof j);
    memset(s->placed, 1, sizeof s->placed);
}

/* Adds a stroke of n samples from a to b, each pushed sideways by off
 * (perpendicular), to frame 0; pressure and time vary per sample. */
static tm_stroke_id_t add_line(tm_doc_t *doc, float ax, float ay, float bx, float by,
                               float off, int n)
{
    tm_sample_t s[256];
    float dx = bx - ax, dy = by - ay, l = sqrtf(dx * dx + dy * dy);
    float nx = -dy / l, ny = dx / l;
    for (int i = 0; i < n; i++) {
        float t = n > 1 ? (float)i / (float)(n - 1) : 0;
        /* a slight wave so the curve fit needs several segments */
        float w = off + 3.0f * sinf(t * 9.0f);
        s[i].x = ax + t * dx + w * nx;
        s[i].y = ay + t * dy + w * ny;
        s[i].p = 0.2f + 0.6f * t;
        s[i].t = (uint32_t)(i * 8);
    }
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_stroke_create(doc, s, (uint32_t)n, NULL, 0, 4.0f, &id), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_append(doc, 0, id), TM_DOC_OK);
    return id;
}

static void apply_affine(const float m[6], float x, float y, float *ox, float *oy)
{
    *ox = m[0] * x + m[1] * y + m[2];
    *oy = m[3] * x + m[4] * y + m[5];
}

/* ---- eq. 3 ------------------------------------------------------------------ */
static void test_binding_matrix(void **state)
{
    (void)state;
    float j[TM_JOINT_COUNT][2] = { { 0 } };
    j[TM_JOINT_ROOT][0] = 10;  j[TM_JOINT_ROOT][1] = 20;
    j[TM_JOINT_SPINE][0] = 10; j[TM_JOINT_SPINE][1] = 50;
    j[TM_JOINT_L_HIP][0] = 40; j[TM_JOINT_L_HIP][1] = 20;
    j[TM_JOINT_L_KNEE][0] = 43; j[TM_JOINT_L_KNEE][1] = 24;
    float m[6], x, y;

    /* Bone 0 root (10,20) -> spine (10,50): already along +Y, so R = I and
     * B = T(-10,-20) = [1 0 -10; 0 1 -20]. */
    tm_rig_binding_matrix(j, 0, m);
    const float b0[6] = { 1, 0, -10, 0, 1, -20 };
    for (int i = 0; i < 6; i++) assert_near(m[i], b0[i], 1e-6, "B spine");

    /* Bone 9 root (10,20) -> l_hip (40,20): along +X.  The bone is +Y
     * turned by -90° (R(a) = [c -s; s c] takes (0,1) to (-sin a, cos a) =
     * (1,0) at a = -90°), so B = R(+90°)·T(-J) = [0 -1; 1 0]·T(-10,-20):
     *   x' = -(y - 20) = -y + 20,   y' = x - 10  ->  [0 -1 20; 1 0 -10]. */
    tm_rig_binding_matrix(j, 9, m);
    const float b9[6] = { 0, -1, 20, 1, 0, -10 };
    for (int i = 0; i < 6; i++) assert_near(m[i], b9[i], 1e-6, "B hip");
    apply_affine(m, 40, 20, &x, &y);          /* the child joint: (0, 30) */
    assert_near(x, 0, 1e-6, "hip child x");
    assert_near(y, 30, 1e-6, "hip child y = length");
    apply_affine(m, 10, 20, &x, &y);          /* the parent joint: origin */
    assert_near(x, 0, 1e-6, "origin x");
    assert_near(y, 0, 1e-6, "origin y");

    /* Bone 10 l_hip (40,20) -> l_knee (43,24): u = (0.6, 0.8), length 5.
     * R = [u_y -u_x; u_x u_y] = [0.8 -0.6; 0.6 0.8];
     * translation = -R·(40,20) = -(0.8·40 - 0.6·20, 0.6·40 + 0.8·20)
     *             = (-20, -40). */
    tm_rig_binding_matrix(j, 10, m);
    const float b10[6] = { 0.8f, -0.6f, -20, 0.6f, 0.8f, -40 };
    for (int i = 0; i < 6; i++) assert_near(m[i], b10[i], 1e-5, "B thigh");
    apply_affine(m, 43, 24, &x, &y);
    assert_near(x, 0, 1e-5, "knee x");
    assert_near(y, 5, 1e-5, "knee y");
    /* A point 2 units to the bone's right-hand side in screen terms: the
     * normal (u_y, -u_x) = (0.8, -0.6) from the parent joint gives x' = 2. */
    apply_affine(m, 40 + 1.6f, 20 - 1.2f, &x, &y);
    assert_near(x, 2, 1e-5, "across x");
    assert_near(y, 0, 1e-5, "across y");
}

/* ---- weights ------------------------------------------------------------------ */
static void test_point_weights(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s;
    figure(&s);
    float eps = 0.01f * tm_sketch_skeleton_height(&s);
    /* Exactly on the left elbow: upper arm (bone 4) and forearm (bone 5)
     * share it half and half. */
    tm_rig_point_t p = tm_rig_point_weights(s.joints, eps, 360, 250);
    assert_int_equal(p.bone[0], 4);
    assert_int_equal(p.bone[1], 5);
    assert_near(p.w / 65535.0, 0.5, 1e-4, "elbow shares");
    /* Mid forearm, 5 units off the axis: the forearm almost alone. */
    float mx = 375, my = 275, nx = -50 / sqrtf(3400), ny = 30 / sqrtf(3400);
    p = tm_rig_point_weights(s.joints, eps, mx + 5 * nx, my + 5 * ny);
    assert_int_equal(p.bone[0], 5);
    assert_true(p.w / 65535.0 > 0.99);
    /* Just past the elbow along the forearm, a limb's width off: blended,
     * the forearm weighing more. */
    p = tm_rig_point_weights(s.joints, eps, 360 + 3 + 6 * nx, 255 + 6 * ny);
    assert_int_equal(p.bone[0], 5);
    assert_int_equal(p.bone[1], 4);
    assert_true(p.w / 65535.0 > 0.5 && p.w / 65535.0 < 0.95);
    /* Every second bone is adjacent to the first: a grid over the canvas. */
    for (int y = 100; y < 560; y += 23)
        for (int x = 150; x < 460; x += 19) {
            p = tm_rig_point_weights(s.joints, eps, (float)x, (float)y);
            assert_true(p.bone[0] < TM_BONE_COUNT && p.bone[1] < TM_BONE_COUNT);
            if (p.bone[0] != p.bone[1]) {
                int a = p.bone[0], b = p.bone[1];
                int ca = tm_skeleton_bones[a].child, pa = tm_skeleton_bones[a].parent;
                int cb = tm_skeleton_bones[b].child, pb = tm_skeleton_bones[b].parent;
                assert_true(pa == pb || ca == pb || pa == cb);
                assert_true(p.w >= 32767);   /* the nearest bone weighs most */
            }
        }
}

/* ---- the document fixture ---------------------------------------------------- */
/* Strokes along every bone on both sides, plus across the joints. */
static uint32_t drawing(tm_doc_t *doc, const tm_sketch_skeleton_t *s)
{
    tm_doc_init(doc);
    uint32_t n = 0;
    for (int i = 0; i < TM_BONE_COUNT; i++) {
        const float *a = s->joints[tm_skeleton_bones[i].parent];
        const float *b = s->joints[tm_skeleton_bones[i].child];
        add_line(doc, a[0], a[1], b[0], b[1], 7, 40);
        add_line(doc, a[0], a[1], b[0], b[1], -7, 40);
        n += 2;
    }
    add_line(doc, 280, 130, 320, 130, 0, 30);   /* top of the head */
    add_line(doc, 320, 305, 330, 490, 9, 90);   /* the whole left leg */
    return n + 2;
}

static void pose_moved(const tm_sketch_skeleton_t *s, tm_sketch_skeleton_t *t,
                       float ang_deg, float tx, float ty)
{
    float c = cosf(ang_deg * (float)M_PI / 180), sn = sinf(ang_deg * (float)M_PI / 180);
    *t = *s;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        float x = s->joints[j][0] - 300, y = s->joints[j][1] - 300;
        t->joints[j][0] = 300 + c * x - sn * y + tx;
        t->joints[j][1] = 300 + sn * x + c * y + ty;
    }
}

/* Weights sum to one: under a rigid motion of the whole skeleton every
 * bone's transform is that motion, so only a partition of unity moves every
 * sample and control point by exactly it. */
static void test_partition_of_unity(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s, t;
    figure(&s);
    uint32_t n = drawing(&g_doc, &s);
    assert_int_equal(tm_rig_bind_frame(&g_rig, &g_doc, 0, &s), TM_RIG_OK);
    assert_int_equal(g_rig.n_strokes, n);
    pose_moved(&s, &t, 30, 25, -10);
    tm_rig_pose_t pose;
    tm_rig_pose_make(&pose, s.joints, t.joints);
    float c = cosf((float)M_PI / 6), sn = sinf((float)M_PI / 6);
    const tm_frame_t *f = tm_doc_frame_at_c(&g_doc, 0);
    for (uint32_t k = 0; k < f->n; k++) {
        const tm_stroke_t *st = tm_doc_stroke_c(&g_doc, f->strokes[k]);
        const tm_rig_stroke_t *rs = &g_rig.strokes[k];
        assert_int_equal(rs->n_samples, st->n_samples);
        assert_int_equal(rs->n_curve, st->n_curve);
        for (uint32_t i = 0; i < rs->n_samples + rs->n_curve; i++) {
            float x, y;
            if (i < rs->n_samples) {
                x = tm_doc_stroke_samples(&g_doc, st)[i].x;
                y = tm_doc_stroke_samples(&g_doc, st)[i].y;
            } else {
                x = tm_doc_stroke_curve(&g_doc, st)[i - rs->n_samples].x;
                y = tm_doc_stroke_curve(&g_doc, st)[i - rs->n_samples].y;
            }
            tm_rig_point_t p = g_rig.points[rs->off + i];
            double w0 = p.w / 65535.0, w1 = 1.0 - w0;
            assert_near(w0 + w1, 1.0, 1e-12, "weights sum to one");
            assert_true(w0 >= 0 && w0 <= 1);
            tm_vec2_t q = tm_rig_deform_point(&pose, p, x, y);
            float ex = 300 + c * (x - 300) - sn * (y - 300) + 25;
            float ey = 300 + sn * (x - 300) + c * (y - 300) - 10;
            assert_near(q.x, ex, 2e-3, "rigid x");
            assert_near(q.y, ey, 2e-3, "rigid y");
        }
    }
}

/* A stroke bound to the left forearm turns with it by 90° about the elbow. */
static void test_stroke_turns_with_bone(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s, t;
    figure(&s);
    tm_doc_init(&g_doc);
    tm_stroke_id_t manual = add_line(&g_doc, 362, 262, 390, 310, 4, 30);
    tm_stroke_id_t autom = add_line(&g_doc, 371, 268, 384, 290, 5, 12);
    tm_doc_stroke(&g_doc, manual)->bone = 5;
    assert_int_equal(tm_rig_bind_frame(&g_rig, &g_doc, 0, &s), TM_RIG_OK);
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, 0), 5);
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, 1), 5);
    /* New wrist: elbow (360,250) + R·(30,50) with R = [0 -1; 1 0] (a quarter
     * turn, clockwise on the y-down screen) = (360-50, 250+30) = (310,280). */
    t = s;
    t.joints[TM_JOINT_L_WRIST][0] = 310;
    t.joints[TM_JOINT_L_WRIST][1] = 280;
    assert_int_equal(tm_rig_deform_frame(&g_rig, &g_doc, t.joints, TM_RIG_NEW_FRAME, NULL),
                     TM_RIG_OK);
    const tm_frame_t *f0 = tm_doc_frame_at_c(&g_doc, 0), *f1 = tm_doc_frame_at_c(&g_doc, 1);
    assert_int_equal(f1->n, 2);
    for (int k = 0; k < 2; k++) {
        const tm_stroke_t *a = tm_doc_stroke_c(&g_doc, f0->strokes[k]);
        const tm_stroke_t *b = tm_doc_stroke_c(&g_doc, f1->strokes[k]);
        const tm_sample_t *sa = tm_doc_stroke_samples(&g_doc, a);
        const tm_sample_t *sb = tm_doc_stroke_samples(&g_doc, b);
        /* The manual stroke exactly; the automatic one, drawn along the
         * middle of the forearm, to within a small blend near the elbow. */
        double tol = k == 0 ? 1e-3 : 0.6;
        for (uint32_t i = 0; i < a->n_samples; i++) {
            double dx = sa[i].x - 360, dy = sa[i].y - 250;
            assert_near(sb[i].x, 360 - dy, tol, "turned x");
            assert_near(sb[i].y, 250 + dx, tol, "turned y");
        }
    }
    assert_int_equal(tm_doc_stroke_c(&g_doc, f1->strokes[0])->bone, 5);
    assert_int_equal(tm_doc_stroke_c(&g_doc, f1->strokes[1])->bone, TM_STROKE_RIG_AUTO);
    (void)autom;
}

/* Stretching the thigh by half again keeps the leg in one piece. */
static void test_stretch_keeps_limb_joined(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s, t;
    figure(&s);
    tm_doc_init(&g_doc);
    /* Along the left leg, samples ~2 units apart, one exactly on the knee. */
    tm_sample_t smp[200];
    int n = 0;
    for (int i = 0; i <= 92; i++) {
        float u = (float)i / 92.0f;
        const float *a = s.joints[TM_JOINT_L_HIP], *k = s.joints[TM_JOINT_L_KNEE],
                    *b = s.joints[TM_JOINT_L_ANKLE];
        float x = u < 0.5f ? a[0] + (k[0] - a[0]) * 2 * u : k[0] + (b[0] - k[0]) * (2 * u - 1);
        float y = u < 0.5f ? a[1] + (k[1] - a[1]) * 2 * u : k[1] + (b[1] - k[1]) * (2 * u - 1);
        smp[n++] = (tm_sample_t){ x, y, 0.5f, (uint32_t)i };
    }
    smp[46].x = s.joints[TM_JOINT_L_KNEE][0];
    smp[46].y = s.joints[TM_JOINT_L_KNEE][1];
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_stroke_create(&g_doc, smp, (uint32_t)n, NULL, 0, 3, &id), 0);
    assert_int_equal(tm_doc_frame_append(&g_doc, 0, id), 0);
    assert_int_equal(tm_rig_bind_frame(&g_rig, &g_doc, 0, &s), TM_RIG_OK);
    /* New knee 1.5× as far from the hip; the shin moves along unchanged. */
    t = s;
    float kx = s.joints[TM_JOINT_L_KNEE][0] - s.joints[TM_JOINT_L_HIP][0];
    float ky = s.joints[TM_JOINT_L_KNEE][1] - s.joints[TM_JOINT_L_HIP][1];
    t.joints[TM_JOINT_L_KNEE][0] += 0.5f * kx;
    t.joints[TM_JOINT_L_KNEE][1] += 0.5f * ky;
    t.joints[TM_JOINT_L_ANKLE][0] += 0.5f * kx;
    t.joints[TM_JOINT_L_ANKLE][1] += 0.5f * ky;
    assert_int_equal(tm_rig_deform_frame(&g_rig, &g_doc, t.joints, 0, NULL), TM_RIG_OK);
    const tm_frame_t *f = tm_doc_frame_at_c(&g_doc, 0);
    assert_int_equal(f->n, 1);
    const tm_stroke_t *st = tm_doc_stroke_c(&g_doc, f->strokes[0]);
    const tm_sample_t *q = tm_doc_stroke_samples(&g_doc, st);
    /* The knee sample lands on the new knee (both bones agree there). */
    assert_near(q[46].x, t.joints[TM_JOINT_L_KNEE][0], 1e-3, "knee x");
    assert_near(q[46].y, t.joints[TM_JOINT_L_KNEE][1], 1e-3, "knee y");
    /* The ends follow the hip and the new ankle. */
    assert_near(q[0].x, t.joints[TM_JOINT_L_HIP][0], 1e-3, "hip x");
    assert_near(q[n - 1].x, t.joints[TM_JOINT_L_ANKLE][0], 1e-3, "ankle x");
    assert_near(q[n - 1].y, t.joints[TM_JOINT_L_ANKLE][1], 1e-3, "ankle y");
    /* No gap anywhere: thigh samples end up ~1.5× as far apart, shin ones
     * as before; where the blend passes from a stretched bone to an
     * unstretched one the spacing varies a little more (3.25 here against
     * 3.1), but a tear at the knee would leave a gap of the stretch itself
     * (~48 units). */
    double maxgap = 0;
    for (int i = 1; i < n; i++) {
        double g = hypot(q[i].x - q[i - 1].x, q[i].y - q[i - 1].y);
        if (g > maxgap) maxgap = g;
    }
    double step = hypot(kx, ky) / 46.0;
    assert_true(maxgap < 1.7 * step);
}

static void assert_same_strokes(const tm_doc_t *doc, const tm_frame_t *a,
                                const tm_frame_t *b)
{
    assert_int_equal(a->n, b->n);
    for (uint32_t k = 0; k < a->n; k++) {
        const tm_stroke_t *sa = tm_doc_stroke_c(doc, a->strokes[k]);
        const tm_stroke_t *sb = tm_doc_stroke_c(doc, b->strokes[k]);
        assert_non_null(sa);
        assert_non_null(sb);
        assert_int_equal(sa->n_samples, sb->n_samples);
        assert_int_equal(sa->n_curve, sb->n_curve);
        assert_int_equal(sa->bone, sb->bone);
        assert_near(sa->width, sb->width, 0, "width");
        const tm_sample_t *pa = tm_doc_stroke_samples(doc, sa);
        const tm_sample_t *pb = tm_doc_stroke_samples(doc, sb);
        float bb[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
        for (uint32_t i = 0; i < sa->n_samples; i++) {
            assert_near(pa[i].p, pb[i].p, 0, "pressure kept");
            assert_int_equal(pa[i].t, pb[i].t);
            bb[0] = fminf(bb[0], pb[i].x); bb[1] = fminf(bb[1], pb[i].y);
            bb[2] = fmaxf(bb[2], pb[i].x); bb[3] = fmaxf(bb[3], pb[i].y);
        }
        /* The bbox computed while deforming is the document's own: the
         * samples' extent plus the ink margin. */
        float h = sb->width * 0.5f + 1.0f;
        assert_near(sb->bbox[0], bb[0] - h, 0, "bbox x0");
        assert_near(sb->bbox[1], bb[1] - h, 0, "bbox y0");
        assert_near(sb->bbox[2], bb[2] + h, 0, "bbox x1");
        assert_near(sb->bbox[3], bb[3] + h, 0, "bbox y1");
    }
}

static void test_deform_frame_document(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s, t, u;
    figure(&s);
    uint32_t n = drawing(&g_doc, &s);
    tm_doc_forget_history(&g_doc);
    tm_doc_stroke(&g_doc, tm_doc_frame_at(&g_doc, 0)->strokes[3])->bone = 11;
    assert_int_equal(tm_rig_bind_frame(&g_rig, &g_doc, 0, &s), TM_RIG_OK);
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, 3), 11);
    /* Colour by bone: a stroke along the right shin belongs to bone 14. */
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, 2 * 14), 14);
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, 9999), -1);
    /* Arms raised, one knee bent. */
    t = s;
    t.joints[TM_JOINT_L_ELBOW][0] = 380; t.joints[TM_JOINT_L_ELBOW][1] = 180;
    t.joints[TM_JOINT_L_WRIST][0] = 420; t.joints[TM_JOINT_L_WRIST][1] = 140;
    t.joints[TM_JOINT_R_KNEE][0] = 240;  t.joints[TM_JOINT_R_KNEE][1] = 380;
    t.joints[TM_JOINT_R_ANKLE][0] = 250; t.joints[TM_JOINT_R_ANKLE][1] = 470;

    /* Into a new frame: one undo step takes it away, redo brings it back. */
    assert_int_equal(tm_rig_deform_frame(&g_rig, &g_doc, t.joints, TM_RIG_NEW_FRAME, NULL),
                     TM_RIG_OK);
    assert_int_equal(tm_doc_frame_count(&g_doc), 2);
    assert_int_equal(g_doc.cur, 1);
    assert_int_equal(g_doc.n_undo, 1);
    const tm_frame_t *f0 = tm_doc_frame_at_c(&g_doc, 0);
    assert_int_equal(f0->n, n);
    assert_same_strokes(&g_doc, f0, tm_doc_frame_at_c(&g_doc, 1));
    char why[200];
    assert_int_equal(tm_doc_check(&g_doc, why, sizeof why), 0);
    /* The strokes moved (the raised arm is up there). */
    const tm_stroke_t *arm = tm_doc_stroke_c(&g_doc, tm_doc_frame_at_c(&g_doc, 1)->strokes[2 * 5]);
    assert_true(arm->bbox[1] < 160);
    assert_int_equal(tm_doc_undo(&g_doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_count(&g_doc), 1);
    assert_int_equal(tm_doc_redo(&g_doc), TM_DOC_OK);
    assert_int_equal(tm_doc_frame_count(&g_doc), 2);
    assert_same_strokes(&g_doc, tm_doc_frame_at_c(&g_doc, 0), tm_doc_frame_at_c(&g_doc, 1));
    assert_int_equal(tm_doc_check(&g_doc, why, sizeof why), 0);

    /* Into a chosen frame (frame 1 again, another pose): one undo step
     * restores the previous content exactly. */
    tm_stroke_id_t before[TM_MAX_FRAME_STROKES];
    memcpy(before, tm_doc_frame_at_c(&g_doc, 1)->strokes, n * sizeof before[0]);
    pose_moved(&t, &u, -10, 5, 0);
    uint32_t undo_before = g_doc.n_undo;
    assert_int_equal(tm_rig_deform_frame(&g_rig, &g_doc, u.joints, 1, NULL), TM_RIG_OK);
    assert_int_equal(g_doc.n_undo, undo_before + 1);
    assert_same_strokes(&g_doc, tm_doc_frame_at_c(&g_doc, 0), tm_doc_frame_at_c(&g_doc, 1));
    assert_int_equal(tm_doc_undo(&g_doc), TM_DOC_OK);
    assert_memory_equal(tm_doc_frame_at_c(&g_doc, 1)->strokes, before, n * sizeof before[0]);
    assert_int_equal(tm_doc_redo(&g_doc), TM_DOC_OK);

    /* The source frame itself, with a stroke drawn after rigging (bound on
     * the fly): the counts still match. */
    tm_doc_frame_goto(&g_doc, 0);
    add_line(&g_doc, 395, 300, 400, 320, 0, 10);
    tm_frame_t copy = *tm_doc_frame_at(&g_doc, 0);
    assert_int_equal(tm_rig_deform_frame(&g_rig, &g_doc, t.joints, 0, NULL), TM_RIG_OK);
    const tm_frame_t *nf = tm_doc_frame_at_c(&g_doc, 0);
    assert_int_equal(nf->n, n + 1);
    for (uint32_t k = 0; k < nf->n; k++) {
        const tm_stroke_t *a = tm_doc_stroke_c(&g_doc, copy.strokes[k]);
        const tm_stroke_t *b = tm_doc_stroke_c(&g_doc, nf->strokes[k]);
        assert_int_equal(a->n_samples, b->n_samples);
        assert_int_equal(a->n_curve, b->n_curve);
    }
    assert_int_equal(tm_doc_check(&g_doc, why, sizeof why), 0);

    /* Bad arguments. */
    assert_int_equal(tm_rig_deform_frame(&g_rig, &g_doc, t.joints, 7, NULL), TM_RIG_ERR_ARGUMENT);
    assert_int_equal(tm_rig_attach_stroke(&g_rig, &g_doc, 0, TM_BONE_COUNT), TM_RIG_ERR_ARGUMENT);
}

/* Manual rig mode: re-attaching a stroke makes it follow only that bone. */
static void test_attach_stroke(void **state)
{
    (void)state;
    tm_sketch_skeleton_t s, t;
    figure(&s);
    drawing(&g_doc, &s);
    assert_int_equal(tm_rig_bind_frame(&g_rig, &g_doc, 0, &s), TM_RIG_OK);
    uint32_t pos = 2 * 14;      /* along the right shin */
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, pos), 14);
    assert_int_equal(tm_rig_attach_stroke(&g_rig, &g_doc, pos, 0), TM_RIG_OK);
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, pos), 0);
    tm_stroke_id_t id = tm_doc_frame_at(&g_doc, 0)->strokes[pos];
    assert_int_equal(tm_doc_stroke_c(&g_doc, id)->bone, 0);
    const tm_rig_stroke_t *rs = &g_rig.strokes[pos];
    for (uint32_t i = 0; i < rs->n_samples + rs->n_curve; i++) {
        assert_int_equal(g_rig.points[rs->off + i].bone[0], 0);
        assert_int_equal(g_rig.points[rs->off + i].w, 65535);
    }
    /* Only the spine moves (it leans): the shin stroke moves with it. */
    t = s;
    t.joints[TM_JOINT_SPINE][0] += 20;
    tm_rig_pose_t pose;
    tm_rig_pose_make(&pose, s.joints, t.joints);
    const tm_stroke_t *st = tm_doc_stroke_c(&g_doc, id);
    tm_vec2_t q = tm_rig_deform_point(&pose, g_rig.points[rs->off],
                                      tm_doc_stroke_samples(&g_doc, st)[0].x,
                                      tm_doc_stroke_samples(&g_doc, st)[0].y);
    assert_true(fabs(q.x - tm_doc_stroke_samples(&g_doc, st)[0].x) > 1.0);
    /* Back to automatic. */
    assert_int_equal(tm_rig_attach_stroke(&g_rig, &g_doc, pos, TM_STROKE_RIG_AUTO), TM_RIG_OK);
    assert_int_equal(tm_rig_stroke_dominant_bone(&g_rig, pos), 14);
}

/* Rigging and deforming allocate nothing. */
static void test_no_allocation(void **state)
{
    (void)state;
    if (!alloc_count_available()) {
        print_message("skipped: allocations are not counted in this build\n");
        skip();
    }
    tm_sketch_skeleton_t s, t;
    figure(&s);
    drawing(&g_doc, &s);
    pose_moved(&s, &t, 12, 3, 4);
    alloc_count_arm();
    tm_rig_status_t a = tm_rig_bind_frame(&g_rig, &g_doc, 0, &s);
    tm_rig_status_t b = tm_rig_deform_frame(&g_rig, &g_doc, t.joints, TM_RIG_NEW_FRAME, NULL);
    tm_rig_status_t c = tm_rig_deform_frame(&g_rig, &g_doc, t.joints, 1, NULL);
    alloc_count_disarm();
    assert_int_equal(a, TM_RIG_OK);
    assert_int_equal(b, TM_RIG_OK);
    assert_int_equal(c, TM_RIG_OK);
    assert_int_equal(alloc_count_get(), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_binding_matrix),
        cmocka_unit_test(test_point_weights),
        cmocka_unit_test(test_partition_of_unity),
        cmocka_unit_test(test_stroke_turns_with_bone),
        cmocka_unit_test(test_stretch_keeps_limb_joined),
        cmocka_unit_test(test_deform_frame_document),
        cmocka_unit_test(test_attach_stroke),
        cmocka_unit_test(test_no_allocation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
