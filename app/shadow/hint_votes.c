/* hint_votes.c — the static hint's vote table and voting (design §4.1).
 * Each query patch's 20 sketches are looked up in the database's inverted
 * tables; per database patch found, the sketches it shares are counted
 * (pair counting) and it votes for its image, weighted by that count
 * (capped), in the bin of the translation between the two patches, when
 * that translation is within the reach (±30 px: the figure is matched
 * where it is drawn).  A
 * re-described patch's old votes are subtracted and its new ones added, in
 * one pass when it can (votes are integers, so an undo restores them).
 *
 * The table is fixed-capacity: a slot per (image, bin) when the database
 * is small enough, else open addressing; when it fills, votes are dropped,
 * TM_STATIC_HINT_VOTES_FULL reported and the next update rebuilds it.  The hot
 * loops (pair counting, batched casting) are tuned for aarch64 instruction
 * counts and specialised by constant arguments.
 *
 * Depends on hintdb (lookups) and minhash. */
#include "hint_internal.h"

#include <stdlib.h>
#include <string.h>

/* ---- vote table ------------------------------------------------------------ */

/* Incremental ranking: the slots holding at least hot_threshold votes are kept
 * in a list as votes change (a flag per slot stops duplicates; entries that
 * fall below are dropped lazily when ranking), so ranking after a stroke
 * reads a few hundred slots instead of every occupied one.  If the list
 * holds fewer than TM_STATIC_HINT_TOP images the ranking falls back to a full
 * scan, which also picks the next threshold (hint_rank_run). */
static inline void hot_note(tm_static_hint_t *h, uint32_t i)
{
    if (h->vote_slot[i].val < h->hot_threshold || h->slot_hot[i]) return;
    if (h->n_hot >= TM_STATIC_HINT_HOT_CAP) { h->hot_valid = 0; return; }
    h->slot_hot[i] = 1;
    h->hot_slots[h->n_hot++] = i;
}

/* The vote table's fields a voting loop reads, copied to locals the
 * compiler keeps in registers (stores to the int32 votes could otherwise
 * alias them, forcing a reload per vote). */
typedef struct {
    tm_static_hint_t *h;
    tm_static_hint_vslot_t *vote_slot;
    uint32_t shift, mask;
    int32_t thr;              /* hot_threshold, or INT32_MAX when the list is off */
    int dense;
    uint32_t *vote_used, n_used;  /* dense batches: the used-slot list        */
} votes_t;

static inline void votes_begin(votes_t *v, tm_static_hint_t *h)
{
    v->h = h;
    v->vote_slot = h->vote_slot;
    v->shift = h->vote_shift;
    v->mask = h->vote_mask;
    v->thr = h->hot_valid ? h->hot_threshold : INT32_MAX;
    v->dense = h->vote_dense;
    v->vote_used = h->vote_used;
    v->n_used = h->n_vote_used;
}

/* The slot a key lives in (or starts probing at): the key itself when the
 * table has a slot for every (image, bin) of the database (vote_dense: no
 * hashing, no probing, and the votes of one image share cache lines),
 * else a multiplicative hash. */
static inline uint32_t vote_home(uint32_t key, uint32_t shift, int dense)
{
    return dense ? key - 1 : (key * 0x9E3779B1u) >> shift;
}

/* A new slot for key at i: taken unless the table is full. */
static void vote_insert(tm_static_hint_t *h, uint32_t i, uint32_t key, int32_t d)
{
    if (h->n_vote_used >= vote_limit(h)) {
        /* full: the vote is dropped and the condition reported; the next
         * update rebuilds the table (static_hint.h) */
        h->votes_full = 1;
        h->status = TM_STATIC_HINT_VOTES_FULL;
        h->stats.votes_dropped++;
        return;
    }
    h->vote_slot[i].key = key;
    h->vote_slot[i].val = d;
    h->vote_used[h->n_vote_used++] = i;
    if (d > 0 && h->hot_valid) hot_note(h, i);
}

