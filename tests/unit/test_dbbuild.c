/* test_dbbuild.c — the database builder (db-builder/): motion clips
 * from a synthetic BVH written here (frame count at the project frame rate,
 * views, labels, bone lengths, root trajectory),
 * mannequin figures whose stored pose matches what is drawn, byte-identical
 * rebuilds with 1 and 2 workers, shards merged back equal to the direct
 * build, the external sort of the postings, the default database's Debian
 * sources (skipped without assimp-testmodels) and every clip of
 * ../shared/data in one database listed by `tracemove-db info`; distinct
 * poses (--distinct-poses) and the person's edges alone out of a
 * synthetic image sequence (--person-only, with OpenCV). */
#include "tm_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "build.h"
#include "shadow/hintdb.h"
#include "mannequin.h"
#include "mocap.h"
#include "motion/skeleton.h"
#include "png_io.h"

#define ASSIMP_BVH "/usr/share/assimp/models/BVH"

static char g_dir[1024];
static char g_bvh[1100];

/* ---- a synthetic walker ------------------------------------------------- */
/* CMU MotionBuilder names, centimetres, 60 fps, 2 s: the root moves along
 * +Z at 1 m/s (the character's left is +X, so it faces +Z), legs swing
 * ±25°, arms hang down (T-pose arms turned 80° about Z). */
static const char *const k_joints[] = {
    "Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot",
    "Spine", "Spine1", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
    "RightShoulder", "RightArm", "RightForeArm", "RightHand",
};
#define NJ 19
#define BVH_FPS 60
#define BVH_FRAMES 121

static void bvh_write(const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n"
          " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n", f);
#define J(name, x, y, z) fprintf(f, "JOINT %s\n{\n OFFSET %g %g %g\n CHANNELS 3 Zrotation Xrotation Yrotation\n", name, (double)(x), (double)(y), (double)(z))
#define END(x, y, z) fprintf(f, "End Site\n{\n OFFSET %g %g %g\n}\n", (double)(x), (double)(y), (double)(z))
    for (int s = 0; s < 2; s++) {
        float sx = s ? -1.0f : 1.0f;
        J(s ? "RightUpLeg" : "LeftUpLeg", 10 * sx, 0, 0);
        J(s ? "RightLeg" : "LeftLeg", 0, -45, 0);
        J(s ? "RightFoot" : "LeftFoot", 0, -45, 0);
        END(0, -5, 12);
        fputs("}\n}\n}\n", f);
    }
    J("Spine", 0, 10, 0);
    J("Spine1", 0, 20, 0);
    J("Neck", 0, 25, 0);
    J("Head", 0, 10, 0);
    END(0, 15, 0);
    fputs("}\n}\n", f);                         /* Head, Neck */
    for (int s = 0; s < 2; s++) {
        float sx = s ? -1.0f : 1.0f;
        J(s ? "RightShoulder" : "LeftShoulder", 5 * sx, 20, 0);
        J(s ? "RightArm" : "LeftArm", 12 * sx, 0, 0);
        J(s ? "RightForeArm" : "LeftForeArm", 28 * sx, 0, 0);
        J(s ? "RightHand" : "LeftHand", 25 * sx, 0, 0);
        END(8 * sx, 0, 0);
        fputs("}\n}\n}\n}\n", f);
    }
    fputs("}\n}\n}\n", f);                      /* Spine1, Spine, Hips */
#undef J
#undef END
    fprintf(f, "MOTION\nFrames: %d\nFrame Time: %.10f\n", BVH_FRAMES, 1.0 / BVH_FPS);
    for (int fr = 0; fr < BVH_FRAMES; fr++) {
        double t = fr / (double)BVH_FPS, sw = sin(2 * M_PI * t);
        double ch[6 + 3 * (NJ - 1)] = { 0 };
        ch[0] = 0, ch[1] = 95, ch[2] = 100 * t;
        /* joint k (1-based in k_joints) has channels 6 + 3(k-1): Z X Y */
        for (int k = 1; k < NJ; k++) {
            double *c = &ch[6 + 3 * (k - 1)];
            const char *n = k_joints[k];
            if (!strcmp(n, "LeftUpLeg")) c[1] = 25 * sw;
            if (!strcmp(n, "RightUpLeg")) c[1] = -25 * sw;
            if (!strcmp(n, "LeftLeg")) c[1] = 15 + 15 * sw;
            if (!strcmp(n, "RightLeg")) c[1] = 15 - 15 * sw;
            if (!strcmp(n, "LeftArm")) c[0] = -80, c[1] = -20 * sw;
            if (!strcmp(n, "RightArm")) c[0] = 80, c[1] = 20 * sw;
            if (!strcmp(n, "LeftForeArm")) c[0] = -10;
            if (!strcmp(n, "RightForeArm")) c[0] = 10;
        }
        for (size_t i = 0; i < sizeof ch / sizeof ch[0]; i++) fprintf(f, "%s%.4f", i ? " " : "", ch[i]);
        fputc('\n', f);
    }
    fclose(f);
}

static int setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "%s", tm_test_tmpdir("dbbuild"));
    snprintf(g_bvh, sizeof g_bvh, "%s/walker.bvh", g_dir);
    bvh_write(g_bvh);
    return 0;
}

static void opts_init(tm_build_options_t *o, const char *out)
{
    memset(o, 0, sizeof *o);
    o->out_path = out;
    o->fps = 12;
    o->mannequin_step = 2;
    o->mannequin_thin = 0;
    o->quiet = 1;
    o->workers = 1;
}

