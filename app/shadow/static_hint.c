/* static_hint.c — the static pose hint engine's set-up, work queue and
 * results (static_hint.h; design §4.1).  The phases the queue runs live in
 * hint_query.c, hint_votes.c, hint_rank.c and hint_blend.c.
 *
 * Determinism: every step is integer or runs in a fixed order, and the top
 * 10 use a total order (score, then lower image id, then lower bin), so an
 * incremental update, a from-scratch query and any cut into slices give the
 * same votes, matches and shadow.  Each item's cost is an upper bound of the
 * work units it spends (one unit ≈ 1,000 aarch64 instructions), so a slice
 * stays inside its budget (design §8).
 *
 * Depends on hint_internal.h (the phases), hintdb, minhash, bice, edgemap. */
#include "hint_internal.h"

#include <string.h>

/* ---- life ------------------------------------------------------------------ */

void tm_static_hint_params_default(tm_static_hint_params_t *p)
{
    p->flags = 0;
    p->list_cap = TM_STATIC_HINT_LIST_CAP;
    p->match_cap = TM_STATIC_HINT_MATCH_CAP;
    p->match_min = TM_STATIC_HINT_MATCH_MIN;
    p->vote_capacity = TM_STATIC_HINT_VOTE_CAP;
    p->vote_reach = TM_STATIC_HINT_VOTE_REACH;
    p->shadow_strength = TM_STATIC_HINT_SHADOW_STRENGTH;
    p->agree_prior = TM_STATIC_HINT_AGREE_PRIOR;
}

void tm_static_hint_reset(tm_static_hint_t *h)
{
    hint_votes_clear(h);
    memset(h->grey, 255, sizeof h->grey);
    memset(&h->edge_map, 0, sizeof h->edge_map);
    memset(h->sketch_valid, 0, sizeof h->sketch_valid);
    memset(h->voted_valid, 0, sizeof h->voted_valid);
    memset(h->patch_dirty, 0, sizeof h->patch_dirty);
    memset(h->postings_tag, 0xff, sizeof h->postings_tag);
    memset(h->voted_postings_tag, 0xff, sizeof h->voted_postings_tag);
    /* a patch with no edge pixel has an all-zero histogram (exact sums),
     * so only the others need clearing */
    for (int p = 0; p < TM_STATIC_HINT_QPATCHES; p++)
        if (h->patch_edges[p]) memset(&h->patch_hist[p], 0, sizeof h->patch_hist[p]);
    memset(h->patch_edges, 0, sizeof h->patch_edges);
    memset(h->folded_mag, 0, sizeof h->folded_mag);
    memset(h->folded_ori, 0, sizeof h->folded_ori);
    h->fold_rect = (tm_box_t){ 0, 0, 0, 0 };
    h->phase = TM_STATIC_HINT_PH_IDLE;
    h->busy = 0;
    h->dirty = (tm_box_t){ 0, 0, 0, 0 };
    h->n_top = h->n_rank = 0;
    hint_rank_clear(h);
    memset(h->decoded_ok, 0, sizeof h->decoded_ok);
    h->has_hint = h->has_pose = 0;
    h->rebuild = 0;
    h->rebuild_at = vote_limit(h) / 4 * 3;
    h->status = h->db ? TM_STATIC_HINT_OK : TM_STATIC_HINT_NO_DB;
}