static inline __attribute__((always_inline))
void votes_add_at(votes_t *v, uint32_t i, uint32_t key, int32_t d)
{
    for (;;) {
        uint32_t k = v->vote_slot[i].key;
        if (k == key) {
            /* one compare for most votes: slots stay far below it (a
             * slot that reaches it by a loss was there before, and
             * listed: hot_note returns at once) */
            if ((v->vote_slot[i].val += d) >= v->thr) {
                hot_note(v->h, i);
                if (!v->h->hot_valid) v->thr = INT32_MAX;
            }
            return;
        }
        if (k == 0) {
            vote_insert(v->h, i, key, d);
            if (!v->h->hot_valid) v->thr = INT32_MAX;
            return;
        }
        i = (i + 1) & v->mask;
    }
}

/* A vote into a dense table without a branch on whether the slot is new
 * (half of them are, at random: a branch would miss every other time):
 * the slot is listed at the end of the used list either way, and the list
 * only grows when it was new.  The table cannot fill (a slot per key, and
 * fewer keys than slots). */
static inline __attribute__((always_inline))
void votes_add_dense(votes_t *v, uint32_t i, int32_t d)
{
    tm_static_hint_vslot_t *sl = &v->vote_slot[i];
    uint32_t fresh = sl->key == 0;
    sl->key = i + 1;
    v->vote_used[v->n_used] = i;
    v->n_used += fresh;
    if ((sl->val += d) >= v->thr) {
        hot_note(v->h, i);
        if (!v->h->hot_valid) v->thr = INT32_MAX;
    }
}

/* Votes are cast in batches: the counting pass lists each vote's home
 * slot, key and weight, then the slots' cache lines are asked for a few
 * votes before they are needed.  The table is megabytes and the keys land
 * at random, so without it nearly every vote waits on memory (on x86 and
 * on a Cortex-A53 alike); the request is two instructions per vote. */
typedef struct {
    uint32_t *slot, *key;
    int8_t *w;
    uint32_t n, shift;
    int dense;
} vbatch_t;

static inline void vbatch_begin(vbatch_t *b, tm_static_hint_t *h)
{
    b->slot = h->batch_slot;
    b->key = h->pair_list;        /* read before written: entry m ≤ j (callers) */
    b->w = h->batch_weight;
    b->n = 0;
    b->shift = h->vote_shift;
    b->dense = h->vote_dense;
}

static inline __attribute__((always_inline))
void vbatch_put(vbatch_t *b, uint32_t key, int8_t w, int dense)
{
    b->slot[b->n] = vote_home(key, b->shift, dense);
    if (!dense) b->key[b->n] = key;     /* dense: key = slot + 1 */
    b->w[b->n++] = w;
}

static inline __attribute__((always_inline))
void vbatch_cast_in(votes_t *v, const vbatch_t *b, int dense)
{
    const uint32_t n = b->n;
    uint32_t j = 0;
    if (dense) {
        for (; j + VOTE_PREFETCH < n; j++) {
            __builtin_prefetch(&v->vote_slot[b->slot[j + VOTE_PREFETCH]], 1);
            votes_add_dense(v, b->slot[j], b->w[j]);
        }
        for (; j < n; j++) votes_add_dense(v, b->slot[j], b->w[j]);
        v->h->n_vote_used = v->n_used;
        return;
    }
    for (; j + VOTE_PREFETCH < n; j++) {
        __builtin_prefetch(&v->vote_slot[b->slot[j + VOTE_PREFETCH]], 1);
        votes_add_at(v, b->slot[j], b->key[j], b->w[j]);
    }
    for (; j < n; j++) votes_add_at(v, b->slot[j], b->key[j], b->w[j]);
}

static inline void votes_add(votes_t *v, uint32_t key, int32_t d)
{
    votes_add_at(v, vote_home(key, v->shift, v->dense), key, d);
}

static int32_t vote_get(const tm_static_hint_t *h, uint32_t key)
{
    uint32_t i = vote_home(key, h->vote_shift, h->vote_dense);
    for (;;) {
        uint32_t k = h->vote_slot[i].key;
        if (k == key) return h->vote_slot[i].val;
        if (k == 0) return 0;
        i = (i + 1) & h->vote_mask;
    }
}

