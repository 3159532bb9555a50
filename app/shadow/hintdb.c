/* hintdb.c — the hint database loader (hintdb.h, db-builder/FORMAT.md,
 * design §5): maps the file and checks the header, the build parameters
 * and the section table (layout, padding, kinds); the sections themselves
 * (checksums, records, tables, postings, edge streams, floats) are checked
 * by hintdb_verify.c, at once (tm_db_open) or in steps (a lazy open).  A
 * failure leaves one sentence and an error code.  It does not allocate;
 * the system calls go through tm_db_ops_t so tests can fail them.  The
 * accessors are in hintdb_access.c, the edge and posting codecs and the
 * database side of the descriptor in hintdb_codec.c, the writer in
 * io/hintdb_writer.c.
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

tm_db_status_t tm_db_fail(tm_db_t *db, tm_db_status_t e, const char *fmt, ...)
{
    char detail[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(detail, sizeof detail, fmt, ap);
    va_end(ap);
    db->err = e;
    snprintf(db->message, sizeof db->message, "%.200s %s: %s.", db->name, tm_db_status_text(e), detail);
    return e;
}

static tm_db_status_t check_header(tm_db_t *db)
{
    const tm_db_header_t *h = db->header;
    if (h->byte_order != TM_DB_BYTE_ORDER) {
        if (h->byte_order == 0x04030201u)
            return tm_db_fail(db, TM_DB_ERR_BYTE_ORDER,
                           "it was written big-endian and this reader is little-endian");
        return tm_db_fail(db, TM_DB_ERR_HEADER, "the byte-order mark is 0x%08x",
                       h->byte_order);
    }
    if (h->version < TM_DB_VERSION)
        return tm_db_fail(db, TM_DB_ERR_VERSION_OLD,
                       "it is version %u and this app reads version %u; rebuild it with tracemove-db build",
                       h->version, TM_DB_VERSION);
    if (h->version > TM_DB_VERSION)
        return tm_db_fail(db, TM_DB_ERR_VERSION_NEW,
                       "it is version %u and this app reads only version %u; update the app",
                       h->version, TM_DB_VERSION);
    if (h->header_size != TM_DB_HEADER_SIZE)
        return tm_db_fail(db, TM_DB_ERR_HEADER, "the header size is %u, not %u",
                       h->header_size, TM_DB_HEADER_SIZE);
    if (h->file_size != db->size)
        return tm_db_fail(db, h->file_size > db->size ? TM_DB_ERR_TRUNCATED : TM_DB_ERR_HEADER,
                       "the header says %llu bytes and the file has %llu",
                       (unsigned long long)h->file_size, (unsigned long long)db->size);
    if (h->section_count < 8 || h->section_count > TM_DB_MAX_SECTIONS)
        return tm_db_fail(db, TM_DB_ERR_HEADER, "it claims %u sections", h->section_count);
    uint64_t table_end = (uint64_t)TM_DB_HEADER_SIZE + (uint64_t)h->section_count * TM_DB_SECTION_ENTRY;
    if (table_end > db->size)
        return tm_db_fail(db, TM_DB_ERR_TRUNCATED, "the section table runs past the end");
    /* header CRC: header with the CRC field zeroed, then the section table */
    tm_db_header_t copy = *h;
    copy.header_crc = 0;
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, (const Bytef *)&copy, sizeof copy);
    crc = crc32(crc, db->map + TM_DB_HEADER_SIZE, (uInt)(table_end - TM_DB_HEADER_SIZE));
    if ((uint32_t)crc != h->header_crc)
        return tm_db_fail(db, TM_DB_ERR_HEADER_CRC,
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
            return tm_db_fail(db, TM_DB_ERR_PARAMS,
                           "its %s is %llu and this app uses %llu; rebuild it with this version of tracemove-db",
                           p[i].what, (unsigned long long)p[i].file, (unsigned long long)p[i].app);
    if (h->fps == 0 || h->fps > 1000)
        return tm_db_fail(db, TM_DB_ERR_HEADER, "its frame rate is %u", h->fps);
    if (h->view_count > 4096)
        return tm_db_fail(db, TM_DB_ERR_HEADER, "it claims %u views", h->view_count);
    if (h->image_count > TM_DB_MAX_IMAGES)
        return tm_db_fail(db, TM_DB_ERR_HEADER, "it claims %u images", h->image_count);
    if (h->reserved != 0)
        return tm_db_fail(db, TM_DB_ERR_HEADER, "a reserved header field is not zero");
    return TM_DB_OK;
}

