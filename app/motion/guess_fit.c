/* guess_fit.c — the skeleton guess, figure side: the axis of guess.c
 * (made a tree by guess_axis.c) read as a figure.  The head is the end in
 * the widest blob near the top (or a round blob strokes cross), the tree
 * is rooted there; the legs are the two lowest ends, the pelvis where
 * their paths part; the arms the longest branches that leave the trunk;
 * junctions merged by thinning are sharpened; limbs the axis merged are
 * read from the strokes (guess_strokes.c); then every joint is placed
 * (guess.h) and left and right follow the view.  No allocation; libm. */
#include <math.h>
#include <string.h>

#include "guess_internal.h"

#define S TM_GUESS_GRID


/* A limb from end e to the junction j where it leaves the trunk (both
 * cells of the tree).  Its start is where its axis enters a body clearly
 * wider than the limb (an outline's torso), else the junction (sharp);
 * its bend the farthest point from the chord, else the prior's ratio. */
static void limb_make(tm_guess_t *g, int e, int j, limb_t *L)
{
    int n = tm_guess_path_up(g, e, j);
    L->end = e;
    L->junction = j;
    L->len = g->dist[e] - g->dist[j];
    /* the limb's width: median of the middle part */
    int lo = n * 3 / 10, hi = n * 7 / 10, hist[64] = { 0 }, cnt = 0, med = 0;
    for (int i = lo; i <= hi && i < n; i++) {
        int v = g->dt[g->pcell[i]];
        hist[v > 63 ? 63 : v]++;
        cnt++;
    }
    for (int v = 0, acc = 0; v < 64; v++) {
        acc += hist[v];
        if (2 * acc >= cnt) { med = v; break; }
    }
    /* a body clearly wider than the limb (3 cells more and 1.6 times):
     * the limb starts where its axis begins to widen towards it */
    int at = n - 1, hi_dt = med * 16 / 10 + 3 > med + 9 ? med * 16 / 10 + 3 : med + 9;
    for (int i = n * 4 / 10; i < n; i++)
        if (g->dt[g->pcell[i]] > hi_dt) {
            at = i;
            while (at > n * 3 / 10 && g->dt[g->pcell[at - 1]] * 10 > med * 13 + 30) at--;
            break;
        }
    L->sharp = at == n - 1;
    L->attach = at;
    L->width = med;
    memcpy(L->start, g->path[at], sizeof L->start);
    /* the axis stops about a half-width short of the ink's end */
    float ext = (float)g->dt[e] / 3.0f * g->cell;
    int back = n > 4 ? 4 : n - 1;
    float dx = g->path[0][0] - g->path[back][0], dy = g->path[0][1] - g->path[back][1];
    float dl = sqrtf(dx * dx + dy * dy);
    L->tip[0] = g->path[0][0] + (dl > 0 ? dx / dl * ext : 0);
    L->tip[1] = g->path[0][1] + (dl > 0 ? dy / dl * ext : 0);
    memcpy(L->mid, L->start, sizeof L->mid);
}

/* 1 when stroke end e is where a limb's two strokes meet: of the stroke
 * ends there, one's stroke comes from near the limb's start and one's
 * goes on to its tip (not a joint of a limb beside it). */
static int joins_limb(const tm_guess_t *g, int e, const limb_t *L)
{
    int from = 0, to = 0;
    for (int q = 0; q < g->n_stroke_ends; q++) {
        if (tm_guess_dist(g->stroke_ends[q], g->stroke_ends[e]) > 2.0f * g->cell) continue;
        const float *o = g->stroke_ends[q ^ 1];
        from |= tm_guess_dist(o, L->start) <= 0.05f * g->height;
        to |= tm_guess_dist(o, L->tip) <= 2.0f * g->cell;
    }
    return from && to;
}

/* The bend of a limb from start to tip along the axis path (path[0..m)):
 * the farthest point from the chord when clear, else at ratio of its
 * length. */
