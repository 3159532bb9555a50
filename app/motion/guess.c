/* guess.c — the skeleton guess, mask side: the ink rasterised over its box,
 * closed, distance-transformed and thinned to a one-cell axis, as a queue
 * of budgeted work items; the default prior; the result and its sentence.
 * The reading of the axis as a figure is guess_fit.c.  See guess.h.
 * No allocation; libm only. */
#include "guess.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "guess_internal.h"

/* Cells kept free round the ink so that dilation never reaches the edge. */
#define MARGIN 8
#define S_GRID TM_GUESS_GRID
/* The large closing's radius, as a fraction of the ink height: merges the
 * two edges of a limb up to 7 % of the height wide. */
#define OUTLINE_CLOSE_FRAC 0.035f

enum { ST_HOLES, ST_CLOSE, ST_DT, ST_THIN, ST_FIT, ST_PER_PASS };
#define ST_CHOOSE (2 * ST_PER_PASS)
#define ST_DONE (ST_CHOOSE + 1)

/* ---- default prior ---------------------------------------------------------- */
/* Joint heights above the floor and offsets to the character's left, as
 * fractions of stature (Drillis & Contini), arms 20° out, feet apart. */
static const float default_front[TM_JOINT_COUNT][2] = {
    [TM_JOINT_ROOT] = { 0.0f, 0.53f },         [TM_JOINT_SPINE] = { 0.0f, 0.72f },
    [TM_JOINT_NECK] = { 0.0f, 0.86f },         [TM_JOINT_HEAD] = { 0.0f, 0.93f },
    [TM_JOINT_L_SHOULDER] = { 0.12f, 0.82f },  [TM_JOINT_L_ELBOW] = { 0.18f, 0.65f },
    [TM_JOINT_L_WRIST] = { 0.23f, 0.51f },     [TM_JOINT_R_SHOULDER] = { -0.12f, 0.82f },
    [TM_JOINT_R_ELBOW] = { -0.18f, 0.65f },    [TM_JOINT_R_WRIST] = { -0.23f, 0.51f },
    [TM_JOINT_L_HIP] = { 0.06f, 0.52f },       [TM_JOINT_L_KNEE] = { 0.08f, 0.285f },
    [TM_JOINT_L_ANKLE] = { 0.10f, 0.04f },     [TM_JOINT_R_HIP] = { -0.06f, 0.52f },
    [TM_JOINT_R_KNEE] = { -0.08f, 0.285f },    [TM_JOINT_R_ANKLE] = { -0.10f, 0.04f },
};

void tm_guess_default_prior(const float bbox[4], float out[TM_JOINT_COUNT][2])
{
    float w = bbox[2] - bbox[0], h = bbox[3] - bbox[1];
    if (h < 1.0f) h = 1.0f;
    float cx = 0.5f * (bbox[0] + bbox[2]);
    /* a narrow drawing is a figure seen from the side: limbs near one line
     * (kept a little apart so that the pairs can be told apart) */
    float side = w < h / 3.0f ? 0.15f : 1.0f;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        /* the character's left on screen right: a front view */
        out[j][0] = cx + default_front[j][0] * side * h;
        out[j][1] = bbox[3] - default_front[j][1] * h;
    }
}

/* ---- the grid ---------------------------------------------------------------- */
static void grid_setup(tm_guess_t *g, const float bb[4], float min_cell)
{
    float w = bb[2] - bb[0], h = bb[3] - bb[1];
    float side = w > h ? w : h;
    float cell = side / (float)(TM_GUESS_GRID - 2 * MARGIN - 1);
    if (cell < min_cell) cell = min_cell;
    g->cell = cell;
    g->gw = (int)(w / cell) + 2 * MARGIN + 1;
    g->gh = (int)(h / cell) + 2 * MARGIN + 1;
    if (g->gw > TM_GUESS_GRID) g->gw = TM_GUESS_GRID;
    if (g->gh > TM_GUESS_GRID) g->gh = TM_GUESS_GRID;
    g->ox = bb[0] - MARGIN * cell;
    g->oy = bb[1] - MARGIN * cell;
    memcpy(g->bbox, bb, sizeof g->bbox);
    g->height = h > 4.0f * cell ? h : 4.0f * cell;
    int r = (int)lroundf(OUTLINE_CLOSE_FRAC * g->height / cell);
    g->radius[0] = 1;
    g->radius[1] = r < 2 ? 2 : r > MARGIN - 2 ? MARGIN - 2 : r;
    memset(g->ink, 0, sizeof g->ink);
}

