/* hintdb.c — the hint database loader (hintdb.h, db-builder/FORMAT.md,
 * design §5): maps the file and validates everything before the first use
 * (header, section table, CRCs, records, tables, postings, edge streams,
 * floats), leaving one sentence and an error code on failure.  It does not
 * allocate; the system calls go through tm_db_ops_t so tests can fail them.
 * The accessors are in hintdb_access.c, the edge and posting codecs and the database
 * side of the descriptor in hintdb_codec.c, the writer in io/hintdb_writer.c.
 *
 * Depends on hintdb_internal.h, zlib (crc32), POSIX open/fstat/mmap. */
#include "hintdb_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include <zlib.h>

_Static_assert(sizeof(tm_db_header_t) == TM_DB_HEADER_SIZE, "header layout");
_Static_assert(sizeof(tm_db_section_t) == TM_DB_SECTION_ENTRY, "section layout");
_Static_assert(sizeof(tm_db_image_rec_t) == TM_DB_IMAGE_RECORD, "image layout");
_Static_assert(sizeof(tm_db_clip_rec_t) == TM_DB_CLIP_RECORD, "clip layout");
_Static_assert(TM_BICE_DB_GRID <= 16, "posting packs patch x, y in 4 bits");

const char *tm_db_status_name(tm_db_status_t e)
{
    static const char *const names[] = {
#define TM_DB_X(name, text) #name,
        TM_DB_ERR_LIST(TM_DB_X)
#undef TM_DB_X
    };
    return (unsigned)e < TM_DB_ERR_COUNT_ ? names[e] : "TM_DB_ERR_?";
}

const char *tm_db_status_text(tm_db_status_t e)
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

/* ---- loader -------------------------------------------------------------- */

static int sys_open(const char *path, int flags) { return open(path, flags); }

const tm_db_ops_t tm_db_ops_default = {
    sys_open, fstat, mmap, munmap, close,
};

