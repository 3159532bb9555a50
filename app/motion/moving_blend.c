/* moving_blend.c — the fitted blend of the moving hint's predictors (see
 * moving_hint.h, "the fitted blend"): per label and frame ahead, how much
 * of the captures' change of pose and of the figure's own step carried on
 * to add to the drawn pose, fitted on the label's own clips by leaving
 * one source out (each training sketch matched against the clips of the
 * other sources) and minimising the mean joint distance, the figure the
 * evaluation reports.  Start-up work, a training sample at a time
 * (tm_moving_blend_fit_step: a match and TM_MOVING_HINT_BLEND_K frames).
 * Limits: TM_MOVING_HINT_BLEND_SAMPLES sketches per label, spread evenly
 * over its unmirrored clips' frames and cycling through their views;
 * clips whose names lack a source (no space) are each a source of their
 * own.  A label of one source is not fitted: once every label is, it
 * borrows the mean of the fitted labels' coefficients (the pool; when two
 * or more are fitted).  No allocation; libm only. */
#include "moving_hint.h"
#include "moving_clips.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

/* Iterations of the reweighting, and the smallest residual it weighs by
 * (× the sketch height: below it a residual counts as this size). */
#define BLEND_IRLS_ITERS 8
#define BLEND_IRLS_FLOOR 0.002f
/* Sketch height of a training sample, document units. */
#define BLEND_SKETCH_H 300.0f

static int same_label(const tm_motion_ref_t *a, const tm_motion_ref_t *b)
{
    return a->label && b->label && !strcmp(a->label, b->label);
}

/* The source of a clip: its name up to the first space (db-builder names
 * a clip "FILE LABEL TIMES", FILE without its extension, so the segments
 * and the mirror of one capture share it). */
static int same_source(const tm_motion_ref_t *a, const tm_motion_ref_t *b)
{
    if (!a->name || !b->name) return a == b;
    size_t la = strcspn(a->name, " "), lb = strcspn(b->name, " ");
    return la == lb && !strncmp(a->name, b->name, la);
}

/* The fold of clip ci's source: the rank of its first clip among the
 * first clips of the label's sources, modulo TM_MOVING_HINT_BLEND_FOLDS. */
static int source_fold(const tm_moving_blend_fit_t *fit, int ci)
{
    const tm_motion_ref_t *c = &fit->clips[ci];
    int rank = 0;
    for (int i = 0; i < fit->n_clips; i++) {
        const tm_motion_ref_t *o = &fit->clips[i];
        if (!same_label(o, c)) continue;
        if (same_source(o, c)) break;
        int first = 1;
        for (int k = 0; k < i && first; k++) first = !(same_label(&fit->clips[k], c) && same_source(&fit->clips[k], o));
        rank += first;
    }
    return rank % TM_MOVING_HINT_BLEND_FOLDS;
}

/* Frames t of a clip a sample can take: t − 1 before it, BLEND_K after. */
static int sample_frames(const tm_motion_ref_t *c)
{
    int n = c->n_frames - 1 - TM_MOVING_HINT_BLEND_K;
    return c->mirrored || !c->joints || n < 1 ? 0 : n;
}

/* IRLS over rows [0, n) of (dm, dv, y), leaving out the rows of samples
 * (rows_per rows each) whose fold is skip (fold NULL: none); use_b 0
 * fits a alone (b = 0). */