static void limb_bend(tm_guess_t *g, limb_t *L, float ratio)
{
    int n = tm_guess_path_up(g, L->end, L->junction);
    /* from the start outwards: the start point, then the cells */
    float cx = L->tip[0] - L->start[0], cy = L->tip[1] - L->start[1];
    float cl = sqrtf(cx * cx + cy * cy);
    float best = 0, jp[2];
    int bi = -1;
    /* not where the axis still runs along the trunk (between a sharpened
     * start and the junction thinning found) */
    tm_guess_cell_pos(g, L->junction, jp);
    float lo = cl > 0 ? ((jp[0] - L->start[0]) * cx + (jp[1] - L->start[1]) * cy) / cl + 0.1f * cl : 0;
    if (lo < 0.15f * cl) lo = 0.15f * cl;
    for (int i = 0; i < n && i < L->attach; i++) {
        if (g->dt[g->pcell[i]] * 10 > L->width * 13 + 30) continue;   /* in the body */
        float px = g->path[i][0] - L->start[0], py = g->path[i][1] - L->start[1];
        float along = cl > 0 ? (px * cx + py * cy) / cl : 0;
        if (along <= lo || along >= 0.85f * cl) continue;
        float d = cl > 0 ? fabsf(px * cy - py * cx) / cl : 0;
        if (d > best) { best = d; bi = i; }
    }
    L->bent = bi >= 0 && best > 0.1f * cl && best > 3.0f * g->cell;
    if (L->bent) {
        memcpy(L->mid, g->path[bi], sizeof L->mid);
        return;
    }
    L->mid[0] = L->start[0] + ratio * cx;
    L->mid[1] = L->start[1] + ratio * cy;
    /* no clear bend: where two of the limb's strokes meet, if they do
     * (people often lift the pen at the elbow or knee), nearest the
     * proportional point */
    float near = 0.25f * cl;
    for (int e = 0; e < g->n_stroke_ends; e++) {
        const float *p = g->stroke_ends[e];
        float px = p[0] - L->start[0], py = p[1] - L->start[1];
        float along = cl > 0 ? (px * cx + py * cy) / cl : 0;
        if (along < 0.25f * cl || along > 0.8f * cl || fabsf(px * cy - py * cx) / (cl + 1e-6f) > 0.2f * cl) continue;
        /* on this limb's axis (a bend too slight for the test above):
         * the bend is the axis point nearest it (an outline's edges
         * meet off the axis, by the limb's half-width) */
        int on = -1;
        float dmin = 2.5f * g->cell;
        for (int i = 0; i < n; i++) {
            float di = tm_guess_dist(p, g->path[i]);
            if (di <= dmin) { dmin = di; on = i; }
        }
        if (on < 0 || !joins_limb(g, e, L)) continue;
        float d = fabsf(along - ratio * cl);
        if (d < near) {
            near = d;
            memcpy(L->mid, L->width <= 4 ? p : g->path[on], sizeof L->mid);
        }
    }
}

/* The limb's first segment as a line (least squares over the axis from
 * just past its start to its bend, or most of the way to its end), for
 * sharpening its junction. */
static void limb_line(tm_guess_t *g, limb_t *L)
{
    int n = tm_guess_path_up(g, L->end, L->junction);
    const float *far = L->bent ? L->mid : L->tip;
    float cx = far[0] - L->start[0], cy = far[1] - L->start[1], cl = sqrtf(cx * cx + cy * cy);
    L->out[0] = cl > 0 ? cx / cl : 0;
    L->out[1] = cl > 0 ? cy / cl : 1;
    memcpy(L->line, L->start, sizeof L->line);
    float lo = 0.04f * g->height, hi = (L->bent ? 0.95f : 0.85f) * cl;
    if (hi < lo + 4.0f * g->cell) { lo = 0; hi = cl; }
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int m = 0;
    for (int i = 0; i < n; i++) {
        float px = g->path[i][0] - L->start[0], py = g->path[i][1] - L->start[1];
        float along = px * L->out[0] + py * L->out[1];
        if (along < lo || along > hi) continue;
        sx += px; sy += py; sxx += (double)px * px; syy += (double)py * py; sxy += (double)px * py;
        m++;
    }
    if (m < 4) return;
    double mx = sx / m, my = sy / m;
    double vxx = sxx / m - mx * mx, vyy = syy / m - my * my, vxy = sxy / m - mx * my;
    double ang = 0.5 * atan2(2.0 * vxy, vxx - vyy);
    float ux = (float)cos(ang), uy = (float)sin(ang);
    if (ux * L->out[0] + uy * L->out[1] < 0) { ux = -ux; uy = -uy; }
    L->out[0] = ux;
    L->out[1] = uy;
    L->line[0] = L->start[0] + (float)mx;
    L->line[1] = L->start[1] + (float)my;
}

/* Where the lines p1 + t1·u1 and p2 + t2·u2 cross; 0 when they are
 * within 3° of parallel. */
static int cross(const float p1[2], const float u1[2], const float p2[2], const float u2[2], float x[2],
                 float *t1, float *t2)
{
    float cr = u1[0] * u2[1] - u1[1] * u2[0];
    if (fabsf(cr) < 0.052f) return 0;
    float dx = p2[0] - p1[0], dy = p2[1] - p1[1];
    *t1 = (dx * u2[1] - dy * u2[0]) / cr;
    *t2 = (dx * u1[1] - dy * u1[0]) / cr;
    x[0] = p1[0] + *t1 * u1[0];
    x[1] = p1[1] + *t1 * u1[1];
    return 1;
}

/* ---- proportions of the prior ----------------------------------------------- */
typedef struct {
    float arm, leg;      /* upper / whole limb                               */
    float spine;         /* neck→spine / neck→spine→root                     */
    float pelvis;        /* neck→root / (neck→root + leg), along a body line */
} ratios_t;