/* Records the failure as one sentence: "<file> <what>: <detail>." */
static tm_db_status_t db_fail(tm_db_t *db, const char *name, tm_db_status_t e,
                           const char *fmt, ...)
{
    char detail[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(detail, sizeof detail, fmt, ap);
    va_end(ap);
    db->err = e;
    snprintf(db->message, sizeof db->message, "%.200s %s: %s.", name, tm_db_status_text(e), detail);
    return e;
}

/* The bytes of a section, bounds already checked. */
static const uint8_t *sec_data(const tm_db_t *db, const tm_db_section_t *s)
{
    return db->map + s->offset;
}

static int string_ok(const tm_db_t *db, uint32_t off)
{
    /* the table starts and ends with NUL, so any offset inside it names a
     * NUL-terminated string */
    return off < db->sec_strings->size;
}

static tm_db_status_t check_header(tm_db_t *db, const char *name)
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
        { "edge format", h->edge_format, TM_DB_EDGE_RUNS },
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

static tm_db_status_t check_sections(tm_db_t *db, const char *name)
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
static tm_db_status_t check_records(tm_db_t *db, const char *name, const tm_db_section_t *s,
                                 uint64_t count, uint64_t size, const char *records)
{
    if (s->size == count * size) return TM_DB_OK;
    return db_fail(db, name, TM_DB_ERR_COUNT, "the %s section holds %llu bytes for %llu %s",
                   tm_db_section_name(s->kind), (unsigned long long)s->size,
                   (unsigned long long)count, records);
}

static tm_db_status_t check_small_sections(tm_db_t *db, const char *name)
{
    const tm_db_header_t *h = db->header;
    /* strings */
    const tm_db_section_t *s = db->sec_strings;
    db->strings = (const char *)sec_data(db, s);
    if (s->size == 0 || db->strings[0] != 0 || db->strings[s->size - 1] != 0)
        return db_fail(db, name, TM_DB_ERR_STRING, "the string table does not start and end with NUL");
    /* views */
    s = db->sec_views;
    tm_db_status_t e = check_records(db, name, s, h->view_count, 4, "views");
    if (e) return e;
    db->views = (const float *)sec_data(db, s);
    float bad;
    if (!all_within(db->views, h->view_count, -TM_DB_MAX_YAW, TM_DB_MAX_YAW, &bad))
        return db_fail(db, name, TM_DB_ERR_VALUE, "a view angle is %g, not a number of degrees within ±%g",
                       (double)bad, (double)TM_DB_MAX_YAW);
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

static tm_db_status_t check_clips(tm_db_t *db, const char *name)
{
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_clips;
    tm_db_status_t e = check_records(db, name, s, h->clip_count, TM_DB_CLIP_RECORD, "clips");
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
        struct { uint64_t off, n; const char *what; float lo, hi; const char *unit; } a[] = {
            { r->joints_offset, (uint64_t)r->frame_count * r->view_count * r->joint_count * 2, "joints",
              -TM_DB_MAX_LENGTH, TM_DB_MAX_LENGTH, "metres" },
            { r->bones_offset, r->joint_count, "bone lengths", 0.0f, TM_DB_MAX_LENGTH, "metres" },
            { r->root_offset, (uint64_t)r->frame_count * r->root_dim, "root trajectory",
              -TM_DB_MAX_TRAVEL, TM_DB_MAX_TRAVEL, "metres" },
            { r->views_offset, r->view_count, "view angles", -TM_DB_MAX_YAW, TM_DB_MAX_YAW, "degrees" },
        };
        for (int k = 0; k < 4; k++) {
            if (a[k].off % 4 || a[k].off > data_size || a[k].n * 4 > data_size - a[k].off)
                return db_fail(db, name, TM_DB_ERR_CLIP, "clip %u's %s lie outside the clip data", c, a[k].what);
            float bad;
            if (!all_within((const float *)(db->clip_data + a[k].off), a[k].n, a[k].lo, a[k].hi, &bad))
                return db_fail(db, name, TM_DB_ERR_VALUE, "clip %u's %s hold the value %g, outside [%g, %g] %s",
                               c, a[k].what, (double)bad, (double)a[k].lo, (double)a[k].hi, a[k].unit);
        }
        /* the distinct labels, in clip order (labels are interned: equal
         * labels share one offset); linear in the clips */
        uint32_t l = 0;
        while (l < db->label_count && db->clips[db->label_clip[l]].label != r->label) l++;
        if (l == db->label_count && r->label != 0) {
            if (db->label_count == TM_DB_MAX_LABELS)
                return db_fail(db, name, TM_DB_ERR_CLIP, "its clips have more than %u different motion labels",
                               TM_DB_MAX_LABELS);
            db->label_clip[db->label_count++] = c;
        }
    }
    return TM_DB_OK;
}

static tm_db_status_t check_images(tm_db_t *db, const char *name, uint64_t *patch_total)
{
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_images;
    tm_db_status_t e = check_records(db, name, s, h->image_count, TM_DB_IMAGE_RECORD, "images");
    if (e) return e;
    db->images = (const tm_db_image_rec_t *)sec_data(db, s);
    db->edges = sec_data(db, db->sec_edges);
    /* the edge images' dictionary of run patterns, then their streams */
    uint64_t edges_size = db->sec_edges->size, total = 0;
    uint32_t dict_count = edges_size >= TM_DB_EDGE_HEAD ? ((const uint32_t *)db->edges)[0] : 0;
    uint64_t streams = TM_DB_EDGE_HEAD + (uint64_t)dict_count * TM_DB_EDGE_PATTERN;
    if (edges_size < TM_DB_EDGE_HEAD || dict_count > TM_DB_EDGE_DICT_MAX || streams > edges_size ||
        ((const uint32_t *)db->edges)[1] != 0 || tm_db_edge_dict_check(db->edges + TM_DB_EDGE_HEAD, dict_count))
        return db_fail(db, name, TM_DB_ERR_EDGES, "its edge images' dictionary is damaged");
    db->edge_dict = db->edges + TM_DB_EDGE_HEAD;
    db->edge_dict_count = dict_count;
    for (uint32_t i = 0; i < h->image_count; i++) {
        const tm_db_image_rec_t *r = &db->images[i];
        if (!string_ok(db, r->source))
            return db_fail(db, name, TM_DB_ERR_STRING, "image %u's source is outside the string table", i);
        if (r->clip != TM_DB_NO_CLIP && r->clip >= h->clip_count)
            return db_fail(db, name, TM_DB_ERR_IMAGE, "image %u names clip %u of %u", i, r->clip, h->clip_count);
        if ((h->view_count ? r->view >= h->view_count : r->view != 0) || r->mirrored > 1 ||
            r->pose_known > 1 || r->patch_first != total ||
            r->patch_count > TM_BICE_DB_GRID * TM_BICE_DB_GRID)
            return db_fail(db, name, TM_DB_ERR_IMAGE, "image %u has a field out of range", i);
        float bad;
        if (r->pose_known && !all_within(&r->pose[0][0], 2 * TM_DB_POSE_JOINTS, TM_DB_POSE_MIN, TM_DB_POSE_MAX, &bad))
            return db_fail(db, name, TM_DB_ERR_VALUE, "image %u's pose has the value %g, outside [%g, %g] pixels",
                           i, (double)bad, (double)TM_DB_POSE_MIN, (double)TM_DB_POSE_MAX);
        if (r->edge_offset < streams || r->edge_offset > edges_size || r->edge_size > edges_size - r->edge_offset ||
            tm_db_edges_decode(db->edge_dict, dict_count, db->edges + r->edge_offset, r->edge_size, NULL) != 0)
            return db_fail(db, name, TM_DB_ERR_EDGES, "image %u's edge image is damaged", i);
        total += r->patch_count;
    }
    *patch_total = total;
    return TM_DB_OK;
}

static tm_db_status_t check_tables(tm_db_t *db, const char *name, uint64_t patch_total)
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
        /* header, directory, keys, starts, offsets, then the lists */
        uint64_t words = 4 + ((uint64_t)1 << dbits) + 1 + (uint64_t)keys + 2 * ((uint64_t)keys + 1);
        if (keys > TM_DB_MAX_KEYS || s->size < words * 4 ||
            ((const uint32_t *)sec_data(db, s))[words - 1] != s->size - words * 4)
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
        tb->offs = tb->starts + keys + 1;
        tb->stream = (const uint8_t *)(w + words);
        /* keys strictly increasing sketch values; every key has postings */
        for (uint32_t k = 0; k < keys; k++) {
            if (tb->keys[k] >= SKETCH_VALUE_LIMIT || (k && tb->keys[k] <= tb->keys[k - 1]))
                return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's keys are not sorted sketch values", t);
            if (tb->starts[k + 1] <= tb->starts[k] || tb->offs[k + 1] <= tb->offs[k])
                return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's posting ranges are not increasing", t);
        }
        if (tb->starts[0] != 0 || tb->starts[keys] != posts || tb->offs[0] != 0)
            return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's posting ranges do not cover its postings", t);
        /* directory: dir[b] = first key whose top dir_bits bits are ≥ b */
        uint32_t nb = 1u << dbits, k = 0;
        for (uint32_t b = 0; b <= nb; b++) {
            while (k < keys && (tb->keys[k] >> (SKETCH_KEY_BITS - dbits)) < b) k++;
            if (tb->dir[b] != (b == nb ? keys : k))
                return db_fail(db, name, TM_DB_ERR_TABLE, "sketch table %u's directory is inconsistent", t);
        }
        /* every list: its count of gaps in exactly its bytes, increasing,
         * inside the patch grid of the images */
        for (uint32_t k2 = 0; k2 < keys; k2++) {
            uint32_t bad;
            if (tm_db_postings_check(tb->stream + tb->offs[k2], tb->offs[k2 + 1] - tb->offs[k2],
                                     tb->starts[k2 + 1] - tb->starts[k2], h->image_count * TM_DB_PATCHES_PER_IMAGE, &bad))
                return db_fail(db, name, TM_DB_ERR_POSTING,
                               "sketch table %u has a damaged posting list, or posting 0x%08x (image count %u, grid %d)",
                               t, bad, h->image_count, TM_BICE_DB_GRID);
        }
    }
    return TM_DB_OK;
}

