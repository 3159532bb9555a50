/* hintdb.c — see hintdb.h and db-builder/FORMAT.md.  The hint database file
 * (design §5): loader (validate everything, then hand out pointers into the
 * read-only mapping) and writer (streamed, deterministic). */
#include "hintdb.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include <zlib.h>

_Static_assert(sizeof(tm_db_header_t) == TM_DB_HEADER_SIZE, "header layout");
_Static_assert(sizeof(tm_db_section_t) == TM_DB_SECTION_ENTRY, "section layout");
_Static_assert(sizeof(tm_db_image_rec_t) == TM_DB_IMAGE_RECORD, "image layout");
_Static_assert(sizeof(tm_db_clip_rec_t) == TM_DB_CLIP_RECORD, "clip layout");
_Static_assert(TM_BICE_DB_GRID <= 16, "posting packs patch x, y in 4 bits");

#define SKETCH_VALUE_LIMIT (1u << (TM_MINHASH_K * TM_MINHASH_VALUE_BITS))  /* 2^27 */
#define SKETCH_KEY_BITS (TM_MINHASH_K * TM_MINHASH_VALUE_BITS)

const char *tm_db_err_name(tm_db_err_t e)
{
    static const char *const names[] = {
#define TM_DB_X(name, text) #name,
        TM_DB_ERR_LIST(TM_DB_X)
#undef TM_DB_X
    };
    return (unsigned)e < TM_DB_ERR_COUNT_ ? names[e] : "TM_DB_ERR_?";
}

static const char *err_text(tm_db_err_t e)
{
    static const char *const texts[] = {
#define TM_DB_X(name, text) text,
        TM_DB_ERR_LIST(TM_DB_X)
#undef TM_DB_X
    };
    return (unsigned)e < TM_DB_ERR_COUNT_ ? texts[e] : "is broken";
}

const char *tm_db_section_name(uint32_t kind)
{
    switch (kind) {
    case TM_DB_SEC_VIEWS: return "views";
    case TM_DB_SEC_SKELETON: return "skeleton";
    case TM_DB_SEC_STRINGS: return "strings";
    case TM_DB_SEC_IMAGES: return "images";
    case TM_DB_SEC_CLIPS: return "clips";
    case TM_DB_SEC_CLIP_DATA: return "clip data";
    case TM_DB_SEC_EDGES: return "edge images";
    case TM_DB_SEC_SKETCH: return "sketch table";
    case TM_DB_SEC_PATCHES: return "patch sketches";
    default: return "unknown";
    }
}

static int host_is_little_endian(void)
{
    const uint16_t one = 1;
    uint8_t b;
    memcpy(&b, &one, 1);
    return b == 1;
}

static uint64_t align_up(uint64_t v) { return (v + TM_DB_ALIGN - 1) & ~(uint64_t)(TM_DB_ALIGN - 1); }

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

/* ---- loader -------------------------------------------------------------- */

static int sys_open(const char *path, int flags) { return open(path, flags); }

const tm_db_ops_t tm_db_ops_default = {
    sys_open, fstat, mmap, munmap, close,
};

