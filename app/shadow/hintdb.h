/* hintdb.h — the hint database file (design §5): loader and accessors.
 *
 * One file, built offline by tracemove-db (db-builder/), opened by the app
 * with mmap(PROT_READ).  A fixed little-endian header with the build
 * parameters, a section table (kind, offset, size, CRC-32), 64-byte aligned
 * sections, offsets never pointers.  The byte layout, every field and the
 * versioning rules are in db-builder/FORMAT.md; keep the two in step.
 *
 * Loader: tm_db_open validates everything before the first use — magic,
 * version, byte order, parameters against this build's descriptor, every
 * offset and size against the file, every count against its section size,
 * every CRC, every posting, string offset, edge-image stream and float — and
 * on failure leaves one sentence naming the file and the problem
 * (tm_db_message) plus an error code (tm_db_status_t) a test can assert on.
 * After a successful open, the accessors return pointers into the mapping
 * that cannot point outside it.  open/fstat/mmap/munmap/close go through a
 * tm_db_ops_t so tests can fail them on purpose (style.md §18).  The loader
 * does not allocate.
 *
 * Lazy open (tm_db_open_ex with TM_DB_OPEN_LAZY, for the station): the
 * header, parameters and section table are checked at open; the sections
 * are checked in budgeted steps (tm_db_verify_step: checksum, then the
 * section's own checks), job by job, each job a fixed group of section
 * table entries.  A part (TM_DB_PART_*) may be read only once
 * tm_db_verified says so: before that the accessors of its sections find
 * nothing, and a damaged section is refused with the same one sentence
 * before any of its bytes are used.  The checksum pass reads every byte
 * of every section in order, so it also fills the page cache ahead of the
 * queries.  CRC-32 is zlib's, or the ARMv8 CRC32 instructions when the
 * caller says the CPU has them (TM_DB_OPEN_CRC_ARMV8; hintdb_crc.c).
 *
 * The writer (db-builder and tests; it allocates) is io/hintdb_writer.h.
 * Implementation: hintdb.c (loader), hintdb_verify.c (the section
 * checks, in steps), hintdb_crc.c (CRC-32), hintdb_access.c (accessors),
 * hintdb_codec.c (the edge-image run code, posting gaps, the database side
 * of the descriptor).
 *
 * Depends on bice.h / minhash.h (parameters), zlib (crc32), POSIX mmap. */
#ifndef TM_HINTDB_H
#define TM_HINTDB_H

#include <stddef.h>
#include <stdint.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "bice.h"
#include "edgemap.h"
#include "minhash.h"

#define TM_DB_MAGIC          "TMHINTDB"
#define TM_DB_VERSION        5u   /* 5: compact postings, patch sketches, edge images (FORMAT.md §9) */
#define TM_DB_BYTE_ORDER     0x01020304u
#define TM_DB_HEADER_SIZE    128u
#define TM_DB_SECTION_ENTRY  32u
#define TM_DB_ALIGN          64u
#define TM_DB_POSE_JOINTS    16       /* canonical skeleton, motion/skeleton.h */
#define TM_DB_NO_CLIP        0xFFFFFFFFu
#define TM_DB_EDGE_RUNS      2u       /* edge image encoding of the file, FORMAT.md §6 */
#define TM_DB_EDGE_DICT_MAX  255u     /* run patterns of the edge dictionary */
#define TM_DB_EDGE_PATTERN   8u       /* pixels of a pattern at most         */
#define TM_DB_EDGE_LITERAL   255u     /* token of a literal run              */
#define TM_DB_EDGE_RUN_MAX   255u     /* pixels of a literal run at most     */
#define TM_DB_EDGE_HEAD      8u       /* dictionary count + reserved         */
#define TM_DB_MAX_KEYS       65535u   /* keys of a sketch table (u16 key index) */
#define TM_DB_NO_KEY         0xFFFFu  /* a key index no stored patch holds   */
#define TM_DB_POSTING_BYTES  5u       /* a posting gap's LEB128 bytes at most */
#define TM_DB_IMAGE_RECORD   160u
#define TM_DB_CLIP_RECORD    64u
#define TM_DB_MAX_IMAGES     (1u << 24)   /* posting: image × 81 + patch < 2³² */
#define TM_DB_MAX_DIR_BITS   16
#define TM_DB_MESSAGE_MAX    512
#define TM_DB_NAME_MAX       208   /* the file's name kept for messages */
#define TM_DB_CLIP_MIRRORED  1u       /* clip flag: left/right swapped      */
#define TM_DB_CLIP_FLAGS_KNOWN TM_DB_CLIP_MIRRORED

