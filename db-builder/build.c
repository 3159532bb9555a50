/* build.c — see build.h.  `tracemove-db build` and `tracemove-db merge`. */
#include "build.h"

#include <dirent.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "shadow/hintdb.h"
#include "io/hintdb_writer.h"
#include "mannequin.h"
#include "mocap.h"
#include "png_io.h"
#include "motion/skeleton.h"
#ifdef TM_HAVE_OPENCV
#include "person_cv.h"
#include "video_cv.h"
#endif

#define THUMB 30
#define JOBS_PER_WORKER 8

typedef enum { JOB_EDGES, JOB_MANNEQUIN, JOB_VIDEO } job_kind_t;

/* One figure to make: inputs filled by the generator (main thread),
 * outputs by a worker, committed in order by the main thread. */
typedef struct {
    job_kind_t kind;
    int src;                      /* source index                         */
    char path[4096];              /* edges: the PNG                       */
    char source[600];             /* source string of the image           */
    uint32_t frame;
    int clip;                     /* mannequin: index into b->clips       */
    int stick;                    /* mannequin: drawn as a stick figure   */
    int preloaded;                /* edges: grey is filled on input       */
    int view, view_m;             /* global view index, and mirrored one  */
    float yaw;
    /* outputs */
    int status;                   /* 0 ok, 1 unreadable (skipped)         */
    char err[600];
    uint8_t grey[TM_EDGE_PIXELS]; /* the figure (video: filled on input)  */
    int n_out;
    tm_db_image_in_t meta[2];
    uint8_t dark[2][TM_EDGE_PIXELS];
    tm_db_patch_t patches[2][TM_BICE_DB_GRID * TM_BICE_DB_GRID];
    uint32_t np[2];
} job_t;

typedef struct {
    tm_edgemap_work_t ework;
    tm_bice_work_t bwork;
    tm_edgemap_t em;
    tm_mq_work_t mq;
    uint8_t flip[TM_EDGE_PIXELS];
} scratch_t;

/* Generator state of the current source. */
typedef struct {
    int src, started;
    char **names;                 /* edges: sorted file names            */
    size_t n_names, idx;
    int c0, c1, c, vi, f;         /* motion: clips [c0, c1), position     */
    float last_pose[TM_JOINT_COUNT][2];
    int have_last_pose;
    /* distinct poses: the poses kept so far of this source, per view */
    float (*kept[2 * TM_MOTION_MAX_VIEWS])[TM_JOINT_COUNT][2];
    int n_kept[2 * TM_MOTION_MAX_VIEWS], cap_kept[2 * TM_MOTION_MAX_VIEWS];
    int stick_pending;            /* the last mannequin's stick figure is next */
    int stick_c, stick_f;         /* … its clip and frame                 */
    float stick_yaw;              /* … and view                           */
    int used;                     /* figures generated from this source   */
    uint8_t *person;              /* edges, --person-only: every image's
                                     person edges, in name order          */
    const char *base;             /* edges: folder's last component       */
    int baselen;
#ifdef TM_HAVE_OPENCV
    tm_cv_video_t *video;
#endif
} gen_t;

typedef struct {
    const tm_build_options_t *opt;
    tm_db_writer_t *w;
    tm_minhash_t mh;
    /* clips */
    tm_mocap_cache_t cache;
    tm_mocap_clip_t *clips;
    int n_clips, cap_clips;
    uint32_t *clip_db, *clip_db_m;    /* db index of each clip and mirror */
    int *clip_src;                    /* source of each clip              */
    /* views */
    float views[2 * TM_MOTION_MAX_VIEWS];
    int n_views, n_clip_views;
    /* figures */
    int workers;
    scratch_t **scratch;
    job_t *jobs;
    int batch;
    atomic_int next_job;
    int batch_len;
    gen_t gen;
    uint64_t seq;                     /* figures generated so far         */
    uint64_t shard_lo, shard_hi;
    float last_thumb[THUMB * THUMB];
    int have_last, thumb_src;
    uint32_t images, thinned, skipped, pose_thinned, pose_distinct_skipped;
    uint64_t patches_total;
    uint32_t per_src[TM_BUILD_MAX_SOURCES];
} build_t;

/* 30×30 block-mean thumbnail: near-duplicate frames of a sequence differ
 * by little everywhere. */