/* Records the failure as one sentence: "<file> <what>: <detail>." */
static tm_db_err_t db_fail(tm_db_t *db, const char *name, tm_db_err_t e,
                           const char *fmt, ...)
{
    char detail[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(detail, sizeof detail, fmt, ap);
    va_end(ap);
    db->err = e;
    snprintf(db->message, sizeof db->message, "%.200s %s: %s.", name, err_text(e), detail);
    return e;
}

/* The bytes of a section, bounds already checked. */
static const uint8_t *sec_data(const tm_db_t *db, const tm_db_section_t *s)
{
    return db->map + s->offset;
}

static int all_finite(const float *v, uint64_t n)
{
    for (uint64_t i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static int string_ok(const tm_db_t *db, uint32_t off)
{
    /* the table starts and ends with NUL, so any offset inside it names a
     * NUL-terminated string */
    return off < db->sec_strings->size;
}

static tm_db_err_t check_header(tm_db_t *db, const char *name)
{
    const tm_db_header_t *h = db->header;
    if (h->byte_order != TM_DB_BYTE_ORDER) {
        if (h->byte_order == 0x04030201u)
            return db_fail(db, name, TM_DB_ERR_BYTE_ORDER,
                           "it was written big-endian and this reader is little-endian");
        return db_fail(db, name, TM_DB_ERR_HEADER, "the byte-order mark is 0x%08x",
                       h->byte_order);
    }
    if (h->version < TM_DB_VERSION)
        return db_fail(db, name, TM_DB_ERR_VERSION_OLD,
                       "it is version %u and this app reads version %u; rebuild it with tracemove-db build",
                       h->version, TM_DB_VERSION);
    if (h->version > TM_DB_VERSION)
        return db_fail(db, name, TM_DB_ERR_VERSION_NEW,
                       "it is version %u and this app reads only version %u; update the app",
                       h->version, TM_DB_VERSION);
    if (h->header_size != TM_DB_HEADER_SIZE)
        return db_fail(db, name, TM_DB_ERR_HEADER, "the header size is %u, not %u",
                       h->header_size, TM_DB_HEADER_SIZE);
    if (h->file_size != db->size)
        return db_fail(db, name, h->file_size > db->size ? TM_DB_ERR_TRUNCATED : TM_DB_ERR_HEADER,
                       "the header says %llu bytes and the file has %llu",
                       (unsigned long long)h->file_size, (unsigned long long)db->size);
    if (h->section_count < 8 || h->section_count > TM_DB_MAX_SECTIONS)
        return db_fail(db, name, TM_DB_ERR_HEADER, "it claims %u sections", h->section_count);
    uint64_t table_end = (uint64_t)TM_DB_HEADER_SIZE + (uint64_t)h->section_count * TM_DB_SECTION_ENTRY;
    if (table_end > db->size)
        return db_fail(db, name, TM_DB_ERR_TRUNCATED, "the section table runs past the end");
    /* header CRC: header with the CRC field zeroed, then the section table */
    tm_db_header_t copy = *h;
    copy.header_crc = 0;
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, (const Bytef *)&copy, sizeof copy);
    crc = crc32(crc, db->map + TM_DB_HEADER_SIZE, (uInt)(table_end - TM_DB_HEADER_SIZE));
    if ((uint32_t)crc != h->header_crc)
        return db_fail(db, name, TM_DB_ERR_HEADER_CRC,
                       "the header or section table is damaged; rebuild the file");
    /* parameters must be this build's: the index is only meaningful for the
     * descriptor that made it (design §2) */
    struct { const char *what; uint64_t file, app; } p[] = {
        { "image size", h->image_size, TM_EDGE_SIZE },
        { "patch size", h->patch_size, TM_BICE_PATCH },
        { "database stride", h->db_stride, TM_BICE_DB_STRIDE },
        { "query stride", h->query_stride, TM_BICE_QUERY_STRIDE },
        { "sketch count n", h->sketch_n, TM_MINHASH_N },
        { "sketch length k", h->sketch_k, TM_MINHASH_K },
        { "descriptor bits", h->desc_bits, TM_BICE_BITS },
        { "across bins", h->desc_across, TM_BICE_ACROSS },
        { "along bins", h->desc_along, TM_BICE_ALONG },
        { "orientation bins", h->desc_orient, TM_BICE_ORIENT },
        { "set bits", h->desc_set_bits, TM_BICE_SET_BITS },
        { "database blank threshold", h->blank_db_permille, TM_BICE_BLANK_DB_PERMILLE },
        { "query blank threshold", h->blank_query_permille, TM_BICE_BLANK_QUERY_PERMILLE },
        { "descriptor variant", h->desc_variant, TM_BICE_ORIENT_BLUR },
        { "min-hash seed", h->minhash_seed, TM_MINHASH_SEED },
        { "pose joints", h->joint_count, TM_DB_POSE_JOINTS },
        { "edge format", h->edge_format, TM_DB_EDGE_RLE4 },
    };
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
        if (p[i].file != p[i].app)
            return db_fail(db, name, TM_DB_ERR_PARAMS,
                           "its %s is %llu and this app uses %llu; rebuild it with this version of tracemove-db",
                           p[i].what, (unsigned long long)p[i].file, (unsigned long long)p[i].app);
    if (h->fps == 0 || h->fps > 1000)
        return db_fail(db, name, TM_DB_ERR_HEADER, "its frame rate is %u", h->fps);
    if (h->view_count > 4096)
        return db_fail(db, name, TM_DB_ERR_HEADER, "it claims %u views", h->view_count);
    if (h->image_count > TM_DB_MAX_IMAGES)
        return db_fail(db, name, TM_DB_ERR_HEADER, "it claims %u images", h->image_count);
    if (h->reserved != 0)
        return db_fail(db, name, TM_DB_ERR_HEADER, "a reserved header field is not zero");
    return TM_DB_OK;
}

static tm_db_err_t check_sections(tm_db_t *db, const char *name)
{
    const tm_db_header_t *h = db->header;
    uint64_t pos = TM_DB_HEADER_SIZE + (uint64_t)h->section_count * TM_DB_SECTION_ENTRY;
    uint32_t seen_kind = 0, seen_table = 0;
    for (uint32_t i = 0; i < h->section_count; i++) {
        const tm_db_section_t *s = &db->sections[i];
        const char *sn = tm_db_section_name(s->kind);
        /* sections follow the table in table order, each at the next 64-byte
         * boundary after the previous one, with zero padding: no gaps, no
         * overlap, nothing unaccounted for */
        uint64_t expect = align_up(pos);
        if (s->offset != expect)
            return db_fail(db, name, s->offset % TM_DB_ALIGN ? TM_DB_ERR_SECTION : TM_DB_ERR_SECTION,
                           "section %u (%s) starts at %llu instead of %llu", i, sn,
                           (unsigned long long)s->offset, (unsigned long long)expect);
        if (s->offset > db->size || s->size > db->size - s->offset)
            return db_fail(db, name, TM_DB_ERR_TRUNCATED,
                           "section %u (%s) runs past the end of the file", i, sn);
        for (uint64_t b = pos; b < s->offset; b++)
            if (db->map[b] != 0)
                return db_fail(db, name, TM_DB_ERR_SECTION, "the padding before section %u is not zero", i);
        pos = s->offset + s->size;
        if (s->flags & ~TM_DB_SECTION_FLAG_OPTIONAL)
            return db_fail(db, name, TM_DB_ERR_SECTION, "section %u has unknown flags", i);
        if (s->kind == 0 || s->kind > TM_DB_SEC_KIND_MAX) {
            if (s->flags & TM_DB_SECTION_FLAG_OPTIONAL) continue;   /* newer, skippable */
            return db_fail(db, name, TM_DB_ERR_SECTION, "section %u has unknown kind %u", i, s->kind);
        }
        uLong crc = crc32_z(crc32(0L, Z_NULL, 0), db->map + s->offset, (z_size_t)s->size);
        if ((uint32_t)crc != s->crc)
            return db_fail(db, name, TM_DB_ERR_SECTION_CRC,
                           "section %u (%s) is damaged; rebuild the file", i, sn);
        if (s->kind == TM_DB_SEC_SKETCH) {
            if (s->index >= TM_MINHASH_N || (seen_table >> s->index & 1))
                return db_fail(db, name, TM_DB_ERR_SECTION, "sketch table index %u is invalid or repeated", s->index);
            seen_table |= 1u << s->index;
            continue;
        }
        if (s->index != 0 || (seen_kind >> s->kind & 1))
            return db_fail(db, name, TM_DB_ERR_SECTION, "section %u (%s) is repeated or has an index", i, sn);
        seen_kind |= 1u << s->kind;
        const tm_db_section_t **slot[] = {
            NULL, &db->sec_views, &db->sec_skeleton, &db->sec_strings, &db->sec_images,
            &db->sec_clips, &db->sec_clip_data, &db->sec_edges, NULL, &db->sec_patches,
        };
        *slot[s->kind] = s;
    }
    if (pos != db->size)
        return db_fail(db, name, TM_DB_ERR_SECTION, "%llu bytes follow the last section",
                       (unsigned long long)(db->size - pos));
    for (uint32_t k = 1; k <= TM_DB_SEC_KIND_MAX; k++)
        if (k != TM_DB_SEC_SKETCH && !(seen_kind >> k & 1))
            return db_fail(db, name, TM_DB_ERR_SECTION, "the %s section is missing", tm_db_section_name(k));
    if (seen_table != (1u << TM_MINHASH_N) - 1)
        return db_fail(db, name, TM_DB_ERR_SECTION, "some of the %d sketch tables are missing", TM_MINHASH_N);
    return TM_DB_OK;
}

/* A section of count records of `size` bytes ("the views section holds
 * 12 bytes for 4 views" when it does not). */
static tm_db_err_t check_records(tm_db_t *db, const char *name, const tm_db_section_t *s,
                                 uint64_t count, uint64_t size, const char *records)
{
    if (s->size == count * size) return TM_DB_OK;
    return db_fail(db, name, TM_DB_ERR_COUNT, "the %s section holds %llu bytes for %llu %s",
                   tm_db_section_name(s->kind), (unsigned long long)s->size,
                   (unsigned long long)count, records);
}

static tm_db_err_t check_small_sections(tm_db_t *db, const char *name)
{
    const tm_db_header_t *h = db->header;
    /* strings */
    const tm_db_section_t *s = db->sec_strings;
    db->strings = (const char *)sec_data(db, s);
    if (s->size == 0 || db->strings[0] != 0 || db->strings[s->size - 1] != 0)
        return db_fail(db, name, TM_DB_ERR_STRING, "the string table does not start and end with NUL");
    /* views */
    s = db->sec_views;
    tm_db_err_t e = check_records(db, name, s, h->view_count, 4, "views");
    if (e) return e;
    db->views = (const float *)sec_data(db, s);
    if (!all_finite(db->views, h->view_count))
        return db_fail(db, name, TM_DB_ERR_VALUE, "a view angle is not a number");
    /* skeleton */
    s = db->sec_skeleton;
    if (s->size < 8)
        return db_fail(db, name, TM_DB_ERR_COUNT, "the skeleton section is too small");
    const uint32_t *sk = (const uint32_t *)sec_data(db, s);
    uint32_t jc = sk[0];
    if ((jc != 0 && jc != TM_DB_POSE_JOINTS) || sk[1] != 0 || s->size != 8 + (uint64_t)jc * 8)
        return db_fail(db, name, TM_DB_ERR_SKELETON, "it has %u joints in %llu bytes, expected 0 or %d",
                       jc, (unsigned long long)s->size, TM_DB_POSE_JOINTS);
    db->joint_count = jc;
    db->joints = sk + 2;
    for (uint32_t j = 0; j < jc; j++) {
        int32_t parent;
        memcpy(&parent, &db->joints[2 * j + 1], 4);
        if (!string_ok(db, db->joints[2 * j]))
            return db_fail(db, name, TM_DB_ERR_STRING, "joint %u's name is outside the string table", j);
        if (parent < -1 || parent >= (int32_t)j || (j == 0) != (parent == -1))
            return db_fail(db, name, TM_DB_ERR_SKELETON, "joint %u has parent %d", j, (int)parent);
    }
    return TM_DB_OK;
}

static tm_db_err_t check_clips(tm_db_t *db, const char *name)
{
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_clips;
    tm_db_err_t e = check_records(db, name, s, h->clip_count, TM_DB_CLIP_RECORD, "clips");
    if (e) return e;
    db->clips = (const tm_db_clip_rec_t *)sec_data(db, s);
    db->clip_data = sec_data(db, db->sec_clip_data);
    uint64_t data_size = db->sec_clip_data->size;
    if (data_size % 4)
        return db_fail(db, name, TM_DB_ERR_COUNT, "the clip data is not a whole number of floats");
    for (uint32_t c = 0; c < h->clip_count; c++) {
        const tm_db_clip_rec_t *r = &db->clips[c];
        if (!string_ok(db, r->name) || !string_ok(db, r->label))
            return db_fail(db, name, TM_DB_ERR_STRING, "clip %u's name or label is outside the string table", c);
        if (!isfinite(r->fps) || r->fps <= 0.0f || r->fps > 10000.0f || (r->flags & ~TM_DB_CLIP_FLAGS_KNOWN))
            return db_fail(db, name, TM_DB_ERR_CLIP, "clip %u has a bad frame rate or unknown flags", c);
        /* each count below 2^24 keeps every product below 2^64 */
        if (r->frame_count >= (1u << 24) || r->view_count >= (1u << 12) ||
            r->joint_count >= (1u << 12) || r->root_dim >= (1u << 12))
            return db_fail(db, name, TM_DB_ERR_CLIP, "clip %u has absurd counts", c);
        struct { uint64_t off, n; const char *what; } a[] = {
            { r->joints_offset, (uint64_t)r->frame_count * r->view_count * r->joint_count * 2, "joints" },
            { r->bones_offset, r->joint_count, "bone lengths" },
            { r->root_offset, (uint64_t)r->frame_count * r->root_dim, "root trajectory" },
            { r->views_offset, r->view_count, "view angles" },
        };
        for (int k = 0; k < 4; k++) {
            if (a[k].off % 4 || a[k].off > data_size || a[k].n * 4 > data_size - a[k].off)
                return db_fail(db, name, TM_DB_ERR_CLIP, "clip %u's %s lie outside the clip data", c, a[k].what);
            if (!all_finite((const float *)(db->clip_data + a[k].off), a[k].n))
                return db_fail(db, name, TM_DB_ERR_VALUE, "clip %u's %s hold a value that is not a number", c, a[k].what);
        }
    }
    return TM_DB_OK;
}

static tm_db_err_t check_images(tm_db_t *db, const char *name, uint64_t *patch_total)
{
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_images;
    tm_db_err_t e = check_records(db, name, s, h->image_count, TM_DB_IMAGE_RECORD, "images");
    if (e) return e;
    db->images = (const tm_db_image_rec_t *)sec_data(db, s);
    db->edges = sec_data(db, db->sec_edges);
    uint64_t edges_size = db->sec_edges->size, total = 0;
    for (uint32_t i = 0; i < h->image_count; i++) {
        const tm_db_image_rec_t *r = &db->images[i];
        if (!string_ok(db, r->source))
            return db_fail(db, name, TM_DB_ERR_STRING, "image %u's source is outside the string table", i);
        if (r->clip != TM_DB_NO_CLIP && r->clip >= h->clip_count)
            return db_fail(db, name, TM_DB_ERR_IMAGE, "image %u names clip %u of %u", i, r->clip, h->clip_count);
        if ((h->view_count ? r->view >= h->view_count : r->view != 0) || r->mirrored > 1 ||
            r->pose_known > 1 || r->reserved != 0 ||
            r->patch_count > TM_BICE_DB_GRID * TM_BICE_DB_GRID)
            return db_fail(db, name, TM_DB_ERR_IMAGE, "image %u has a field out of range", i);
        if (r->pose_known ? !all_finite(&r->pose[0][0], 2 * TM_DB_POSE_JOINTS) : 0)
            return db_fail(db, name, TM_DB_ERR_VALUE, "image %u's pose is not a number", i);
        if (r->edge_offset > edges_size || r->edge_size > edges_size - r->edge_offset ||
            rle4_walk(db->edges + r->edge_offset, r->edge_size, NULL) != 0)
            return db_fail(db, name, TM_DB_ERR_EDGES, "image %u's edge image is damaged", i);
        total += r->patch_count;
    }
    *patch_total = total;
    return TM_DB_OK;
}

static tm_db_err_t check_tables(tm_db_t *db, const char *name, uint64_t patch_total)
{
    const tm_db_header_t *h = db->header;
    for (uint32_t i = 0; i < h->section_count; i++) {
        const tm_db_section_t *s = &db->sections[i];
        if (s->kind != TM_DB_SEC_SKETCH) continue;
        uint32_t t = s->index;
        if (s->size < 16)
            return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u is too small", t);
        const uint32_t *w = (const uint32_t *)sec_data(db, s);
        uint32_t idx = w[0], keys = w[1], posts = w[2], dbits = w[3];
        if (idx != t || dbits > TM_DB_MAX_DIR_BITS)
            return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u has a bad header", t);
        uint64_t words = 4 + ((uint64_t)1 << dbits) + 1 + (uint64_t)keys + ((uint64_t)keys + 1) + posts;
        if (s->size != words * 4)
            return db_fail(db, name, TM_DB_ERR_COUNT, "sketch table %u holds %llu bytes for %u keys and %u postings",
                           t, (unsigned long long)s->size, keys, posts);
        if (posts != patch_total)
            return db_fail(db, name, TM_DB_ERR_COUNT, "sketch table %u has %u postings for %llu indexed patches",
                           t, posts, (unsigned long long)patch_total);
        tm_db_table_t *tb = &db->tables[t];
        tb->key_count = keys;
        tb->posting_count = posts;
        tb->dir_bits = dbits;
        tb->dir = w + 4;
        tb->keys = tb->dir + ((size_t)1 << dbits) + 1;
        tb->starts = tb->keys + keys;
        tb->postings = tb->starts + keys + 1;
        /* keys strictly increasing sketch values; every key has postings */
        for (uint32_t k = 0; k < keys; k++) {
            if (tb->keys[k] >= SKETCH_VALUE_LIMIT || (k && tb->keys[k] <= tb->keys[k - 1]))
                return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's keys are not sorted sketch values", t);
            if (tb->starts[k + 1] <= tb->starts[k])
                return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's posting ranges are not increasing", t);
        }
        if (tb->starts[0] != 0 || tb->starts[keys] != posts)
            return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's posting ranges do not cover its postings", t);
        /* directory: dir[b] = first key whose top dir_bits bits are ≥ b */
        uint32_t nb = 1u << dbits, k = 0;
        for (uint32_t b = 0; b <= nb; b++) {
            while (k < keys && (tb->keys[k] >> (SKETCH_KEY_BITS - dbits)) < b) k++;
            if (tb->dir[b] != (b == nb ? keys : k))
                return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's directory is inconsistent", t);
        }
        for (uint32_t k2 = 0; k2 < keys; k2++)
            for (uint32_t p = tb->starts[k2]; p < tb->starts[k2 + 1]; p++) {
                uint32_t v = tb->postings[p];
                if (v >= h->image_count * TM_DB_PATCHES_PER_IMAGE ||
                    (p > tb->starts[k2] && v <= tb->postings[p - 1]))
                    return db_fail(db, name, TM_DB_ERR_POSTING,
                                   "sketch table %u has posting 0x%08x (image count %u, grid %d)",
                                   t, v, h->image_count, TM_BICE_DB_GRID);
            }
    }
    return TM_DB_OK;
}

/* The patch sketches (FORMAT.md §5.9): per image 81 patches of 20 sketch
 * values, each patch either indexed (every value a sketch value) or not
 * (every value 0xFFFFFFFF), as many indexed as the image record says.
 * That they agree with the sketch tables is the writer's promise; a file
 * that breaks it gives poorer hints, never a read outside the mapping. */
static tm_db_err_t check_patches(tm_db_t *db, const char *name)
{
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_patches;
    tm_db_err_t e = check_records(db, name, s, h->image_count, TM_DB_PATCH_SKETCH_BYTES, "images");
    if (e) return e;
    const uint32_t *v = (const uint32_t *)sec_data(db, s);
    for (uint32_t i = 0; i < h->image_count; i++) {
        uint32_t indexed = 0;
        for (int p = 0; p < TM_DB_PATCHES_PER_IMAGE; p++, v += TM_MINHASH_N) {
            uint32_t empty = 0, bad = 0;
            for (int t = 0; t < TM_MINHASH_N; t++) {
                empty += v[t] == TM_MINHASH_EMPTY;
                bad |= v[t] != TM_MINHASH_EMPTY && v[t] >= SKETCH_VALUE_LIMIT;
            }
            if (bad || (empty && empty != TM_MINHASH_N))
                return db_fail(db, name, TM_DB_ERR_TABLE, "image %u's patch %d has bad sketch values", i, p);
            indexed += empty == 0;
        }
        if (indexed != db->images[i].patch_count)
            return db_fail(db, name, TM_DB_ERR_COUNT, "image %u has %u patch sketches for %u indexed patches",
                           i, indexed, db->images[i].patch_count);
    }
    db->patch_sketches = (const uint32_t *)sec_data(db, s);
    return TM_DB_OK;
}

tm_db_err_t tm_db_open_memory(tm_db_t *db, const char *name, const void *data, size_t size)
{
    memset(db, 0, sizeof *db);
    if (!name) name = "the hint database";
    if (!data && size)
        return db_fail(db, name, TM_DB_ERR_ARGUMENT, "no data");
    db->map = data;
    db->size = size;
    if (!host_is_little_endian())
        return db_fail(db, name, TM_DB_ERR_BYTE_ORDER, "the format is little-endian and this machine is not");
    if (size < 8 || memcmp(data, TM_DB_MAGIC, 8) != 0)
        return db_fail(db, name, size < 8 ? TM_DB_ERR_TRUNCATED : TM_DB_ERR_MAGIC,
                       size < 8 ? "it has only %llu bytes" : "its first bytes are not \"TMHINTDB\" (%llu bytes)",
                       (unsigned long long)size);
    if (size < TM_DB_HEADER_SIZE)
        return db_fail(db, name, TM_DB_ERR_TRUNCATED, "it has %llu bytes, less than the %u-byte header",
                       (unsigned long long)size, TM_DB_HEADER_SIZE);
    if ((uintptr_t)data % 8)
        return db_fail(db, name, TM_DB_ERR_ARGUMENT, "the buffer is not 8-byte aligned");
    db->header = (const tm_db_header_t *)data;
    db->sections = (const tm_db_section_t *)(db->map + TM_DB_HEADER_SIZE);
    tm_db_err_t e;
    uint64_t patch_total = 0;
    if ((e = check_header(db, name)) || (e = check_sections(db, name)) ||
        (e = check_small_sections(db, name)) || (e = check_clips(db, name)) ||
        (e = check_images(db, name, &patch_total)) || (e = check_tables(db, name, patch_total)) ||
        (e = check_patches(db, name))) {
        char msg[TM_DB_MESSAGE_MAX];
        memcpy(msg, db->message, sizeof msg);
        memset(db, 0, sizeof *db);
        memcpy(db->message, msg, sizeof msg);
        db->err = e;
        return e;
    }
    db->err = TM_DB_OK;
    snprintf(db->message, sizeof db->message, "%s is fine.", name);
    return TM_DB_OK;
}

tm_db_err_t tm_db_open(tm_db_t *db, const char *path, const tm_db_ops_t *ops)
{
    memset(db, 0, sizeof *db);
    if (!ops) ops = &tm_db_ops_default;
    if (!path)
        return db_fail(db, "the hint database", TM_DB_ERR_ARGUMENT, "no path was given");
    int fd = ops->open_fn(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return db_fail(db, path, TM_DB_ERR_OPEN, "%s; check the path or rebuild it with tracemove-db build",
                       strerror(errno));
    struct stat st;
    if (ops->fstat_fn(fd, &st) != 0) {
        int err = errno;
        ops->close_fn(fd);
        return db_fail(db, path, TM_DB_ERR_STAT, "%s", strerror(err));
    }
    if (!S_ISREG(st.st_mode)) {
        ops->close_fn(fd);
        return db_fail(db, path, TM_DB_ERR_OPEN, "it is not a regular file");
    }
    if ((uint64_t)st.st_size < TM_DB_HEADER_SIZE) {
        ops->close_fn(fd);
        return db_fail(db, path, TM_DB_ERR_TRUNCATED, "it has %lld bytes, less than the %u-byte header",
                       (long long)st.st_size, TM_DB_HEADER_SIZE);
    }
    size_t size = (size_t)st.st_size;
    void *map = ops->mmap_fn(NULL, size, PROT_READ, MAP_PRIVATE, fd, 0);
    int merr = errno;
    ops->close_fn(fd);                 /* the mapping outlives the descriptor */
    if (map == MAP_FAILED || !map)
        return db_fail(db, path, TM_DB_ERR_MMAP, "%s", strerror(merr));
    tm_db_err_t e = tm_db_open_memory(db, path, map, size);
    if (e != TM_DB_OK) {
        ops->munmap_fn(map, size);
        return e;
    }
    db->ops = ops;                     /* marks the mapping as ours to unmap */
    return TM_DB_OK;
}

void tm_db_close(tm_db_t *db)
{
    if (db->ops && db->map) db->ops->munmap_fn((void *)db->map, db->size);
    memset(db, 0, sizeof *db);
}

const char *tm_db_message(const tm_db_t *db) { return db->message; }

/* ---- accessors ------------------------------------------------------------- */

/* Binary search of key among table keys [lo, hi) (the directory's range);
 * its posting count, and *out its postings (left alone when absent). */
static inline uint32_t table_search(const tm_db_table_t *tb, uint32_t key, uint32_t lo, uint32_t hi,
                                    const uint32_t **out)
{
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        uint32_t k = tb->keys[mid];
        if (k == key) {
            *out = tb->postings + tb->starts[mid];
            return tb->starts[mid + 1] - tb->starts[mid];
        }
        if (k < key) lo = mid + 1; else hi = mid;
    }
    return 0;
}

uint32_t tm_db_lookup(const tm_db_t *db, int t, uint32_t key, const uint32_t **out)
{
    *out = NULL;
    if (!db->header || t < 0 || t >= TM_MINHASH_N || key >= SKETCH_VALUE_LIMIT) return 0;
    const tm_db_table_t *tb = &db->tables[t];
    uint32_t b = key >> (SKETCH_KEY_BITS - tb->dir_bits);
    return table_search(tb, key, tb->dir[b], tb->dir[b + 1], out);
}

void tm_db_lookup_all(const tm_db_t *db, const uint32_t key[TM_MINHASH_N],
                      const uint32_t *out[TM_MINHASH_N], uint32_t len[TM_MINHASH_N])
{
    /* the twenty searches interleaved: every table's directory entry is
     * asked for first, then every first probe, so their cache misses
     * overlap instead of following one another */
    uint32_t lo[TM_MINHASH_N], hi[TM_MINHASH_N];
    for (int t = 0; t < TM_MINHASH_N; t++) {
        out[t] = NULL;
        len[t] = 0;
        lo[t] = hi[t] = 0;
        if (!db->header || key[t] >= SKETCH_VALUE_LIMIT) continue;
        const tm_db_table_t *tb = &db->tables[t];
        __builtin_prefetch(&tb->dir[key[t] >> (SKETCH_KEY_BITS - tb->dir_bits)]);
    }
    for (int t = 0; t < TM_MINHASH_N; t++) {
        if (!db->header || key[t] >= SKETCH_VALUE_LIMIT) continue;
        const tm_db_table_t *tb = &db->tables[t];
        uint32_t b = key[t] >> (SKETCH_KEY_BITS - tb->dir_bits);
        lo[t] = tb->dir[b];
        hi[t] = tb->dir[b + 1];
        __builtin_prefetch(&tb->keys[lo[t] + (hi[t] - lo[t]) / 2]);
    }
    for (int t = 0; t < TM_MINHASH_N; t++)
        len[t] = table_search(&db->tables[t], key[t], lo[t], hi[t], &out[t]);
}

uint32_t tm_db_image_count(const tm_db_t *db) { return db->header ? db->header->image_count : 0; }

int tm_db_image_get(const tm_db_t *db, uint32_t i, tm_db_image_t *out)
{
    if (i >= tm_db_image_count(db)) return -1;
    const tm_db_image_rec_t *r = &db->images[i];
    out->source = db->strings + r->source;
    out->clip = r->clip;
    out->frame = r->frame;
    out->patch_count = r->patch_count;
    out->view = r->view;
    out->mirrored = r->mirrored;
    out->pose_known = r->pose_known;
    memcpy(out->pose, r->pose, sizeof out->pose);
    return 0;
}

int tm_db_image_edges(const tm_db_t *db, uint32_t i, uint8_t *out)
{
    if (i >= tm_db_image_count(db)) return -1;
    const tm_db_image_rec_t *r = &db->images[i];
    return rle4_walk(db->edges + r->edge_offset, r->edge_size, out);
}

uint32_t tm_db_view_count(const tm_db_t *db) { return db->header ? db->header->view_count : 0; }

float tm_db_view_yaw(const tm_db_t *db, uint32_t v)
{
    return v < tm_db_view_count(db) ? db->views[v] : 0.0f;
}

uint32_t tm_db_joint_count(const tm_db_t *db) { return db->header ? db->joint_count : 0; }

const char *tm_db_joint_name(const tm_db_t *db, uint32_t j)
{
    return j < tm_db_joint_count(db) ? db->strings + db->joints[2 * j] : NULL;
}

int tm_db_joint_parent(const tm_db_t *db, uint32_t j)
{
    if (j >= tm_db_joint_count(db)) return -1;
    int32_t p;
    memcpy(&p, &db->joints[2 * j + 1], 4);
    return p;
}

uint32_t tm_db_clip_count(const tm_db_t *db) { return db->header ? db->header->clip_count : 0; }

int tm_db_clip_get(const tm_db_t *db, uint32_t c, tm_db_clip_t *out)
{
    if (c >= tm_db_clip_count(db)) return -1;
    const tm_db_clip_rec_t *r = &db->clips[c];
    out->name = db->strings + r->name;
    out->label = db->strings + r->label;
    out->fps = r->fps;
    out->frame_count = r->frame_count;
    out->view_count = r->view_count;
    out->joint_count = r->joint_count;
    out->root_dim = r->root_dim;
    out->joints = (const float *)(db->clip_data + r->joints_offset);
    out->bones = (const float *)(db->clip_data + r->bones_offset);
    out->root = (const float *)(db->clip_data + r->root_offset);
    out->view_yaw = (const float *)(db->clip_data + r->views_offset);
    out->mirrored = r->flags & TM_DB_CLIP_MIRRORED ? 1u : 0u;
    return 0;
}

void tm_db_clip_to_input(const tm_db_clip_t *c, tm_db_clip_in_t *in)
{
    in->name = c->name;
    in->label = c->label;
    in->fps = c->fps;
    in->frame_count = c->frame_count;
    in->view_count = c->view_count;
    in->joint_count = c->joint_count;
    in->root_dim = c->root_dim;
    in->joints = c->joints;
    in->bones = c->bones;
    in->root = c->root;
    in->view_yaw = c->view_yaw;
}

uint32_t tm_db_clip_flags(const tm_db_t *db, uint32_t c)
{
    return c < tm_db_clip_count(db) ? db->clips[c].flags : 0u;
}

/* Labels are interned, so equal labels share one string offset: the
 * distinct labels are the clips whose label offset no earlier clip has.
 * Quadratic in the clip count, which is small (tens), and allocation-free. */
static int label_first(const tm_db_t *db, uint32_t c)
{
    for (uint32_t k = 0; k < c; k++)
        if (db->clips[k].label == db->clips[c].label) return 0;
    return db->clips[c].label != 0;
}

uint32_t tm_db_label_count(const tm_db_t *db)
{
    uint32_t n = 0, cc = tm_db_clip_count(db);
    for (uint32_t c = 0; c < cc; c++) n += (uint32_t)label_first(db, c);
    return n;
}

const char *tm_db_label_name(const tm_db_t *db, uint32_t i)
{
    uint32_t cc = tm_db_clip_count(db);
    for (uint32_t c = 0; c < cc; c++)
        if (label_first(db, c) && i-- == 0) return db->strings + db->clips[c].label;
    return NULL;
}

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

/* ---- writer ------------------------------------------------------------------ */

struct tm_db_writer {
    char path[4096], tmp_path[4200];
    FILE *edges, *images, *clip_data, *patches, *pairs[TM_MINHASH_N];
    uint64_t edges_size, clip_data_size, patch_total;
    /* Sketch-table postings are sorted externally so memory stays bounded
     * however many figures are added: each table buffers up to
     * TM_DB_WRITER_RUN (key << 32 | posting) pairs, sorts them and appends
     * them to its temporary file as one sorted run; finish k-way merges the
     * runs.  run_len lists the runs' lengths (shared layout for all tables
     * would not hold: append_db adds whole tables as single runs). */
    uint64_t *buf[TM_MINHASH_N];
    uint32_t buf_len[TM_MINHASH_N];
    uint64_t *run_len[TM_MINHASH_N];
    uint32_t run_count[TM_MINHASH_N], run_cap[TM_MINHASH_N];
    uint32_t run_pairs;           /* spill threshold, ≤ TM_DB_WRITER_RUN   */
    uint32_t image_count;
    tm_db_clip_rec_t *clips;
    uint32_t clip_count, clip_cap;
    float *views;
    uint32_t view_count;
    uint32_t joint_count;
    uint32_t joints[2 * TM_DB_POSE_JOINTS];
    char *str;                    /* string table, starts with NUL */
    size_t str_len, str_cap;
    uint32_t *slots;              /* intern hash: offset + 1, 0 = free */
    size_t slot_cap, slot_used;
    tm_db_writer_params_t params;
    uint8_t rle[2 * TM_EDGE_PIXELS];   /* > worst case (≤ ~1 byte/pixel) */
    tm_db_err_t err;
    char message[TM_DB_MESSAGE_MAX];
};

static tm_db_err_t w_fail(tm_db_writer_t *w, tm_db_err_t e, const char *fmt, ...)
{
    char detail[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(detail, sizeof detail, fmt, ap);
    va_end(ap);
    if (w->err == TM_DB_OK) {       /* keep the first failure */
        w->err = e;
        snprintf(w->message, sizeof w->message, "%.200s %s: %s.", w->path, err_text(e), detail);
    }
    return e;
}

const char *tm_db_writer_message(const tm_db_writer_t *w) { return w->message; }

static uint32_t str_hash(const char *s)
{
    uint32_t h = 2166136261u;                       /* FNV-1a */
    for (; *s; s++) h = (h ^ (uint8_t)*s) * 16777619u;
    return h;
}

/* Offset of s in the string table, added once (identical strings share). */
static int str_intern(tm_db_writer_t *w, const char *s, uint32_t *off)
{
    if (!s || !*s) { *off = 0; return 0; }
    if ((w->slot_used + 1) * 2 > w->slot_cap) {
        size_t ncap = w->slot_cap ? w->slot_cap * 2 : 1024;
        uint32_t *ns = calloc(ncap, sizeof *ns);
        if (!ns) return -1;
        for (size_t i = 0; i < w->slot_cap; i++) {
            if (!w->slots[i]) continue;
            size_t j = str_hash(w->str + w->slots[i] - 1) & (ncap - 1);
            while (ns[j]) j = (j + 1) & (ncap - 1);
            ns[j] = w->slots[i];
        }
        free(w->slots);
        w->slots = ns;
        w->slot_cap = ncap;
    }
    size_t j = str_hash(s) & (w->slot_cap - 1);
    while (w->slots[j]) {
        if (strcmp(w->str + w->slots[j] - 1, s) == 0) { *off = w->slots[j] - 1; return 0; }
        j = (j + 1) & (w->slot_cap - 1);
    }
    size_t len = strlen(s) + 1;
    if (w->str_len + len > UINT32_MAX - 1) return -1;
    if (w->str_len + len > w->str_cap) {
        size_t ncap = w->str_cap * 2 + len + 4096;
        char *ns = realloc(w->str, ncap);
        if (!ns) return -1;
        w->str = ns;
        w->str_cap = ncap;
    }
    memcpy(w->str + w->str_len, s, len);
    *off = (uint32_t)w->str_len;
    w->slots[j] = (uint32_t)w->str_len + 1;
    w->slot_used++;
    w->str_len += len;
    return 0;
}

static void writer_free(tm_db_writer_t *w)
{
    if (w->edges) fclose(w->edges);
    if (w->images) fclose(w->images);
    if (w->clip_data) fclose(w->clip_data);
    if (w->patches) fclose(w->patches);
    for (int t = 0; t < TM_MINHASH_N; t++) {
        if (w->pairs[t]) fclose(w->pairs[t]);
        free(w->buf[t]);
        free(w->run_len[t]);
    }
    free(w->clips);
    free(w->views);
    free(w->str);
    free(w->slots);
    free(w);
}

tm_db_err_t tm_db_writer_open(tm_db_writer_t **out, const char *path,
                              const tm_db_writer_params_t *params)
{
    *out = NULL;
    if (!path || !params) return TM_DB_ERR_ARGUMENT;
    tm_db_writer_t *w = calloc(1, sizeof *w);
    if (!w) return TM_DB_ERR_NOMEM;
    snprintf(w->path, sizeof w->path, "%s", path);
    snprintf(w->tmp_path, sizeof w->tmp_path, "%s.part", path);
    w->params = *params;
    w->run_pairs = TM_DB_WRITER_RUN;
    *out = w;
    if (!host_is_little_endian())
        return w_fail(w, TM_DB_ERR_BYTE_ORDER, "the writer only runs on little-endian machines");
    if (params->fps == 0 || params->fps > 1000)
        return w_fail(w, TM_DB_ERR_ARGUMENT, "the frame rate %u is out of range", params->fps);
    w->str_cap = 4096;
    w->str = malloc(w->str_cap);
    if (!w->str) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for the string table");
    w->str[0] = 0;
    w->str_len = 1;
    w->edges = tmpfile();
    w->images = tmpfile();
    w->clip_data = tmpfile();
    w->patches = tmpfile();
    int ok = w->edges && w->images && w->clip_data && w->patches;
    for (int t = 0; t < TM_MINHASH_N; t++) ok = ok && (w->pairs[t] = tmpfile()) != NULL;
    for (int t = 0; t < TM_MINHASH_N && ok; t++)
        if (!(w->buf[t] = malloc(TM_DB_WRITER_RUN * sizeof *w->buf[t])))
            return w_fail(w, TM_DB_ERR_NOMEM, "no memory for the posting buffers");
    if (!ok) return w_fail(w, TM_DB_ERR_WRITE, "temporary files cannot be created (%s)", strerror(errno));
    return TM_DB_OK;
}

void tm_db_writer_set_run_size(tm_db_writer_t *w, uint32_t pairs)
{
    if (pairs < 16) pairs = 16;
    w->run_pairs = pairs < TM_DB_WRITER_RUN ? pairs : TM_DB_WRITER_RUN;
}

tm_db_err_t tm_db_writer_set_views(tm_db_writer_t *w, const float *yaw, uint32_t n)
{
    if (w->err) return w->err;
    if (w->views || n > 4096 || (n && !yaw)) return w_fail(w, TM_DB_ERR_ARGUMENT, "views set twice or too many");
    if (!all_finite(yaw, n)) return w_fail(w, TM_DB_ERR_VALUE, "a view angle is not a number");
    w->views = malloc((n ? n : 1) * sizeof *yaw);
    if (!w->views) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for the views");
    if (n) memcpy(w->views, yaw, n * sizeof *yaw);
    w->view_count = n;
    return TM_DB_OK;
}

tm_db_err_t tm_db_writer_set_skeleton(tm_db_writer_t *w, const char *const *names,
                                      const int *parents, uint32_t n)
{
    if (w->err) return w->err;
    if (n != TM_DB_POSE_JOINTS || !names || !parents)
        return w_fail(w, TM_DB_ERR_SKELETON, "a skeleton needs exactly %d joints", TM_DB_POSE_JOINTS);
    for (uint32_t j = 0; j < n; j++) {
        if (parents[j] < -1 || parents[j] >= (int)j || (j == 0) != (parents[j] == -1))
            return w_fail(w, TM_DB_ERR_SKELETON, "joint %u has parent %d (parents must come first)", j, parents[j]);
        uint32_t off;
        if (str_intern(w, names[j], &off)) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
        int32_t p = parents[j];
        w->joints[2 * j] = off;
        memcpy(&w->joints[2 * j + 1], &p, 4);
    }
    w->joint_count = n;
    return TM_DB_OK;
}

static int tmp_write(FILE *f, const void *p, size_t n)
{
    return n == 0 || fwrite(p, 1, n, f) == n ? 0 : -1;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static int run_record(tm_db_writer_t *w, int t, uint64_t len)
{
    if (w->run_count[t] == w->run_cap[t]) {
        uint32_t ncap = w->run_cap[t] ? w->run_cap[t] * 2 : 16;
        uint64_t *nr = realloc(w->run_len[t], ncap * sizeof *nr);
        if (!nr) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for the run list"), -1;
        w->run_len[t] = nr;
        w->run_cap[t] = ncap;
    }
    w->run_len[t][w->run_count[t]++] = len;
    return 0;
}

/* Sorts table t's buffered pairs and appends them to its file as a run. */
static int run_flush(tm_db_writer_t *w, int t)
{
    uint32_t n = w->buf_len[t];
    if (!n) return 0;
    qsort(w->buf[t], n, sizeof *w->buf[t], cmp_u64);
    if (tmp_write(w->pairs[t], w->buf[t], (size_t)n * sizeof *w->buf[t]))
        return w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno)), -1;
    w->buf_len[t] = 0;
    return run_record(w, t, n);
}

tm_db_err_t tm_db_writer_add_clip(tm_db_writer_t *w, const tm_db_clip_in_t *c, uint32_t *out_index)
{
    return tm_db_writer_add_clip_flags(w, c, 0u, out_index);
}

tm_db_err_t tm_db_writer_add_clip_flags(tm_db_writer_t *w, const tm_db_clip_in_t *c,
                                        uint32_t flags, uint32_t *out_index)
{
    if (w->err) return w->err;
    if (flags & ~TM_DB_CLIP_FLAGS_KNOWN) return w_fail(w, TM_DB_ERR_ARGUMENT, "unknown clip flags 0x%x", flags);
    if (!c || !isfinite(c->fps) || c->fps <= 0.0f || c->fps > 10000.0f ||
        c->frame_count >= (1u << 24) || c->view_count >= (1u << 12) ||
        c->joint_count >= (1u << 12) || c->root_dim >= (1u << 12))
        return w_fail(w, TM_DB_ERR_CLIP, "clip \"%s\" has a bad frame rate or counts", c && c->name ? c->name : "?");
    if (w->clip_count == w->clip_cap) {
        uint32_t ncap = w->clip_cap ? w->clip_cap * 2 : 16;
        tm_db_clip_rec_t *nc = realloc(w->clips, ncap * sizeof *nc);
        if (!nc) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for clip records");
        w->clips = nc;
        w->clip_cap = ncap;
    }
    tm_db_clip_rec_t r;
    memset(&r, 0, sizeof r);
    if (str_intern(w, c->name, &r.name) || str_intern(w, c->label, &r.label))
        return w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
    r.fps = c->fps;
    r.flags = flags;
    r.frame_count = c->frame_count;
    r.view_count = c->view_count;
    r.joint_count = c->joint_count;
    r.root_dim = c->root_dim;
    struct { const float *p; uint64_t n; uint64_t *off; } a[] = {
        { c->joints, (uint64_t)c->frame_count * c->view_count * c->joint_count * 2, &r.joints_offset },
        { c->bones, c->joint_count, &r.bones_offset },
        { c->root, (uint64_t)c->frame_count * c->root_dim, &r.root_offset },
        { c->view_yaw, c->view_count, &r.views_offset },
    };
    for (int k = 0; k < 4; k++) {
        if (a[k].n && !a[k].p) return w_fail(w, TM_DB_ERR_CLIP, "clip \"%s\" lacks an array", c->name ? c->name : "?");
        if (a[k].n && !all_finite(a[k].p, a[k].n))
            return w_fail(w, TM_DB_ERR_VALUE, "clip \"%s\" holds a value that is not a number", c->name ? c->name : "?");
        *a[k].off = w->clip_data_size;
        if (tmp_write(w->clip_data, a[k].p, a[k].n * 4))
            return w_fail(w, TM_DB_ERR_WRITE, "the clip data cannot be written (%s)", strerror(errno));
        w->clip_data_size += a[k].n * 4;
    }
    w->clips[w->clip_count] = r;
    if (out_index) *out_index = w->clip_count;
    w->clip_count++;
    return TM_DB_OK;
}

tm_db_err_t tm_db_writer_add_image(tm_db_writer_t *w, const tm_db_image_in_t *img,
                                   const uint8_t *darkness,
                                   const tm_db_patch_t *patches, uint32_t patch_count,
                                   uint32_t *out_id)
{
    if (w->err) return w->err;
    if (!img || !darkness || (patch_count && !patches))
        return w_fail(w, TM_DB_ERR_ARGUMENT, "an image was added without its data");
    if (w->image_count >= TM_DB_MAX_IMAGES)
        return w_fail(w, TM_DB_ERR_IMAGE, "more than %u images", TM_DB_MAX_IMAGES);
    if (img->mirrored > 1 || img->pose_known > 1 || img->view > 0xffff ||
        (img->clip != TM_DB_NO_CLIP && img->clip >= w->clip_count))
        return w_fail(w, TM_DB_ERR_IMAGE, "image \"%s\" has a field out of range", img->source ? img->source : "?");
    if (img->pose_known && !all_finite(&img->pose[0][0], 2 * TM_DB_POSE_JOINTS))
        return w_fail(w, TM_DB_ERR_VALUE, "image \"%s\"'s pose is not a number", img->source ? img->source : "?");
    uint32_t id = w->image_count;
    uint8_t used[TM_BICE_DB_GRID * TM_BICE_DB_GRID] = { 0 };
    uint32_t kept = 0;
    uint32_t fwd[TM_DB_PATCHES_PER_IMAGE][TM_MINHASH_N];
    memset(fwd, 0xff, sizeof fwd);          /* TM_MINHASH_EMPTY: not indexed */
    for (uint32_t p = 0; p < patch_count; p++) {
        const tm_db_patch_t *pt = &patches[p];
        if (pt->px >= TM_BICE_DB_GRID || pt->py >= TM_BICE_DB_GRID || used[pt->py * TM_BICE_DB_GRID + pt->px])
            return w_fail(w, TM_DB_ERR_ARGUMENT, "image \"%s\" has a repeated or out-of-grid patch", img->source ? img->source : "?");
        used[pt->py * TM_BICE_DB_GRID + pt->px] = 1;
        if (pt->sketch[0] == TM_MINHASH_EMPTY) continue;   /* empty descriptor: not indexed */
        uint32_t posting = tm_db_posting_make(id, pt->px, pt->py);
        for (int t = 0; t < TM_MINHASH_N; t++) {
            if (pt->sketch[t] >= SKETCH_VALUE_LIMIT)
                return w_fail(w, TM_DB_ERR_ARGUMENT, "a sketch value is out of range");
            if (w->buf_len[t] >= w->run_pairs && run_flush(w, t))
                return w->err;
            w->buf[t][w->buf_len[t]++] = (uint64_t)pt->sketch[t] << 32 | posting;
        }
        memcpy(fwd[pt->py * TM_BICE_DB_GRID + pt->px], pt->sketch, sizeof fwd[0]);
        kept++;
    }
    uint8_t *rle = w->rle;
    size_t rle_len = tm_db_rle4_encode(darkness, rle, sizeof w->rle);
    if (rle_len > sizeof w->rle) return w_fail(w, TM_DB_ERR_EDGES, "an edge image does not compress");
    if (w->edges_size + rle_len > UINT32_MAX)
        return w_fail(w, TM_DB_ERR_EDGES, "the edge images exceed 4 GiB");
    tm_db_image_rec_t r;
    memset(&r, 0, sizeof r);
    if (str_intern(w, img->source, &r.source)) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
    r.clip = img->clip;
    r.frame = img->frame;
    r.view = (uint16_t)img->view;
    r.mirrored = (uint8_t)img->mirrored;
    r.pose_known = (uint8_t)img->pose_known;
    r.edge_offset = (uint32_t)w->edges_size;
    r.edge_size = (uint32_t)rle_len;
    r.patch_count = kept;
    if (img->pose_known) memcpy(r.pose, img->pose, sizeof r.pose);
    if (tmp_write(w->edges, rle, rle_len) || tmp_write(w->images, &r, sizeof r) ||
        tmp_write(w->patches, fwd, sizeof fwd))
        return w_fail(w, TM_DB_ERR_WRITE, "the image data cannot be written (%s)", strerror(errno));
    w->edges_size += rle_len;
    w->patch_total += kept;
    w->image_count++;
    if (out_id) *out_id = id;
    return TM_DB_OK;
}

typedef struct {
    uint32_t from, to;
} str_map_t;

static int str_map_find(const str_map_t *m, size_t n, uint32_t from, uint32_t *to)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (m[mid].from == from) { *to = m[mid].to; return 1; }
        if (m[mid].from < from) lo = mid + 1; else hi = mid;
    }
    return 0;
}