static tm_db_status_t check_sections(tm_db_t *db)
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
            return tm_db_fail(db, s->offset % TM_DB_ALIGN ? TM_DB_ERR_SECTION : TM_DB_ERR_SECTION,
                           "section %u (%s) starts at %llu instead of %llu", i, sn,
                           (unsigned long long)s->offset, (unsigned long long)expect);
        if (s->offset > db->size || s->size > db->size - s->offset)
            return tm_db_fail(db, TM_DB_ERR_TRUNCATED,
                           "section %u (%s) runs past the end of the file", i, sn);
        for (uint64_t b = pos; b < s->offset; b++)
            if (db->map[b] != 0)
                return tm_db_fail(db, TM_DB_ERR_SECTION, "the padding before section %u is not zero", i);
        pos = s->offset + s->size;
        if (s->flags & ~TM_DB_SECTION_FLAG_OPTIONAL)
            return tm_db_fail(db, TM_DB_ERR_SECTION, "section %u has unknown flags", i);
        if (s->kind == 0 || s->kind > TM_DB_SEC_KIND_MAX) {
            if (s->flags & TM_DB_SECTION_FLAG_OPTIONAL) continue;   /* newer, skippable */
            return tm_db_fail(db, TM_DB_ERR_SECTION, "section %u has unknown kind %u", i, s->kind);
        }
        /* the checksum is the section's first check (hintdb_verify.c) */
        if (s->kind == TM_DB_SEC_SKETCH) {
            if (s->index >= TM_MINHASH_N || (seen_table >> s->index & 1))
                return tm_db_fail(db, TM_DB_ERR_SECTION, "sketch table index %u is invalid or repeated", s->index);
            seen_table |= 1u << s->index;
            db->sec_tables[s->index] = s;
            continue;
        }
        if (s->index != 0 || (seen_kind >> s->kind & 1))
            return tm_db_fail(db, TM_DB_ERR_SECTION, "section %u (%s) is repeated or has an index", i, sn);
        seen_kind |= 1u << s->kind;
        const tm_db_section_t **slot[] = {
            NULL, &db->sec_views, &db->sec_skeleton, &db->sec_strings, &db->sec_images,
            &db->sec_clips, &db->sec_clip_data, &db->sec_edges, NULL, &db->sec_patches,
        };
        *slot[s->kind] = s;
    }
    if (pos != db->size)
        return tm_db_fail(db, TM_DB_ERR_SECTION, "%llu bytes follow the last section",
                       (unsigned long long)(db->size - pos));
    for (uint32_t k = 1; k <= TM_DB_SEC_KIND_MAX; k++)
        if (k != TM_DB_SEC_SKETCH && !(seen_kind >> k & 1))
            return tm_db_fail(db, TM_DB_ERR_SECTION, "the %s section is missing", tm_db_section_name(k));
    if (seen_table != (1u << TM_MINHASH_N) - 1)
        return tm_db_fail(db, TM_DB_ERR_SECTION, "some of the %d sketch tables are missing", TM_MINHASH_N);
    return TM_DB_OK;
}

/* The header, parameters and section table; the sections are
 * hintdb_verify.c's. */
static tm_db_status_t open_table(tm_db_t *db, const void *data, size_t size)
{
    if (!data && size) return tm_db_fail(db, TM_DB_ERR_ARGUMENT, "no data");
    db->map = data;
    db->size = size;
    if (!host_is_little_endian())
        return tm_db_fail(db, TM_DB_ERR_BYTE_ORDER, "the format is little-endian and this machine is not");
    if (size < 8 || memcmp(data, TM_DB_MAGIC, 8) != 0)
        return tm_db_fail(db, size < 8 ? TM_DB_ERR_TRUNCATED : TM_DB_ERR_MAGIC,
                          size < 8 ? "it has only %llu bytes" : "its first bytes are not \"TMHINTDB\" (%llu bytes)",
                          (unsigned long long)size);
    if (size < TM_DB_HEADER_SIZE)
        return tm_db_fail(db, TM_DB_ERR_TRUNCATED, "it has %llu bytes, less than the %u-byte header",
                          (unsigned long long)size, TM_DB_HEADER_SIZE);
    if ((uintptr_t)data % 8) return tm_db_fail(db, TM_DB_ERR_ARGUMENT, "the buffer is not 8-byte aligned");
    db->header = (const tm_db_header_t *)data;
    db->sections = (const tm_db_section_t *)(db->map + TM_DB_HEADER_SIZE);
    tm_db_status_t e = check_header(db);
    return e ? e : check_sections(db);
}