static float ratio_of(float a, float b, float fallback)
{
    return a + b > 1e-3f ? a / (a + b) : fallback;
}

static void prior_ratios(const float (*P)[2], ratios_t *r)
{
    float ua = tm_guess_dist(P[TM_JOINT_L_SHOULDER], P[TM_JOINT_L_ELBOW]) + tm_guess_dist(P[TM_JOINT_R_SHOULDER], P[TM_JOINT_R_ELBOW]);
    float fa = tm_guess_dist(P[TM_JOINT_L_ELBOW], P[TM_JOINT_L_WRIST]) + tm_guess_dist(P[TM_JOINT_R_ELBOW], P[TM_JOINT_R_WRIST]);
    float th = tm_guess_dist(P[TM_JOINT_L_HIP], P[TM_JOINT_L_KNEE]) + tm_guess_dist(P[TM_JOINT_R_HIP], P[TM_JOINT_R_KNEE]);
    float sh = tm_guess_dist(P[TM_JOINT_L_KNEE], P[TM_JOINT_L_ANKLE]) + tm_guess_dist(P[TM_JOINT_R_KNEE], P[TM_JOINT_R_ANKLE]);
    float ns = tm_guess_dist(P[TM_JOINT_NECK], P[TM_JOINT_SPINE]), sr = tm_guess_dist(P[TM_JOINT_SPINE], P[TM_JOINT_ROOT]);
    r->arm = ratio_of(ua, fa, 0.53f);
    r->leg = ratio_of(th, sh, 0.5f);
    r->spine = ratio_of(ns, sr, 0.37f);
    r->pelvis = ratio_of(tm_guess_dist(P[TM_JOINT_NECK], P[TM_JOINT_ROOT]), 0.5f * (th + sh), 0.4f);
    if (r->arm < 0.3f || r->arm > 0.7f) r->arm = 0.53f;
    if (r->leg < 0.3f || r->leg > 0.7f) r->leg = 0.5f;
    if (r->spine < 0.1f || r->spine > 0.7f) r->spine = 0.37f;
    if (r->pelvis < 0.25f || r->pelvis > 0.7f) r->pelvis = 0.4f;
}

/* ---- left and right ------------------------------------------------------------ */
/* 1 when chain A is the character's left one (joints j0..j0+2 of the left
 * side, j0 + 3.. of the right).  Chains apart (by more than 4 cells) are
 * read as facing the viewer: the character's left on screen right (a back
 * view draws the same lines as the mirrored pose seen from the front, and
 * the moving hint reads these labels as a front view, so the two agree;
 * legs seen from the side are relabelled by tm_guess_legs_against_arms).  The
 * hint's pose is a blend of figures and their mirror images, so its
 * sides are not trusted there; chains that overlap go to the nearer limbs
 * of the prior. */
static int a_is_left(const tm_guess_t *g, const limb_t *A, const limb_t *B, int j0)
{
    const float (*P)[2] = (const float (*)[2])g->prior;
    float cdx = A->mid[0] + A->tip[0] - B->mid[0] - B->tip[0];
    if (!g->has_prior || fabsf(cdx) > 4.0f * g->cell) return cdx >= 0;
    float ab = tm_guess_dist(A->mid, P[j0 + 1]) + tm_guess_dist(A->tip, P[j0 + 2]) + tm_guess_dist(B->mid, P[j0 + 4]) + tm_guess_dist(B->tip, P[j0 + 5]);
    float ba = tm_guess_dist(B->mid, P[j0 + 1]) + tm_guess_dist(B->tip, P[j0 + 2]) + tm_guess_dist(A->mid, P[j0 + 4]) + tm_guess_dist(A->tip, P[j0 + 5]);
    return ab <= ba;
}

static void put_limb(float (*J)[2], int j0, const limb_t *L)
{
    memcpy(J[j0], L->start, sizeof J[j0]);
    memcpy(J[j0 + 1], L->mid, sizeof J[j0]);
    memcpy(J[j0 + 2], L->tip, sizeof J[j0]);
}

/* Places a pair of limbs (n of them found) on joints j0.. (left) and
 * j0 + 3.. (right); a missing pair comes from the mapped prior. */
static void put_pair(tm_guess_t *g, tm_guess_fit_t *F, int j0, const limb_t *L, int n, float s,
                     const float from[2], const float to[2])
{
    if (n == 2) {
        int a_left = a_is_left(g, &L[0], &L[1], j0);
        put_limb(F->joints, j0, &L[a_left ? 0 : 1]);
        put_limb(F->joints, j0 + 3, &L[a_left ? 1 : 0]);
        F->left_on_right = F->joints[j0 + 2][0] >= F->joints[j0 + 5][0];
    } else if (n == 1) {
        /* one limb drawn: the drawing puts the pair together */
        put_limb(F->joints, j0, &L[0]);
        put_limb(F->joints, j0 + 3, &L[0]);
    } else {
        for (int j = j0; j < j0 + 6; j++) {
            F->joints[j][0] = to[0] + s * (g->prior[j][0] - from[0]);
            F->joints[j][1] = to[1] + s * (g->prior[j][1] - from[1]);
            F->guessed[j] = 1;
        }
    }
}

