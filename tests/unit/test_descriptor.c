/* test_descriptor.c — edge map, BICE descriptor and min-hash (design §4.1,
 * §9: "BICE on a synthetic patch, min-hash properties").
 *
 * Synthetic patches have hand-computable answers: a straight step edge
 * through a patch centre lands in the orientation bin of its normal and in
 * the middle across-bins; rotating it moves the bits to another orientation
 * bin; shifting it moves them across.  Min-hash is checked statistically
 * against the Jaccard similarity it estimates. */
#include "tm_test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "shadow/bice.h"
#include "shadow/edgemap.h"
#include "shadow/minhash.h"

static uint8_t g_img[TM_EDGE_PIXELS];
static tm_edgemap_t g_em, g_em2;
static tm_edgemap_work_t g_ework;
static tm_bice_work_t g_bwork;
static tm_minhash_t g_mh;

static void image_fill(uint8_t v) { memset(g_img, v, sizeof g_img); }

/* Half-plane step, black where (x − cx)·nx + (y − cy)·ny < 0, anti-aliased
 * over one pixel like a real edge image (a hard staircase at a shallow
 * angle would add stair-step orientations of its own). */
static void image_step(float cx, float cy, float nx, float ny)
{
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++) {
            float d = ((float)x + 0.5f - cx) * nx + ((float)y + 0.5f - cy) * ny;
            float v = 127.5f + 255.0f * d;
            g_img[y * TM_EDGE_SIZE + x] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
        }
}

/* Dark line segment of width w on the current image. */
static void image_line(float x0, float y0, float x1, float y1, float w)
{
    float dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++) {
            float px = (float)x + 0.5f - x0, py = (float)y + 0.5f - y0;
            float t = len2 > 0 ? (px * dx + py * dy) / len2 : 0.0f;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            float ex = px - t * dx, ey = py - t * dy;
            if (ex * ex + ey * ey <= 0.25f * w * w) g_img[y * TM_EDGE_SIZE + x] = 0;
        }
}

static int setup(void **state)
{
    tm_edgemap_work_init(&g_ework);
    tm_bice_work_init(&g_bwork);
    tm_minhash_init(&g_mh, TM_MINHASH_SEED);
    return 0;
}

/* Bits of d per coarse orientation bin. */
static void bits_per_orient(const tm_bice_t *d, int counts[TM_BICE_ORIENT])
{
    for (int o = 0; o < TM_BICE_ORIENT; o++) counts[o] = 0;
    for (int b = 0; b < TM_BICE_BITS; b++)
        if (tm_bice_test_bit(d, b)) counts[b / (TM_BICE_ACROSS * TM_BICE_ALONG)]++;
}

static double mean_across(const tm_bice_t *d)
{
    double s = 0; int n = 0;
    for (int b = 0; b < TM_BICE_BITS; b++)
        if (tm_bice_test_bit(d, b)) { s += b % TM_BICE_ACROSS; n++; }
    return n ? s / n : -1;
}