static void solve_rows(const float (*dm)[2], const float (*dv)[2], const float (*y)[2], int n, int rows_per,
                       const int *fold, int skip, int use_b, float *a, float *b)
{
    double ca = 1.0, cb = 0.0;
    for (int it = 0; it < BLEND_IRLS_ITERS; it++) {
        double mm = 0, mv = 0, vv = 0, my = 0, vy = 0;
        for (int i = 0; i < n; i++) {
            if (fold && fold[i / rows_per] == skip) continue;
            double w = 1.0;
            if (it > 0) {
                double rx = y[i][0] - ca * dm[i][0] - cb * dv[i][0], ry = y[i][1] - ca * dm[i][1] - cb * dv[i][1];
                double r = sqrt(rx * rx + ry * ry);
                w = 1.0 / (r > BLEND_IRLS_FLOOR ? r : BLEND_IRLS_FLOOR);
            }
            mm += w * (dm[i][0] * dm[i][0] + dm[i][1] * dm[i][1]);
            my += w * (dm[i][0] * y[i][0] + dm[i][1] * y[i][1]);
            if (!use_b) continue;
            mv += w * (dm[i][0] * dv[i][0] + dm[i][1] * dv[i][1]);
            vv += w * (dv[i][0] * dv[i][0] + dv[i][1] * dv[i][1]);
            vy += w * (dv[i][0] * y[i][0] + dv[i][1] * y[i][1]);
        }
        /* a whisper of ridge keeps a predictor that never moves solvable */
        double rid = 1e-6 * (mm + vv) + 1e-12;
        mm += rid;
        vv += rid;
        double na, nb;
        if (use_b) {
            double det = mm * vv - mv * mv;
            if (!(det > 1e-18)) break;
            na = (my * vv - vy * mv) / det;
            nb = (mm * vy - mv * my) / det;
            if (na < 0) {
                /* the captures' motion never counts backwards: the seen step alone */
                na = 0;
                nb = vy / vv;
            }
            if (nb < 0) {
                /* nor the seen step: the captures alone */
                na = my / mm;
                nb = 0;
                if (na < 0) na = 0;
            }
        } else {
            na = my / mm;
            nb = 0;
            if (na < 0) na = 0;
        }
        if (!isfinite(na) || !isfinite(nb)) break;
        ca = na;
        cb = nb;
    }
    *a = (float)ca;
    *b = (float)cb;
}

void tm_moving_blend_solve(const float (*dm)[2], const float (*dv)[2], const float (*y)[2], int n,
                           float *a, float *b)
{
    solve_rows(dm, dv, y, n, 1, NULL, -1, 1, a, b);
}

/* Sum of the distances left over rows of fold f (all rows: f < 0). */
static double rows_error(const float (*dm)[2], const float (*dv)[2], const float (*y)[2], int n, int rows_per,
                         const int *fold, int f, float a, float b)
{
    double e = 0;
    for (int i = 0; i < n; i++) {
        if (f >= 0 && fold[i / rows_per] != f) continue;
        e += hypot(y[i][0] - a * dm[i][0] - b * dv[i][0], y[i][1] - a * dm[i][1] - b * dv[i][1]);
    }
    return e;
}

/* The next label to fit from clip index i on: the first clip of a label
 * not seen before i.  Returns the index or n. */
static int next_label(const tm_moving_blend_fit_t *fit, int i)
{
    for (; i < fit->n_clips; i++) {
        int seen = 0;
        for (int k = 0; k < i && !seen; k++) seen = same_label(&fit->clips[k], &fit->clips[i]);
        if (!seen) return i;
    }
    return fit->n_clips;
}

void tm_moving_blend_fit_begin(tm_moving_blend_fit_t *fit, tm_motion_ref_t *clips, int n)
{
    fit->clips = clips;
    fit->n_clips = clips && n > 0 ? (n < TM_MOVING_HINT_MAX_CLIPS ? n : TM_MOVING_HINT_MAX_CLIPS) : 0;
    for (int i = 0; i < fit->n_clips; i++) clips[i].blend_n = 0;
    fit->label = next_label(fit, 0);
    fit->next = fit->n_samples = 0;
    memset(fit->pool_sum, 0, sizeof fit->pool_sum);
    fit->pool_n = 0;
}

/* Sample number s of the label starting at clip l: its clip, frame and
 * view, spread evenly over the frames the label's clips can give.
 * 0 when there is none. */
static int sample_at(const tm_moving_blend_fit_t *fit, int l, int s, int *ci, int *t, int *v)
{
    long total = 0;
    for (int i = l; i < fit->n_clips; i++)
        if (same_label(&fit->clips[i], &fit->clips[l])) total += sample_frames(&fit->clips[i]);
    if (total < 1) return 0;
    long at = (long)(((double)s + 0.5) * (double)total / TM_MOVING_HINT_BLEND_SAMPLES);
    for (int i = l; i < fit->n_clips; i++) {
        const tm_motion_ref_t *c = &fit->clips[i];
        if (!same_label(c, &fit->clips[l])) continue;
        long nf = sample_frames(c);
        if (at < nf) {
            *ci = i;
            *t = 1 + (int)at;
            *v = c->n_views > 0 ? s % c->n_views : 0;
            return 1;
        }
        at -= nf;
    }
    return 0;
}

