/* minhash.h — min-hash sketches of BICE descriptors (design §4.1,
 * ShadowDraw §4 after Broder / Chum et al.).
 *
 * n = 20 sketches per descriptor, each the concatenation of k = 3 min-hash
 * values.  Min-hash value j of a descriptor is the smallest rank, under
 * random permutation j of the 432 bits, of any set bit.  (The rank of the
 * first set bit identifies that bit one-to-one, so it collides exactly when
 * "index of the first set bit under the permutation" does.)
 *
 * A sketch packs its three values, 9 bits each: v0 << 18 | v1 << 9 | v2
 * (values 0..431, so a sketch is < 2^27).  A descriptor with no set bit
 * gets TM_MINHASH_EMPTY for every sketch — a value no real sketch can take,
 * so an empty descriptor never collides with one whose first bit is bit 0
 * (the authors' bug).  Neither builder nor query ever stores or looks up
 * TM_MINHASH_EMPTY.
 *
 * Permutations: Fisher–Yates shuffles of 0..431 driven by splitmix64 from a
 * fixed seed (TM_MINHASH_SEED), permutation 0 first; the generator is
 * specified in db-builder/FORMAT.md so any reader can rebuild the tables,
 * and the database header records the seed.
 *
 * Speed: rank[b][j] is precomputed for every bit b, so a min-hash is a min
 * over the ~86 set bits, all 60 permutations at once (vectorised where the
 * compiler offers vector extensions), not a scan of the permutation.
 * No heap: the caller owns tm_minhash_t (≈ 56 KB).  Depends on bice.h. */
#ifndef TM_MINHASH_H
#define TM_MINHASH_H

#include <stdint.h>
#include "bice.h"

#define TM_MINHASH_N     20
#define TM_MINHASH_K     3
#define TM_MINHASH_PERMS (TM_MINHASH_N * TM_MINHASH_K)   /* 60 */
#define TM_MINHASH_LANES 64                              /* 60 padded */
#define TM_MINHASH_VALUE_BITS 9
#define TM_MINHASH_EMPTY 0xFFFFFFFFu
#define TM_MINHASH_SEED  UINT64_C(0x5452414345484e54)   /* "TRACEHNT" */

typedef struct {
    /* rank of bit b in permutation j; lanes 60..63 hold 0x7fff (unused) */
    uint16_t rank[TM_BICE_BITS][TM_MINHASH_LANES];
    uint64_t seed;
} tm_minhash_t;

/* Builds the rank tables from `seed` (TM_MINHASH_SEED for the database). */
void tm_minhash_init(tm_minhash_t *mh, uint64_t seed);

/* The 60 raw min-hash values (432 = no set bit) into values[0..59]. */
void tm_minhash_values(const tm_minhash_t *mh, const tm_bice_t *d,
                       uint16_t values[TM_MINHASH_PERMS]);

/* The 20 sketches of a descriptor; sketch i packs values 3i, 3i+1, 3i+2.
 * An empty descriptor yields TM_MINHASH_EMPTY twenty times. */
void tm_minhash_sketch(const tm_minhash_t *mh, const tm_bice_t *d,
                       uint32_t sketch[TM_MINHASH_N]);

/* splitmix64 step, exposed so tests and FORMAT.md readers share it. */
uint64_t tm_minhash_splitmix64(uint64_t *state);

#endif