static void ink_point(tm_guess_t *g, float x, float y)
{
    int cx = (int)((x - g->ox) / g->cell), cy = (int)((y - g->oy) / g->cell);
    if (cx >= 1 && cy >= 1 && cx < g->gw - 1 && cy < g->gh - 1) g->ink[cy * TM_GUESS_GRID + cx] = 1;
}

static void ink_segment(tm_guess_t *g, float x0, float y0, float x1, float y1)
{
    float dx = x1 - x0, dy = y1 - y0;
    float len = sqrtf(dx * dx + dy * dy);
    int n = (int)(len / (0.5f * g->cell)) + 1;
    if (n > 4 * TM_GUESS_GRID) n = 4 * TM_GUESS_GRID;
    for (int i = 0; i <= n; i++) {
        float t = (float)i / (float)n;
        ink_point(g, x0 + t * dx, y0 + t * dy);
    }
}

static void begin_common(tm_guess_t *g, const float (*prior)[2])
{
    memset(&g->fit, 0, sizeof g->fit);
    g->status = TM_GUESS_OK;
    g->stage = 0;
    g->pass = 0;
    g->units = 0;
    g->max_slice_units = 0;
    g->slices = 0;
    g->outline = 0;
    g->left_on_right = 1;
    g->has_prior = prior != NULL;
    if (prior) memcpy(g->prior, prior, sizeof g->prior);
    else tm_guess_default_prior(g->bbox, g->prior);
    memcpy(g->joints, g->prior, sizeof g->joints);
    memset(g->guessed, 1, sizeof g->guessed);
}

/* Keeps a stroke's two ends (with the way it leaves each) and its points
 * a cell apart, for reading junctions and limbs back from the strokes. */
static void keep_stroke(tm_guess_t *g, const tm_sample_t *p, uint32_t n)
{
    int si = g->n_stroke_ends / 2;
    uint32_t n0 = g->n_stroke_pts;
    for (uint32_t k = 0; k < n && g->n_stroke_pts < TM_GUESS_MAX_STROKE_PTS; k++) {
        if (g->n_stroke_pts > n0 && k + 1 < n) {
            const float *last = g->stroke_pts[g->n_stroke_pts - 1];
            if (fabsf(p[k].x - last[0]) + fabsf(p[k].y - last[1]) < g->cell) continue;
        }
        g->stroke_pts[g->n_stroke_pts][0] = p[k].x;
        g->stroke_pts[g->n_stroke_pts][1] = p[k].y;
        g->n_stroke_pts++;
    }
    g->stroke_pt0[si] = (uint16_t)n0;
    g->stroke_npt[si] = (uint16_t)(g->n_stroke_pts - n0);
    for (int e = 0; e < 2; e++) {
        uint32_t k0 = e ? n - 1 : 0, k1 = k0;
        const tm_sample_t *q = &p[k0];
        /* the way the stroke leaves its end, over about two cells */
        for (uint32_t m = 0; m < n; m++) {
            k1 = e ? n - 1 - m : m;
            if (fabsf(p[k1].x - q->x) + fabsf(p[k1].y - q->y) > 2.0f * g->cell) break;
        }
        float dx = p[k1].x - q->x, dy = p[k1].y - q->y, dl = sqrtf(dx * dx + dy * dy);
        g->stroke_ends[g->n_stroke_ends][0] = q->x;
        g->stroke_ends[g->n_stroke_ends][1] = q->y;
        g->stroke_dirs[g->n_stroke_ends][0] = dl > 0 ? dx / dl : 0;
        g->stroke_dirs[g->n_stroke_ends][1] = dl > 0 ? dy / dl : 0;
        g->n_stroke_ends++;
    }
}

