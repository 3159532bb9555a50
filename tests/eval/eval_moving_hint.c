/* eval_moving_hint.c — evaluation of the moving pose hint (design §4.2):
 * figures, never assertions.
 *
 * Every clip that ../shared/data/mocap/index.tsv lists is loaded as the
 * database builder loads it (db-builder/mocap.c: the index's label, the
 * lead-in trimmed by rule) and prepared at the project frame rate with the
 * standard views and a mirrored copy.
 * Leave one source out at a time: the database is every other source (all
 * views and mirrors); sketch skeletons are taken from the held-out clip's
 * frames in a side, a three-quarter and a front view, scaled so the body is
 * SKETCH_HEIGHT document units and moved, clean and with every joint
 * jittered like a person's taps.  Each sketch is matched within its own
 * label (the visitor chooses the motion) twice — from the drawn pose alone
 * ("first", a visitor's first frame) and with the previous frame's
 * skeleton ("prev", tm_moving_hint_match2: what the velocity baseline is
 * given) — the default next pose (with --paper: the paper's Algorithm 1)
 * predicts 1 and 4 frames ahead in place, and the root-centred prediction
 * is compared to the held-out clip's true frames t+1 and t+4 in the same
 * view.  Two baselines:
 * "still" (the pose does not change) and "velocity" (the last step
 * repeated, from frame t−1 as it would have been drawn).  Errors are mean
 * joint distances as a fraction of the body height.  Every label with two
 * or more sources gets its row, with the target it meets or not (judged
 * on "prev"; the by-view breakdown shows "prev" too): cyclic
 * motions (walks, runs, dashes, dribbling) lower than both baselines at 1
 * frame and at least 30 % lower at 4; the others lower at 4.
 *
 * Usage: eval_moving_hint [--data DIR] [--step K] [--seed N] [--paper] [--no-blend] [--oracle] [--only LABEL]
 *   --data  the shared data folder (default $TRACEMOVE_SHARED_DATA or
 *           ../shared/data, relative to the project root)
 *   --step  sample every K-th frame of each held-out clip (default 1)
 *   --only  hold out the clips of one label only (a quicker look)
 *   --no-blend  without the fitted blend of predictors (by default it is
 *           fitted for each held-out source on the training clips alone,
 *           tm_moving_blend_fit, as the station fits it on its database;
 *           a label left with one source borrows the mean of the other
 *           labels' fits, the station's pool, from a fit of every label)
 *   --oracle  also the diagnostic oracles (below), per held-out clip @4 and
 *           by view at the end; slow, meant with --only
 * Without the shared data it says so and exits 0, unless
 * TRACEMOVE_REQUIRE_SHARED=1 (then 1), like the tests. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "io/bvh.h"
#include "mocap.h"
#include "io/motion_prep.h"
#include "motion/moving_hint.h"
#include "motion/moving_clips.h"
#include "motion/skeleton.h"
#include "tm_config.h"

#define MAX_CLIPS 512
#define MAX_LABELS 40
#define HORIZON 4                /* frames predicted; errors at 1 and 4  */
#define SKETCH_HEIGHT 300.0f     /* body height of a sketch, document units */
/* Tap jitter: RMS displacement of a joint as a fraction of body height;
 * per-axis sigma is this / sqrt(2) so the 2D displacement is ~3 % RMS. */
#define JITTER_FRAC 0.03f
/* Sketch views by yaw (motion.h): side (facing left, like the authors'
 * figures), three-quarter, front. */
static const float sketch_yaws[] = { 90.0f, 45.0f, 0.0f };
#define N_SKETCH_VIEWS 3

/* ---- clips ------------------------------------------------------------------ */
typedef struct {
    char path[TM_MOCAP_PATH_MAX];
    char file[128];        /* folder/base name, for the listing         */
    char label[TM_MOTION_LABEL_MAX];
    char group[128];       /* source capture: left out together         */
    tm_clip2d_t clip, mirror;
} eval_clip_t;

static eval_clip_t g_clips[MAX_CLIPS];
static int g_n_clips;

/* Which capture a file comes from.  The authors' walk.3d and
 * walk.3d_leftwalk were made from their walk.bvh (same 229/230 frames), so
 * leaving one out while keeping another would test a clip against itself;
 * every other file is a capture of its own. */
static void group_of(const char *file, const char *label, char *out, size_t size)
{
    if (strncmp(file, "tracemove/walk", 14) == 0 && strcmp(label, "walk") == 0)
        snprintf(out, size, "tracemove/walk");
    else {
        size_t n = strlen(file) < size - 1 ? strlen(file) : size - 1;
        memmove(out, file, n);
        out[n] = 0;
    }
}

/* Loads every clip mocap/index.tsv lists, with the label the index gives
 * and the lead-in (a T-pose, a standing start) trimmed by the builder's
 * rule (tm_motion_lead_in), exactly as `make db-shared` takes them. */
static int load_index(const char *data)
{
    char path[600], err[512] = "";
    snprintf(path, sizeof path, "%s/mocap/index.tsv", data);
    tm_mocap_spec_t *specs = NULL;
    int n = 0;
    if (mocap_index_read(path, &specs, &n, err, sizeof err) != 0) {
        printf("eval_moving_hint: %s\n", err);
        return -1;
    }
    tm_mocap_cache_t cache = { 0 };
    tm_motion_params_t par;
    tm_motion_params_default(&par);
    size_t root_len = strlen(data) + strlen("/mocap/");
    for (int i = 0; i < n; i++) {
        const tm_mocap_spec_t *sp = &specs[i];
        if (g_n_clips >= MAX_CLIPS) {
            printf("  skip %s: more than %d clips\n", sp->path, MAX_CLIPS);
            continue;
        }
        eval_clip_t *c = &g_clips[g_n_clips];
        memset(c, 0, sizeof *c);
        snprintf(c->path, sizeof c->path, "%s", sp->path);
        snprintf(c->file, sizeof c->file, "%.127s", strlen(sp->path) > root_len ? sp->path + root_len : sp->path);
        tm_mocap_clip_t mc;
        memset(&mc, 0, sizeof mc);
        if (mocap_clip_load(&cache, sp, &par, &mc, err, sizeof err) != 0) {
            printf("  skip %s: %s\n", c->file, err);
            continue;
        }
        c->clip = mc.clip;
        c->mirror = mc.mirror;
        snprintf(c->label, sizeof c->label, "%s", sp->label);
        group_of(c->file, c->label, c->group, sizeof c->group);
        printf("  %-44s %-13s %4d frames @%g fps from %.2f s, %d view%s, height %.2f m\n",
               c->file, c->label, c->clip.n_frames, c->clip.fps, c->clip.t0,
               c->clip.n_views, c->clip.n_views == 1 ? " (planar)" : "s", c->clip.height);
        g_n_clips++;
    }
    mocap_cache_free(&cache);
    free(specs);
    return 0;
}

