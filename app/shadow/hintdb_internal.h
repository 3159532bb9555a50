/* hintdb_internal.h — what the hint database's loader (hintdb.c), codec,
 * accessors and writer (io/hintdb_writer.c) share; not for other users.
 *
 * Depends on hintdb.h. */
#ifndef TM_HINTDB_INTERNAL_H
#define TM_HINTDB_INTERNAL_H

#include <math.h>
#include <string.h>

#include "hintdb.h"

#define SKETCH_VALUE_LIMIT (1u << (TM_MINHASH_K * TM_MINHASH_VALUE_BITS))  /* 2^27 */
#define SKETCH_KEY_BITS (TM_MINHASH_K * TM_MINHASH_VALUE_BITS)

/* What the user is told an error means ("is truncated"), tm_db_status_t's
 * second column (hintdb.c). */
const char *tm_db_status_text(tm_db_status_t e);

/* Records a failure as one sentence, "<file> <what>: <detail>." (the file
 * is db->name), and returns e (hintdb.c). */
tm_db_status_t tm_db_fail(tm_db_t *db, tm_db_status_t e, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static inline int host_is_little_endian(void)
{
    const uint16_t one = 1;
    uint8_t b;
    memcpy(&b, &one, 1);
    return b == 1;
}

/* Sections start on TM_DB_ALIGN bytes. */
static inline uint64_t align_up(uint64_t v) { return (v + TM_DB_ALIGN - 1) & ~(uint64_t)(TM_DB_ALIGN - 1); }

static inline int all_finite(const float *v, uint64_t n)
{
    for (uint64_t i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* Every value finite and within [lo, hi]; otherwise 0 and *bad the first
 * value outside. */
static inline int all_within(const float *v, uint64_t n, float lo, float hi, float *bad)
{
    for (uint64_t i = 0; i < n; i++)
        if (!(v[i] >= lo && v[i] <= hi)) { *bad = v[i]; return 0; }
    return 1;
}

#endif