static void thumb_make(const uint8_t *grey, float *t)
{
    const int b = TM_EDGE_SIZE / THUMB;
    for (int ty = 0; ty < THUMB; ty++)
        for (int tx = 0; tx < THUMB; tx++) {
            int s = 0;
            for (int y = 0; y < b; y++)
                for (int x = 0; x < b; x++) s += grey[(ty * b + y) * TM_EDGE_SIZE + tx * b + x];
            t[ty * THUMB + tx] = (float)s / (b * b);
        }
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

static int has_png_suffix(const char *n)
{
    size_t l = strlen(n);
    return l > 4 && (strcmp(n + l - 4, ".png") == 0 || strcmp(n + l - 4, ".PNG") == 0);
}

static int is_motion_kind(tm_source_kind_t k)
{
    return k == TM_SOURCE_BVH || k == TM_SOURCE_PLANAR || k == TM_SOURCE_CLIPS || k == TM_SOURCE_INDEX;
}

/* ---- phase 1: clips ------------------------------------------------------- */

static int clips_add_spec(build_t *b, int src, const tm_mocap_spec_t *spec, const tm_motion_params_t *mp)
{
    if (b->n_clips == b->cap_clips) {
        int ncap = b->cap_clips ? b->cap_clips * 2 : 16;
        tm_mocap_clip_t *nc = realloc(b->clips, (size_t)ncap * sizeof *nc);
        uint32_t *n1 = realloc(b->clip_db, (size_t)ncap * sizeof *n1);
        if (n1) b->clip_db = n1;
        uint32_t *n2 = realloc(b->clip_db_m, (size_t)ncap * sizeof *n2);
        if (n2) b->clip_db_m = n2;
        int *n3 = realloc(b->clip_src, (size_t)ncap * sizeof *n3);
        if (n3) b->clip_src = n3;
        if (nc) b->clips = nc;
        if (!nc || !n1 || !n2 || !n3) { fprintf(stderr, "tracemove-db: out of memory for clips.\n"); return -1; }
        b->cap_clips = ncap;
    }
    char err[512];
    tm_mocap_clip_t *c = &b->clips[b->n_clips];
    if (mocap_clip_load(&b->cache, spec, mp, c, err, sizeof err)) {
        fprintf(stderr, "tracemove-db: %s\n", err);
        return -1;
    }
    b->clip_src[b->n_clips] = src;
    const tm_clip2d_t *pair[2] = { &c->clip, &c->mirror };
    for (int m = 0; m < 2; m++) {
        const tm_clip2d_t *k = pair[m];
        float bones[TM_JOINT_COUNT];
        tm_db_clip_in_t in;
        mocap_clip_db_input(k, bones, &in);
        uint32_t idx;
        if (tm_db_writer_add_clip_flags(b->w, &in, m ? TM_DB_CLIP_MIRRORED : 0u, &idx) != TM_DB_OK) {
            fprintf(stderr, "tracemove-db: %s\n", tm_db_writer_message(b->w));
            mocap_clip_free(c);
            return -1;
        }
        (m ? b->clip_db_m : b->clip_db)[b->n_clips] = idx;
    }
    if (!b->opt->quiet)
        printf("  clip %s [%s]: %d frames at %g fps, %d views (+ mirrored)\n", c->clip.name, c->clip.label,
               c->clip.n_frames, c->clip.fps, c->clip.n_views);
    b->n_clips++;
    return 0;
}

static int clips_load(build_t *b)
{
    tm_motion_params_t mp;
    tm_motion_params_default(&mp);
    mp.fps = (float)b->opt->fps;
    mp.n_views = b->opt->views > 0 ? b->opt->views : TM_MOTION_DEFAULT_VIEWS;
    for (int s = 0; s < b->opt->source_count; s++) {
        const tm_source_t *src = &b->opt->sources[s];
        char err[512];
        if (src->kind == TM_SOURCE_BVH || src->kind == TM_SOURCE_PLANAR) {
            tm_mocap_spec_t spec;
            if (mocap_spec_parse(src->path, src->kind == TM_SOURCE_PLANAR ? TM_MOCAP_PLANAR : TM_MOCAP_BVH,
                                 &spec, err, sizeof err)) {
                fprintf(stderr, "tracemove-db: %s.\n", err);
                return -1;
            }
            if (clips_add_spec(b, s, &spec, &mp)) return -1;
        } else if (src->kind == TM_SOURCE_CLIPS || src->kind == TM_SOURCE_INDEX) {
            tm_mocap_spec_t *specs;
            int n;
            if ((src->kind == TM_SOURCE_CLIPS ? mocap_clips_file_read : mocap_index_read)(src->path, &specs, &n,
                                                                                         err, sizeof err)) {
                fprintf(stderr, "tracemove-db: %s.\n", err);
                return -1;
            }
            for (int i = 0; i < n; i++)
                if (clips_add_spec(b, s, &specs[i], &mp)) { free(specs); return -1; }
            free(specs);
        }
    }
    return 0;
}

/* Global view index of a yaw, adding it when new. */
static int view_index(build_t *b, float yaw)
{
    yaw = fmodf(fmodf(yaw, 360.0f) + 360.0f, 360.0f);
    for (int v = 0; v < b->n_views; v++) {
        float d = fabsf(b->views[v] - yaw);
        if (d < 1e-3f || fabsf(d - 360.0f) < 1e-3f) return v;
    }
    if (b->n_views == (int)(sizeof b->views / sizeof b->views[0])) return -1;
    b->views[b->n_views] = yaw;
    return b->n_views++;
}

static int views_setup(build_t *b)
{
    int any_motion = 0;
    for (int s = 0; s < b->opt->source_count; s++) any_motion |= is_motion_kind(b->opt->sources[s].kind);
    if (!any_motion) return 0;
    int nv = b->opt->views > 0 ? b->opt->views : TM_MOTION_DEFAULT_VIEWS;
    for (int v = 0; v < nv; v++) view_index(b, 360.0f * v / (float)nv);
    b->n_clip_views = b->n_views;
    if (b->opt->mannequins)
        for (int v = 0; v < b->opt->mannequin_view_count; v++)
            if (view_index(b, b->opt->mannequin_views[v]) < 0 || view_index(b, 360.0f - b->opt->mannequin_views[v]) < 0) {
                fprintf(stderr, "tracemove-db: too many mannequin views.\n");
                return -1;
            }
    if (tm_db_writer_set_views(b->w, b->views, (uint32_t)b->n_views) != TM_DB_OK) {
        fprintf(stderr, "tracemove-db: %s\n", tm_db_writer_message(b->w));
        return -1;
    }
    return 0;
}

/* ---- phase 2: figure generator ------------------------------------------- */

static void gen_reset(gen_t *g)
{
    for (size_t i = 0; i < g->n_names; i++) free(g->names[i]);
    free(g->names);
    for (int v = 0; v < 2 * TM_MOTION_MAX_VIEWS; v++) free(g->kept[v]);
    free(g->person);
#ifdef TM_HAVE_OPENCV
    if (g->video) tm_cv_video_close(g->video);
#endif
    int src = g->src;
    memset(g, 0, sizeof *g);
    g->src = src;
}

/* The sequence an image file belongs to and its frame number:
 * "SUBJECT-SEQ-FRAME.png" → key length up to the last '-' and FRAME; a
 * name without '-' is a sequence of its own, frame 0. */
static int seq_key_len(const char *n) { const char *d = strrchr(n, '-'); return d ? (int)(d - n) : (int)strlen(n); }
static long seq_frame(const char *n) { const char *d = strrchr(n, '-'); return d ? strtol(d + 1, NULL, 10) : 0; }

static const char *const *g_seq_names;   /* for seq_cmp (qsort has no context) */
static int seq_cmp(const void *a, const void *c)
{
    const char *x = g_seq_names[*(const int *)a], *y = g_seq_names[*(const int *)c];
    int lx = seq_key_len(x), ly = seq_key_len(y);
    int k = strncmp(x, y, (size_t)(lx < ly ? lx : ly));
    if (k || lx != ly) return k ? k : lx - ly;
    long fx = seq_frame(x), fy = seq_frame(y);
    return fx < fy ? -1 : fx > fy ? 1 : strcmp(x, y);
}

/* --person-only: reads every image of the folder, groups them into
 * sequences (seq_key_len) in frame order and keeps each frame's person
 * edges (person_cv.h).  Memory: 90 kB an image. */
static int person_preload(build_t *b, gen_t *g, const tm_source_t *src)
{
#ifdef TM_HAVE_OPENCV
    size_t n = g->n_names;
    g->person = malloc(n * TM_EDGE_PIXELS + 1);
    int *order = malloc((n + 1) * sizeof *order);
    const uint8_t **in = malloc((n + 1) * sizeof *in);
    uint8_t **out = malloc((n + 1) * sizeof *out);
    int rc = 0;
    if (!g->person || !order || !in || !out) { fprintf(stderr, "tracemove-db: out of memory for --person-only.\n"); rc = -1; }
    for (size_t i = 0; i < n && !rc; i++) {
        char path[4096], err[600];
        uint8_t *img;
        int w, h;
        snprintf(path, sizeof path, "%s/%s", src->path, g->names[i]);
        if (png_io_read_grey(path, &img, &w, &h, err, sizeof err) != 0) {
            fprintf(stderr, "tracemove-db: %s\n", err);
            rc = -1;
            break;
        }
        png_io_fit(img, w, h, g->person + i * TM_EDGE_PIXELS, TM_EDGE_SIZE);
        free(img);
        order[i] = (int)i;
    }
    if (!rc) {
        g_seq_names = (const char *const *)g->names;
        qsort(order, n, sizeof *order, seq_cmp);
        uint32_t masked = 0;
        for (size_t s0 = 0; s0 < n && !rc;) {
            size_t s1 = s0 + 1;
            const char *k = g->names[order[s0]];
            while (s1 < n && seq_key_len(g->names[order[s1]]) == seq_key_len(k) &&
                   !strncmp(g->names[order[s1]], k, (size_t)seq_key_len(k))) s1++;
            for (size_t i = s0; i < s1; i++) {
                in[i - s0] = g->person + (size_t)order[i] * TM_EDGE_PIXELS;
                out[i - s0] = g->person + (size_t)order[i] * TM_EDGE_PIXELS;
            }
            char err[600];
            int r = tm_cv_person_edges(in, out, (int)(s1 - s0), err, sizeof err);
            if (r < 0) { fprintf(stderr, "tracemove-db: %s: %s\n", src->path, err); rc = -1; }
            else masked += (uint32_t)r;
            s0 = s1;
        }
        if (!rc && !b->opt->quiet)
            printf("  %s: the person's edges alone in %u of %zu images\n", src->path, masked, n);
    }
    free(order);
    free(in);
    free(out);
    return rc;
#else
    (void)b; (void)g;
    fprintf(stderr, "tracemove-db: %s: --person-only needs OpenCV; install libopencv-dev and rebuild.\n", src->path);
    return -1;
#endif
}

static int gen_start_edges(build_t *b, gen_t *g, const tm_source_t *src)
{
    DIR *d = opendir(src->path);
    if (!d) {
        fprintf(stderr, "tracemove-db: the edge-image folder %s cannot be read; check the path.\n", src->path);
        return -1;
    }
    size_t cap = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!has_png_suffix(e->d_name)) continue;
        if (g->n_names == cap) {
            cap = cap ? cap * 2 : 256;
            char **nn = realloc(g->names, cap * sizeof *nn);
            if (!nn) { closedir(d); return -1; }
            g->names = nn;
        }
        g->names[g->n_names++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(g->names, g->n_names, sizeof *g->names, cmp_str);
    /* the source string keeps the folder's last component and the file */
    const char *base = src->path + strlen(src->path);
    while (base > src->path && base[-1] == '/') base--;
    const char *end = base;
    while (base > src->path && base[-1] != '/') base--;
    g->base = base;
    g->baselen = (int)(end - base);
    if (b->opt->person_only) return person_preload(b, g, src);
    return 0;
}

/* The views a mannequin is rendered at (yaw degrees). */
static int mq_view_count(const build_t *b, const tm_mocap_clip_t *c)
{
    if (c->motion->m3.planar) return 0;   /* no depth: no volumetric figure */
    return b->opt->mannequin_view_count ? b->opt->mannequin_view_count : c->clip.n_views;
}

static float mq_view_yaw(const build_t *b, const tm_mocap_clip_t *c, int vi)
{
    return b->opt->mannequin_view_count ? b->opt->mannequin_views[vi] : c->clip.yaw_deg[vi];
}

/* Next mannequin of a motion source, thinning near-duplicate poses. */
static void mannequin_job(build_t *b, job_t *job, int c, int f, float yaw, int stick)
{
    job->kind = JOB_MANNEQUIN;
    job->clip = c;
    job->frame = (uint32_t)f;
    job->yaw = yaw;
    job->stick = stick;
    job->view = view_index(b, yaw);
    job->view_m = view_index(b, 360.0f - yaw);
    snprintf(job->source, sizeof job->source, "%s/%s", stick ? "stick" : "mannequin", b->clips[c].source);
}

/* Mean joint distance (px) of two normalised poses, or a value ≥ limit
 * once the partial sum shows it is (the search only asks "closer than
 * limit?"). */
static double pose_distance(const float a[TM_JOINT_COUNT][2], const float c[TM_JOINT_COUNT][2], double limit)
{
    double d = 0, stop = limit * TM_JOINT_COUNT;
    for (int j = 0; j < TM_JOINT_COUNT && d < stop; j++) d += hypot(a[j][0] - c[j][0], a[j][1] - c[j][1]);
    return d / TM_JOINT_COUNT;
}

/* Distinct poses (--distinct-poses PX): 1 when pose is within PX of a pose
 * already kept for this view of this source, else 0 and the pose is kept
 * (greedy, in generation order: the first of a group of similar poses
 * stands for it).  The store is per source, so the repeated cycles of a
 * long clip, the held frames of a slow bow and the same walk captured in
 * many clips of one index add one figure each.  -1: out of memory. */
static int pose_seen(build_t *b, gen_t *g, int view, const float pose[TM_JOINT_COUNT][2])
{
    const double limit = b->opt->distinct_poses;
    if (limit <= 0 || view < 0 || view >= 2 * TM_MOTION_MAX_VIEWS) return 0;
    for (int k = g->n_kept[view] - 1; k >= 0; k--)
        if (pose_distance(g->kept[view][k], pose, limit) < limit) return 1;
    if (g->n_kept[view] == g->cap_kept[view]) {
        int nc = g->cap_kept[view] ? 2 * g->cap_kept[view] : 256;
        void *nk = realloc(g->kept[view], (size_t)nc * sizeof *g->kept[view]);
        if (!nk) return -1;
        g->kept[view] = nk;
        g->cap_kept[view] = nc;
    }
    memcpy(g->kept[view][g->n_kept[view]++], pose, sizeof(float) * TM_JOINT_COUNT * 2);
    return 0;
}

/* Next mannequin of a motion source, thinning near-duplicate poses; with
 * stick figures, each kept pose is drawn twice, as the mannequin and then
 * as a stick figure (mannequin.h). */
static int gen_next_mannequin(build_t *b, gen_t *g, job_t *job)
{
    if (g->stick_pending) {
        g->stick_pending = 0;
        mannequin_job(b, job, g->stick_c, g->stick_f, g->stick_yaw, 1);
        return 1;
    }
    int step = b->opt->mannequin_step > 0 ? b->opt->mannequin_step : 1;
    while (g->c < g->c1) {
        const tm_mocap_clip_t *c = &b->clips[g->c];
        int nv = mq_view_count(b, c);
        if (g->vi >= nv) { g->c++; g->vi = 0; g->f = 0; g->have_last_pose = 0; continue; }
        if (g->f >= c->clip.n_frames) { g->vi++; g->f = 0; g->have_last_pose = 0; continue; }
        int f = g->f;
        g->f += step;
        float yaw = mq_view_yaw(b, c, g->vi);
        float p3[TM_JOINT_COUNT * 3], pose[TM_JOINT_COUNT][2];
        mocap_clip_pose3d(c, f, p3);
        if (tm_mq_pose(p3, c->clip.height, yaw, pose)) continue;
        if (b->opt->mannequin_thin > 0 && g->have_last_pose) {
            double d = 0;
            for (int j = 0; j < TM_JOINT_COUNT; j++)
                d += hypot(pose[j][0] - g->last_pose[j][0], pose[j][1] - g->last_pose[j][1]);
            if (d / TM_JOINT_COUNT < b->opt->mannequin_thin) { b->pose_thinned++; continue; }
        }
        memcpy(g->last_pose, pose, sizeof pose);
        g->have_last_pose = 1;
        int seen = pose_seen(b, g, view_index(b, yaw), pose);
        if (seen < 0) return -1;
        if (seen) { b->pose_distinct_skipped++; continue; }
        mannequin_job(b, job, g->c, f, yaw, 0);
        if (b->opt->stick_figures) {
            g->stick_pending = 1;
            g->stick_c = g->c;
            g->stick_f = f;
            g->stick_yaw = yaw;
        }
        return 1;
    }
    return 0;
}

/* Fills job with the next figure of the build; 1 = a job, 0 = the end,
 * -1 = error.  count_only: do not decode anything heavy (shard counting). */
static int gen_next(build_t *b, job_t *job)
{
    gen_t *g = &b->gen;
    const tm_build_options_t *opt = b->opt;
    for (; g->src < opt->source_count; g->src++, gen_reset(g)) {
        const tm_source_t *src = &opt->sources[g->src];
        if (!g->started) {
            g->started = 1;
            if (src->kind == TM_SOURCE_EDGES && gen_start_edges(b, g, src)) return -1;
            if (is_motion_kind(src->kind)) {
                g->c0 = g->c1 = -1;
                for (int c = 0; c < b->n_clips; c++)
                    if (b->clip_src[c] == g->src) {
                        if (g->c0 < 0) g->c0 = c;
                        g->c1 = c + 1;
                    }
                if (g->c0 < 0) g->c0 = g->c1 = 0;
                g->c = g->c0;
            }
            if (src->kind == TM_SOURCE_VIDEO) {
#ifdef TM_HAVE_OPENCV
                tm_cv_video_opts_t vo;
                tm_cv_video_opts_default(&vo);
                if (opt->video_step > 0) vo.frame_step = opt->video_step;
                char err[512];
                if (tm_cv_video_open(&g->video, src->path, &vo, err, sizeof err)) {
                    fprintf(stderr, "tracemove-db: %s\n", err);
                    return -1;
                }
#else
                fprintf(stderr, "tracemove-db: %s: this tracemove-db was built without OpenCV; "
                        "install libopencv-dev and rebuild to use --video.\n", src->path);
                return -1;
#endif
            }
        }
        if (opt->limit && g->used >= opt->limit) continue;
        memset(job, 0, offsetof(job_t, grey));
        job->src = g->src;
        int got = 0;
        if (src->kind == TM_SOURCE_EDGES) {
            if (g->idx < g->n_names) {
                const char *n = g->names[g->idx];
                job->kind = JOB_EDGES;
                snprintf(job->path, sizeof job->path, "%s/%s", src->path, n);
                snprintf(job->source, sizeof job->source, "%.*s/%s", g->baselen, g->base, n);
                job->frame = (uint32_t)g->idx;
                if (g->person) {
                    job->preloaded = 1;
                    memcpy(job->grey, g->person + g->idx * TM_EDGE_PIXELS, TM_EDGE_PIXELS);
                }
                g->idx++;
                got = 1;
            }
        } else if (is_motion_kind(src->kind)) {
            if (opt->mannequins) got = gen_next_mannequin(b, g, job);
            if (got < 0) { fprintf(stderr, "tracemove-db: out of memory for the distinct poses.\n"); return -1; }
        } else if (src->kind == TM_SOURCE_VIDEO) {
#ifdef TM_HAVE_OPENCV
            char err[512];
            tm_cv_figure_info_t info;
            int r = tm_cv_video_next(g->video, job->grey, &info, err, sizeof err);
            if (r < 0) { fprintf(stderr, "tracemove-db: %s\n", err); return -1; }
            if (r > 0) {
                const char *base = strrchr(src->path, '/');
                base = base ? base + 1 : src->path;
                job->kind = JOB_VIDEO;
                job->frame = (uint32_t)info.frame;
                snprintf(job->source, sizeof job->source, "video/%.500s", base);
                got = 1;
            }
#endif
        }
        if (got) {
            g->used++;
            return 1;
        }
    }
    return 0;
}

/* ---- workers ------------------------------------------------------------- */

/* Edge map of a figure.  Where the image is blank paper (255) a few pixels
 * around, the gradient is exactly zero and so is the edge strength, so
 * only the box around the ink needs computing (tm_edgemap_compute_rect
 * gives there exactly what the whole-image computation gives); mannequins
 * and video figures are mostly paper, which makes this ~3× cheaper. */
static void figure_edgemap(scratch_t *s, const uint8_t *g)
{
    int x0 = TM_EDGE_SIZE, y0 = TM_EDGE_SIZE, x1 = -1, y1 = -1;
    for (int y = 0; y < TM_EDGE_SIZE; y++) {
        const uint8_t *row = g + y * TM_EDGE_SIZE;
        int first = -1, last = -1;
        for (int x = 0; x < TM_EDGE_SIZE; x++)
            if (row[x] != 255) { first = x; break; }
        if (first < 0) continue;
        for (int x = TM_EDGE_SIZE - 1; x >= first; x--)
            if (row[x] != 255) { last = x; break; }
        if (first < x0) x0 = first;
        if (last > x1) x1 = last;
        if (y < y0) y0 = y;
        y1 = y;
    }
    memset(&s->em, 0, sizeof s->em);
    if (x1 < 0) return;
    const int m = 4;                     /* the σ 0.5 blur and the gradient */
    tm_box_t r = { x0 - m, y0 - m, x1 + 1 + m, y1 + 1 + m };
    tm_edgemap_compute_rect(&s->em, g, &s->ework, r);
}

static void job_describe(build_t *b, scratch_t *s, job_t *job, int k, const uint8_t *g)
{
    figure_edgemap(s, g);
    job->np[k] = tm_db_describe_image(&s->em, &s->bwork, &b->mh, job->patches[k]);
    for (int i = 0; i < TM_EDGE_PIXELS; i++) job->dark[k][i] = (uint8_t)(255 - g[i]);
}

static void job_run(build_t *b, scratch_t *s, job_t *job)
{
    tm_db_image_in_t *m = &job->meta[0];
    memset(m, 0, sizeof *m);
    m->source = job->source;
    m->clip = TM_DB_NO_CLIP;
    m->frame = job->frame;
    if (job->kind == JOB_EDGES && !job->preloaded) {
        uint8_t *img;
        int w, h;
        if (png_io_read_grey(job->path, &img, &w, &h, job->err, sizeof job->err) != 0) {
            job->status = 1;
            return;
        }
        png_io_fit(img, w, h, job->grey, TM_EDGE_SIZE);
        free(img);
    } else if (job->kind == JOB_MANNEQUIN) {
        const tm_mocap_clip_t *c = &b->clips[job->clip];
        float p3[TM_JOINT_COUNT * 3];
        mocap_clip_pose3d(c, (int)job->frame, p3);
        if (job->stick ? tm_mq_render_stick(p3, c->clip.height, job->yaw, job->grey, m->pose)
                       : tm_mq_render(p3, c->clip.height, job->yaw, &s->mq, job->grey, m->pose)) {
            snprintf(job->err, sizeof job->err, "%s frame %u: degenerate pose", c->clip.name, job->frame);
            job->status = 1;
            return;
        }
        m->clip = b->clip_db[job->clip];
        m->view = (unsigned)job->view;
        m->pose_known = 1;
    }
    job_describe(b, s, job, 0, job->grey);
    job->n_out = 1;
    if (!b->opt->mirror) return;
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++)
            s->flip[y * TM_EDGE_SIZE + x] = job->grey[y * TM_EDGE_SIZE + TM_EDGE_SIZE - 1 - x];
    tm_db_image_in_t *mm = &job->meta[1];
    *mm = *m;
    mm->mirrored = 1;
    if (job->kind == JOB_MANNEQUIN) {
        /* the flipped picture is the mirrored clip seen at yaw 360° − θ
         * (motion_prep.h), its joints' sides swapped */
        mm->clip = b->clip_db_m[job->clip];
        mm->view = (unsigned)job->view_m;
        for (int j = 0; j < TM_JOINT_COUNT; j++) {
            int mj = tm_skeleton_joint_mirror((tm_joint_t)j);
            mm->pose[j][0] = (float)TM_EDGE_SIZE - m->pose[mj][0];
            mm->pose[j][1] = m->pose[mj][1];
        }
    }
    job_describe(b, s, job, 1, s->flip);
    job->n_out = 2;
}