/* Section kinds (FORMAT.md §4). */
enum {
    TM_DB_SEC_VIEWS = 1,
    TM_DB_SEC_SKELETON = 2,
    TM_DB_SEC_STRINGS = 3,
    TM_DB_SEC_IMAGES = 4,
    TM_DB_SEC_CLIPS = 5,
    TM_DB_SEC_CLIP_DATA = 6,
    TM_DB_SEC_EDGES = 7,
    TM_DB_SEC_SKETCH = 8,         /* n of them, index = table number */
    TM_DB_SEC_PATCHES = 9,        /* every database patch's n sketches */
    TM_DB_SEC_KIND_MAX = 9
};
#define TM_DB_SECTION_FLAG_OPTIONAL 1u
/* Sections a file may list: the 28 the format needs and optional ones a
 * reader skips (FORMAT.md §4, §9); the table must fit in the file too. */
#define TM_DB_MAX_SECTIONS 65536u
/* The sections this version writes: the 8 kinds and the n sketch tables. */
#define TM_DB_WRITTEN_SECTIONS (8 + TM_MINHASH_N)
/* Bounds of the values the app computes with (FORMAT.md §8): the loader
 * refuses a file with any value outside them, checksums right or not. */
#define TM_DB_MAX_YAW        720.0f   /* |view yaw|, degrees                  */
#define TM_DB_MAX_LENGTH     100.0f   /* |clip joint coordinate|, bone length, metres */
#define TM_DB_MAX_TRAVEL     1000.0f  /* |root displacement from frame 0|, metres */
#define TM_DB_POSE_MIN       (-(float)TM_EDGE_SIZE)        /* image pose, pixels */
#define TM_DB_POSE_MAX       (2.0f * (float)TM_EDGE_SIZE)
#define TM_DB_MAX_LABELS     256u     /* distinct motion labels               */
/* Bytes of one indexed patch in the patch sketches section (FORMAT.md
 * §5.9): n u16 key indices and its u8 position. */
#define TM_DB_PATCH_BYTES (TM_MINHASH_N * 2u + 1u)
#define TM_DB_PATCH_HEAD  8u          /* patch count + reserved               */

/* Error identifiers (style.md §10): name, and what the user should do. */
#define TM_DB_ERR_LIST(X)                                                    \
    X(TM_DB_OK,              "is fine")                                      \
    X(TM_DB_ERR_ARGUMENT,    "was given a bad argument")                     \
    X(TM_DB_ERR_OPEN,        "cannot be opened")                             \
    X(TM_DB_ERR_STAT,        "cannot be examined")                           \
    X(TM_DB_ERR_MMAP,        "cannot be mapped into memory")                 \
    X(TM_DB_ERR_TRUNCATED,   "is truncated")                                 \
    X(TM_DB_ERR_MAGIC,       "is not a TraceMove hint database")             \
    X(TM_DB_ERR_BYTE_ORDER,  "has the wrong byte order")                     \
    X(TM_DB_ERR_VERSION_OLD, "is an older format version")                   \
    X(TM_DB_ERR_VERSION_NEW, "is a newer format version")                    \
    X(TM_DB_ERR_HEADER,      "has a damaged header")                         \
    X(TM_DB_ERR_HEADER_CRC,  "has a header checksum mismatch")               \
    X(TM_DB_ERR_PARAMS,      "was built with other descriptor parameters")   \
    X(TM_DB_ERR_SECTION,     "has a bad section table")                      \
    X(TM_DB_ERR_SECTION_CRC, "has a section checksum mismatch")              \
    X(TM_DB_ERR_COUNT,       "has counts that do not match its sizes")       \
    X(TM_DB_ERR_STRING,      "has a bad string reference")                   \
    X(TM_DB_ERR_IMAGE,       "has a bad image record")                       \
    X(TM_DB_ERR_EDGES,       "has a damaged edge image")                     \
    X(TM_DB_ERR_TABLE,       "has a damaged sketch table")                   \
    X(TM_DB_ERR_POSTING,     "has a posting out of range")                   \
    X(TM_DB_ERR_SKELETON,    "has a bad skeleton")                           \
    X(TM_DB_ERR_CLIP,        "has a bad motion clip")                        \
    X(TM_DB_ERR_VALUE,       "holds a value out of range")                   \
    X(TM_DB_ERR_NOMEM,       "cannot be built: out of memory")               \
    X(TM_DB_ERR_WRITE,       "cannot be written")

