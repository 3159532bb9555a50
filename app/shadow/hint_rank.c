/* hint_rank.c — the static hint's ranking and rescoring (design §4.1).
 * The occupied vote slots (or, after a stroke, only the hot list of slots
 * near the top) stream through a heap that keeps the best images by their
 * best bin; the best TM_STATIC_HINT_CANDIDATES are then rescored exactly from the
 * database's patch sketches (which counts the stop-listed lists too) and
 * the best TM_STATIC_HINT_TOP of those go on to alignment.
 *
 * Depends on hintdb (patch sketches) and minhash. */
#include "hint_internal.h"

#include <stdlib.h>
#include <string.h>

/* ---- phase: rank --------------------------------------------------------------- */

/* Total order of candidate (score, image, bin): higher score first, then the
 * lower image id, then the lower bin. */
static int match_better(int32_t s, uint32_t img, int bin, const tm_static_hint_match_t *m)
{
    if (s != m->score) return s > m->score;
    if (img != m->image) return img < m->image;
    return bin < ((m->ty + 240) / TM_STATIC_HINT_BIN_PX) * NB + (m->tx + 240) / TM_STATIC_HINT_BIN_PX;
}

static void match_set(tm_static_hint_match_t *m, uint32_t img, int32_t s, int bin)
{
    memset(m, 0, sizeof *m);
    m->image = img;
    m->score = s;
    m->tx = (bin % NB) * TM_STATIC_HINT_BIN_PX - 240;
    m->ty = (bin / NB) * TM_STATIC_HINT_BIN_PX - 240;
}

static int match_bin(const tm_static_hint_match_t *m)
{
    return ((m->ty + 240) / TM_STATIC_HINT_BIN_PX) * NB + (m->tx + 240) / TM_STATIC_HINT_BIN_PX;
}

/* The streaming top n_keep of distinct images by their best bin: a heap,
 * worst at the root, of (score, vote key) — the key orders ties as
 * match_better does (lower image, then lower bin) — and an image → heap
 * position map (linear probing, backward-shift deletion), so an offer
 * costs one compare with the root in the common case and O(log K)
 * otherwise, whatever K. */
static inline int rk_worse(int32_t sa, uint32_t ka, int32_t sb, uint32_t kb)
{
    return sa != sb ? sa < sb : ka > kb;
}

static inline uint32_t rmap_home(uint32_t img) { return (img * 0x9E3779B1u) >> (32 - TM_STATIC_HINT_RMAP_BITS); }

static int rmap_find(const tm_static_hint_t *h, uint32_t img)
{
    const uint32_t mask = (1u << TM_STATIC_HINT_RMAP_BITS) - 1;
    for (uint32_t s = rmap_home(img);; s = (s + 1) & mask) {
        if (h->rank_map_image[s] == img + 1) return (int)s;
        if (!h->rank_map_image[s]) return -1;
    }
}

static uint32_t rmap_insert(tm_static_hint_t *h, uint32_t img, uint32_t pos)
{
    const uint32_t mask = (1u << TM_STATIC_HINT_RMAP_BITS) - 1;
    uint32_t s = rmap_home(img);
    while (h->rank_map_image[s]) s = (s + 1) & mask;
    h->rank_map_image[s] = img + 1;
    h->rank_map_pos[s] = (uint16_t)pos;
    return s;
}

static void rmap_delete(tm_static_hint_t *h, uint32_t s)
{
    const uint32_t mask = (1u << TM_STATIC_HINT_RMAP_BITS) - 1;
    uint32_t j = s;
    for (;;) {
        j = (j + 1) & mask;
        if (!h->rank_map_image[j]) break;
        uint32_t home = rmap_home(h->rank_map_image[j] - 1);
        /* j's entry may move back to s unless its home lies in (s, j] */
        if (((j - home) & mask) < ((j - s) & mask)) continue;
        h->rank_map_image[s] = h->rank_map_image[j];
        h->rank_map_pos[s] = h->rank_map_pos[j];
        h->rank_heap[h->rank_map_pos[s]].map_slot = (uint16_t)s;
        s = j;
    }
    h->rank_map_image[s] = 0;
}

static inline void rheap_put(tm_static_hint_t *h, uint32_t i, tm_static_hint_rk_t e)
{
    h->rank_heap[i] = e;
    h->rank_map_pos[e.map_slot] = (uint16_t)i;
}

