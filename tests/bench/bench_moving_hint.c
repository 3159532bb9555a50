/* bench_moving_hint.c — the cost of one "Next frame" of the moving pose hint
 * (design §8's budget): match (eq. 2) over every walk clip, view and mirror,
 * the default next pose (a cursor started at the drawn anchor and one
 * step, moving_follow.c), and deforming a 500-stroke drawing into the next
 * frame through the document (tm_rig_deform_frame, replace mode, one undo
 * step each time — the steady state of regenerating a frame).
 *
 * Clips: with --db PATH (or, without it, $BUILD/eval/library.tmdb when it
 * exists: the clips-only database of the whole shared library that
 * `make eval-visitor` and `make bench` build) every clip of that database,
 * taken as the station takes them (tm_animate_init), the match restricted
 * to walk, the largest label; else the walks of ../shared/data when
 * present (CMU 02_01, Bandai walk 001/002, the authors' walk.bvh, each
 * with its mirror, 8 views), else synthetic walkers (8 clips × 8 views ×
 * ~100 frames); the line "clips:" says which.  --synthetic forces the
 * synthetic set.  --prev also gives the matcher the previous frame's
 * skeleton (the sketch one frame earlier), as the station does when the
 * visitor's animation has one (tm_moving_hint_match2).  A database's
 * clips are measured and marked as the station does; the blend of
 * predictors is applied with the captures' own coefficients (its cost per
 * frame is the same for any), and fitted as the station fits it only with
 * --fit (its start-up cost: the counts at --reps 0 with and without);
 * --fit-steps N takes the fit's first N steps instead (the cost of step
 * N: the counts at N and N − 1).
 *
 * Prints figures only (median of the timed runs, and what was searched);
 * no assertion on time.  --part match|deform times one half only (for
 * instruction counts of each).  --reps N runs the operation N times (default 50):
 * for aarch64 instruction counts, run under ../shared/tools/arm-insns with
 * two values of N and divide the difference by the difference of N. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "io/bvh.h"
#include "doc/doc.h"
#include "motion/animate.h"
#include "io/motion_prep.h"
#include "motion/moving_hint.h"
#include "motion/rig.h"
#include "motion/skeleton.h"
#include "tm_test.h"

#define MAX_CLIPS 16

static tm_doc_t g_doc;
static tm_rig_t g_rig;
static tm_clip2d_t g_clips[MAX_CLIPS];
static tm_motion_ref_t g_refs[MAX_CLIPS];
static tm_db_t g_db;
static tm_animate_t g_anim;

/* A stylised walker (cycle, swing amplitude and speed vary per clip). */
static void walker_pose(double t, double cycle, double amp, float *p)
{
    double w = 2 * M_PI * t / cycle;
    float a = (float)(amp * sin(w)), z = (float)(1.2 * t);
    float bend[2] = { (float)(0.35 * (1 + sin(w + 1.0))),
                      (float)(0.35 * (1 + sin(w + 1.0 + M_PI))) };
#define SET(j, x, y, zz) (p[(j) * 3] = (x), p[(j) * 3 + 1] = (y), p[(j) * 3 + 2] = (zz))
    SET(TM_JOINT_ROOT, 0.02f * a, 1.0f, z);
    SET(TM_JOINT_SPINE, 0, 1.3f, z + 0.02f * a);
    SET(TM_JOINT_NECK, 0, 1.5f, z + 0.03f);
    SET(TM_JOINT_HEAD, 0, 1.7f, z + 0.06f);
    for (int side = 0; side < 2; side++) {
        float sx = side ? -0.2f : 0.2f, s = side ? -a : a;
        int sh = side ? TM_JOINT_R_SHOULDER : TM_JOINT_L_SHOULDER;
        SET(sh, sx, 1.45f, z);
        float ey = 1.45f - 0.3f * cosf(-0.6f * s), ez = z + 0.3f * sinf(-0.6f * s);
        SET(sh + 1, sx * 1.1f, ey, ez);
        SET(sh + 2, sx * 1.15f, ey - 0.25f * cosf(-0.6f * s + 0.4f),
            ez + 0.25f * sinf(-0.6f * s + 0.4f));
        float hx = side ? -0.1f : 0.1f;
        int hip = side ? TM_JOINT_R_HIP : TM_JOINT_L_HIP;
        SET(hip, hx, 0.95f, z);
        float ky = 0.95f - 0.45f * cosf(s), kz = z + 0.45f * sinf(s);
        SET(hip + 1, hx, ky, kz);
        SET(hip + 2, hx, ky - 0.45f * cosf(s - bend[side]), kz + 0.45f * sinf(s - bend[side]));
    }
#undef SET
}