typedef struct {
    build_t *b;
    int w;
} worker_arg_t;

static void *worker_main(void *p)
{
    worker_arg_t *a = p;
    build_t *b = a->b;
    for (;;) {
        int i = atomic_fetch_add(&b->next_job, 1);
        if (i >= b->batch_len) break;
        job_run(b, b->scratch[a->w], &b->jobs[i]);
    }
    return NULL;
}

static void batch_run(build_t *b)
{
    atomic_store(&b->next_job, 0);
    pthread_t th[TM_BUILD_MAX_WORKERS];
    worker_arg_t args[TM_BUILD_MAX_WORKERS];
    int started = 0;
    int want = b->workers < b->batch_len ? b->workers : b->batch_len;
    for (int w = 1; w < want; w++) {
        args[w].b = b;
        args[w].w = w;
        if (pthread_create(&th[w], NULL, worker_main, &args[w]) != 0) break;
        started = w;
    }
    args[0].b = b;
    args[0].w = 0;
    worker_main(&args[0]);           /* the main thread works too */
    for (int w = 1; w <= started; w++) pthread_join(th[w], NULL);
}

/* ---- commit ---------------------------------------------------------------- */

static int job_commit(build_t *b, job_t *job)
{
    if (job->status) {
        fprintf(stderr, "tracemove-db: skipping %s.\n", job->err);
        b->skipped++;
        return 0;
    }
    if (b->opt->thin > 0 && job->kind != JOB_MANNEQUIN) {
        if (b->thumb_src != job->src) { b->have_last = 0; b->thumb_src = job->src; }
        float t[THUMB * THUMB];
        thumb_make(job->grey, t);
        double diff = 0;
        for (int k = 0; k < THUMB * THUMB; k++) diff += fabsf(t[k] - b->last_thumb[k]);
        diff /= THUMB * THUMB;
        if (b->have_last && diff < b->opt->thin) { b->thinned++; return 0; }
        memcpy(b->last_thumb, t, sizeof t);
        b->have_last = 1;
    }
    for (int k = 0; k < job->n_out; k++) {
        if (tm_db_writer_add_image(b->w, &job->meta[k], job->dark[k], job->patches[k], job->np[k], NULL) != TM_DB_OK) {
            fprintf(stderr, "tracemove-db: %s\n", tm_db_writer_message(b->w));
            return -1;
        }
        b->images++;
        b->per_src[job->src]++;
        b->patches_total += job->np[k];
    }
    return 0;
}