/* The patch sketches (FORMAT.md §5.9): the indexed patches of all images
 * in image order (each image's patch_first and patch_count, checked with
 * the images), every one its 20 key indices, each inside its table's
 * keys, and its position, increasing within its image.  That they agree
 * with the sketch tables is the writer's promise; a file that breaks it
 * gives poorer hints, never a read outside the mapping. */
static tm_db_status_t check_patches(tm_db_t *db, const char *name, uint64_t patch_total)
{
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_patches;
    const uint32_t *w = (const uint32_t *)sec_data(db, s);
    if (s->size < TM_DB_PATCH_HEAD || w[0] != patch_total || w[1] != 0 ||
        s->size != TM_DB_PATCH_HEAD + patch_total * TM_DB_PATCH_BYTES)
        return db_fail(db, name, TM_DB_ERR_COUNT, "its patch sketches hold %llu bytes for %llu indexed patches",
                       (unsigned long long)s->size, (unsigned long long)patch_total);
    const uint16_t *keys = (const uint16_t *)(w + 2);
    const uint8_t *pos = (const uint8_t *)(keys + (size_t)patch_total * TM_MINHASH_N);
    for (uint64_t p = 0; p < patch_total; p++)
        for (int t = 0; t < TM_MINHASH_N; t++)
            if (keys[p * TM_MINHASH_N + t] >= db->tables[t].key_count)
                return db_fail(db, name, TM_DB_ERR_TABLE, "its patch %llu has a sketch outside table %d",
                               (unsigned long long)p, t);
    for (uint32_t i = 0; i < h->image_count; i++) {
        const tm_db_image_rec_t *r = &db->images[i];
        for (uint32_t k = 0; k < r->patch_count; k++) {
            uint8_t q = pos[r->patch_first + k];
            if (q >= TM_DB_PATCHES_PER_IMAGE || (k && q <= pos[r->patch_first + k - 1]))
                return db_fail(db, name, TM_DB_ERR_TABLE, "image %u's patch positions are out of order or range", i);
        }
    }
    db->patch_total = (uint32_t)patch_total;
    db->patch_keys = keys;
    db->patch_pos = pos;
    return TM_DB_OK;
}

tm_db_status_t tm_db_open_memory(tm_db_t *db, const char *name, const void *data, size_t size)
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
    tm_db_status_t e;
    uint64_t patch_total = 0;
    if ((e = check_header(db, name)) || (e = check_sections(db, name)) ||
        (e = check_small_sections(db, name)) || (e = check_clips(db, name)) ||
        (e = check_images(db, name, &patch_total)) || (e = check_tables(db, name, patch_total)) ||
        (e = check_patches(db, name, patch_total))) {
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

tm_db_status_t tm_db_open(tm_db_t *db, const char *path, const tm_db_ops_t *ops)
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
    tm_db_status_t e = tm_db_open_memory(db, path, map, size);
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