static int add_clip(int *n, const tm_motion3d_t *m, const char *label, const char *name)
{
    if (*n + 2 > MAX_CLIPS) return -1;
    tm_motion_params_t par;
    tm_motion_params_default(&par);
    tm_clip_range_t r = { label, name, 0, -1 };
    char err[256];
    if (tm_motion_prepare(m, &r, &par, &g_clips[*n], err, sizeof err)) {
        fprintf(stderr, "bench_moving_hint: %s\n", err);
        return -1;
    }
    if (tm_clip2d_mirror(&g_clips[*n], &g_clips[*n + 1])) return -1;
    *n += 2;
    return 0;
}

static int clips_synthetic(int *n)
{
    static const double cyc[] = { 1.1, 1.0, 1.25, 0.95, 0.7, 0.65 };
    static const double amp[] = { 0.4, 0.35, 0.45, 0.3, 0.7, 0.8 };
    for (int i = 0; i < 6; i++) {
        tm_motion3d_t m;
        int frames = 500;  /* 60 fps, 8.3 s: 100 animation frames */
        if (tm_motion3d_alloc(&m, frames)) return -1;
        m.fps = 60;
        snprintf(m.name, sizeof m.name, "synthetic-%d", i);
        for (int k = 0; k < frames; k++)
            walker_pose(k / 60.0, cyc[i], amp[i], m.pos + (size_t)k * TM_JOINT_COUNT * 3);
        int rc = add_clip(n, &m, i < 4 ? "walk" : "run", m.name);
        tm_motion3d_free(&m);
        if (rc) return -1;
    }
    return 0;
}

static int clips_shared(int *n)
{
    static const char *const walks[] = {
        "mocap/cmu/02_01_walk.bvh",
        "mocap/bandai/dataset-1_walk_normal_001.bvh",
        "mocap/bandai/dataset-1_walk_normal_002.bvh",
        "mocap/tracemove/walk.bvh",
        "mocap/bandai/dataset-1_run_normal_001.bvh",
    };
    for (int i = 0; i < 5; i++) {
        tm_motion3d_t m;
        char err[TM_BVH_ERR_MAX];
        if (tm_bvh_load_motion(tm_test_shared_path(walks[i]), NULL, &m, err, sizeof err)) {
            fprintf(stderr, "bench_moving_hint: %s\n", err);
            return -1;
        }
        int rc = add_clip(n, &m, i < 4 ? "walk" : "run", walks[i]);
        tm_motion3d_free(&m);
        if (rc) return -1;
    }
    return 0;
}

/* A figure of ~1.7 × 300 units: the first walk clip's side view (view 2
 * of 8), frame f. */
static void sketch_make(tm_sketch_skeleton_t *s, const tm_motion_ref_t *c, int f)
{
    int v = c->n_views > 2 ? 2 : 0;
    const float *q = tm_motion_ref_joints(c, f < c->n_frames ? f : 0, v);
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        /* a little off the mocap pose, as a person's taps would be */
        s->joints[j][0] = 300 * q[2 * j] + 300 + (float)((j * 37) % 7 - 3);
        s->joints[j][1] = 300 * q[2 * j + 1] + 300 + (float)((j * 53) % 7 - 3);
        s->placed[j] = 1;
    }
}

/* 500 strokes of 24–40 samples around the bones (outlines at both sides,
 * short hatching across), pressure and time varying. */
