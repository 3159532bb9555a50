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
 * is integer, the [1 3 3 1] coarsening integer, and the top-20 % selection
 * a radix select: integer ties are broken by the lower bin index, as the
 * float version did. */
#include "bice.h"

#include <math.h>
#include <string.h>

#define FA TM_BICE_FINE_ACROSS
#define FL TM_BICE_FINE_ALONG
#define FO TM_BICE_FINE_ORIENT
#define CA TM_BICE_ACROSS
#define CL TM_BICE_ALONG
#define CO TM_BICE_ORIENT
#define PA (FA + 2)          /* padded fine histogram, see fine_row() */
#define PL (FL + 2)
#define P  TM_BICE_PATCH
#define FX 8                 /* fractional bits of the fine coordinates */
#define ONE (1 << FX)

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
        tm_bice_ori_t *o = &work->ori[q];
        /* fine orientation bin j is centred on (j − 0.5) π / FO, so coarse
         * bin O (fine 2O, 2O+1) is centred on O·45°: horizontal and vertical
         * edges, the commonest in drawings, sit mid-bin instead of on a
         * boundary where a degree of wobble would flip bits.  With 64 levels
         * and 8 fine bins the split is exact in eighths. */
        int e = q * FO * 2 / TM_EDGE_ORI_LEVELS + 1;     /* 2·fo, fo = q/8 + ½ */
        int fo8 = q * FO * 8 / TM_EDGE_ORI_LEVELS + 4;   /* 8·fo             */
        int j0 = e / 2;
        int j1 = j0 + 1;
        o->w1 = (uint8_t)(fo8 - 8 * j0);
        o->w0 = (uint8_t)(8 - o->w1);
        o->flip0 = j0 >= FO;
        o->flip1 = j1 >= FO;
        o->o0 = (uint8_t)(j0 >= FO ? j0 - FO : j0);
        o->o1 = (uint8_t)(j1 >= FO ? j1 - FO : j1);
        /* padded index of (a, l): unflipped (o·PL + l + 1)·PA + a + 1;
         * mirrored (o·PL + FL − l)·PA + FA − a.  With the +1 bin already in
         * the coordinates, padded (A, L) = (a + 1, l + 1) maps to
         * o·PL·PA + L·PA + A unflipped, (o·PL + PL − 1 − L)·PA + PA − 1 − A
         * mirrored. */
        o->base0 = o->flip0 ? (int16_t)((o->o0 * PL + PL - 1) * PA + PA - 1) : (int16_t)(o->o0 * PL * PA);
        o->base1 = o->flip1 ? (int16_t)((o->o1 * PL + PL - 1) * PA + PA - 1) : (int16_t)(o->o1 * PL * PA);
        o->sign0 = o->flip0 ? -1 : 1;
        o->sign1 = o->flip1 ? -1 : 1;
    }
    work->ready = 1;
}

/* The fine histogram is stored with one bin of padding on each side across
 * and along (PA × PL per orientation), so the four bilinear corners of a
 * pixel never need a range test: corners that fall off the patch land in
 * the padding, which the coarsening never reads.  A bin reached across the
 * π wrap is mirrored, because the normal there points the other way
 * (across → −across, along → −along); with the padding the mirror is an
 * index reflection, precomputed per orientation level as a base and a sign
 * (tm_bice_ori_t.base, .sign). */
static inline const uint32_t *fine_row(const uint32_t *fine, int o, int l)
{
    return fine + (o * PL + l + 1) * PA + 1;
}

/* Overflow bound (why uint32 is enough): a pixel adds m·8·(≤ 64) ≤ 130,560
 * to the fine histogram in total (spatial weights in 64ths, orientation in
 * eighths, m ≤ 255); 3,600 pixels give ≤ 4.7·10⁸, and a coarse bin takes at
 * most 9 × (3 × 3, orientation block-summed) of that total: < 2³². With
 * TM_BICE_ORIENT_BLUR a coarse bin takes ≤ 27×, so the fine values are then
 * divided by 4 before coarsening (see histogram_coarsen). */
#if TM_BICE_ORIENT_BLUR
#define COARSE_SHIFT 2
#else
#define COARSE_SHIFT 0
#endif