static void opts_source(tm_build_options_t *o, tm_source_kind_t kind, const char *path)
{
    o->sources[o->source_count].kind = kind;
    o->sources[o->source_count++].path = path;
}

static const char *tmp_path(const char *name)
{
    static char bufs[8][1200];
    static int k;
    char *b = bufs[k++ & 7];
    snprintf(b, 1200, "%s/%s", g_dir, name);
    return b;
}

/* Whole file into memory (caller frees); size in *n. */
static unsigned char *file_read(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long sz = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *p = malloc((size_t)sz + 1);
    assert_non_null(p);
    assert_int_equal(fread(p, 1, (size_t)sz, f), (size_t)sz);
    fclose(f);
    *n = (size_t)sz;
    return p;
}

static void assert_files_equal(const char *a, const char *b)
{
    size_t na, nb;
    unsigned char *pa = file_read(a, &na), *pb = file_read(b, &nb);
    if (na != nb || memcmp(pa, pb, na)) fail_msg("%s and %s differ (%zu / %zu bytes)", a, b, na, nb);
    free(pa);
    free(pb);
}

static void db_open_ok(tm_db_t *db, const char *path)
{
    if (tm_db_open(db, path, NULL) != TM_DB_OK) fail_msg("%s", tm_db_message(db));
}

/* ---- clips ------------------------------------------------------------------ */

static void test_clip_import(void **state)
{
    (void)state;
    char spec_walk[1200], spec_hop[1200];
    snprintf(spec_walk, sizeof spec_walk, "%s:walk:0:2", g_bvh);
    snprintf(spec_hop, sizeof spec_hop, "%s:hop:0.5:1.5", g_bvh);
    tm_build_options_t o;
    const char *out = tmp_path("clips.tmdb");
    opts_init(&o, out);
    opts_source(&o, TM_SOURCE_BVH, spec_walk);
    opts_source(&o, TM_SOURCE_BVH, spec_hop);
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    db_open_ok(&db, out);
    assert_int_equal(tm_db_clip_count(&db), 4);          /* each + its mirror */
    assert_int_equal(tm_db_view_count(&db), 8);
    assert_int_equal(tm_db_joint_count(&db), TM_JOINT_COUNT);
    assert_int_equal(tm_db_label_count(&db), 2);
    assert_string_equal(tm_db_label_name(&db, 0), "walk");
    assert_string_equal(tm_db_label_name(&db, 1), "hop");
    assert_null(tm_db_label_name(&db, 2));
    tm_db_clip_t c, m;
    assert_int_equal(tm_db_clip_get(&db, 0, &c), 0);
    assert_int_equal(tm_db_clip_get(&db, 1, &m), 0);
    /* 2 s at 12 fps: frames 0, 1/12, ..., 24/12 */
    assert_int_equal(c.frame_count, 25);
    assert_true(fabsf(c.fps - 12.0f) < 1e-6f);
    assert_int_equal(c.view_count, 8);
    assert_int_equal(c.joint_count, TM_JOINT_COUNT);
    assert_int_equal(c.root_dim, 16);
    assert_string_equal(c.label, "walk");
    assert_int_equal(c.mirrored, 0);
    assert_int_equal(m.mirrored, 1);
    assert_int_equal(tm_db_clip_flags(&db, 1), TM_DB_CLIP_MIRRORED);
    assert_int_equal(m.frame_count, 25);
    assert_non_null(strstr(m.name, "~m"));
    for (int v = 0; v < 8; v++) assert_true(fabsf(c.view_yaw[v] - 45.0f * v) < 1e-3f);
    /* bone lengths (metres): thigh and shin 45 cm, upper arm 28, forearm 25 */
    assert_true(fabsf(c.bones[TM_JOINT_ROOT]) < 1e-6f);
    assert_true(fabsf(c.bones[TM_JOINT_L_KNEE] - 0.45f) < 0.01f);
    assert_true(fabsf(c.bones[TM_JOINT_R_ANKLE] - 0.45f) < 0.01f);
    assert_true(fabsf(c.bones[TM_JOINT_L_ELBOW] - 0.28f) < 0.01f);
    assert_true(fabsf(c.bones[TM_JOINT_R_WRIST] - 0.25f) < 0.01f);
    /* root-centred joints; side view (90°, facing screen left): after 2 s
     * at 1 m/s the root has moved 2 m to screen left */
    for (uint32_t f = 0; f < c.frame_count; f++)
        for (uint32_t v = 0; v < c.view_count; v++) {
            const float *j = c.joints + ((size_t)f * c.view_count + v) * TM_JOINT_COUNT * 2;
            assert_true(fabsf(j[0]) < 1e-5f && fabsf(j[1]) < 1e-5f);
            /* the head is above the root (y down) in every view */
            assert_true(j[TM_JOINT_HEAD * 2 + 1] < -0.4f);
        }
    const float *r_end = c.root + (size_t)24 * c.root_dim;
    assert_true(fabsf(r_end[2 * 2 + 0] + 2.0f) < 0.02f);    /* view 2 = 90° */
    assert_true(fabsf(r_end[2 * 2 + 1]) < 0.02f);
    assert_true(fabsf(r_end[0]) < 0.02f);                   /* front view: toward us */
    /* the mirror walks to the right in the side view */
    const float *rm_end = m.root + (size_t)24 * m.root_dim;
    assert_true(fabsf(rm_end[2 * 2 + 0] - 2.0f) < 0.02f);
    /* the hop clip: 0.5 .. 1.5 s → 13 frames */
    assert_int_equal(tm_db_clip_get(&db, 2, &c), 0);
    assert_int_equal(c.frame_count, 13);
    assert_string_equal(c.label, "hop");
    tm_db_close(&db);
}

