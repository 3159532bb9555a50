/* guess_axis.c — the skeleton guess, axis side: the thinned mask of
 * guess.c as a graph.  Its pieces are joined into one tree, its ends found,
 * short forks told from limbs, round blobs found; the tree rooted at a
 * cell with path lengths and the longest path below every cell.  Used by
 * guess_fit.c.  No allocation; libm only. */
#include <math.h>
#include <string.h>

#include "guess_internal.h"

#define S TM_GUESS_GRID
#define MAX_COMPONENTS 250
#define MAX_LINKED 16

void tm_guess_cell_pos(const tm_guess_t *g, int c, float p[2])
{
    p[0] = g->ox + ((float)(c % S) + 0.5f) * g->cell;
    p[1] = g->oy + ((float)(c / S) + 0.5f) * g->cell;
}

float tm_guess_dist(const float a[2], const float b[2])
{
    float dx = a[0] - b[0], dy = a[1] - b[1];
    return sqrtf(dx * dx + dy * dy);
}

void tm_guess_collect(tm_guess_t *g)
{
    g->n_list = 0;
    for (int y = 1; y < g->gh - 1; y++)
        for (int x = 1; x < g->gw - 1; x++)
            if (g->mask[y * S + x]) g->list[g->n_list++] = (uint16_t)(y * S + x);
}

static void draw_line(tm_guess_t *g, int a, int b)
{
    int x0 = a % S, y0 = a / S, x1 = b % S, y1 = b / S;
    int dx = x1 > x0 ? x1 - x0 : x0 - x1, dy = y1 > y0 ? y1 - y0 : y0 - y1;
    int n = dx > dy ? dx : dy;
    for (int i = 0; i <= n; i++) {
        int x = n ? x0 + (x1 - x0) * i / n : x0, y = n ? y0 + (y1 - y0) * i / n : y0;
        g->mask[y * S + x] = 1;
        g->mark[y * S + x] = 1;
    }
}

/* Labels the axis' pieces, drops specks, and joins every other piece to
 * the largest by a straight line between their nearest cells (a head
 * drawn apart from the body, a gap in a stroke). */
void tm_guess_link(tm_guess_t *g)
{
    int size[MAX_COMPONENTS + 1] = { 0 }, maxdt[MAX_COMPONENTS + 1] = { 0 };
    int n_comp = 0;
    memset(g->mark, 0, sizeof g->mark);
    for (uint32_t i = 0; i < g->n_list; i++) {
        int c0 = g->list[i];
        if (g->mark[c0]) continue;
        if (n_comp == MAX_COMPONENTS) { g->mask[c0] = 0; continue; }
        int l = ++n_comp;
        uint32_t head = 0, n = 0;
        g->hops[n++] = (uint16_t)c0;
        g->mark[c0] = (uint8_t)l;
        while (head < n) {
            int c = g->hops[head++];
            size[l]++;
            if (g->dt[c] > maxdt[l]) maxdt[l] = g->dt[c];
            static const int off[8] = { -S, -S + 1, 1, S + 1, S, S - 1, -1, -S - 1 };
            for (int k = 0; k < 8; k++) {
                int q = c + off[k];
                if (g->mask[q] && !g->mark[q]) { g->mark[q] = (uint8_t)l; g->hops[n++] = (uint16_t)q; }
            }
        }
    }
    int main_l = 1;
    for (int l = 2; l <= n_comp; l++)
        if (size[l] > size[main_l]) main_l = l;
    /* keep pieces of 4 cells or blobs (a thinned filled circle is a dot) */
    uint8_t state[MAX_COMPONENTS + 1];   /* 0 drop, 1 pending, 2 joined */
    int pending = 0;
    for (int l = 1; l <= n_comp; l++) {
        state[l] = l == main_l ? 2 : (size[l] >= 4 || maxdt[l] >= 6) && pending < MAX_LINKED ? 1 : 0;
        pending += state[l] == 1;
    }
    for (uint32_t i = 0; i < g->n_list; i++)
        if (!state[g->mark[g->list[i]]]) g->mask[g->list[i]] = 0;
    while (pending > 0) {
        /* the joined cells, then the pending ones (the pairs between
         * them are the search) */
        uint32_t nm = 0, np = 0;
        for (uint32_t i = 0; i < g->n_list; i++)
            if (g->mask[g->list[i]] && state[g->mark[g->list[i]]] == 2) g->hops[nm++] = g->list[i];
        for (uint32_t i = 0; i < g->n_list; i++)
            if (g->mask[g->list[i]] && state[g->mark[g->list[i]]] == 1) g->hops[nm + np++] = g->list[i];
        long best = -1;
        int ba = -1, bb = -1;
        for (uint32_t i = nm; i < nm + np; i++) {
            int a = g->hops[i], ax = a % S, ay = a / S;
            for (uint32_t j = 0; j < nm; j++) {
                int b = g->hops[j];
                long dx = ax - b % S, dy = ay - b / S, d = dx * dx + dy * dy;
                if (best < 0 || d < best) { best = d; ba = a; bb = b; }
            }
        }
        if (ba < 0) break;
        int l = g->mark[ba];
        for (uint32_t i = 0; i < g->n_list; i++)
            if (g->mark[g->list[i]] == l) g->mark[g->list[i]] = (uint8_t)main_l;
        state[l] = 2;
        pending--;
        draw_line(g, ba, bb);
        g->units += (uint32_t)((uint64_t)nm * np * 12u / 1000u) + g->n_list * 20u / 1000u;   /* aarch64 */
    }
    tm_guess_collect(g);
}

