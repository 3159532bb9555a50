/* static_hint.c — see static_hint.h.  The ShadowDraw-style static pose hint
 * (design §4.1): query, votes, top 10, alignment, weighting and blending, as
 * a queue of budgeted work items (design §8).
 *
 * Determinism: every step is integer or runs in a fixed order, and the top
 * 10 use a total order (score, then lower image id, then lower bin), so an
 * incremental update, a from-scratch query and any cut into slices give the
 * same votes, matches and shadow. */
#include "static_hint.h"

#include <math.h>
#include <string.h>

#include "draw/render.h"
#include "tm_math.h"

#define W TM_EDGE_SIZE
#define AS TM_HINT_AS
#define NB TM_HINT_TBINS

/* Reach of the edge map: an output pixel depends on grey pixels up to
 * 9 (σ 3 average) + 1 (gradient) + 1 (σ 0.5 blur) away (edgemap.c). */
#define EDGE_REACH 11
/* Edge-map pixels (with margins) per work item: a typical stroke is one
 * item, the whole canvas a few. */
#define EDGE_ITEM_PX 16000
/* Vote slots scanned per ranking item. */
#define RANK_CHUNK 8192

/* ---- work unit costs (1 unit ≈ 1,000 aarch64 instructions; calibrated by
 * tests/bench/arm-insns-static-hint.sh, with margin) --------------------- */
#define COST_EDGE_PER_KPX    90   /* per 1,000 pixels computed, with margins */
#define COST_DESCRIBE        40   /* one patch from its histogram: top 20 %
                                     + min-hash                              */
#define FOLD_ITEM           200   /* units of one fold item                  */
#define FOLD_SCAN_MILLI      12   /* 8 unchanged pixels compared             */
#define FOLD_UPDATE_MILLI   125   /* one histogram update (≤ 3 × 4 × 2 bins)  */
#define COST_LOOKUP           8   /* the 20 lookups of one patch             */
#define COST_POSTINGS_PER    12   /* postings per unit (≈ 80 insns each: pair
                                     count + vote; measured on aarch64)      */
#define COST_RANK_CHUNK     200   /* RANK_CHUNK slots (full scan, ≈ 20 each)  */
#define COST_HOT_PER        100   /* hot-list entries per unit               */
#define COST_RESCORE_ITEM    50   /* RESCORE_ITEM candidates at their bin    */
#define COST_ALIGN_PREP    1250   /* sketch at half resolution, den integral */
#define COST_DECODE_PER_KB   70   /* per 1,000 RLE4 edge bytes (≈ 55 insns/B) */
#define COST_PLANES         750   /* oriented planes of one image            */
#define COST_SEARCH_PER_PT    1   /* per sketch point (62 shifts)            */
#define COST_AGREE         1000   /* agreement map and accumulation          */
#define COST_BLEND         3000   /* blur, product, upsampling, pose         */
#define COST_CLEAR          300   /* clearing the vote table for a rebuild   */

/* ---- small helpers -------------------------------------------------------- */

static tm_edgemap_rect_t rect_clip(tm_edgemap_rect_t r)
{
    r.x0 = tm_clampi(r.x0, 0, W); r.y0 = tm_clampi(r.y0, 0, W);
    r.x1 = tm_clampi(r.x1, 0, W); r.y1 = tm_clampi(r.y1, 0, W);
    return r;
}

static int rect_empty(tm_edgemap_rect_t r) { return r.x0 >= r.x1 || r.y0 >= r.y1; }

static tm_edgemap_rect_t rect_union(tm_edgemap_rect_t a, tm_edgemap_rect_t b)
{
    if (rect_empty(a)) return b;
    if (rect_empty(b)) return a;
    tm_edgemap_rect_t u = { a.x0 < b.x0 ? a.x0 : b.x0, a.y0 < b.y0 ? a.y0 : b.y0,
                            a.x1 > b.x1 ? a.x1 : b.x1, a.y1 > b.y1 ? a.y1 : b.y1 };
    return u;
}

/* ---- vote table ------------------------------------------------------------ */

static inline uint32_t vote_limit(const tm_static_hint_t *h)
{
    return h->vlimit;                   /* 7/8 load: probes stay short */
}

/* Incremental ranking: the slots holding at least hot_thr votes are kept
 * in a list as votes change (a flag per slot stops duplicates; entries that
 * fall below are dropped lazily when ranking), so ranking after a stroke
 * reads a few hundred slots instead of every occupied one.  If the list
 * holds fewer than TM_HINT_TOP images the ranking falls back to a full
 * scan, which also picks the next threshold (rank_run). */
static inline void hot_note(tm_static_hint_t *h, uint32_t i)
{
    if (h->vslot[i].val < h->hot_thr || h->vhot[i]) return;
    if (h->n_hot >= TM_HINT_HOT_CAP) { h->hot_valid = 0; return; }
    h->vhot[i] = 1;
    h->hot[h->n_hot++] = i;
}

/* The vote table's fields a voting loop reads, copied to locals the
 * compiler keeps in registers (stores to the int32 votes could otherwise
 * alias them, forcing a reload per vote). */
typedef struct {
    tm_static_hint_t *h;
    tm_hint_vslot_t *vslot;
    uint32_t shift, mask;
    int32_t thr;              /* hot_thr, or INT32_MAX when the list is off */
    int dense;
    uint32_t *vused, n_used;  /* dense batches: the used-slot list        */
} votes_t;

static inline void votes_begin(votes_t *v, tm_static_hint_t *h)
{
    v->h = h;
    v->vslot = h->vslot;
    v->shift = h->vshift;
    v->mask = h->vmask;
    v->thr = h->hot_valid ? h->hot_thr : INT32_MAX;
    v->dense = h->vdense;
    v->vused = h->vused;
    v->n_used = h->n_vused;
}

/* The slot a key lives in (or starts probing at): the key itself when the
 * table has a slot for every (image, bin) of the database (vdense: no
 * hashing, no probing, and the votes of one image share cache lines),
 * else a multiplicative hash. */
static inline uint32_t vote_home(uint32_t key, uint32_t shift, int dense)
{
    return dense ? key - 1 : (key * 0x9E3779B1u) >> shift;
}

/* A new slot for key at i: taken unless the table is full. */
static void vote_insert(tm_static_hint_t *h, uint32_t i, uint32_t key, int32_t d)
{
    if (h->n_vused >= vote_limit(h)) {
        /* full: the vote is dropped and the condition reported; the next
         * update rebuilds the table (static_hint.h) */
        h->votes_full = 1;
        h->status = TM_HINT_VOTES_FULL;
        h->stats.votes_dropped++;
        return;
    }
    h->vslot[i].key = key;
    h->vslot[i].val = d;
    h->vused[h->n_vused++] = i;
    if (d > 0 && h->hot_valid) hot_note(h, i);
}