typedef enum {
#define TM_DB_X(name, text) name,
    TM_DB_ERR_LIST(TM_DB_X)
#undef TM_DB_X
    TM_DB_ERR_COUNT_
} tm_db_status_t;

const char *tm_db_status_name(tm_db_status_t e);    /* "TM_DB_ERR_MAGIC" */

/* ---- on-disk records (little-endian, naturally aligned) ----------------- */

typedef struct {
    char magic[8];
    uint32_t version, byte_order, header_size, section_count;
    uint64_t file_size;
    uint32_t header_crc;          /* CRC-32 of header (this field 0) + table */
    uint32_t desc_variant;        /* TM_BICE_ORIENT_BLUR                    */
    uint32_t image_size, patch_size, db_stride, query_stride;
    uint32_t sketch_n, sketch_k, desc_bits;
    uint32_t desc_across, desc_along, desc_orient, desc_set_bits;
    uint32_t blank_db_permille, blank_query_permille;
    uint32_t fps, view_count, joint_count, image_count, clip_count;
    uint64_t minhash_seed;
    uint32_t edge_format, reserved;
} tm_db_header_t;

typedef struct {
    uint32_t kind, index;
    uint64_t offset, size;
    uint32_t crc, flags;
} tm_db_section_t;

typedef struct {
    uint32_t source;              /* string offset                          */
    uint32_t clip;                /* clip index or TM_DB_NO_CLIP            */
    uint32_t frame;
    uint16_t view;
    uint8_t mirrored, pose_known;
    uint32_t edge_offset, edge_size;   /* inside the EDGES section          */
    uint32_t patch_count;         /* database patches indexed               */
    uint32_t patch_first;         /* its first patch in the patch sketches  */
    float pose[TM_DB_POSE_JOINTS][2];  /* image pixels; 0 when not known    */
} tm_db_image_rec_t;

typedef struct {
    uint32_t name, label;         /* string offsets                         */
    float fps;
    uint32_t frame_count, view_count, joint_count, root_dim;
    uint32_t flags;               /* TM_DB_CLIP_MIRRORED; other bits 0      */
    uint64_t joints_offset;       /* byte offsets into CLIP_DATA            */
    uint64_t bones_offset, root_offset, views_offset;
} tm_db_clip_rec_t;

/* ---- loader ---------------------------------------------------------------- */

typedef struct {
    int (*open_fn)(const char *path, int flags);
    int (*fstat_fn)(int fd, struct stat *st);
    void *(*mmap_fn)(void *addr, size_t len, int prot, int flags, int fd, off_t off);
    int (*munmap_fn)(void *addr, size_t len);
    int (*close_fn)(int fd);
} tm_db_ops_t;

/* The real system calls. */
extern const tm_db_ops_t tm_db_ops_default;

/* One sketch table, pointing into the mapping. */
typedef struct {
    uint32_t key_count, posting_count, dir_bits;
    const uint32_t *dir;          /* (1 << dir_bits) + 1 entries            */
    const uint32_t *keys;         /* key_count, strictly increasing         */
    const uint32_t *starts;       /* key_count + 1: posting index ranges    */
    const uint32_t *offs;         /* key_count + 1: byte ranges in stream   */
    const uint8_t *stream;        /* the lists, gap-coded (FORMAT.md §5.8)  */
} tm_db_table_t;