static void to_sketch(const float *q, float scale, tm_sketch_skeleton_t *sk)
{
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        sk->joints[j][0] = q[2 * j] * scale;
        sk->joints[j][1] = q[2 * j + 1] * scale;
        sk->placed[j] = 1;
    }
}

/* One training sample: the sketch of frame t (with t − 1) of clip ci in
 * view v, matched against the label's clips of the other sources, and
 * the captures' next frames with the seen step and the truth, in heights.
 * 0 when it gives nothing (no other source, no match). */
static int take_sample(tm_moving_blend_fit_t *fit, int ci, int t, int v, int row)
{
    const tm_motion_ref_t *c = &fit->clips[ci];
    int n = 0, loops = 0;
    for (int i = 0; i < fit->n_clips; i++) {
        const tm_motion_ref_t *o = &fit->clips[i];
        if (!same_label(o, c) || same_source(o, c)) continue;
        fit->sub[n] = *o;
        fit->sub[n].blend_n = 0;
        loops |= o->measured && o->loop >= 0;
        n++;
    }
    if (n == 0) return 0;
    /* whether the label loops, among the clips left */
    for (int i = 0; i < n; i++)
        if (fit->sub[i].measured) fit->sub[i].label_loops = loops;
    tm_motion_set_t set = { fit->sub, n };
    float h = tm_moving_clip_height(c);
    if (!(h > 0)) return 0;
    float scale = BLEND_SKETCH_H / h;
    tm_sketch_skeleton_t sk, pk, pred;
    to_sketch(tm_motion_ref_joints(c, t, v), scale, &sk);
    to_sketch(tm_motion_ref_joints(c, t - 1, v), scale, &pk);
    tm_moving_match_t m;
    if (tm_moving_hint_match2(&set, c->label, &sk, &pk, &m) != TM_MOVING_HINT_OK) return 0;
    tm_moving_hint_cursor_t cur;
    if (tm_moving_hint_cursor_start(&set, &m, &sk, &cur) != 0) return 0;
    float g = cur.seen_fit * cur.seen_fit * cur.seen_fit;
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++) {
        if (tm_moving_hint_cursor_step(&set, &cur, 0, &pred) < 0) return 0;
        const float *q = tm_motion_ref_joints(c, t + 1 + k, v);
        for (int j = 1; j < TM_JOINT_COUNT; j++)
            for (int d = 0; d < 2; d++) {
                float s = sk.joints[j][d] - sk.joints[0][d];
                fit->dm[k][row + j - 1][d] = (pred.joints[j][d] - pred.joints[0][d] - s) / BLEND_SKETCH_H;
                fit->dv[k][row + j - 1][d] = (float)(k + 1) * g * cur.seen[j][d] / BLEND_SKETCH_H;
                fit->y[k][row + j - 1][d] = ((q[2 * j + d] - q[d]) * scale - s) / BLEND_SKETCH_H;
            }
    }
    return 1;
}

/* Pieces of a label's solve per frame ahead: a fit of each model with
 * a coefficient (a alone; a and b) per fold left out, then the choice. */
#define SOLVE_PIECES (2 * TM_MOVING_HINT_BLEND_FOLDS + 1)

/* Piece r of frame k + 1's solve (fit->coef[k]): the model of the three
 * (captures as they are; a alone; a and b) with the least error on each
 * fold's samples when fitted on the others', then fitted on all samples. */
static void solve_piece(tm_moving_blend_fit_t *fit, int k, int r)
{
    const int rp = TM_JOINT_COUNT - 1, nr = fit->n_samples * rp;
    const float (*dm)[2] = (const float (*)[2])fit->dm[k], (*dv)[2] = (const float (*)[2])fit->dv[k];
    const float (*y)[2] = (const float (*)[2])fit->y[k];
    double *cv = fit->cv[k];
    int folds = 0;
    for (int s = 0; s < fit->n_samples; s++)
        if (fit->fold[s] + 1 > folds) folds = fit->fold[s] + 1;
    if (r == 0) {
        cv[0] = rows_error(dm, dv, y, nr, rp, fit->fold, -1, 1.0f, 0.0f);
        cv[1] = cv[2] = 0;
    }
    if (r < 2 * TM_MOVING_HINT_BLEND_FOLDS) {
        int use_b = r / TM_MOVING_HINT_BLEND_FOLDS, f = r % TM_MOVING_HINT_BLEND_FOLDS;
        if (folds < 2 || f >= folds) return;
        float a, b;
        solve_rows(dm, dv, y, nr, rp, fit->fold, f, use_b, &a, &b);
        cv[1 + use_b] += rows_error(dm, dv, y, nr, rp, fit->fold, f, a, b);
        return;
    }
    int model = 0;
    if (folds >= 2) {
        /* a model with more coefficients must do better, not as well */
        if (cv[1] < cv[0]) model = 1;
        if (cv[2] < cv[model]) model = 2;
    }
    fit->coef[k][0] = 1.0f;
    fit->coef[k][1] = 0.0f;
    if (model) solve_rows(dm, dv, y, nr, rp, NULL, -1, model == 2, &fit->coef[k][0], &fit->coef[k][1]);
}