static void test_edgemap_step(void **state)
{
    image_step(150.0f, 0.0f, 1.0f, 0.0f);                 /* vertical edge */
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    for (int y = 0; y < TM_EDGE_SIZE; y++)
        for (int x = 0; x < TM_EDGE_SIZE; x++) {
            int i = y * TM_EDGE_SIZE + x;
            if (x < 147 || x > 152) assert_int_equal(g_em.mag[i], 0);
            if (x == 149 || x == 150) {
                assert_true(g_em.mag[i] > 0);
                /* gradient along +x: normal orientation 0 (level 0) */
                assert_int_equal(g_em.ori[i], 0);
            }
        }
    /* a horizontal edge: normal at 90°, level 32 of 64 */
    image_step(0.0f, 100.0f, 0.0f, 1.0f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(g_em.ori[99 * TM_EDGE_SIZE + 10], TM_EDGE_ORI_LEVELS / 2);
    /* a 45° edge, normal (1, 1)/√2: level 16 */
    image_step(150.0f, 150.0f, 0.7071f, 0.7071f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    int i = 150 * TM_EDGE_SIZE + 149;
    assert_true(g_em.mag[i] > 0);
    assert_true(abs((int)g_em.ori[i] - TM_EDGE_ORI_LEVELS / 4) <= 1);
}

/* A rectangle update equals the same pixels of a full computation. */
static void test_edgemap_rect_matches_full(void **state)
{
    image_fill(255);
    image_line(20, 30, 280, 250, 3);
    image_line(40, 260, 200, 10, 2);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    memset(&g_em2, 0xAA, sizeof g_em2);
    tm_edgemap_rect_t r = { 0, 0, 137, 300 }, r2 = { 137, 0, 300, 151 },
                      r3 = { 137, 151, 300, 300 };
    tm_edgemap_compute_rect(&g_em2, g_img, &g_ework, r);
    tm_edgemap_compute_rect(&g_em2, g_img, &g_ework, r2);
    tm_edgemap_compute_rect(&g_em2, g_img, &g_ework, r3);
    assert_memory_equal(g_em.mag, g_em2.mag, sizeof g_em.mag);
    assert_memory_equal(g_em.ori, g_em2.ori, sizeof g_em.ori);
    tm_edgemap_rect_t all = { -5, -5, 400, 400 };
    assert_true(tm_edgemap_count_rect(&g_em, all) > 1000);
}

/* Vertical step edge through the centre of the patch at (120, 120): the
 * edge pixels are x = 149, 150, i.e. across offsets ±0.5 px, which fall in
 * fine across bins 17..18 → coarse across bins 8 and 9; the normal is at 0°,
 * coarse orientation bin 0 (bins 1 and 3 get only the blur's spill, weight
 * 1 against 3); along the edge every along bin is covered. */
static void test_bice_straight_edge(void **state)
{
    tm_bice_t d;
    image_step(150.0f, 0.0f, 1.0f, 0.0f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_DB_PERMILLE,
                                            &d, &g_bwork), 1);
    for (int l = 0; l < TM_BICE_ALONG; l++) {
        assert_true(tm_bice_test_bit(&d, tm_bice_bit_index(8, l, 0)));
        assert_true(tm_bice_test_bit(&d, tm_bice_bit_index(9, l, 0)));
    }
    int n = tm_bice_count_bits(&d);
    assert_true(n > 0 && n <= TM_BICE_SET_BITS);
    int oc[TM_BICE_ORIENT];
    bits_per_orient(&d, oc);
    assert_int_equal(oc[2], 0);                 /* the perpendicular bin */
    assert_true(oc[0] >= oc[1] && oc[0] >= oc[3]);
    for (int b = 0; b < TM_BICE_BITS; b++)      /* nothing far from centre */
        if (tm_bice_test_bit(&d, b)) {
            int a = b % TM_BICE_ACROSS;
            assert_true(a >= 6 && a <= 11);
        }
    double centre = mean_across(&d);
    assert_true(fabs(centre - 8.5) < 0.3);

    /* rotated by 90° (horizontal edge): the bits move to orientation 2 */
    tm_bice_t h;
    image_step(0.0f, 150.0f, 0.0f, 1.0f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_DB_PERMILLE,
                                            &h, &g_bwork), 1);
    bits_per_orient(&h, oc);
    assert_int_equal(oc[0], 0);
    assert_true(oc[2] >= oc[1] && oc[2] >= oc[3]);
    for (int l = 0; l < TM_BICE_ALONG; l++)
        assert_true(tm_bice_test_bit(&h, tm_bice_bit_index(8, l, 2)));
    /* in its own edge frame a rotated edge looks the same: the bits are
     * those of the vertical edge moved from orientation 0 to 2 (and 1↔3) */
    for (int b = 0; b < TM_BICE_BITS; b++) {
        int a = b % TM_BICE_ACROSS, l = (b / TM_BICE_ACROSS) % TM_BICE_ALONG;
        int o = b / (TM_BICE_ACROSS * TM_BICE_ALONG);
        int bh = tm_bice_bit_index(a, l, (o + 2) % TM_BICE_ORIENT);
        assert_int_equal(tm_bice_test_bit(&d, b), tm_bice_test_bit(&h, bh));
    }

    /* rotated by 45°: orientation 1 */
    image_step(150.0f, 150.0f, 0.7071f, 0.7071f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_DB_PERMILLE,
                                            &h, &g_bwork), 1);
    bits_per_orient(&h, oc);
    assert_true(oc[1] > oc[0] && oc[1] > oc[2] && oc[1] > oc[3]);
    assert_int_equal(oc[3], 0);

    /* shifted 10 px to the right of centre: across = +10 px; 18 coarse
     * bins over 60 px are 3.33 px wide, so the bits move 3 bins across */
    image_step(160.0f, 0.0f, 1.0f, 0.0f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_DB_PERMILLE,
                                            &h, &g_bwork), 1);
    assert_true(fabs(mean_across(&h) - (centre + 3.0)) < 0.3);
}