static int figures_run(build_t *b)
{
    int done = 0;
    while (!done) {
        b->batch_len = 0;
        while (b->batch_len < b->batch) {
            job_t *job = &b->jobs[b->batch_len];
            int r = gen_next(b, job);
            if (r < 0) return -1;
            if (r == 0) { done = 1; break; }
            uint64_t k = b->seq++;
            if (k < b->shard_lo || k >= b->shard_hi) continue;
            b->batch_len++;
        }
        if (b->batch_len == 0) break;
        batch_run(b);
        for (int i = 0; i < b->batch_len; i++)
            if (job_commit(b, &b->jobs[i])) return -1;
    }
    return 0;
}

/* Number of figures the generator yields (for the shard slices). */
static int figures_count(build_t *b, uint64_t *out)
{
    for (int s = 0; s < b->opt->source_count; s++)
        if (b->opt->sources[s].kind == TM_SOURCE_VIDEO) {
            fprintf(stderr, "tracemove-db: --shard cannot split a --video source yet; "
                    "build the video into a database of its own and merge it.\n");
            return -1;
        }
    uint64_t n = 0;
    int r;
    while ((r = gen_next(b, &b->jobs[0])) > 0) n++;
    if (r < 0) return -1;
    gen_reset(&b->gen);
    memset(&b->gen, 0, sizeof b->gen);
    b->pose_thinned = 0;
    b->pose_distinct_skipped = 0;
    *out = n;
    return 0;
}