static void test_clips_file(void **state)
{
    (void)state;
    const char *list = tmp_path("clips.txt");
    FILE *f = fopen(list, "w");
    assert_non_null(f);
    fputs("# two clips of the walker\n"
          "walker.bvh walk 0 1.0   walker-a\n"
          "\n"
          "walker.bvh run 1.0 end  # to the end\n", f);
    fclose(f);
    tm_build_options_t o;
    const char *out = tmp_path("clipsfile.tmdb");
    opts_init(&o, out);
    opts_source(&o, TM_SOURCE_CLIPS, list);
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    db_open_ok(&db, out);
    assert_int_equal(tm_db_clip_count(&db), 4);
    tm_db_clip_t c;
    tm_db_clip_get(&db, 0, &c);
    assert_string_equal(c.name, "walker-a");
    assert_int_equal(c.frame_count, 13);
    tm_db_clip_get(&db, 2, &c);
    assert_string_equal(c.label, "run");
    assert_int_equal(c.frame_count, 13);
    tm_db_close(&db);

    /* a bad line names the file and the line */
    f = fopen(list, "w");
    fputs("walker.bvh walk 0 1\nwalker.bvh jump two 3\n", f);
    fclose(f);
    tm_mocap_spec_t *specs;
    int n;
    char err[512];
    assert_int_equal(mocap_clips_file_read(list, &specs, &n, err, sizeof err), -1);
    assert_non_null(strstr(err, "clips.txt:2:"));
    /* command-line specs */
    tm_mocap_spec_t s;
    assert_int_equal(mocap_spec_parse("/a/b:c/01_03.bvh:walk:0:2.5", TM_MOCAP_BVH, &s, err, sizeof err), 0);
    assert_string_equal(s.path, "/a/b:c/01_03.bvh");
    assert_string_equal(s.label, "walk");
    assert_true(s.t0 == 0.0f && fabsf(s.t1 - 2.5f) < 1e-6f);
    assert_int_equal(mocap_spec_parse("x/02_01_walk.bvh", TM_MOCAP_BVH, &s, err, sizeof err), 0);
    assert_string_equal(s.label, "walk");
    assert_true(s.t1 < 0);
    assert_int_equal(mocap_spec_parse("x.bvh:jump:3:1", TM_MOCAP_BVH, &s, err, sizeof err), -1);
}

/* ---- mannequins ------------------------------------------------------------- */

typedef struct {
    int x0, y0, x1, y1;
} box_t;

static box_t ink_box(const uint8_t *grey, int dark_below)
{
    box_t b = { TM_EDGE_SIZE, TM_EDGE_SIZE, -1, -1 };
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++)
            if (grey[y * TM_EDGE_SIZE + x] < dark_below) {
                if (x < b.x0) b.x0 = x;
                if (x > b.x1) b.x1 = x;
                if (y < b.y0) b.y0 = y;
                if (y > b.y1) b.y1 = y;
            }
    return b;
}

/* The head joint is inside the head's drawn outline: ink within a head's
 * width to the left, right and above (below, the outline opens into the
 * neck, as in a drawing). */
static void assert_inside_outline(const uint8_t *grey, float fx, float fy, int reach)
{
    int x = (int)fx, y = (int)fy;
    assert_true(x > 0 && y > 0 && x < TM_EDGE_SIZE && y < TM_EDGE_SIZE);
    static const int dir[3][2] = { { 1, 0 }, { -1, 0 }, { 0, -1 } };
    for (int d = 0; d < 3; d++) {
        int hit = 0;
        for (int k = 1; k <= reach && !hit; k++) {
            int xx = x + dir[d][0] * k, yy = y + dir[d][1] * k;
            if (xx < 0 || yy < 0 || xx >= TM_EDGE_SIZE || yy >= TM_EDGE_SIZE) break;
            hit = grey[yy * TM_EDGE_SIZE + xx] < 128;
        }
        if (!hit) fail_msg("no outline within %d px of (%d, %d) in direction %d", reach, x, y, d);
    }
}

static void check_figure(const uint8_t *grey, const float pose[TM_JOINT_COUNT][2])
{
    box_t ink = ink_box(grey, 160);
    box_t p = { TM_EDGE_SIZE, TM_EDGE_SIZE, -1, -1 };
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        int x = (int)lrintf(pose[j][0]), y = (int)lrintf(pose[j][1]);
        if (x < p.x0) p.x0 = x;
        if (x > p.x1) p.x1 = x;
        if (y < p.y0) p.y0 = y;
        if (y > p.y1) p.y1 = y;
    }
    /* the joints lie inside the drawn figure... */
    assert_true(p.x0 >= ink.x0 - 1 && p.x1 <= ink.x1 + 1 && p.y0 >= ink.y0 - 1 && p.y1 <= ink.y1 + 1);
    /* ...and the drawing reaches beyond them only by the body's thickness:
     * half a head above the head centre, the feet and hands, flesh */
    const int margin = 45;
    assert_true(ink.x0 >= p.x0 - margin && ink.x1 <= p.x1 + margin);
    assert_true(ink.y0 >= p.y0 - margin && ink.y1 <= p.y1 + margin);
    /* normalised: 80 % of the height (or 90 % of the width), centred */
    int h = ink.y1 - ink.y0 + 1, w = ink.x1 - ink.x0 + 1;
    assert_true((abs(h - 240) <= 4 && w <= 275) || (abs(w - 270) <= 4 && h <= 244));
    assert_true(abs((ink.y0 + ink.y1) / 2 - 150) <= 3 && abs((ink.x0 + ink.x1) / 2 - 150) <= 3);
    assert_inside_outline(grey, pose[TM_JOINT_HEAD][0], pose[TM_JOINT_HEAD][1], 30);
}