/* Parts of the file a user may wait for (tm_db_verified). */
#define TM_DB_PART_MOTION 1u   /* strings, views, skeleton, clips, clip data */
#define TM_DB_PART_STATIC 2u   /* strings, images, edges, sketch tables, patch sketches */
#define TM_DB_PART_ALL    (TM_DB_PART_MOTION | TM_DB_PART_STATIC)

/* tm_db_open_ex flags. */
#define TM_DB_OPEN_LAZY       1u   /* check the sections later, in steps */
#define TM_DB_OPEN_CRC_ARMV8  2u   /* the CPU has the ARMv8 CRC32 instructions */

/* Where the checks of a lazy open are (hintdb_verify.c). */
typedef struct {
    uint32_t job, sub;            /* the job under way and its stage        */
    uint32_t crc_sec;             /* its section being checksummed          */
    uint32_t crc;                 /* running CRC-32 of that section         */
    uint64_t pos, cursor, cursor2;   /* bytes summed; the check's place     */
    uint64_t patch_total;         /* database patches the images index      */
    uint64_t list_byte, list_last;   /* a posting list checked in pieces    */
    uint64_t advised_from, advised;   /* the last read-ahead asked for      */
    uint32_t waits;               /* steps in a row that found nothing read */
    uint32_t eager;               /* tm_db_verify: read, do not wait        */
    uint32_t flags;               /* TM_DB_OPEN_*                           */
    uint32_t parts;               /* TM_DB_PART_* verified                  */
    uint64_t units, steps;        /* work done and steps taken since open   */
    tm_db_table_t table;          /* the sketch table being checked         */
} tm_db_verify_t;

typedef struct {
    const uint8_t *map;
    size_t size;
    const tm_db_ops_t *ops;
    const tm_db_header_t *header;
    const tm_db_section_t *sections;
    const tm_db_section_t *sec_views, *sec_skeleton, *sec_strings, *sec_images,
                          *sec_clips, *sec_clip_data, *sec_edges, *sec_patches;
    const tm_db_section_t *sec_tables[TM_MINHASH_N];
    const char *strings;
    const tm_db_image_rec_t *images;
    const tm_db_clip_rec_t *clips;
    const uint8_t *clip_data;
    const uint8_t *edges;
    const float *views;
    uint32_t joint_count;         /* skeleton section: 0 or 16              */
    const uint32_t *joints;       /* joint_count × (name, parent)           */
    tm_db_table_t tables[TM_MINHASH_N];
    uint32_t patch_total;             /* indexed patches of all images      */
    const uint16_t *patch_keys;       /* [patch][20] key indices (§5.9)     */
    const uint8_t *patch_pos;         /* [patch] y × 9 + x in its image     */
    uint32_t edge_dict_count;         /* edge run patterns (FORMAT.md §6)   */
    const uint8_t *edge_dict;         /* [pattern][8] levels                */
    uint32_t label_count;             /* distinct labels, in clip order     */
    uint32_t label_clip[TM_DB_MAX_LABELS];   /* first clip of each label    */
    tm_db_verify_t verify;
    char name[TM_DB_NAME_MAX];    /* the file, as messages name it          */
    tm_db_status_t err;
    char message[TM_DB_MESSAGE_MAX];
} tm_db_t;

/* Opens, maps and validates `path`.  ops NULL = tm_db_ops_default.  On
 * failure nothing stays mapped or open and tm_db_message(db) says why. */
tm_db_status_t tm_db_open(tm_db_t *db, const char *path, const tm_db_ops_t *ops);

/* Validates an in-memory image of a file (used by tm_db_open; the fuzz
 * target and tests may call it on a buffer).  `name` is used in messages.
 * The buffer must stay alive while db is used; tm_db_close does not free it. */
tm_db_status_t tm_db_open_memory(tm_db_t *db, const char *name, const void *data,
                              size_t size);

/* tm_db_open / tm_db_open_memory with TM_DB_OPEN_* flags.  Lazy: only
 * the header, parameters and section table are checked here; the rest is
 * tm_db_verify_step's.  A lazy open that fails later keeps the mapping
 * (tm_db_close unmaps it) and reads as verified nothing. */
