/* test_bice.c — the BICE descriptor (app/shadow/bice.c, design §4.1, §9:
 * "BICE on a synthetic patch").
 *
 * Synthetic patches have hand-computable answers: a straight step edge
 * through a patch centre lands in the orientation bin of its normal and in
 * the middle across-bins; rotating it moves the bits to another orientation
 * bin; shifting it moves them across.  The top-20 % selection is checked
 * against a plain reference, the fixed-point histogram against the
 * documented pipeline done in floating point. */
#include "tm_test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "draw_helpers.h"
#include "shadow/bice.h"
#include "shadow/edgemap.h"

static uint8_t g_img[TM_EDGE_PIXELS];
static tm_edgemap_t g_em;
static tm_edgemap_work_t g_ework;
static tm_bice_work_t g_bwork;

static void image_fill(uint8_t v) { memset(g_img, v, sizeof g_img); }

static int setup(void **state)
{
    tm_edgemap_work_init(&g_ework);
    tm_bice_work_init(&g_bwork);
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

/* Vertical step edge through the centre of the patch at (120, 120): the
 * edge pixels are x = 149, 150, i.e. across offsets ±0.5 px, which fall in
 * fine across bins 17..18 → coarse across bins 8 and 9; the normal is at 0°,
 * coarse orientation bin 0 (bins 1 and 3 get only the blur's spill, weight
 * 1 against 3); along the edge every along bin is covered. */
static void test_bice_straight_edge(void **state)
{
    tm_bice_t d;
    image_step(g_img, 150.0f, 0.0f, 1.0f, 0.0f);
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
    image_step(g_img, 0.0f, 150.0f, 0.0f, 1.0f);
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
    image_step(g_img, 150.0f, 150.0f, 0.7071f, 0.7071f);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, TM_BICE_BLANK_DB_PERMILLE,
                                            &h, &g_bwork), 1);
    bits_per_orient(&h, oc);
    assert_true(oc[1] > oc[0] && oc[1] > oc[2] && oc[1] > oc[3]);
    assert_int_equal(oc[3], 0);

    /* shifted 10 px to the right of centre: across = +10 px; 18 coarse
     * bins over 60 px are 3.33 px wide, so the bits move 3 bins across */
    image_step(g_img, 160.0f, 0.0f, 1.0f, 0.0f);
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
    image_step(g_img, 150.0f, 150.0f, cosf(t), sinf(t));
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    assert_int_equal(tm_bice_describe_patch(&g_em, 120, 120, 30, &a, &g_bwork), 1);
    image_step(g_img, 150.0f, 150.0f, cosf(-t), sinf(-t));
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
            image_line(g_img, 100 + rand() % 100, 100 + rand() % 100,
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
    image_line(g_img, 140, 150, 152, 150, 2);
    tm_edgemap_compute(&g_em, g_img, &g_ework);
    tm_box_t r = { 120, 120, 180, 180 };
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
    image_line(g_img, 130, 125, 175, 170, 2);
    image_line(g_img, 125, 170, 170, 128, 3);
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
            image_line(g_img, 110 + rand() % 80, 110 + rand() % 80, 110 + rand() % 80,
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bice_straight_edge),
        cmocka_unit_test(test_bice_orientation_wrap),
        cmocka_unit_test(test_bice_top_20_percent),
        cmocka_unit_test(test_bice_blank),
        cmocka_unit_test(test_bice_selection_matches_reference),
        cmocka_unit_test(test_bice_pixels_fold_exactly),
        cmocka_unit_test(test_bice_matches_float_pipeline),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