static void build_free(build_t *b)
{
    gen_reset(&b->gen);
    for (int c = 0; c < b->n_clips; c++) mocap_clip_free(&b->clips[c]);
    free(b->clips);
    free(b->clip_db);
    free(b->clip_db_m);
    free(b->clip_src);
    mocap_cache_free(&b->cache);
    if (b->scratch)
        for (int w = 0; w < b->workers; w++) free(b->scratch[w]);
    free(b->scratch);
    free(b->jobs);
    free(b);
}

static int skeleton_set(tm_db_writer_t *w)
{
    const char *names[TM_JOINT_COUNT];
    int parents[TM_JOINT_COUNT];
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        names[j] = tm_skeleton_joint_id((tm_joint_t)j);
        parents[j] = tm_skeleton_parent[j];
    }
    return tm_db_writer_set_skeleton(w, names, parents, TM_JOINT_COUNT) == TM_DB_OK ? 0 : -1;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

int build_run(const tm_build_options_t *opt)
{
    build_t *b = calloc(1, sizeof *b);
    if (!b) { fprintf(stderr, "tracemove-db: out of memory.\n"); return 1; }
    b->opt = opt;
    b->thumb_src = -1;
    double t0 = now_s();
    b->workers = opt->workers;
    if (b->workers <= 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        b->workers = n > 0 ? (int)n : 1;
    }
    if (b->workers > TM_BUILD_MAX_WORKERS) b->workers = TM_BUILD_MAX_WORKERS;
    b->batch = JOBS_PER_WORKER * b->workers;
    b->jobs = malloc((size_t)b->batch * sizeof *b->jobs);
    b->scratch = calloc((size_t)b->workers, sizeof *b->scratch);
    int ok = b->jobs && b->scratch;
    for (int w = 0; w < b->workers && ok; w++) {
        ok = (b->scratch[w] = malloc(sizeof *b->scratch[w])) != NULL;
        if (ok) {
            tm_edgemap_work_init(&b->scratch[w]->ework);
            tm_bice_work_init(&b->scratch[w]->bwork);
        }
    }
    if (!ok) { fprintf(stderr, "tracemove-db: out of memory.\n"); build_free(b); return 1; }
    tm_minhash_init(&b->mh, TM_MINHASH_SEED);
    tm_db_writer_params_t p = { opt->fps };
    if (tm_db_writer_open(&b->w, opt->out_path, &p) != TM_DB_OK) {
        fprintf(stderr, "tracemove-db: %s\n", b->w ? tm_db_writer_message(b->w) : "cannot start the writer.");
        if (b->w) tm_db_writer_abort(b->w);
        build_free(b);
        return 1;
    }
    if (opt->run_pairs) tm_db_writer_set_run_size(b->w, opt->run_pairs);
    int rc = skeleton_set(b->w) || views_setup(b) || clips_load(b);
    b->shard_hi = UINT64_MAX;
    if (!rc && opt->shard_count > 1) {
        uint64_t total = 0;
        rc = figures_count(b, &total);
        b->shard_lo = total * (uint64_t)opt->shard_index / (uint64_t)opt->shard_count;
        b->shard_hi = total * (uint64_t)(opt->shard_index + 1) / (uint64_t)opt->shard_count;
        if (!rc && !opt->quiet)
            printf("  shard %d of %d: figures %llu..%llu of %llu\n", opt->shard_index + 1, opt->shard_count,
                   (unsigned long long)b->shard_lo, (unsigned long long)b->shard_hi, (unsigned long long)total);
    }
    if (!rc) rc = figures_run(b);
    if (rc) {
        tm_db_writer_abort(b->w);
        build_free(b);
        return 1;
    }
    char msg[TM_DB_MESSAGE_MAX];
    if (tm_db_writer_finish(b->w, msg, sizeof msg) != TM_DB_OK) {
        fprintf(stderr, "tracemove-db: %s\n", msg);
        build_free(b);
        return 1;
    }
    if (!opt->quiet) {
        for (int s = 0; s < opt->source_count; s++)
            if (b->per_src[s]) printf("  %s: %u figures\n", opt->sources[s].path, b->per_src[s]);
        printf("%s: %d clips (+ mirrored), %u images (%u near-duplicates thinned, %u similar poses skipped, "
               "%u poses not distinct skipped, %u unreadable skipped), %llu patches indexed, %d workers, %.1f s\n",
               opt->out_path, b->n_clips, b->images, b->thinned, b->pose_thinned, b->pose_distinct_skipped, b->skipped,
               (unsigned long long)b->patches_total, b->workers, now_s() - t0);
    }
    build_free(b);
    return 0;
}