/* Ends of the axis: cells with one neighbour, or two touching ones. */
void tm_guess_find_ends(tm_guess_t *g)
{
    g->n_ends = 0;
    for (uint32_t i = 0; i < g->n_list && g->n_ends < TM_GUESS_MAX_ENDS; i++) {
        int c = g->list[i];
        unsigned nb = tm_guess_neighbours(g->mask, c);
        int b = __builtin_popcount(nb);
        if (!(b == 0 || (b <= 2 && tm_guess_transitions(nb) == 1))) continue;
        int dup = 0;
        for (int k = 0; k < g->n_ends; k++) {
            int e = g->ends[k], dx = e % S - c % S, dy = e / S - c / S;
            if (dx >= -1 && dx <= 1 && dy >= -1 && dy <= 1) dup = 1;
        }
        if (!dup) g->ends[g->n_ends++] = (uint16_t)c;
    }
}

/* The largest distance value within path length lim of cell e, and the
 * cell holding it (a local search along the axis). */
int tm_guess_blob_near(tm_guess_t *g, int e, float lim, int *at)
{
    float *d = &g->path[0][0];
    uint32_t n = 0, head = 0;
    g->pcell[n] = (uint16_t)e;
    d[n++] = 0;
    g->tmp[e] = 1;
    int best = g->dt[e];
    *at = e;
    static const int off[8] = { -S, 1, S, -1, -S + 1, S + 1, S - 1, -S - 1 };
    while (head < n) {
        int c = g->pcell[head];
        float dc = d[head++];
        for (int k = 0; k < 8; k++) {
            int q = c + off[k];
            float dq = dc + (k < 4 ? 1.0f : 1.4142f);
            if (!g->mask[q] || g->tmp[q] || dq > lim || n >= TM_GUESS_MAX_PATH) continue;
            g->tmp[q] = 1;
            g->pcell[n] = (uint16_t)q;
            d[n++] = dq;
            if (g->dt[q] > best) { best = g->dt[q]; *at = q; }
        }
    }
    for (uint32_t i = 0; i < n; i++) g->tmp[g->pcell[i]] = 0;
    return best;
}

/* 1 when cell c is the centre of a round blob: along the axis, every
 * cell between 1.25 and 1.6 radii away is well outside it (a head circle
 * that strokes cross; a torso is longer than it is wide and fails). */
