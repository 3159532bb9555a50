/* hintdb_codec.c — the hint database's encodings (hintdb.h): the run code
 * of the stored edge images with its dictionary of run patterns (FORMAT.md
 * §6), the LEB128 gaps of the posting lists (§5.8), and the database side
 * of the descriptor (the patches of an edge map and their sketches, as the
 * builder indexes them).  The checkers are what the loader runs on every
 * stream before it is used; the decoders trust checked streams.
 *
 * Depends on hintdb.h, bice, minhash. */
#include "hintdb_internal.h"

#include <string.h>

/* ---- the run code of edge images (FORMAT.md §6) ---------------------------- */

static inline unsigned level_of(uint8_t darkness) { return (darkness + 8u) / 17u; }

uint64_t tm_db_edge_pattern_key(const uint8_t *lv, unsigned n)
{
    uint64_t k = 0;
    for (unsigned i = 0; i < n; i++) k = k << 4 | lv[i];
    return (uint64_t)n << 32 | k << (4 * (TM_DB_EDGE_PATTERN - n));
}

/* Length of a stored pattern: its leading levels 1..15 (0 when malformed:
 * no level, a level after a 0). */
static unsigned pattern_len(const uint8_t *pat)
{
    unsigned n = 0;
    while (n < TM_DB_EDGE_PATTERN && pat[n] >= 1 && pat[n] <= 15) n++;
    if (n == 0) return 0;
    for (unsigned i = n; i < TM_DB_EDGE_PATTERN; i++)
        if (pat[i] != 0) return 0;
    return n;
}

int tm_db_edge_dict_check(const uint8_t *dict, uint32_t count)
{
    if (count > TM_DB_EDGE_DICT_MAX) return -1;
    tm_db_edge_dict_t d;
    return tm_db_edge_dict_init(&d, (const uint8_t (*)[TM_DB_EDGE_PATTERN])dict, count);
}

int tm_db_edge_dict_init(tm_db_edge_dict_t *d, const uint8_t (*pattern)[TM_DB_EDGE_PATTERN], uint32_t count)
{
    if (count > TM_DB_EDGE_DICT_MAX) return -1;
    d->count = count;
    for (uint32_t i = 0; i < count; i++) {
        unsigned n = pattern_len(pattern[i]);
        if (!n) return -1;
        memcpy(d->pattern[i], pattern[i], TM_DB_EDGE_PATTERN);
        /* insertion into the sorted keys (at most 255) */
        uint64_t k = tm_db_edge_pattern_key(pattern[i], n);
        uint32_t j = i;
        while (j > 0 && d->sorted_key[j - 1] > k) {
            d->sorted_key[j] = d->sorted_key[j - 1];
            d->sorted_token[j] = d->sorted_token[j - 1];
            j--;
        }
        if (j > 0 && d->sorted_key[j - 1] == k) return -1;   /* two alike */
        d->sorted_key[j] = k;
        d->sorted_token[j] = (uint8_t)i;
    }
    return 0;
}

static int dict_find(const tm_db_edge_dict_t *d, uint64_t k)
{
    uint32_t lo = 0, hi = d->count;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (d->sorted_key[mid] == k) return d->sorted_token[mid];
        if (d->sorted_key[mid] < k) lo = mid + 1; else hi = mid;
    }
    return -1;
}

/* A run token: LEB128 paper pixels before the run, then a dictionary
 * token, or TM_DB_EDGE_LITERAL, the run length (1..255) and its levels,
 * two per byte, high nibble first, an odd last one padded with 0.  The
 * paper after the last run is not coded. */
size_t tm_db_edges_encode(const uint8_t *darkness, const tm_db_edge_dict_t *d, uint8_t *out, size_t cap,
                          void (*note)(void *ctx, uint64_t key), void *ctx)
{
    size_t n = 0;
    uint32_t i = 0, paper = 0;
#define PUT(b) do { if (n < cap) out[n] = (uint8_t)(b); n++; } while (0)
    while (i < TM_EDGE_PIXELS) {
        if (level_of(darkness[i]) == 0) { paper++; i++; continue; }
        uint8_t lv[TM_DB_EDGE_RUN_MAX];
        unsigned len = 0;
        while (i + len < TM_EDGE_PIXELS && len < TM_DB_EDGE_RUN_MAX && level_of(darkness[i + len]) != 0) {
            lv[len] = (uint8_t)level_of(darkness[i + len]);
            len++;
        }
        uint8_t gap[TM_DB_POSTING_BYTES];
        unsigned g = tm_db_posting_gap_put(paper, gap);
        for (unsigned k = 0; k < g; k++) PUT(gap[k]);
        int tok = -1;
        if (len <= TM_DB_EDGE_PATTERN) {
            uint64_t key = tm_db_edge_pattern_key(lv, len);
            if (note) note(ctx, key);
            if (d) tok = dict_find(d, key);
        }
        if (tok >= 0) {
            PUT(tok);
        } else {
            PUT(TM_DB_EDGE_LITERAL);
            PUT(len);
            for (unsigned k = 0; k < len; k += 2) PUT(lv[k] << 4 | (k + 1 < len ? lv[k + 1] : 0));
        }
        i += len;
        paper = 0;
    }
#undef PUT
    return n;
}

