/* hint_query.c — the static hint's query side (design §4.1): the query
 * image rendered from the strokes, its edge map recomputed in bands inside
 * the changed rectangle, each changed edge pixel folded out of and back
 * into the BICE histograms of the ≤ 16 query patches that hold it (so a
 * stroke costs the pixels it changed, not the patches it touched), and the
 * dirty patches described again (BICE + min-hash, the same code as the
 * database builder).
 *
 * Depends on edgemap, bice, minhash, doc and render. */
#include "hint_internal.h"

#include <math.h>
#include <string.h>

#include "draw/render.h"

/* ---- phase: edge map ------------------------------------------------------- */

static int edges_band_end(const tm_static_hint_t *h)
{
    int rows = EDGE_ITEM_PX / (h->edge_rect.x1 - h->edge_rect.x0 + 2 * EDGE_REACH) - 2 * EDGE_REACH;
    if (rows < 8) rows = 8;
    return h->cursor + rows < h->edge_rect.y1 ? h->cursor + rows : h->edge_rect.y1;
}

uint32_t hint_edges_cost(const tm_static_hint_t *h)
{
    int y1 = edges_band_end(h);
    uint32_t px = (uint32_t)(y1 - h->cursor + 2 * EDGE_REACH) *
                  (uint32_t)(h->edge_rect.x1 - h->edge_rect.x0 + 2 * EDGE_REACH);
    return 1 + px * COST_EDGE_PER_KPX / 1000;
}

void hint_edges_run(tm_static_hint_t *h)
{
    int y1 = edges_band_end(h);
    tm_box_t band = { h->edge_rect.x0, h->cursor, h->edge_rect.x1, y1 };
    tm_edgemap_compute_rect(&h->edge_map, h->grey, &h->edge_work, band);
    h->cursor = y1;
    if (h->cursor >= h->edge_rect.y1) {
        h->phase = TM_STATIC_HINT_PH_FOLD;
        h->cursor = h->fold_rect.y0 * W + h->fold_rect.x0;
    }
}

/* ---- phase: fold changed edge pixels into the patch histograms ------------- */

/* The patches holding pixel (x, y): columns qx0..qx1, rows qy0..qy1. */
static inline void fold_span(int x, int y, int *qx0, int *qx1, int *qy0, int *qy1)
{
    const int S = TM_BICE_QUERY_STRIDE, P = TM_BICE_PATCH;
    *qx0 = x >= P ? (x - P) / S + 1 : 0;
    *qy0 = y >= P ? (y - P) / S + 1 : 0;
    *qx1 = x / S < TM_STATIC_HINT_QGRID ? x / S : TM_STATIC_HINT_QGRID - 1;
    *qy1 = y / S < TM_STATIC_HINT_QGRID ? y / S : TM_STATIC_HINT_QGRID - 1;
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
    const tm_bice_work_t *bw = &h->bice_work;
    for (int qy = qy0; qy <= qy1; qy++) {
        tm_bice_hist_t *hist = &h->patch_hist[qy * TM_STATIC_HINT_QGRID + qx0];
        uint8_t *dirty = &h->patch_dirty[qy * TM_STATIC_HINT_QGRID + qx0];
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
    const tm_bice_work_t *bw = &h->bice_work;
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
                int p = qy * TM_STATIC_HINT_QGRID + qx;
                if (tm_bice_hist_pixel(bw, &h->patch_hist[p], x - qx * S, y - qy * S, m, q, sign))
                    h->patch_dirty[p] = 1;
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
                int p = qy * TM_STATIC_HINT_QGRID + qx;
                h->patch_edges[p] = (uint16_t)(h->patch_edges[p] + dc);
                h->patch_dirty[p] = 1;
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

/* Folds the pixels of fold_rect where the edge map differs from what the
 * histograms hold, from the cursor (a pixel index) on, until FOLD_ITEM
 * units of work are spent; compares 8 pixels at a time. */
void hint_fold_run(tm_static_hint_t *h)
{
    const tm_box_t r = h->fold_rect;
    uint32_t work = 0;                 /* in 1/1000 units */
    int y = h->cursor / W, x = h->cursor % W;
    while (y < r.y1) {
        const uint8_t *nm = h->edge_map.mag + y * W, *no = h->edge_map.ori + y * W;
        uint8_t *hm = h->folded_mag + y * W, *ho = h->folded_ori + y * W;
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
        h->fold_rect = (tm_box_t){ 0, 0, 0, 0 };
        h->phase = TM_STATIC_HINT_PH_DESCRIBE;
        h->cursor = 0;
    } else {
        h->cursor = y * W + x;
    }
}

/* ---- phase: describe -------------------------------------------------------- */

void hint_describe_run(tm_static_hint_t *h)
{
    int p = h->cursor++;
    tm_bice_t d;
    int ok = tm_bice_hist_describe(&h->patch_hist[p], h->patch_edges[p], TM_BICE_BLANK_QUERY_PERMILLE,
                                   &d, &h->bice_work);
    h->sketch_valid[p] = 0;
    if (ok) {
        tm_minhash_sketch(&h->minhash, &d, h->sketch[p]);
        h->sketch_valid[p] = h->sketch[p][0] != TM_MINHASH_EMPTY;
    }
    h->postings_tag[p] = UINT32_MAX;       /* counted by the first vote_cost */
    h->stats.patches_described++;
    if (h->cursor >= TM_STATIC_HINT_QPATCHES) {
        h->phase = TM_STATIC_HINT_PH_VOTE;
        h->cursor = 0;
        h->sub = h->rebuild ? -1 : 0;
    }
}

/* ---- the query image ------------------------------------------------------------ */

void tm_static_hint_render_query_rect(const tm_doc_t *doc, const tm_frame_t *frame,
                               tm_box_t rect, uint8_t out[TM_STATIC_HINT_PIXELS])
{
    rect = rect_clip(rect);
    if (rect_empty(rect)) return;
    /* out holds darkness inside rect while the strokes are drawn (the mask
     * rasteriser keeps the maximum coverage), then grey again */
    for (int y = rect.y0; y < rect.y1; y++) memset(out + y * W + rect.x0, 0, (size_t)(rect.x1 - rect.x0));
    tm_xform_t xf = { TM_STATIC_HINT_DOC_SCALE, 0.0f, 0.0f };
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

void tm_static_hint_render_query(const tm_doc_t *doc, const tm_frame_t *frame,
                          uint8_t out[TM_STATIC_HINT_PIXELS])
{
    tm_static_hint_render_query_rect(doc, frame, (tm_box_t){ 0, 0, W, W }, out);
}

tm_box_t tm_static_hint_rect_from_doc(const float bbox[4])
{
    tm_box_t r = {
        (int)floorf(bbox[0] * TM_STATIC_HINT_DOC_SCALE) - 2, (int)floorf(bbox[1] * TM_STATIC_HINT_DOC_SCALE) - 2,
        (int)ceilf(bbox[2] * TM_STATIC_HINT_DOC_SCALE) + 2, (int)ceilf(bbox[3] * TM_STATIC_HINT_DOC_SCALE) + 2 };
    return rect_clip(r);
}
