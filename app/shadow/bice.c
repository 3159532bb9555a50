/* bice.c — see bice.h.  BICE descriptor of one patch (Zitnick ECCV 2010;
 * design §4.1), in fixed point.
 *
 * Why fixed point and tables: the descriptor runs for every patch a stroke
 * touches (≈ 50 per stroke) on a Cortex-A53 (design §8).  The rotation of a
 * pixel into its edge frame is linear in its offset from the patch centre,
 * and the frame depends only on the pixel's orientation level, so
 * across = AX[q][x] + AY[q][y] and along = LX[q][x] + LY[q][y] (four small
 * tables, 8 fractional bits); the orientation split is exact in eighths
 * (level q's centre lies at q/8 + ½ fine orientation bins).  The histogram
 * is integer, and the top-20 % selection a radix select: integer ties are
 * broken by the lower bin index.
 *
 * Why straight into the coarse histogram: the fine histogram's bilinear
 * binning followed by the [1 3 3 1] stride-2 coarsening is, per axis, one
 * piecewise-linear kernel over at most 3 coarse bins (axis_weights), so a
 * pixel adds m × orientation weight × across weight × along weight to ≤ 3 ×
 * 3 coarse bins per orientation part.  The spatial weights are separable,
 * in 16ths of a fine bin per axis (rounded half to even, so a mirrored
 * coordinate gets exactly mirrored weights), which makes every histogram an
 * exact integer sum over its pixels: the query updates its histograms one
 * changed pixel at a time (hint_query.c) and gets the very descriptors a
 * description from scratch gives.  There is no fine histogram to clear and
 * no coarsening pass. */
#include "bice.h"

#include <math.h>
#include <string.h>

#define FA TM_BICE_FINE_ACROSS
#define FL TM_BICE_FINE_ALONG
#define FO TM_BICE_FINE_ORIENT
#define CA TM_BICE_ACROSS
#define CL TM_BICE_ALONG
#define CO TM_BICE_ORIENT
#define HA TM_BICE_HIST_ACROSS /* padded coarse histogram (bice.h)       */
#define HL TM_BICE_HIST_ALONG
#define P  TM_BICE_PATCH
#define FX TM_BICE_FX
#define ONE (1 << FX)

/* Padded histogram index of coarse (0, 0) of orientation O: coarse (A, L)
 * is at base + sign·((L + 1)·HA + A + 1); mirrored (A, L → CA − 1 − A,
 * CL − 1 − L) that is a reflection of the padded index, so a mirrored part
 * is a base at the far corner and sign −1. */
static void ori_add(tm_bice_ori_t *o, int O, int flip, int w)
{
    int base = flip ? (O * HL + HL - 1) * HA + HA - 1 : O * HL * HA;
    int sign = flip ? -1 : 1;
    for (int i = 0; i < o->n; i++)
        if (o->base[i] == base && o->sign[i] == sign) { o->w[i] = (uint8_t)(o->w[i] + w); return; }
    o->base[o->n] = (int16_t)base;
    o->sign[o->n] = (int8_t)sign;
    o->w[o->n] = (uint8_t)w;
    o->n++;
}