/* ---- merge ------------------------------------------------------------------ */

int build_merge(const char *out_path, const char *const *inputs, int n, int quiet)
{
    if (n < 1) { fprintf(stderr, "tracemove-db merge: name at least one database to merge.\n"); return 1; }
    tm_db_t *dbs = calloc((size_t)n, sizeof *dbs);
    if (!dbs) { fprintf(stderr, "tracemove-db: out of memory.\n"); return 1; }
    int rc = 0, opened = 0;
    for (; opened < n; opened++)
        if (tm_db_open(&dbs[opened], inputs[opened], NULL) != TM_DB_OK) {
            fprintf(stderr, "tracemove-db: %s\n", tm_db_message(&dbs[opened]));
            rc = 1;
            break;
        }
    /* shards of one build carry the same clips: keep them once */
    int share = 1;
    for (int i = 1; i < opened && !rc; i++) {
        const tm_db_section_t *a = dbs[0].sec_clips, *c = dbs[i].sec_clips;
        const tm_db_section_t *ad = dbs[0].sec_clip_data, *cd = dbs[i].sec_clip_data;
        if (a->size != c->size || a->crc != c->crc || ad->size != cd->size || ad->crc != cd->crc ||
            memcmp(dbs[0].map + a->offset, dbs[i].map + c->offset, (size_t)a->size) ||
            memcmp(dbs[0].map + ad->offset, dbs[i].map + cd->offset, (size_t)ad->size))
            share = 0;
    }
    tm_db_writer_t *w = NULL;
    if (!rc) {
        tm_db_writer_params_t p = { dbs[0].header->fps };
        tm_db_status_t e = tm_db_writer_open(&w, out_path, &p);
        if (e == TM_DB_OK && dbs[0].joint_count) {
            const char *names[TM_DB_POSE_JOINTS];
            int parents[TM_DB_POSE_JOINTS];
            for (uint32_t j = 0; j < TM_DB_POSE_JOINTS; j++) {
                names[j] = tm_db_joint_name(&dbs[0], j);
                parents[j] = tm_db_joint_parent(&dbs[0], j);
            }
            e = tm_db_writer_set_skeleton(w, names, parents, TM_DB_POSE_JOINTS);
        }
        if (e == TM_DB_OK) e = tm_db_writer_set_views(w, dbs[0].views, dbs[0].header->view_count);
        if (e == TM_DB_OK && share) {
            for (uint32_t c = 0; c < dbs[0].header->clip_count && e == TM_DB_OK; c++) {
                tm_db_clip_t cl;
                tm_db_clip_in_t in;
                tm_db_clip_get(&dbs[0], c, &cl);
                tm_db_clip_to_input(&cl, &in);
                e = tm_db_writer_add_clip_flags(w, &in, tm_db_clip_flags(&dbs[0], c), NULL);
            }
        }
        for (int i = 0; i < opened && e == TM_DB_OK; i++) e = tm_db_writer_append_db(w, &dbs[i], share);
        if (e != TM_DB_OK) {
            fprintf(stderr, "tracemove-db: %s\n", w ? tm_db_writer_message(w) : "cannot start the writer.");
            if (w) tm_db_writer_abort(w);
            rc = 1;
        } else {
            char msg[TM_DB_MESSAGE_MAX];
            if (tm_db_writer_finish(w, msg, sizeof msg) != TM_DB_OK) {
                fprintf(stderr, "tracemove-db: %s\n", msg);
                rc = 1;
            }
        }
    }
    if (!rc && !quiet) {
        uint64_t images = 0;
        for (int i = 0; i < opened; i++) images += dbs[i].header->image_count;
        printf("%s: merged %d databases (%s clips), %llu images\n", out_path, opened,
               share ? "shared" : "concatenated", (unsigned long long)images);
    }
    for (int i = 0; i < opened; i++) tm_db_close(&dbs[i]);
    free(dbs);
    return rc;
}