tm_db_status_t tm_db_open_ex(tm_db_t *db, const char *path, const tm_db_ops_t *ops, unsigned flags);
tm_db_status_t tm_db_open_memory_ex(tm_db_t *db, const char *name, const void *data, size_t size,
                                    unsigned flags);

/* One step of a lazy open's checks: about `budget` units of work (≈ aarch64
 * instructions, TM_DB_VERIFY_COST_* in tm_config.h), the next bytes of the
 * file checksummed in order and each section's checks once its bytes are.
 * TM_DB_OK while the file is fine (finished or not); on damage the error,
 * with tm_db_message saying which section and what, and every part off. */
tm_db_status_t tm_db_verify_step(tm_db_t *db, uint64_t budget);
/* Steps until `parts` are verified (or the file is refused). */
tm_db_status_t tm_db_verify(tm_db_t *db, unsigned parts);
/* 1 when every part in `parts` is verified and may be read. */
int tm_db_verified(const tm_db_t *db, unsigned parts);
/* 1 when nothing is left to check (verified or refused). */
int tm_db_verify_done(const tm_db_t *db);

/* CRC-32 (zlib's: polynomial 0xEDB88320 reflected), continuing `crc` over
 * n bytes; armv8 nonzero: with the ARMv8 CRC32 instructions (the caller
 * knows the CPU has them; elsewhere the same as zlib). */
uint32_t tm_db_crc32(uint32_t crc, const void *p, uint64_t n, int armv8);
/* 1 when this build has the ARMv8 CRC32 path (an aarch64 build). */
int tm_db_crc32_armv8_built(void);

void tm_db_close(tm_db_t *db);
const char *tm_db_message(const tm_db_t *db);

/* Posting = the database patch's dense index, image id × 81 + patch y × 9 +
 * patch x (9 × 9 patch grid): the query counts per database patch in an
 * array indexed by the posting itself (hint_votes.c). */
#define TM_DB_PATCHES_PER_IMAGE (TM_BICE_DB_GRID * TM_BICE_DB_GRID)   /* 81 */
static inline uint32_t tm_db_posting_make(uint32_t image, unsigned px, unsigned py)
{
    return image * TM_DB_PATCHES_PER_IMAGE + (uint32_t)py * TM_BICE_DB_GRID + (uint32_t)px;
}
static inline uint32_t tm_db_posting_image(uint32_t p) { return p / TM_DB_PATCHES_PER_IMAGE; }
static inline unsigned tm_db_posting_px(uint32_t p) { return p % TM_DB_PATCHES_PER_IMAGE % TM_BICE_DB_GRID; }
static inline unsigned tm_db_posting_py(uint32_t p) { return p % TM_DB_PATCHES_PER_IMAGE / TM_BICE_DB_GRID; }

/* The indexed patches of image i (the forward index, FORMAT.md §5.9):
 * their count; *pos their positions y × 9 + x, increasing; *keys their
 * sketches as key indices, [patch][table], keys[k·20 + t] the index of the
 * patch's value in table t's keys.  0 and NULLs for a bad index. */
uint32_t tm_db_image_patches(const tm_db_t *db, uint32_t i, const uint8_t **pos,
                             const uint16_t **keys);
/* The index of sketch value `key` among table t's keys, TM_DB_NO_KEY when
 * the table does not hold it (no stored patch has it). */
uint32_t tm_db_key_index(const tm_db_t *db, int t, uint32_t key);
/* The 20 sketch values of image i's patch at position pos (y × 9 + x) into
 * out; 0, or −1 (out all TM_MINHASH_EMPTY) when that patch is not indexed. */
int tm_db_patch_sketch(const tm_db_t *db, uint32_t i, unsigned pos, uint32_t out[TM_MINHASH_N]);

/* A posting list: count postings, strictly increasing, stored as LEB128
 * gaps from the previous one (the first from 0) starting at a list
 * pointer.  tm_db_postings_next decodes the next n of them into out from
 * p (*prev: the last posting decoded, 0 before the first) and returns the
 * byte after them.  The lists were checked whole at open. */