tm_guess_status_t tm_guess_begin(tm_guess_t *g, const tm_doc_t *doc, uint32_t frame_index,
                                 const float (*prior)[2])
{
    if (!g || !doc || frame_index >= tm_doc_frame_count(doc)) return TM_GUESS_BAD_ARG;
    const tm_frame_t *f = tm_doc_frame_at_c(doc, frame_index);
    float bb[4] = { 1e30f, 1e30f, -1e30f, -1e30f };
    int any = 0;
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(doc, f->strokes[i]);
        if (!s) continue;
        const tm_sample_t *p = tm_doc_stroke_samples(doc, s);
        for (uint32_t k = 0; k < s->n_samples; k++) {
            if (p[k].x < bb[0]) bb[0] = p[k].x;
            if (p[k].y < bb[1]) bb[1] = p[k].y;
            if (p[k].x > bb[2]) bb[2] = p[k].x;
            if (p[k].y > bb[3]) bb[3] = p[k].y;
            any = 1;
        }
    }
    if (!any) {
        float full[4] = { 0, 0, TM_DOC_SIZE, TM_DOC_SIZE };
        memcpy(g->bbox, full, sizeof full);
        begin_common(g, prior);
        g->status = TM_GUESS_EMPTY;
        g->stage = ST_DONE;
        return g->status;
    }
    grid_setup(g, bb, 1.0f);
    g->n_stroke_ends = 0;
    g->n_stroke_pts = 0;
    for (uint32_t i = 0; i < f->n; i++) {
        const tm_stroke_t *s = tm_doc_stroke_c(doc, f->strokes[i]);
        if (!s || !s->n_samples) continue;
        const tm_sample_t *p = tm_doc_stroke_samples(doc, s);
        if (g->n_stroke_ends + 2 <= TM_GUESS_MAX_STROKE_ENDS && g->n_stroke_pts + 2 <= TM_GUESS_MAX_STROKE_PTS)
            keep_stroke(g, p, s->n_samples);
        if (s->n_samples == 1) ink_point(g, p[0].x, p[0].y);
        for (uint32_t k = 0; k + 1 < s->n_samples; k++) ink_segment(g, p[k].x, p[k].y, p[k + 1].x, p[k + 1].y);
    }
    begin_common(g, prior);
    return TM_GUESS_OK;
}

tm_guess_status_t tm_guess_begin_image(tm_guess_t *g, const uint8_t *grey, int size,
                                       const float (*prior)[2])
{
    if (!g || !grey || size < 8) return TM_GUESS_BAD_ARG;
    float px = TM_DOC_SIZE / (float)size;
    float bb[4] = { 1e30f, 1e30f, -1e30f, -1e30f };
    for (int y = 0; y < size; y++)
        for (int x = 0; x < size; x++)
            if (grey[y * size + x] < 128) {
                float fx = ((float)x + 0.5f) * px, fy = ((float)y + 0.5f) * px;
                if (fx < bb[0]) bb[0] = fx;
                if (fy < bb[1]) bb[1] = fy;
                if (fx > bb[2]) bb[2] = fx;
                if (fy > bb[3]) bb[3] = fy;
            }
    if (bb[0] > bb[2]) {
        float full[4] = { 0, 0, TM_DOC_SIZE, TM_DOC_SIZE };
        memcpy(g->bbox, full, sizeof full);
        begin_common(g, prior);
        g->status = TM_GUESS_EMPTY;
        g->stage = ST_DONE;
        return g->status;
    }
    /* a cell never smaller than a pixel, so lines stay connected */
    grid_setup(g, bb, px);
    g->n_stroke_ends = 0;
    g->n_stroke_pts = 0;
    for (int y = 0; y < size; y++)
        for (int x = 0; x < size; x++)
            if (grey[y * size + x] < 128) ink_point(g, ((float)x + 0.5f) * px, ((float)y + 0.5f) * px);
    begin_common(g, prior);
    return TM_GUESS_OK;
}

/* ---- morphology ----------------------------------------------------------------- */
/* dst = src (or its complement) dilated by a (2r+1)² square, separably:
 * a running count along rows into tmp, then along columns. */