static void histogram_coarsen(tm_bice_work_t *work)
{
    const uint32_t *fine = work->fine;
    uint32_t *p1 = work->pass1, *p2 = work->pass2, *c = work->coarse;
    /* across: FA → CA with [1 3 3 1] stride 2 (= [1 2 1] blur then a 2-bin
     * block sum), zero outside the patch */
    for (int ol = 0; ol < FO * FL; ol++) {
        const uint32_t *src = fine_row(fine, ol / FL, ol % FL);
        uint32_t *dst = p1 + ol * CA;
        uint32_t s[FA];
        for (int a = 0; a < FA; a++) s[a] = src[a] >> COARSE_SHIFT;
        dst[0] = 3 * (s[0] + s[1]) + s[2];
        for (int A = 1; A < CA - 1; A++)
            dst[A] = s[2 * A - 1] + 3 * (s[2 * A] + s[2 * A + 1]) + s[2 * A + 2];
        dst[CA - 1] = s[FA - 3] + 3 * (s[FA - 2] + s[FA - 1]);
    }
    /* along: FL → CL, the same filter */
    for (int o = 0; o < FO; o++) {
        const uint32_t *src = p1 + o * FL * CA;
        for (int L = 0; L < CL; L++) {
            uint32_t *dst = p2 + (o * CL + L) * CA;
            const uint32_t *r1 = src + (2 * L) * CA, *r2 = r1 + CA;
            if (L == 0) {
                const uint32_t *r3 = r2 + CA;
                for (int A = 0; A < CA; A++) dst[A] = 3 * (r1[A] + r2[A]) + r3[A];
            } else if (L == CL - 1) {
                const uint32_t *r0 = r1 - CA;
                for (int A = 0; A < CA; A++) dst[A] = r0[A] + 3 * (r1[A] + r2[A]);
            } else {
                const uint32_t *r0 = r1 - CA, *r3 = r2 + CA;
                for (int A = 0; A < CA; A++) dst[A] = r0[A] + 3 * (r1[A] + r2[A]) + r3[A];
            }
        }
    }
    /* orientation: FO → CO, circular; the wrapped neighbour is mirrored.
     * The soft binning already spreads an edge over two fine orientation
     * bins; blurring there as well made every straight edge fill its two
     * neighbouring coarse orientations with copies of itself (bins of
     * weight 1/3 that the top-20 % rule still sets on sparse patches), so a
     * vertical and a 45° edge shared 2/3 of their bits.  The default is a
     * plain block sum; TM_BICE_ORIENT_BLUR=1 restores the [1 3 3 1] blur. */
    for (int O = 0; O < CO; O++) {
        uint32_t *dst = c + O * CL * CA;
        const uint32_t *a = p2 + (2 * O) * CL * CA, *b = a + CL * CA;
#if TM_BICE_ORIENT_BLUR
        for (int i = 0; i < CL * CA; i++) dst[i] = 3 * (a[i] + b[i]);
        for (int t = 0; t < 2; t++) {
            int o = t ? 2 * O + 2 : 2 * O - 1;
            int flip = 0;
            if (o < 0) { o += FO; flip = 1; }
            if (o >= FO) { o -= FO; flip = 1; }
            const uint32_t *src = p2 + o * CL * CA;
            if (!flip)
                for (int i = 0; i < CL * CA; i++) dst[i] += src[i];
            else   /* (L, A) ← (CL − 1 − L, CA − 1 − A): a full reversal */
                for (int i = 0; i < CL * CA; i++) dst[i] += src[CL * CA - 1 - i];
        }
#else
        for (int i = 0; i < CL * CA; i++) dst[i] = a[i] + b[i];
#endif
    }
}

/* Sets the TM_BICE_SET_BITS largest non-zero bins; ties go to the lower
 * index (deterministic).  Radix select on the top byte of the values
 * (scaled by the maximum's bit length), then on the exact values inside
 * the boundary bucket: ≈ 3 passes over 432 bins instead of a sort. */