static void test_mannequin_render(void **state)
{
    (void)state;
    tm_mocap_cache_t cache = { 0 };
    tm_mocap_spec_t spec;
    char err[512];
    assert_int_equal(mocap_spec_parse(g_bvh, TM_MOCAP_BVH, &spec, err, sizeof err), 0);
    tm_motion_params_t mp;
    tm_motion_params_default(&mp);
    tm_mocap_clip_t clip;
    assert_int_equal(mocap_clip_load(&cache, &spec, &mp, &clip, err, sizeof err), 0);
    tm_mq_work_t *w = malloc(sizeof *w);
    static uint8_t grey[TM_EDGE_PIXELS];
    assert_non_null(w);
    for (int f = 0; f < clip.clip.n_frames; f += 5)
        for (int v = 0; v < clip.clip.n_views; v++) {
            float p3[TM_JOINT_COUNT * 3], pose[TM_JOINT_COUNT][2], pose2[TM_JOINT_COUNT][2];
            mocap_clip_pose3d(&clip, f, p3);
            float yaw = clip.clip.yaw_deg[v];
            assert_int_equal(tm_mq_render(p3, clip.clip.height, yaw, w, grey, pose), 0);
            assert_int_equal(tm_mq_pose(p3, clip.clip.height, yaw, pose2), 0);
            assert_memory_equal(pose, pose2, sizeof pose);
            /* the stored pose is the clip's own projected pose, scaled */
            const float *cj = tm_clip2d_joints(&clip.clip, f, v);
            float s = (pose[TM_JOINT_HEAD][1] - pose[TM_JOINT_ROOT][1]) / cj[TM_JOINT_HEAD * 2 + 1];
            assert_true(s > 50.0f);
            for (int j = 0; j < TM_JOINT_COUNT; j++) {
                assert_true(fabsf(pose[j][0] - pose[0][0] - s * cj[j * 2]) < 0.05f);
                assert_true(fabsf(pose[j][1] - pose[0][1] - s * cj[j * 2 + 1]) < 0.05f);
            }
            /* the head joint is on the head part; every joint on the body */
            assert_int_equal(tm_mq_part_at(w, (int)pose[TM_JOINT_HEAD][0], (int)pose[TM_JOINT_HEAD][1]),
                             TM_MQ_PART_HEAD);
            for (int j = 0; j < TM_JOINT_COUNT; j++)
                assert_int_not_equal(tm_mq_part_at(w, (int)pose[j][0], (int)pose[j][1]), TM_MQ_PART_NONE);
            check_figure(grey, pose);
        }
    free(w);
    mocap_clip_free(&clip);
    mocap_cache_free(&cache);
}

static void test_mannequin_db(void **state)
{
    (void)state;
    char spec[1200];
    snprintf(spec, sizeof spec, "%s:walk", g_bvh);
    tm_build_options_t o;
    const char *out = tmp_path("mq.tmdb");
    opts_init(&o, out);
    opts_source(&o, TM_SOURCE_BVH, spec);
    o.mannequins = 1;
    o.mannequin_step = 4;
    o.mirror = 1;
    o.mannequin_views[0] = 90;
    o.mannequin_views[1] = 30;                 /* not a clip view: added */
    o.mannequin_view_count = 2;
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    db_open_ok(&db, out);
    /* 25 frames every 4th: 7 frames × 2 views × (figure + mirror) */
    assert_int_equal(tm_db_image_count(&db), 28);
    assert_int_equal(tm_db_view_count(&db), 10);  /* 8 + 30° + 330° */
    static uint8_t dark[TM_EDGE_PIXELS], grey[TM_EDGE_PIXELS];
    for (uint32_t i = 0; i < tm_db_image_count(&db); i++) {
        tm_db_image_t m;
        assert_int_equal(tm_db_image_get(&db, i, &m), 0);
        assert_int_equal(tm_db_image_edges(&db, i, dark), 0);
        assert_true(m.pose_known);
        assert_int_equal(m.mirrored, i & 1);
        assert_int_equal(m.clip, i & 1);                 /* the clip, then its mirror */
        float yaw = tm_db_view_yaw(&db, m.view);
        float want = i < 14 ? 90.0f : 30.0f;
        if (m.mirrored) want = 360.0f - want;
        assert_true(fabsf(yaw - want) < 1e-3f);
        assert_true(m.patch_count > 10);
        for (int k = 0; k < TM_EDGE_PIXELS; k++) grey[k] = (uint8_t)(255 - dark[k]);
        check_figure(grey, (const float (*)[2])m.pose);
        /* the mirrored figure's left wrist is the original's right one, flipped */
        if (m.mirrored) {
            tm_db_image_t o0;
            tm_db_image_get(&db, i - 1, &o0);
            assert_true(fabsf(m.pose[TM_JOINT_L_WRIST][0] - (300.0f - o0.pose[TM_JOINT_R_WRIST][0])) < 1e-3f);
        }
    }
    tm_db_close(&db);
}