/* New offset of a string of src (offsets that are not a string start —
 * legal, they name a suffix — are interned on their own). */
static int str_remap(tm_db_writer_t *w, const tm_db_t *src, const str_map_t *m, size_t n,
                     uint32_t from, uint32_t *to)
{
    if (str_map_find(m, n, from, to)) return 0;
    return str_intern(w, src->strings + from, to);
}

tm_db_err_t tm_db_writer_append_db(tm_db_writer_t *w, const tm_db_t *src, int share_clips)
{
    if (w->err) return w->err;
    if (!src || !src->header) return w_fail(w, TM_DB_ERR_ARGUMENT, "no database to append");
    const tm_db_header_t *h = src->header;
    if (h->fps != w->params.fps)
        return w_fail(w, TM_DB_ERR_ARGUMENT, "a shard was built at %u fps, this file at %u", h->fps, w->params.fps);
    if (h->view_count != w->view_count ||
        (w->view_count && memcmp(src->views, w->views, w->view_count * sizeof *w->views)))
        return w_fail(w, TM_DB_ERR_ARGUMENT, "a shard has other projection views");
    if ((uint64_t)w->image_count + h->image_count > TM_DB_MAX_IMAGES)
        return w_fail(w, TM_DB_ERR_IMAGE, "more than %u images", TM_DB_MAX_IMAGES);
    /* strings, in src's table order (see hintdb.h) */
    size_t ns = 0, cap = 64;
    str_map_t *map = malloc(cap * sizeof *map);
    if (!map) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
    for (uint64_t off = 1; off < src->sec_strings->size;) {
        const char *s = src->strings + off;
        size_t len = strlen(s);
        if (ns == cap) {
            str_map_t *nm = realloc(map, (cap *= 2) * sizeof *map);
            if (!nm) { free(map); return w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings"); }
            map = nm;
        }
        map[ns].from = (uint32_t)off;
        if (str_intern(w, s, &map[ns].to)) { free(map); return w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings"); }
        ns++;
        off += len + 1;
    }
    tm_db_err_t e = TM_DB_OK;
    /* clips */
    uint32_t clip_base = w->clip_count;
    if (share_clips) {
        clip_base = 0;
        if (h->clip_count != w->clip_count)
            e = w_fail(w, TM_DB_ERR_CLIP, "a shard has %u clips and the first one %u", h->clip_count, w->clip_count);
        for (uint32_t c = 0; c < h->clip_count && !e; c++) {
            const tm_db_clip_rec_t *a = &src->clips[c], *b = &w->clips[c];
            uint32_t name, label;
            if (str_remap(w, src, map, ns, a->name, &name) || str_remap(w, src, map, ns, a->label, &label)) {
                e = w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
                break;
            }
            if (name != b->name || label != b->label || a->frame_count != b->frame_count ||
                a->view_count != b->view_count || a->flags != b->flags)
                e = w_fail(w, TM_DB_ERR_CLIP, "clip %u differs between shards", c);
        }
    } else {
        for (uint32_t c = 0; c < h->clip_count && !e; c++) {
            tm_db_clip_t cl;
            tm_db_clip_in_t in;
            tm_db_clip_get(src, c, &cl);
            tm_db_clip_to_input(&cl, &in);
            e = tm_db_writer_add_clip_flags(w, &in, src->clips[c].flags, NULL);
        }
    }
    /* images and their edge streams */
    uint32_t image_base = w->image_count;
    for (uint32_t i = 0; i < h->image_count && !e; i++) {
        tm_db_image_rec_t r = src->images[i];
        if (str_remap(w, src, map, ns, r.source, &r.source)) { e = w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings"); break; }
        if (r.clip != TM_DB_NO_CLIP) r.clip += clip_base;
        if (w->edges_size + r.edge_size > UINT32_MAX) { e = w_fail(w, TM_DB_ERR_EDGES, "the edge images exceed 4 GiB"); break; }
        const uint8_t *stream = src->edges + r.edge_offset;
        r.edge_offset = (uint32_t)w->edges_size;
        if (tmp_write(w->edges, stream, r.edge_size) || tmp_write(w->images, &r, sizeof r) ||
            tmp_write(w->patches, (const uint8_t *)src->patch_sketches + (size_t)i * TM_DB_PATCH_SKETCH_BYTES,
                      TM_DB_PATCH_SKETCH_BYTES)) {
            e = w_fail(w, TM_DB_ERR_WRITE, "the image data cannot be written (%s)", strerror(errno));
            break;
        }
        w->edges_size += r.edge_size;
        w->image_count++;
    }
    free(map);
    if (e) return e;
    /* postings: each of src's tables is sorted, so it is one run here */
    for (int t = 0; t < TM_MINHASH_N; t++) {
        if (run_flush(w, t)) return w->err;
        const tm_db_table_t *tb = &src->tables[t];
        uint64_t chunk[1024];
        uint32_t fill = 0;
        for (uint32_t k = 0; k < tb->key_count; k++)
            for (uint32_t p = tb->starts[k]; p < tb->starts[k + 1]; p++) {
                chunk[fill++] = (uint64_t)tb->keys[k] << 32 | (tb->postings[p] + image_base * TM_DB_PATCHES_PER_IMAGE);
                if (fill == 1024) {
                    if (tmp_write(w->pairs[t], chunk, sizeof chunk))
                        return w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno));
                    fill = 0;
                }
            }
        if (tmp_write(w->pairs[t], chunk, fill * sizeof *chunk))
            return w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno));
        if (tb->posting_count && run_record(w, t, tb->posting_count)) return w->err;
    }
    w->patch_total += src->tables[0].posting_count;
    return TM_DB_OK;
}