void tm_bice_work_init(tm_bice_work_t *work)
{
    const double pi = 3.14159265358979323846;
    const double half = 0.5 * P, sa = (double)FA / P, sl = (double)FL / P;
    for (int q = 0; q < TM_EDGE_ORI_LEVELS; q++) {
        double theta = q * pi / TM_EDGE_ORI_LEVELS;   /* level centre */
        double c = cos(theta), s = sin(theta);
        /* continuous fine coordinate of a signed offset u ∈ [−30, 30] is
         * (u + 30)·F/60 − 0.5 (bins centred on integers); stored + 1 bin so
         * that the integer part is directly the padded index (≥ 0 for every
         * pixel the disc test keeps).  Each product is rounded on its own
         * and the constant added exactly, so a mirrored or 90°-rotated edge
         * gets exactly mirrored coordinates. */
        for (int i = 0; i < P; i++) {
            double d = i + 0.5 - half;
            work->ax[q][i] = (int32_t)lround(d * c * sa * ONE) + (int32_t)lround((half * sa + 0.5) * ONE);
            work->ay[q][i] = (int32_t)lround(d * s * sa * ONE);
            work->lx[q][i] = (int32_t)lround(-d * s * sl * ONE) + (int32_t)lround((half * sl + 0.5) * ONE);
            work->ly[q][i] = (int32_t)lround(d * c * sl * ONE);
        }
        /* fine orientation bin j is centred on (j − 0.5) π / FO, so coarse
         * bin O (fine 2O, 2O+1) is centred on O·45°: horizontal and vertical
         * edges, the commonest in drawings, sit mid-bin instead of on a
         * boundary where a degree of wobble would flip bits.  With 64 levels
         * and 8 fine bins the split is exact in eighths. */
        int e = q * FO * 2 / TM_EDGE_ORI_LEVELS + 1;     /* 2·fo, fo = q/8 + ½ */
        int fo8 = q * FO * 8 / TM_EDGE_ORI_LEVELS + 4;   /* 8·fo             */
        int j0 = e / 2;
        int fw[2] = { 8 - (fo8 - 8 * j0), fo8 - 8 * j0 };  /* bins j0, j0 + 1 */
        tm_bice_ori_t *o = &work->ori[q];
        memset(o, 0, sizeof *o);
        for (int k = 0; k < 2; k++) {
            if (!fw[k]) continue;
            int j = j0 + k, flip = j >= FO;
            if (flip) j -= FO;
#if TM_BICE_ORIENT_BLUR
            /* [1 3 3 1] stride 2: fine j gives 3 to coarse j/2 and 1 to the
             * neighbour on its side, across the wrap mirrored */
            ori_add(o, j / 2, flip, 3 * fw[k]);
            int nb = (j & 1) ? j / 2 + 1 : j / 2 - 1, nflip = flip;
            if (nb < 0) { nb += CO; nflip ^= 1; }
            if (nb >= CO) { nb -= CO; nflip ^= 1; }
            ori_add(o, nb, nflip, fw[k]);
#else
            ori_add(o, j / 2, flip, fw[k]);
#endif
        }
    }
    /* the coarse weights of every fine coordinate, per axis */
    for (int f = 0; f < ((FA + 1) << FX); f++) {
        uint32_t w[3];
        int st = f > 0 ? tm_bice_axis_weights_(f, FA, w) : 0;
        if (f == 0) w[0] = w[1] = w[2] = 0;
        work->aw[f] = (uint32_t)st | w[0] << 5 | w[1] << 11 | w[2] << 17;
    }
    for (int f = 0; f < ((FL + 1) << FX); f++) {
        uint32_t w[3];
        int st = f > 0 ? tm_bice_axis_weights_(f, FL, w) : 0;
        if (f == 0) w[0] = w[1] = w[2] = 0;
        work->lw[f] = (uint32_t)st | w[0] << 5 | w[1] << 11 | w[2] << 17;
    }
    work->ready = 1;
}

/* Sets the TM_BICE_SET_BITS largest non-zero bins of work->coarse (OR of
 * all values mx, nonzero of them non-zero); ties go to the lower index
 * (deterministic).  Radix select: a histogram of the top 8 significant
 * bits finds the boundary bucket; bins above it are set in the same pass
 * that gathers the bucket's members, and among those (a handful, in index
 * order) the largest are picked by rank, or for a crowded bucket by
 * further radix steps on the lower bits.  ≈ 2 passes over 432 bins. */