/* Across the orientation wrap (normal at +3° and at 177° ≡ −3°) an edge
 * gets nearly the same descriptor: the wrapped contribution is mirrored. */
static void test_bice_orientation_wrap(void **state)
{
    tm_bice_t a, b;
    float t = 3.0f * 3.14159265f / 180.0f;
    image_step(150.0f, 150.0f, cosf(t), sinf(t));
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, 30, &a, &g_bwork), 1);
    image_step(150.0f, 150.0f, cosf(-t), sinf(-t));
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, 30, &b, &g_bwork), 1);
    int inter = 0, uni = 0;
    for (int i = 0; i < TM_BICE_BITS; i++) {
        inter += tm_bice_test_bit(&a, i) & tm_bice_test_bit(&b, i);
        uni += tm_bice_test_bit(&a, i) | tm_bice_test_bit(&b, i);
    }
    assert_true(inter * 10 >= uni * 7);          /* Jaccard ≥ 0.7 */
}

/* A busy patch (many strokes) has more than 86 non-empty bins: exactly
 * 20 % (86 of 432) bits are set. */
static void test_bice_top_20_percent(void **state)
{
    srand(7);
    for (int trial = 0; trial < 10; trial++) {
        image_fill(255);
        for (int i = 0; i < 12; i++)
            image_line(100 + rand() % 100, 100 + rand() % 100,
                       100 + rand() % 100, 100 + rand() % 100, 1 + rand() % 3);
        tm_edgemap_compute(&g_em, g_img, &g_ework);
        tm_bice_t d;
        assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, 10, &d, &g_bwork), 1);
        assert_int_equal(tm_bice_count_bits(&d), TM_BICE_SET_BITS);
        assert_int_equal(TM_BICE_SET_BITS, 86);
    }
}

static void test_bice_blank(void **state)
{
    tm_bice_t d;
    image_fill(255);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 0, 0, TM_BICE_BLANK_QUERY_PERMILLE,
                                            &d, &g_bwork), 0);
    assert_int_equal(tm_bice_count_bits(&d), 0);
    /* a short dash: a few dozen edge pixels, ~1-3 % of the patch's 3600 */
    image_line(140, 150, 152, 150, 2);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    tm_edgemap_rect_t r = { 120, 120, 180, 180 };
    int n = tm_edgemap_count_rect(&g_em, r);
    assert_true(n >= 36 && n < 108);             /* between 1 % and 3 % */
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_DB_PERMILLE,
                                            &d, &g_bwork), 0);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_QUERY_PERMILLE,
                                            &d, &g_bwork), 1);
    assert_true(tm_bice_count_bits(&d) > 0);
    /* patches outside the image are refused, not read */
    assert_int_equal(tm_bice_describe_patch(&g_em, 250, 0, 0, &d, &g_bwork), 0);
    assert_int_equal(tm_bice_describe_patch(&g_em, -1, 0, 0, &d, &g_bwork), 0);
}

/* Index in tm_bice_hist_t.c of coarse bin b (bice.h: a guard word, then
 * orientation-major with one bin of padding across and along). */
static int hist_index(int b)
{
    int a = b % TM_BICE_ACROSS, l = (b / TM_BICE_ACROSS) % TM_BICE_ALONG;
    int o = b / (TM_BICE_ACROSS * TM_BICE_ALONG);
    return 1 + (o * TM_BICE_HIST_ALONG + l + 1) * TM_BICE_HIST_ACROSS + a + 1;
}

/* The top-20 % selection against a plain reference: a bin is set when it
 * is non-zero and fewer than 86 bins beat it (larger, or equal and at a
 * lower index) — on histograms with few distinct values (ties), wide
 * ranges, crowded and sparse ones. */