/* Output stream that tracks position and the current section's CRC. */
typedef struct {
    FILE *f;
    uint64_t pos;
    uLong crc;
    int failed;
} out_stream_t;

static void out_write(out_stream_t *o, const void *p, size_t n)
{
    if (!n || o->failed) return;
    if (fwrite(p, 1, n, o->f) != n) { o->failed = 1; return; }
    o->crc = crc32_z(o->crc, p, n);
    o->pos += n;
}

static void out_begin(out_stream_t *o, tm_db_section_t *s, uint32_t kind, uint32_t index)
{
    static const uint8_t zeros[TM_DB_ALIGN];
    uint64_t pad = align_up(o->pos) - o->pos;
    if (pad && !o->failed) {
        if (fwrite(zeros, 1, pad, o->f) != pad) o->failed = 1;
        o->pos += pad;
    }
    memset(s, 0, sizeof *s);
    s->kind = kind;
    s->index = index;
    s->offset = o->pos;
    o->crc = crc32(0L, Z_NULL, 0);
}

static void out_end(out_stream_t *o, tm_db_section_t *s)
{
    s->size = o->pos - s->offset;
    s->crc = (uint32_t)o->crc;
}

static void out_copy(out_stream_t *o, FILE *src, uint64_t size)
{
    uint8_t buf[65536];
    if (fflush(src) || fseek(src, 0, SEEK_SET)) { o->failed = 1; return; }
    while (size && !o->failed) {
        size_t n = size < sizeof buf ? (size_t)size : sizeof buf;
        if (fread(buf, 1, n, src) != n) { o->failed = 1; return; }
        out_write(o, buf, n);
        size -= n;
    }
}