static void histogram_binarise(tm_bice_work_t *work, uint32_t mx, int nonzero, tm_bice_t *out)
{
    const uint32_t *c = work->coarse;
    memset(out, 0, sizeof *out);
    if (nonzero <= TM_BICE_SET_BITS) {
        /* with fewer non-empty bins than 20 %, only the non-empty ones are
         * set: an empty bin carries no edge evidence */
        for (int b = 0; b < TM_BICE_BITS; b++)
            if (c[b]) out->w[b >> 6] |= (uint64_t)1 << (b & 63);
        return;
    }
    int bits = 32 - __builtin_clz(mx);
    int shift = bits > 8 ? bits - 8 : 0;
    uint16_t hist[256];
    memset(hist, 0, sizeof hist);
    for (int b = 0; b < TM_BICE_BITS; b++) hist[c[b] >> shift]++;
    /* bucket B holding the n-th largest; `above` bins are in higher
     * buckets (four buckets a step while the whole four fit) */
    uint32_t B = 255;
    int above = 0;
    while (B >= 3) {
        int four = hist[B] + hist[B - 1] + hist[B - 2] + hist[B - 3];
        if (above + four >= TM_BICE_SET_BITS) break;
        above += four;
        B -= 4;
    }
    while (above + hist[B] < TM_BICE_SET_BITS) above += hist[B--];
    int need = TM_BICE_SET_BITS - above;      /* 1 .. hist[B] from bucket B */
    uint32_t *cand = work->cand;
    uint16_t *cidx = work->cidx;
    int nc = 0;
#if defined(__GNUC__)
    /* four bins a step: the bits above B from a lane mask, the members of
     * B gathered only where a lane holds one */
    typedef uint32_t u32x4 __attribute__((vector_size(16)));
    const u32x4 vb = { B, B, B, B }, lane = { 1, 2, 4, 8 };
    _Static_assert(TM_BICE_BITS % 4 == 0, "four bins a step");
    for (int b = 0; b < TM_BICE_BITS; b += 4) {
        u32x4 v;
        memcpy(&v, c + b, sizeof v);
        u32x4 k = v >> (unsigned)shift;
        u32x4 gt = (u32x4)(k > vb) & lane, eq = (u32x4)(k == vb);
        uint64_t nib = gt[0] | gt[1] | gt[2] | gt[3];
        out->w[b >> 6] |= nib << (b & 63);
        if (eq[0] | eq[1] | eq[2] | eq[3])
            for (int i = 0; i < 4; i++)
                if (eq[i]) { cand[nc] = v[i]; cidx[nc++] = (uint16_t)(b + i); }
    }
#else
    for (int b = 0; b < TM_BICE_BITS; b++) {
        uint32_t k = c[b] >> shift;
        if (k > B) out->w[b >> 6] |= (uint64_t)1 << (b & 63);
        else if (k == B) { cand[nc] = c[b]; cidx[nc++] = (uint16_t)b; }
    }
#endif
    if (need < nc && nc <= 24) {
        /* rank = members before it in the order (value desc, index asc) */
        for (int i = 0; i < nc; i++) {
            int rank = 0;
            for (int j = 0; j < nc; j++)
                rank += cand[j] > cand[i] || (cand[j] == cand[i] && j < i);
            if (rank < need) out->w[cidx[i] >> 6] |= (uint64_t)1 << (cidx[i] & 63);
        }
        return;
    }
    /* the exact threshold: more radix steps over the members' lower bits */
    uint32_t thr = B;
    int left = need;
    if (need < nc) {
        uint32_t *v = work->cand2;
        memcpy(v, cand, (size_t)nc * sizeof *v);
        int nv = nc;
        while (shift > 0) {
            int sh = shift > 8 ? shift - 8 : 0;
            uint32_t mask = (1u << (shift - sh)) - 1;
            memset(hist, 0, sizeof hist);
            for (int j = 0; j < nv; j++) hist[(v[j] >> sh) & mask]++;
            int b2 = (int)mask;
            while (hist[b2] < left) left -= hist[b2--];
            int n2 = 0;
            for (int j = 0; j < nv; j++)
                if ((int)((v[j] >> sh) & mask) == b2) v[n2++] = v[j];
            nv = n2;
            thr = (thr << (shift - sh)) | (uint32_t)b2;
            shift = sh;
        }
    } else {
        thr = 0;          /* the whole bucket is taken */
        left = nc;
    }
    /* members above thr, then `left` equal to it from the lowest index up */
    int taken_above = 0;
    for (int i = 0; i < nc; i++) taken_above += cand[i] > thr;
    int eq = need - taken_above;
    (void)left;
    for (int i = 0; i < nc; i++)
        if (cand[i] > thr || (cand[i] == thr && eq-- > 0))
            out->w[cidx[i] >> 6] |= (uint64_t)1 << (cidx[i] & 63);
}

/* 8 pixels of a patch row from x (the last word of a 60-pixel row holds
 * only 4: the rest is masked off, never read past the row's end). */
static inline uint64_t load_row8(const uint8_t *row, int x)
{
    uint64_t v = 0;
    if (x + 8 <= P) memcpy(&v, row + x, 8);
    else memcpy(&v, row + x, (size_t)(P - x));
    return v;
}