int tm_guess_round_blob(tm_guess_t *g, int c)
{
    float *d = &g->path[0][0], r = (float)g->dt[c] / 3.0f, lim = 1.6f * r;
    uint32_t n = 0, head = 0;
    int round = 1;
    g->pcell[n] = (uint16_t)c;
    d[n++] = 0;
    g->tmp[c] = 1;
    static const int off[8] = { -S, 1, S, -1, -S + 1, S + 1, S - 1, -S - 1 };
    while (head < n) {
        int q0 = g->pcell[head];
        float dc = d[head++];
        if (dc >= 1.25f * r && g->dt[q0] * 10 >= g->dt[c] * 6) round = 0;
        for (int k = 0; k < 8; k++) {
            int q = q0 + off[k];
            float dq = dc + (k < 4 ? 1.0f : 1.4142f);
            if (!g->mask[q] || g->tmp[q] || dq > lim || n >= TM_GUESS_MAX_PATH) continue;
            g->tmp[q] = 1;
            g->pcell[n] = (uint16_t)q;
            d[n++] = dq;
        }
    }
    for (uint32_t i = 0; i < n; i++) g->tmp[g->pcell[i]] = 0;
    return round;
}

/* The tree of the axis rooted at cell r: parents, hop counts, path
 * lengths, BFS order in list, and the longest paths below each cell. */
void tm_guess_build_tree(tm_guess_t *g, int r)
{
    memset(g->mark, 0, sizeof g->mark);
    uint32_t n = 0, head = 0;
    g->list[n++] = (uint16_t)r;
    g->mark[r] = 1;
    g->par[r] = -1;
    g->hops[r] = 0;
    g->dist[r] = 0;
    static const int off[8] = { -S, 1, S, -1, -S + 1, S + 1, S - 1, -S - 1 };
    while (head < n) {
        int c = g->list[head++];
        for (int k = 0; k < 8; k++) {
            int q = c + off[k];
            if (!g->mask[q] || g->mark[q]) continue;
            g->mark[q] = 1;
            g->par[q] = (int16_t)c;
            g->hops[q] = (uint16_t)(g->hops[c] + 1);
            g->dist[q] = g->dist[c] + (k < 4 ? 1.0f : 1.4142f);
            g->list[n++] = (uint16_t)q;
        }
    }
    g->n_list = n;
    for (uint32_t i = 0; i < n; i++) {
        int c = g->list[i];
        g->reach[c] = g->reach2[c] = 0;
        g->reach_child[c] = -1;
    }
    for (uint32_t i = n - 1; i >= 1; i--) {
        int c = g->list[i], p = g->par[c];
        float v = g->reach[c] + g->dist[c] - g->dist[p];
        if (v > g->reach[p]) { g->reach2[p] = g->reach[p]; g->reach[p] = v; g->reach_child[p] = (int16_t)c; }
        else if (v > g->reach2[p]) g->reach2[p] = v;
    }
    g->units += n * 60u / 1000u + 1u;
}

int tm_guess_lca(const tm_guess_t *g, int a, int b)
{
    while (g->hops[a] > g->hops[b]) a = g->par[a];
    while (g->hops[b] > g->hops[a]) b = g->par[b];
    while (a != b) { a = g->par[a]; b = g->par[b]; }
    return a;
}

/* 1 when end e is a short fork of a longer branch (a spur of thinning, a
 * finger): its branch is shorter than thr and another branch at the fork
 * reaches at least as far.  Of two equal forks the first is dropped. */
int tm_guess_is_spur(tm_guess_t *g, int e, float thr)
{
    int prev = e, a = g->par[e];
    float other = 0;
    while (a >= 0) {
        other = g->reach_child[a] == prev ? g->reach2[a] : g->reach[a];
        if (other >= 2.0f) break;
        prev = a;
        a = g->par[a];
    }
    if (a < 0) return 0;
    float len = g->dist[e] - g->dist[a];
    if (len >= thr) return 0;
    if (other > len + 1e-3f) return 1;
    if (other < len - 1e-3f) return 0;
    if (g->tmp[a]) return 0;
    g->tmp[a] = 1;
    return 1;
}

/* Cells from e up to (and with) cell stop, e first; returns the count. */
int tm_guess_path_up(tm_guess_t *g, int e, int stop)
{
    int n = 0;
    for (int c = e; c >= 0 && n < TM_GUESS_MAX_PATH; c = g->par[c]) {
        g->pcell[n] = (uint16_t)c;
        tm_guess_cell_pos(g, c, g->path[n]);
        n++;
        if (c == stop) break;
    }
    return n;
}