/* ---- random numbers (fixed seed: the jitter is the same on every run) ------- */
static uint64_t g_rng = 0x5eed1234abcdULL;

static double rng_uniform(void)
{
    /* xorshift64*: small, portable, and the same sequence everywhere. */
    g_rng ^= g_rng >> 12;
    g_rng ^= g_rng << 25;
    g_rng ^= g_rng >> 27;
    uint64_t r = g_rng * 2685821657736338717ULL;
    return ((double)(r >> 11) + 0.5) / 9007199254740992.0;
}

static double rng_gauss(void)
{
    double u = rng_uniform(), v = rng_uniform();
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

/* ---- poses ------------------------------------------------------------------ */
#define NJ TM_JOINT_COUNT

/* A clip pose (metres, root-centred) in sketch units, moved to (ox, oy). */
static void to_sketch(const float *q, float scale, float ox, float oy,
                      float jitter_sigma, float out[NJ][2])
{
    for (int j = 0; j < NJ; j++) {
        out[j][0] = q[2 * j] * scale + ox;
        out[j][1] = q[2 * j + 1] * scale + oy;
        if (jitter_sigma > 0) {
            out[j][0] += (float)(rng_gauss() * jitter_sigma);
            out[j][1] += (float)(rng_gauss() * jitter_sigma);
        }
    }
}

/* Mean distance of the non-root joints after root-centring both poses
 * (the root itself is 0 by construction), as a fraction of height. */
static double pose_error(const float a[NJ][2], const float b[NJ][2], float height)
{
    double sum = 0.0;
    for (int j = 1; j < NJ; j++) {
        double dx = (a[j][0] - a[0][0]) - (b[j][0] - b[0][0]);
        double dy = (a[j][1] - a[0][1]) - (b[j][1] - b[0][1]);
        sum += sqrt(dx * dx + dy * dy);
    }
    return sum / (NJ - 1) / height;
}


/* Screen direction the figure faces: +1 right, −1 left, 0 towards or away
 * from the viewer (front/back: no side to get wrong).  Facing +Z projects
 * to screen x = −sin θ (motion.h). */
static int facing_of(float yaw)
{
    float s = sinf(yaw * (float)M_PI / 180.0f);
    return s < -0.1f ? 1 : s > 0.1f ? -1 : 0;
}

/* ---- statistics ----------------------------------------------------------- */
enum { M_METHOD, M_PREV, M_STILL, M_VEL, N_METHODS };
enum { C_CLEAN, C_JITTER, N_COND };
enum { H1, H4, N_H };
static const char *const cond_name[N_COND] = { "clean", "jittered" };

typedef struct {
    char label[TM_MOTION_LABEL_MAX];
    int clips, clips_evaluated;
    long samples;                         /* sketches per condition      */
    double err[N_COND][N_H][N_METHODS];   /* sums                        */
    long no_motion;                       /* held-out label not in the DB */
    /* per sketch view, method vs still vs velocity (clean, @1 and @4) */
    double err_view[N_SKETCH_VIEWS][N_COND][N_H][N_METHODS];
    long samples_view[N_SKETCH_VIEWS];
    /* view confusion (3D held-out clips; per condition) */
    long conf_n[N_COND], conf_same_class[N_COND], conf_same_yaw[N_COND];
    long conf_facing_n[N_COND], conf_facing_ok[N_COND];
    long conf_planar[N_COND], conf_mirrored_clip[N_COND];
    long conf_matrix[N_SKETCH_VIEWS][8];  /* clean: true view x matched yaw/45 */
    /* diagnostics: method error split by whether the view was right */
    double err_right_view[N_H], err_wrong_view[N_H];
    long n_right_view, n_wrong_view;
    long end_stop[N_COND];                /* matched frame + 4 beyond its clip */
    double match_cost_rel[N_COND];
} label_stats_t;

static label_stats_t g_stats[MAX_LABELS];
static int g_n_labels;

static label_stats_t *stats_for(const char *label)
{
    for (int i = 0; i < g_n_labels; i++)
        if (strcmp(g_stats[i].label, label) == 0) return &g_stats[i];
    if (g_n_labels >= MAX_LABELS) return NULL;
    label_stats_t *s = &g_stats[g_n_labels++];
    memset(s, 0, sizeof *s);
    snprintf(s->label, sizeof s->label, "%s", label);
    return s;
}

/* Walk first, then the other cyclic motions, then the rest in order of
 * appearance in the index. */
static const char *const label_order[] = {
    "walk", "walk-back", "walk-left", "walk-right", "walk-uneven", "run", "dash", "dribble",
    "jump", "hop",
};

/* The motions that repeat a cycle: the target for them is stricter (lower
 * than both baselines at 1 frame and at least 30 % lower at 4). */
static int label_cyclic(const char *label)
{
    return strncmp(label, "walk", 4) == 0 || !strcmp(label, "run") || !strcmp(label, "dash") ||
           !strcmp(label, "dribble");
}

/* Whether a row meets the target (clean sketches). */
static const char *row_verdict(const label_stats_t *s, int cond)
{
    double m1 = s->err[cond][H1][M_PREV], m4 = s->err[cond][H4][M_PREV];
    double b1 = fmin(s->err[cond][H1][M_STILL], s->err[cond][H1][M_VEL]);
    double b4 = fmin(s->err[cond][H4][M_STILL], s->err[cond][H4][M_VEL]);
    if (label_cyclic(s->label)) return m1 < b1 && m4 <= 0.7 * b4 ? "met" : "NOT met";
    return m4 < b4 ? "met" : "NOT met";
}

/* ---- the leave-one-out loop ----------------------------------------------- */
static tm_motion_ref_t g_refs[2 * MAX_CLIPS];
static tm_moving_hint_method_t g_method = TM_MOVING_HINT_METHOD_ANGLE;   /* --paper: Algorithm 1 */
static const char *g_only;   /* --only LABEL: held-out clips of that label only */
static int g_no_blend;   /* --no-blend: the captures' prediction as it is */

/* The fitted labels' coefficients on a database of every clip, fitted
 * once when first needed: a held-out label left with one source cannot
 * be fitted and borrows the mean of the other labels' (the station's
 * pool, tm_moving_blend_pool).  A source belongs to one label, so the
 * other labels' fits are those of the station on a database without the
 * held-out source. */
typedef struct {
    const char *label;
    float coef[TM_MOVING_HINT_BLEND_K][2];
} label_fit_t;
static label_fit_t g_label_fit[MAX_LABELS];
static int g_n_label_fit = -1;   /* −1: not fitted yet */

static void fit_every_label(void)
{
    static tm_motion_ref_t all[2 * MAX_CLIPS];
    static uint8_t misread[TM_ANIMATE_MISREAD_MAX];
    static tm_moving_blend_fit_t fit;
    int n = 0;
    for (int i = 0; i < g_n_clips; i++) {
        tm_motion_ref_from_clip2d(&g_clips[i].clip, &all[n++]);
        tm_motion_ref_from_clip2d(&g_clips[i].mirror, &all[n++]);
    }
    tm_moving_hint_measure_clips(all, n);
    tm_moving_hint_mark_misread(all, n, misread, (long)sizeof misread);
    tm_moving_blend_fit(&fit, all, n);
    float pool[TM_MOVING_HINT_BLEND_K][2];
    tm_moving_blend_pool(&fit, pool);
    g_n_label_fit = 0;
    for (int i = 0; i < n && g_n_label_fit < MAX_LABELS; i++) {
        int seen = 0;
        for (int l = 0; l < g_n_label_fit && !seen; l++) seen = !strcmp(g_label_fit[l].label, all[i].label);
        /* a clip fitted by its label's own samples, not lent the pool:
         * lent clips carry the pool exactly, fitted ones their label's */
        if (seen || all[i].blend_n == 0 || !memcmp(all[i].blend, pool, sizeof pool)) continue;
        label_fit_t *f = &g_label_fit[g_n_label_fit++];
        f->label = all[i].label;
        memcpy(f->coef, all[i].blend, sizeof f->coef);
    }
}

static double pct(double sum, long n) { return n ? 100.0 * sum / (double)n : NAN; }
/* ---- oracles (diagnostic, --oracle) ----------------------------------------
 * On clean sketches with the previous frame (prev), what each part of the
 * default next pose could give at best, chosen in hindsight per sample
 * against the truth (the lowest error @1 and @4 separately), beside causal
 * variants that use only what the station has:
 *   track 0 alone / a single track on average: one near match followed
 *     (not averaged), the best one, the mean over the near list;
 *   best single track: the near match whose own prediction is best;
 *   best tempo: the cursor at the best of rates 0.5, 0.6, … 2.0;
 *   true view forced: the match over the sketch's true yaw only;
 *   track best at seen step: the single track whose step into its frame
 *     explains the figure's seen step best (R², causal);
 *   mean of tracks, own / common rate: the weighted mean of the tracks
 *     each followed alone at its own fitted tempo or at the cursor's;
 *   w x cos again / w x share at rate: those weights times the cosine of
 *     each track's step with the seen one, or times the share of the seen
 *     step the track's step explains at the cursor's rate (causal);
 *   tempo not shrunk by R²: the cursor's rate before its shrink to 1.
 * Slow (a dozen predictions per sample): use with --only. */
static int g_oracle;
/* The true view forced: a copy of the training set whose other views'
 * joints are NaN (no candidate there can win; the bones' reference
 * lengths, the loops and the misread marks are those of the real views). */
static tm_motion_ref_t g_refs_view[N_SKETCH_VIEWS][2 * MAX_CLIPS];
static float *g_view_joints[N_SKETCH_VIEWS][2 * MAX_CLIPS];

static void oracle_view_sets(const tm_motion_ref_t *refs, int n)
{
    for (int vi = 0; vi < N_SKETCH_VIEWS; vi++)
        for (int i = 0; i < n; i++) {
            const tm_motion_ref_t *c = &refs[i];
            long per = (long)c->n_views * NJ * 2, total = (long)c->n_frames * per;
            free(g_view_joints[vi][i]);
            float *q = malloc(sizeof *q * (size_t)total);
            if (!q) { fprintf(stderr, "eval_moving_hint: out of memory\n"); exit(1); }
            memcpy(q, c->joints, sizeof *q * (size_t)total);
            for (int v = 0; v < c->n_views; v++) {
                if (c->yaw_deg && fabsf(c->yaw_deg[v] - sketch_yaws[vi]) < 0.5f) continue;
                for (int f = 0; f < c->n_frames; f++)
                    for (int j = 0; j < NJ * 2; j++) q[f * per + (long)v * NJ * 2 + j] = NAN;
            }
            g_view_joints[vi][i] = q;
            g_refs_view[vi][i] = *c;
            g_refs_view[vi][i].joints = q;
        }
}
enum {
    O_BASE, O_TRACK0, O_BEST_TRACK, O_BEST_TEMPO, O_TRUE_VIEW, O_SEEN_TRACK,
    O_PT_OWN, O_PT_COMMON, O_PT_COS2, O_PT_SHARE, O_MEAN_TRACK, O_RATE_RAW, N_ORACLE
};
static const char *const oracle_name[N_ORACLE] = {
    "default (kNN)",           "track 0 alone",           "best single track",
    "best tempo",              "true view forced",        "track best at seen step",
    "mean of tracks, own rate", "mean of tracks, common rate", "mean, w x cos (again)",
    "mean, w x share at rate", "a single track, on average", "tempo not shrunk by R2" };
static double g_or[N_ORACLE][N_SKETCH_VIEWS][2];
static long g_or_n[N_SKETCH_VIEWS];
static double g_or_clip[N_ORACLE];
static long g_or_clip_n;
static long g_or_tracks, g_or_near, g_or_cap;   /* tracks followed, near matches, lists full */

static int predict_cur(const tm_motion_set_t *set, const tm_moving_match_t *m, const tm_sketch_skeleton_t *sk,
                       float rate, tm_sketch_skeleton_t *out)
{
    tm_moving_hint_cursor_t cur;
    if (tm_moving_hint_cursor_start(set, m, sk, &cur) != 0) return -1;
    if (rate > 0) { cur.rate = rate; }
    for (int k = 0; k < HORIZON; k++)
        if (tm_moving_hint_cursor_step(set, &cur, 0, &out[k]) < 0) return -1;
    return 0;
}

/* m2 reduced to one of its near matches (no kNN averaging). */
static tm_moving_match_t single_match(const tm_motion_set_t *set, const tm_moving_match_t *m2, int clip, int frame,
                                      int view)
{
    tm_moving_match_t m = *m2;
    const tm_motion_ref_t *c = &set->clips[clip];
    m.clip = clip;
    m.frame = frame;
    m.view = view;
    m.mirrored = c->mirrored;
    m.yaw_deg = c->yaw_deg ? c->yaw_deg[view] : 0;
    m.view_class = tm_moving_hint_view_class(m.yaw_deg);
    m.n_near = 1;
    m.near[0].clip = clip;
    m.near[0].frame = frame;
    m.near[0].view = view;
    return m;
}

static void oracle_sample(const tm_motion_set_t *set, const char *label, const tm_sketch_skeleton_t *sk,
                          const tm_sketch_skeleton_t *pk, const tm_moving_match_t *m2,
                          float truth[2][NJ][2], int vi)
{
    double best[N_ORACLE][2];
    tm_sketch_skeleton_t pr[HORIZON];
    for (int o = 0; o < N_ORACLE; o++) best[o][0] = best[o][1] = 1e9;
#define OR_EVAL(o) do { double e1_ = pose_error(pr[0].joints, truth[0], SKETCH_HEIGHT), \
                     e4_ = pose_error(pr[HORIZON - 1].joints, truth[1], SKETCH_HEIGHT); \
                     if (e1_ < best[o][0]) best[o][0] = e1_; \
                     if (e4_ < best[o][1]) best[o][1] = e4_; } while (0)
    if (predict_cur(set, m2, sk, 0, pr) == 0) OR_EVAL(O_BASE);
    /* single tracks */
    double seen_best = -1e9; int seen_k = 0, n_single = 0;
    double single_sum[2] = { 0, 0 };
    for (int k = 0; k < m2->n_near; k++) {
        const tm_moving_near_t *nr = &m2->near[k];
        const tm_motion_ref_t *c = &set->clips[nr->clip];
        tm_moving_match_t m = single_match(set, m2, nr->clip, nr->frame, nr->view);
        if (predict_cur(set, &m, sk, 0, pr) != 0) continue;
        if (k == 0) OR_EVAL(O_TRACK0);
        single_sum[0] += pose_error(pr[0].joints, truth[0], SKETCH_HEIGHT);
        single_sum[1] += pose_error(pr[HORIZON - 1].joints, truth[1], SKETCH_HEIGHT);
        n_single++;
        OR_EVAL(O_BEST_TRACK);
        /* causal: the track whose step into its frame explains the seen
         * step best (R² of the least-squares fit seen ≈ r × its step) */
        if (c->n_frames >= 2) {
            int a = nr->frame > 0 ? nr->frame - 1 : 0, b = nr->frame > 0 ? nr->frame : 1;
            const float *qa = tm_motion_ref_joints(c, a, nr->view), *qb = tm_motion_ref_joints(c, b, nr->view);
            double om = 0, mm = 0, oo = 0;
            float hr = m2->height_ratio > 0 ? m2->height_ratio : 1;
            for (int j = 1; j < NJ; j++) for (int d = 0; d < 2; d++) {
                double mv = ((qb[2*j+d]-qb[d]) - (qa[2*j+d]-qa[d])) * hr, ov = m2->motion[j][d];
                om += ov * mv; mm += mv * mv; oo += ov * ov; }
            double sc = mm > 0 && oo > 0 ? om * om / (mm * oo) : 0;
            if (sc > seen_best) { seen_best = sc; seen_k = k; }
        }
    }
    if (n_single) {
        const tm_moving_near_t *nr = &m2->near[seen_k];
        tm_moving_match_t m = single_match(set, m2, nr->clip, nr->frame, nr->view);
        if (predict_cur(set, &m, sk, 0, pr) == 0) OR_EVAL(O_SEEN_TRACK);
    }
    {
        tm_moving_hint_cursor_t full;
        if (tm_moving_hint_cursor_start(set, m2, sk, &full) == 0) {
            float hs = tm_sketch_skeleton_height(sk);
            g_or_tracks += full.n_tracks;
            g_or_near += m2->n_near;
            g_or_cap += m2->n_near == TM_MOVING_HINT_NEAR_MAX;
            for (int mode = 0; mode < 4; mode++) {
                float acc[HORIZON][NJ][2] = { { { 0 } } };
                double wsum[HORIZON] = { 0 };
                for (int n = 0; n < full.n_tracks; n++) {
                    const tm_moving_hint_track_t *tr = &full.track[n];
                    const tm_motion_ref_t *c = &set->clips[tr->clip];
                    tm_moving_match_t m = single_match(set, m2, tr->clip, tr->t0, tr->view);
                    if (predict_cur(set, &m, sk, mode == 0 ? 0 : full.rate, pr) != 0) continue;
                    float wx = 1.0f;
                    if (mode >= 2 && c->n_frames >= 2) {
                        int a = tr->t0 > 0 ? tr->t0 - 1 : 0, b = tr->t0 > 0 ? tr->t0 : 1;
                        const float *qa = tm_motion_ref_joints(c, a, tr->view), *qb = tm_motion_ref_joints(c, b, tr->view);
                        float h = tm_moving_clip_height(c);
                        double om = 0, mm = 0, oo = 0, rr = 0;
                        for (int j = 1; j < NJ; j++) for (int d = 0; d < 2; d++) {
                            double mv = ((qb[2*j+d]-qb[d]) - (qa[2*j+d]-qa[d])) / h, ov = m2->motion[j][d] / hs;
                            om += ov * mv; mm += mv * mv; oo += ov * ov;
                            rr += (ov - full.rate * mv) * (ov - full.rate * mv); }
                        if (mode == 2) wx = mm > 0 && oo > 0 && om > 0 ? (float)(om / sqrt(mm * oo)) : 0;
                        else wx = oo > 0 ? (float)(1.0 - rr / oo) : 0;
                        if (wx < 0) wx = 0;
                        if (n == 0 && wx < 0.05f) wx = 0.05f;
                    }
                    for (int k = 0; k < HORIZON; k++) {
                        float fade = 1.0f - (float)(k + 1) / 24.0f;
                        float w = (n == 0 ? full.weight[0] : full.weight[n] * fade) * wx;
                        if (!(w > 0)) continue;
                        wsum[k] += w;
                        for (int j = 0; j < NJ; j++) for (int d = 0; d < 2; d++)
                            acc[k][j][d] += w * (pr[k].joints[j][d] - pr[k].joints[0][d]);
                    }
                }
                int okk = 1;
                for (int k = 0; k < HORIZON; k++) {
                    if (!(wsum[k] > 0)) { okk = 0; break; }
                    for (int j = 0; j < NJ; j++) for (int d = 0; d < 2; d++) pr[k].joints[j][d] = acc[k][j][d] / (float)wsum[k];
                }
                if (okk) OR_EVAL(O_PT_OWN + mode);
            }
        }
    }
    {
        tm_moving_hint_cursor_t full;
        if (tm_moving_hint_cursor_start(set, m2, sk, &full) == 0 && full.seen_fit > 0.05f) {
            float r = 1.0f + (full.rate - 1.0f) / full.seen_fit;
            r = r < 0.5f ? 0.5f : r > 2.0f ? 2.0f : r;
            if (predict_cur(set, m2, sk, r, pr) == 0) OR_EVAL(O_RATE_RAW);
        } else if (predict_cur(set, m2, sk, 0, pr) == 0) OR_EVAL(O_RATE_RAW);
    }
    for (float r = 0.5f; r <= 2.001f; r += 0.1f)
        if (predict_cur(set, m2, sk, r, pr) == 0) OR_EVAL(O_BEST_TEMPO);
    tm_moving_match_t mv;
    tm_motion_set_t vset = { g_refs_view[vi], set->n_clips };
    if (tm_moving_hint_match2(&vset, label, sk, pk, &mv) == TM_MOVING_HINT_OK &&
        predict_cur(&vset, &mv, sk, 0, pr) == 0)
        OR_EVAL(O_TRUE_VIEW);
#undef OR_EVAL
    if (n_single) { best[O_MEAN_TRACK][0] = single_sum[0] / n_single; best[O_MEAN_TRACK][1] = single_sum[1] / n_single; }
    else best[O_MEAN_TRACK][0] = best[O_MEAN_TRACK][1] = 0;
    for (int o = 0; o < N_ORACLE; o++) {
        g_or[o][vi][0] += best[o][0];
        g_or[o][vi][1] += best[o][1];
        g_or_clip[o] += best[o][1];
    }
    g_or_n[vi]++;
    g_or_clip_n++;
}