static inline __attribute__((always_inline))
void votes_add_at(votes_t *v, uint32_t i, uint32_t key, int32_t d)
{
    for (;;) {
        uint32_t k = v->vslot[i].key;
        if (k == key) {
            /* one compare for most votes: slots stay far below it (a
             * slot that reaches it by a loss was there before, and
             * listed: hot_note returns at once) */
            if ((v->vslot[i].val += d) >= v->thr) {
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
    tm_hint_vslot_t *sl = &v->vslot[i];
    uint32_t fresh = sl->key == 0;
    sl->key = i + 1;
    v->vused[v->n_used] = i;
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
#ifndef VOTE_PREFETCH
#define VOTE_PREFETCH 24
#endif
typedef struct {
    uint32_t *slot, *key;
    int8_t *w;
    uint32_t n, shift;
    int dense;
} vbatch_t;

static inline void vbatch_begin(vbatch_t *b, tm_static_hint_t *h)
{
    b->slot = h->bslot;
    b->key = h->plist;        /* read before written: entry m ≤ j (callers) */
    b->w = h->vweight;
    b->n = 0;
    b->shift = h->vshift;
    b->dense = h->vdense;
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
            __builtin_prefetch(&v->vslot[b->slot[j + VOTE_PREFETCH]], 1);
            votes_add_dense(v, b->slot[j], b->w[j]);
        }
        for (; j < n; j++) votes_add_dense(v, b->slot[j], b->w[j]);
        v->h->n_vused = v->n_used;
        return;
    }
    for (; j + VOTE_PREFETCH < n; j++) {
        __builtin_prefetch(&v->vslot[b->slot[j + VOTE_PREFETCH]], 1);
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
    uint32_t i = vote_home(key, h->vshift, h->vdense);
    for (;;) {
        uint32_t k = h->vslot[i].key;
        if (k == key) return h->vslot[i].val;
        if (k == 0) return 0;
        i = (i + 1) & h->vmask;
    }
}

static void hot_clear(tm_static_hint_t *h)
{
    for (uint32_t j = 0; j < h->n_hot; j++) h->vhot[h->hot[j]] = 0;
    h->n_hot = 0;
    h->hot_valid = 0;
}

static void vote_clear(tm_static_hint_t *h)
{
    hot_clear(h);
    /* the slots the keys can reach: all of them, or in a dense table the
     * database's (image, bin) range; cleared in one sweep when the used
     * ones are more than one in 8 of them (a sweep streams, a walk of the
     * used list jumps at random), else one by one */
    size_t reach = h->vdense ? (size_t)h->image_count * NB * NB : (size_t)h->vmask + 1;
    if ((size_t)h->n_vused * 8 > reach) {
        memset(h->vslot, 0, reach * sizeof h->vslot[0]);
    } else {
        for (uint32_t j = 0; j < h->n_vused; j++) {
            if (j + VOTE_PREFETCH < h->n_vused) __builtin_prefetch(&h->vslot[h->vused[j + VOTE_PREFETCH]], 1);
            h->vslot[h->vused[j]].key = 0;
            h->vslot[h->vused[j]].val = 0;
        }
    }
    h->n_vused = 0;
    h->votes_full = 0;
}

static uint32_t vote_key(uint32_t image, int bin) { return image * (NB * NB) + (uint32_t)bin + 1; }
static void rank_clear(tm_static_hint_t *h);

/* ---- life ------------------------------------------------------------------ */

void tm_hint_params_default(tm_hint_params_t *p)
{
    p->flags = 0;
    p->list_cap = TM_HINT_LIST_CAP;
    p->match_cap = TM_HINT_MATCH_CAP;
    p->match_min = TM_HINT_MATCH_MIN;
    p->vote_capacity = TM_HINT_VOTE_CAP;
}

void tm_hint_reset(tm_static_hint_t *h)
{
    vote_clear(h);
    memset(h->grey, 255, sizeof h->grey);
    memset(&h->em, 0, sizeof h->em);
    memset(h->qvalid, 0, sizeof h->qvalid);
    memset(h->vvalid, 0, sizeof h->vvalid);
    memset(h->qdirty, 0, sizeof h->qdirty);
    memset(h->qpost_cap, 0xff, sizeof h->qpost_cap);
    memset(h->vpost_cap, 0xff, sizeof h->vpost_cap);
    /* a patch with no edge pixel has an all-zero histogram (exact sums),
     * so only the others need clearing */
    for (int p = 0; p < TM_HINT_QPATCHES; p++)
        if (h->qcount[p]) memset(&h->qhist[p], 0, sizeof h->qhist[p]);
    memset(h->qcount, 0, sizeof h->qcount);
    memset(h->hmag, 0, sizeof h->hmag);
    memset(h->hori, 0, sizeof h->hori);
    h->srect = (tm_edgemap_rect_t){ 0, 0, 0, 0 };
    h->phase = TM_HINT_PH_IDLE;
    h->busy = 0;
    h->dirty = (tm_edgemap_rect_t){ 0, 0, 0, 0 };
    h->n_top = h->n_rank = 0;
    rank_clear(h);
    memset(h->dec_ok, 0, sizeof h->dec_ok);
    h->has_hint = h->has_pose = 0;
    h->rebuild = 0;
    h->rebuild_at = vote_limit(h) / 4 * 3;
    h->status = h->db ? TM_HINT_OK : TM_HINT_NO_DB;
}

tm_hint_status_t tm_hint_init(tm_static_hint_t *h, const tm_db_t *db,
                              const tm_hint_params_t *params)
{
    if (params) h->params = *params;
    else tm_hint_params_default(&h->params);
    uint32_t cap = h->params.vote_capacity;
    if (cap < 64 || cap > TM_HINT_VOTE_CAP || (cap & (cap - 1))) cap = TM_HINT_VOTE_CAP;
    h->params.vote_capacity = cap;
    h->vmask = cap - 1;
    h->vshift = 32u - (uint32_t)__builtin_ctz(cap);
    h->vlimit = cap / 8 * 7;
    memset(h->vslot, 0, sizeof h->vslot);
    memset(h->vhot, 0, sizeof h->vhot);
    memset(h->rmap_img, 0, sizeof h->rmap_img);
    h->n_heap = 0;
    h->n_vused = 0;
    h->n_hot = 0;
    h->hot_valid = 0;
    memset(h->pstamp, 0, sizeof h->pstamp);
    h->stamp = 0;
    memset(&h->stats, 0, sizeof h->stats);
    tm_minhash_init(&h->mh, TM_MINHASH_SEED);
    tm_bice_work_init(&h->bwork);
    tm_edgemap_work_init(&h->ework);
    h->db = db;
    h->image_count = db ? tm_db_image_count(db) : 0;
    h->vdense = (uint64_t)h->image_count * NB * NB < cap;   /* < : votes_add_dense */
    /* the stop-list is fixed: the lists it drops are what rescoring puts
     * back for the best candidates (rescore_run), so a stroke's lookup cost
     * does not grow with the database (it once grew ∝ √N here, to keep
     * quality; rescoring keeps it better at a fixed cost) */
    h->list_cap = h->params.list_cap;
    if (h->image_count > TM_HINT_MAX_IMAGES) h->db = NULL;
    /* rescoring needs the database's patch sketches; the paper's variant
     * ranks by its votes alone */
    h->fwd = h->db ? tm_db_patch_sketches(h->db) : NULL;
    h->rescore = h->fwd && !(h->params.flags & (TM_HINT_FLAG_PAPER | TM_HINT_FLAG_NO_RESCORE));
    h->n_keep = h->rescore ? TM_HINT_CANDIDATES : TM_HINT_TOP;
    h->pair_direct = h->image_count <= TM_HINT_DIRECT_IMAGES &&
                     !(h->params.flags & TM_HINT_FLAG_PAIR_HASH);
    h->pair_limit = h->pair_direct ? TM_HINT_PAIR_LIST : TM_HINT_PAIR_CAP / 4 * 3;
    /* the vote change of every packed count of vote_delta_counted */
    for (uint32_t c = 0; c < 1u << 15; c++) {
        int32_t hi = (int32_t)h->params.match_cap, lo = (int32_t)h->params.match_min;
        int32_t cc = (int32_t)(c >> 10) & 31, co = cc + (int32_t)(c & 31), cn = cc + (int32_t)((c >> 5) & 31);
        int32_t d = (cn < lo ? 0 : cn < hi ? cn : hi) - (co < lo ? 0 : co < hi ? co : hi);
        h->delta_w[c] = (int8_t)(d < -127 ? -127 : d > 127 ? 127 : d);
    }
    if (h->pair_direct)   /* only the part this database uses */
        memset(h->pdirect, 0, (size_t)h->image_count * TM_BICE_DB_GRID * TM_BICE_DB_GRID *
                              sizeof h->pdirect[0]);
    tm_hint_reset(h);
    return h->status;
}

void tm_hint_begin_update(tm_static_hint_t *h, const uint8_t *grey,
                          tm_edgemap_rect_t dirty)
{
    if (!h->db) return;
    memcpy(h->grey, grey, sizeof h->grey);
    dirty = rect_clip(dirty);
    if (rect_empty(dirty) && !h->busy) return;
    h->dirty = rect_union(h->busy ? h->dirty : (tm_edgemap_rect_t){ 0, 0, 0, 0 }, dirty);
    tm_edgemap_rect_t e = { h->dirty.x0 - EDGE_REACH, h->dirty.y0 - EDGE_REACH,
                            h->dirty.x1 + EDGE_REACH, h->dirty.y1 + EDGE_REACH };
    h->erect = rect_clip(e);
    h->srect = rect_union(h->srect, h->erect);
    /* a full table, or one grown mostly by entries that went back to zero,
     * is rebuilt from the stored sketches during the vote phase */
    if (h->votes_full || h->n_vused > h->rebuild_at) h->rebuild = 1;
    h->status = TM_HINT_OK;
    h->phase = TM_HINT_PH_EDGES;
    h->cursor = h->erect.y0;
    h->sub = 0;
    h->busy = 1;
}

/* ---- phase: edge map ------------------------------------------------------- */

static int edges_band_end(const tm_static_hint_t *h)
{
    int rows = EDGE_ITEM_PX / (h->erect.x1 - h->erect.x0 + 2 * EDGE_REACH) - 2 * EDGE_REACH;
    if (rows < 8) rows = 8;
    return h->cursor + rows < h->erect.y1 ? h->cursor + rows : h->erect.y1;
}

static uint32_t edges_cost(const tm_static_hint_t *h)
{
    int y1 = edges_band_end(h);
    uint32_t px = (uint32_t)(y1 - h->cursor + 2 * EDGE_REACH) *
                  (uint32_t)(h->erect.x1 - h->erect.x0 + 2 * EDGE_REACH);
    return 1 + px * COST_EDGE_PER_KPX / 1000;
}

static void edges_run(tm_static_hint_t *h)
{
    int y1 = edges_band_end(h);
    tm_edgemap_rect_t band = { h->erect.x0, h->cursor, h->erect.x1, y1 };
    tm_edgemap_compute_rect(&h->em, h->grey, &h->ework, band);
    h->cursor = y1;
    if (h->cursor >= h->erect.y1) {
        h->phase = TM_HINT_PH_FOLD;
        h->cursor = h->srect.y0 * W + h->srect.x0;
    }
}

/* ---- phase: fold changed edge pixels into the patch histograms ------------- */

/* The patches holding pixel (x, y): columns qx0..qx1, rows qy0..qy1. */
static inline void fold_span(int x, int y, int *qx0, int *qx1, int *qy0, int *qy1)
{
    const int S = TM_BICE_QUERY_STRIDE, P = TM_BICE_PATCH;
    *qx0 = x >= P ? (x - P) / S + 1 : 0;
    *qy0 = y >= P ? (y - P) / S + 1 : 0;
    *qx1 = x / S < TM_HINT_QGRID ? x / S : TM_HINT_QGRID - 1;
    *qy1 = y / S < TM_HINT_QGRID ? y / S : TM_HINT_QGRID - 1;
}

/* Adds sign × the share of an edge pixel (m, q) at (x, y) to every patch
 * histogram holding it, marking those it reaches dirty.  Returns the
 * histogram updates done. */
/* fold_share's loops over the patches, for one or two orientation parts
 * (`two` constant: each case compiles to its own tight loop). */
static inline __attribute__((always_inline))
void fold_grid(tm_static_hint_t *h, int x, int y, int qx0, int qx1, int qy0, int qy1,
               unsigned q, int b0, int s0, uint32_t v0, int b1, int s1, uint32_t v1, int two)
{
    const int S = TM_BICE_QUERY_STRIDE;
    const tm_bice_work_t *bw = &h->bwork;
    for (int qy = qy0; qy <= qy1; qy++) {
        tm_bice_hist_t *hist = &h->qhist[qy * TM_HINT_QGRID + qx0];
        uint8_t *dirty = &h->qdirty[qy * TM_HINT_QGRID + qx0];
        const int py = y - qy * S;
        for (int px = x - qx0 * S; px > x - qx1 * S - S; px -= S, hist++, dirty++) {
            tm_bice_frame_t f;
            if (!tm_bice_pixel_frame(bw, px, py, q, &f)) continue;
            tm_bice_hist_part(hist, &f, b0, s0, v0);
            if (two) tm_bice_hist_part(hist, &f, b1, s1, v1);
            *dirty = 1;
        }
    }
}

static __attribute__((noinline)) uint32_t fold_share(tm_static_hint_t *h, int x, int y,
                                                     unsigned m, unsigned q, int sign)
{
    const int S = TM_BICE_QUERY_STRIDE;
    int qx0, qx1, qy0, qy1;
    fold_span(x, y, &qx0, &qx1, &qy0, &qy1);
    const tm_bice_work_t *bw = &h->bwork;
    /* the orientation parts, read once (the histogram stores could alias
     * them); two at most without the orientation blur */
    const tm_bice_ori_t *o = &bw->ori[q];
    const int n = o->n;
    const uint32_t sm = sign < 0 ? 0u - m : m;      /* wrapping: exact removal */
    if (n == 1)
        fold_grid(h, x, y, qx0, qx1, qy0, qy1, q, o->base[0], o->sign[0], sm * o->w[0], 0, 1, 0, 0);
    else if (n == 2)
        fold_grid(h, x, y, qx0, qx1, qy0, qy1, q, o->base[0], o->sign[0], sm * o->w[0],
                  o->base[1], o->sign[1], sm * o->w[1], 1);
    else
        for (int qy = qy0; qy <= qy1; qy++)
            for (int qx = qx0; qx <= qx1; qx++) {
                int p = qy * TM_HINT_QGRID + qx;
                if (tm_bice_hist_pixel(bw, &h->qhist[p], x - qx * S, y - qy * S, m, q, sign))
                    h->qdirty[p] = 1;
            }
    return (uint32_t)((qx1 - qx0 + 1) * (qy1 - qy0 + 1));
}

/* One pixel whose edge value went from (om, oo) to (nm, no): out of, and
 * back into, the histogram of every query patch that holds it (≤ 4 × 4).
 * Returns the histogram updates done. */
static uint32_t fold_pixel(tm_static_hint_t *h, int x, int y,
                           unsigned om, unsigned oo, unsigned nm, unsigned no)
{
    int dc = (nm != 0) - (om != 0);
    if (dc) {   /* the blank test counts edge pixels */
        int qx0, qx1, qy0, qy1;
        fold_span(x, y, &qx0, &qx1, &qy0, &qy1);
        for (int qy = qy0; qy <= qy1; qy++)
            for (int qx = qx0; qx <= qx1; qx++) {
                int p = qy * TM_HINT_QGRID + qx;
                h->qcount[p] = (uint16_t)(h->qcount[p] + dc);
                h->qdirty[p] = 1;
            }
    }
    /* the share is linear in the strength: a pixel whose orientation did
     * not change moves by the difference alone */
    if (om && nm && oo == no)
        return fold_share(h, x, y, nm > om ? nm - om : om - nm, no, nm > om ? 1 : -1);
    uint32_t n = 0;
    if (om) n += fold_share(h, x, y, om, oo, -1);
    if (nm) n += fold_share(h, x, y, nm, no, +1);
    return n;
}

/* Folds the pixels of srect where the edge map differs from what the
 * histograms hold, from the cursor (a pixel index) on, until FOLD_ITEM
 * units of work are spent; compares 8 pixels at a time. */
static __attribute__((noinline)) void fold_run(tm_static_hint_t *h)
{
    const tm_edgemap_rect_t r = h->srect;
    uint32_t work = 0;                 /* in 1/1000 units */
    int y = h->cursor / W, x = h->cursor % W;
    while (y < r.y1) {
        const uint8_t *nm = h->em.mag + y * W, *no = h->em.ori + y * W;
        uint8_t *hm = h->hmag + y * W, *ho = h->hori + y * W;
        while (x < r.x1) {
            int n = r.x1 - x < 8 ? r.x1 - x : 8;
            uint64_t a = 0, b = 0, c = 0, d = 0;
            memcpy(&a, nm + x, (size_t)n); memcpy(&b, hm + x, (size_t)n);
            memcpy(&c, no + x, (size_t)n); memcpy(&d, ho + x, (size_t)n);
            work += FOLD_SCAN_MILLI;
            if (a != b || c != d) {
                for (int i = 0; i < n; i++) {
                    unsigned om = hm[x + i], nmv = nm[x + i];
                    unsigned oo = ho[x + i], nov = no[x + i];
                    if (om == nmv && (!om || oo == nov)) continue;
                    work += fold_pixel(h, x + i, y, om, oo, nmv, nov) * FOLD_UPDATE_MILLI;
                    hm[x + i] = (uint8_t)nmv;
                    ho[x + i] = (uint8_t)nov;
                    h->stats.pixels_folded++;
                }
            }
            x += n;
            if (work >= FOLD_ITEM * 1000u) break;
        }
        if (x >= r.x1) { x = r.x0; y++; }
        if (work >= FOLD_ITEM * 1000u) break;
    }
    h->item_units = 1 + work / 1000u;
    if (y >= r.y1) {
        h->srect = (tm_edgemap_rect_t){ 0, 0, 0, 0 };
        h->phase = TM_HINT_PH_DESCRIBE;
        h->cursor = 0;
    } else {
        h->cursor = y * W + x;
    }
}

/* ---- phase: describe -------------------------------------------------------- */

static void describe_run(tm_static_hint_t *h)
{
    int p = h->cursor++;
    tm_bice_t d;
    int ok = tm_bice_hist_describe(&h->qhist[p], h->qcount[p], TM_BICE_BLANK_QUERY_PERMILLE,
                                   &d, &h->bwork);
    h->qvalid[p] = 0;
    if (ok) {
        tm_minhash_sketch(&h->mh, &d, h->qsk[p]);
        h->qvalid[p] = h->qsk[p][0] != TM_MINHASH_EMPTY;
    }
    h->qpost_cap[p] = UINT32_MAX;       /* counted by the first vote_cost */
    h->stats.patches_described++;
    if (h->cursor >= TM_HINT_QPATCHES) {
        h->phase = TM_HINT_PH_VOTE;
        h->cursor = 0;
        h->sub = h->rebuild ? -1 : 0;
    }
}

/* ---- phase: vote ------------------------------------------------------------- */

/* Does patch p need (re)voting in this update? */
static int vote_needed(const tm_static_hint_t *h, int p)
{
    if (h->qvalid[p] != h->vvalid[p]) return 1;
    if (!h->qvalid[p]) return 0;
    return memcmp(h->qsk[p], h->vsk[p], sizeof h->qsk[p]) != 0;
}

/* The lists the current vote item visits; returns total postings. */
static uint32_t vote_lists(const tm_static_hint_t *h, const uint32_t *sk,
                           const uint32_t *lists[TM_MINHASH_N], uint32_t lens[TM_MINHASH_N],
                           uint32_t *stopped)
{
    uint32_t total = 0;
    uint32_t cap = (h->params.flags & TM_HINT_FLAG_PAPER) ? UINT32_MAX : h->list_cap;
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
    if ((h->params.flags & TM_HINT_FLAG_PAPER) || h->list_cap >= UINT32_MAX - 1) return UINT32_MAX - 1;
    return h->list_cap;
}

/* Patch p's lists for its current sketches (qlp/qll, looked up once per
 * description) and for the sketches that voted (vlp/vll, taken over from
 * q when it votes): an update looks each sketch up once, not three times
 * (cost estimate, old votes, new votes). */
static void qlists_fill(tm_static_hint_t *h, int p)
{
    if (h->qpost_cap[p] == lists_tag(h)) return;
    uint32_t stopped = 0;
    h->qpost[p] = vote_lists(h, h->qsk[p], h->qlp[p], h->qll[p], &stopped);
    h->qstop[p] = (uint16_t)stopped;
    h->qpost_cap[p] = lists_tag(h);
}

static void vlists_fill(tm_static_hint_t *h, int p)
{
    if (h->vpost_cap[p] == lists_tag(h)) return;
    h->vpost[p] = vote_lists(h, h->vsk[p], h->vlp[p], h->vll[p], NULL);
    h->vpost_cap[p] = lists_tag(h);
}

/* Patch p's current sketches have voted. */
static void vlists_take(tm_static_hint_t *h, int p)
{
    memcpy(h->vsk[p], h->qsk[p], sizeof h->vsk[p]);
    memcpy(h->vlp[p], h->qlp[p], sizeof h->vlp[p]);
    memcpy(h->vll[p], h->qll[p], sizeof h->vll[p]);
    h->vpost[p] = h->qpost[p];
    h->vpost_cap[p] = h->qpost_cap[p];
}

/* ---- pair counting: per database patch, how many of this query patch's
 * sketches it shares.  Direct (the usual case): one uint16 per database
 * patch (pdirect, image · 81 + patch), cleared again after each query
 * patch, so a posting costs one load and one store.  Hashed (databases of
 * more than TM_HINT_DIRECT_IMAGES images, or TM_HINT_FLAG_PAIR_HASH): an
 * open-addressing table of TM_HINT_PAIR_CAP slots with a stamp per slot.
 * Both keep the list of database patches counted (plist: postings when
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
    ps->pd = h->pdirect;
    ps->pl = h->plist;
    ps->n = 0;
    if (direct) return;
    if (++h->stamp == 0) {
        memset(h->pstamp, 0, sizeof h->pstamp);
        h->stamp = 1;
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
    const uint16_t stamp = h->stamp;
    uint32_t s = (e * 0x9E3779B1u) >> (32 - TM_HINT_PAIR_BITS);
    for (;;) {
        if (h->pstamp[s] != stamp) {
            h->pstamp[s] = stamp;
            h->pkey[s] = e;
            h->pcount[s] = inc;
            ps->pl[ps->n++] = s;
            return;
        }
        if (h->pkey[s] == e) { h->pcount[s] = (uint16_t)(h->pcount[s] + inc); return; }
        s = (s + 1) & (TM_HINT_PAIR_CAP - 1);
    }
}

/* Counts a whole posting list; direct counters are asked for a few
 * postings ahead (the counter array outgrows the first-level cache, and
 * the postings of a list land on it at random). */
#define PAIR_PREFETCH 16
static inline __attribute__((always_inline))
void pair_add_list(pairs_t *ps, const uint32_t *l, uint32_t n, uint16_t inc, int direct)
{
    uint32_t i = 0;
    if (direct)
        for (; i + PAIR_PREFETCH < n; i++) {
            __builtin_prefetch(&ps->pd[direct_index(l[i + PAIR_PREFETCH])], 1);
            pair_add(ps, l[i], inc, 1);
        }
    for (; i < n; i++) pair_add(ps, l[i], inc, direct);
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
    const uint16_t stamp = h->stamp;
    uint32_t s = (e * 0x9E3779B1u) >> (32 - TM_HINT_PAIR_BITS);
    while (h->pstamp[s] == stamp) {
        if (h->pkey[s] == e) { h->pcount[s] = (uint16_t)(h->pcount[s] + inc); return; }
        s = (s + 1) & (TM_HINT_PAIR_CAP - 1);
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
    *count = ps->h->pcount[s];
    return ps->h->pkey[s];
}

/* The vote key of database patch e seen from the query patch whose bins
 * start at (bx0, by0): its image and the bin of the translation
 * t = 30·px − 15·qx, (t + 240) / 15 = 2·px − qx + 16. */
static inline uint32_t vote_key_of(uint32_t e, int bx0, int by0)
{
    uint32_t img = e / TM_DB_PATCHES_PER_IMAGE, patch = e - img * TM_DB_PATCHES_PER_IMAGE;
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
 * old/new count from delta_w; a zero weight casts nothing.  Specialised
 * by the constants delta, direct and dense. */
static inline __attribute__((always_inline))
void pairs_vote(tm_static_hint_t *h, pairs_t *ps, int bx0, int by0, int sign,
                int delta, int direct, int dense)
{
    const int32_t cap = (int32_t)h->params.match_cap, lo = (int32_t)h->params.match_min;
    const int8_t *dw = h->delta_w;
    const uint32_t n = ps->n;
    h->stats.pairs_counted += n;
    vbatch_t b;
    vbatch_begin(&b, h);
    for (uint32_t j = 0; j < n; j++) {
        uint16_t c;
        uint32_t e = pair_take(ps, j, &c, direct);
        int8_t w = delta ? dw[c] : c >= lo ? (int8_t)(sign * (c < cap ? c : cap)) : 0;
        if (w) vbatch_put(&b, vote_key_of(e, bx0, by0), w, dense);
    }
    votes_t v;
    votes_begin(&v, h);
    vbatch_cast_in(&v, &b, dense);
    h->stats.votes_cast += b.n;
}

static inline __attribute__((always_inline))
void pairs_vote_any(tm_static_hint_t *h, pairs_t *ps, int bx0, int by0, int sign, int delta, int direct)
{
    if (h->vdense) pairs_vote(h, ps, bx0, by0, sign, delta, direct, 1);
    else pairs_vote(h, ps, bx0, by0, sign, delta, direct, 0);
}

/* Capped votes (sign · min(count, cap)) of the postings in lists. */
static inline __attribute__((always_inline))
void vote_counted(tm_static_hint_t *h, const uint32_t *const *lists, const uint32_t *lens,
                  int bx0, int by0, int sign, int direct)
{
    pairs_t ps;
    pair_begin(&ps, h, direct);
    for (int t = 0; t < TM_MINHASH_N; t++)
        pair_add_list(&ps, lists[t], lens[t], 1, direct);
    pairs_vote_any(h, &ps, bx0, by0, sign, 0, direct);
}

/* Votes of query patch p with sketches sk, times sign (design §4.1: every
 * database patch found votes for its image, weighted by how many sketches
 * matched, capped, in its translation bin). */
static void vote_patch(tm_static_hint_t *h, int p, int sign)
{
    const uint32_t *const *lists;
    const uint32_t *lens;
    uint32_t total;
    if (sign > 0) {
        qlists_fill(h, p);
        lists = h->qlp[p]; lens = h->qll[p]; total = h->qpost[p];
        h->stats.lists_stopped += h->qstop[p];
    } else {
        vlists_fill(h, p);
        lists = h->vlp[p]; lens = h->vll[p]; total = h->vpost[p];
    }
    h->stats.postings_visited += total;
    int qx = p % TM_HINT_QGRID, qy = p / TM_HINT_QGRID;
    /* bin of t = 30·px − 15·qx: (t + 240) / 15 = 2·px − qx + 16 */
    int bx0 = 16 - qx, by0 = 16 - qy;
    int paper = (h->params.flags & TM_HINT_FLAG_PAPER) != 0;
    if (paper || total > h->pair_limit) {
        /* uncapped count = one vote per matching sketch table (the paper's
         * weighting; also the fallback when the pair counter would fill) */
        if (!paper) h->stats.pair_overflows++;
        votes_t v;
        votes_begin(&v, h);
        for (int t = 0; t < TM_MINHASH_N; t++)
            for (uint32_t i = 0; i < lens[t]; i++)
                votes_add(&v, vote_key_of(lists[t][i], bx0, by0), sign);
        h->stats.votes_cast += total;
        return;
    }
    /* count, per database patch, the sketches it shares with this patch */
    if (h->pair_direct) vote_counted(h, lists, lens, bx0, by0, sign, 1);
    else vote_counted(h, lists, lens, bx0, by0, sign, 0);
}

/* The one-pass delta of vote_patch_delta over the old lists (ol) and the
 * new ones (nl).  Counts: bits 0–4 the old sketches' count over the tables
 * whose sketch changed, bits 5–9 the new ones', bits 10–14 the count over
 * the unchanged tables (each ≤ TM_MINHASH_N = 20 < 32).  Only database
 * patches found in a changed table can change weight, so the unchanged
 * tables are only probed, for the patches already counted. */
static inline __attribute__((always_inline))
void vote_delta_counted(tm_static_hint_t *h,
                        const uint32_t *const *ol, const uint32_t *olen,
                        const uint32_t *const *nl, const uint32_t *nlen,
                        int bx0, int by0, int direct)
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
        for (uint32_t i = 0; i < nlen[t]; i++) pair_bump(&ps, nl[t][i], 1u << 10, direct);
    }
    pairs_vote_any(h, &ps, bx0, by0, 0, 1, direct);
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
    if (h->params.flags & TM_HINT_FLAG_PAPER) return 0;
    vlists_fill(h, p);
    qlists_fill(h, p);
    const uint32_t *const *ol = h->vlp[p], *const *nl = h->qlp[p];
    const uint32_t *olen = h->vll[p], *nlen = h->qll[p];
    uint32_t ot = h->vpost[p], nt = h->qpost[p], stopped = h->qstop[p];
    if (ot > h->pair_limit || nt > h->pair_limit) return 0;
    uint32_t visit = 0;
    for (int t = 0; t < TM_MINHASH_N; t++)
        visit += (ol[t] == nl[t] && olen[t] == nlen[t]) ? nlen[t] : olen[t] + nlen[t];
    if (visit > h->pair_limit) return 0;
    h->stats.lists_stopped += stopped;
    h->stats.postings_visited += visit;
    int qx = p % TM_HINT_QGRID, qy = p / TM_HINT_QGRID;
    int bx0 = 16 - qx, by0 = 16 - qy;
    if (h->pair_direct) vote_delta_counted(h, ol, olen, nl, nlen, bx0, by0, 1);
    else vote_delta_counted(h, ol, olen, nl, nlen, bx0, by0, 0);
    return 1;
}

/* Items of the vote phase: sub −1 clears the table (rebuild), then per
 * patch sub 0 subtracts the old votes, sub 1 adds the new ones. */
static uint32_t vote_cost(tm_static_hint_t *h)
{
    if (h->sub < 0) return COST_CLEAR;
    int p = h->cursor;
    if (!(h->qdirty[p] || h->rebuild) || !vote_needed(h, p)) return 0;
    if (h->qvalid[p]) qlists_fill(h, p);     /* fills the list caches */
    if (h->sub == 0) {
        if (!h->vvalid[p]) return 0;
        vlists_fill(h, p);
        uint32_t c = h->vpost[p];
        if (h->qvalid[p]) c += h->qpost[p];    /* the one-pass delta */
        return COST_LOOKUP + c / COST_POSTINGS_PER;
    }
    if (!h->qvalid[p]) return 0;
    return COST_LOOKUP + h->qpost[p] / COST_POSTINGS_PER;
}

static void vote_next_patch(tm_static_hint_t *h)
{
    h->qdirty[h->cursor] = 0;
    h->cursor++;
    h->sub = 0;
    if (h->cursor >= TM_HINT_QPATCHES) {
        if (h->rebuild || h->rebuild_at == 0) {
            /* the next rebuild once half the room left has been taken:
             * a table whose live votes fill most of it is not rebuilt
             * after every stroke, only ever more rarely */
            uint32_t lim = vote_limit(h);
            uint32_t at = h->n_vused + (lim - (h->n_vused < lim ? h->n_vused : lim)) / 2;
            h->rebuild_at = at > lim / 4 * 3 ? at : lim / 4 * 3;
        }
        h->rebuild = 0;
        h->phase = TM_HINT_PH_RANK;
        h->cursor = 0;
        h->n_rank = 0;
        rank_clear(h);
        h->sub = h->hot_valid ? 0 : 1;
    }
}

static void vote_run(tm_static_hint_t *h)
{
    if (h->sub < 0) {
        vote_clear(h);
        memset(h->vvalid, 0, sizeof h->vvalid);
        h->stats.rebuilds++;
        h->sub = 0;
        return;
    }
    int p = h->cursor;
    if (!(h->qdirty[p] || h->rebuild) || !vote_needed(h, p)) {
        vote_next_patch(h);
        return;
    }
    if (h->sub == 0) {
        if (h->vvalid[p] && h->qvalid[p] && vote_patch_delta(h, p)) {
            vlists_take(h, p);
            h->stats.patches_revoted++;
            vote_next_patch(h);
            return;
        }
        if (h->vvalid[p]) vote_patch(h, p, -1);
        h->vvalid[p] = 0;
        h->sub = 1;
        return;
    }
    if (h->qvalid[p]) {
        vote_patch(h, p, +1);
        vlists_take(h, p);
        h->vvalid[p] = 1;
        h->stats.patches_revoted++;
    }
    vote_next_patch(h);
}

/* ---- phase: rank --------------------------------------------------------------- */

/* Total order of candidate (score, image, bin): higher score first, then the
 * lower image id, then the lower bin. */
static int match_better(int32_t s, uint32_t img, int bin, const tm_hint_match_t *m)
{
    if (s != m->score) return s > m->score;
    if (img != m->image) return img < m->image;
    return bin < ((m->ty + 240) / TM_HINT_BIN_PX) * NB + (m->tx + 240) / TM_HINT_BIN_PX;
}

static void match_set(tm_hint_match_t *m, uint32_t img, int32_t s, int bin)
{
    memset(m, 0, sizeof *m);
    m->image = img;
    m->score = s;
    m->tx = (bin % NB) * TM_HINT_BIN_PX - 240;
    m->ty = (bin / NB) * TM_HINT_BIN_PX - 240;
}

static int match_bin(const tm_hint_match_t *m)
{
    return ((m->ty + 240) / TM_HINT_BIN_PX) * NB + (m->tx + 240) / TM_HINT_BIN_PX;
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

static inline uint32_t rmap_home(uint32_t img) { return (img * 0x9E3779B1u) >> (32 - TM_HINT_RMAP_BITS); }

static int rmap_find(const tm_static_hint_t *h, uint32_t img)
{
    const uint32_t mask = (1u << TM_HINT_RMAP_BITS) - 1;
    for (uint32_t s = rmap_home(img);; s = (s + 1) & mask) {
        if (h->rmap_img[s] == img + 1) return (int)s;
        if (!h->rmap_img[s]) return -1;
    }
}

static uint32_t rmap_insert(tm_static_hint_t *h, uint32_t img, uint32_t pos)
{
    const uint32_t mask = (1u << TM_HINT_RMAP_BITS) - 1;
    uint32_t s = rmap_home(img);
    while (h->rmap_img[s]) s = (s + 1) & mask;
    h->rmap_img[s] = img + 1;
    h->rmap_pos[s] = (uint16_t)pos;
    return s;
}

static void rmap_delete(tm_static_hint_t *h, uint32_t s)
{
    const uint32_t mask = (1u << TM_HINT_RMAP_BITS) - 1;
    uint32_t j = s;
    for (;;) {
        j = (j + 1) & mask;
        if (!h->rmap_img[j]) break;
        uint32_t home = rmap_home(h->rmap_img[j] - 1);
        /* j's entry may move back to s unless its home lies in (s, j] */
        if (((j - home) & mask) < ((j - s) & mask)) continue;
        h->rmap_img[s] = h->rmap_img[j];
        h->rmap_pos[s] = h->rmap_pos[j];
        h->rheap[h->rmap_pos[s]].mslot = (uint16_t)s;
        s = j;
    }
    h->rmap_img[s] = 0;
}

static inline void rheap_put(tm_static_hint_t *h, uint32_t i, tm_hint_rk_t e)
{
    h->rheap[i] = e;
    h->rmap_pos[e.mslot] = (uint16_t)i;
}

static void rheap_up(tm_static_hint_t *h, uint32_t i)
{
    tm_hint_rk_t e = h->rheap[i];
    while (i > 0) {
        uint32_t p = (i - 1) / 2;
        if (!rk_worse(e.score, e.key, h->rheap[p].score, h->rheap[p].key)) break;
        rheap_put(h, i, h->rheap[p]);
        i = p;
    }
    rheap_put(h, i, e);
}

static void rheap_down(tm_static_hint_t *h, uint32_t i)
{
    const uint32_t n = (uint32_t)h->n_heap;
    tm_hint_rk_t e = h->rheap[i];
    for (;;) {
        uint32_t c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n && rk_worse(h->rheap[c + 1].score, h->rheap[c + 1].key, h->rheap[c].score, h->rheap[c].key)) c++;
        if (!rk_worse(h->rheap[c].score, h->rheap[c].key, e.score, e.key)) break;
        rheap_put(h, i, h->rheap[c]);
        i = c;
    }
    rheap_put(h, i, e);
}

static void rank_clear(tm_static_hint_t *h)
{
    for (int i = 0; i < h->n_heap; i++) h->rmap_img[h->rheap[i].mslot] = 0;
    h->n_heap = 0;
    h->rank_best = 0;
}

/* Candidates for rescoring must also hold 1/TM_HINT_CANDIDATE_SHARE of
 * the best image's votes: where votes are flat (a sparse sketch, a large
 * database), the K-th image's are noise, and this keeps the ranking, its
 * hot list and the rescoring to the images that can matter.  The set is
 * still a function of the votes alone (the best is the table's maximum). */
static inline int32_t rank_rel_floor(const tm_static_hint_t *h)
{
    return h->rescore ? (h->rank_best + TM_HINT_CANDIDATE_SHARE - 1) / TM_HINT_CANDIDATE_SHARE : 0;
}

/* The score an offer must reach to enter: the root's once the heap is
 * full, and the share of the best. */
static inline int32_t rank_floor(const tm_static_hint_t *h)
{
    int32_t f = h->n_heap == h->n_keep ? h->rheap[0].score : 1, r = rank_rel_floor(h);
    return f > r ? f : r;
}

/* Offers vote slot `slot` (its value at least the floor). */
static void rank_offer(tm_static_hint_t *h, uint32_t slot)
{
    int32_t v = h->vslot[slot].val;
    uint32_t key = h->vslot[slot].key;
    if (v > h->rank_best) h->rank_best = v;
    /* an entry that does not beat the root cannot change the heap (an
     * image already in it holds a value at least the root's) */
    if (h->n_heap == h->n_keep && !rk_worse(h->rheap[0].score, h->rheap[0].key, v, key)) return;
    uint32_t img = (key - 1) / (NB * NB);
    int m = rmap_find(h, img);
    if (m >= 0) {
        uint32_t i = h->rmap_pos[m];
        if (rk_worse(h->rheap[i].score, h->rheap[i].key, v, key)) {
            h->rheap[i].score = v;
            h->rheap[i].key = key;
            rheap_down(h, i);          /* better: away from the root */
        }
        return;
    }
    if (h->n_heap < h->n_keep) {
        uint32_t i = (uint32_t)h->n_heap++;
        tm_hint_rk_t e = { v, key, (uint16_t)rmap_insert(h, img, i) };
        h->rheap[i] = e;
        rheap_up(h, i);
        return;
    }
    rmap_delete(h, h->rheap[0].mslot);
    tm_hint_rk_t e = { v, key, (uint16_t)rmap_insert(h, img, 0) };
    h->rheap[0] = e;
    rheap_down(h, 0);
}

/* The heap's images, best first, into rank[] (heapsort: the worst goes to
 * the back), and the heap emptied. */
static void rank_take(tm_static_hint_t *h)
{
    int n = h->n_heap;
    for (int i = 0; i < n; i++) h->rmap_img[h->rheap[i].mslot] = 0;
    for (int k = n - 1; k > 0; k--) {
        tm_hint_rk_t t = h->rheap[0];
        h->rheap[0] = h->rheap[k];
        h->n_heap = k;
        /* sift without the map (it is cleared) */
        uint32_t i = 0;
        tm_hint_rk_t e = h->rheap[0];
        for (;;) {
            uint32_t c = 2 * i + 1;
            if (c >= (uint32_t)k) break;
            if (c + 1 < (uint32_t)k && rk_worse(h->rheap[c + 1].score, h->rheap[c + 1].key, h->rheap[c].score, h->rheap[c].key)) c++;
            if (!rk_worse(h->rheap[c].score, h->rheap[c].key, e.score, e.key)) break;
            h->rheap[i] = h->rheap[c];
            i = c;
        }
        h->rheap[i] = e;
        h->rheap[k] = t;
    }
    /* best first now; those below the final share of the best go */
    const int32_t rel = rank_rel_floor(h);
    while (n > 0 && h->rheap[n - 1].score < rel) n--;
    for (int i = 0; i < n; i++) {
        uint32_t k = h->rheap[i].key - 1;
        match_set(&h->rank[i], k / (NB * NB), h->rheap[i].score, (int)(k % (NB * NB)));
    }
    h->n_rank = n;
    h->n_heap = 0;
    h->rank_best = 0;
}

/* The first min(n, TM_HINT_TOP) of r, best first, by selection (the rest
 * stay in r, in any order). */
static void matches_select_top(tm_hint_match_t *r, int n)
{
    int k = n < TM_HINT_TOP ? n : TM_HINT_TOP;
    for (int i = 0; i < k; i++) {
        int b = i;
        for (int j = i + 1; j < n; j++)
            if (match_better(r[j].score, r[j].image, match_bin(&r[j]), &r[b])) b = j;
        tm_hint_match_t t = r[i]; r[i] = r[b]; r[b] = t;
    }
}

/* The kept matches become the top (after rescoring, when it is on). */
static void top_set(tm_static_hint_t *h)
{
    matches_select_top(h->rank, h->n_rank);
    h->n_top = h->n_rank < TM_HINT_TOP ? h->n_rank : TM_HINT_TOP;
    memcpy(h->top, h->rank, (size_t)h->n_top * sizeof h->top[0]);
    h->phase = TM_HINT_PH_ALIGN_PREP;
    h->cursor = 0;
    h->sub = 0;
}

static void rank_finish(tm_static_hint_t *h)
{
    rank_take(h);
    h->stats.votes_used = h->n_vused;
    h->stats.hot_listed = h->hot_valid ? h->n_hot : 0;
    if (h->rescore && h->n_rank > 0) {
        h->phase = TM_HINT_PH_RESCORE;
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
static uint32_t rank_cost(const tm_static_hint_t *h)
{
    if (h->sub == 0) return 1 + h->n_hot / COST_HOT_PER;
    return COST_RANK_CHUNK;
}

/* The hot list's threshold for a K-th score s: ⅔ of it, at least 1. */
static inline int32_t hot_floor(int32_t s) { return s * 2 / 3 > 1 ? s * 2 / 3 : 1; }

static void rank_run(tm_static_hint_t *h)
{
    if (h->sub == 0) {
        uint32_t n = 0;
        for (uint32_t j = 0; j < h->n_hot; j++) {
            uint32_t slot = h->hot[j];
            int32_t v = h->vslot[slot].val;
            if (v < h->hot_thr) { h->vhot[slot] = 0; continue; }
            h->hot[n++] = slot;
            if (v >= rank_floor(h)) rank_offer(h, slot);
        }
        h->n_hot = n;
        /* exact when every image at or above the floor has its best slot
         * listed, i.e. the floor is at least the list's threshold (a full
         * heap's root always is) */
        if (h->n_heap > 0 && (h->n_heap == h->n_keep || rank_rel_floor(h) >= h->hot_thr)) {
            rank_finish(h);
            return;
        }
        rank_clear(h);                 /* too few: the full scan */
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
    if (end > h->n_vused) end = h->n_vused;
    const uint32_t *vu = h->vused;
    const tm_hint_vslot_t *vs = h->vslot;
    int32_t hf = hot_floor(floor_score);
    for (uint32_t j = (uint32_t)h->cursor; j < end; j++) {
        if (j + VOTE_PREFETCH < end) __builtin_prefetch(&vs[vu[j + VOTE_PREFETCH]]);
        uint32_t slot = vu[j];
        int32_t v = vs[slot].val;
        if (v < hf) continue;
        if (h->n_hot < TM_HINT_HOT_CAP) h->hot[h->n_hot++] = slot;
        else h->hot_over = 1;
        if (v < floor_score) continue;
        rank_offer(h, slot);
        floor_score = rank_floor(h);
        hf = hot_floor(floor_score);
    }
    h->cursor = (int)end;
    if (end < h->n_vused) return;
    int32_t sk = rank_floor(h);
    h->hot_thr = hot_floor(sk);
    uint32_t n = 0;
    for (uint32_t j = 0; j < h->n_hot; j++) {
        uint32_t slot = h->hot[j];
        if (vs[slot].val < h->hot_thr) continue;
        h->vhot[slot] = 1;
        h->hot[n++] = slot;
    }
    h->n_hot = n;
    h->hot_valid = !h->hot_over;
    if (!h->hot_valid) hot_clear(h);
    rank_finish(h);
}

/* ---- phase: rescore ------------------------------------------------------------ */

/* The index votes leave out the stop-listed lists, so a candidate's votes
 * undercount it by what its common patches share with the sketch.  Each of
 * the TM_HINT_CANDIDATES best images by index votes is therefore scored
 * again, exactly, from the database's patch sketches (hintdb.h): in the
 * bins around its best one, every query patch and the database patch at
 * that translation compare their 20 sketches, and the pair weighs
 * min(shared, cap) when it shares at least match_min, as in voting.  That
 * is the vote the bin would hold without a stop-list, for a cost that does
 * not depend on the database's size.  The top TM_HINT_TOP by the new score
 * go on to alignment. */

/* Sketches a query patch and a database patch share (same table), four
 * tables to a vector compare (NEON on the board, SSE2 on x86). */
typedef uint32_t sk4_t __attribute__((vector_size(16)));
static inline sk4_t sk4_load(const uint32_t *p)
{
    sk4_t v;
    memcpy(&v, p, sizeof v);
    return v;
}

_Static_assert(TM_MINHASH_N == 20, "sketches_shared is unrolled for 20 tables");
static inline uint32_t sketches_shared(const uint32_t *q, const uint32_t *d)
{
    /* −1 (all ones) where equal; five independent compares, one sum */
    sk4_t e0 = (sk4_t)(sk4_load(q) == sk4_load(d)), e1 = (sk4_t)(sk4_load(q + 4) == sk4_load(d + 4));
    sk4_t e2 = (sk4_t)(sk4_load(q + 8) == sk4_load(d + 8)), e3 = (sk4_t)(sk4_load(q + 12) == sk4_load(d + 12));
    sk4_t e4 = (sk4_t)(sk4_load(q + 16) == sk4_load(d + 16));
    sk4_t acc = (e0 + e1) + (e2 + e3) + e4;
    acc += __builtin_shufflevector(acc, acc, 2, 3, 0, 1);
    acc += __builtin_shufflevector(acc, acc, 1, 0, 3, 2);
    return 0u - acc[0];
}

/* Per row of query patches, a bit per valid patch (bit qx). */
static void query_rows(const tm_static_hint_t *h, uint32_t rows[TM_HINT_QGRID])
{
    for (int qy = 0; qy < TM_HINT_QGRID; qy++) {
        uint32_t m = 0;
        for (int qx = 0; qx < TM_HINT_QGRID; qx++) m |= (uint32_t)(h->qvalid[qy * TM_HINT_QGRID + qx] != 0) << qx;
        rows[qy] = m;
    }
}

/* Exact vote of image in bin (bx, by): the database patch (px, py) meets
 * the query patch (2·px + 16 − bx, 2·py + 16 − by) (vote_key_of), so in a
 * row the query patches of one parity take part; only valid ones are
 * visited (rows), and blank database patches cost one load. */
static int32_t rescore_bin(const tm_static_hint_t *h, const uint32_t rows[TM_HINT_QGRID],
                           uint32_t image, int bx, int by)
{
    const uint32_t *d0 = h->fwd + (size_t)image * TM_DB_PATCHES_PER_IMAGE * TM_MINHASH_N;
    const uint32_t lo = h->params.match_min ? h->params.match_min : 1, cap = h->params.match_cap;
    /* query columns qx = 2·px + 16 − bx for px in 0..8: parity of bx, from
     * 16 − bx up to 32 − bx */
    int c0 = 16 - bx;
    uint32_t cols = 0;
    for (int px = 0; px < TM_BICE_DB_GRID; px++) {
        int qx = c0 + 2 * px;
        if (qx >= 0 && qx < TM_HINT_QGRID) cols |= 1u << qx;
    }
    int32_t score = 0;
    for (int py = 0; py < TM_BICE_DB_GRID; py++) {
        int qy = 2 * py + 16 - by;
        if (qy < 0) continue;
        if (qy >= TM_HINT_QGRID) break;
        const uint32_t *drow = d0 + (size_t)py * TM_BICE_DB_GRID * TM_MINHASH_N;
        const uint32_t (*qrow)[TM_MINHASH_N] = h->qsk + qy * TM_HINT_QGRID;
        for (uint32_t m = rows[qy] & cols; m; m &= m - 1) {
            int qx = __builtin_ctz(m);
            const uint32_t *d = drow + (size_t)((qx - c0) / 2) * TM_MINHASH_N;
            if (d[0] == TM_MINHASH_EMPTY) continue;      /* not indexed */
            uint32_t c = sketches_shared(qrow[qx], d);
            if (c >= lo) score += (int32_t)(c < cap ? c : cap);
        }
    }
    return score;
}

int32_t tm_hint_rescore_bin(const tm_static_hint_t *h, uint32_t image, int bx, int by)
{
    if (!h->fwd || image >= h->image_count || bx < 0 || by < 0 || bx >= NB || by >= NB) return 0;
    uint32_t rows[TM_HINT_QGRID];
    query_rows(h, rows);
    return rescore_bin(h, rows, image, bx, by);
}

#define RESCORE_ITEM 8      /* candidates per item */

static void rescore_run(tm_static_hint_t *h)
{
    int end = h->cursor + RESCORE_ITEM;
    if (end > h->n_rank) end = h->n_rank;
    if (h->cursor == 0) query_rows(h, h->qrows);
    /* at the voting bin only: searching its neighbours too gave no better
     * top (eval, README-static.md), and alignment refines the translation */
    for (int i = h->cursor; i < end; i++) {
        tm_hint_match_t *m = &h->rank[i];
        int bin = match_bin(m);
        match_set(m, m->image, rescore_bin(h, h->qrows, m->image, bin % NB, bin / NB), bin);
    }
    h->stats.candidates_rescored += (uint32_t)(end - h->cursor);
    h->cursor = end;
    if (h->cursor >= h->n_rank) top_set(h);
}

/* ---- phase: alignment -------------------------------------------------------- */

/* The sketch at half resolution: per 2×2 block the strongest edge pixel,
 * with its orientation in the 4 coarse bins (0 vertical edge, 2 horizontal,
 * the BICE convention); the alignment points are a uniform subset. */
static void align_prep_run(tm_static_hint_t *h)
{
    uint32_t count = 0;
    for (int y = 0; y < AS; y++) {
        const uint8_t *m0 = h->em.mag + 2 * y * W, *m1 = m0 + W;
        uint8_t *out = h->sk150 + y * AS;
        for (int x = 0; x < AS; x++) {
            uint8_t a = m0[2 * x] > m0[2 * x + 1] ? m0[2 * x] : m0[2 * x + 1];
            uint8_t b = m1[2 * x] > m1[2 * x + 1] ? m1[2 * x] : m1[2 * x + 1];
            out[x] = a > b ? a : b;
            count += out[x] != 0;
        }
    }
    uint32_t step = (count + TM_HINT_ALIGN_POINTS - 1) / TM_HINT_ALIGN_POINTS;
    if (step == 0) step = 1;
    int n = 0;
    uint32_t k = 0, wsum = 0;
    for (int y = 0; y < AS && n < TM_HINT_ALIGN_POINTS; y++)
        for (int x = 0; x < AS && n < TM_HINT_ALIGN_POINTS; x++) {
            if (!h->sk150[y * AS + x]) continue;
            if (k++ % step) continue;
            /* orientation of the strongest of the four pixels */
            int best = -1, bm = -1;
            for (int j = 0; j < 4; j++) {
                int i = (2 * y + (j >> 1)) * W + 2 * x + (j & 1);
                if (h->em.mag[i] > bm) { bm = h->em.mag[i]; best = i; }
            }
            h->ptx[n] = (uint8_t)x;
            h->pty[n] = (uint8_t)y;
            h->pto[n] = (uint8_t)(((h->em.ori[best] + TM_EDGE_ORI_LEVELS / 8) /
                                   (TM_EDGE_ORI_LEVELS / 4)) & 3);
            h->ptw[n] = h->sk150[y * AS + x];
            wsum += h->ptw[n];
            n++;
        }
    h->n_pts = n;
    h->pts_weight = wsum;
    /* the agreement map's denominator (sketch pixels near p) depends on the
     * sketch only: its integral image and the list of sketch pixels are
     * made once here, not once per image */
    const int S = AS + 1;
    int32_t *den = h->integ[1];
    memset(den, 0, S * sizeof *den);
    int ns = 0;
    for (int y = 0; y < AS; y++) {
        int32_t rd = 0;
        const uint8_t *sk = h->sk150 + y * AS;
        int32_t *row = den + (y + 1) * S, *up = den + y * S;
        row[0] = 0;
        for (int x = 0; x < AS; x++) {
            if (sk[x]) { rd++; h->skpix[ns++] = (uint16_t)(y * AS + x); }
            row[x + 1] = up[x + 1] + rd;
        }
    }
    h->n_skpix = ns;
    memset(h->acc, 0, sizeof h->acc);
    h->phase = h->n_top > 0 ? TM_HINT_PH_ALIGN : TM_HINT_PH_BLEND;
    h->cursor = 0;
    h->sub = 0;
}

/* The stored edge image of a database figure (RLE4, FORMAT.md §6) decoded
 * straight to half resolution by 2×2 maximum (thin lines survive); runs of
 * paper are skipped, not written.  The stream was validated at open; the
 * bounds are still checked so a bad one cannot write outside. */
static void edges_decode_half(const tm_db_t *db, uint32_t image, uint8_t *out)
{
    memset(out, 0, TM_HINT_APIX);
    if (image >= tm_db_image_count(db)) return;
    const tm_db_image_rec_t *r = &db->images[image];
    const uint8_t *in = db->edges + r->edge_offset;
    uint32_t len = r->edge_size, pos = 0;
    int x = 0, y = 0;
    /* the stream was checked whole when the database was opened (hintdb.c):
     * every literal run's bytes are inside it */
    while (pos < len && y < W) {
        unsigned c = in[pos++];
        if (c < 0x80) {
            x += (int)c + 1;
            while (x >= W) { x -= W; y++; }
            continue;
        }
        unsigned n = (c & 0x7f) + 1;
        const uint8_t *nib = in + pos;
        for (unsigned k = 0; k < n && y < W;) {
            /* the run's part on this row, two pixels per byte */
            unsigned seg = (unsigned)(W - x) < n - k ? (unsigned)(W - x) : n - k;
            uint8_t *row = out + (y >> 1) * AS;
            for (unsigned e = k + seg; k < e; k++, x++) {
                unsigned b = nib[k >> 1];
                unsigned lv = (k & 1) ? (b & 15) : (b >> 4);
                if (lv) {
                    uint8_t v = (uint8_t)(17 * lv), *d = row + (x >> 1);
                    if (v > *d) *d = v;
                }
            }
            if (x == W) { x = 0; y++; }
        }
        pos += (n + 1) / 2;
    }
}

/* Oriented edge planes of the database image at half resolution: gradient
 * magnitude of its darkness in the plane of its coarse orientation, then
 * each plane combined with half of its two neighbours (orientation-weighted
 * correlation, as the authors do). */
static void align_planes(tm_static_hint_t *h, const uint8_t *d)
{
    memset(h->plane, 0, sizeof h->plane);
    for (int y = 1; y < AS - 1; y++) {
        const uint8_t *r0 = d + (y - 1) * AS, *r1 = d + y * AS, *r2 = d + (y + 1) * AS;
        for (int x = 1; x < AS - 1; x++) {
            /* paper: pixels x .. x+5 read only bytes x−1 .. x+6 of the three
             * rows; when all are zero their gradient is, so skip them
             * (database edge images are mostly paper) */
            if (x + 7 <= AS) {
                uint64_t a, b, c;
                memcpy(&a, r0 + x - 1, 8);
                memcpy(&b, r1 + x - 1, 8);
                memcpy(&c, r2 + x - 1, 8);
                if (!(a | b | c)) { x += 5; continue; }
            }
            int gx = (int)r1[x + 1] - (int)r1[x - 1];
            int gy = (int)r2[x] - (int)r0[x];
            if (!(gx | gy)) continue;
            int ax = gx < 0 ? -gx : gx, ay = gy < 0 ? -gy : gy;
            int o;
            /* tan 22.5° ≈ 0.414 ≈ 53/128 */
            if (ay * 128 < ax * 53) o = 0;
            else if (ax * 128 < ay * 53) o = 2;
            else o = (gx > 0) == (gy > 0) ? 1 : 3;
            /* each plane is combined with half of its two neighbours
             * (orientation-weighted correlation, as the authors do); a
             * pixel has one orientation, so its three planes are set here */
            uint16_t m = (uint16_t)(ax + ay);
            int i = y * AS + x;
            h->plane[o][i] = (uint16_t)(2 * m);
            h->plane[(o + 1) & 3][i] = m;
            h->plane[(o + 3) & 3][i] = m;
        }
    }
}

/* Correlation of the sketch points with the planes shifted by (dx, dy)
 * (half-resolution pixels: point p reads the image at p + (dx, dy)). */
static uint32_t align_score(const tm_static_hint_t *h, int dx, int dy)
{
    uint32_t s = 0;
    const uint8_t *px = h->ptx, *py = h->pty, *po = h->pto;
    const uint16_t *pw = h->ptw;
    const uint16_t *pl = &h->plane[0][0];
    for (int k = 0; k < h->n_pts; k++) {
        unsigned x = (unsigned)(px[k] + dx), y = (unsigned)(py[k] + dy);
        if (x >= AS || y >= AS) continue;
        s += (uint32_t)pw[k] * pl[po[k] * TM_HINT_APIX + y * AS + x];
    }
    return s;
}

/* Box sums of radius r from an integral image (AS+1)². */
static inline int32_t box_sum(const int32_t *ii, int x, int y, int r)
{
    int x0 = x - r < 0 ? 0 : x - r, y0 = y - r < 0 ? 0 : y - r;
    int x1 = x + r + 1 > AS ? AS : x + r + 1, y1 = y + r + 1 > AS ? AS : y + r + 1;
    const int S = AS + 1;
    return ii[y1 * S + x1] - ii[y0 * S + x1] - ii[y1 * S + x0] + ii[y0 * S + x0];
}

#define AGREE_RADIUS 10          /* ≈ 20 query px: "blurred" agreement      */
#define AGREE_INK    34          /* darkness levels below this are texture  */

/* The image of top slot i in query (half-resolution) coordinates: pixel
 * (x, y) of the sketch shows the stored image at (x + ox, y + oy). */
static inline unsigned aligned_at(const uint8_t *img, int x, int y, int ox, int oy)
{
    unsigned xx = (unsigned)(x + ox), yy = (unsigned)(y + oy);
    return xx < AS && yy < AS ? img[yy * AS + xx] : 0;
}

/* Top slot i's image at half resolution.  Decoded images are kept with
 * their id: after a stroke the top 10 are mostly the same figures, so an
 * image decoded in the last update is reused (moved to its new slot)
 * instead of decoded again.  tm_hint_reset forgets them. */
static int align_cached(const tm_static_hint_t *h, uint32_t image)
{
    for (int j = 0; j < TM_HINT_TOP; j++)
        if (h->dec_ok[j] && h->dec_img[j] == image) return j;
    return -1;
}

/* Items of the alignment phase, per top image (h->sub): 0 decodes it to
 * half resolution, 1 builds its oriented planes, 2 searches the shift, 3
 * weights it (agreement map, global weight) into the sum.  Split so that
 * no item is more than a fraction of a slice (design §8). */
static uint32_t align_cost(const tm_static_hint_t *h)
{
    const tm_hint_match_t *m = &h->top[h->cursor];
    switch (h->sub) {
    case 0: {
        if (align_cached(h, m->image) >= 0) return 30;
        uint32_t bytes = m->image < tm_db_image_count(h->db) ? h->db->images[m->image].edge_size : 0;
        return 20 + bytes * COST_DECODE_PER_KB / 1000;
    }
    case 1: return h->n_pts > 0 ? COST_PLANES : 1;
    case 2: return 1 + (uint32_t)h->n_pts * COST_SEARCH_PER_PT;
    default: return COST_AGREE;
    }
}

static void align_search(tm_static_hint_t *h, tm_hint_match_t *m)
{
    int tx2 = m->tx >> 1, ty2 = m->ty >> 1;   /* floor halves */
    int sx = 0, sy = 0;
    uint32_t best = 0;
    if (h->n_pts > 0) {
        best = align_score(h, tx2, ty2);
        if (!(h->params.flags & TM_HINT_FLAG_NO_ALIGN)) {
            /* ±15 in x, then ±15 in y (the authors' search); ties keep the
             * smaller shift */
            for (int s = 1; s <= TM_HINT_ALIGN_RANGE; s++)
                for (int sg = -1; sg <= 1; sg += 2) {
                    uint32_t v = align_score(h, tx2 + sg * s, ty2);
                    if (v > best) { best = v; sx = sg * s; }
                }
            for (int s = 1; s <= TM_HINT_ALIGN_RANGE; s++)
                for (int sg = -1; sg <= 1; sg += 2) {
                    uint32_t v = align_score(h, tx2 + sx, ty2 + sg * s);
                    if (v > best) { best = v; sy = sg * s; }
                }
        }
    }
    m->ax = 2 * (tx2 + sx);
    m->ay = 2 * (ty2 + sy);
    m->align_score = h->pts_weight ? (float)best / ((float)h->pts_weight * 4.0f * 255.0f) : 0.0f;
}

static void align_agree(tm_static_hint_t *h, int i)
{
    tm_hint_match_t *m = &h->top[i];
    const uint8_t *img = h->aligned[i];
    const int ox = m->ax / 2, oy = m->ay / 2;
    /* local weight: the share of nearby sketch edges that this image
     * supports (within 1 px), with a prior of ¼ where there is no sketch,
     * so unsketched parts of a well-matching figure still show (design
     * §4.1: "a blurred per-pixel agreement map").  Only sketch pixels can
     * count, so the numerator map is set from the sketch pixel list. */
    const int S = AS + 1;
    uint8_t *hit = h->d150;                     /* scratch: supported pixels */
    memset(hit, 0, TM_HINT_APIX);
    for (int k = 0; k < h->n_skpix; k++) {
        int p = h->skpix[k], x = p % AS, y = p / AS;
        hit[p] = aligned_at(img, x, y, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x - 1, y, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x + 1, y, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x, y - 1, ox, oy) >= AGREE_INK ||
                 aligned_at(img, x, y + 1, ox, oy) >= AGREE_INK;
    }
    int32_t *num = h->integ[0];
    const int32_t *den = h->integ[1];
    memset(num, 0, S * sizeof *num);
    for (int y = 0; y < AS; y++) {
        int32_t rn = 0;
        const uint8_t *hr = hit + y * AS;
        int32_t *row = num + (y + 1) * S, *up = num + y * S;
        row[0] = 0;
        for (int x = 0; x < AS; x++) {
            rn += hr[x];
            row[x + 1] = up[x + 1] + rn;
        }
    }
    /* global weight: the vote score relative to the best match, times the
     * alignment correlation */
    float g = (float)m->score / (float)(h->top[0].score > 0 ? h->top[0].score : 1);
    g *= 0.5f + m->align_score;
    m->weight = g;
    const float prior = (h->params.flags & TM_HINT_FLAG_PAPER) ? 1.0f : 4.0f;
    /* the image's own pixels, in query coordinates (paper skipped 8 at a
     * time) */
    int y0 = oy > 0 ? 0 : -oy, y1 = AS - (oy > 0 ? oy : 0);
    int x0 = ox > 0 ? 0 : -ox, x1 = AS - (ox > 0 ? ox : 0);
    for (int y = y0; y < y1; y++) {
        const uint8_t *src = img + (y + oy) * AS + ox;
        float *acc = h->acc + y * AS;
        for (int x = x0; x < x1; x++) {
            if (x + 8 <= x1) {
                uint64_t w8;
                memcpy(&w8, src + x, 8);
                if (!w8) { x += 7; continue; }
            }
            unsigned a = src[x];
            if (!a) continue;
            float nn = (float)box_sum(num, x, y, AGREE_RADIUS);
            float dd = (float)box_sum(den, x, y, AGREE_RADIUS);
            acc[x] += g * ((nn + 1.0f) / (dd + prior)) * (float)a;
        }
    }
}

static void align_decode(tm_static_hint_t *h, int i)
{
    uint32_t image = h->top[i].image;
    int j = align_cached(h, image);
    if (j == i) return;
    if (j >= 0) {
        /* swap slots i and j (d150 is free scratch here) */
        memcpy(h->d150, h->aligned[i], TM_HINT_APIX);
        memcpy(h->aligned[i], h->aligned[j], TM_HINT_APIX);
        memcpy(h->aligned[j], h->d150, TM_HINT_APIX);
        uint32_t ti = h->dec_img[i];
        uint8_t oi = h->dec_ok[i];
        h->dec_img[j] = ti;
        h->dec_ok[j] = oi;
    } else {
        edges_decode_half(h->db, image, h->aligned[i]);
    }
    h->dec_img[i] = image;
    h->dec_ok[i] = 1;
}

static void align_run(tm_static_hint_t *h)
{
    int i = h->cursor;
    tm_hint_match_t *m = &h->top[i];
    switch (h->sub) {
    case 0: align_decode(h, i); break;
    case 1: if (h->n_pts > 0) align_planes(h, h->aligned[i]); break;
    case 2: align_search(h, m); break;
    default: align_agree(h, i); break;
    }
    if (++h->sub < 4) return;
    h->sub = 0;
    if (++h->cursor >= h->n_top) {
        h->phase = TM_HINT_PH_BLEND;
        h->cursor = 0;
    }
}

/* ---- phase: blend ------------------------------------------------------------ */

#define BLEND_RADIUS 8           /* box radius, applied twice (≈ σ 6.5 at
                                    half resolution: "strongly blurred")     */

static void box_blur_rows(const float *in, float *out, int r)
{
    for (int y = 0; y < AS; y++) {
        const float *s = in + y * AS;
        float *d = out + y * AS;
        float acc = 0.0f;
        for (int x = 0; x <= r && x < AS; x++) acc += s[x];
        for (int x = 0; x < AS; x++) {
            d[x] = acc;
            if (x + r + 1 < AS) acc += s[x + r + 1];
            if (x - r >= 0) acc -= s[x - r];
        }
    }
}

static void box_blur_cols(const float *in, float *out, int r)
{
    for (int x = 0; x < AS; x++) {
        float acc = 0.0f;
        for (int y = 0; y <= r && y < AS; y++) acc += in[y * AS + x];
        for (int y = 0; y < AS; y++) {
            out[y * AS + x] = acc;
            if (y + r + 1 < AS) acc += in[(y + r + 1) * AS + x];
            if (y - r >= 0) acc -= in[(y - r) * AS + x];
        }
    }
}

static void blend_run(tm_static_hint_t *h)
{
    /* the matches as shown: by their final weight (votes × alignment), the
     * paper's variant by votes alone; stable, so equal weights keep the
     * vote order */
    for (int i = 0; i < h->n_top; i++) {
        tm_hint_match_t m = h->top[i];
        int j = i;
        if (!(h->params.flags & TM_HINT_FLAG_PAPER))
            while (j > 0 && h->shown[j - 1].weight < m.weight) { h->shown[j] = h->shown[j - 1]; j--; }
        h->shown[j] = m;
    }
    /* the sum times its own strongly blurred version keeps edges where the
     * matches agree in position and fades the rest (design §4.1) */
    box_blur_rows(h->acc, h->tmp, BLEND_RADIUS);
    box_blur_cols(h->tmp, h->blur, BLEND_RADIUS);
    box_blur_rows(h->blur, h->tmp, BLEND_RADIUS);
    box_blur_cols(h->tmp, h->blur, BLEND_RADIUS);
    float mx = 0.0f;
    for (int i = 0; i < TM_HINT_APIX; i++) {
        float v = h->acc[i] * h->blur[i];
        h->tmp[i] = v;
        if (v > mx) mx = v;
    }
    h->has_hint = mx > 0.0f;
    uint8_t *q = h->d150;                      /* reuse: 8-bit half-res hint */
    if (h->has_hint) {
        /* linear in the product: edges where many aligned matches agree
         * stay, isolated background clutter of single matches fades */
        float k = 255.0f / mx;
        for (int i = 0; i < TM_HINT_APIX; i++) {
            float v = h->tmp[i];
            q[i] = v > 0.0f ? (uint8_t)(v * k + 0.5f) : 0;
        }
        /* up to 300×300, bilinear (weights ¾ ¼), separable: the horizontal
         * pass h = 3·q[x0] + q[x1] once per half-resolution row, then each
         * output row is (3·h[y0] + h[y1] + 8) / 16 — the same integers as
         * 9a + 3b + 3c + d, in a third of the operations */
        uint16_t *hh = h->up;
        for (int y = 0; y < AS; y++) {
            const uint8_t *r = q + y * AS;
            uint16_t *o = hh + y * W;
            o[0] = (uint16_t)(4 * r[0]);
            for (int x = 1; x < AS; x++) o[2 * x] = (uint16_t)(3 * r[x] + r[x - 1]);
            for (int x = 0; x < AS - 1; x++) o[2 * x + 1] = (uint16_t)(3 * r[x] + r[x + 1]);
            o[W - 1] = (uint16_t)(4 * r[AS - 1]);
        }
        for (int y = 0; y < W; y++) {
            int y0 = y >> 1, y1 = (y & 1) ? (y0 + 1 < AS ? y0 + 1 : y0) : (y0 > 0 ? y0 - 1 : 0);
            const uint16_t *ra = hh + y0 * W, *rb = hh + y1 * W;
            uint8_t *out = h->hint + y * W;
            for (int x = 0; x < W; x++) out[x] = (uint8_t)((3 * ra[x] + rb[x] + 8) >> 4);
        }
    } else {
        memset(h->hint, 0, sizeof h->hint);
    }
    /* the poses behind the hint: blended over the matches with a known pose,
     * each moved by its alignment, in document units (design §4.2 uses it) */
    float wsum = 0.0f, pose[TM_DB_POSE_JOINTS][2];
    memset(pose, 0, sizeof pose);
    for (int i = 0; i < h->n_top; i++) {
        tm_db_image_t info;
        if (tm_db_image_get(h->db, h->top[i].image, &info) != 0 || !info.pose_known) continue;
        float w = h->top[i].weight;
        if (w <= 0.0f) continue;
        for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
            pose[j][0] += w * (info.pose[j][0] - (float)h->top[i].ax);
            pose[j][1] += w * (info.pose[j][1] - (float)h->top[i].ay);
        }
        wsum += w;
    }
    h->has_pose = wsum > 0.0f;
    if (h->has_pose)
        for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
            h->pose[j][0] = pose[j][0] / wsum / TM_HINT_DOC_SCALE;
            h->pose[j][1] = pose[j][1] / wsum / TM_HINT_DOC_SCALE;
        }
    h->phase = TM_HINT_PH_DONE;
}

/* ---- the queue ------------------------------------------------------------------ */

static uint32_t item_cost(tm_static_hint_t *h)
{
    switch (h->phase) {
    case TM_HINT_PH_EDGES: return edges_cost(h);
    case TM_HINT_PH_FOLD: return FOLD_ITEM + FOLD_UPDATE_MILLI * 32 / 1000 + 1;
    case TM_HINT_PH_DESCRIBE: return h->qdirty[h->cursor] ? COST_DESCRIBE : 0;
    case TM_HINT_PH_VOTE: return vote_cost(h);
    case TM_HINT_PH_RANK: return rank_cost(h);
    case TM_HINT_PH_RESCORE: return COST_RESCORE_ITEM;
    case TM_HINT_PH_ALIGN_PREP: return COST_ALIGN_PREP;
    case TM_HINT_PH_ALIGN: return align_cost(h);
    case TM_HINT_PH_BLEND: return COST_BLEND;
    default: return 0;
    }
}

static void item_run(tm_static_hint_t *h)
{
    switch (h->phase) {
    case TM_HINT_PH_EDGES: edges_run(h); break;
    case TM_HINT_PH_FOLD: fold_run(h); break;
    case TM_HINT_PH_DESCRIBE:
        if (h->qdirty[h->cursor]) describe_run(h);
        else if (++h->cursor >= TM_HINT_QPATCHES) {
            h->phase = TM_HINT_PH_VOTE;
            h->cursor = 0;
            h->sub = h->rebuild ? -1 : 0;
        }
        break;
    case TM_HINT_PH_VOTE: vote_run(h); break;
    case TM_HINT_PH_RANK: rank_run(h); break;
    case TM_HINT_PH_RESCORE: rescore_run(h); break;
    case TM_HINT_PH_ALIGN_PREP: align_prep_run(h); break;
    case TM_HINT_PH_ALIGN: align_run(h); break;
    case TM_HINT_PH_BLEND: blend_run(h); break;
    default: break;
    }
}

int tm_hint_step(tm_static_hint_t *h, uint32_t budget_units)
{
    if (!h->busy) return 1;
    uint32_t used = 0;
    int ran = 0;
    while (h->phase != TM_HINT_PH_DONE) {
        uint32_t c = item_cost(h);       /* at most what the item spends */
        if (ran && used + c > budget_units) break;
        h->item_units = UINT32_MAX;
        item_run(h);
        if (h->item_units < c) c = h->item_units;   /* it knows better */
        used += c;
        ran |= c > 0;
    }
    h->stats.slices++;
    h->stats.last_slice_units = used;
    if (used > h->stats.max_slice_units) h->stats.max_slice_units = used;
    if (h->phase == TM_HINT_PH_DONE) {
        h->busy = 0;
        h->phase = TM_HINT_PH_IDLE;
        h->dirty = (tm_edgemap_rect_t){ 0, 0, 0, 0 };
        if (h->votes_full) h->status = TM_HINT_VOTES_FULL;
        return 1;
    }
    return 0;
}

void tm_hint_finish(tm_static_hint_t *h)
{
    while (!tm_hint_step(h, UINT32_MAX)) {}
}

/* ---- results -------------------------------------------------------------------- */

const uint8_t *tm_hint_image(const tm_static_hint_t *h)
{
    return h->has_hint ? h->hint : NULL;
}

int tm_hint_top(const tm_static_hint_t *h, const tm_hint_match_t **out)
{
    *out = h->shown;
    return h->n_top;
}

int tm_hint_pose(const tm_static_hint_t *h, float joints[TM_DB_POSE_JOINTS][2])
{
    if (!h->has_pose) return 0;
    memcpy(joints, h->pose, sizeof h->pose);
    return 1;
}

int32_t tm_hint_vote(const tm_static_hint_t *h, uint32_t image, int bx, int by)
{
    if (bx < 0 || by < 0 || bx >= NB || by >= NB) return 0;
    return vote_get(h, vote_key(image, by * NB + bx));
}

void tm_hint_votes_each(const tm_static_hint_t *h,
                        void (*fn)(void *ctx, uint32_t image, int bx, int by, int32_t v),
                        void *ctx)
{
    for (uint32_t j = 0; j < h->n_vused; j++) {
        uint32_t s = h->vused[j];
        if (!h->vslot[s].val) continue;
        uint32_t key = h->vslot[s].key - 1;
        int bin = (int)(key % (NB * NB));
        fn(ctx, key / (NB * NB), bin % NB, bin / NB, h->vslot[s].val);
    }
}

int tm_hint_votes_equal(const tm_static_hint_t *a, const tm_static_hint_t *b)
{
    uint32_t na = 0, nb = 0;
    for (uint32_t j = 0; j < a->n_vused; j++) {
        uint32_t s = a->vused[j];
        if (!a->vslot[s].val) continue;
        na++;
        if (vote_get(b, a->vslot[s].key) != a->vslot[s].val) return 0;
    }
    for (uint32_t j = 0; j < b->n_vused; j++) nb += b->vslot[b->vused[j]].val != 0;
    return na == nb;
}

/* ---- the query image ------------------------------------------------------------ */

void tm_hint_render_query_rect(const tm_doc_t *doc, const tm_frame_t *frame,
                               tm_edgemap_rect_t rect, uint8_t out[TM_HINT_PIXELS])
{
    rect = rect_clip(rect);
    if (rect_empty(rect)) return;
    /* out holds darkness inside rect while the strokes are drawn (the mask
     * rasteriser keeps the maximum coverage), then grey again */
    for (int y = rect.y0; y < rect.y1; y++) memset(out + y * W + rect.x0, 0, (size_t)(rect.x1 - rect.x0));
    tm_xform_t xf = { TM_HINT_DOC_SCALE, 0.0f, 0.0f };
    tm_rect_t clip = { rect.x0, rect.y0, rect.x1 - rect.x0, rect.y1 - rect.y0 };
    if (frame)
        for (uint32_t i = 0; i < frame->n; i++) {
            const tm_stroke_t *s = tm_doc_stroke_c(doc, frame->strokes[i]);
            if (!s) continue;
            tm_rect_t sr = tm_render_doc_rect(s->bbox, xf, 2);
            if (tm_rect_empty(tm_rect_intersect(sr, clip))) continue;
            tm_render_stroke_mask(out, W, tm_doc_stroke_samples(doc, s), s->n_samples, s->width,
                                  xf, clip);
        }
    for (int y = rect.y0; y < rect.y1; y++) {
        uint8_t *row = out + y * W;
        for (int x = rect.x0; x < rect.x1; x++) row[x] = (uint8_t)(255 - row[x]);
    }
}

void tm_hint_render_query(const tm_doc_t *doc, const tm_frame_t *frame,
                          uint8_t out[TM_HINT_PIXELS])
{
    tm_hint_render_query_rect(doc, frame, (tm_edgemap_rect_t){ 0, 0, W, W }, out);
}

tm_edgemap_rect_t tm_hint_rect_from_doc(const float bbox[4])
{
    tm_edgemap_rect_t r = {
        (int)floorf(bbox[0] * TM_HINT_DOC_SCALE) - 2, (int)floorf(bbox[1] * TM_HINT_DOC_SCALE) - 2,
        (int)ceilf(bbox[2] * TM_HINT_DOC_SCALE) + 2, (int)ceilf(bbox[3] * TM_HINT_DOC_SCALE) + 2 };
    return rect_clip(r);
}
