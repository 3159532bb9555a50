/* minhash.c — see minhash.h.  Min-hash sketches (design §4.1). */
#include "minhash.h"

#include <string.h>

uint64_t tm_minhash_splitmix64(uint64_t *state)
{
    uint64_t z = (*state += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

/* Uniform integer in [0, n) without modulo bias: multiply-shift with
 * rejection (Lemire 2019). */
static uint32_t random_below(uint64_t *state, uint32_t n)
{
    for (;;) {
        uint32_t r = (uint32_t)(tm_minhash_splitmix64(state) >> 32);
        uint64_t m = (uint64_t)r * n;
        uint32_t low = (uint32_t)m;
        if (low >= n || low >= (uint32_t)(-n) % n) return (uint32_t)(m >> 32);
    }
}

void tm_minhash_init(tm_minhash_t *mh, uint64_t seed)
{
    uint64_t state = seed;
    uint16_t perm[TM_BICE_BITS];
    for (int j = 0; j < TM_MINHASH_LANES; j++) {
        if (j >= TM_MINHASH_PERMS) {
            for (int b = 0; b < TM_BICE_BITS; b++) mh->rank[b][j] = 0x7fff;
            continue;
        }
        /* perm[r] = the bit at rank r; Fisher–Yates from the top */
        for (int b = 0; b < TM_BICE_BITS; b++) perm[b] = (uint16_t)b;
        for (int i = TM_BICE_BITS - 1; i > 0; i--) {
            uint32_t r = random_below(&state, (uint32_t)i + 1);
            uint16_t t = perm[i]; perm[i] = perm[r]; perm[r] = t;
        }
        for (int r = 0; r < TM_BICE_BITS; r++) mh->rank[perm[r]][j] = (uint16_t)r;
    }
    mh->seed = seed;
}

#if defined(__GNUC__)
typedef uint16_t tm_u16x8_t __attribute__((vector_size(16)));
#define LANE_VECS (TM_MINHASH_LANES / 8)
#endif

void tm_minhash_values(const tm_minhash_t *mh, const tm_bice_t *d,
                       uint16_t values[TM_MINHASH_PERMS])
{
#if defined(__GNUC__)
    _Static_assert(LANE_VECS == 8, "eight vectors of eight lanes");
    /* eight accumulators held in vector registers (an array would live in
     * memory and be loaded and stored for every set bit) */
    tm_u16x8_t a0, a1, a2, a3, a4, a5, a6, a7;
    for (int l = 0; l < 8; l++) a0[l] = TM_BICE_BITS;
    a1 = a2 = a3 = a4 = a5 = a6 = a7 = a0;
    for (int w = 0; w < TM_BICE_WORDS; w++) {
        uint64_t bits = d->w[w];
        while (bits) {
            int b = w * 64 + __builtin_ctzll(bits);
            bits &= bits - 1;
            const uint16_t *row = mh->rank[b];
            tm_u16x8_t r, lt;
            /* lane-wise min; compilers turn this into umin/pminuw or a
             * compare and select */
#define LANE_MIN(acc, k) \
            memcpy(&r, row + 8 * (k), sizeof r); \
            lt = (tm_u16x8_t)(acc < r); \
            acc = (acc & lt) | (r & ~lt)
            LANE_MIN(a0, 0); LANE_MIN(a1, 1); LANE_MIN(a2, 2); LANE_MIN(a3, 3);
            LANE_MIN(a4, 4); LANE_MIN(a5, 5); LANE_MIN(a6, 6); LANE_MIN(a7, 7);
#undef LANE_MIN
        }
    }
    uint16_t all[TM_MINHASH_LANES];
    memcpy(all, &a0, 16); memcpy(all + 8, &a1, 16); memcpy(all + 16, &a2, 16);
    memcpy(all + 24, &a3, 16); memcpy(all + 32, &a4, 16); memcpy(all + 40, &a5, 16);
    memcpy(all + 48, &a6, 16); memcpy(all + 56, &a7, 16);
    memcpy(values, all, TM_MINHASH_PERMS * sizeof values[0]);
#else
    for (int j = 0; j < TM_MINHASH_PERMS; j++) values[j] = TM_BICE_BITS;
    for (int w = 0; w < TM_BICE_WORDS; w++) {
        uint64_t bits = d->w[w];
        while (bits) {
            int b = w * 64 + __builtin_ctzll(bits);
            bits &= bits - 1;
            for (int j = 0; j < TM_MINHASH_PERMS; j++)
                if (mh->rank[b][j] < values[j]) values[j] = mh->rank[b][j];
        }
    }
#endif
}

void tm_minhash_sketch(const tm_minhash_t *mh, const tm_bice_t *d,
                       uint32_t sketch[TM_MINHASH_N])
{
    uint16_t v[TM_MINHASH_PERMS];
    tm_minhash_values(mh, d, v);
    if (v[0] >= TM_BICE_BITS) {            /* no set bit at all */
        for (int i = 0; i < TM_MINHASH_N; i++) sketch[i] = TM_MINHASH_EMPTY;
        return;
    }
    for (int i = 0; i < TM_MINHASH_N; i++)
        sketch[i] = ((uint32_t)v[3 * i] << (2 * TM_MINHASH_VALUE_BITS)) |
                    ((uint32_t)v[3 * i + 1] << TM_MINHASH_VALUE_BITS) |
                    (uint32_t)v[3 * i + 2];
}