/* Stick figures: every pose of a mannequin build also drawn as lines along
 * the bones and a head circle, with the same pose, next to its outline. */
/* Runs `tracemove-db info FILE` and returns its output (static). */
static const char *tool_info(const char *db)
{
    static char out[1 << 16];
    const char *build = getenv("BUILD"), *runner = getenv("RUNNER");
    char cmd[4096];
    /* under a cross build's RUNNER (qemu) the tool is a board binary */
    snprintf(cmd, sizeof cmd, "%s '%s/tracemove-db' info '%s' 2>&1", runner ? runner : "",
             build && *build ? build : "build", db);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = 0;
    int rc = pclose(p);
    if (rc != 0) fail_msg("%s failed: %s", cmd, out);
    return out;
}

static void test_stick_figures(void **state)
{
    (void)state;
    char spec[1200];
    snprintf(spec, sizeof spec, "%s:walk", g_bvh);
    tm_build_options_t o;
    const char *out = tmp_path("stick.tmdb");
    opts_init(&o, out);
    opts_source(&o, TM_SOURCE_BVH, spec);
    o.mannequins = 1;
    o.mannequin_step = 4;
    o.mannequin_views[0] = 90;
    o.mannequin_view_count = 1;
    o.stick_figures = 1;
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    db_open_ok(&db, out);
    /* 25 frames every 4th: 7 poses × (outline + stick figure) */
    assert_int_equal(tm_db_image_count(&db), 14);
    static uint8_t dark[TM_EDGE_PIXELS];
    for (uint32_t i = 0; i < tm_db_image_count(&db); i += 2) {
        tm_db_image_t a, b;
        assert_int_equal(tm_db_image_get(&db, i, &a), 0);
        assert_int_equal(tm_db_image_get(&db, i + 1, &b), 0);
        assert_non_null(strstr(a.source, "mannequin/"));
        assert_non_null(strstr(b.source, "stick/"));
        assert_int_equal(a.frame, b.frame);
        assert_true(b.pose_known);
        assert_memory_equal(a.pose, b.pose, sizeof a.pose);
        /* ink on the middle of every bone, the centre of the head empty,
         * and a ring around it */
        assert_int_equal(tm_db_image_edges(&db, i + 1, dark), 0);
        for (int k = 0; k < TM_BONE_COUNT; k++) {
            const float *c = b.pose[tm_skeleton_bones[k].child], *p = b.pose[tm_skeleton_bones[k].parent];
            if (tm_skeleton_bones[k].child == TM_JOINT_HEAD) continue;
            int x = (int)((c[0] + p[0]) / 2), y = (int)((c[1] + p[1]) / 2);
            int best = 0;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++)
                    if (dark[(y + dy) * TM_EDGE_SIZE + x + dx] > best) best = dark[(y + dy) * TM_EDGE_SIZE + x + dx];
            assert_true(best > 128);
        }
        int hx = (int)b.pose[TM_JOINT_HEAD][0], hy = (int)b.pose[TM_JOINT_HEAD][1];
        assert_true(dark[hy * TM_EDGE_SIZE + hx] < 32);
        assert_true(b.patch_count > 5);
    }
    tm_db_close(&db);
    /* `info` lists each style's figures on one line with their whole count,
     * though the builder interleaves them (outline, stick, outline, ...) */
    const char *info = tool_info(out);
    const char *m = strstr(info, "  source mannequin/"), *st = strstr(info, "  source stick/");
    assert_non_null(m);
    assert_non_null(st);
    assert_non_null(strstr(m, ": 7 images (with poses)\n"));
    assert_null(strstr(m + 1, "  source mannequin/"));
    assert_null(strstr(st + 1, "  source stick/"));
}

/* ---- reproducibility, workers, shards, external sort ------------------------ */

static void build_walker(const char *out, int workers, int shard, int shards, unsigned run_pairs)
{
    static char spec_a[1200], spec_b[1200];
    snprintf(spec_a, sizeof spec_a, "%s:walk:0:1.5", g_bvh);
    snprintf(spec_b, sizeof spec_b, "%s:jump:0.5:2", g_bvh);
    tm_build_options_t o;
    opts_init(&o, out);
    opts_source(&o, TM_SOURCE_BVH, spec_a);
    opts_source(&o, TM_SOURCE_BVH, spec_b);
    o.mannequins = 1;
    o.mannequin_step = 3;
    o.mirror = 1;
    o.workers = workers;
    o.shard_index = shard;
    o.shard_count = shards;
    o.run_pairs = run_pairs;
    assert_int_equal(build_run(&o), 0);
}

static void test_determinism(void **state)
{
    (void)state;
    build_walker(tmp_path("det1.tmdb"), 1, 0, 0, 0);
    build_walker(tmp_path("det2.tmdb"), 1, 0, 0, 0);
    build_walker(tmp_path("det3.tmdb"), 2, 0, 0, 0);
    assert_files_equal(tmp_path("det1.tmdb"), tmp_path("det2.tmdb"));
    assert_files_equal(tmp_path("det1.tmdb"), tmp_path("det3.tmdb"));
    /* the external sort (tiny runs, many merged) gives the same file */
    build_walker(tmp_path("det4.tmdb"), 2, 0, 0, 32);
    assert_files_equal(tmp_path("det1.tmdb"), tmp_path("det4.tmdb"));
}