static void dilate(tm_guess_t *g, const uint8_t *src, int invert, uint8_t *dst, int r)
{
    const int W = g->gw, H = g->gh, S = TM_GUESS_GRID;
    /* outside the grid is background: present in the complement */
#define VAL_ROW(x) ((x) >= 0 && (x) < W ? row[x] ^ invert : invert)
    for (int y = 0; y < H; y++) {
        const uint8_t *row = src + y * S;
        int cnt = 0;
        for (int k = -r; k < r; k++) cnt += VAL_ROW(k);
        for (int x = 0; x < W; x++) {
            cnt += VAL_ROW(x + r);
            g->tmp[y * S + x] = cnt > 0;
            cnt -= VAL_ROW(x - r);
        }
    }
#undef VAL_ROW
#define VAL_COL(y) ((y) >= 0 && (y) < H ? g->tmp[(y) * S + x] : invert)
    for (int x = 0; x < W; x++) {
        int cnt = 0;
        for (int k = -r; k < r; k++) cnt += VAL_COL(k);
        for (int y = 0; y < H; y++) {
            cnt += VAL_COL(y + r);
            dst[y * S + x] = cnt > 0;
            cnt -= VAL_COL(y - r);
        }
    }
#undef VAL_COL
}

/* Marks in g->mark the background of g->mask reached from the grid's
 * edge (4-connected); the rest of the background is holes. */
static void flood_outside(tm_guess_t *g)
{
    const int W = g->gw, H = g->gh, S = TM_GUESS_GRID;
    memset(g->mark, 0, sizeof g->mark);
    uint32_t n = 0, head = 0;
    for (int x = 0; x < W; x++) {
        g->list[n++] = (uint16_t)x;
        g->list[n++] = (uint16_t)((H - 1) * S + x);
    }
    for (int y = 1; y < H - 1; y++) {
        g->list[n++] = (uint16_t)(y * S);
        g->list[n++] = (uint16_t)(y * S + W - 1);
    }
    for (uint32_t i = 0; i < n; i++) g->mark[g->list[i]] = 1;
    while (head < n) {
        int c = g->list[head++], x = c % S, y = c / S;
        const int nb[4] = { c - 1, c + 1, c - S, c + S };
        const int ok[4] = { x > 0, x < W - 1, y > 0, y < H - 1 };
        for (int k = 0; k < 4; k++)
            if (ok[k] && !g->mark[nb[k]] && !g->mask[nb[k]]) {
                g->mark[nb[k]] = 1;
                g->list[n++] = (uint16_t)nb[k];
            }
    }
}

/* mask = ink closed by radius r with its holes filled: dilate, fill every
 * background region not reached from the grid's edge, erode.  Loops whose
 * gap a closing of radius r does not bridge (a head circle left open by
 * up to 6 cells) are filled too: the holes of the ink dilated by 3 cells,
 * grown back by 3, join the mask, which merges no nearby strokes. */
#define HOLE_RADIUS 3

/* The loops of the ink dilated by HOLE_RADIUS, grown back: into the
 * distance array as scratch (the distances come later).  Aarch64: about
 * 190 instructions a cell. */
static void find_holes(tm_guess_t *g)
{
    const int H = g->gh, S = TM_GUESS_GRID;
    uint8_t *holes = (uint8_t *)g->dt;
    dilate(g, g->ink, 0, g->mask, HOLE_RADIUS);
    flood_outside(g);
    for (int c = 0; c < S * H; c++) g->mark[c] = (uint8_t)(!g->mark[c] && !g->mask[c]);
    dilate(g, g->mark, 0, holes, HOLE_RADIUS);
    g->units += (uint32_t)(g->gw * H) * 190u / 1000u + 1u;
}

static void close_fill(tm_guess_t *g, int r)
{
    const int W = g->gw, H = g->gh, S = TM_GUESS_GRID, rh = HOLE_RADIUS;
    const uint8_t *holes = (const uint8_t *)g->dt;
    dilate(g, g->ink, 0, g->mask, r);
    flood_outside(g);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int c = y * S + x;
            if (!g->mark[c]) g->mask[c] = 1;
        }
    /* erode: the complement dilated, complemented */
    memcpy(g->mark, g->mask, sizeof g->mark);
    dilate(g, g->mark, 1, g->mask, r);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int c = y * S + x;
            g->mask[c] = (uint8_t)(!g->mask[c] || g->ink[c] || (r < rh && holes[c]));
        }
    g->units += (uint32_t)(W * H) * 175u / 1000u + 1u;   /* aarch64 */
}