tm_static_hint_status_t tm_static_hint_init(tm_static_hint_t *h, const tm_db_t *db,
                              const tm_static_hint_params_t *params)
{
    if (params) h->params = *params;
    else tm_static_hint_params_default(&h->params);
    uint32_t cap = h->params.vote_capacity;
    if (cap < 64 || cap > TM_STATIC_HINT_VOTE_CAP || (cap & (cap - 1))) cap = TM_STATIC_HINT_VOTE_CAP;
    h->params.vote_capacity = cap;
    if (h->params.shadow_strength > 255) h->params.shadow_strength = 255;
    if (h->params.agree_prior < 1) h->params.agree_prior = 1;
    h->vote_mask = cap - 1;
    h->vote_shift = 32u - (uint32_t)__builtin_ctz(cap);
    h->vote_fill_limit = cap / 8 * 7;
    memset(h->vote_slot, 0, sizeof h->vote_slot);
    memset(h->slot_hot, 0, sizeof h->slot_hot);
    memset(h->rank_map_image, 0, sizeof h->rank_map_image);
    h->n_rank_heap = 0;
    h->n_vote_used = 0;
    h->n_hot = 0;
    h->hot_valid = 0;
    memset(h->pair_stamp, 0, sizeof h->pair_stamp);
    h->pair_stamp_now = 0;
    memset(&h->stats, 0, sizeof h->stats);
    tm_minhash_init(&h->minhash, TM_MINHASH_SEED);
    tm_bice_work_init(&h->bice_work);
    tm_edgemap_work_init(&h->edge_work);
    h->db = db;
    h->image_count = db ? tm_db_image_count(db) : 0;
    h->vote_dense = (uint64_t)h->image_count * NB * NB < cap;   /* < : votes_add_dense */
    /* the stop-list is fixed: the lists it drops are what rescoring puts
     * back for the best candidates (hint_rescore_run), so a stroke's lookup cost
     * does not grow with the database (rescoring keeps the quality a larger
     * stop-list would, at a fixed cost) */
    h->list_cap = h->params.list_cap;
    if (h->image_count > TM_STATIC_HINT_MAX_IMAGES) h->db = NULL;
    /* rescoring needs the database's patch sketches; the paper's variant
     * ranks by its votes alone */
    h->patch_sketches = h->db ? h->db->patch_keys : NULL;
    h->rescore = h->patch_sketches && !(h->params.flags & (TM_STATIC_HINT_FLAG_PAPER | TM_STATIC_HINT_FLAG_NO_RESCORE));
    h->n_keep = h->rescore ? TM_STATIC_HINT_CANDIDATES : TM_STATIC_HINT_TOP;
    h->pair_direct = h->image_count <= TM_STATIC_HINT_DIRECT_IMAGES &&
                     !(h->params.flags & TM_STATIC_HINT_FLAG_PAIR_HASH);
    h->pair_limit = h->pair_direct ? TM_STATIC_HINT_PAIR_LIST : TM_STATIC_HINT_PAIR_CAP / 4 * 3;
    /* the vote change of every packed count of vote_delta_counted */
    for (uint32_t c = 0; c < 1u << 15; c++) {
        int32_t hi = (int32_t)h->params.match_cap, lo = (int32_t)h->params.match_min;
        int32_t cc = (int32_t)(c >> 10) & 31, co = cc + (int32_t)(c & 31), cn = cc + (int32_t)((c >> 5) & 31);
        int32_t d = (cn < lo ? 0 : cn < hi ? cn : hi) - (co < lo ? 0 : co < hi ? co : hi);
        h->delta_weight[c] = (int8_t)(d < -127 ? -127 : d > 127 ? 127 : d);
    }
    if (h->pair_direct)   /* only the part this database uses */
        memset(h->pair_counts, 0, (size_t)h->image_count * TM_BICE_DB_GRID * TM_BICE_DB_GRID *
                              sizeof h->pair_counts[0]);
    tm_static_hint_reset(h);
    return h->status;
}

void tm_static_hint_begin_update(tm_static_hint_t *h, const uint8_t *grey,
                          tm_box_t dirty)
{
    if (!h->db) return;
    memcpy(h->grey, grey, sizeof h->grey);
    dirty = rect_clip(dirty);
    if (rect_empty(dirty) && !h->busy) return;
    h->dirty = rect_union(h->busy ? h->dirty : (tm_box_t){ 0, 0, 0, 0 }, dirty);
    tm_box_t e = { h->dirty.x0 - EDGE_REACH, h->dirty.y0 - EDGE_REACH,
                            h->dirty.x1 + EDGE_REACH, h->dirty.y1 + EDGE_REACH };
    h->edge_rect = rect_clip(e);
    h->fold_rect = rect_union(h->fold_rect, h->edge_rect);
    /* a full table, or one grown mostly by entries that went back to zero,
     * is rebuilt from the stored sketches during the vote phase */
    if (h->votes_full || h->n_vote_used > h->rebuild_at) h->rebuild = 1;
    h->status = TM_STATIC_HINT_OK;
    h->phase = TM_STATIC_HINT_PH_EDGES;
    h->cursor = h->edge_rect.y0;
    h->sub = 0;
    h->busy = 1;
}
/* ---- the queue ------------------------------------------------------------------ */