void hint_votes_clear(tm_static_hint_t *h)
{
    hot_clear(h);
    /* the slots the keys can reach: all of them, or in a dense table the
     * database's (image, bin) range; cleared in one sweep when the used
     * ones are more than one in 8 of them (a sweep streams, a walk of the
     * used list jumps at random), else one by one */
    size_t reach = h->vote_dense ? (size_t)h->image_count * NB * NB : (size_t)h->vote_mask + 1;
    if ((size_t)h->n_vote_used * 8 > reach) {
        memset(h->vote_slot, 0, reach * sizeof h->vote_slot[0]);
    } else {
        for (uint32_t j = 0; j < h->n_vote_used; j++) {
            if (j + VOTE_PREFETCH < h->n_vote_used) __builtin_prefetch(&h->vote_slot[h->vote_used[j + VOTE_PREFETCH]], 1);
            h->vote_slot[h->vote_used[j]].key = 0;
            h->vote_slot[h->vote_used[j]].val = 0;
        }
    }
    h->n_vote_used = 0;
    h->votes_full = 0;
}

/* ---- phase: vote ------------------------------------------------------------- */

/* Does patch p need (re)voting in this update? */
static int vote_needed(const tm_static_hint_t *h, int p)
{
    if (h->sketch_valid[p] != h->voted_valid[p]) return 1;
    if (!h->sketch_valid[p]) return 0;
    return memcmp(h->sketch[p], h->voted_sketch[p], sizeof h->sketch[p]) != 0;
}

/* The lists the current vote item visits; returns total postings. */
static uint32_t vote_lists(const tm_static_hint_t *h, const uint32_t *sk,
                           const uint8_t *lists[TM_MINHASH_N], uint32_t lens[TM_MINHASH_N],
                           uint32_t *stopped)
{
    uint32_t total = 0;
    uint32_t cap = (h->params.flags & TM_STATIC_HINT_FLAG_PAPER) ? UINT32_MAX : h->list_cap;
    tm_db_lookup_all(h->db, sk, lists, lens);
    for (int t = 0; t < TM_MINHASH_N; t++) {
        if (lens[t] > cap) {
            if (stopped) (*stopped)++;
            lists[t] = NULL;
            lens[t] = 0;
        }
        total += lens[t];
    }
    return total;
}

/* The stop-list length the list caches were filled for (a tag only). */
static inline uint32_t lists_tag(const tm_static_hint_t *h)
{
    /* UINT32_MAX marks an empty cache; a cap that high stops nothing, so
     * it fills the same lists as the paper's none */
    if ((h->params.flags & TM_STATIC_HINT_FLAG_PAPER) || h->list_cap >= UINT32_MAX - 1) return UINT32_MAX - 1;
    return h->list_cap;
}

/* Patch p's lists for its current sketches (lists/list_len, looked up once
 * per description) and for the sketches that voted (voted_lists/
 * voted_list_len, taken over from the current ones when they vote): an update looks each sketch up once, not three times
 * (cost estimate, old votes, new votes). */
static void qlists_fill(tm_static_hint_t *h, int p)
{
    if (h->postings_tag[p] == lists_tag(h)) return;
    uint32_t stopped = 0;
    h->postings[p] = vote_lists(h, h->sketch[p], h->lists[p], h->list_len[p], &stopped);
    h->stopped_lists[p] = (uint16_t)stopped;
    h->postings_tag[p] = lists_tag(h);
}

static void vlists_fill(tm_static_hint_t *h, int p)
{
    if (h->voted_postings_tag[p] == lists_tag(h)) return;
    h->voted_postings[p] = vote_lists(h, h->voted_sketch[p], h->voted_lists[p], h->voted_list_len[p], NULL);
    h->voted_postings_tag[p] = lists_tag(h);
}

/* Patch p's current sketches have voted. */
static void vlists_take(tm_static_hint_t *h, int p)
{
    memcpy(h->voted_sketch[p], h->sketch[p], sizeof h->voted_sketch[p]);
    memcpy(h->voted_lists[p], h->lists[p], sizeof h->voted_lists[p]);
    memcpy(h->voted_list_len[p], h->list_len[p], sizeof h->voted_list_len[p]);
    h->voted_postings[p] = h->postings[p];
    h->voted_postings_tag[p] = h->postings_tag[p];
}