static void test_bice_selection_matches_reference(void **state)
{
    static tm_bice_hist_t hist;
    uint32_t seed = 12345;
    for (int trial = 0; trial < 400; trial++) {
        memset(&hist, 0, sizeof hist);
        for (int i = 0; i < TM_BICE_HIST_BINS + 2; i++)   /* padding is ignored */
            hist.c[i] = 0xdeadbeefu;
        uint32_t vals[TM_BICE_BITS];
        int kind = trial % 5;
        for (int b = 0; b < TM_BICE_BITS; b++) {
            seed = seed * 1103515245u + 12345u;
            uint32_t r = seed >> 8;
            uint32_t v = kind == 0 ? r % 4                          /* ties    */
                       : kind == 1 ? (r % 3 ? 0 : r % 1000)         /* sparse  */
                       : kind == 2 ? 1000000u + r % 50              /* crowded */
                       : kind == 3 ? (r & 0xffff) << (r % 14)       /* wide    */
                       : r % 200000;
            vals[b] = v;
            hist.c[hist_index(b)] = v;
        }
        tm_bice_t d;
        assert_int_equal(tm_bice_hist_describe(&hist, 3600, 0, &d, &g_bwork), 1);
        for (int b = 0; b < TM_BICE_BITS; b++) {
            int beat = 0;
            for (int j = 0; j < TM_BICE_BITS; j++)
                beat += vals[j] > vals[b] || (vals[j] == vals[b] && j < b);
            int want = vals[b] != 0 && beat < TM_BICE_SET_BITS;
            if (tm_bice_test_bit(&d, b) != want)
                fail_msg("trial %d (kind %d): bin %d value %u beaten by %d, bit %d",
                         trial, kind, b, vals[b], beat, tm_bice_test_bit(&d, b));
        }
    }
}

/* A histogram is a sum over pixels: adding pixels one at a time and taking
 * some out again gives exactly the histogram of the pixels left, and the
 * same descriptor as tm_bice_describe_patch of that edge map. */
static void test_bice_pixels_fold_exactly(void **state)
{
    image_fill(255);
    image_line(130, 125, 175, 170, 2);
    image_line(125, 170, 170, 128, 3);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    static tm_bice_hist_t h1, h2;
    memset(&h1, 0, sizeof h1);
    memset(&h2, 0, sizeof h2);
    uint32_t seed = 99;
    int n = 0, kept = 0;
    for (int y = 0; y < TM_BICE_PATCH; y++)
        for (int x = 0; x < TM_BICE_PATCH; x++) {
            int i = (120 + y) * TM_EDGE_SIZE + 120 + x;
            unsigned m = g_em.mag[i], q = g_em.ori[i];
            if (!m) continue;
            n++;
            tm_bice_hist_pixel(&g_bwork, &h1, x, y, m, q, +1);
            /* h2 also gets a decoy of every other pixel, taken out again */
            seed = seed * 1103515245u + 12345u;
            unsigned decoy = 1 + (seed >> 16) % 255, dq = (seed >> 8) % TM_EDGE_ORI_LEVELS;
            tm_bice_hist_pixel(&g_bwork, &h2, x, y, decoy, dq, +1);
            tm_bice_hist_pixel(&g_bwork, &h2, x, y, m, q, +1);
            tm_bice_hist_pixel(&g_bwork, &h2, x, y, decoy, dq, -1);
            kept++;
        }
    assert_true(n > 100);
    assert_memory_equal(h1.c, h2.c, sizeof h1.c);
    tm_bice_t a, b;
    int count = tm_bice_count_patch(&g_em, 120, 120);
    assert_int_equal(count, kept);
    assert_int_equal(tm_bice_hist_describe(&h1, count, TM_BICE_BLANK_DB_PERMILLE, &a, &g_bwork), 1);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_DB_PERMILLE, &b, &g_bwork), 1);
    assert_memory_equal(&a, &b, sizeof a);
}

/* Straight into the coarse histogram equals the documented pipeline done
 * the slow way in floating point: fine 36 × 12 × 8 histogram (bilinear in
 * position, orientation split between two fine bins, mirrored across the
 * wrap), [1 2 1] blur across and along, 2 × 2 × 2 block sum.  The fixed
 * point rounds the bilinear weights to 16ths, so the two agree to a small
 * relative error per bin, and their top-20 % bits nearly always. */