static void test_shard_merge(void **state)
{
    (void)state;
    const char *direct = tmp_path("direct.tmdb");
    build_walker(direct, 2, 0, 0, 0);
    const char *sh[3] = { tmp_path("sh1.tmdb"), tmp_path("sh2.tmdb"), tmp_path("sh3.tmdb") };
    for (int i = 0; i < 3; i++) build_walker(sh[i], 1, i, 3, 0);
    tm_db_t db;
    db_open_ok(&db, sh[1]);
    assert_int_equal(tm_db_clip_count(&db), 4);     /* every shard keeps the clips */
    uint32_t n1 = tm_db_image_count(&db);
    assert_true(n1 > 0);
    tm_db_close(&db);
    const char *merged = tmp_path("merged.tmdb");
    assert_int_equal(build_merge(merged, sh, 3, 1), 0);
    assert_files_equal(direct, merged);
    /* databases of different sources merge too: clips concatenated */
    const char *both = tmp_path("both.tmdb");
    const char *two[2] = { direct, tmp_path("clips.tmdb") };
    if (access(two[1], R_OK) != 0) test_clip_import(state);
    assert_int_equal(build_merge(both, two, 2, 1), 0);
    db_open_ok(&db, both);
    tm_db_t a;
    db_open_ok(&a, direct);
    assert_int_equal(tm_db_clip_count(&db), tm_db_clip_count(&a) + 4);
    assert_int_equal(tm_db_image_count(&db), tm_db_image_count(&a));
    tm_db_close(&a);
    tm_db_close(&db);
}

/* ---- real sources -------------------------------------------------------- */


/* The default database's sources (db.mk DEFAULT_DB_ARGS): Debian's CMU
 * walks, jumps and Boxing_Toes, and the AnimatedDrawings clips of
 * assets/mocap/ through their index. */
static void test_default_sources(void **state)
{
    (void)state;
    if (access(ASSIMP_BVH "/01_03.bvh", R_OK) || access(ASSIMP_BVH "/01_01.bvh", R_OK) ||
        access(ASSIMP_BVH "/Boxing_Toes.bvh", R_OK)) {
        print_message("skipped: Debian's assimp-testmodels is not installed\n");
        skip();
    }
    static const char *const specs[] = {
        ASSIMP_BVH "/01_03.bvh:walk:0:2.5", ASSIMP_BVH "/01_03.bvh:walk:13:16.5",
        ASSIMP_BVH "/01_03.bvh:walk:28:32", ASSIMP_BVH "/01_01.bvh:jump:1:7",
        ASSIMP_BVH "/01_01.bvh:jump:10:16", ASSIMP_BVH "/Boxing_Toes.bvh:boxing:auto:end",
    };
    tm_build_options_t o;
    const char *out = tmp_path("default.tmdb");
    opts_init(&o, out);
    for (int i = 0; i < 6; i++) opts_source(&o, TM_SOURCE_BVH, specs[i]);
    opts_source(&o, TM_SOURCE_INDEX, "assets/mocap/index.tsv");
    o.mannequins = 1;
    o.limit = 6;
    o.workers = 2;
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    db_open_ok(&db, out);
    assert_int_equal(tm_db_clip_count(&db), 24);
    assert_int_equal(tm_db_label_count(&db), 8);
    static const uint32_t frames[5] = { 31, 43, 49, 73, 73 };
    for (uint32_t c = 0; c < 10; c++) {
        tm_db_clip_t cl;
        tm_db_clip_get(&db, c, &cl);
        assert_int_equal(cl.frame_count, frames[c / 2]);
        assert_string_equal(cl.label, c < 6 ? "walk" : "jump");
        /* a walk travels ~0.8 m/s (2.5 s: ~2 m); a real body: thigh ~0.4 m */
        assert_true(cl.bones[TM_JOINT_L_KNEE] > 0.3f && cl.bones[TM_JOINT_L_KNEE] < 0.55f);
    }
    /* every added clip is a body of adult size, trimmed by the lead-in rule
     * (Boxing_Toes stands for its first 0.6 s) */
    for (uint32_t c = 10; c < 24; c++) {
        tm_db_clip_t cl;
        tm_db_clip_get(&db, c, &cl);
        assert_true(cl.frame_count >= 40);
        assert_true(cl.bones[TM_JOINT_L_KNEE] > 0.3f && cl.bones[TM_JOINT_L_KNEE] < 0.6f);
    }
    tm_db_clip_t w;
    tm_db_clip_get(&db, 0, &w);
    const float *r = w.root + (size_t)(w.frame_count - 1) * w.root_dim;
    float travel = hypotf(r[2 * 2], r[2 * 2 + 1]);  /* side view */
    assert_true(travel > 1.2f && travel < 3.0f);
    assert_int_equal(tm_db_image_count(&db), 42);   /* 6 mannequins per source */
    tm_db_close(&db);
    const char *info = tool_info(out);
    assert_non_null(strstr(info, "labels: walk jump boxing jumping-jacks dab wave-hello zombie dance"));
    assert_non_null(strstr(info, "Boxing_Toes boxing 0.6s-end"));
    assert_non_null(strstr(info, "all CRCs ok"));
}