/* ---- pair counting: per database patch, how many of this query patch's
 * sketches it shares.  Direct (the usual case): one uint16 per database
 * patch (pair_counts, image · 81 + patch), cleared again after each query
 * patch, so a posting costs one load and one store.  Hashed (databases of
 * more than TM_STATIC_HINT_DIRECT_IMAGES images, or TM_STATIC_HINT_FLAG_PAIR_HASH): an
 * open-addressing table of TM_STATIC_HINT_PAIR_CAP slots with a stamp per slot.
 * Both keep the list of database patches counted (pair_list: postings when
 * direct, slots when hashed).  The functions below are specialised for
 * each by the constant `direct`. */

/* the counter of a posting is the posting itself (hintdb.h) */
static inline uint32_t direct_index(uint32_t e) { return e; }

/* A counting pass: the engine and, in locals the compiler keeps in
 * registers, the direct counters, the list and its length. */
typedef struct {
    tm_static_hint_t *h;
    uint16_t *pd;
    uint32_t *pl;
    uint32_t n;
} pairs_t;

static inline void pair_begin(pairs_t *ps, tm_static_hint_t *h, int direct)
{
    ps->h = h;
    ps->pd = h->pair_counts;
    ps->pl = h->pair_list;
    ps->n = 0;
    if (direct) return;
    if (++h->pair_stamp_now == 0) {
        memset(h->pair_stamp, 0, sizeof h->pair_stamp);
        h->pair_stamp_now = 1;
    }
}

/* Adds inc to the count of database patch e, listing it when new. */
static inline __attribute__((always_inline))
void pair_add(pairs_t *ps, uint32_t e, uint16_t inc, int direct)
{
    if (direct) {
        /* listed without a branch (new or not is a coin toss): written at
         * the end either way, kept when new */
        uint16_t c = ps->pd[direct_index(e)];
        ps->pl[ps->n] = e;
        ps->n += c == 0;
        ps->pd[direct_index(e)] = (uint16_t)(c + inc);
        return;
    }
    tm_static_hint_t *h = ps->h;
    const uint16_t stamp = h->pair_stamp_now;
    uint32_t s = (e * 0x9E3779B1u) >> (32 - TM_STATIC_HINT_PAIR_BITS);
    for (;;) {
        if (h->pair_stamp[s] != stamp) {
            h->pair_stamp[s] = stamp;
            h->pair_key[s] = e;
            h->pair_count[s] = inc;
            ps->pl[ps->n++] = s;
            return;
        }
        if (h->pair_key[s] == e) { h->pair_count[s] = (uint16_t)(h->pair_count[s] + inc); return; }
        s = (s + 1) & (TM_STATIC_HINT_PAIR_CAP - 1);
    }
}

/* Counts a whole posting list, decoded (hintdb.h) LIST_CHUNK postings at
 * a time; direct counters are asked for a few postings ahead (the counter
 * array outgrows the first-level cache, and the postings of a list land
 * on it at random). */
#define PAIR_PREFETCH 16
#define LIST_CHUNK 256
static inline __attribute__((always_inline))
void pair_add_list(pairs_t *ps, const uint8_t *l, uint32_t n, uint16_t inc, int direct)
{
    uint32_t buf[LIST_CHUNK], prev = 0;
    while (n) {
        uint32_t m = n < LIST_CHUNK ? n : LIST_CHUNK, i = 0;
        l = tm_db_postings_next(l, m, &prev, buf);
        n -= m;
        if (direct)
            for (; i + PAIR_PREFETCH < m; i++) {
                __builtin_prefetch(&ps->pd[direct_index(buf[i + PAIR_PREFETCH])], 1);
                pair_add(ps, buf[i], inc, 1);
            }
        for (; i < m; i++) pair_add(ps, buf[i], inc, direct);
    }
}

/* Adds inc to the count of database patch e only if it is listed. */
static inline __attribute__((always_inline))
void pair_bump(pairs_t *ps, uint32_t e, uint16_t inc, int direct)
{
    if (direct) {
        uint16_t c = ps->pd[direct_index(e)];
        if (c) ps->pd[direct_index(e)] = (uint16_t)(c + inc);
        return;
    }
    tm_static_hint_t *h = ps->h;
    const uint16_t stamp = h->pair_stamp_now;
    uint32_t s = (e * 0x9E3779B1u) >> (32 - TM_STATIC_HINT_PAIR_BITS);
    while (h->pair_stamp[s] == stamp) {
        if (h->pair_key[s] == e) { h->pair_count[s] = (uint16_t)(h->pair_count[s] + inc); return; }
        s = (s + 1) & (TM_STATIC_HINT_PAIR_CAP - 1);
    }
}