/* Chamfer 3-4 distance to the background (3 per cell). */
static void distance(tm_guess_t *g)
{
    const int W = g->gw, H = g->gh, S = TM_GUESS_GRID;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int c = y * S + x;
            if (!g->mask[c] || x == 0 || y == 0 || x == W - 1 || y == H - 1) { g->dt[c] = 0; continue; }
            int d = g->dt[c - 1] + 3;
            if (g->dt[c - S - 1] + 4 < d) d = g->dt[c - S - 1] + 4;
            if (g->dt[c - S] + 3 < d) d = g->dt[c - S] + 3;
            if (g->dt[c - S + 1] + 4 < d) d = g->dt[c - S + 1] + 4;
            g->dt[c] = (uint16_t)d;
        }
    for (int y = H - 2; y >= 1; y--)
        for (int x = W - 2; x >= 1; x--) {
            int c = y * S + x;
            if (!g->dt[c]) continue;
            int d = g->dt[c];
            if (g->dt[c + 1] + 3 < d) d = g->dt[c + 1] + 3;
            if (g->dt[c + S + 1] + 4 < d) d = g->dt[c + S + 1] + 4;
            if (g->dt[c + S] + 3 < d) d = g->dt[c + S] + 3;
            if (g->dt[c + S - 1] + 4 < d) d = g->dt[c + S - 1] + 4;
            g->dt[c] = (uint16_t)d;
        }
    /* the thinning's first candidates: the cells on the mask's border
     * (a cell with all eight neighbours is never deleted; it becomes a
     * candidate when a neighbour goes) */
    g->n_list = 0;
    memset(g->mark, 0, sizeof g->mark);
    for (int y = 1; y < H - 1; y++)
        for (int x = 1; x < W - 1; x++) {
            int c = y * S + x;
            if (g->mask[c] && tm_guess_neighbours(g->mask, c) != 0xffu) g->list[g->n_list++] = (uint16_t)c;
        }
    g->units += (uint32_t)(W * H) * 60u / 1000u + 1u;
}

/* The 8 neighbours of c as bits, P2 (north) first, clockwise. */
unsigned tm_guess_neighbours(const uint8_t *m, int c)
{
    const int S = TM_GUESS_GRID;
    return (unsigned)m[c - S] | (unsigned)m[c - S + 1] << 1 | (unsigned)m[c + 1] << 2 |
           (unsigned)m[c + S + 1] << 3 | (unsigned)m[c + S] << 4 | (unsigned)m[c + S - 1] << 5 |
           (unsigned)m[c - 1] << 6 | (unsigned)m[c - S - 1] << 7;
}

/* 0→1 transitions round the neighbourhood. */
int tm_guess_transitions(unsigned nb)
{
    int a = 0;
    for (int k = 0; k < 8; k++)
        if (!((nb >> k) & 1u) && ((nb >> ((k + 1) & 7)) & 1u)) a++;
    return a;
}

/* One Zhang–Suen pass (both sub-iterations) over the on cells; sets
 * g->changed. */
static void thin_pass(tm_guess_t *g)
{
    static const int off[8] = { -S_GRID, -S_GRID + 1, 1, S_GRID + 1, S_GRID, S_GRID - 1, -1, -S_GRID - 1 };
    g->changed = 0;
    uint32_t tested = 0;
    for (int sub = 0; sub < 2; sub++) {
        uint32_t n_del = 0;
        tested += g->n_list;
        for (uint32_t i = 0; i < g->n_list; i++) {
            int c = g->list[i];
            unsigned nb = tm_guess_neighbours(g->mask, c);
            int b = __builtin_popcount(nb);
            /* b == 2 with one run is the tip of a stair-stepped line:
             * plain Zhang–Suen would eat such a line from its end */
            if (b < 3 || b > 6 || tm_guess_transitions(nb) != 1) continue;
            unsigned p2 = nb & 1u, p4 = (nb >> 2) & 1u, p6 = (nb >> 4) & 1u, p8 = (nb >> 6) & 1u;
            if (sub == 0 ? (p2 & p4 & p6) || (p4 & p6 & p8) : (p2 & p4 & p8) || (p2 & p6 & p8)) continue;
            /* the top-left cell of a lone 2×2 block stays: Zhang–Suen
             * would delete all four (a filled circle thinned away) */
            if (nb == 0x1cu) continue;
            g->tmp[c] = 1;
            n_del++;
        }
        if (!n_del) continue;
        /* next candidates: the ones left, and the neighbours of the
         * deleted ones (in hops, deduplicated with mark) */
        uint32_t k = 0;
        for (uint32_t i = 0; i < g->n_list; i++) {
            int c = g->list[i];
            if (g->tmp[c]) g->mask[c] = 0;
            else if (!g->mark[c]) { g->mark[c] = 1; g->hops[k++] = (uint16_t)c; }
        }
        for (uint32_t i = 0; i < g->n_list; i++) {
            int c = g->list[i];
            if (!g->tmp[c]) continue;
            g->tmp[c] = 0;
            for (int q = 0; q < 8; q++) {
                int d = c + off[q];
                if (g->mask[d] && !g->mark[d]) { g->mark[d] = 1; g->hops[k++] = (uint16_t)d; }
            }
        }
        for (uint32_t i = 0; i < k; i++) {
            g->list[i] = g->hops[i];
            g->mark[g->hops[i]] = 0;
        }
        g->n_list = k;
        g->changed = 1;
    }
    g->units += tested * 150u / 1000u + 1u;
}