static void test_shared_clips(void **state)
{
    (void)state;
    TM_NEED_SHARED_DATA();
    static const char *const bvh[] = {
        "mocap/cmu/02_01_walk.bvh", "mocap/cmu/01_01_forward_jumps.bvh",
        "mocap/cmu/131_03_start_hop_stop_scaled_m.bvh", "mocap/cmu/cmu_run_filtered_dazrig.bvh",
        "mocap/cmu-iclone/002_03.bvh", "mocap/cmu-iclone/002_04.bvh",
        "mocap/bandai/dataset-1_dash_normal_001.bvh", "mocap/bandai/dataset-1_run_normal_001.bvh",
        "mocap/bandai/dataset-1_walk-back_normal_001.bvh", "mocap/bandai/dataset-1_walk-left_normal_001.bvh",
        "mocap/bandai/dataset-1_walk-right_normal_001.bvh", "mocap/bandai/dataset-1_walk_normal_001.bvh",
        "mocap/bandai/dataset-1_walk_normal_002.bvh", "mocap/tracemove/walk.bvh",
    };
    static const char *const planar[] = {
        "mocap/tracemove/walk.3d", "mocap/tracemove/walk.3d_leftwalk", "mocap/tracemove/walk.3drun",
    };
    static char paths[20][1200];
    tm_build_options_t o;
    const char *out = tmp_path("shared.tmdb");
    opts_init(&o, out);
    int n = 0;
    for (size_t i = 0; i < sizeof bvh / sizeof bvh[0]; i++, n++) {
        snprintf(paths[n], sizeof paths[n], "%s", tm_test_shared_path(bvh[i]));
        opts_source(&o, TM_SOURCE_BVH, paths[n]);
    }
    for (size_t i = 0; i < sizeof planar / sizeof planar[0]; i++, n++) {
        snprintf(paths[n], sizeof paths[n], "%s:%s", tm_test_shared_path(planar[i]),
                 strstr(planar[i], "run") ? "run" : "walk");
        opts_source(&o, TM_SOURCE_PLANAR, paths[n]);
    }
    o.workers = 2;
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    db_open_ok(&db, out);
    assert_int_equal(tm_db_clip_count(&db), 2 * n);
    tm_db_close(&db);
    const char *info = tool_info(out);
    for (size_t i = 0; i < sizeof bvh / sizeof bvh[0]; i++) {
        const char *base = strrchr(bvh[i], '/') + 1;
        char stem[64];
        snprintf(stem, sizeof stem, "%.*s", (int)strcspn(base, "."), base);
        if (!strstr(info, stem)) fail_msg("info does not list %s:\n%s", stem, info);
    }
    assert_non_null(strstr(info, "labels: walk jump hop run"));
}

/* `dump` refuses an image number that is not one, instead of dumping 0. */
static void test_dump_bad_index(void **state)
{
    (void)state;
    const char *build = getenv("BUILD"), *runner = getenv("RUNNER");
    const char *db = getenv("TRACEMOVE_DB");
    char dbp[1200], cmd[4096], out[1024];
    snprintf(dbp, sizeof dbp, "%s", db && *db ? db : "build/default.tmdb");
    if (access(dbp, R_OK)) { print_message("skipped: no default database\n"); skip(); }
    const char *bad[] = { "abc", "-1", "1x", "" };
    for (int k = 0; k < 4; k++) {
        snprintf(cmd, sizeof cmd, "%s '%s/tracemove-db' dump '%s' '%s' '%s/never.png' 2>&1", runner ? runner : "",
                 build && *build ? build : "build", dbp, bad[k], tm_test_tmpdir("dump"));
        FILE *p = popen(cmd, "r");
        assert_non_null(p);
        size_t n = fread(out, 1, sizeof out - 1, p);
        out[n] = 0;
        int rc = pclose(p);
        char want[200];
        snprintf(want, sizeof want, "tracemove-db dump: the image number \"%s\" is not a whole number from 0 up.\n", bad[k]);
        assert_string_equal(out, want);
        assert_int_not_equal(rc, 0);
    }
}


/* ---- distinct poses ------------------------------------------------------- */

static double pose_gap(const float a[TM_JOINT_COUNT][2], const float b[TM_JOINT_COUNT][2])
{
    double d = 0;
    for (int j = 0; j < TM_JOINT_COUNT; j++) d += hypot(a[j][0] - b[j][0], a[j][1] - b[j][1]);
    return d / TM_JOINT_COUNT;
}

/* --distinct-poses D: no two kept poses of one view are closer than D, and
 * every pose of the plain build lies within D of a kept one (the greedy
 * selection covers the clip); fewer figures than the plain build. */
static void test_distinct_poses(void **state)
{
    (void)state;
    char spec[1200];
    snprintf(spec, sizeof spec, "%s:walk", g_bvh);
    const char *plain = tmp_path("plain.tmdb"), *dist = tmp_path("distinct.tmdb");
    const double D = 4.0;
    for (int k = 0; k < 2; k++) {
        tm_build_options_t o;
        opts_init(&o, k ? dist : plain);
        opts_source(&o, TM_SOURCE_BVH, spec);
        o.mannequins = 1;
        o.mannequin_step = 1;
        o.mannequin_views[0] = 90;
        o.mannequin_views[1] = 0;
        o.mannequin_view_count = 2;
        o.distinct_poses = k ? D : 0;
        assert_int_equal(build_run(&o), 0);
    }
    tm_db_t a, b;
    db_open_ok(&a, plain);
    db_open_ok(&b, dist);
    uint32_t na = tm_db_image_count(&a), nb = tm_db_image_count(&b);
    assert_true(nb > 2 && nb < na);
    for (uint32_t i = 0; i < nb; i++) {
        tm_db_image_t mi;
        tm_db_image_get(&b, i, &mi);
        for (uint32_t j = i + 1; j < nb; j++) {
            tm_db_image_t mj;
            tm_db_image_get(&b, j, &mj);
            if (mi.view == mj.view) assert_true(pose_gap((const float (*)[2])mi.pose, (const float (*)[2])mj.pose) >= D);
        }
    }
    for (uint32_t i = 0; i < na; i++) {
        tm_db_image_t m;
        tm_db_image_get(&a, i, &m);
        double best = 1e9;
        for (uint32_t j = 0; j < nb; j++) {
            tm_db_image_t mj;
            tm_db_image_get(&b, j, &mj);
            if (mj.view != m.view) continue;
            double g = pose_gap((const float (*)[2])m.pose, (const float (*)[2])mj.pose);
            if (g < best) best = g;
        }
        assert_true(best < D);
    }
    tm_db_close(&a);
    tm_db_close(&b);
}