/* ---- the figure ----------------------------------------------------------------- */
typedef struct {
    int head_end, head;          /* cells                                   */
    float head_r;                /* blob radius, cells                      */
    int n_cand;
    int cand[TM_GUESS_MAX_ENDS];
} ends_t;

/* Head: the end with the widest blob near it, higher ends preferred; the
 * tree is rooted at the blob's centre.  Candidates: the other ends that
 * are not short forks. */
static int pick_head(tm_guess_t *g, tm_guess_fit_t *F, ends_t *E, int crossed)
{
    float hc = g->height / g->cell;
    int hist[64] = { 0 }, top = S, bot = 0;
    for (uint32_t i = 0; i < g->n_list; i++) {
        int c = g->list[i], v = g->dt[c] / 3;
        hist[v > 63 ? 63 : v]++;
        if (c / S < top) top = c / S;
        if (c / S > bot) bot = c / S;
    }
    float dline = 1;
    for (int v = 0, acc = 0; v < 64; v++) {
        acc += hist[v];
        if (2 * acc >= (int)g->n_list) { dline = v > 1 ? (float)v : 1.0f; break; }
    }
    float span = bot > top ? (float)(bot - top) : 1.0f, best = -1e9f;
    int hb = 0;
    for (int i = 0; i < g->n_ends; i++) {
        int e = g->ends[i], at;
        int b = tm_guess_blob_near(g, e, 0.12f * hc, &at);
        float sc = (float)b / 3.0f / dline + 2.5f * (1.0f - (float)(e / S - top) / span);
        if (sc > best) { best = sc; E->head_end = e; E->head = at; hb = b; }
    }
    /* a head that strokes cross (arms raised through it) is no end: the
     * widest round blob in the upper part of the figure (read on strokes
     * only: the large closing merges the head with raised arms) */
    int wide = -1;
    for (uint32_t i = 0; i < g->n_list; i++) {
        int c = g->list[i];
        if ((float)(c / S - top) < 0.45f * span && (wide < 0 || g->dt[c] > g->dt[wide])) wide = c;
    }
    if (crossed && wide >= 0 && g->dt[wide] > hb && (float)g->dt[wide] / 3.0f >= 2.2f * dline && g->dt[wide] >= 9 &&
        tm_guess_round_blob(g, wide)) {
        float sc = (float)g->dt[wide] / 3.0f / dline + 2.5f * (1.0f - (float)(wide / S - top) / span);
        if (sc > best) { best = sc; E->head_end = -1; E->head = wide; hb = g->dt[wide]; }
    }
    E->head_r = (float)hb / 3.0f;
    F->head_blob = E->head_r >= 2.2f * dline && hb >= 9;
    tm_guess_build_tree(g, E->head);
    float thr = 0.05f * hc > 3.0f ? 0.05f * hc : 3.0f;
    E->n_cand = 0;
    for (int i = 0; i < g->n_ends; i++) {
        int e = g->ends[i];
        if (e == E->head_end || !g->mark[e] || g->dist[e] < E->head_r + 2.0f) continue;
        if (tm_guess_is_spur(g, e, thr)) continue;
        E->cand[E->n_cand++] = e;
    }
    memset(g->tmp, 0, sizeof g->tmp);
    F->ends = E->n_cand + 1;
    return E->n_cand > 0;
}

/* Legs: the pair of ends (or one end, legs drawn as one line) lowest in
 * the figure, parting well below the head into limbs of like length. */
static int pick_legs(const tm_guess_t *g, const ends_t *E, int *la, int *lb)
{
    float hc = g->height / g->cell, best = 1e9f;
    int ybot = 0;
    for (int i = 0; i < E->n_cand; i++)
        if (E->cand[i] / S > ybot) ybot = E->cand[i] / S;
    *la = *lb = -1;
    for (int i = 0; i < E->n_cand; i++)
        for (int j = i; j < E->n_cand; j++) {
            int a = E->cand[i], b = E->cand[j];
            float c = (float)(ybot - a / S) / hc + (float)(ybot - b / S) / hc;
            if (i == j) {
                c += 0.12f;
                if (g->dist[a] < 0.4f * hc) c += 1.0f;
            } else {
                int p = tm_guess_lca(g, a, b);
                float l1 = g->dist[a] - g->dist[p], l2 = g->dist[b] - g->dist[p];
                c += 0.5f * fabsf(l1 - l2) / (l1 + l2 + 1e-6f);
                float tt = g->dist[p] / hc;
                if (tt < 0.15f) c += (0.15f - tt) * 3.0f;
                if ((float)(a / S) < (float)(p / S) + 0.1f * hc) c += 1.0f;
                if ((float)(b / S) < (float)(p / S) + 0.1f * hc) c += 1.0f;
            }
            if (c < best) { best = c; *la = a; *lb = b; }
        }
    return *la >= 0;
}