static void rheap_up(tm_static_hint_t *h, uint32_t i)
{
    tm_static_hint_rk_t e = h->rank_heap[i];
    while (i > 0) {
        uint32_t p = (i - 1) / 2;
        if (!rk_worse(e.score, e.key, h->rank_heap[p].score, h->rank_heap[p].key)) break;
        rheap_put(h, i, h->rank_heap[p]);
        i = p;
    }
    rheap_put(h, i, e);
}

static void rheap_down(tm_static_hint_t *h, uint32_t i)
{
    const uint32_t n = (uint32_t)h->n_rank_heap;
    tm_static_hint_rk_t e = h->rank_heap[i];
    for (;;) {
        uint32_t c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n && rk_worse(h->rank_heap[c + 1].score, h->rank_heap[c + 1].key, h->rank_heap[c].score, h->rank_heap[c].key)) c++;
        if (!rk_worse(h->rank_heap[c].score, h->rank_heap[c].key, e.score, e.key)) break;
        rheap_put(h, i, h->rank_heap[c]);
        i = c;
    }
    rheap_put(h, i, e);
}

void hint_rank_clear(tm_static_hint_t *h)
{
    for (int i = 0; i < h->n_rank_heap; i++) h->rank_map_image[h->rank_heap[i].map_slot] = 0;
    h->n_rank_heap = 0;
    h->rank_best = 0;
}

/* Candidates for rescoring must also hold 1/TM_STATIC_HINT_CANDIDATE_SHARE of
 * the best image's votes: where votes are flat (a sparse sketch, a large
 * database), the K-th image's are noise, and this keeps the ranking, its
 * hot list and the rescoring to the images that can matter.  The set is
 * still a function of the votes alone (the best is the table's maximum). */
static inline int32_t rank_rel_floor(const tm_static_hint_t *h)
{
    return h->rescore ? (h->rank_best + TM_STATIC_HINT_CANDIDATE_SHARE - 1) / TM_STATIC_HINT_CANDIDATE_SHARE : 0;
}

/* The score an offer must reach to enter: the root's once the heap is
 * full, and the share of the best. */
static inline int32_t rank_floor(const tm_static_hint_t *h)
{
    int32_t f = h->n_rank_heap == h->n_keep ? h->rank_heap[0].score : 1, r = rank_rel_floor(h);
    return f > r ? f : r;
}

/* Offers vote slot `slot` (its value at least the floor). */
static void rank_offer(tm_static_hint_t *h, uint32_t slot)
{
    int32_t v = h->vote_slot[slot].val;
    uint32_t key = h->vote_slot[slot].key;
    if (v > h->rank_best) h->rank_best = v;
    /* an entry that does not beat the root cannot change the heap (an
     * image already in it holds a value at least the root's) */
    if (h->n_rank_heap == h->n_keep && !rk_worse(h->rank_heap[0].score, h->rank_heap[0].key, v, key)) return;
    uint32_t img = (key - 1) / (NB * NB);
    int m = rmap_find(h, img);
    if (m >= 0) {
        uint32_t i = h->rank_map_pos[m];
        if (rk_worse(h->rank_heap[i].score, h->rank_heap[i].key, v, key)) {
            h->rank_heap[i].score = v;
            h->rank_heap[i].key = key;
            rheap_down(h, i);          /* better: away from the root */
        }
        return;
    }
    if (h->n_rank_heap < h->n_keep) {
        uint32_t i = (uint32_t)h->n_rank_heap++;
        tm_static_hint_rk_t e = { v, key, (uint16_t)rmap_insert(h, img, i) };
        h->rank_heap[i] = e;
        rheap_up(h, i);
        return;
    }
    rmap_delete(h, h->rank_heap[0].map_slot);
    tm_static_hint_rk_t e = { v, key, (uint16_t)rmap_insert(h, img, 0) };
    h->rank_heap[0] = e;
    rheap_down(h, 0);
}

/* The heap's images, best first, into rank[] (heapsort: the worst goes to
 * the back), and the heap emptied. */