static void histogram_binarise(tm_bice_work_t *work, tm_bice_t *out)
{
    const uint32_t *c = work->coarse;
    memset(out, 0, sizeof *out);
    uint32_t mx = 0;
    int nonzero = 0;
    for (int b = 0; b < TM_BICE_BITS; b++) {
        mx |= c[b];
        nonzero += c[b] != 0;
    }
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
    /* bucket B holding the n-th largest; `above` bins are in higher buckets */
    int B = 255, above = 0;
    while (above + hist[B] < TM_BICE_SET_BITS) above += hist[B--];
    /* the exact threshold inside bucket B: the same radix step on the next
     * 8 bits of its members only, until the bucket is one value */
    int need = TM_BICE_SET_BITS - above;
    uint32_t *cand = work->cand;
    int nc = 0;
    for (int b = 0; b < TM_BICE_BITS; b++)
        if ((int)(c[b] >> shift) == B) cand[nc++] = c[b];
    uint32_t prefix = (uint32_t)B;
    while (shift > 0) {
        int sh = shift > 8 ? shift - 8 : 0;
        uint32_t mask = (1u << (shift - sh)) - 1;
        memset(hist, 0, sizeof hist);
        for (int j = 0; j < nc; j++) hist[(cand[j] >> sh) & mask]++;
        int b2 = (int)mask;
        while (hist[b2] < need) need -= hist[b2--];
        int n2 = 0;
        for (int j = 0; j < nc; j++)
            if ((int)((cand[j] >> sh) & mask) == b2) cand[n2++] = cand[j];
        nc = n2;
        prefix = (prefix << (shift - sh)) | (uint32_t)b2;
        shift = sh;
    }
    uint32_t thr = prefix;
    /* `need` bins equal to thr are set, from the lowest index up */
    int eq = need;
    for (int b = 0; b < TM_BICE_BITS; b++) {
        uint32_t v = c[b];
        if (v > thr || (v == thr && eq-- > 0))
            out->w[b >> 6] |= (uint64_t)1 << (b & 63);
    }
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

int tm_bice_describe_patch(const tm_edgemap_t *em, int x0, int y0,
                           int blank_permille, tm_bice_t *out,
                           tm_bice_work_t *work)
{
    if (!work->ready) tm_bice_work_init(work);
    memset(out, 0, sizeof *out);
    if (x0 < 0 || y0 < 0 || x0 + P > TM_EDGE_SIZE || y0 + P > TM_EDGE_SIZE)
        return 0;
    /* blank test first, on the magnitudes only, 8 bytes at a time (a
     * non-zero byte count per word by folding its bits): most patches a
     * stroke touches at its ends are blank or nearly */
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
    if (count * 1000 < blank_permille * P * P)
        return 0;

    uint32_t *fine = work->fine;
    memset(fine, 0, sizeof work->fine);
    for (int y = 0; y < P; y++) {
        const uint8_t *mrow = em->mag + (y0 + y) * TM_EDGE_SIZE + x0;
        const uint8_t *orow = em->ori + (y0 + y) * TM_EDGE_SIZE + x0;
        const int32_t *ay = &work->ay[0][y], *ly = &work->ly[0][y];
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
                unsigned m = mrow[x];
                unsigned q = orow[x];
                int32_t fa = work->ax[q][x] + ay[q * P];
                int32_t fl = work->lx[q][x] + ly[q * P];
                /* corners of the patch fall outside ±30 in the edge frame:
                 * the descriptor covers the disc-like region only (fine
                 * coordinate in (−1, F), i.e. padded in (0, F + 1)) */
                if ((uint32_t)(fa - 1) >= (uint32_t)((FA + 1) * ONE - 1) ||
                    (uint32_t)(fl - 1) >= (uint32_t)((FL + 1) * ONE - 1))
                    continue;
                const tm_bice_ori_t *o = &work->ori[q];
                uint32_t wa1 = (uint32_t)fa & (ONE - 1), wl1 = (uint32_t)fl & (ONE - 1);
                uint32_t wa0 = ONE - wa1, wl0 = ONE - wl1;
                /* spatial weights in 64ths (the bound above) */
                uint32_t w00 = (wa0 * wl0) >> (2 * FX - 6), w10 = (wa1 * wl0) >> (2 * FX - 6);
                uint32_t w01 = (wa0 * wl1) >> (2 * FX - 6), w11 = (wa1 * wl1) >> (2 * FX - 6);
                uint32_t m0 = m * o->w0, m1 = m * o->w1;
                int off = (fl >> FX) * PA + (fa >> FX);
                uint32_t *f0 = fine + o->base0 + o->sign0 * off;
                uint32_t *f1 = fine + o->base1 + o->sign1 * off;
                const int s0 = o->sign0, s1 = o->sign1;
                f0[0] += m0 * w00;
                f1[0] += m1 * w00;
                f0[s0] += m0 * w10;
                f1[s1] += m1 * w10;
                f0[s0 * PA] += m0 * w01;
                f1[s1 * PA] += m1 * w01;
                f0[s0 * (PA + 1)] += m0 * w11;
                f1[s1 * (PA + 1)] += m1 * w11;
            }
        }
    }
    histogram_coarsen(work);
    histogram_binarise(work, out);
    return 1;
}

int tm_bice_count_bits(const tm_bice_t *d)
{
    int n = 0;
    for (int i = 0; i < TM_BICE_WORDS; i++) n += __builtin_popcountll(d->w[i]);
    return n;
}