int tm_bice_count_patch(const tm_edgemap_t *em, int x0, int y0)
{
    /* 8 bytes at a time: a non-zero byte count per word by folding its bits */
    int count = 0;
    for (int y = 0; y < P; y++) {
        const uint8_t *mrow = em->mag + (y0 + y) * TM_EDGE_SIZE + x0;
        for (int x = 0; x < P; x += 8) {
            uint64_t v = load_row8(mrow, x);
            if (!v) continue;
            v |= v >> 4; v |= v >> 2; v |= v >> 1;
            count += __builtin_popcountll(v & UINT64_C(0x0101010101010101));
        }
    }
    return count;
}

int tm_bice_hist_describe(const tm_bice_hist_t *hist, int edge_pixels,
                          int blank_permille, tm_bice_t *out, tm_bice_work_t *work)
{
    memset(out, 0, sizeof *out);
    if (edge_pixels * 1000 < blank_permille * P * P)
        return 0;
    uint32_t *c = work->coarse;
    for (int r = 0; r < CO * CL; r++)      /* the 24 rows without padding */
        memcpy(c + r * CA, hist->c + 1 + ((r / CL) * HL + r % CL + 1) * HA + 1, CA * sizeof *c);
    /* maximum's bit length (OR of all) and non-zero count, 4 bins at a time */
    uint32_t mx = 0;
    int nonzero = 0;
#if defined(__GNUC__)
    typedef uint32_t u32x4 __attribute__((vector_size(16)));
    u32x4 vo = { 0, 0, 0, 0 }, vn = { 0, 0, 0, 0 };
    for (int b = 0; b < TM_BICE_BITS; b += 4) {
        u32x4 v;
        memcpy(&v, c + b, sizeof v);
        vo |= v;
        vn -= (u32x4)(v != 0);     /* a true lane is all ones: −(−1) */
    }
    mx = vo[0] | vo[1] | vo[2] | vo[3];
    nonzero = (int)(vn[0] + vn[1] + vn[2] + vn[3]);
#else
    for (int b = 0; b < TM_BICE_BITS; b++) { mx |= c[b]; nonzero += c[b] != 0; }
#endif
    histogram_binarise(work, mx, nonzero, out);
    return 1;
}

int tm_bice_describe_patch(const tm_edgemap_t *em, int x0, int y0,
                           int blank_permille, tm_bice_t *out,
                           tm_bice_work_t *work)
{
    if (!work->ready) tm_bice_work_init(work);
    memset(out, 0, sizeof *out);
    if (x0 < 0 || y0 < 0 || x0 + P > TM_EDGE_SIZE || y0 + P > TM_EDGE_SIZE)
        return 0;
    /* blank test first, on the magnitudes only: most patches a stroke
     * touches at its ends are blank or nearly */
    int count = tm_bice_count_patch(em, x0, y0);
    if (count * 1000 < blank_permille * P * P)
        return 0;
    tm_bice_hist_t *hist = &work->hist;
    memset(hist, 0, sizeof *hist);
    for (int y = 0; y < P; y++) {
        const uint8_t *mrow = em->mag + (y0 + y) * TM_EDGE_SIZE + x0;
        const uint8_t *orow = em->ori + (y0 + y) * TM_EDGE_SIZE + x0;
        for (int xw = 0; xw < P; xw += 8) {
            /* whole words of paper are skipped, and inside a word only the
             * non-zero bytes are visited (low bit of each non-zero byte,
             * lowest first): edge pixels are sparse */
            uint64_t v = load_row8(mrow, xw);
            if (!v) continue;
            v |= v >> 4; v |= v >> 2; v |= v >> 1;
            v &= UINT64_C(0x0101010101010101);
            for (; v; v &= v - 1) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
                int x = xw + 7 - (__builtin_ctzll(v) >> 3);
#else
                int x = xw + (__builtin_ctzll(v) >> 3);
#endif
                tm_bice_hist_pixel(work, hist, x, y, mrow[x], orow[x], 1);
            }
        }
    }
    return tm_bice_hist_describe(hist, count, blank_permille, out, work);
}

int tm_bice_count_bits(const tm_bice_t *d)
{
    int n = 0;
    for (int i = 0; i < TM_BICE_WORDS; i++) n += __builtin_popcountll(d->w[i]);
    return n;
}