static void rank_take(tm_static_hint_t *h)
{
    int n = h->n_rank_heap;
    for (int i = 0; i < n; i++) h->rank_map_image[h->rank_heap[i].map_slot] = 0;
    for (int k = n - 1; k > 0; k--) {
        tm_static_hint_rk_t t = h->rank_heap[0];
        h->rank_heap[0] = h->rank_heap[k];
        h->n_rank_heap = k;
        /* sift without the map (it is cleared) */
        uint32_t i = 0;
        tm_static_hint_rk_t e = h->rank_heap[0];
        for (;;) {
            uint32_t c = 2 * i + 1;
            if (c >= (uint32_t)k) break;
            if (c + 1 < (uint32_t)k && rk_worse(h->rank_heap[c + 1].score, h->rank_heap[c + 1].key, h->rank_heap[c].score, h->rank_heap[c].key)) c++;
            if (!rk_worse(h->rank_heap[c].score, h->rank_heap[c].key, e.score, e.key)) break;
            h->rank_heap[i] = h->rank_heap[c];
            i = c;
        }
        h->rank_heap[i] = e;
        h->rank_heap[k] = t;
    }
    /* best first now; those below the final share of the best go */
    const int32_t rel = rank_rel_floor(h);
    while (n > 0 && h->rank_heap[n - 1].score < rel) n--;
    for (int i = 0; i < n; i++) {
        uint32_t k = h->rank_heap[i].key - 1;
        match_set(&h->rank[i], k / (NB * NB), h->rank_heap[i].score, (int)(k % (NB * NB)));
    }
    h->n_rank = n;
    h->n_rank_heap = 0;
    h->rank_best = 0;
}

/* The first min(n, TM_STATIC_HINT_TOP) of r, best first, by selection (the rest
 * stay in r, in any order). */
static void matches_select_top(tm_static_hint_match_t *r, int n)
{
    int k = n < TM_STATIC_HINT_TOP ? n : TM_STATIC_HINT_TOP;
    for (int i = 0; i < k; i++) {
        int b = i;
        for (int j = i + 1; j < n; j++)
            if (match_better(r[j].score, r[j].image, match_bin(&r[j]), &r[b])) b = j;
        tm_static_hint_match_t t = r[i]; r[i] = r[b]; r[b] = t;
    }
}

/* The kept matches become the top (after rescoring, when it is on). */
static void top_set(tm_static_hint_t *h)
{
    matches_select_top(h->rank, h->n_rank);
    h->n_top = h->n_rank < TM_STATIC_HINT_TOP ? h->n_rank : TM_STATIC_HINT_TOP;
    memcpy(h->top, h->rank, (size_t)h->n_top * sizeof h->top[0]);
    h->phase = TM_STATIC_HINT_PH_ALIGN_PREP;
    h->cursor = 0;
    h->sub = 0;
}

static void rank_finish(tm_static_hint_t *h)
{
    rank_take(h);
    h->stats.votes_used = h->n_vote_used;
    h->stats.hot_listed = h->hot_valid ? h->n_hot : 0;
    if (h->rescore && h->n_rank > 0) {
        h->phase = TM_STATIC_HINT_PH_RESCORE;
        h->cursor = 0;
        h->sub = 0;
        return;
    }
    top_set(h);
}

/* Items of the rank phase: sub 0 ranks the hot list (one item, exact when
 * it holds at least n_keep images: every image it misses has all its bins
 * below the threshold, i.e. below all those found); sub 1 is the full scan
 * of the occupied slots in chunks, which rebuilds the hot list with a
 * threshold of ⅔ of the K-th score found, low enough that one stroke
 * rarely pushes the K below it. */
uint32_t hint_rank_cost(const tm_static_hint_t *h)
{
    if (h->sub == 0) return 1 + h->n_hot / COST_HOT_PER;
    return COST_RANK_CHUNK;
}

/* The hot list's threshold for a K-th score s: ⅔ of it, at least 1. */
static inline int32_t hot_floor(int32_t s) { return s * 2 / 3 > 1 ? s * 2 / 3 : 1; }