/* A cursor over one sorted run: the in-memory buffer, or a stretch of the
 * table's temporary file read TM_DB_WRITER_READ pairs at a time. */
typedef struct {
    int fd;                       /* -1: the run is buf itself             */
    uint64_t pos, left;           /* file offset and pairs not yet read    */
    uint64_t *buf;
    uint32_t n, i;                /* pairs in buf, next one                */
} run_cursor_t;

static int cursor_fill(run_cursor_t *c)
{
    if (c->i < c->n) return 1;
    if (c->fd < 0 || c->left == 0) return 0;
    uint32_t want = c->left < TM_DB_WRITER_READ ? (uint32_t)c->left : TM_DB_WRITER_READ;
    size_t bytes = (size_t)want * sizeof *c->buf;
    if (pread(c->fd, c->buf, bytes, (off_t)c->pos) != (ssize_t)bytes) return -1;
    c->pos += bytes;
    c->left -= want;
    c->n = want;
    c->i = 0;
    return 1;
}

/* Binary min-heap of cursor indices ordered by their current pair. */
static void heap_down(uint32_t *h, uint32_t n, uint32_t i, const run_cursor_t *c)
{
    for (;;) {
        uint32_t l = 2 * i + 1, m = i;
        if (l < n && c[h[l]].buf[c[h[l]].i] < c[h[m]].buf[c[h[m]].i]) m = l;
        if (l + 1 < n && c[h[l + 1]].buf[c[h[l + 1]].i] < c[h[m]].buf[c[h[m]].i]) m = l + 1;
        if (m == i) return;
        uint32_t tmp = h[i]; h[i] = h[m]; h[m] = tmp;
        i = m;
    }
}