static int drawing_make(const tm_sketch_skeleton_t *s, uint32_t *n_samples,
                        uint32_t *n_curve)
{
    tm_doc_init(&g_doc);
    unsigned seed = 12345;
    *n_samples = *n_curve = 0;
    for (int k = 0; k < 500; k++) {
        int b = k % TM_BONE_COUNT;
        const float *pa = s->joints[tm_skeleton_bones[b].parent];
        const float *pb = s->joints[tm_skeleton_bones[b].child];
        float dx = pb[0] - pa[0], dy = pb[1] - pa[1], l = sqrtf(dx * dx + dy * dy) + 1e-3f;
        float nx = -dy / l, ny = dx / l;
        seed = seed * 1103515245u + 12345u;
        float off = (float)((int)(seed >> 16) % 31 - 15);
        int n = 24 + (int)((seed >> 8) % 17);
        tm_sample_t smp[64];
        for (int i = 0; i < n; i++) {
            float t = (float)i / (float)(n - 1);
            float w = off + 2.5f * sinf(t * 7.0f + (float)k);
            smp[i].x = pa[0] + t * dx + w * nx;
            smp[i].y = pa[1] + t * dy + w * ny;
            smp[i].p = 0.3f + 0.5f * t;
            smp[i].t = (uint32_t)(i * 8);
        }
        tm_stroke_id_t id;
        if (tm_doc_stroke_create(&g_doc, smp, (uint32_t)n, NULL, 0, 3.0f, &id) ||
            tm_doc_frame_append(&g_doc, 0, id))
            return -1;
        *n_samples += (uint32_t)n;
        *n_curve += tm_doc_stroke_c(&g_doc, id)->n_curve;
    }
    tm_doc_forget_history(&g_doc);
    return tm_doc_frame_push(&g_doc) == TM_DOC_OK ? 0 : -1;
}

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec / 1e3;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    int reps = 50, synthetic = 0, use_prev = 0, do_fit = 0, fit_steps = 0;
    const char *part = "all", *db_path = NULL;
    char lib_path[512];
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--reps") == 0 && i + 1 < argc) {
            reps = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--part") == 0 && i + 1 < argc) {
            part = argv[++i];
        } else if (strcmp(argv[i], "--synthetic") == 0) {
            synthetic = 1;
        } else if (strcmp(argv[i], "--db") == 0 && i + 1 < argc) {
            db_path = argv[++i];
        } else if (strcmp(argv[i], "--fit") == 0) {
            do_fit = 1;
        } else if (strcmp(argv[i], "--fit-steps") == 0 && i + 1 < argc) {
            fit_steps = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--prev") == 0) {
            use_prev = 1;
        } else {
            fprintf(stderr, "usage: %s [--reps N] [--part all|match|deform] [--synthetic] [--db PATH] [--prev] [--fit] [--fit-steps N]\n",
                    argv[0]);
            return 2;
        }
    }
    if (reps < 0 || reps > 100000) reps = 50;

    if (!db_path && !synthetic) {
        const char *b = getenv("BUILD");
        snprintf(lib_path, sizeof lib_path, "%s/eval/library.tmdb", b && *b ? b : "build");
        FILE *f = fopen(lib_path, "rb");
        if (f) {
            fclose(f);
            db_path = lib_path;
        }
    }
    int n = 0;
    const char *source = "synthetic walkers";
    tm_motion_set_t set;
    char source_buf[600];
    if (db_path && !synthetic) {
        if (tm_db_open(&g_db, db_path, NULL) != TM_DB_OK) {
            fprintf(stderr, "bench_moving_hint: %s\n", tm_db_message(&g_db));
            return 1;
        }
        if (do_fit && !fit_steps) {
            tm_animate_init(&g_anim, &g_db);   /* measures, marks and fits, as the station does */
        } else {
            /* the same without the blend's fit (its start-up cost is the
             * difference of the counts at --reps 0 with and without
             * --fit); the blend is applied all the same, with the
             * captures' own coefficients (1, 0): its cost is the same
             * for any */
            tm_animate_init_deferred(&g_anim, &g_db);
            g_anim.fitting = 0;
            while (tm_animate_mark_step(&g_anim, 1L << 30)) {}
            /* --fit-steps N: the fit's first N steps (one step's cost is
             * the difference of the counts at N and N − 1) */
            for (int k = 0; k < fit_steps && tm_moving_blend_fit_step(&g_anim.fit); k++) {}
            for (int c = 0; c < g_anim.set.n_clips && !fit_steps; c++) {
                tm_motion_ref_t *r = &g_anim.clips[c];
                for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++) r->blend[k][0] = 1, r->blend[k][1] = 0;
                r->blend_n = TM_MOVING_HINT_BLEND_K;
            }
        }
        set = g_anim.set;
        snprintf(source_buf, sizeof source_buf, "database %s (every clip, as the station takes them)", db_path);
        source = source_buf;
    } else {
        if (!synthetic && tm_test_shared_data()) {
            source = "../shared/data walks (CMU 02_01, Bandai 001/002, TraceMove walk.bvh; Bandai run)";
            if (clips_shared(&n)) return 1;
        } else if (clips_synthetic(&n)) {
            return 1;
        }
        for (int i = 0; i < n; i++) tm_motion_ref_from_clip2d(&g_clips[i], &g_refs[i]);
        set.clips = g_refs;
        set.n_clips = n;
        tm_moving_hint_measure_clips(g_refs, n);   /* as tm_animate_init does */
    }
    long walk_frames = 0;
    int walk_clips = 0, first_walk = -1;
    for (int i = 0; i < set.n_clips; i++) {
        const tm_motion_ref_t *r = &set.clips[i];
        if (r->label && strcmp(r->label, "walk") == 0) {
            walk_frames += (long)r->n_frames * r->n_views;
            walk_clips++;
            if (first_walk < 0) first_walk = i;
        }
    }
    if (first_walk < 0) {
        fprintf(stderr, "bench_moving_hint: no walk clip\n");
        return 1;
    }

    tm_sketch_skeleton_t sk, prev, next;
    sketch_make(&sk, &set.clips[first_walk], 3);
    sketch_make(&prev, &set.clips[first_walk], 2);
    uint32_t ns, nc;
    if (drawing_make(&sk, &ns, &nc)) {
        fprintf(stderr, "bench_moving_hint: cannot build the drawing\n");
        return 1;
    }
    if (tm_rig_bind_frame(&g_rig, &g_doc, 0, &sk) != TM_RIG_OK) return 1;

    printf("clips: %s; %d clips (with mirrors), %d walk clips, %ld walk frames x views\n", source,
           set.n_clips, walk_clips, walk_frames);
    printf("match: %s\n", use_prev ? "with the previous frame's skeleton (tm_moving_hint_match2)"
                                    : "the drawn pose alone (first frame)");
    printf("drawing: 500 strokes, %u samples, %u control points\n", ns, nc);

    static double t_match[100000], t_next[100000], t_deform[100000], t_all[100000];
    tm_moving_match_t m;
    memset(&m, 0, sizeof m);
    tm_moving_hint_cursor_t cur;
    int do_match = strcmp(part, "deform") != 0, do_deform = strcmp(part, "match") != 0;
    if (!do_match) {
        tm_moving_hint_match2(&set, "walk", &sk, use_prev ? &prev : NULL, &m);
        tm_moving_hint_cursor_start(&set, &m, &sk, &cur);
        tm_moving_hint_cursor_step(&set, &cur, 0, &next);
    }
    for (int r = 0; r < reps; r++) {
        double t0 = now_us();
        if (do_match && tm_moving_hint_match2(&set, "walk", &sk, use_prev ? &prev : NULL, &m) != TM_MOVING_HINT_OK)
            return 1;
        double t1 = now_us();
        if (do_match) {
            /* the station's default next pose: a cursor from the drawn
             * anchor, one step */
            tm_moving_hint_cursor_start(&set, &m, &sk, &cur);
            tm_moving_hint_cursor_step(&set, &cur, 0, &next);
        }
        double t2 = now_us();
        if (do_deform && tm_rig_deform_frame(&g_rig, &g_doc, next.joints, 1, NULL) != TM_RIG_OK)
            return 1;
        double t3 = now_us();
        t_match[r] = t1 - t0;
        t_next[r] = t2 - t1;
        t_deform[r] = t3 - t2;
        t_all[r] = t3 - t0;
    }
    if (reps > 0) {
        qsort(t_match, (size_t)reps, sizeof(double), cmp_double);
        qsort(t_next, (size_t)reps, sizeof(double), cmp_double);
        qsort(t_deform, (size_t)reps, sizeof(double), cmp_double);
        qsort(t_all, (size_t)reps, sizeof(double), cmp_double);
        printf("match: clip %d (%s) frame %d view %d (%s%s), %ld candidates, %ld summed in full\n",
               m.clip, set.clips[m.clip].name, m.frame, m.view,
               tm_moving_hint_view_name(m.view_class), m.mirrored ? ", mirrored" : "",
               m.candidates, m.evaluated);
        printf("median of %d runs: match %.1f us, next skeleton %.2f us, deform %.1f us,"
               " total %.1f us\n", reps, t_match[reps / 2], t_next[reps / 2],
               t_deform[reps / 2], t_all[reps / 2]);
    }
    for (int i = 0; i < n; i++) tm_clip2d_free(&g_clips[i]);
    if (db_path && !synthetic) tm_db_close(&g_db);
    return 0;
}
