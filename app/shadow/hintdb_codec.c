/* hintdb_codec.c — the hint database's encodings (hintdb.h): the RLE4
 * stream of the stored edge images (FORMAT.md §6), and the database side
 * of the descriptor (the patches of an edge map and their sketches, as the
 * builder indexes them).
 *
 * Depends on hintdb.h, bice, minhash. */
#include "hintdb_internal.h"

#include <string.h>

/* ---- RLE4 --------------------------------------------------------------- */

/* Control byte c < 0x80: c + 1 paper pixels (level 0).  c ≥ 0x80:
 * (c & 0x7f) + 1 literal levels follow, two per byte, high nibble first, a
 * final odd nibble padded with 0. */
size_t tm_db_rle4_encode(const uint8_t *darkness, uint8_t *out, size_t cap)
{
    size_t n = 0;
    int i = 0;
#define PUT(b) do { if (n < cap) out[n] = (uint8_t)(b); n++; } while (0)
    while (i < TM_EDGE_PIXELS) {
        int q = (darkness[i] + 8) / 17;
        if (q == 0) {
            int run = 0;
            while (i + run < TM_EDGE_PIXELS && run < 128 && (darkness[i + run] + 8) / 17 == 0) run++;
            PUT(run - 1);
            i += run;
            continue;
        }
        /* literal: stop before two paper pixels in a row (a zero run is
         * cheaper from there) or at 128 */
        int len = 0;
        while (i + len < TM_EDGE_PIXELS && len < 128) {
            int a = (darkness[i + len] + 8) / 17;
            int b = i + len + 1 < TM_EDGE_PIXELS ? (darkness[i + len + 1] + 8) / 17 : 0;
            if (a == 0 && b == 0) break;
            len++;
        }
        PUT(0x80 | (len - 1));
        for (int k = 0; k < len; k += 2) {
            int hi = (darkness[i + k] + 8) / 17;
            int lo = k + 1 < len ? (darkness[i + k + 1] + 8) / 17 : 0;
            PUT(hi << 4 | lo);
        }
        i += len;
    }
#undef PUT
    return n;
}

/* Walks a stream; with out == NULL only checks it.  0: exactly
 * TM_EDGE_PIXELS pixels from exactly len bytes, canonical padding. */
static int rle4_walk(const uint8_t *in, size_t len, uint8_t *out)
{
    size_t pos = 0, px = 0;
    while (pos < len) {
        unsigned c = in[pos++];
        if (c < 0x80) {
            size_t run = c + 1;
            if (px + run > TM_EDGE_PIXELS) return -1;
            if (out) memset(out + px, 0, run);
            px += run;
        } else {
            size_t run = (c & 0x7f) + 1, bytes = (run + 1) / 2;
            if (px + run > TM_EDGE_PIXELS || bytes > len - pos) return -1;
            if ((run & 1) && (in[pos + bytes - 1] & 15)) return -1;
            if (out)
                for (size_t k = 0; k < run; k++) {
                    unsigned b = in[pos + k / 2];
                    out[px + k] = (uint8_t)(17 * ((k & 1) ? (b & 15) : (b >> 4)));
                }
            pos += bytes;
            px += run;
        }
    }
    return px == TM_EDGE_PIXELS ? 0 : -1;
}

int tm_db_rle4_decode(const uint8_t *in, size_t len, uint8_t *out)
{
    return rle4_walk(in, len, out);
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