static void scratch_reset(FILE *f)
{
    fflush(f);
    rewind(f);
    if (ftruncate(fileno(f), 0) != 0) { /* only a size hint: rewrites overwrite */ }
}

/* One sketch table (FORMAT.md §5.8): k-way merge of its sorted runs into
 * keys, range starts and postings (three scratch files, since the section
 * needs the key count and the directory before the keys), then header,
 * directory, keys, starts, postings.  Memory: one read buffer per run. */
static tm_db_err_t table_write(tm_db_writer_t *w, out_stream_t *o, int t, tm_db_section_t *s,
                               FILE *scratch[3])
{
    uint32_t runs = w->run_count[t];
    qsort(w->buf[t], w->buf_len[t], sizeof *w->buf[t], cmp_u64);
    run_cursor_t *cur = calloc((size_t)runs + 1, sizeof *cur);
    uint32_t *heap = calloc((size_t)runs + 1, sizeof *heap);
    tm_db_err_t e = TM_DB_OK;
    if (!cur || !heap) { e = w_fail(w, TM_DB_ERR_NOMEM, "no memory to merge sketch table %d", t); goto done; }
    if (fflush(w->pairs[t])) { e = w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back"); goto done; }
    uint64_t pos = 0;
    for (uint32_t r = 0; r < runs; r++) {
        cur[r].fd = fileno(w->pairs[t]);
        cur[r].pos = pos;
        cur[r].left = w->run_len[t][r];
        pos += w->run_len[t][r] * sizeof(uint64_t);
        if (!(cur[r].buf = malloc(TM_DB_WRITER_READ * sizeof(uint64_t)))) {
            e = w_fail(w, TM_DB_ERR_NOMEM, "no memory to merge sketch table %d", t);
            goto done;
        }
    }
    cur[runs].fd = -1;
    cur[runs].buf = w->buf[t];
    cur[runs].n = w->buf_len[t];
    uint32_t hn = 0;
    for (uint32_t r = 0; r <= runs; r++) {
        int got = cursor_fill(&cur[r]);
        if (got < 0) { e = w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back"); goto done; }
        if (got) heap[hn++] = r;
    }
    for (uint32_t i = hn / 2; i-- > 0;) heap_down(heap, hn, i, cur);
    for (int k = 0; k < 3; k++) scratch_reset(scratch[k]);
    uint64_t n = 0;
    uint32_t keys = 0, prev = 0;
    int failed = 0;
    while (hn) {
        run_cursor_t *c = &cur[heap[0]];
        uint64_t v = c->buf[c->i++];
        uint32_t key = (uint32_t)(v >> 32), posting = (uint32_t)v;
        if (n == 0 || key != prev) {
            uint32_t start = (uint32_t)n;
            failed |= tmp_write(scratch[0], &key, 4) | tmp_write(scratch[1], &start, 4);
            keys++;
            prev = key;
        }
        failed |= tmp_write(scratch[2], &posting, 4);
        n++;
        int got = cursor_fill(c);
        if (got < 0) { e = w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back"); goto done; }
        if (!got) heap[0] = heap[--hn];
        if (hn) heap_down(heap, hn, 0, cur);
    }
    uint32_t end = (uint32_t)n;
    failed |= tmp_write(scratch[1], &end, 4);
    if (failed) { e = w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno)); goto done; }
    if (n != w->patch_total) { e = w_fail(w, TM_DB_ERR_COUNT, "sketch table %d lost postings", t); goto done; }
    /* about 8 keys per directory bucket: a short binary search after it */
    uint32_t dbits = 0;
    while (dbits < TM_DB_MAX_DIR_BITS && ((uint64_t)8 << dbits) < keys) dbits++;
    out_begin(o, s, TM_DB_SEC_SKETCH, (uint32_t)t);
    uint32_t hdr[4] = { (uint32_t)t, keys, (uint32_t)n, dbits };
    out_write(o, hdr, sizeof hdr);
    /* directory: dir[b] = first key whose top bits are ≥ b */
    if (fflush(scratch[0]) || fseek(scratch[0], 0, SEEK_SET)) o->failed = 1;
    uint32_t nb = 1u << dbits, b = 0;
    for (uint32_t k = 0; k < keys && !o->failed; k++) {
        uint32_t key;
        if (fread(&key, 4, 1, scratch[0]) != 1) { o->failed = 1; break; }
        uint32_t bucket = key >> (SKETCH_KEY_BITS - dbits);
        for (; b <= bucket; b++) out_write(o, &k, 4);
    }
    for (; b <= nb; b++) out_write(o, &keys, 4);
    out_copy(o, scratch[0], (uint64_t)keys * 4);
    out_copy(o, scratch[1], ((uint64_t)keys + 1) * 4);
    out_copy(o, scratch[2], n * 4);
    out_end(o, s);
done:
    if (cur)
        for (uint32_t r = 0; r < runs; r++) free(cur[r].buf);
    free(cur);
    free(heap);
    return e;
}

tm_db_err_t tm_db_writer_finish(tm_db_writer_t *w, char *msg, size_t msg_len)
{
    tm_db_err_t e = w->err;
    FILE *f = NULL;
    if (e == TM_DB_OK && w->patch_total > UINT32_MAX)
        e = w_fail(w, TM_DB_ERR_COUNT, "more than 2^32 patches");
    if (e == TM_DB_OK && !(f = fopen(w->tmp_path, "wb")))
        e = w_fail(w, TM_DB_ERR_WRITE, "%s", strerror(errno));
    if (e == TM_DB_OK) {
        tm_db_section_t sec[TM_DB_MAX_SECTIONS];
        uint32_t count = 8 + TM_MINHASH_N;
        out_stream_t o = { f, 0, 0, 0 };
        static const uint8_t zeros[TM_DB_HEADER_SIZE + TM_DB_MAX_SECTIONS * TM_DB_SECTION_ENTRY];
        size_t head = TM_DB_HEADER_SIZE + count * TM_DB_SECTION_ENTRY;
        if (fwrite(zeros, 1, head, f) != head) o.failed = 1;
        o.pos = head;

        out_begin(&o, &sec[0], TM_DB_SEC_VIEWS, 0);
        out_write(&o, w->views, (size_t)w->view_count * 4);
        out_end(&o, &sec[0]);

        out_begin(&o, &sec[1], TM_DB_SEC_SKELETON, 0);
        uint32_t sk[2] = { w->joint_count, 0 };
        out_write(&o, sk, sizeof sk);
        out_write(&o, w->joints, (size_t)w->joint_count * 8);
        out_end(&o, &sec[1]);

        /* the table must also end with NUL: it does, every string carries one */
        out_begin(&o, &sec[2], TM_DB_SEC_STRINGS, 0);
        out_write(&o, w->str, w->str_len);
        out_end(&o, &sec[2]);

        out_begin(&o, &sec[3], TM_DB_SEC_IMAGES, 0);
        out_copy(&o, w->images, (uint64_t)w->image_count * TM_DB_IMAGE_RECORD);
        out_end(&o, &sec[3]);

        out_begin(&o, &sec[4], TM_DB_SEC_CLIPS, 0);
        out_write(&o, w->clips, (size_t)w->clip_count * TM_DB_CLIP_RECORD);
        out_end(&o, &sec[4]);

        out_begin(&o, &sec[5], TM_DB_SEC_CLIP_DATA, 0);
        out_copy(&o, w->clip_data, w->clip_data_size);
        out_end(&o, &sec[5]);

        out_begin(&o, &sec[6], TM_DB_SEC_EDGES, 0);
        out_copy(&o, w->edges, w->edges_size);
        out_end(&o, &sec[6]);

        FILE *scratch[3] = { tmpfile(), tmpfile(), tmpfile() };
        if (!scratch[0] || !scratch[1] || !scratch[2])
            e = w_fail(w, TM_DB_ERR_WRITE, "temporary files cannot be created (%s)", strerror(errno));
        for (int t = 0; t < TM_MINHASH_N && e == TM_DB_OK; t++)
            e = table_write(w, &o, t, &sec[7 + t], scratch);
        for (int k = 0; k < 3; k++)
            if (scratch[k]) fclose(scratch[k]);

        out_begin(&o, &sec[7 + TM_MINHASH_N], TM_DB_SEC_PATCHES, 0);
        out_copy(&o, w->patches, (uint64_t)w->image_count * TM_DB_PATCH_SKETCH_BYTES);
        out_end(&o, &sec[7 + TM_MINHASH_N]);

        if (e == TM_DB_OK) {
            tm_db_header_t h;
            memset(&h, 0, sizeof h);
            memcpy(h.magic, TM_DB_MAGIC, 8);
            h.version = TM_DB_VERSION;
            h.byte_order = TM_DB_BYTE_ORDER;
            h.header_size = TM_DB_HEADER_SIZE;
            h.section_count = count;
            h.file_size = o.pos;
            h.desc_variant = TM_BICE_ORIENT_BLUR;
            h.image_size = TM_EDGE_SIZE;
            h.patch_size = TM_BICE_PATCH;
            h.db_stride = TM_BICE_DB_STRIDE;
            h.query_stride = TM_BICE_QUERY_STRIDE;
            h.sketch_n = TM_MINHASH_N;
            h.sketch_k = TM_MINHASH_K;
            h.desc_bits = TM_BICE_BITS;
            h.desc_across = TM_BICE_ACROSS;
            h.desc_along = TM_BICE_ALONG;
            h.desc_orient = TM_BICE_ORIENT;
            h.desc_set_bits = TM_BICE_SET_BITS;
            h.blank_db_permille = TM_BICE_BLANK_DB_PERMILLE;
            h.blank_query_permille = TM_BICE_BLANK_QUERY_PERMILLE;
            h.fps = w->params.fps;
            h.view_count = w->view_count;
            h.joint_count = TM_DB_POSE_JOINTS;
            h.image_count = w->image_count;
            h.clip_count = w->clip_count;
            h.minhash_seed = TM_MINHASH_SEED;
            h.edge_format = TM_DB_EDGE_RLE4;
            uLong crc = crc32(0L, Z_NULL, 0);
            crc = crc32(crc, (const Bytef *)&h, sizeof h);
            crc = crc32(crc, (const Bytef *)sec, count * TM_DB_SECTION_ENTRY);
            h.header_crc = (uint32_t)crc;
            if (fseek(f, 0, SEEK_SET) || fwrite(&h, sizeof h, 1, f) != 1 ||
                fwrite(sec, TM_DB_SECTION_ENTRY, count, f) != count)
                o.failed = 1;
        }
        if (fclose(f) != 0) o.failed = 1;
        f = NULL;
        if (e == TM_DB_OK && o.failed)
            e = w_fail(w, TM_DB_ERR_WRITE, "writing failed (%s); is the disk full?", strerror(errno));
        if (e == TM_DB_OK && rename(w->tmp_path, w->path) != 0)
            e = w_fail(w, TM_DB_ERR_WRITE, "%s", strerror(errno));
    }
    if (f) fclose(f);
    if (e != TM_DB_OK) remove(w->tmp_path);
    if (msg && msg_len) snprintf(msg, msg_len, "%s", e == TM_DB_OK ? "" : w->message);
    writer_free(w);
    return e;
}

void tm_db_writer_abort(tm_db_writer_t *w)
{
    if (!w) return;
    remove(w->tmp_path);
    writer_free(w);
}