/* The j-th listed database patch and its count; direct counts are cleared
 * as they are read. */
static inline __attribute__((always_inline))
uint32_t pair_take(pairs_t *ps, uint32_t j, uint16_t *count, int direct)
{
    if (direct) {
        uint32_t e = ps->pl[j];
        *count = ps->pd[direct_index(e)];
        ps->pd[direct_index(e)] = 0;
        return e;
    }
    uint32_t s = ps->pl[j];
    *count = ps->h->pair_count[s];
    return ps->h->pair_key[s];
}

/* The database patches (px, py) that may vote from query patch (qx, qy):
 * the translation t = 30·px − 15·qx (and in y) within the reach, i.e.
 * |2·px − qx| ≤ reach / 15; a byte per patch (patch = py · 9 + px).  All
 * of them with TM_STATIC_HINT_FLAG_ANY_OFFSET.  A function of the two patches
 * only, so subtracting a patch's old votes removes exactly what adding
 * them cast. */
static void vote_reach_mask(const tm_static_hint_t *h, int qx, int qy, uint8_t ok[TM_DB_PATCHES_PER_IMAGE])
{
    if (h->params.flags & TM_STATIC_HINT_FLAG_ANY_OFFSET) {
        memset(ok, 1, TM_DB_PATCHES_PER_IMAGE);
        return;
    }
    int r = (int)(h->params.vote_reach / TM_STATIC_HINT_BIN_PX);
    for (int py = 0; py < TM_BICE_DB_GRID; py++)
        for (int px = 0; px < TM_BICE_DB_GRID; px++)
            ok[py * TM_BICE_DB_GRID + px] = abs(2 * px - qx) <= r && abs(2 * py - qy) <= r;
}

/* The vote key of database patch `patch` of image img seen from the query
 * patch whose bins start at (bx0, by0): the bin of the translation
 * t = 30·px − 15·qx, (t + 240) / 15 = 2·px − qx + 16. */
static inline uint32_t vote_key_at(uint32_t img, uint32_t patch, int bx0, int by0)
{
    /* 2·NB·py + 2·px of the patch, from a table */
    static const uint16_t off[TM_DB_PATCHES_PER_IMAGE] = {
#define O(p) (uint16_t)(2 * NB * ((p) / TM_BICE_DB_GRID) + 2 * ((p) % TM_BICE_DB_GRID))
#define O9(r) O(9 * (r)), O(9 * (r) + 1), O(9 * (r) + 2), O(9 * (r) + 3), O(9 * (r) + 4), \
              O(9 * (r) + 5), O(9 * (r) + 6), O(9 * (r) + 7), O(9 * (r) + 8)
        O9(0), O9(1), O9(2), O9(3), O9(4), O9(5), O9(6), O9(7), O9(8)
#undef O9
#undef O
    };
    _Static_assert(TM_BICE_DB_GRID == 9, "the table above is 9 × 9");
    return vote_key(img, by0 * NB + bx0 + off[patch]);
}

/* Casts the votes of the database patches counted in ps, in one batch:
 * capped counts times sign, or (delta) the weight change of a packed
 * old/new count from delta_weight; a zero weight, or a patch out of reach
 * (ok), casts nothing.  Specialised by the constants delta, direct and
 * dense. */
static inline __attribute__((always_inline))
void pairs_vote(tm_static_hint_t *h, pairs_t *ps, int bx0, int by0, const uint8_t *ok, int sign,
                int delta, int direct, int dense)
{
    const int32_t cap = (int32_t)h->params.match_cap, lo = (int32_t)h->params.match_min;
    const int8_t *dw = h->delta_weight;
    const uint32_t n = ps->n;
    h->stats.pairs_counted += n;
    vbatch_t b;
    vbatch_begin(&b, h);
    for (uint32_t j = 0; j < n; j++) {
        uint16_t c;
        uint32_t e = pair_take(ps, j, &c, direct);
        int8_t w = delta ? dw[c] : c >= lo ? (int8_t)(sign * (c < cap ? c : cap)) : 0;
        uint32_t img = e / TM_DB_PATCHES_PER_IMAGE, patch = e - img * TM_DB_PATCHES_PER_IMAGE;
        if (w && ok[patch]) vbatch_put(&b, vote_key_at(img, patch, bx0, by0), w, dense);
    }
    votes_t v;
    votes_begin(&v, h);
    vbatch_cast_in(&v, &b, dense);
    h->stats.votes_cast += b.n;
}