/* The label's coefficients onto every clip of it, and into the pool. */
static void set_label(tm_moving_blend_fit_t *fit)
{
    const tm_motion_ref_t *l = &fit->clips[fit->label];
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
        for (int d = 0; d < 2; d++) fit->pool_sum[k][d] += fit->coef[k][d];
    fit->pool_n++;
    for (int i = fit->label; i < fit->n_clips; i++) {
        tm_motion_ref_t *c = &fit->clips[i];
        if (!same_label(c, l)) continue;
        memcpy(c->blend, fit->coef, sizeof c->blend);
        c->blend_n = TM_MOVING_HINT_BLEND_K;
    }
}

int tm_moving_blend_pool(const tm_moving_blend_fit_t *fit, float pool[TM_MOVING_HINT_BLEND_K][2])
{
    for (int k = 0; k < TM_MOVING_HINT_BLEND_K; k++)
        for (int d = 0; d < 2; d++)
            pool[k][d] = fit->pool_n > 0 ? (float)(fit->pool_sum[k][d] / fit->pool_n) : (d == 0 ? 1.0f : 0.0f);
    return fit->pool_n;
}

int tm_moving_blend_lend(tm_motion_ref_t *clips, int n, const float pool[TM_MOVING_HINT_BLEND_K][2])
{
    int lent = 0;
    for (int i = 0; clips && i < n; i++) {
        if (clips[i].blend_n != 0 || !clips[i].label) continue;
        memcpy(clips[i].blend, pool, sizeof clips[i].blend);
        clips[i].blend_n = TM_MOVING_HINT_BLEND_K;
        lent++;
    }
    return lent;
}

int tm_moving_blend_fit_step(tm_moving_blend_fit_t *fit)
{
    if (!fit->clips || fit->label >= fit->n_clips) return 0;
    if (fit->next < TM_MOVING_HINT_BLEND_SAMPLES) {
        int ci, t, v;
        if (sample_at(fit, fit->label, fit->next, &ci, &t, &v) &&
            take_sample(fit, ci, t, v, fit->n_samples * (TM_JOINT_COUNT - 1))) {
            fit->fold[fit->n_samples] = source_fold(fit, ci);
            fit->n_samples++;
        }
        fit->next++;
        return 1;
    }
    /* a label with one source has no sample: left unfitted */
    int p = fit->next - TM_MOVING_HINT_BLEND_SAMPLES;
    if (fit->n_samples > 0 && p < TM_MOVING_HINT_BLEND_K * SOLVE_PIECES) {
        solve_piece(fit, p / SOLVE_PIECES, p % SOLVE_PIECES);
        if (++fit->next - TM_MOVING_HINT_BLEND_SAMPLES < TM_MOVING_HINT_BLEND_K * SOLVE_PIECES) return 1;
        set_label(fit);
    }
    fit->label = next_label(fit, fit->label + 1);
    fit->next = fit->n_samples = 0;
    if (fit->label < fit->n_clips) return 1;
    /* every label done: those that could not be fitted borrow the pool,
     * when it is one (the mean of one label is that label, not what
     * motions have in common) */
    if (fit->pool_n >= 2) {
        float pool[TM_MOVING_HINT_BLEND_K][2];
        tm_moving_blend_pool(fit, pool);
        tm_moving_blend_lend(fit->clips, fit->n_clips, pool);
    }
    return 0;
}

void tm_moving_blend_fit(tm_moving_blend_fit_t *fit, tm_motion_ref_t *clips, int n)
{
    tm_moving_blend_fit_begin(fit, clips, n);
    while (tm_moving_blend_fit_step(fit)) {}
}