static void oracle_print(void)
{
    static const char *const vname[N_SKETCH_VIEWS] = { "side", "3/4", "front" };
    long n_all = g_or_n[0] + g_or_n[1] + g_or_n[2];
    printf("\nOracles (clean, prev; %% of height); near matches %.2f a sketch (list full in %.0f%%), "
           "tracks followed %.2f:\n", n_all ? (double)g_or_near / n_all : 0.0,
           n_all ? 100.0 * g_or_cap / n_all : 0.0, n_all ? (double)g_or_tracks / n_all : 0.0);
    for (int o = 0; o < N_ORACLE; o++) {
        double s1 = 0, s4 = 0; long n = 0;
        printf("  %-24s", oracle_name[o]);
        for (int v = 0; v < N_SKETCH_VIEWS; v++) {
            s1 += g_or[o][v][0]; s4 += g_or[o][v][1]; n += g_or_n[v];
            printf(" %s @1 %5.2f @4 %5.2f |", vname[v], pct(g_or[o][v][0], g_or_n[v]), pct(g_or[o][v][1], g_or_n[v]));
        }
        printf(" all @1 %5.2f @4 %5.2f\n", pct(s1, n), pct(s4, n));
    }
}

static int view_index(const tm_clip2d_t *c, float yaw)
{
    for (int v = 0; v < c->n_views; v++)
        if (fabsf(c->yaw_deg[v] - yaw) < 0.5f) return v;
    return -1;
}