static inline __attribute__((always_inline))
void pairs_vote_any(tm_static_hint_t *h, pairs_t *ps, int bx0, int by0, const uint8_t *ok, int sign,
                    int delta, int direct)
{
    if (h->vote_dense) pairs_vote(h, ps, bx0, by0, ok, sign, delta, direct, 1);
    else pairs_vote(h, ps, bx0, by0, ok, sign, delta, direct, 0);
}

/* Capped votes (sign · min(count, cap)) of the postings in lists. */
static inline __attribute__((always_inline))
void vote_counted(tm_static_hint_t *h, const uint8_t *const *lists, const uint32_t *lens,
                  int bx0, int by0, const uint8_t *ok, int sign, int direct)
{
    pairs_t ps;
    pair_begin(&ps, h, direct);
    for (int t = 0; t < TM_MINHASH_N; t++)
        pair_add_list(&ps, lists[t], lens[t], 1, direct);
    pairs_vote_any(h, &ps, bx0, by0, ok, sign, 0, direct);
}

/* Votes of query patch p with sketches sk, times sign (design §4.1: every
 * database patch found votes for its image, weighted by how many sketches
 * matched, capped, in its translation bin). */
static void vote_patch(tm_static_hint_t *h, int p, int sign)
{
    const uint8_t *const *lists;
    const uint32_t *lens;
    uint32_t total;
    if (sign > 0) {
        qlists_fill(h, p);
        lists = h->lists[p]; lens = h->list_len[p]; total = h->postings[p];
        h->stats.lists_stopped += h->stopped_lists[p];
    } else {
        vlists_fill(h, p);
        lists = h->voted_lists[p]; lens = h->voted_list_len[p]; total = h->voted_postings[p];
    }
    h->stats.postings_visited += total;
    int qx = p % TM_STATIC_HINT_QGRID, qy = p / TM_STATIC_HINT_QGRID;
    /* bin of t = 30·px − 15·qx: (t + 240) / 15 = 2·px − qx + 16 */
    int bx0 = 16 - qx, by0 = 16 - qy;
    uint8_t ok[TM_DB_PATCHES_PER_IMAGE];
    vote_reach_mask(h, qx, qy, ok);
    int paper = (h->params.flags & TM_STATIC_HINT_FLAG_PAPER) != 0;
    if (paper || total > h->pair_limit) {
        /* uncapped count = one vote per matching sketch table (the paper's
         * weighting; also the fallback when the pair counter would fill) */
        if (!paper) h->stats.pair_overflows++;
        votes_t v;
        votes_begin(&v, h);
        uint32_t buf[LIST_CHUNK];
        for (int t = 0; t < TM_MINHASH_N; t++) {
            const uint8_t *l = lists[t];
            uint32_t prev = 0;
            for (uint32_t left = lens[t]; left;) {
                uint32_t m = left < LIST_CHUNK ? left : LIST_CHUNK;
                l = tm_db_postings_next(l, m, &prev, buf);
                left -= m;
                for (uint32_t i = 0; i < m; i++) {
                    uint32_t e = buf[i], img = e / TM_DB_PATCHES_PER_IMAGE;
                    uint32_t patch = e - img * TM_DB_PATCHES_PER_IMAGE;
                    if (!ok[patch]) continue;
                    votes_add(&v, vote_key_at(img, patch, bx0, by0), sign);
                    h->stats.votes_cast++;
                }
            }
        }
        return;
    }
    /* count, per database patch, the sketches it shares with this patch */
    if (h->pair_direct) vote_counted(h, lists, lens, bx0, by0, ok, sign, 1);
    else vote_counted(h, lists, lens, bx0, by0, ok, sign, 0);
}