/* ---- the person's edges alone ------------------------------------------------ */

static void rect_outline(uint8_t *g, int x0, int y0, int x1, int y1)
{
    for (int x = x0; x <= x1; x++)
        for (int t = 0; t < 2; t++) g[(y0 + t) * TM_EDGE_SIZE + x] = g[(y1 - t) * TM_EDGE_SIZE + x] = 0;
    for (int y = y0; y <= y1; y++)
        for (int t = 0; t < 2; t++) g[y * TM_EDGE_SIZE + x0 + t] = g[y * TM_EDGE_SIZE + x1 - t] = 0;
}

/* A sequence of 10 frames: a room (window frames at irregular places and a skirting line)
 * that slides 6 px a frame, as when the crop follows a walker, and a "person"
 * (a tall outline with a head box) that stays in the middle with its
 * legs moving.  --person-only keeps the person's lines and drops the
 * room's away from the person. */
static void test_person_only(void **state)
{
    (void)state;
#ifndef TM_HAVE_OPENCV
    skip();
#else
    char dir[1200];
    snprintf(dir, sizeof dir, "%s/seq", g_dir);
    char cmd[1300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir);
    assert_int_equal(system(cmd), 0);
    static uint8_t g[TM_EDGE_PIXELS];
    const int n = 10;
    for (int f = 0; f < n; f++) {
        memset(g, 255, sizeof g);
        int sh = 6 * f;
        static const int posts[] = { -90, -41, 17, 61, 143, 199, 251 };   /* irregular */
        for (int w = 0; w < 7; w++) {                                 /* window frames */
            int x0 = posts[w] + sh, x1 = x0 + 24 + 7 * w;
            if (x0 >= 12 && x1 < 288) rect_outline(g, x0, 40 + 3 * w, x1, 110);
        }
        for (int x = 10; x < 290; x++) g[200 * TM_EDGE_SIZE + x] = g[201 * TM_EDGE_SIZE + x] = 0;  /* skirting */
        rect_outline(g, 130, 60, 170, 180);                           /* body */
        rect_outline(g, 140, 30, 160, 56);                            /* head */
        int leg = (f % 4) * 5;
        rect_outline(g, 132 + leg, 182, 146 + leg, 260);             /* legs */
        rect_outline(g, 156 - leg, 182, 168 - leg, 260);
        char path[1400];
        snprintf(path, sizeof path, "%s/p-01-%d.png", dir, f);   /* name order = frame order */
        assert_int_equal(png_io_write_grey(path, g, TM_EDGE_SIZE, TM_EDGE_SIZE), 0);
    }
    tm_build_options_t o;
    const char *out = tmp_path("person.tmdb");
    opts_init(&o, out);
    opts_source(&o, TM_SOURCE_EDGES, dir);
    o.person_only = 1;
    assert_int_equal(build_run(&o), 0);
    tm_db_t db;
    db_open_ok(&db, out);
    assert_int_equal(tm_db_image_count(&db), n);
    static uint8_t dark[TM_EDGE_PIXELS];
    for (uint32_t i = 0; i < (uint32_t)n; i++) {
        tm_db_image_t m;
        tm_db_image_get(&db, i, &m);
        assert_int_equal(tm_db_image_edges(&db, i, dark), 0);
        /* the body's and the head's sides are kept */
        assert_true(dark[120 * TM_EDGE_SIZE + 130] > 128);
        assert_true(dark[120 * TM_EDGE_SIZE + 169] > 128);
        assert_true(dark[40 * TM_EDGE_SIZE + 140] > 128);
        /* the skirting line away from the person and the window are gone */
        assert_true(dark[200 * TM_EDGE_SIZE + 40] < 32);
        assert_true(dark[200 * TM_EDGE_SIZE + 260] < 32);
        /* the window frames away from the person: gone where the frames
         * on both sides show the room (the first and last two frames see
         * parts of it that no neighbour shows at that place) */
        int win = 0;
        for (int y = 40; y <= 110; y++)
            for (int x = 12; x < 288; x++)
                if (x < 120 || x > 180) win += dark[y * TM_EDGE_SIZE + x] > 64;
        if (m.frame >= 2 && m.frame < (uint32_t)n - 2) assert_int_equal(win, 0);
    }
    tm_db_close(&db);
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clip_import),
        cmocka_unit_test(test_clips_file),
        cmocka_unit_test(test_mannequin_render),
        cmocka_unit_test(test_mannequin_db),
        cmocka_unit_test(test_stick_figures),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_shard_merge),
        cmocka_unit_test(test_default_sources),
        cmocka_unit_test(test_shared_clips),
        cmocka_unit_test(test_dump_bad_index),
        cmocka_unit_test(test_distinct_poses),
        cmocka_unit_test(test_person_only),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