static void test_bice_matches_float_pipeline(void **state)
{
    enum { FA = TM_BICE_FINE_ACROSS, FL = TM_BICE_FINE_ALONG, FO = TM_BICE_FINE_ORIENT };
    const double pi = 3.14159265358979323846;
    srand(3);
    double worst = 0, jac_sum = 0;
    for (int trial = 0; trial < 12; trial++) {
        image_fill(255);
        for (int i = 0; i < 6; i++)
            image_line(110 + rand() % 80, 110 + rand() % 80, 110 + rand() % 80,
                       110 + rand() % 80, 1 + rand() % 3);
        tm_edgemap_compute(&g_em, g_img, &g_ework);
        static double fine[FO][FL][FA];
        memset(fine, 0, sizeof fine);
        for (int y = 0; y < TM_BICE_PATCH; y++)
            for (int x = 0; x < TM_BICE_PATCH; x++) {
                int i = (120 + y) * TM_EDGE_SIZE + 120 + x;
                double m = g_em.mag[i];
                if (!m) continue;
                double th = g_em.ori[i] * pi / TM_EDGE_ORI_LEVELS;
                double dx = x + 0.5 - 30, dy = y + 0.5 - 30;
                double u = dx * cos(th) + dy * sin(th), v = -dx * sin(th) + dy * cos(th);
                double fa = (u + 30) * FA / 60.0 - 0.5, fl = (v + 30) * FL / 60.0 - 0.5;
                if (fa <= -1 || fa >= FA || fl <= -1 || fl >= FL) continue;  /* the disc */
                double fo = th / pi * FO + 0.5;              /* bins centred on (j − ½)π/FO */
                int a0 = (int)floor(fa), l0 = (int)floor(fl), o0 = (int)floor(fo);
                double wa = fa - a0, wl = fl - l0, wo = fo - o0;
                for (int k = 0; k < 8; k++) {
                    int a = a0 + (k & 1), l = l0 + ((k >> 1) & 1), o = o0 + (k >> 2);
                    double w = m * ((k & 1) ? wa : 1 - wa) * (((k >> 1) & 1) ? wl : 1 - wl) *
                               ((k >> 2) ? wo : 1 - wo);
                    if (o >= FO) { o -= FO; a = FA - 1 - a; l = FL - 1 - l; }  /* the wrap */
                    if (a < 0 || a >= FA || l < 0 || l >= FL) continue;
                    fine[o][l][a] += w;
                }
            }
        /* blur [1 2 1] across and along (zero outside), block sum 2×2×2 */
        static double bl[FO][FL][FA], coarse[TM_BICE_BITS];
        for (int o = 0; o < FO; o++)
            for (int l = 0; l < FL; l++)
                for (int a = 0; a < FA; a++) {
                    double s = 0;
                    for (int j = -1; j <= 1; j++)
                        for (int i = -1; i <= 1; i++) {
                            int ll = l + j, aa = a + i;
                            if (ll < 0 || ll >= FL || aa < 0 || aa >= FA) continue;
                            s += (2 - abs(i)) * (2 - abs(j)) * fine[o][ll][aa];
                        }
                    bl[o][l][a] = s;
                }
        memset(coarse, 0, sizeof coarse);
        for (int o = 0; o < FO; o++)
            for (int l = 0; l < FL; l++)
                for (int a = 0; a < FA; a++)
                    coarse[tm_bice_bit_index(a / 2, l / 2, o / 2)] += bl[o][l][a];
        /* the fixed-point histogram of the same pixels */
        static tm_bice_hist_t hist;
        memset(&hist, 0, sizeof hist);
        for (int y = 0; y < TM_BICE_PATCH; y++)
            for (int x = 0; x < TM_BICE_PATCH; x++) {
                int i = (120 + y) * TM_EDGE_SIZE + 120 + x;
                if (g_em.mag[i]) tm_bice_hist_pixel(&g_bwork, &hist, x, y, g_em.mag[i], g_em.ori[i], 1);
            }
        double fmax = 0, scale = 0, den = 0;
        for (int b = 0; b < TM_BICE_BITS; b++) {
            if (coarse[b] > fmax) fmax = coarse[b];
            scale += (double)hist.c[hist_index(b)] * coarse[b];
            den += coarse[b] * coarse[b];
        }
        assert_true(fmax > 0);
        scale /= den;                      /* fixed-point units per float unit */
        for (int b = 0; b < TM_BICE_BITS; b++) {
            double e = fabs(hist.c[hist_index(b)] / scale - coarse[b]) / fmax;
            if (e > worst) worst = e;
        }
        /* the bits: the float histogram's top 20 % by the same rule */
        tm_bice_t d;
        tm_bice_hist_describe(&hist, 3600, 0, &d, &g_bwork);
        int inter = 0, uni = 0;
        for (int b = 0; b < TM_BICE_BITS; b++) {
            int beat = 0;
            for (int j = 0; j < TM_BICE_BITS; j++)
                beat += coarse[j] > coarse[b] || (coarse[j] == coarse[b] && j < b);
            int want = coarse[b] > 0 && beat < TM_BICE_SET_BITS, got = tm_bice_test_bit(&d, b);
            inter += want & got;
            uni += want | got;
        }
        jac_sum += uni ? (double)inter / uni : 1.0;
    }
    print_message("fixed point vs float pipeline: worst bin error %.4f of the maximum, "
                  "mean bit Jaccard %.3f\n", worst, jac_sum / 12);
    assert_true(worst < 0.02);
    assert_true(jac_sum / 12 > 0.9);
}