static void evaluate_clip(int h, int step, long *queries, double *match_s)
{
    eval_clip_t *hc = &g_clips[h];
    const tm_clip2d_t *c = &hc->clip;
    label_stats_t *st = stats_for(hc->label);
    if (!st) return;
    st->clips++;

    /* Database: every clip of another source, with its mirror, measured
     * and its misread frames marked once as the station does at start-up
     * (tm_animate_init).  Only the
     * held-out label's clips: the match, the loops and the continuations
     * look at no other label, so the figures are those of the whole set. */
    int n = 0;
    for (int i = 0; i < g_n_clips; i++) {
        if (strcmp(g_clips[i].group, hc->group) == 0 || strcmp(g_clips[i].label, hc->label) != 0) continue;
        tm_motion_ref_from_clip2d(&g_clips[i].clip, &g_refs[n++]);
        tm_motion_ref_from_clip2d(&g_clips[i].mirror, &g_refs[n++]);
    }
    tm_moving_hint_measure_clips(g_refs, n);
    static uint8_t misread[TM_ANIMATE_MISREAD_MAX];
    tm_moving_hint_mark_misread(g_refs, n, misread, (long)sizeof misread);
    /* the blend of predictors, fitted on the training clips alone (each
     * of their sketches matched against the other training sources), as
     * the station fits it on its database at start-up */
    static tm_moving_blend_fit_t fit;
    if (!g_no_blend) {
        tm_moving_blend_fit(&fit, g_refs, n);
        /* left unfitted (one source left): the other labels' pool */
        int unfitted = 0;
        for (int i = 0; i < n; i++) unfitted |= g_refs[i].blend_n == 0;
        if (unfitted) {
            if (g_n_label_fit < 0) fit_every_label();
            float pool[TM_MOVING_HINT_BLEND_K][2] = { { 0 } };
            int pn = 0;
            for (int l = 0; l < g_n_label_fit; l++) {
                if (!strcmp(g_label_fit[l].label, hc->label)) continue;
                for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
                    for (int d = 0; d < 2; d++) pool[k][d] += g_label_fit[l].coef[k][d];
                pn++;
            }
            if (pn >= 2) {
                for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
                    for (int d = 0; d < 2; d++) pool[k][d] /= (float)pn;
                tm_moving_blend_lend(g_refs, n, (const float (*)[2])pool);
                printf("  %s: one source left, not fitted; the pool of %d labels lent:", hc->file, pn);
                for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++) printf(" (%.2f, %.2f)", pool[k][0], pool[k][1]);
                printf("\n");
            }
        }
    }
    tm_motion_set_t set = { g_refs, n };
    if (g_oracle) oracle_view_sets(g_refs, n);

    float scale = SKETCH_HEIGHT / c->height;            /* units per metre */
    float sigma = JITTER_FRAC * SKETCH_HEIGHT / sqrtf(2.0f);
    int any = 0;
    long hits[2 * MAX_CLIPS] = { 0 }, clip_n = 0;
    double clip_err[N_H] = { 0 }, clip_cost = 0.0;
    for (int vi = 0; vi < N_SKETCH_VIEWS; vi++) {
        /* A planar clip has one view, as recorded: use it once. */
        int v = c->planar ? (vi == 0 ? 0 : -1) : view_index(c, sketch_yaws[vi]);
        if (v < 0) continue;
        for (int t = 1; t + HORIZON < c->n_frames; t += step) {
            /* Truth in sketch units, root-centred (the offset cancels). */
            float truth[N_H][NJ][2];
            to_sketch(tm_clip2d_joints(c, t + 1, v), scale, 0, 0, 0, truth[H1]);
            to_sketch(tm_clip2d_joints(c, t + HORIZON, v), scale, 0, 0, 0, truth[H4]);
            int ahead[N_H] = { 1, HORIZON };
            for (int cond = 0; cond < N_COND; cond++) {
                float sg = cond == C_JITTER ? sigma : 0.0f;
                tm_sketch_skeleton_t sk;
                float prev[NJ][2];
                /* Anywhere on the page: the matcher must not care. */
                float ox = 400.0f + 37.0f * (float)(t % 5), oy = 520.0f - 11.0f * (float)vi;
                to_sketch(tm_clip2d_joints(c, t, v), scale, ox, oy, sg, sk.joints);
                to_sketch(tm_clip2d_joints(c, t - 1, v), scale, ox, oy, sg, prev);
                for (int j = 0; j < NJ; j++) sk.placed[j] = 1;

                tm_moving_match_t m;
                struct timespec a, b;
                clock_gettime(CLOCK_MONOTONIC, &a);
                tm_moving_hint_status_t ms = tm_moving_hint_match(&set, hc->label, &sk, &m);
                clock_gettime(CLOCK_MONOTONIC, &b);
                *match_s += (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
                (*queries)++;
                if (ms == TM_MOVING_HINT_ERR_NO_MOTION) {
                    st->no_motion++;
                    continue;
                }
                if (ms != TM_MOVING_HINT_OK) {
                    printf("  %s frame %d view %d: %s\n", hc->file, t, v,
                           tm_moving_hint_status_text(ms));
                    continue;
                }
                tm_sketch_skeleton_t pred[HORIZON], pred2[HORIZON];
                tm_moving_hint_options_t opt = { 0, TM_MOVING_HINT_END_STOP, g_method };
                if (tm_moving_hint_predict(&set, &m, &sk, &opt, HORIZON, pred) != HORIZON)
                    continue;
                /* The same with the previous frame's skeleton: what the
                 * velocity baseline is given too. */
                tm_sketch_skeleton_t pk;
                memcpy(pk.joints, prev, sizeof pk.joints);
                for (int j = 0; j < NJ; j++) pk.placed[j] = 1;
                tm_moving_match_t m2;
                clock_gettime(CLOCK_MONOTONIC, &a);
                ms = tm_moving_hint_match2(&set, hc->label, &sk, &pk, &m2);
                clock_gettime(CLOCK_MONOTONIC, &b);
                *match_s += (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
                (*queries)++;
                if (ms != TM_MOVING_HINT_OK || tm_moving_hint_predict(&set, &m2, &sk, &opt, HORIZON, pred2) != HORIZON)
                    continue;
                any = 1;
                if (g_oracle && cond == C_CLEAN) oracle_sample(&set, hc->label, &sk, &pk, &m2, truth, vi);
                if (cond == C_CLEAN) {
                    hits[m.clip]++;
                    clip_cost += m.cost_rel;
                    clip_n++;
                    st->samples++;
                    st->samples_view[vi]++;
                }
                const tm_motion_ref_t *mc = &set.clips[m.clip];
                if (m.frame + HORIZON > mc->n_frames - 1) st->end_stop[cond]++;
                st->match_cost_rel[cond] += m.cost_rel;
                /* The view is right when class and screen facing agree. */
                int right = tm_moving_hint_view_class(m.yaw_deg) == tm_moving_hint_view_class(c->yaw_deg[v]) &&
                            facing_of(m.yaw_deg) == facing_of(c->yaw_deg[v]);
                for (int hz = 0; hz < N_H; hz++) {
                    int k = ahead[hz];
                    float vel[NJ][2];
                    for (int j = 0; j < NJ; j++)
                        for (int d = 0; d < 2; d++)
                            vel[j][d] = sk.joints[j][d] +
                                        (float)k * (sk.joints[j][d] - prev[j][d]);
                    double e[N_METHODS];
                    e[M_METHOD] = pose_error(pred[k - 1].joints, truth[hz], SKETCH_HEIGHT);
                    e[M_PREV] = pose_error(pred2[k - 1].joints, truth[hz], SKETCH_HEIGHT);
                    e[M_STILL] = pose_error(sk.joints, truth[hz], SKETCH_HEIGHT);
                    e[M_VEL] = pose_error(vel, truth[hz], SKETCH_HEIGHT);
                    if (cond == C_CLEAN) clip_err[hz] += e[M_PREV];
                    for (int me = 0; me < N_METHODS; me++) {
                        st->err[cond][hz][me] += e[me];
                        st->err_view[vi][cond][hz][me] += e[me];
                    }
                    if (cond == C_CLEAN && !c->planar) {
                        if (right) st->err_right_view[hz] += e[M_METHOD];
                        else st->err_wrong_view[hz] += e[M_METHOD];
                    }
                }
                /* View confusion: only a 3D held-out clip has a true yaw, and
                 * only a 3D matched clip a meaningful one. */
                if (!c->planar) {
                    if (cond == C_CLEAN) {
                        if (right) st->n_right_view++;
                        else st->n_wrong_view++;
                    }
                    if (mc->n_views == 1) {
                        st->conf_planar[cond]++;
                    } else {
                        st->conf_n[cond]++;
                        st->conf_mirrored_clip[cond] += m.mirrored;
                        float ty = c->yaw_deg[v];
                        st->conf_same_class[cond] += tm_moving_hint_view_class(m.yaw_deg) == tm_moving_hint_view_class(ty);
                        st->conf_same_yaw[cond] += fabsf(fmodf(m.yaw_deg - ty + 360.0f, 360.0f)) < 0.5f;
                        if (facing_of(ty) != 0) {
                            st->conf_facing_n[cond]++;
                            st->conf_facing_ok[cond] += facing_of(m.yaw_deg) == facing_of(ty);
                        }
                        if (cond == C_CLEAN) {
                            int col = (int)lroundf(fmodf(m.yaw_deg + 360.0f, 360.0f) / 45.0f) % 8;
                            st->conf_matrix[vi][col]++;
                        }
                    }
                }
            }
        }
    }
    if (any) st->clips_evaluated++;
    if (g_oracle && g_or_clip_n) {
        printf("  oracles @4 (as listed at the end) %s:", hc->file);
        for (int o = 0; o < N_ORACLE; o++) printf(" %.2f", pct(g_or_clip[o], g_or_clip_n));
        printf("\n");
        memset(g_or_clip, 0, sizeof g_or_clip);
        g_or_clip_n = 0;
    }
    if (clip_n) {
        int best = 0;
        for (int i = 1; i < n; i++) if (hits[i] > hits[best]) best = i;
        printf("  %-44s %4ld sketches: clean method@1 %5.2f%% @4 %5.2f%%; "
               "cost_rel %.4f; most matched: %s (%ld%%)\n", hc->file, clip_n,
               100.0 * clip_err[0] / (double)clip_n, 100.0 * clip_err[1] / (double)clip_n,
               clip_cost / (double)clip_n, g_refs[best].name, 100 * hits[best] / clip_n);
    }
}

/* ---- report ----------------------------------------------------------------- */

static void print_tables(void)
{
    for (int cond = 0; cond < N_COND; cond++) {
        printf("\nMean joint error, %% of body height, %s sketches (in place; first = the method "
               "from the drawn pose alone, prev = with the previous frame's skeleton; "
               "* = beats both baselines)\n", cond_name[cond]);
        printf("%-13s %5s %7s | %8s %8s %8s %10s | %8s %8s %8s %10s | %s\n", "motion", "clips",
               "samples", "first@1", "prev@1", "still@1", "velocity@1", "first@4", "prev@4",
               "still@4", "velocity@4", cond == C_CLEAN ? "target (prev)" : "");
        for (size_t oi = 0; oi < sizeof label_order / sizeof label_order[0] + MAX_LABELS; oi++) {
            label_stats_t *s = NULL;
            if (oi < sizeof label_order / sizeof label_order[0]) {
                for (int i = 0; i < g_n_labels; i++)
                    if (strcmp(g_stats[i].label, label_order[oi]) == 0) s = &g_stats[i];
            } else {
                /* Labels outside label_order, if the data grows. */
                int i = (int)(oi - sizeof label_order / sizeof label_order[0]);
                if (i >= g_n_labels) break;
                int known = 0;
                for (size_t k = 0; k < sizeof label_order / sizeof label_order[0]; k++)
                    known |= strcmp(g_stats[i].label, label_order[k]) == 0;
                if (!known) s = &g_stats[i];
            }
            if (!s) continue;
            if (!s->samples) {
                printf("%-13s %5d %7d | n/a: one source only, none left to match "
                       "(%ld sketches unmatched)\n", s->label, s->clips, 0,
                       s->no_motion / N_COND);
                continue;
            }
            printf("%-13s %5d %7ld |", s->label, s->clips, s->samples);
            for (int hz = 0; hz < N_H; hz++) {
                double m = pct(s->err[cond][hz][M_METHOD], s->samples);
                double m2 = pct(s->err[cond][hz][M_PREV], s->samples);
                double a = pct(s->err[cond][hz][M_STILL], s->samples);
                double b = pct(s->err[cond][hz][M_VEL], s->samples);
                printf(" %7.2f%c %7.2f%c %8.2f %10.2f |", m, (m < a && m < b) ? '*' : ' ', m2,
                       (m2 < a && m2 < b) ? '*' : ' ', a, b);
            }
            if (cond == C_CLEAN)
                printf(" %s (%s)", row_verdict(s, cond), label_cyclic(s->label) ? "cyclic" : "one-shot");
            if (s->clips_evaluated < s->clips)
                printf("  (%d of %d clips evaluated)", s->clips_evaluated, s->clips);
            printf("\n");
        }
    }
}

static void print_by_view(void)
{
    static const char *const vname[N_SKETCH_VIEWS] = { "side", "3/4", "front" };
    printf("\nBy sketch view (clean / jittered), method with the previous frame vs still vs velocity, "
           "%% of height\n");
    printf("%-11s %-5s %6s | %-22s | %-22s | %-22s | %-22s\n", "motion", "view", "n",
           "clean @1 m/s/v", "clean @4 m/s/v", "jitter @1 m/s/v", "jitter @4 m/s/v");
    for (int i = 0; i < g_n_labels; i++) {
        label_stats_t *s = &g_stats[i];
        for (int vi = 0; vi < N_SKETCH_VIEWS; vi++) {
            long n = s->samples_view[vi];
            if (!n) continue;
            printf("%-11s %-5s %6ld |", s->label, vname[vi], n);
            for (int cond = 0; cond < N_COND; cond++)
                for (int hz = 0; hz < N_H; hz++)
                    printf(" %6.2f %6.2f %6.2f |", pct(s->err_view[vi][cond][hz][M_PREV], n),
                           pct(s->err_view[vi][cond][hz][M_STILL], n),
                           pct(s->err_view[vi][cond][hz][M_VEL], n));
            printf("\n");
        }
    }
}

static void print_confusion(void)
{
    printf("\nView found by the matcher vs the sketch's true view (3D held-out clips)\n");
    printf("%-11s %-8s %6s | %10s %9s %12s | %9s %9s\n", "motion", "sketches", "n",
           "same class", "same yaw", "facing right", "mirrored", "planar db");
    for (int i = 0; i < g_n_labels; i++) {
        label_stats_t *s = &g_stats[i];
        for (int cond = 0; cond < N_COND; cond++) {
            long n = s->conf_n[cond];
            if (!n && !s->conf_planar[cond]) continue;
            printf("%-11s %-8s %6ld | %9.1f%% %8.1f%% %11.1f%% | %8.1f%% %9ld\n",
                   s->label, cond_name[cond], n,
                   pct(s->conf_same_class[cond], n), pct(s->conf_same_yaw[cond], n),
                   pct(s->conf_facing_ok[cond], s->conf_facing_n[cond]),
                   pct(s->conf_mirrored_clip[cond], n), s->conf_planar[cond]);
        }
    }
    printf("  same class: front / three-quarter / side / back-three-quarter / back agree;\n"
           "  facing right: the figure faces the same screen side (side and 3/4 sketches);\n"
           "  mirrored: share of matches in a mirrored database clip;\n"
           "  planar db: matches in an authors' planar clip (no yaw to compare).\n");
    printf("\nClean sketches, true view x matched yaw (counts; 3D matches only)\n");
    static const char *const vname[N_SKETCH_VIEWS] = { "side 90", "3/4 45", "front 0" };
    for (int i = 0; i < g_n_labels; i++) {
        label_stats_t *s = &g_stats[i];
        if (!s->conf_n[C_CLEAN]) continue;
        printf("  %-10s        0    45    90   135   180   225   270   315\n", s->label);
        for (int vi = 0; vi < N_SKETCH_VIEWS; vi++) {
            printf("  %-10s", vname[vi]);
            for (int k = 0; k < 8; k++) printf(" %5ld", s->conf_matrix[vi][k]);
            printf("\n");
        }
    }
    printf("\nDiagnostics (clean): method error when the view was right vs wrong; "
           "matches whose frame + %d runs past the matched clip's end (pose held)\n",
           HORIZON);
    for (int i = 0; i < g_n_labels; i++) {
        label_stats_t *s = &g_stats[i];
        if (!s->samples) continue;
        printf("  %-10s right view %5ld: @1 %5.2f%% @4 %5.2f%% | wrong view %5ld: @1 %5.2f%% "
               "@4 %5.2f%% | end-held %5.1f%% | mean match cost_rel %.4f\n",
               s->label, s->n_right_view, pct(s->err_right_view[H1], s->n_right_view),
               pct(s->err_right_view[H4], s->n_right_view), s->n_wrong_view,
               pct(s->err_wrong_view[H1], s->n_wrong_view),
               pct(s->err_wrong_view[H4], s->n_wrong_view),
               pct(s->end_stop[C_CLEAN], s->samples),
               s->match_cost_rel[C_CLEAN] / (double)s->samples);
    }
}

int main(int argc, char **argv)
{
    const char *data = getenv("TRACEMOVE_SHARED_DATA");
    if (!data || !*data) data = "../shared/data";
    int step = 1;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--data") == 0 && i + 1 < argc) data = argv[++i];
        else if (strcmp(argv[i], "--step") == 0 && i + 1 < argc) step = atoi(argv[++i]);
        else if (strcmp(argv[i], "--paper") == 0) g_method = TM_MOVING_HINT_METHOD_PAPER;
        else if (strcmp(argv[i], "--no-blend") == 0) g_no_blend = 1;
        else if (strcmp(argv[i], "--oracle") == 0) g_oracle = 1;
        else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc) g_only = argv[++i];
        else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc)
            g_rng = strtoull(argv[++i], NULL, 0) | 1u;
        else {
            fprintf(stderr, "usage: %s [--data DIR] [--step K] [--seed N] [--paper] [--no-blend] [--oracle] [--only LABEL]\n", argv[0]);
            return 2;
        }
    }
    if (step < 1) step = 1;

    char mocap[600];
    snprintf(mocap, sizeof mocap, "%s/mocap", data);
    struct stat sb;
    if (stat(mocap, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        const char *req = getenv("TRACEMOVE_REQUIRE_SHARED");
        int required = req && strcmp(req, "1") == 0;
        printf("eval_moving_hint: %s not found (run from the project root, or set "
               "TRACEMOVE_SHARED_DATA); %s\n", mocap,
               required ? "TRACEMOVE_REQUIRE_SHARED=1: failing" : "skipping the evaluation");
        return required ? 1 : 0;
    }

    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    printf("Moving pose hint evaluation: leave one source out over mocap/index.tsv\n");
    printf("Clips (%g fps, %d views every %g deg, each with its mirror):\n",
           (double)TM_DEFAULT_FPS, TM_MOTION_DEFAULT_VIEWS, 360.0 / TM_MOTION_DEFAULT_VIEWS);
    if (load_index(data) != 0) return 1;
    if (g_n_clips == 0) {
        printf("eval_moving_hint: no clip in %s maps\n", mocap);
        return 1;
    }
    int n_groups = 0;
    for (int i = 0; i < g_n_clips; i++) {
        int first = 1;
        for (int k = 0; k < i; k++) first &= strcmp(g_clips[k].group, g_clips[i].group) != 0;
        n_groups += first;
    }
    printf("%d clips from %d sources; held-out source = every clip of one capture "
           "(the authors' walk.bvh, walk.3d, walk.3d_leftwalk are one).\n", g_n_clips, n_groups);
    printf("Sampling: every %d%s frame t of each held-out clip with t-1 and t+%d inside it; "
           "sketch views yaw 90 (side), 45 (3/4), 0 (front); planar clips: their one view.\n",
           step, step == 1 ? "st" : "th", HORIZON);
    printf("Sketch: body height %.0f units, moved on the page; jittered: each joint "
           "Gaussian, %.0f%% of height RMS (sigma %.2f units per axis), fixed seed.\n",
           SKETCH_HEIGHT, 100.0 * JITTER_FRAC, JITTER_FRAC * SKETCH_HEIGHT / sqrt(2.0));
    printf("Match: tm_moving_hint_match within the clip's own label over all views and "
           "mirrors of the other sources; predict: Algorithm 1, in place, end = stop.\n");
    printf("Baselines: still = the sketch; velocity = sketch + k (sketch_t - sketch_t-1), "
           "sketch_t-1 drawn (and jittered) from frame t-1.\n");

    long queries = 0;
    double match_s = 0.0;
    printf("\nPer held-out clip:\n");
    for (int h = 0; h < g_n_clips; h++)
        if (!g_only || !strcmp(g_clips[h].label, g_only)) evaluate_clip(h, step, &queries, &match_s);

    print_tables();
    print_by_view();
    print_confusion();
    if (g_oracle) oracle_print();
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("\n%ld matches, %.1f us each on average; whole run %.1f s\n", queries,
           queries ? 1e6 * match_s / (double)queries : 0.0,
           (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    for (int i = 0; i < g_n_clips; i++) {
        tm_clip2d_free(&g_clips[i].clip);
        tm_clip2d_free(&g_clips[i].mirror);
    }
    return 0;
}