/* The one-pass delta of vote_patch_delta over the old lists (ol) and the
 * new ones (nl).  Counts: bits 0–4 the old sketches' count over the tables
 * whose sketch changed, bits 5–9 the new ones', bits 10–14 the count over
 * the unchanged tables (each ≤ TM_MINHASH_N = 20 < 32).  Only database
 * patches found in a changed table can change weight, so the unchanged
 * tables are only probed, for the patches already counted. */
static inline __attribute__((always_inline))
void vote_delta_counted(tm_static_hint_t *h,
                        const uint8_t *const *ol, const uint32_t *olen,
                        const uint8_t *const *nl, const uint32_t *nlen,
                        int bx0, int by0, const uint8_t *ok, int direct)
{
    pairs_t ps;
    pair_begin(&ps, h, direct);
    int same[TM_MINHASH_N];
    for (int t = 0; t < TM_MINHASH_N; t++) {
        same[t] = ol[t] == nl[t] && olen[t] == nlen[t];
        if (same[t]) continue;
        pair_add_list(&ps, ol[t], olen[t], 1, direct);
        pair_add_list(&ps, nl[t], nlen[t], 1u << 5, direct);
    }
    for (int t = 0; t < TM_MINHASH_N; t++) {
        if (!same[t]) continue;
        const uint8_t *l = nl[t];
        uint32_t prev = 0;
        for (uint32_t i = 0; i < nlen[t]; i++) {
            uint32_t e;
            l = tm_db_postings_next(l, 1, &prev, &e);
            pair_bump(&ps, e, 1u << 10, direct);
        }
    }
    pairs_vote_any(h, &ps, bx0, by0, ok, 0, 1, direct);
}

/* Old and new votes of query patch p in one pass, when both sketches are
 * valid: the net change of every database patch's capped weight,
 * min(new count, cap) − min(old count, cap), is what subtracting the old
 * votes and adding the new ones leaves, so the vote table ends the same.
 * A table whose sketch value did not change adds one to both counts, so
 * its postings cost one count and no vote; a database patch whose weight
 * is unchanged casts no vote at all.  Returns 0 (nothing done) when the
 * two-step path must be used (paper weighting, or a pair counter that
 * could fill). */
_Static_assert(TM_MINHASH_N < 32, "vote_patch_delta packs counts in 5 bits");
static int vote_patch_delta(tm_static_hint_t *h, int p)
{
    if (h->params.flags & TM_STATIC_HINT_FLAG_PAPER) return 0;
    vlists_fill(h, p);
    qlists_fill(h, p);
    const uint8_t *const *ol = h->voted_lists[p], *const *nl = h->lists[p];
    const uint32_t *olen = h->voted_list_len[p], *nlen = h->list_len[p];
    uint32_t ot = h->voted_postings[p], nt = h->postings[p], stopped = h->stopped_lists[p];
    if (ot > h->pair_limit || nt > h->pair_limit) return 0;
    uint32_t visit = 0;
    for (int t = 0; t < TM_MINHASH_N; t++)
        visit += (ol[t] == nl[t] && olen[t] == nlen[t]) ? nlen[t] : olen[t] + nlen[t];
    if (visit > h->pair_limit) return 0;
    h->stats.lists_stopped += stopped;
    h->stats.postings_visited += visit;
    int qx = p % TM_STATIC_HINT_QGRID, qy = p / TM_STATIC_HINT_QGRID;
    int bx0 = 16 - qx, by0 = 16 - qy;
    uint8_t ok[TM_DB_PATCHES_PER_IMAGE];
    vote_reach_mask(h, qx, qy, ok);
    if (h->pair_direct) vote_delta_counted(h, ol, olen, nl, nlen, bx0, by0, ok, 1);
    else vote_delta_counted(h, ol, olen, nl, nlen, bx0, by0, ok, 0);
    return 1;
}

/* Items of the vote phase: sub −1 clears the table (rebuild), then per
 * patch sub 0 subtracts the old votes, sub 1 adds the new ones. */