/* ---- min-hash ------------------------------------------------------------ */

static void desc_set(tm_bice_t *d, int b) { d->w[b >> 6] |= (uint64_t)1 << (b & 63); }

static void test_minhash_tables_are_permutations(void **state)
{
    for (int j = 0; j < TM_MINHASH_PERMS; j++) {
        static uint8_t seen[TM_BICE_BITS];
        memset(seen, 0, sizeof seen);
        for (int b = 0; b < TM_BICE_BITS; b++) {
            int r = g_mh.rank[b][j];
            assert_true(r >= 0 && r < TM_BICE_BITS);
            assert_int_equal(seen[r], 0);
            seen[r] = 1;
        }
    }
    /* reproducible: the same seed gives the same tables */
    static tm_minhash_t other;
    tm_minhash_init(&other, TM_MINHASH_SEED);
    assert_memory_equal(other.rank, g_mh.rank, sizeof other.rank);
    tm_minhash_init(&other, TM_MINHASH_SEED + 1);
    assert_true(memcmp(other.rank, g_mh.rank, sizeof other.rank) != 0);
}

static void random_desc(tm_bice_t *d, int nbits)
{
    memset(d, 0, sizeof *d);
    int n = 0;
    while (n < nbits) {
        int b = rand() % TM_BICE_BITS;
        if (!tm_bice_test_bit(d, b)) { desc_set(d, b); n++; }
    }
}

static void test_minhash_identical_and_scan(void **state)
{
    srand(11);
    for (int t = 0; t < 100; t++) {
        tm_bice_t a, b;
        random_desc(&a, 1 + rand() % 120);
        b = a;
        uint32_t sa[TM_MINHASH_N], sb[TM_MINHASH_N];
        tm_minhash_sketch(&g_mh, &a, sa);
        tm_minhash_sketch(&g_mh, &b, sb);
        assert_memory_equal(sa, sb, sizeof sa);
        /* the rank-table min equals a plain scan of each permutation */
        uint16_t v[TM_MINHASH_PERMS];
        tm_minhash_values(&g_mh, &a, v);
        for (int j = 0; j < TM_MINHASH_PERMS; j++) {
            int best = TM_BICE_BITS;
            for (int bit = 0; bit < TM_BICE_BITS; bit++)
                if (tm_bice_test_bit(&a, bit) && g_mh.rank[bit][j] < best)
                    best = g_mh.rank[bit][j];
            assert_int_equal(v[j], best);
        }
        for (int i = 0; i < TM_MINHASH_N; i++) {
            assert_true(sa[i] < (1u << 27));
            assert_int_equal(sa[i] >> 18, v[3 * i]);
            assert_int_equal((sa[i] >> 9) & 511, v[3 * i + 1]);
            assert_int_equal(sa[i] & 511, v[3 * i + 2]);
        }
    }
}

/* The authors' bug: an empty descriptor hashed like one whose first bit is
 * bit 0.  Here it never collides with any non-empty descriptor. */
