/* hint_internal.h — what the static hint engine's .c files share (private:
 * only static_hint.c, hint_query.c, hint_votes.c, hint_rank.c and
 * hint_blend.c include it).
 *
 * The work-unit costs of every phase (one table, so they are calibrated
 * together), the small helpers more than one file needs (static inline, so
 * nothing is called across files in a loop), and the phase functions the
 * work queue in static_hint.c runs: for each phase, the cost of its next
 * item (an upper bound of what it spends) and the item itself.
 *
 * Depends on static_hint.h. */
#ifndef TM_STATIC_HINT_INTERNAL_H
#define TM_STATIC_HINT_INTERNAL_H

#include "static_hint.h"
#include "tm_math.h"

#define W TM_EDGE_SIZE
#define AS TM_STATIC_HINT_AS
#define NB TM_STATIC_HINT_TBINS

/* Reach of the edge map: an output pixel depends on grey pixels up to
 * 9 (σ 3 average) + 1 (gradient) + 1 (σ 0.5 blur) away (edgemap.c). */
#define EDGE_REACH 11
/* Edge-map pixels (with margins) per work item: a typical stroke is one
 * item, the whole canvas a few. */
#define EDGE_ITEM_PX 16000
/* Vote slots scanned per ranking item. */
#define RANK_CHUNK 8192
/* Vote slots asked for ahead of a loop over them (hint_votes.c). */
#ifndef VOTE_PREFETCH
#define VOTE_PREFETCH 24
#endif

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
#define COST_DECODE_PER_KB   70   /* per 1,000 edge-image bytes */
#define COST_PLANES         750   /* oriented planes of one image            */
#define COST_SEARCH_PER_PT    1   /* per sketch point (62 shifts)            */
#define COST_AGREE         1000   /* agreement map and accumulation          */
#define COST_BLEND         3000   /* blur, product, upsampling, pose         */
#define COST_CLEAR          300   /* clearing the vote table for a rebuild   */

/* ---- small helpers -------------------------------------------------------- */


static inline tm_box_t rect_clip(tm_box_t r)
{
    r.x0 = tm_clampi(r.x0, 0, W); r.y0 = tm_clampi(r.y0, 0, W);
    r.x1 = tm_clampi(r.x1, 0, W); r.y1 = tm_clampi(r.y1, 0, W);
    return r;
}

static inline int rect_empty(tm_box_t r) { return r.x0 >= r.x1 || r.y0 >= r.y1; }

static inline tm_box_t rect_union(tm_box_t a, tm_box_t b)
{
    if (rect_empty(a)) return b;
    if (rect_empty(b)) return a;
    tm_box_t u = { a.x0 < b.x0 ? a.x0 : b.x0, a.y0 < b.y0 ? a.y0 : b.y0,
                            a.x1 > b.x1 ? a.x1 : b.x1, a.y1 > b.y1 ? a.y1 : b.y1 };
    return u;
}

/* Occupied vote slots the table may hold. */
static inline uint32_t vote_limit(const tm_static_hint_t *h)
{
    return h->vote_fill_limit;          /* 7/8 load: probes stay short */
}

/* The vote key of image in translation bin `bin` (by · NB + bx). */
static inline uint32_t vote_key(uint32_t image, int bin) { return image * (NB * NB) + (uint32_t)bin + 1; }

/* Empties the hot list (hint_votes.c keeps it, hint_rank.c rebuilds it). */
static inline void hot_clear(tm_static_hint_t *h)
{
    for (uint32_t j = 0; j < h->n_hot; j++) h->slot_hot[h->hot_slots[j]] = 0;
    h->n_hot = 0;
    h->hot_valid = 0;
}

/* ---- the phases (work items of the queue in static_hint.c) ---------------- */

/* hint_query.c: the edge map in bands, the changed edge pixels folded into
 * the patch histograms, the dirty patches described. */
uint32_t hint_edges_cost(const tm_static_hint_t *h);
void hint_edges_run(tm_static_hint_t *h);
void hint_fold_run(tm_static_hint_t *h);
void hint_describe_run(tm_static_hint_t *h);

/* hint_votes.c: the vote table emptied (reset, rebuild); the vote phase. */
void hint_votes_clear(tm_static_hint_t *h);
uint32_t hint_vote_cost(tm_static_hint_t *h);
void hint_vote_run(tm_static_hint_t *h);

/* hint_rank.c: the ranking heap emptied; the rank and rescore phases. */
void hint_rank_clear(tm_static_hint_t *h);
uint32_t hint_rank_cost(const tm_static_hint_t *h);
void hint_rank_run(tm_static_hint_t *h);
void hint_rescore_run(tm_static_hint_t *h);

/* hint_blend.c: the sketch at half resolution, the alignment of each top
 * image, and the blend into the shadow and pose. */
void hint_align_prep_run(tm_static_hint_t *h);
uint32_t hint_align_cost(const tm_static_hint_t *h);
void hint_align_run(tm_static_hint_t *h);
void hint_blend_run(tm_static_hint_t *h);

#endif