static inline const uint8_t *tm_db_postings_next(const uint8_t *p, uint32_t n, uint32_t *prev, uint32_t *out)
{
    uint32_t v = *prev;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t b = *p++, g = b & 0x7f;
        if (b & 0x80) {
            b = *p++;
            g |= (b & 0x7f) << 7;
            for (unsigned s = 14; b & 0x80; s += 7) {
                b = *p++;
                g |= (b & 0x7f) << s;
            }
        }
        v += g;
        out[i] = v;
    }
    *prev = v;
    return p;
}

/* Postings of `key` in table t: count returned, *out the list (NULL when
 * none). */
uint32_t tm_db_lookup(const tm_db_t *db, int t, uint32_t key, const uint8_t **out);
/* The same decoded: count returned, the first min(count, cap) in out. */
uint32_t tm_db_lookup_postings(const tm_db_t *db, int t, uint32_t key, uint32_t *out, uint32_t cap);

/* The lookups of a descriptor's n sketches, one per table (key[t] in table
 * t; TM_MINHASH_EMPTY finds nothing), as tm_db_lookup gives them. */
void tm_db_lookup_all(const tm_db_t *db, const uint32_t key[TM_MINHASH_N],
                      const uint8_t *out[TM_MINHASH_N], uint32_t len[TM_MINHASH_N]);

/* Image metadata, decoded (source points into the mapping). */
typedef struct {
    const char *source;
    uint32_t clip, frame, patch_count;
    unsigned view, mirrored, pose_known;
    float pose[TM_DB_POSE_JOINTS][2];
} tm_db_image_t;

uint32_t tm_db_image_count(const tm_db_t *db);
int tm_db_image_get(const tm_db_t *db, uint32_t i, tm_db_image_t *out); /* 0 ok */
/* Decodes image i's stored edge image (darkness 0 = paper .. 255 = ink,
 * 16 levels) into out[TM_EDGE_PIXELS]; 0 ok, -1 for a bad index. */
int tm_db_image_edges(const tm_db_t *db, uint32_t i, uint8_t *out);

/* The ink runs of image i's edge image one by one, for decoders that
 * write pixels their own way (hint_blend.c's half resolution). */
typedef struct {
    const uint8_t *p, *end, *dict;
    uint32_t dict_count, pos;
} tm_db_edge_reader_t;
int tm_db_edge_reader_begin(const tm_db_t *db, uint32_t i, tm_db_edge_reader_t *r); /* 0 ok */
/* The next run: its length (0 at the end), *start its first pixel (row
 * major; a run may go on into the next row) and lv its levels 1..15. */
uint32_t tm_db_edge_reader_next(tm_db_edge_reader_t *r, uint32_t *start, uint8_t lv[TM_DB_EDGE_RUN_MAX]);

uint32_t tm_db_view_count(const tm_db_t *db);
float tm_db_view_yaw(const tm_db_t *db, uint32_t v);

uint32_t tm_db_joint_count(const tm_db_t *db);   /* 0 or TM_DB_POSE_JOINTS */
const char *tm_db_joint_name(const tm_db_t *db, uint32_t j);
int tm_db_joint_parent(const tm_db_t *db, uint32_t j);  /* −1 root */

/* A motion clip, pointing into the mapping. */
typedef struct {
    const char *name, *label;
    float fps;
    uint32_t frame_count, view_count, joint_count, root_dim;
    const float *joints;   /* [frame][view][joint][2] */
    const float *bones;    /* [joint]                 */
    const float *root;     /* [frame][root_dim]       */
    const float *view_yaw; /* [view]                  */
    unsigned mirrored;     /* 1: left/right swapped, x negated (motion.h) */
} tm_db_clip_t;

uint32_t tm_db_clip_count(const tm_db_t *db);
int tm_db_clip_get(const tm_db_t *db, uint32_t c, tm_db_clip_t *out);  /* 0 ok */
/* Flags of clip c (TM_DB_CLIP_MIRRORED: left/right swapped, x negated, as
 * tm_clip2d_mirror makes it); 0 for c out of range. */
uint32_t tm_db_clip_flags(const tm_db_t *db, uint32_t c);