uint32_t hint_vote_cost(tm_static_hint_t *h)
{
    if (h->sub < 0) return COST_CLEAR;
    int p = h->cursor;
    if (!(h->patch_dirty[p] || h->rebuild) || !vote_needed(h, p)) return 0;
    if (h->sketch_valid[p]) qlists_fill(h, p);     /* fills the list caches */
    if (h->sub == 0) {
        if (!h->voted_valid[p]) return 0;
        vlists_fill(h, p);
        uint32_t c = h->voted_postings[p];
        if (h->sketch_valid[p]) c += h->postings[p];    /* the one-pass delta */
        return COST_LOOKUP + c / COST_POSTINGS_PER;
    }
    if (!h->sketch_valid[p]) return 0;
    return COST_LOOKUP + h->postings[p] / COST_POSTINGS_PER;
}

static void vote_next_patch(tm_static_hint_t *h)
{
    h->patch_dirty[h->cursor] = 0;
    h->cursor++;
    h->sub = 0;
    if (h->cursor >= TM_STATIC_HINT_QPATCHES) {
        if (h->rebuild || h->rebuild_at == 0) {
            /* the next rebuild once half the room left has been taken:
             * a table whose live votes fill most of it is not rebuilt
             * after every stroke, only ever more rarely */
            uint32_t lim = vote_limit(h);
            uint32_t at = h->n_vote_used + (lim - (h->n_vote_used < lim ? h->n_vote_used : lim)) / 2;
            h->rebuild_at = at > lim / 4 * 3 ? at : lim / 4 * 3;
        }
        h->rebuild = 0;
        h->phase = TM_STATIC_HINT_PH_RANK;
        h->cursor = 0;
        h->n_rank = 0;
        hint_rank_clear(h);
        h->sub = h->hot_valid ? 0 : 1;
    }
}

void hint_vote_run(tm_static_hint_t *h)
{
    if (h->sub < 0) {
        hint_votes_clear(h);
        memset(h->voted_valid, 0, sizeof h->voted_valid);
        h->stats.rebuilds++;
        h->sub = 0;
        return;
    }
    int p = h->cursor;
    if (!(h->patch_dirty[p] || h->rebuild) || !vote_needed(h, p)) {
        vote_next_patch(h);
        return;
    }
    if (h->sub == 0) {
        if (h->voted_valid[p] && h->sketch_valid[p] && vote_patch_delta(h, p)) {
            vlists_take(h, p);
            h->stats.patches_revoted++;
            vote_next_patch(h);
            return;
        }
        if (h->voted_valid[p]) vote_patch(h, p, -1);
        h->voted_valid[p] = 0;
        h->sub = 1;
        return;
    }
    if (h->sketch_valid[p]) {
        vote_patch(h, p, +1);
        vlists_take(h, p);
        h->voted_valid[p] = 1;
        h->stats.patches_revoted++;
    }
    vote_next_patch(h);
}

/* ---- reading the votes (tests, eval) ------------------------------------------ */

int32_t tm_static_hint_vote(const tm_static_hint_t *h, uint32_t image, int bx, int by)
{
    if (bx < 0 || by < 0 || bx >= NB || by >= NB) return 0;
    return vote_get(h, vote_key(image, by * NB + bx));
}

void tm_static_hint_votes_each(const tm_static_hint_t *h,
                        void (*fn)(void *ctx, uint32_t image, int bx, int by, int32_t v),
                        void *ctx)
{
    for (uint32_t j = 0; j < h->n_vote_used; j++) {
        uint32_t s = h->vote_used[j];
        if (!h->vote_slot[s].val) continue;
        uint32_t key = h->vote_slot[s].key - 1;
        int bin = (int)(key % (NB * NB));
        fn(ctx, key / (NB * NB), bin % NB, bin / NB, h->vote_slot[s].val);
    }
}

int tm_static_hint_votes_equal(const tm_static_hint_t *a, const tm_static_hint_t *b)
{
    uint32_t na = 0, nb = 0;
    for (uint32_t j = 0; j < a->n_vote_used; j++) {
        uint32_t s = a->vote_used[j];
        if (!a->vote_slot[s].val) continue;
        na++;
        if (vote_get(b, a->vote_slot[s].key) != a->vote_slot[s].val) return 0;
    }
    for (uint32_t j = 0; j < b->n_vote_used; j++) nb += b->vote_slot[b->vote_used[j]].val != 0;
    return na == nb;
}
