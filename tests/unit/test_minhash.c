/* test_minhash.c — min-hash sketches of BICE descriptors
 * (app/shadow/minhash.c, design §4.1, §9: "min-hash properties"): the rank
 * tables are seeded permutations, a sketch equals a plain scan of each
 * permutation, the empty descriptor never collides with a non-empty one,
 * and the agreement of values and sketches tracks the Jaccard similarity
 * they estimate (J and J³, checked statistically). */
#include "tm_test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "shadow/bice.h"
#include "shadow/minhash.h"

static tm_minhash_t g_mh;

static int setup(void **state)
{
    tm_minhash_init(&g_mh, TM_MINHASH_SEED);
    return 0;
}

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
        cmocka_unit_test(test_minhash_tables_are_permutations),
        cmocka_unit_test(test_minhash_identical_and_scan),
        cmocka_unit_test(test_minhash_empty_never_collides),
        cmocka_unit_test(test_minhash_tracks_jaccard),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