/* ---- the work queue -------------------------------------------------------------- */
static void choose(tm_guess_t *g)
{
    const tm_guess_fit_t *a = &g->fit[0], *b = &g->fit[1];
    /* the large closing is an outline reading: kept when it merges pairs
     * of edges (its axis much shorter: two edges a limb become one line)
     * and still finds the limbs (on a stick figure with limbs close
     * together it merges limbs instead), when it removes the loose ends
     * open outline edges leave, or when it finds more limbs (merging can
     * only lose limbs of a stick figure) */
    int la = a->arms_found + a->legs_found, lb = b->arms_found + b->legs_found;
    int use_b = b->ok && (!a->ok || ((float)b->axis < 0.72f * (float)a->axis && lb >= la - 1) ||
                          a->ends >= b->ends + 4 || la < lb - 1 || (la < lb && b->head_blob));
    const tm_guess_fit_t *f = use_b ? b : a;
    g->outline = use_b;
    g->left_on_right = f->left_on_right;
    if (!f->ok) {
        memcpy(g->joints, g->prior, sizeof g->joints);
        memset(g->guessed, 1, sizeof g->guessed);
        g->status = TM_GUESS_NO_FIGURE;
        return;
    }
    memcpy(g->joints, f->joints, sizeof g->joints);
    memcpy(g->guessed, f->guessed, sizeof g->guessed);
    g->status = TM_GUESS_OK;
    for (int j = 0; j < TM_JOINT_COUNT; j++)
        if (g->guessed[j]) g->status = TM_GUESS_PARTIAL;
}

static void run_item(tm_guess_t *g)
{
    if (g->stage == ST_CHOOSE) { choose(g); g->stage = ST_DONE; return; }
    int k = g->stage / ST_PER_PASS;
    switch (g->stage % ST_PER_PASS) {
    case ST_HOLES:
        if (g->radius[k] < HOLE_RADIUS) find_holes(g);
        g->stage++;
        break;
    case ST_CLOSE: close_fill(g, g->radius[k]); g->stage++; break;
    case ST_DT: distance(g); g->pass = 0; g->stage++; break;
    case ST_THIN: {
        uint32_t u0 = g->units;
        memset(g->tmp, 0, sizeof g->tmp);   /* deletion flags */
        do {
            thin_pass(g);
            g->pass++;
        } while (g->changed && g->units - u0 < TM_GUESS_ITEM_MAX_UNITS / 3 && g->pass < 200);
        if (!g->changed || g->pass >= 200) g->stage++;
        break;
    }
    case ST_FIT: tm_guess_fit(g, k); g->stage++; break;
    }
}

/* What the next work item will cost at most, in units (the same
 * estimates the items add when they run). */