/* The distinct clip labels (walk, run, jump, ...) in order of first
 * appearance, for the motion chooser.  Name NULL for i out of range. */
uint32_t tm_db_label_count(const tm_db_t *db);
const char *tm_db_label_name(const tm_db_t *db, uint32_t i);

/* ---- the database side of the descriptor ---------------------------------- */

/* One described database patch: grid position and its 20 sketches. */
typedef struct {
    uint8_t px, py;
    uint32_t sketch[TM_MINHASH_N];
} tm_db_patch_t;

/* The database side of the descriptor (design §4.1): every 60×60 patch on
 * the 30 px grid of an edge map that is not blank (< 3 %) and whose
 * descriptor has a set bit, with its 20 sketches.  Returns the number of
 * patches written to out.  The query side calls the same
 * tm_bice_describe_patch + tm_minhash_sketch on its 15 px grid. */
uint32_t tm_db_describe_image(const tm_edgemap_t *em, tm_bice_work_t *bwork,
                              const tm_minhash_t *mh,
                              tm_db_patch_t out[TM_BICE_DB_GRID * TM_BICE_DB_GRID]);

/* The run codec of edge images (FORMAT.md §6).  A dictionary of run
 * patterns (levels 1..15, then 0s; as stored in the file) with, for the
 * encoder, their keys sorted. */
typedef struct {
    uint32_t count;
    uint8_t pattern[TM_DB_EDGE_DICT_MAX][TM_DB_EDGE_PATTERN];
    uint64_t sorted_key[TM_DB_EDGE_DICT_MAX];
    uint8_t sorted_token[TM_DB_EDGE_DICT_MAX];
} tm_db_edge_dict_t;
/* Key of a run pattern of n (1..8) levels 1..15: n << 32 | the levels as
 * nibbles, first level highest. */
uint64_t tm_db_edge_pattern_key(const uint8_t *lv, unsigned n);
/* Sets up d from count patterns; 0, or −1 for a malformed pattern or count. */
int tm_db_edge_dict_init(tm_db_edge_dict_t *d, const uint8_t (*pattern)[TM_DB_EDGE_PATTERN], uint32_t count);
/* Encodes darkness with d (NULL: literal runs only); bytes needed returned
 * (written up to cap).  note, when not NULL, is told the key of every run
 * of at most 8 pixels (the builder counts them to pick the dictionary). */
size_t tm_db_edges_encode(const uint8_t *darkness, const tm_db_edge_dict_t *d, uint8_t *out, size_t cap,
                          void (*note)(void *ctx, uint64_t key), void *ctx);
/* Decodes a stream with dict (count patterns, checked) into out
 * (TM_EDGE_PIXELS darkness), or with out NULL only checks it; 0 ok. */
int tm_db_edges_decode(const uint8_t *dict, uint32_t count, const uint8_t *in, size_t len, uint8_t *out);
/* Checks a dictionary as stored: count ≤ 255 patterns of 1..8 levels 1..15
 * then zeros, no two alike; 0 ok. */
int tm_db_edge_dict_check(const uint8_t *dict, uint32_t count);
/* Checks n posting gaps in exactly len bytes: LEB128 without redundant
 * bytes, postings strictly increasing and below limit; 0 ok, else −1
 * and *bad the first posting out of order or range. */
int tm_db_postings_check(const uint8_t *p, size_t len, uint32_t n, uint32_t limit, uint32_t *bad);
/* The same over the next n postings of a list, p to end its remaining
 * bytes, *last the posting before them (0 and first set at the list's
 * start); the byte after them and *last updated, or NULL (*bad set as
 * above).  The station checks long lists in pieces with it. */
const uint8_t *tm_db_postings_check_part(const uint8_t *p, const uint8_t *end, uint32_t n, int first,
                                         uint64_t *last, uint32_t limit, uint32_t *bad);
/* Encodes a posting gap (LEB128) into out (5 bytes room); bytes returned. */
unsigned tm_db_posting_gap_put(uint32_t gap, uint8_t *out);

/* Name of a section kind ("sketch", "images", …). */
const char *tm_db_section_name(uint32_t kind);

#endif