void hint_rank_run(tm_static_hint_t *h)
{
    if (h->sub == 0) {
        uint32_t n = 0;
        for (uint32_t j = 0; j < h->n_hot; j++) {
            uint32_t slot = h->hot_slots[j];
            int32_t v = h->vote_slot[slot].val;
            if (v < h->hot_threshold) { h->slot_hot[slot] = 0; continue; }
            h->hot_slots[n++] = slot;
            if (v >= rank_floor(h)) rank_offer(h, slot);
        }
        h->n_hot = n;
        /* exact when every image at or above the floor has its best slot
         * listed, i.e. the floor is at least the list's threshold (a full
         * heap's root always is) */
        if (h->n_rank_heap > 0 && (h->n_rank_heap == h->n_keep || rank_rel_floor(h) >= h->hot_threshold)) {
            rank_finish(h);
            return;
        }
        hint_rank_clear(h);                 /* too few: the full scan */
        h->sub = 1;
        h->cursor = 0;
        return;
    }
    int32_t floor_score = rank_floor(h);
    /* The full scan, which also makes the new hot list in the same pass:
     * every slot at or above the threshold of the K-th score found so far
     * is listed.  That score only rises, so the list holds every slot that
     * reaches the final threshold (and some that do not, dropped at the
     * end). */
    if (h->cursor == 0) {
        hot_clear(h);
        h->hot_over = 0;
    }
    uint32_t end = (uint32_t)h->cursor + RANK_CHUNK;
    if (end > h->n_vote_used) end = h->n_vote_used;
    const uint32_t *vu = h->vote_used;
    const tm_static_hint_vslot_t *vs = h->vote_slot;
    int32_t hf = hot_floor(floor_score);
    for (uint32_t j = (uint32_t)h->cursor; j < end; j++) {
        if (j + VOTE_PREFETCH < end) __builtin_prefetch(&vs[vu[j + VOTE_PREFETCH]]);
        uint32_t slot = vu[j];
        int32_t v = vs[slot].val;
        if (v < hf) continue;
        if (h->n_hot < TM_STATIC_HINT_HOT_CAP) h->hot_slots[h->n_hot++] = slot;
        else h->hot_over = 1;
        if (v < floor_score) continue;
        rank_offer(h, slot);
        floor_score = rank_floor(h);
        hf = hot_floor(floor_score);
    }
    h->cursor = (int)end;
    if (end < h->n_vote_used) return;
    int32_t sk = rank_floor(h);
    h->hot_threshold = hot_floor(sk);
    uint32_t n = 0;
    for (uint32_t j = 0; j < h->n_hot; j++) {
        uint32_t slot = h->hot_slots[j];
        if (vs[slot].val < h->hot_threshold) continue;
        h->slot_hot[slot] = 1;
        h->hot_slots[n++] = slot;
    }
    h->n_hot = n;
    h->hot_valid = !h->hot_over;
    if (!h->hot_valid) hot_clear(h);
    rank_finish(h);
}

/* ---- phase: rescore ------------------------------------------------------------ */

/* The index votes leave out the stop-listed lists, so a candidate's votes
 * undercount it by what its common patches share with the sketch.  Each of
 * the TM_STATIC_HINT_CANDIDATES best images by index votes is therefore scored
 * again, exactly, from the database's patch sketches (hintdb.h): in the
 * bins around its best one, every query patch and the database patch at
 * that translation compare their 20 sketches, and the pair weighs
 * min(shared, cap) when it shares at least match_min, as in voting.  That
 * is the vote the bin would hold without a stop-list, for a cost that does
 * not depend on the database's size.  The top TM_STATIC_HINT_TOP by the new score
 * go on to alignment. */

/* Sketches a query patch and a database patch share (same table), compared
 * as key indices of the tables (hintdb.h: equal indices, equal values),
 * eight tables to a vector compare (NEON on the board, SSE2 on x86). */
typedef uint16_t sk8_t __attribute__((vector_size(16)));
typedef uint16_t sk4_t __attribute__((vector_size(8)));
typedef int16_t eq8_t __attribute__((vector_size(16)));
typedef int16_t eq4_t __attribute__((vector_size(8)));
static inline sk8_t sk8_load(const uint16_t *p)
{
    sk8_t v;
    memcpy(&v, p, sizeof v);
    return v;
}
static inline sk4_t sk4_load(const uint16_t *p)
{
    sk4_t v;
    memcpy(&v, p, sizeof v);
    return v;
}

_Static_assert(TM_MINHASH_N == 20, "sketches_shared is unrolled for 20 tables");
static inline uint32_t sketches_shared(const uint16_t *q, const uint16_t *d)
{
    /* −1 (all ones) where equal; three independent compares, one sum */
    eq8_t e0 = (eq8_t)(sk8_load(q) == sk8_load(d)), e1 = (eq8_t)(sk8_load(q + 8) == sk8_load(d + 8));
    eq4_t e2 = (eq4_t)(sk4_load(q + 16) == sk4_load(d + 16));
    eq8_t a8 = e0 + e1;
    eq4_t acc = __builtin_shufflevector(a8, a8, 0, 1, 2, 3) + __builtin_shufflevector(a8, a8, 4, 5, 6, 7) + e2;
    acc += __builtin_shufflevector(acc, acc, 2, 3, 0, 1);
    acc += __builtin_shufflevector(acc, acc, 1, 0, 3, 2);
    return (uint32_t)-(int32_t)acc[0];
}