static void test_minhash_empty_never_collides(void **state)
{
    tm_bice_t e;
    memset(&e, 0, sizeof e);
    uint32_t se[TM_MINHASH_N];
    tm_minhash_sketch(&g_mh, &e, se);
    for (int i = 0; i < TM_MINHASH_N; i++) assert_int_equal(se[i], TM_MINHASH_EMPTY);
    for (int b = 0; b < TM_BICE_BITS; b++) {    /* every one-bit descriptor */
        tm_bice_t d;
        memset(&d, 0, sizeof d);
        desc_set(&d, b);
        uint32_t sd[TM_MINHASH_N];
        tm_minhash_sketch(&g_mh, &d, sd);
        for (int i = 0; i < TM_MINHASH_N; i++) {
            assert_int_not_equal(sd[i], se[i]);
            assert_true(sd[i] < (1u << 27));
        }
    }
    /* the bit ranked first in permutation 0..2 gives sketch 0 — still not
     * the empty value */
    tm_bice_t z;
    memset(&z, 0, sizeof z);
    for (int b = 0; b < TM_BICE_BITS; b++)
        for (int j = 0; j < 3; j++)
            if (g_mh.rank[b][j] == 0) desc_set(&z, b);
    uint32_t sz[TM_MINHASH_N];
    tm_minhash_sketch(&g_mh, &z, sz);
    assert_int_equal(sz[0], 0);
    assert_int_not_equal(sz[0], se[0]);
}

/* P(min-hash values agree) = Jaccard J; P(a k = 3 sketch agrees) = J³.
 * Measured over 300 seeds × 20 sketches per similarity level. */
static void test_minhash_tracks_jaccard(void **state)
{
    static tm_minhash_t mh;
    const int shared_levels[3] = { 30, 60, 80 };
    srand(5);
    for (int lv = 0; lv < 3; lv++) {
        int s = shared_levels[lv];
        long agree_v = 0, agree_s = 0, nv = 0, ns = 0;
        for (int seed = 0; seed < 300; seed++) {
            tm_minhash_init(&mh, UINT64_C(1000) + (uint64_t)seed);
            /* a: 86 random bits; b: s of them plus 86 − s others */
            tm_bice_t a, b;
            random_desc(&a, TM_BICE_SET_BITS);
            memset(&b, 0, sizeof b);
            int got = 0;
            for (int bit = 0; bit < TM_BICE_BITS && got < s; bit++)
                if (tm_bice_test_bit(&a, bit)) { desc_set(&b, bit); got++; }
            while (got < TM_BICE_SET_BITS) {
                int bit = rand() % TM_BICE_BITS;
                if (!tm_bice_test_bit(&a, bit) && !tm_bice_test_bit(&b, bit)) {
                    desc_set(&b, bit); got++;
                }
            }
            uint16_t va[TM_MINHASH_PERMS], vb[TM_MINHASH_PERMS];
            tm_minhash_values(&mh, &a, va);
            tm_minhash_values(&mh, &b, vb);
            uint32_t sa[TM_MINHASH_N], sb[TM_MINHASH_N];
            tm_minhash_sketch(&mh, &a, sa);
            tm_minhash_sketch(&mh, &b, sb);
            for (int j = 0; j < TM_MINHASH_PERMS; j++, nv++) agree_v += va[j] == vb[j];
            for (int i = 0; i < TM_MINHASH_N; i++, ns++) agree_s += sa[i] == sb[i];
        }
        double J = (double)s / (2.0 * TM_BICE_SET_BITS - s);
        double rv = (double)agree_v / nv, rs = (double)agree_s / ns;
        /* 4σ bounds of the binomial estimates */
        double tv = 4.0 * sqrt(J * (1 - J) / nv) + 0.005;
        double j3 = J * J * J;
        double ts = 4.0 * sqrt(j3 * (1 - j3) / ns) + 0.005;
        print_message("J=%.3f  value agreement %.3f  sketch agreement %.4f (J^3 %.4f)\n",
                      J, rv, rs, j3);
        assert_true(fabs(rv - J) < tv);
        assert_true(fabs(rs - j3) < ts);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edgemap_step),
        cmocka_unit_test(test_edgemap_rect_matches_full),
        cmocka_unit_test(test_bice_straight_edge),
        cmocka_unit_test(test_bice_orientation_wrap),
        cmocka_unit_test(test_bice_top_20_percent),
        cmocka_unit_test(test_bice_blank),
        cmocka_unit_test(test_bice_selection_matches_reference),
        cmocka_unit_test(test_bice_pixels_fold_exactly),
        cmocka_unit_test(test_bice_matches_float_pipeline),
        cmocka_unit_test(test_minhash_tables_are_permutations),
        cmocka_unit_test(test_minhash_identical_and_scan),
        cmocka_unit_test(test_minhash_empty_never_collides),
        cmocka_unit_test(test_minhash_tracks_jaccard),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