/* Arms: the longest branches that leave the trunk (not a leg), at least a
 * tenth of the height long; two arms meet on the trunk. */
static int pick_arms(tm_guess_t *g, const ends_t *E, int la, int lb, int arm[2], int junc[2])
{
    float hc = g->height / g->cell, len[TM_GUESS_MAX_ENDS];
    int at[TM_GUESS_MAX_ENDS], n = 0, idx[TM_GUESS_MAX_ENDS];
    for (int i = 0; i < E->n_cand; i++) {
        int e = E->cand[i], c = e;
        if (e == la || e == lb) continue;
        while (c >= 0 && g->mark[c] < 2) c = g->par[c];
        if (c < 0 || g->mark[c] == 3) continue;
        float l = g->dist[e] - g->dist[c];
        if (l < 0.1f * hc) continue;
        idx[n] = e;
        at[n] = c;
        len[n++] = l;
    }
    int found = 0;
    for (int k = 0; k < 2; k++) {
        int bi = -1;
        for (int i = 0; i < n; i++) {
            if (idx[i] < 0) continue;
            if (found == 1 && g->mark[tm_guess_lca(g, arm[0], idx[i])] != 2) continue;
            if (bi < 0 || len[i] > len[bi]) bi = i;
        }
        if (bi < 0) break;
        arm[found] = idx[bi];
        junc[found++] = at[bi];
        idx[bi] = -1;
    }
    return found;
}

static void mark_path(tm_guess_t *g, int from, int stop, uint8_t v)
{
    for (int c = from; c >= 0; c = g->par[c]) {
        if (c == stop) { if (v == 2) g->mark[c] = v; break; }
        g->mark[c] = v;
    }
}

/* Junctions of nearly parallel strokes, which thinning merges (or, in an
 * outline, overlapping limbs, whose axis widens where they part): moved to
 * where the limbs' outward lines cross, when that is behind both and near. */
static void sharpen_pair(const tm_guess_t *g, limb_t *A, limb_t *B, const float head[2])
{
    float x[2], t1, t2;
    if (!cross(A->line, A->out, B->line, B->out, x, &t1, &t2) || t1 > 0 || t2 > 0) return;
    float lim = 0.3f * g->height;
    if (tm_guess_dist(x, A->start) > lim || tm_guess_dist(x, B->start) > lim) return;
    if (tm_guess_dist(x, head) > tm_guess_dist(A->start, head) + 0.02f * g->height) return;
    memcpy(A->start, x, sizeof A->start);
    memcpy(B->start, x, sizeof B->start);
}

/* 1 when stroke end i meets exactly one other end and the two strokes
 * leave in opposite ways: one line drawn in two pieces, not a junction. */
static int line_piece(const tm_guess_t *g, int i)
{
    int n = 0, other = -1;
    for (int k = 0; k < g->n_stroke_ends; k++)
        if (k != i && tm_guess_dist(g->stroke_ends[k], g->stroke_ends[i]) <= 2.0f * g->cell) { n++; other = k; }
    if (n != 1) return 0;
    const float *a = g->stroke_dirs[i], *b = g->stroke_dirs[other];
    return a[0] * b[0] + a[1] * b[1] < -0.8f;
}

/* Junctions where strokes start: thinning merges strokes drawn from one
 * point at a small angle, so their junction comes out too far from the
 * head.  Of the stroke ends on the trunk above the junction found
 * (within 0.3 of the height), the one nearest hint (where the limbs'
 * lines cross; NULL: the nearest to the junction) is the point they were
 * drawn from (the mean of the ends within two cells of it).  1 when one
 * was found. */
static int stroke_junction(tm_guess_t *g, int j, const float *hint, float x[2])
{
    if (!g->n_stroke_ends) return 0;
    float best = 1e30f, lim = 2.5f * g->cell;
    int bi = -1;
    for (int i = 0; i < g->n_stroke_ends; i++) {
        const float *p = g->stroke_ends[i];
        for (int c = j; c >= 0; c = g->par[c]) {
            float up = g->dist[j] - g->dist[c];
            if (up * g->cell > 0.3f * g->height) break;
            float q[2];
            tm_guess_cell_pos(g, c, q);
            if (tm_guess_dist(p, q) <= lim) {
                if (line_piece(g, i)) break;
                float key = hint ? tm_guess_dist(p, hint) : up;
                if (key < best) { best = key; bi = i; }
                break;
            }
        }
    }
    if (bi < 0) return 0;
    float sx = 0, sy = 0;
    int n = 0;
    for (int i = 0; i < g->n_stroke_ends; i++)
        if (tm_guess_dist(g->stroke_ends[i], g->stroke_ends[bi]) <= 2.0f * g->cell) {
            sx += g->stroke_ends[i][0];
            sy += g->stroke_ends[i][1];
            n++;
        }
    x[0] = sx / (float)n;
    x[1] = sy / (float)n;
    g->units += (uint32_t)g->n_stroke_ends / 8u;
    return 1;
}

