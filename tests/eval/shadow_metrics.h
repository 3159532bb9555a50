/* shadow_metrics.h — how well a static-hint shadow fits the drawing it was
 * made for: coverage, clutter and chamfer, computed exactly as the
 * reference script ../shared/tools/shadow-metrics/shadow-metrics defines
 * them (its numbers and these agree to rounding; tests/eval/README-static.md
 * shows the check).
 *
 *   ink       query pixels with darkness (255 − grey) ≥ 96
 *   D         shadow darkness above its own median (its background level)
 *   dark      D ≥ 25 % of D's 99.5th percentile
 *   coverage  share of ink pixels within 6 px of a dark pixel       (↑)
 *   clutter   share of D's total lying farther than 15 px from ink  (↓)
 *   chamfer   mean of (ink → nearest of the shadow's darkest 10 %) and
 *             (those pixels → nearest ink), in px                  (↓)
 *
 * Distances are exact Euclidean (Felzenszwalb–Huttenlocher squared
 * distance transform; OpenCV's DIST_MASK_PRECISE gives the same values);
 * percentiles interpolate linearly between order statistics, as numpy's
 * default does.  Images are 8-bit grey, dark on light, of one size (at
 * most SM_MAX_PIXELS).  Header-only, for the evaluation programs; not
 * reentrant (static scratch).  Depends on libm only. */
#ifndef TM_SHADOW_METRICS_H
#define TM_SHADOW_METRICS_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#define SM_INK_T      96
#define SM_MAX_SIDE   300
#define SM_MAX_PIXELS (SM_MAX_SIDE * SM_MAX_SIDE)
#define SM_FAR        1e9f

typedef struct {
    double coverage, clutter, chamfer;   /* NaN where undefined (as the script) */
} sm_result_t;

/* 1D squared distance transform of f (n values) into d (Felzenszwalb &
 * Huttenlocher 2012): d[q] = min over p of (q − p)² + f[p]; v, z scratch
 * of n and n + 1.  Doubles: the "no pixel" value SM_BIG plus q² must stay
 * exact. */
#define SM_BIG 1e10
static inline void sm_dt1(const double *f, double *d, int n, int *v, double *z)
{
    int k = 0;
    v[0] = 0;
    z[0] = -INFINITY;
    z[1] = INFINITY;
    for (int q = 1; q < n; q++) {
        double s = ((f[q] + (double)q * q) - (f[v[k]] + (double)v[k] * v[k])) / (2.0 * (q - v[k]));
        while (s <= z[k]) {
            k--;
            s = ((f[q] + (double)q * q) - (f[v[k]] + (double)v[k] * v[k])) / (2.0 * (q - v[k]));
        }
        k++;
        v[k] = q;
        z[k] = s;
        z[k + 1] = INFINITY;
    }
    k = 0;
    for (int q = 0; q < n; q++) {
        while (z[k + 1] < (double)q) k++;
        double dq = (double)(q - v[k]);
        d[q] = dq * dq + f[v[k]];
    }
}

/* Euclidean distance of every pixel to the nearest set pixel of mask
 * (w × h); SM_FAR everywhere when the mask is empty. */
static inline void sm_dist_to(const uint8_t *mask, int w, int h, float *out)
{
    static double f[SM_MAX_SIDE], d[SM_MAX_SIDE], z[SM_MAX_SIDE + 1];
    static int v[SM_MAX_SIDE];
    static double tmp[SM_MAX_PIXELS];
    int any = 0;
    for (int i = 0; i < w * h; i++) any |= mask[i];
    if (!any) {
        for (int i = 0; i < w * h; i++) out[i] = SM_FAR;
        return;
    }
    for (int x = 0; x < w; x++) {
        for (int y = 0; y < h; y++) f[y] = mask[y * w + x] ? 0.0 : SM_BIG;
        sm_dt1(f, d, h, v, z);
        for (int y = 0; y < h; y++) tmp[y * w + x] = d[y];
    }
    for (int y = 0; y < h; y++) {
        sm_dt1(tmp + y * w, d, w, v, z);
        for (int x = 0; x < w; x++) out[y * w + x] = (float)sqrt(d[x]);
    }
}