static void name_set(tm_db_t *db, const char *name)
{
    snprintf(db->name, sizeof db->name, "%s", name ? name : "the hint database");
}

/* A failed open keeps only its message and error. */
static tm_db_status_t open_failed(tm_db_t *db, tm_db_status_t e)
{
    char msg[TM_DB_MESSAGE_MAX];
    memcpy(msg, db->message, sizeof msg);
    memset(db, 0, sizeof *db);
    memcpy(db->message, msg, sizeof msg);
    db->err = e;
    return e;
}

tm_db_status_t tm_db_open_memory_ex(tm_db_t *db, const char *name, const void *data, size_t size, unsigned flags)
{
    memset(db, 0, sizeof *db);
    name_set(db, name);
    db->verify.flags = flags;
    tm_db_status_t e = open_table(db, data, size);
    if (e == TM_DB_OK && !(flags & TM_DB_OPEN_LAZY)) e = tm_db_verify(db, TM_DB_PART_ALL);
    if (e != TM_DB_OK) return open_failed(db, e);
    db->err = TM_DB_OK;
    snprintf(db->message, sizeof db->message, "%s is fine.", db->name);
    return TM_DB_OK;
}

tm_db_status_t tm_db_open_memory(tm_db_t *db, const char *name, const void *data, size_t size)
{
    return tm_db_open_memory_ex(db, name, data, size, 0);
}

tm_db_status_t tm_db_open_ex(tm_db_t *db, const char *path, const tm_db_ops_t *ops, unsigned flags)
{
    memset(db, 0, sizeof *db);
    if (!ops) ops = &tm_db_ops_default;
    name_set(db, path);
    if (!path) return tm_db_fail(db, TM_DB_ERR_ARGUMENT, "no path was given");
    int fd = ops->open_fn(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return tm_db_fail(db, TM_DB_ERR_OPEN, "%s; check the path or rebuild it with tracemove-db build",
                          strerror(errno));
    struct stat st;
    if (ops->fstat_fn(fd, &st) != 0) {
        int err = errno;
        ops->close_fn(fd);
        return tm_db_fail(db, TM_DB_ERR_STAT, "%s", strerror(err));
    }
    if (!S_ISREG(st.st_mode)) {
        ops->close_fn(fd);
        return tm_db_fail(db, TM_DB_ERR_OPEN, "it is not a regular file");
    }
    if ((uint64_t)st.st_size < TM_DB_HEADER_SIZE) {
        ops->close_fn(fd);
        return tm_db_fail(db, TM_DB_ERR_TRUNCATED, "it has %lld bytes, less than the %u-byte header",
                          (long long)st.st_size, TM_DB_HEADER_SIZE);
    }
    size_t size = (size_t)st.st_size;
    void *map = ops->mmap_fn(NULL, size, PROT_READ, MAP_PRIVATE, fd, 0);
    int merr = errno;
    ops->close_fn(fd);                 /* the mapping outlives the descriptor */
    if (map == MAP_FAILED || !map) return tm_db_fail(db, TM_DB_ERR_MMAP, "%s", strerror(merr));
    /* checked as a buffer first, so that a failure unmaps it here */
    tm_db_status_t e = tm_db_open_memory_ex(db, path, map, size, flags | TM_DB_OPEN_LAZY);
    if (e == TM_DB_OK) {
        db->ops = ops;                 /* marks the mapping as ours to unmap */
        if (!(flags & TM_DB_OPEN_LAZY)) e = tm_db_verify(db, TM_DB_PART_ALL);
    }
    if (e != TM_DB_OK) {
        ops->munmap_fn(map, size);
        return open_failed(db, e);
    }
    db->verify.flags = flags;
    return TM_DB_OK;
}

tm_db_status_t tm_db_open(tm_db_t *db, const char *path, const tm_db_ops_t *ops)
{
    return tm_db_open_ex(db, path, ops, 0);
}

void tm_db_close(tm_db_t *db)
{
    if (db->ops && db->map) db->ops->munmap_fn((void *)db->map, db->size);
    memset(db, 0, sizeof *db);
}

const char *tm_db_message(const tm_db_t *db) { return db->message; }