/* One sharp limb leaving the trunk line (neck down to pelvis) at a small
 * angle: its start where its line meets the trunk's. */
static void sharpen_on_trunk(const tm_guess_t *g, limb_t *A, const float neck[2], const float down[2])
{
    float x[2], t1, t2;
    if (!A->sharp) return;
    if (A->out[0] * down[0] + A->out[1] * down[1] < 0.7f) return;
    if (!cross(A->line, A->out, neck, down, x, &t1, &t2) || t1 > 0 || t2 < 0) return;
    if (tm_guess_dist(x, A->start) > 0.3f * g->height) return;
    memcpy(A->start, x, sizeof A->start);
}

/* Legs drawn as one line (together, or seen from the side), or merged
 * by thinning down to the knees, still start where two strokes set off
 * downwards and at most one goes on up (the spine): of such stroke-end
 * clusters on the path (g->pcell, n cells) within range (× height) of
 * the pelvis P and at least lo (path length) from the head, the nearest;
 * returns its path cell, or P. */
static int legs_fork(tm_guess_t *g, int n, int P, float range, float lo)
{
    float best = range * g->height / g->cell;
    int bc = P;
    for (int e = 0; e < g->n_stroke_ends; e++) {
        int down = 0, up = 0;
        for (int q = 0; q < g->n_stroke_ends; q++)
            if (tm_guess_dist(g->stroke_ends[q], g->stroke_ends[e]) <= 2.0f * g->cell) {
                down += g->stroke_dirs[q][1] > 0.5f;
                up += g->stroke_dirs[q][1] < -0.5f;
            }
        if (down < 2 || up > 1) continue;
        for (int i = 0; i < n; i++) {
            float q[2];
            tm_guess_cell_pos(g, g->pcell[i], q);
            if (tm_guess_dist(q, g->stroke_ends[e]) > 2.5f * g->cell || g->dist[g->pcell[i]] < lo) continue;
            float d = fabsf(g->dist[g->pcell[i]] - g->dist[P]);
            if (d < best) { best = d; bc = g->pcell[i]; }
            break;
        }
    }
    return bc;
}

/* The legs' start: where their strokes were drawn from, else where
 * their lines cross (both legs at the pelvis P found by thinning). */
static void sharpen_legs(tm_guess_t *g, limb_t *legs, int n_legs, int P, const float head[2])
{
    float x[2], xh[2], t1, t2;
    int has_xh = n_legs == 2 && cross(legs[0].line, legs[0].out, legs[1].line, legs[1].out, xh, &t1, &t2) &&
                 t1 < 0 && t2 < 0;
    if (n_legs == 2 && legs[0].sharp && legs[1].sharp && stroke_junction(g, P, has_xh ? xh : NULL, x)) {
        memcpy(legs[0].start, x, sizeof x);
        memcpy(legs[1].start, x, sizeof x);
    } else if (n_legs == 2) {
        sharpen_pair(g, &legs[0], &legs[1], head);
    }
}

/* The arms' starts: an arm drawn through the head starts on the trunk
 * below it; a sharp arm where its strokes were drawn from (near where the
 * arms' lines cross, or its line the trunk's), else where the lines cross. */
static void sharpen_arms(tm_guess_t *g, limb_t *arms, int n_arms, const int *arm_j, float head_r,
                         const float exit_p[2], const float down[2], const float head[2])
{
    float x[2], xh[2], t1, t2, hc = g->height / g->cell;
    int arm_done[2] = { 0, 0 };
    for (int i = 0; i < n_arms; i++) {
        /* an arm that leaves the trunk inside the head was drawn through
         * it (raised arms): it starts where its line meets the trunk below
         * the head, at the stroke end there if there is one */
        float xt[2];
        if (g->dist[arm_j[i]] > 1.3f * head_r + 2.0f) continue;
        if (!cross(arms[i].line, arms[i].out, exit_p, down, xt, &t1, &t2) || t1 > 0 || t2 < -0.05f * g->height ||
            t2 > 0.25f * g->height)
            continue;
        memcpy(arms[i].start, xt, sizeof xt);
        float best = 3.0f * g->cell;
        for (int q = 0; q < g->n_stroke_ends; q++)
            if (tm_guess_dist(g->stroke_ends[q], xt) < best) {
                best = tm_guess_dist(g->stroke_ends[q], xt);
                memcpy(arms[i].start, g->stroke_ends[q], sizeof xt);
            }
        arms[i].sharp = 1;
        arm_done[i] = 1;
    }
    int has_xh = n_arms == 2 && cross(arms[0].line, arms[0].out, arms[1].line, arms[1].out, xh, &t1, &t2) && t1 < 0 &&
             t2 < 0;
    for (int i = 0; i < n_arms; i++) {
        float xt[2];
        int has_xt = !has_xh && cross(arms[i].line, arms[i].out, exit_p, down, xt, &t1, &t2) && t1 < 0;
        if (arm_done[i]) continue;
        if (arms[i].sharp && stroke_junction(g, arm_j[i], has_xh ? xh : has_xt ? xt : NULL, x)) {
            memcpy(arms[i].start, x, sizeof x);
            arm_done[i] = 1;
        }
    }
    if (n_arms == 2 && !arm_done[0] && !arm_done[1] && arms[0].sharp && arms[1].sharp &&
        fabsf(g->dist[arm_j[0]] - g->dist[arm_j[1]]) < 0.12f * hc)
        sharpen_pair(g, &arms[0], &arms[1], head);
    for (int i = 0; i < n_arms; i++)
        if (!arm_done[i] && tm_guess_dist(arms[i].start, exit_p) > 0.02f * g->height)
            sharpen_on_trunk(g, &arms[i], exit_p, down);
}

