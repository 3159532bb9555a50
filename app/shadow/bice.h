/* bice.h — the BICE patch descriptor (Zitnick, "Binary coherent edge
 * descriptors", ECCV 2010), as ShadowDraw and design §4.1 use it.
 *
 * One 60×60 patch of an edge map (edgemap.h) becomes 432 bits:
 *   1. every edge pixel is placed in its own edge frame — its offset from
 *      the patch centre projected on the edge normal ("across") and on the
 *      edge direction ("along") — and binned with its orientation, softly
 *      (bilinear in position, split between two orientation bins), weighted
 *      by its strength, into a fine 36 × 12 × 8 histogram (across × along ×
 *      orientation over [0, π));
 *   2. the histogram is blurred ([1 2 1] across and along) and coarsened
 *      2×2×2 to 18 × 6 × 4 = 432 bins (blur + block sum = one separable
 *      [1 3 3 1] stride-2 filter; orientation is only block-summed unless
 *      TM_BICE_ORIENT_BLUR=1, see bice.c for why);
 *   3. the top 20 % of bins (86 of 432) are set to 1.
 * Steps 1 and 2 are linear, so they are done as one: each pixel adds its
 * share straight into the coarse histogram (tm_bice_hist_t, 3 × 3 coarse
 * bins at most per orientation part).  A histogram is therefore a plain sum
 * over pixels, and a pixel can be taken out again exactly
 * (tm_bice_hist_pixel with sign −1): the query keeps one histogram per
 * patch and updates it for the pixels a stroke changed (hint_query.c).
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
 * The builder and the query use the same code (tm_bice_describe_patch is
 * tm_bice_hist_pixel over the patch, then tm_bice_hist_describe).  Fixed
 * point throughout (bice.c says why); no heap allocation: tables and
 * scratch live in the caller's tm_bice_work_t (≈ 60 KB).  Depends on
 * edgemap.h, libm at init. */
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

/* the fine grid the soft binning is defined on (it is never stored: each
 * pixel goes straight into the coarse bins, bice.c) */
#define TM_BICE_FINE_ACROSS (2 * TM_BICE_ACROSS)
#define TM_BICE_FINE_ALONG  (2 * TM_BICE_ALONG)
#define TM_BICE_FINE_ORIENT (2 * TM_BICE_ORIENT)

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

/* The coarse histogram with one bin of padding on each side across and
 * along (bice.c): orientation-major, then along, then across. */
#define TM_BICE_HIST_ACROSS (TM_BICE_ACROSS + 2)
#define TM_BICE_HIST_ALONG  (TM_BICE_ALONG + 2)
#define TM_BICE_HIST_BINS   (TM_BICE_ORIENT * TM_BICE_HIST_ALONG * TM_BICE_HIST_ACROSS) /* 640 */
/* Bin i is c[i + 1]: one guard word at each end, which the four-lane
 * updates of tm_bice_hist_part may add 0 to. */
typedef struct {
    uint32_t c[TM_BICE_HIST_BINS + 2];
} tm_bice_hist_t;

/* Per orientation level of the edge map: the coarse orientation bins it
 * adds to (≤ 4: two fine bins, each with its blur neighbour under
 * TM_BICE_ORIENT_BLUR), each with its weight and the π-wrap mirroring. */
#define TM_BICE_ORI_PARTS 4
typedef struct {
    int16_t base[TM_BICE_ORI_PARTS];  /* padded histogram index of (0, 0) … */
    int8_t sign[TM_BICE_ORI_PARTS];   /* … and its direction (−1: mirrored)  */
    uint8_t w[TM_BICE_ORI_PARTS];     /* weight in eighths (× 3 with blur)   */
    uint8_t n;                        /* parts in use                        */
} tm_bice_ori_t;

