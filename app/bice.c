/* bice.c — see bice.h.  BICE descriptor of one patch (Zitnick ECCV 2010;
 * design §4.1). */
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

void tm_bice_work_init(tm_bice_work_t *work)
{
    const double pi = 3.14159265358979323846;
    for (int q = 0; q < TM_EDGE_ORI_LEVELS; q++) {
        double theta = q * pi / TM_EDGE_ORI_LEVELS;   /* level centre */
        tm_bice_ori_t *o = &work->ori[q];
        o->c = (float)cos(theta);
        o->s = (float)sin(theta);
        /* fine orientation bin j is centred on (j − 0.5) π / FO, so coarse
         * bin O (fine 2O, 2O+1) is centred on O·45°: horizontal and vertical
         * edges, the commonest in drawings, sit mid-bin instead of on a
         * boundary where a degree of wobble would flip bits */
        double fo = theta / (pi / FO) + 0.5;
        int j0 = (int)floor(fo);
        double w1 = fo - j0;
        int j1 = j0 + 1;
        o->w0 = (float)(1.0 - w1);
        o->w1 = (float)w1;
        o->flip0 = j0 >= FO;
        o->flip1 = j1 >= FO;
        o->o0 = (uint8_t)(j0 >= FO ? j0 - FO : j0);
        o->o1 = (uint8_t)(j1 >= FO ? j1 - FO : j1);
        /* padded index of (a, l): unflipped (o·PL + l + 1)·PA + a + 1;
         * mirrored (o·PL + FL − l)·PA + FA − a */
        o->base0 = o->flip0 ? (o->o0 * PL + FL) * PA + FA : (o->o0 * PL + 1) * PA + 1;
        o->base1 = o->flip1 ? (o->o1 * PL + FL) * PA + FA : (o->o1 * PL + 1) * PA + 1;
        o->sign0 = o->flip0 ? -1 : 1;
        o->sign1 = o->flip1 ? -1 : 1;
    }
    work->ready = 1;
}

/* The fine histogram is stored with one bin of padding on each side across
 * and along (PA × PL per orientation), so the four trilinear corners of a
 * pixel never need a range test: corners that fall off the patch land in
 * the padding, which the coarsening never reads.  A bin reached across the
 * π wrap is mirrored, because the normal there points the other way
 * (across → −across, along → −along); with the padding the mirror is an
 * index reflection, precomputed per orientation level as a base and a sign
 * (tm_bice_ori_t.base, .sign). */
static inline const float *fine_row(const float *fine, int o, int l)
{
    return fine + (o * PL + l + 1) * PA + 1;
}

/* [1 3 3 1] stride-2 filter = [1 2 1] blur followed by a 2-bin block sum. */
static const float k1331[4] = { 1.0f, 3.0f, 3.0f, 1.0f };
/* Orientation: the soft binning already spreads an edge over two fine
 * orientation bins; blurring there as well made every straight edge fill
 * its two neighbouring coarse orientations with copies of itself (bins of
 * weight 1/3 that the top-20 % rule still sets on sparse patches), so a
 * vertical and a 45° edge shared 2/3 of their bits.  TM_BICE_ORIENT_BLUR=1
 * restores the blur ([1 3 3 1]); the default 0 is a plain block sum. */
#if TM_BICE_ORIENT_BLUR
static const float k_orient[4] = { 1.0f, 3.0f, 3.0f, 1.0f };
#else
static const float k_orient[4] = { 0.0f, 1.0f, 1.0f, 0.0f };
#endif

static void histogram_coarsen(tm_bice_work_t *work)
{
    const float *fine = work->fine;
    float *p1 = work->pass1, *p2 = work->pass2, *c = work->coarse;
    /* across: FA → CA, zero outside the patch */
    for (int ol = 0; ol < FO * FL; ol++) {
        const float *src = fine_row(fine, ol / FL, ol % FL);
        float *dst = p1 + ol * CA;
        dst[0] = 3.0f * src[0] + 3.0f * src[1] + src[2];
        for (int A = 1; A < CA - 1; A++)
            dst[A] = src[2 * A - 1] + 3.0f * (src[2 * A] + src[2 * A + 1]) + src[2 * A + 2];
        dst[CA - 1] = src[FA - 3] + 3.0f * (src[FA - 2] + src[FA - 1]);
    }
    /* along: FL → CL */
    for (int o = 0; o < FO; o++) {
        for (int L = 0; L < CL; L++) {
            float *dst = p2 + (o * CL + L) * CA;
            for (int A = 0; A < CA; A++) dst[A] = 0.0f;
            for (int t = 0; t < 4; t++) {
                int l = 2 * L - 1 + t;
                if (l < 0 || l >= FL) continue;
                const float *src = p1 + (o * FL + l) * CA;
                for (int A = 0; A < CA; A++) dst[A] += k1331[t] * src[A];
            }
        }
    }
    /* orientation: FO → CO, circular; the wrapped neighbour is mirrored */
    for (int O = 0; O < CO; O++) {
        for (int L = 0; L < CL; L++) {
            float *dst = c + (O * CL + L) * CA;
            for (int A = 0; A < CA; A++) dst[A] = 0.0f;
            for (int t = 0; t < 4; t++) {
                if (k_orient[t] == 0.0f) continue;
                int o = 2 * O - 1 + t;
                int flip = 0;
                if (o < 0) { o += FO; flip = 1; }
                if (o >= FO) { o -= FO; flip = 1; }
                if (!flip) {
                    const float *src = p2 + (o * CL + L) * CA;
                    for (int A = 0; A < CA; A++) dst[A] += k_orient[t] * src[A];
                } else {
                    const float *src = p2 + (o * CL + (CL - 1 - L)) * CA;
                    for (int A = 0; A < CA; A++) dst[A] += k_orient[t] * src[CA - 1 - A];
                }
            }
        }
    }
}