void tm_guess_fit(tm_guess_t *g, int k)
{
    tm_guess_fit_t *F = &g->fit[k];
    memset(F, 0, sizeof *F);
    tm_guess_collect(g);
    if (g->n_list < 3) return;
    tm_guess_link(g);
    F->axis = (int)g->n_list;
    tm_guess_find_ends(g);
    g->units += g->n_list * 80u / 1000u + 1u;
    ends_t E = { .head_end = -1, .head = -1 };
    F->left_on_right = 1;
    if (g->n_ends < 2 || !pick_head(g, F, &E, k == 0) || E.head < 0) return;
    int la, lb;
    if (!pick_legs(g, &E, &la, &lb)) return;
    ratios_t R;
    prior_ratios((const float (*)[2])g->prior, &R);
    float head[2];
    tm_guess_cell_pos(g, E.head, head);

    /* trunk: from the head down to where the legs part */
    int P = la == lb ? la : tm_guess_lca(g, la, lb);
    int n = tm_guess_path_up(g, P, E.head), exit_i = n - 1;
    int hb = g->dt[E.head];
    for (int i = n - 1; i >= 0; i--) {
        float d = g->dist[g->pcell[i]];
        if ((d >= 0.8f * E.head_r && g->dt[g->pcell[i]] * 10 < hb * 6) || d >= 1.3f * E.head_r + 1.0f) {
            exit_i = i;
            break;
        }
    }
    int exit_c = g->pcell[exit_i], forked = 0;
    if (la == lb) {
        /* one line for both legs: the pelvis at the prior's share of it */
        float want = g->dist[exit_c] + R.pelvis * (g->dist[la] - g->dist[exit_c]);
        for (int i = 0; i < n; i++)
            if (g->dist[g->pcell[i]] <= want) { P = g->pcell[i]; break; }
        P = legs_fork(g, n, P, 0.15f, 0);
    } else if (k == 0 && fminf(g->dist[la], g->dist[lb]) - g->dist[P] < 0.8f * (g->dist[P] - g->dist[exit_c])) {
        /* legs shorter than the trunk: drawn close together, thinning
         * merged them down to the knees; the pelvis where their strokes
         * set off, in the lower half of the trunk found */
        int P0 = P;
        P = legs_fork(g, n, P, 0.3f, 0.5f * (g->dist[exit_c] + g->dist[P]));
        forked = P != P0;
    }
    mark_path(g, P, E.head, 2);
    mark_path(g, la, P, 3);
    mark_path(g, lb, P, 3);
    float exit_p[2], pel[2];
    tm_guess_cell_pos(g, exit_c, exit_p);
    tm_guess_cell_pos(g, P, pel);

    limb_t legs[2], arms[2];
    int n_legs = la == lb ? 1 : 2;
    limb_make(g, la, P, &legs[0]);
    if (n_legs == 2) limb_make(g, lb, P, &legs[1]);
    int arm_e[2], arm_j[2];
    int n_arms = pick_arms(g, &E, la, lb, arm_e, arm_j);
    for (int i = 0; i < n_arms; i++) limb_make(g, arm_e[i], arm_j[i], &arms[i]);

    for (int i = 0; i < n_legs; i++) { limb_bend(g, &legs[i], R.leg); limb_line(g, &legs[i]); }
    for (int i = 0; i < n_arms; i++) { limb_bend(g, &arms[i], R.arm); limb_line(g, &arms[i]); }
    float down[2] = { pel[0] - exit_p[0], pel[1] - exit_p[1] }, dl = sqrtf(down[0] * down[0] + down[1] * down[1]);
    down[0] = dl > 0 ? down[0] / dl : 0;
    down[1] = dl > 0 ? down[1] / dl : 1;
    sharpen_legs(g, legs, n_legs, P, head);
    sharpen_arms(g, arms, n_arms, arm_j, E.head_r, exit_p, down, head);
    for (int i = 0; i < n_legs; i++) limb_bend(g, &legs[i], R.leg);
    for (int i = 0; i < n_arms; i++) limb_bend(g, &arms[i], R.arm);

    /* trunk joints */
    float (*J)[2] = F->joints;
    memcpy(J[TM_JOINT_HEAD], head, sizeof head);
    memcpy(J[TM_JOINT_NECK], exit_p, sizeof exit_p);
    for (int i = 0; i < n_arms; i++) {
        /* arms drawn from the neck: the neck is where they start */
        float along = (arms[i].start[0] - exit_p[0]) * down[0] + (arms[i].start[1] - exit_p[1]) * down[1];
        if (arms[i].sharp && along > -0.05f * g->height && along < 0.15f * g->height &&
            (i == 0 || along < (J[TM_JOINT_NECK][0] - exit_p[0]) * down[0] + (J[TM_JOINT_NECK][1] - exit_p[1]) * down[1]))
            memcpy(J[TM_JOINT_NECK], arms[i].start, sizeof exit_p);
    }
    if (n_legs == 2) {
        J[TM_JOINT_ROOT][0] = 0.5f * (legs[0].start[0] + legs[1].start[0]);
        J[TM_JOINT_ROOT][1] = 0.5f * (legs[0].start[1] + legs[1].start[1]);
    } else {
        memcpy(J[TM_JOINT_ROOT], legs[0].start, sizeof head);
    }
    for (int c = 0; c < 2; c++)
        J[TM_JOINT_SPINE][c] = J[TM_JOINT_NECK][c] + R.spine * (J[TM_JOINT_ROOT][c] - J[TM_JOINT_NECK][c]);

    /* legs thinning merged into one line, from their strokes (the
     * readings are compared by what their axes found) */
    F->legs_found = n_legs;
    if ((n_legs == 1 || forked) && k == 0 && g->n_stroke_ends && tm_guess_legs_from_strokes(g, J[TM_JOINT_ROOT], R.leg, legs))
        n_legs = 2;

    /* arms thinning merged with the body, from their strokes (the
     * readings are compared by what their axes found) */
    F->arms_found = n_arms;
    while (n_arms < 2 && g->n_stroke_ends) {
        const float *x = n_arms ? arms[0].start : J[TM_JOINT_NECK];
        limb_t all[4];
        int m = 0;
        for (int i = 0; i < n_arms; i++) all[m++] = arms[i];
        for (int i = 0; i < n_legs; i++) all[m++] = legs[i];
        if (!tm_guess_arm_from_strokes(g, x, down, (const float (*)[2])J, all, m, R.arm, &arms[n_arms])) break;
        n_arms++;
    }
    /* arms read from strokes drawn from one point below the neck found
     * (inside a large head circle): the neck is there */
    if (n_arms == 2 && F->arms_found < 2 && tm_guess_dist(arms[0].start, arms[1].start) < 0.03f * g->height) {
        float nk[2] = { 0.5f * (arms[0].start[0] + arms[1].start[0]), 0.5f * (arms[0].start[1] + arms[1].start[1]) };
        float along = (nk[0] - J[TM_JOINT_NECK][0]) * down[0] + (nk[1] - J[TM_JOINT_NECK][1]) * down[1];
        if (along > 0.02f * g->height && along < 0.12f * g->height) {
            memcpy(J[TM_JOINT_NECK], nk, sizeof nk);
            for (int c = 0; c < 2; c++)
                J[TM_JOINT_SPINE][c] = J[TM_JOINT_NECK][c] + R.spine * (J[TM_JOINT_ROOT][c] - J[TM_JOINT_NECK][c]);
        }
    }

    /* limbs; a missing pair from the prior, scaled by the neck–pelvis
     * length, arms hung from the neck and legs from the pelvis */
    const float (*PR)[2] = (const float (*)[2])g->prior;
    float pl = tm_guess_dist(PR[TM_JOINT_NECK], PR[TM_JOINT_ROOT]), fl = tm_guess_dist(J[TM_JOINT_NECK], J[TM_JOINT_ROOT]);
    float s = pl > 1e-3f ? fl / pl : 1.0f;
    put_pair(g, F, TM_JOINT_L_HIP, legs, n_legs, s, PR[TM_JOINT_ROOT], J[TM_JOINT_ROOT]);
    put_pair(g, F, TM_JOINT_L_SHOULDER, arms, n_arms, s, PR[TM_JOINT_NECK], J[TM_JOINT_NECK]);
    if (k == 0 && n_legs == 2 && n_arms == 2) {   /* the stick reading */
        int w = legs[0].width > legs[1].width ? legs[0].width : legs[1].width;
        tm_guess_legs_against_arms(g, F, (float)w / 3.0f * g->cell / g->height);
    }
    F->ok = 1;
    g->units += g->n_list * 600u / 1000u + 100u;   /* aarch64, measured */
}