static uint32_t next_item_units(const tm_guess_t *g)
{
    uint32_t cells = (uint32_t)(g->gw * g->gh);
    if (g->stage >= ST_CHOOSE) return 1;
    switch (g->stage % ST_PER_PASS) {
    case ST_HOLES: return g->radius[g->stage / ST_PER_PASS] < HOLE_RADIUS ? cells * 190u / 1000u + 1u : 0;
    case ST_CLOSE: return cells * 175u / 1000u + 1u;
    case ST_DT: return cells * 60u / 1000u + 1u;
    case ST_THIN: return TM_GUESS_ITEM_MAX_UNITS / 3 + g->n_list * 300u / 1000u + 1u;
    /* the fit: its axis work, and joining the axis' pieces and reading
     * limbs back from strokes, which the axis alone does not tell
     * (measured: up to 1.5 M instructions on the visitor figures) */
    default: return g->n_list * 600u / 1000u + 200u + 1500u;
    }
}

int tm_guess_step(tm_guess_t *g, uint32_t budget_units)
{
    if (!g) return 1;
    if (g->stage >= ST_DONE) return 1;
    g->units = 0;
    g->slices++;
    do run_item(g);
    while (g->stage < ST_DONE && g->units + next_item_units(g) <= budget_units);
    if (g->units > g->max_slice_units) g->max_slice_units = g->units;
    return g->stage >= ST_DONE;
}

/* ---- the result ------------------------------------------------------------------- */
static const struct { const char *name; int first, n; } groups[] = {
    { "the head and trunk", TM_JOINT_ROOT, 4 },  { "the left arm", TM_JOINT_L_SHOULDER, 3 },
    { "the right arm", TM_JOINT_R_SHOULDER, 3 }, { "the left leg", TM_JOINT_L_HIP, 3 },
    { "the right leg", TM_JOINT_R_HIP, 3 },
};

tm_guess_status_t tm_guess_result(const tm_guess_t *g, tm_sketch_skeleton_t *out, char *msg,
                                  size_t msg_size)
{
    if (!g || !out) return TM_GUESS_BAD_ARG;
    for (int j = 0; j < TM_JOINT_COUNT; j++) {
        out->joints[j][0] = g->joints[j][0];
        out->joints[j][1] = g->joints[j][1];
        out->placed[j] = 1;
    }
    if (!msg || !msg_size) return g->status;
    switch (g->status) {
    case TM_GUESS_EMPTY: snprintf(msg, msg_size, "Draw a figure first, then press Guess skeleton."); break;
    case TM_GUESS_NO_FIGURE:
        snprintf(msg, msg_size, "No figure was found in the drawing: the whole skeleton is a guess, "
                                "drag the joints onto your drawing.");
        break;
    case TM_GUESS_PARTIAL: {
        char names[160] = "";
        int n = 0, total = 0;
        for (size_t i = 0; i < sizeof groups / sizeof groups[0]; i++) {
            int any = 0;
            for (int j = groups[i].first; j < groups[i].first + groups[i].n; j++) any |= g->guessed[j];
            if (any) total++;
        }
        for (size_t i = 0; i < sizeof groups / sizeof groups[0]; i++) {
            int any = 0;
            for (int j = groups[i].first; j < groups[i].first + groups[i].n; j++) any |= g->guessed[j];
            if (!any) continue;
            size_t len = strlen(names);
            snprintf(names + len, sizeof names - len, "%s%s", n == 0 ? "" : n == total - 1 ? " and " : ", ",
                     groups[i].name);
            n++;
        }
        names[0] = (char)(names[0] - 'a' + 'A');
        snprintf(msg, msg_size, "%s %s not found in the drawing: %s placed from the %s, drag %s onto it.",
                 names, total > 1 ? "were" : "was", total > 1 ? "they are guesses" : "it is a guess",
                 g->has_prior ? "hint" : "usual proportions", total > 1 ? "them" : "it");
        break;
    }
    default:
        snprintf(msg, msg_size, "The skeleton is fitted to your drawing: drag any joint that is off.");
        break;
    }
    return g->status;
}

tm_guess_status_t tm_guess_skeleton(const tm_doc_t *doc, uint32_t frame_index,
                                    const float (*prior)[2], tm_guess_t *scratch,
                                    tm_sketch_skeleton_t *out, char *msg, size_t msg_size)
{
    if (!scratch || !out) return TM_GUESS_BAD_ARG;
    tm_guess_status_t st = tm_guess_begin(scratch, doc, frame_index, prior);
    if (st == TM_GUESS_BAD_ARG) return st;
    while (!tm_guess_step(scratch, TM_GUESS_SLICE_UNITS)) {}
    return tm_guess_result(scratch, out, msg, msg_size);
}