/* Checks the run at *pp (stream ends at end; the image so far ends at
 * *px): its length, 0 at the end of the stream, UINT32_MAX when damaged. */
static uint32_t run_check(uint32_t count, const uint8_t **pp, const uint8_t *end, uint32_t *px)
{
    const uint8_t *p = *pp;
    if (p >= end) return 0;
    uint32_t paper = 0, b;
    unsigned s = 0;
    do {
        if (p >= end || s > 14) return UINT32_MAX;        /* 90,000 < 2^21 */
        b = *p++;
        paper |= (b & 0x7f) << s;
        s += 7;
    } while (b & 0x80);
    if ((s > 7 && b == 0) || p >= end || paper >= TM_EDGE_PIXELS - *px) return UINT32_MAX;
    unsigned tok = *p++, n;
    if (tok == TM_DB_EDGE_LITERAL) {
        if (p >= end) return UINT32_MAX;
        n = *p++;
        size_t bytes = (n + 1) / 2;
        if (n == 0 || bytes > (size_t)(end - p)) return UINT32_MAX;
        /* levels 1..15; an odd last one's padding nibble 0 */
        for (unsigned k = 0; k < n / 2; k++)
            if (!(p[k] & 0xf0) || !(p[k] & 0x0f)) return UINT32_MAX;
        if ((n & 1) && (!(p[bytes - 1] & 0xf0) || (p[bytes - 1] & 0x0f))) return UINT32_MAX;
        p += bytes;
    } else {
        if (tok >= count) return UINT32_MAX;
        n = 0;                                            /* the caller's checked dictionary */
    }
    *pp = p;
    *px += paper;
    return tok == TM_DB_EDGE_LITERAL ? n : UINT32_MAX - 1 - tok;   /* pattern: resolved below */
}

/* Reads the run at *pp of a checked stream: its length (0 at the end),
 * *start its first pixel, lv its levels. */
static inline __attribute__((always_inline))
uint32_t run_read(const uint8_t *dict, const uint8_t **pp, const uint8_t *end, uint32_t *px, uint32_t *start,
                  uint8_t *lv)
{
    const uint8_t *p = *pp;
    if (p >= end) return 0;
    uint32_t b = *p++, paper = b & 0x7f;
    for (unsigned s = 7; b & 0x80; s += 7) {
        b = *p++;
        paper |= (b & 0x7f) << s;
    }
    unsigned tok = *p++, n;
    if (tok == TM_DB_EDGE_LITERAL) {
        n = *p++;
        unsigned k = 0;
        for (; k + 1 < n; k += 2) {
            unsigned v = *p++;
            lv[k] = (uint8_t)(v >> 4);
            lv[k + 1] = (uint8_t)(v & 15);
        }
        if (n & 1) lv[k] = (uint8_t)(*p++ >> 4);
    } else {
        const uint8_t *pat = dict + (size_t)tok * TM_DB_EDGE_PATTERN;
        memcpy(lv, pat, TM_DB_EDGE_PATTERN);
        n = 0;
        while (n < TM_DB_EDGE_PATTERN && pat[n]) n++;
    }
    *start = *px + paper;
    *px = *start + n;
    *pp = p;
    return n;
}