static uint32_t item_cost(tm_static_hint_t *h)
{
    switch (h->phase) {
    case TM_STATIC_HINT_PH_EDGES: return hint_edges_cost(h);
    case TM_STATIC_HINT_PH_FOLD: return FOLD_ITEM + FOLD_UPDATE_MILLI * 32 / 1000 + 1;
    case TM_STATIC_HINT_PH_DESCRIBE: return h->patch_dirty[h->cursor] ? COST_DESCRIBE : 0;
    case TM_STATIC_HINT_PH_VOTE: return hint_vote_cost(h);
    case TM_STATIC_HINT_PH_RANK: return hint_rank_cost(h);
    case TM_STATIC_HINT_PH_RESCORE: return COST_RESCORE_ITEM;
    case TM_STATIC_HINT_PH_ALIGN_PREP: return COST_ALIGN_PREP;
    case TM_STATIC_HINT_PH_ALIGN: return hint_align_cost(h);
    case TM_STATIC_HINT_PH_BLEND: return COST_BLEND;
    default: return 0;
    }
}

static void item_run(tm_static_hint_t *h)
{
    switch (h->phase) {
    case TM_STATIC_HINT_PH_EDGES: hint_edges_run(h); break;
    case TM_STATIC_HINT_PH_FOLD: hint_fold_run(h); break;
    case TM_STATIC_HINT_PH_DESCRIBE:
        if (h->patch_dirty[h->cursor]) hint_describe_run(h);
        else if (++h->cursor >= TM_STATIC_HINT_QPATCHES) {
            h->phase = TM_STATIC_HINT_PH_VOTE;
            h->cursor = 0;
            h->sub = h->rebuild ? -1 : 0;
        }
        break;
    case TM_STATIC_HINT_PH_VOTE: hint_vote_run(h); break;
    case TM_STATIC_HINT_PH_RANK: hint_rank_run(h); break;
    case TM_STATIC_HINT_PH_RESCORE: hint_rescore_run(h); break;
    case TM_STATIC_HINT_PH_ALIGN_PREP: hint_align_prep_run(h); break;
    case TM_STATIC_HINT_PH_ALIGN: hint_align_run(h); break;
    case TM_STATIC_HINT_PH_BLEND: hint_blend_run(h); break;
    default: break;
    }
}

int tm_static_hint_step(tm_static_hint_t *h, uint32_t budget_units)
{
    if (!h->busy) return 1;
    uint32_t used = 0;
    int ran = 0;
    while (h->phase != TM_STATIC_HINT_PH_DONE) {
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
    if (h->phase == TM_STATIC_HINT_PH_DONE) {
        h->busy = 0;
        h->phase = TM_STATIC_HINT_PH_IDLE;
        h->dirty = (tm_box_t){ 0, 0, 0, 0 };
        if (h->votes_full) h->status = TM_STATIC_HINT_VOTES_FULL;
        return 1;
    }
    return 0;
}

void tm_static_hint_finish(tm_static_hint_t *h)
{
    while (!tm_static_hint_step(h, UINT32_MAX)) {}
}

/* ---- results -------------------------------------------------------------------- */

const uint8_t *tm_static_hint_image(const tm_static_hint_t *h)
{
    return h->has_hint ? h->hint : NULL;
}

int tm_static_hint_top(const tm_static_hint_t *h, const tm_static_hint_match_t **out)
{
    *out = h->shown;
    return h->n_top;
}

int tm_static_hint_pose(const tm_static_hint_t *h, float joints[TM_DB_POSE_JOINTS][2])
{
    if (!h->has_pose) return 0;
    memcpy(joints, h->pose, sizeof h->pose);
    return 1;
}