/* The k-th smallest (from 0) of values given as a histogram of the
 * levels 0..255. */
static inline double sm_hist_kth(const uint32_t hist[256], uint32_t k)
{
    uint32_t c = 0;
    for (int l = 0; l < 256; l++) {
        c += hist[l];
        if (c > k) return l;
    }
    return 255;
}

/* numpy.percentile (linear interpolation) of max(0, level − shift) over
 * the n values of hist: the map is monotone, so the order statistics are
 * the levels' own, mapped. */
static inline double sm_hist_percentile(const uint32_t hist[256], uint32_t n, double p, double shift)
{
    double pos = p / 100.0 * (double)(n - 1);
    uint32_t lo = (uint32_t)floor(pos);
    uint32_t hi = lo + 1 < n ? lo + 1 : lo;
    double a = sm_hist_kth(hist, lo) - shift, b = sm_hist_kth(hist, hi) - shift;
    if (a < 0) a = 0;
    if (b < 0) b = 0;
    return a + (b - a) * (pos - (double)lo);
}

/* The three metrics of a query and its shadow (both grey, 255 = paper).
 * Returns -1 when the query has no ink (the script refuses it). */
static inline int sm_metrics(const uint8_t *query, const uint8_t *shadow, int w, int h, sm_result_t *r)
{
    static uint8_t ink[SM_MAX_PIXELS], dark[SM_MAX_PIXELS], top[SM_MAX_PIXELS];
    static float dink[SM_MAX_PIXELS], ddark[SM_MAX_PIXELS], dtop[SM_MAX_PIXELS];
    const int n = w * h;
    if (w > SM_MAX_SIDE || h > SM_MAX_SIDE) return -1;
    uint32_t nink = 0, hist[256] = { 0 };
    for (int i = 0; i < n; i++) {
        ink[i] = 255 - query[i] >= SM_INK_T;
        nink += ink[i];
        hist[255 - shadow[i]]++;
    }
    if (!nink) return -1;
    r->coverage = r->clutter = r->chamfer = NAN;
    /* D = max(0, s − median(s)); its 99.5th percentile from D's histogram */
    double med = sm_hist_percentile(hist, (uint32_t)n, 50.0, 0.0);
    double ref = sm_hist_percentile(hist, (uint32_t)n, 99.5, med);
    if (ref <= 0) { r->coverage = 0.0; return 0; }
    for (int i = 0; i < n; i++) {
        double D = (double)(255 - shadow[i]) - med;
        dark[i] = D > 0 && D >= 0.25 * ref;
    }
    sm_dist_to(dark, w, h, ddark);
    sm_dist_to(ink, w, h, dink);
    uint32_t covered = 0;
    double dsum = 0, dfar = 0;
    for (int i = 0; i < n; i++) {
        if (ink[i]) covered += ddark[i] <= 6.0f;
        double D = (double)(255 - shadow[i]) - med;
        if (D > 0) {
            dsum += D;
            if (dink[i] > 15.0f) dfar += D;
        }
    }
    r->coverage = (double)covered / nink;
    r->clutter = dfar / dsum;
    /* the darkest 10 %: s ≥ its 90th percentile (and not paper), or
     * strictly above it when ties make that more than 10.5 % */
    double t = sm_hist_percentile(hist, (uint32_t)n, 90.0, 0.0);
    uint32_t ntop = 0;
    for (int i = 0; i < n; i++) {
        double s = 255 - shadow[i];
        top[i] = s >= t && s > 0;
        ntop += top[i];
    }
    if (ntop > 0.105 * n) {
        ntop = 0;
        for (int i = 0; i < n; i++) {
            top[i] = (double)(255 - shadow[i]) > t;
            ntop += top[i];
        }
    }
    if (!ntop) return 0;
    sm_dist_to(top, w, h, dtop);
    double a = 0, b = 0;
    for (int i = 0; i < n; i++) {
        if (ink[i]) a += dtop[i];
        if (top[i]) b += dink[i];
    }
    r->chamfer = 0.5 * (a / nink + b / ntop);
    return 0;
}

#endif
