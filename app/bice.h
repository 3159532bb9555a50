/* bice.h — the BICE patch descriptor (Zitnick, "Binary coherent edge
 * descriptors", ECCV 2010), as ShadowDraw and design §4.1 use it.
 *
 * One 60×60 patch of an edge map (edgemap.h) becomes 432 bits:
 *   1. every edge pixel is placed in its own edge frame — its offset from
 *      the patch centre projected on the edge normal ("across") and on the
 *      edge direction ("along") — and binned with its orientation, softly
 *      (trilinear), weighted by its strength, into a fine 36 × 12 × 8
 *      histogram (across × along × orientation over [0, π));
 *   2. the histogram is blurred ([1 2 1] across and along) and coarsened
 *      2×2×2 to 18 × 6 × 4 = 432 bins (blur + block sum = one separable
 *      [1 3 3 1] stride-2 filter; orientation is only block-summed unless
 *      TM_BICE_ORIENT_BLUR=1, see bice.c for why);
 *   3. the top 20 % of bins (86 of 432) are set to 1.
 * Orientation is that of the edge normal modulo π; coarse orientation bin O
 * is centred on O × 45° (0: vertical edges, 2: horizontal edges).
 * Across the orientation wrap (θ ≈ π next to θ ≈ 0) the edge normal flips,
 * so a contribution that wraps lands at the mirrored across/along bin.
 *
 * The authors bin 24×24×8 first; the fine grid here is 36×12×8 so that the
 * coarsening is an exact 2×2×2 block sum.  A patch with fewer edge pixels
 * than a threshold is blank and gets no descriptor: < 1 % for query patches,
 * < 3 % for database patches (design §4.1).
 *
 * The builder and the query call the same tm_bice_describe_patch().
 * Fixed point throughout (bice.c says why); no heap allocation: tables and
 * scratch live in the caller's tm_bice_work_t (≈ 85 KB).  Depends on edgemap.h, libm at init. */
#ifndef TM_BICE_H
#define TM_BICE_H

#include <stdint.h>
#include "edgemap.h"

#define TM_BICE_PATCH   60
#define TM_BICE_ACROSS  18
#define TM_BICE_ALONG   6
#define TM_BICE_ORIENT  4
#define TM_BICE_BITS    (TM_BICE_ACROSS * TM_BICE_ALONG * TM_BICE_ORIENT)  /* 432 */
#define TM_BICE_WORDS   ((TM_BICE_BITS + 63) / 64)                          /* 7 */
#define TM_BICE_SET_BITS (TM_BICE_BITS / 5)         /* top 20 %: 86 bits */

/* 1: blur orientation too ([1 3 3 1]); 0 (default): block sum only.
 * Recorded in the database header ("descriptor variant"). */
#ifndef TM_BICE_ORIENT_BLUR
#define TM_BICE_ORIENT_BLUR 0
#endif

/* fine histogram before blur + coarsening */
#define TM_BICE_FINE_ACROSS (2 * TM_BICE_ACROSS)
#define TM_BICE_FINE_ALONG  (2 * TM_BICE_ALONG)
#define TM_BICE_FINE_ORIENT (2 * TM_BICE_ORIENT)
#define TM_BICE_FINE_BINS (TM_BICE_FINE_ACROSS * TM_BICE_FINE_ALONG * TM_BICE_FINE_ORIENT)

/* patch grids (design §4.1) */
#define TM_BICE_DB_STRIDE     30
#define TM_BICE_QUERY_STRIDE  15
#define TM_BICE_DB_GRID    ((TM_EDGE_SIZE - TM_BICE_PATCH) / TM_BICE_DB_STRIDE + 1)    /* 9 */
#define TM_BICE_QUERY_GRID ((TM_EDGE_SIZE - TM_BICE_PATCH) / TM_BICE_QUERY_STRIDE + 1) /* 17 */

/* blank thresholds, edge pixels per thousand pixels of the patch */
#define TM_BICE_BLANK_QUERY_PERMILLE 10
#define TM_BICE_BLANK_DB_PERMILLE    30

/* Bit b = (orient × TM_BICE_ALONG + along) × TM_BICE_ACROSS + across. */
typedef struct {
    uint64_t w[TM_BICE_WORDS];
} tm_bice_t;

/* Per orientation level of the edge map: the two fine orientation bins it
 * falls into, with their weights in eighths and the π-wrap mirroring. */
typedef struct {
    uint8_t w0, w1;      /* weights of orientation bins o0, o1 (sum 8)  */
    uint8_t o0, o1;      /* fine orientation bins                       */
    uint8_t flip0, flip1;/* 1: this bin is reached across the π wrap    */
    int16_t base0, base1;/* padded fine-histogram index of (0, 0) …     */
    int8_t sign0, sign1; /* … and its direction (−1 when mirrored)      */
} tm_bice_ori_t;

typedef struct {
    tm_bice_ori_t ori[TM_EDGE_ORI_LEVELS];
    /* edge frame of a pixel, fixed point (8 fractional bits) in fine bins,
     * + 1 for the padding: across = ax[q][x] + ay[q][y], along = lx[q][x] +
     * ly[q][y] for a pixel at (x, y) of the patch with orientation level q */
    int32_t ax[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH], ay[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH];
    int32_t lx[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH], ly[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH];
    /* fine histogram, one bin of padding across and along (bice.c) */
    uint32_t fine[TM_BICE_FINE_ORIENT * (TM_BICE_FINE_ALONG + 2) * (TM_BICE_FINE_ACROSS + 2)];
    uint32_t pass1[TM_BICE_ACROSS * TM_BICE_FINE_ALONG * TM_BICE_FINE_ORIENT];
    uint32_t pass2[TM_BICE_ACROSS * TM_BICE_ALONG * TM_BICE_FINE_ORIENT];
    uint32_t coarse[TM_BICE_BITS];
    uint32_t cand[TM_BICE_BITS];   /* top-20 % selection scratch          */
    int ready;
} tm_bice_work_t;

void tm_bice_work_init(tm_bice_work_t *work);

/* Describes the 60×60 patch whose top-left pixel is (x0, y0); the patch
 * must lie inside the image.  Returns 1 and fills `out` when the patch has
 * at least `blank_permille` ‰ edge pixels, else returns 0 (blank: `out` is
 * cleared).  Pass TM_BICE_BLANK_DB_PERMILLE or TM_BICE_BLANK_QUERY_PERMILLE. */
int tm_bice_describe_patch(const tm_edgemap_t *em, int x0, int y0,
                           int blank_permille, tm_bice_t *out,
                           tm_bice_work_t *work);

/* Number of set bits. */
int tm_bice_count_bits(const tm_bice_t *d);

static inline int tm_bice_test_bit(const tm_bice_t *d, int b)
{
    return (int)((d->w[b >> 6] >> (b & 63)) & 1u);
}

static inline int tm_bice_bit_index(int across, int along, int orient)
{
    return (orient * TM_BICE_ALONG + along) * TM_BICE_ACROSS + across;
}

#endif