/* Per row of query patches, a bit per valid patch (bit qx). */
static void query_rows(const tm_static_hint_t *h, uint32_t rows[TM_STATIC_HINT_QGRID])
{
    for (int qy = 0; qy < TM_STATIC_HINT_QGRID; qy++) {
        uint32_t m = 0;
        for (int qx = 0; qx < TM_STATIC_HINT_QGRID; qx++) m |= (uint32_t)(h->sketch_valid[qy * TM_STATIC_HINT_QGRID + qx] != 0) << qx;
        rows[qy] = m;
    }
}

/* The valid query patches' sketches as key indices (the patch sketches'
 * form), looked up once per rescoring. */
static void query_keys(const tm_static_hint_t *h, uint16_t keys[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N])
{
    for (int p = 0; p < TM_STATIC_HINT_QPATCHES; p++) {
        if (!h->sketch_valid[p]) continue;
        for (int t = 0; t < TM_MINHASH_N; t++) keys[p][t] = (uint16_t)tm_db_key_index(h->db, t, h->sketch[p][t]);
    }
}

/* Exact vote of image in bin (bx, by): the database patch (px, py) meets
 * the query patch (2·px + 16 − bx, 2·py + 16 − by) (vote_key_at); the
 * image's indexed patches are visited, those meeting a valid query patch
 * (rows) compared. */
static int32_t rescore_bin(const tm_static_hint_t *h, const uint32_t rows[TM_STATIC_HINT_QGRID],
                           const uint16_t (*qkeys)[TM_MINHASH_N], uint32_t image, int bx, int by)
{
    /* a bin out of the voting reach holds no votes (hint_votes.c): the
     * bin is the translation, (b − 16) · 15 px */
    if (!(h->params.flags & TM_STATIC_HINT_FLAG_ANY_OFFSET) &&
        ((uint32_t)abs(bx - 16) * TM_STATIC_HINT_BIN_PX > h->params.vote_reach ||
         (uint32_t)abs(by - 16) * TM_STATIC_HINT_BIN_PX > h->params.vote_reach))
        return 0;
    const uint8_t *pos;
    const uint16_t *keys;
    uint32_t n = tm_db_image_patches(h->db, image, &pos, &keys);
    const uint32_t lo = h->params.match_min ? h->params.match_min : 1, cap = h->params.match_cap;
    int32_t score = 0;
    for (uint32_t k = 0; k < n; k++) {
        unsigned p = pos[k], py = p / TM_BICE_DB_GRID, px = p - py * TM_BICE_DB_GRID;
        unsigned qx = 2 * px + 16 - (unsigned)bx, qy = 2 * py + 16 - (unsigned)by;
        if (qx >= TM_STATIC_HINT_QGRID || qy >= TM_STATIC_HINT_QGRID || !(rows[qy] >> qx & 1)) continue;
        uint32_t c = sketches_shared(qkeys[qy * TM_STATIC_HINT_QGRID + qx], keys + (size_t)k * TM_MINHASH_N);
        if (c >= lo) score += (int32_t)(c < cap ? c : cap);
    }
    return score;
}

int32_t tm_static_hint_rescore_bin(const tm_static_hint_t *h, uint32_t image, int bx, int by)
{
    if (!h->patch_sketches || image >= h->image_count || bx < 0 || by < 0 || bx >= NB || by >= NB) return 0;
    uint32_t rows[TM_STATIC_HINT_QGRID];
    static uint16_t keys[TM_STATIC_HINT_QPATCHES][TM_MINHASH_N];   /* tests and eval only */
    query_rows(h, rows);
    query_keys(h, keys);
    return rescore_bin(h, rows, (const uint16_t (*)[TM_MINHASH_N])keys, image, bx, by);
}

#define RESCORE_ITEM 8      /* candidates per item */

void hint_rescore_run(tm_static_hint_t *h)
{
    int end = h->cursor + RESCORE_ITEM;
    if (end > h->n_rank) end = h->n_rank;
    if (h->cursor == 0) {
        query_rows(h, h->valid_rows);
        query_keys(h, h->sketch_key);
    }
    /* at the voting bin only: searching its neighbours too gave no better
     * top (eval, README-static.md), and alignment refines the translation */
    for (int i = h->cursor; i < end; i++) {
        tm_static_hint_match_t *m = &h->rank[i];
        int bin = match_bin(m);
        match_set(m, m->image, rescore_bin(h, h->valid_rows, (const uint16_t (*)[TM_MINHASH_N])h->sketch_key,
                                           m->image, bin % NB, bin / NB), bin);
    }
    h->stats.candidates_rescored += (uint32_t)(end - h->cursor);
    h->cursor = end;
    if (h->cursor >= h->n_rank) top_set(h);
}