typedef struct {
    tm_bice_ori_t ori[TM_EDGE_ORI_LEVELS];
    /* edge frame of a pixel, fixed point (8 fractional bits) in fine bins,
     * + 1 for the padding: across = ax[q][x] + ay[q][y], along = lx[q][x] +
     * ly[q][y] for a pixel at (x, y) of the patch with orientation level q */
    int32_t ax[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH], ay[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH];
    int32_t lx[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH], ly[TM_EDGE_ORI_LEVELS][TM_BICE_PATCH];
    /* coarse weights per axis, by fine coordinate (tm_bice_axis_weights_,
     * packed: padded start | w0 << 5 | w1 << 11 | w2 << 17) */
    uint32_t aw[(TM_BICE_FINE_ACROSS + 1) << 8], lw[(TM_BICE_FINE_ALONG + 1) << 8];
    tm_bice_hist_t hist;             /* tm_bice_describe_patch's histogram  */
    uint32_t coarse[TM_BICE_BITS];   /* unpadded copy for the selection      */
    uint32_t cand[TM_BICE_BITS], cand2[TM_BICE_BITS];  /* top-20 % selection */
    uint16_t cidx[TM_BICE_BITS];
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

/* The descriptor of a histogram of a patch with edge_pixels non-zero
 * pixels (of its 3,600): as tm_bice_describe_patch. */
int tm_bice_hist_describe(const tm_bice_hist_t *hist, int edge_pixels,
                          int blank_permille, tm_bice_t *out, tm_bice_work_t *work);

/* Non-zero pixels of the 60×60 patch at (x0, y0) (inside the image). */
int tm_bice_count_patch(const tm_edgemap_t *em, int x0, int y0);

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

/* ---- one pixel's share (inline: the query folds ~15,000 per stroke) ---- */

/* Overflow bound (why uint32 is enough): per axis a pixel's coarse
 * weights are ≤ 3·16 = 48 each and sum to 4·16 = 64; orientation weights
 * sum to 8 (32 with the blur), m ≤ 255.  A coarse bin is reached only by
 * pixels within 2.5 fine bins of its centre per axis (≤ 10 × 27 = 270
 * pixels of the 60×60 patch), directly or mirrored across the wrap (× 2):
 * ≤ 540 · 255 · 8 · 48 · 48 < 2.6·10⁹ < 2³².  With TM_BICE_ORIENT_BLUR the
 * spatial weights are in 8ths (TM_BICE_SUB 3): ≤ 540 · 255 · 24 · 24 · 24 < 2³². */
#if TM_BICE_ORIENT_BLUR
#define TM_BICE_SUB 3
#else
#define TM_BICE_SUB 4
#endif
#define TM_BICE_FX 8                 /* fractional bits of the fine coordinates */

/* The coarse weights along one axis of a pixel at fine coordinate f (8
 * fractional bits, + 1 bin of padding; f in (0, (F + 1)·256) after the disc
 * test): fine bins i0 = ⌊f⌋ − 1 and i0 + 1 share it bilinearly (weights
 * v0, v1 in 16ths, 8ths with the blur; a bin outside 0..F−1 dropped); fine
 * bin i gives 3 to coarse i / 2 and 1 to its neighbour on its side (the [1 3 3 1] stride-2
 * filter).  Returns the padded coarse index s, with the weights w[0..2] of
 * padded bins s .. s + 2 (s + 2 ≤ C + 1: never past the padding). */
static inline int tm_bice_axis_weights_(int32_t f, int F, uint32_t w[3])
{
    const int sh = TM_BICE_FX - TM_BICE_SUB;
    int i0 = (f >> TM_BICE_FX) - 1;
    uint32_t r = (uint32_t)f & ((1u << TM_BICE_FX) - 1);
    uint32_t v1 = (r + ((1u << sh) / 2 - 1) + ((r >> sh) & 1)) >> sh;   /* half to even */
    uint32_t v0 = (1u << TM_BICE_SUB) - v1;
    if (i0 < 0) v0 = 0;
    if (i0 + 1 >= F) v1 = 0;
    if (!(i0 & 1)) {                 /* i0 = 2A: coarse A − 1, A, A + 1 */
        w[0] = v0; w[1] = 3 * (v0 + v1); w[2] = v1;
        return i0 >> 1;              /* padded index of A − 1 */
    }
    if (i0 > 0) {                    /* i0 = 2A + 1: coarse A, A + 1 */
        w[0] = 0; w[1] = 3 * v0 + v1; w[2] = v0 + 3 * v1;
        return i0 >> 1;              /* padded index of A − 1: weight 0 */
    }
    w[0] = 3 * v0 + v1;              /* i0 = −1 (v0 = 0): coarse −1, 0 */
    w[1] = v0 + 3 * v1;
    w[2] = 0;
    return 0;
}

/* The edge frame of a pixel at (x, y) of a patch with orientation level q:
 * 0 when it lies outside the descriptor's disc-like region (corners of the
 * patch fall outside ±30 in the edge frame: fine coordinate in (−1, F),
 * i.e. padded in (0, F + 1)), else 1 with its coarse weights across (a)
 * and along (l) and the padded histogram offset of their first bins. */
typedef struct {
    uint32_t a0, a1, a2, l0, l1, l2;
    int off;
} tm_bice_frame_t;

static inline __attribute__((always_inline))
int tm_bice_pixel_frame(const tm_bice_work_t *work, int x, int y, unsigned q, tm_bice_frame_t *f)
{
    enum { FA = TM_BICE_FINE_ACROSS, FL = TM_BICE_FINE_ALONG, HA = TM_BICE_HIST_ACROSS,
           ONE = 1 << TM_BICE_FX };
    int32_t fa = work->ax[q][x] + work->ay[q][y];
    int32_t fl = work->lx[q][x] + work->ly[q][y];
    if ((uint32_t)(fa - 1) >= (uint32_t)((FA + 1) * ONE - 1) ||
        (uint32_t)(fl - 1) >= (uint32_t)((FL + 1) * ONE - 1))
        return 0;
    const uint32_t ea = work->aw[fa], el = work->lw[fl];
    f->a0 = (ea >> 5) & 63; f->a1 = (ea >> 11) & 63; f->a2 = ea >> 17;
    f->l0 = (el >> 5) & 63; f->l1 = (el >> 11) & 63; f->l2 = el >> 17;
    f->off = (int)(el & 31) * HA + (int)(ea & 31);
    return 1;
}

/* Adds v × the frame's 3 × 3 weights to the bins of one orientation part
 * (base, sign: tm_bice_ori_t). */
static inline __attribute__((always_inline))
void tm_bice_hist_part(tm_bice_hist_t *hist, const tm_bice_frame_t *f, int base, int sign,
                       uint32_t v)
{
    enum { HA = TM_BICE_HIST_ACROSS };
    const uint32_t r0 = v * f->l0, r1 = v * f->l1, r2 = v * f->l2;
#if defined(__GNUC__)
    /* each row's three bins as one four-lane update, the fourth lane
     * (weight 0) on the next bin, or the guard word */
    typedef uint32_t u32x4 __attribute__((vector_size(16), aligned(4)));
    if (sign > 0) {
        const u32x4 a = { f->a0, f->a1, f->a2, 0 };
        uint32_t *c = hist->c + 1 + base + f->off;
        *(u32x4 *)c += a * r0;
        *(u32x4 *)(c + HA) += a * r1;
        *(u32x4 *)(c + 2 * HA) += a * r2;
    } else {                                     /* mirrored: c[0], c[−1], c[−2] */
        const u32x4 a = { 0, f->a2, f->a1, f->a0 };
        uint32_t *c = hist->c + 1 + base - f->off - 3;
        *(u32x4 *)c += a * r0;
        *(u32x4 *)(c - HA) += a * r1;
        *(u32x4 *)(c - 2 * HA) += a * r2;
    }
#else
    if (sign > 0) {
        uint32_t *c = hist->c + 1 + base + f->off;
        c[0] += r0 * f->a0; c[1] += r0 * f->a1; c[2] += r0 * f->a2;
        c[HA] += r1 * f->a0; c[HA + 1] += r1 * f->a1; c[HA + 2] += r1 * f->a2;
        c[2 * HA] += r2 * f->a0; c[2 * HA + 1] += r2 * f->a1; c[2 * HA + 2] += r2 * f->a2;
    } else {                                     /* mirrored */
        uint32_t *c = hist->c + 1 + base - f->off;
        c[0] += r0 * f->a0; c[-1] += r0 * f->a1; c[-2] += r0 * f->a2;
        c[-HA] += r1 * f->a0; c[-HA - 1] += r1 * f->a1; c[-HA - 2] += r1 * f->a2;
        c[-2 * HA] += r2 * f->a0; c[-2 * HA - 1] += r2 * f->a1; c[-2 * HA - 2] += r2 * f->a2;
    }
#endif
}

/* Adds (sign +1) or takes out (sign −1) the share of one edge pixel of
 * strength m > 0 and orientation level q at (x, y) of a patch (0 ≤ x, y <
 * 60) to hist; exact (integer, wrapping), so adding then taking out leaves
 * hist as it was.  Returns 0 when the pixel lies outside the descriptor's
 * disc-like region (nothing changed), else 1.  The work must be
 * initialised (tm_bice_work_init). */
static inline __attribute__((always_inline))
int tm_bice_hist_pixel(const tm_bice_work_t *work, tm_bice_hist_t *hist,
                       int x, int y, unsigned m, unsigned q, int sign)
{
    tm_bice_frame_t f;
    if (!tm_bice_pixel_frame(work, x, y, q, &f)) return 0;
    const tm_bice_ori_t *o = &work->ori[q];
    const uint32_t sm = sign < 0 ? 0u - m : m;      /* wrapping: exact removal */
    for (int p = 0; p < o->n; p++)
        tm_bice_hist_part(hist, &f, o->base[p], o->sign[p], sm * o->w[p]);
    return 1;
}

#endif