int tm_db_edges_decode(const uint8_t *dict, uint32_t count, const uint8_t *in, size_t len, uint8_t *out)
{
    const uint8_t *p = in, *end = in + len;
    uint32_t px = 0, n;
    while ((n = run_check(count, &p, end, &px)) != 0) {
        if (n == UINT32_MAX) return -1;
        if (n > UINT32_MAX - 1 - TM_DB_EDGE_DICT_MAX) {   /* a pattern */
            const uint8_t *pat = dict + (size_t)(UINT32_MAX - 1 - n) * TM_DB_EDGE_PATTERN;
            n = 0;
            while (n < TM_DB_EDGE_PATTERN && pat[n]) n++;
        }
        if (n > TM_EDGE_PIXELS - px) return -1;
        px += n;
    }
    if (!out) return 0;
    /* checked: decoded without checks */
    uint8_t lv[TM_DB_EDGE_RUN_MAX];
    uint32_t start;
    memset(out, 0, TM_EDGE_PIXELS);
    p = in;
    px = 0;
    while ((n = run_read(dict, &p, end, &px, &start, lv)) != 0)
        for (uint32_t k = 0; k < n; k++) out[start + k] = (uint8_t)(17 * lv[k]);
    return 0;
}

int tm_db_edge_reader_begin(const tm_db_t *db, uint32_t i, tm_db_edge_reader_t *r)
{
    memset(r, 0, sizeof *r);
    if (!db->header || !db->images || i >= db->header->image_count) return -1;   /* images not verified yet */
    const tm_db_image_rec_t *rec = &db->images[i];
    r->p = db->edges + rec->edge_offset;
    r->end = r->p + rec->edge_size;
    r->dict = db->edge_dict;
    r->dict_count = db->edge_dict_count;
    return 0;
}

uint32_t tm_db_edge_reader_next(tm_db_edge_reader_t *r, uint32_t *start, uint8_t lv[TM_DB_EDGE_RUN_MAX])
{
    return run_read(r->dict, &r->p, r->end, &r->pos, start, lv);
}

/* ---- posting gaps (FORMAT.md §5.8) ----------------------------------------- */

unsigned tm_db_posting_gap_put(uint32_t gap, uint8_t *out)
{
    unsigned n = 0;
    while (gap >= 0x80) {
        out[n++] = (uint8_t)(gap | 0x80);
        gap >>= 7;
    }
    out[n++] = (uint8_t)gap;
    return n;
}

const uint8_t *tm_db_postings_check_part(const uint8_t *p, const uint8_t *end, uint32_t n, int first,
                                         uint64_t *last, uint32_t limit, uint32_t *bad)
{
    uint64_t v = *last;
    *bad = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (p >= end) return NULL;
        uint64_t g = *p++;
        if (g & 0x80) {
            /* a longer gap: at most TM_DB_POSTING_BYTES bytes, the last not 0 */
            g &= 0x7f;
            uint32_t b;
            unsigned s = 7;
            do {
                if (p >= end || s >= 7 * TM_DB_POSTING_BYTES) return NULL;
                b = *p++;
                g |= (uint64_t)(b & 0x7f) << s;
                s += 7;
            } while (b & 0x80);
            if (b == 0) return NULL;                      /* redundant byte */
        }
        if ((i > 0 || !first) && g == 0) { *bad = (uint32_t)v; return NULL; }   /* not increasing */
        v += g;
        if (v >= limit) { *bad = v > UINT32_MAX ? UINT32_MAX : (uint32_t)v; return NULL; }
    }
    *last = v;
    return p;
}

int tm_db_postings_check(const uint8_t *p, size_t len, uint32_t n, uint32_t limit, uint32_t *bad)
{
    uint64_t last = 0;
    const uint8_t *end = p + len, *q = tm_db_postings_check_part(p, end, n, 1, &last, limit, bad);
    return q == end ? 0 : -1;
}

/* ---- the database side of the descriptor ---------------------------------- */

uint32_t tm_db_describe_image(const tm_edgemap_t *em, tm_bice_work_t *bwork,
                              const tm_minhash_t *mh,
                              tm_db_patch_t out[TM_BICE_DB_GRID * TM_BICE_DB_GRID])
{
    uint32_t n = 0;
    for (int py = 0; py < TM_BICE_DB_GRID; py++)
        for (int px = 0; px < TM_BICE_DB_GRID; px++) {
            tm_bice_t d;
            if (!tm_bice_describe_patch(em, px * TM_BICE_DB_STRIDE, py * TM_BICE_DB_STRIDE,
                                        TM_BICE_BLANK_DB_PERMILLE, &d, bwork))
                continue;
            tm_db_patch_t *p = &out[n];
            tm_minhash_sketch(mh, &d, p->sketch);
            if (p->sketch[0] == TM_MINHASH_EMPTY) continue;
            p->px = (uint8_t)px;
            p->py = (uint8_t)py;
            n++;
        }
    return n;
}