/* Key that orders bins by value, ties by lower index first (deterministic
 * regardless of the select algorithm).  Non-negative floats order like their
 * bit patterns. */
static inline uint64_t bin_key(float v, int b)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    return ((uint64_t)u << 32) | (uint32_t)(TM_BICE_BITS - 1 - b);
}

/* Leaves the n largest keys in a[0..n) (unordered); returns the n-th
 * largest.  Hoare quickselect, median-of-three pivot. */
static uint64_t select_top(uint64_t *a, int len, int n)
{
    int lo = 0, hi = len - 1, k = n - 1;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        uint64_t x = a[lo], y = a[mid], z = a[hi];
        uint64_t pivot = (x > y) ? ((y > z) ? y : (x > z ? z : x))
                                 : ((x > z) ? x : (y > z ? z : y));
        int i = lo, j = hi;
        while (i <= j) {
            while (a[i] > pivot) i++;
            while (a[j] < pivot) j--;
            if (i <= j) { uint64_t t = a[i]; a[i] = a[j]; a[j] = t; i++; j--; }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break;
    }
    return a[k];
}

static void histogram_binarise(tm_bice_work_t *work, tm_bice_t *out)
{
    const float *c = work->coarse;
    uint64_t *order = work->order;
    int nonzero = 0;
    for (int b = 0; b < TM_BICE_BITS; b++) {
        order[b] = bin_key(c[b], b);
        nonzero += c[b] > 0.0f;
    }
    memset(out, 0, sizeof *out);
    /* with fewer non-empty bins than 20 %, only the non-empty ones are set:
     * an empty bin carries no edge evidence */
    uint64_t thr = nonzero > TM_BICE_SET_BITS
                 ? select_top(order, TM_BICE_BITS, TM_BICE_SET_BITS) : 1;
    for (int b = 0; b < TM_BICE_BITS; b++)
        if (c[b] > 0.0f && bin_key(c[b], b) >= thr)
            out->w[b >> 6] |= (uint64_t)1 << (b & 63);
}

int tm_bice_describe_patch(const tm_edgemap_t *em, int x0, int y0,
                           int blank_permille, tm_bice_t *out,
                           tm_bice_work_t *work)
{
    if (!work->ready) tm_bice_work_init(work);
    memset(out, 0, sizeof *out);
    if (x0 < 0 || y0 < 0 || x0 + TM_BICE_PATCH > TM_EDGE_SIZE ||
        y0 + TM_BICE_PATCH > TM_EDGE_SIZE)
        return 0;
    float *fine = work->fine;
    memset(fine, 0, sizeof work->fine);

    /* continuous fine coordinate of a signed offset u ∈ [−30, 30]:
     * (u + 30) · FA / 60 − 0.5, bins centred on integers */
    const float half = 0.5f * TM_BICE_PATCH;
    const float sa = (float)FA / TM_BICE_PATCH, sl = (float)FL / TM_BICE_PATCH;
    int count = 0;
    for (int y = 0; y < TM_BICE_PATCH; y++) {
        const uint8_t *mrow = em->mag + (y0 + y) * TM_EDGE_SIZE + x0;
        const uint8_t *orow = em->ori + (y0 + y) * TM_EDGE_SIZE + x0;
        float dy = (float)y + 0.5f - half;
        for (int x = 0; x < TM_BICE_PATCH; x++) {
            if (!mrow[x]) continue;
            count++;
            const tm_bice_ori_t *o = &work->ori[orow[x]];
            float dx = (float)x + 0.5f - half;
            float fa = (dx * o->c + dy * o->s + half) * sa - 0.5f;
            float fl = (dy * o->c - dx * o->s + half) * sl - 0.5f;
            /* corners of the patch fall outside ±30 in the edge frame: the
             * descriptor covers the disc-like region only */
            if (fa <= -1.0f || fa >= (float)FA || fl <= -1.0f || fl >= (float)FL)
                continue;
            int ia = (int)(fa + 1.0f) - 1, il = (int)(fl + 1.0f) - 1;
            float wa1 = fa - (float)ia, wl1 = fl - (float)il;
            float wa0 = 1.0f - wa1, wl0 = 1.0f - wl1;
            float m = (float)mrow[x];
            float m0 = m * o->w0, m1 = m * o->w1;
            /* the same products, added to each bin in the same order as an
             * unpadded, range-tested loop would: results are bit-identical */
            int off = il * PA + ia;
            float *f0 = fine + o->base0 + o->sign0 * off;
            float *f1 = fine + o->base1 + o->sign1 * off;
            const int s0 = o->sign0, s1 = o->sign1;
            f0[0] += m0 * wa0 * wl0;
            f1[0] += m1 * wa0 * wl0;
            f0[s0] += m0 * wa1 * wl0;
            f1[s1] += m1 * wa1 * wl0;
            f0[s0 * PA] += m0 * wa0 * wl1;
            f1[s1 * PA] += m1 * wa0 * wl1;
            f0[s0 * (PA + 1)] += m0 * wa1 * wl1;
            f1[s1 * (PA + 1)] += m1 * wa1 * wl1;
        }
    }
    if (count * 1000 < blank_permille * TM_BICE_PATCH * TM_BICE_PATCH)
        return 0;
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
