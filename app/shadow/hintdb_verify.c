/* hintdb_verify.c — the hint database's section checks (hintdb.h,
 * db-builder/FORMAT.md), in budgeted steps: a lazy open runs them from the
 * station's idle slices, an eager open (tm_db_open) runs them all at once.
 *
 * The checks are a fixed list of jobs, each over a group of section table
 * entries: the small sections (strings, views, skeleton), the clips (clip
 * records and clip data), the images (image records and edge images), each
 * sketch table, the patch sketches.  A job first checksums its sections
 * (in order, a bounded number of bytes a step, the kernel asked to read
 * ahead of the checksum), then runs its own checks, resumable at any
 * record, key or posting.  Until a job is done its results stay inside
 * tm_db_verify_t: the tm_db_t pointers the accessors follow are set only
 * when the whole job has passed, so an unverified section reads as empty.
 * A job needs only its own bytes and the counts of jobs before it (the
 * images' patch counts for the tables and patch sketches).  A step spends
 * about its budget in units (≈ aarch64 instructions: the costs are
 * TM_DB_VERIFY_COST_* in tm_config.h, measured by tests/bench/bench_startup);
 * one clip is the largest piece that is not divided.
 *
 * In a lazy open of a mapped file the checksum takes only what the page
 * cache holds and asks the kernel (madvise MADV_WILLNEED) for what comes
 * next, so on slow storage (an SD card) a step never waits on a read: the
 * pass reads the whole file in order, which is also what fills the page
 * cache before the first query.
 *
 * Depends on hintdb_internal.h, hintdb_crc.c, madvise, mincore. */
#include "hintdb_internal.h"

#include <sys/mman.h>
#include <unistd.h>

#include "tm_config.h"

enum {
    JOB_SMALL,
    JOB_CLIPS,
    JOB_IMAGES,
    JOB_TABLE0,
    JOB_PATCHES = JOB_TABLE0 + TM_MINHASH_N,
    JOB_COUNT
};

/* Section k of job j's group; NULL past its last. */
static const tm_db_section_t *job_section(const tm_db_t *db, uint32_t j, uint32_t k)
{
    const tm_db_section_t *small[] = { db->sec_strings, db->sec_views, db->sec_skeleton };
    const tm_db_section_t *clips[] = { db->sec_clips, db->sec_clip_data };
    const tm_db_section_t *images[] = { db->sec_images, db->sec_edges };
    switch (j) {
    case JOB_SMALL: return k < 3 ? small[k] : NULL;
    case JOB_CLIPS: return k < 2 ? clips[k] : NULL;
    case JOB_IMAGES: return k < 2 ? images[k] : NULL;
    case JOB_PATCHES: return k < 1 ? db->sec_patches : NULL;
    default: return j < JOB_PATCHES && k < 1 ? db->sec_tables[j - JOB_TABLE0] : NULL;
    }
}

static const uint8_t *sec_data(const tm_db_t *db, const tm_db_section_t *s) { return db->map + s->offset; }

static int string_ok(const tm_db_t *db, uint32_t off) { return off < db->sec_strings->size; }

static tm_db_status_t check_records(tm_db_t *db, const tm_db_section_t *s, uint64_t count, uint64_t size,
                                    const char *records)
{
    if (s->size == count * size) return TM_DB_OK;
    return tm_db_fail(db, TM_DB_ERR_COUNT, "the %s section holds %llu bytes for %llu %s",
                      tm_db_section_name(s->kind), (unsigned long long)s->size, (unsigned long long)count,
                      records);
}

/* strings, views, skeleton: small, checked whole. */
static tm_db_status_t check_small(tm_db_t *db)
{
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_strings;
    const char *strings = (const char *)sec_data(db, s);
    if (s->size == 0 || strings[0] != 0 || strings[s->size - 1] != 0)
        return tm_db_fail(db, TM_DB_ERR_STRING, "the string table does not start and end with NUL");
    s = db->sec_views;
    tm_db_status_t e = check_records(db, s, h->view_count, 4, "views");
    if (e) return e;
    const float *views = (const float *)sec_data(db, s);
    float bad;
    if (!all_within(views, h->view_count, -TM_DB_MAX_YAW, TM_DB_MAX_YAW, &bad))
        return tm_db_fail(db, TM_DB_ERR_VALUE, "a view angle is %g, not a number of degrees within ±%g",
                          (double)bad, (double)TM_DB_MAX_YAW);
    s = db->sec_skeleton;
    if (s->size < 8) return tm_db_fail(db, TM_DB_ERR_COUNT, "the skeleton section is too small");
    const uint32_t *sk = (const uint32_t *)sec_data(db, s);
    uint32_t jc = sk[0];
    if ((jc != 0 && jc != TM_DB_POSE_JOINTS) || sk[1] != 0 || s->size != 8 + (uint64_t)jc * 8)
        return tm_db_fail(db, TM_DB_ERR_SKELETON, "it has %u joints in %llu bytes, expected 0 or %d", jc,
                          (unsigned long long)s->size, TM_DB_POSE_JOINTS);
    const uint32_t *joints = sk + 2;
    for (uint32_t j = 0; j < jc; j++) {
        int32_t parent;
        memcpy(&parent, &joints[2 * j + 1], 4);
        if (!string_ok(db, joints[2 * j]))
            return tm_db_fail(db, TM_DB_ERR_STRING, "joint %u's name is outside the string table", j);
        if (parent < -1 || parent >= (int32_t)j || (j == 0) != (parent == -1))
            return tm_db_fail(db, TM_DB_ERR_SKELETON, "joint %u has parent %d", j, (int)parent);
    }
    db->strings = strings;
    db->views = views;
    db->joint_count = jc;
    db->joints = joints;
    return TM_DB_OK;
}

/* One clip record and its arrays in the clip data; *cost its units. */
static tm_db_status_t check_clip(tm_db_t *db, uint32_t c, uint64_t *cost)
{
    const tm_db_clip_rec_t *clips = (const tm_db_clip_rec_t *)sec_data(db, db->sec_clips);
    const uint8_t *data = sec_data(db, db->sec_clip_data);
    uint64_t data_size = db->sec_clip_data->size;
    const tm_db_clip_rec_t *r = &clips[c];
    *cost = TM_DB_VERIFY_COST_RECORD;
    if (!string_ok(db, r->name) || !string_ok(db, r->label))
        return tm_db_fail(db, TM_DB_ERR_STRING, "clip %u's name or label is outside the string table", c);
    if (!isfinite(r->fps) || r->fps <= 0.0f || r->fps > 10000.0f || (r->flags & ~TM_DB_CLIP_FLAGS_KNOWN))
        return tm_db_fail(db, TM_DB_ERR_CLIP, "clip %u has a bad frame rate or unknown flags", c);
    /* each count below 2^24 keeps every product below 2^64 */
    if (r->frame_count >= (1u << 24) || r->view_count >= (1u << 12) || r->joint_count >= (1u << 12) ||
        r->root_dim >= (1u << 12))
        return tm_db_fail(db, TM_DB_ERR_CLIP, "clip %u has absurd counts", c);
    struct { uint64_t off, n; const char *what; float lo, hi; const char *unit; } a[] = {
        { r->joints_offset, (uint64_t)r->frame_count * r->view_count * r->joint_count * 2, "joints",
          -TM_DB_MAX_LENGTH, TM_DB_MAX_LENGTH, "metres" },
        { r->bones_offset, r->joint_count, "bone lengths", 0.0f, TM_DB_MAX_LENGTH, "metres" },
        { r->root_offset, (uint64_t)r->frame_count * r->root_dim, "root trajectory", -TM_DB_MAX_TRAVEL,
          TM_DB_MAX_TRAVEL, "metres" },
        { r->views_offset, r->view_count, "view angles", -TM_DB_MAX_YAW, TM_DB_MAX_YAW, "degrees" },
    };
    for (int k = 0; k < 4; k++) {
        if (a[k].off % 4 || a[k].off > data_size || a[k].n * 4 > data_size - a[k].off)
            return tm_db_fail(db, TM_DB_ERR_CLIP, "clip %u's %s lie outside the clip data", c, a[k].what);
        float bad;
        *cost += a[k].n * TM_DB_VERIFY_COST_VALUE;
        if (!all_within((const float *)(data + a[k].off), a[k].n, a[k].lo, a[k].hi, &bad))
            return tm_db_fail(db, TM_DB_ERR_VALUE, "clip %u's %s hold the value %g, outside [%g, %g] %s", c,
                              a[k].what, (double)bad, (double)a[k].lo, (double)a[k].hi, a[k].unit);
    }
    /* the distinct labels, in clip order (labels are interned: equal
     * labels share one offset); linear in the clips */
    tm_db_verify_t *v = &db->verify;
    uint32_t l = 0, n = (uint32_t)v->cursor2;
    while (l < n && clips[db->label_clip[l]].label != r->label) l++;
    if (l == n && r->label != 0) {
        if (n == TM_DB_MAX_LABELS)
            return tm_db_fail(db, TM_DB_ERR_CLIP, "its clips have more than %u different motion labels",
                              TM_DB_MAX_LABELS);
        db->label_clip[n] = c;
        v->cursor2 = n + 1;
    }
    *cost += (uint64_t)n * 2;
    return TM_DB_OK;
}

/* The clips, from clip v->cursor on; *done when the last has passed. */
static tm_db_status_t check_clips(tm_db_t *db, uint64_t budget, uint64_t *spent, int *done)
{
    tm_db_verify_t *v = &db->verify;
    const tm_db_header_t *h = db->header;
    if (v->sub == 0) {
        tm_db_status_t e = check_records(db, db->sec_clips, h->clip_count, TM_DB_CLIP_RECORD, "clips");
        if (e) return e;
        if (db->sec_clip_data->size % 4)
            return tm_db_fail(db, TM_DB_ERR_COUNT, "the clip data is not a whole number of floats");
        v->sub = 1;
    }
    while (v->cursor < h->clip_count && *spent < budget) {
        uint64_t cost;
        tm_db_status_t e = check_clip(db, (uint32_t)v->cursor, &cost);
        if (e) return e;
        *spent += cost;
        v->cursor++;
    }
    if (v->cursor < h->clip_count) return TM_DB_OK;
    db->clips = (const tm_db_clip_rec_t *)sec_data(db, db->sec_clips);
    db->clip_data = sec_data(db, db->sec_clip_data);
    db->label_count = (uint32_t)v->cursor2;
    *done = 1;
    return TM_DB_OK;
}

/* The image records and their edge images, from image v->cursor on:
 * first the edge images' dictionary of run patterns (FORMAT.md §6), then
 * every record, its patch_first the running sum of the patch counts
 * before it (v->patch_total) and its stream decoded with the dictionary. */
static tm_db_status_t check_images(tm_db_t *db, uint64_t budget, uint64_t *spent, int *done)
{
    tm_db_verify_t *v = &db->verify;
    const tm_db_header_t *h = db->header;
    const uint8_t *edges = sec_data(db, db->sec_edges);
    uint64_t edges_size = db->sec_edges->size;
    uint32_t dict_count = edges_size >= TM_DB_EDGE_HEAD ? ((const uint32_t *)edges)[0] : 0;
    uint64_t streams = TM_DB_EDGE_HEAD + (uint64_t)dict_count * TM_DB_EDGE_PATTERN;
    const uint8_t *dict = edges + TM_DB_EDGE_HEAD;
    if (v->sub == 0) {
        tm_db_status_t e = check_records(db, db->sec_images, h->image_count, TM_DB_IMAGE_RECORD, "images");
        if (e) return e;
        *spent += TM_DB_VERIFY_COST_RECORD * (1 + dict_count);
        if (edges_size < TM_DB_EDGE_HEAD || dict_count > TM_DB_EDGE_DICT_MAX || streams > edges_size ||
            ((const uint32_t *)edges)[1] != 0 || tm_db_edge_dict_check(dict, dict_count))
            return tm_db_fail(db, TM_DB_ERR_EDGES, "its edge images' dictionary is damaged");
        v->sub = 1;
        v->patch_total = 0;
    }
    const tm_db_image_rec_t *images = (const tm_db_image_rec_t *)sec_data(db, db->sec_images);
    for (; v->cursor < h->image_count && *spent < budget; v->cursor++) {
        uint32_t i = (uint32_t)v->cursor;
        const tm_db_image_rec_t *r = &images[i];
        *spent += TM_DB_VERIFY_COST_RECORD + (uint64_t)r->edge_size * TM_DB_VERIFY_COST_EDGE_BYTE;
        if (!string_ok(db, r->source))
            return tm_db_fail(db, TM_DB_ERR_STRING, "image %u's source is outside the string table", i);
        if (r->clip != TM_DB_NO_CLIP && r->clip >= h->clip_count)
            return tm_db_fail(db, TM_DB_ERR_IMAGE, "image %u names clip %u of %u", i, r->clip, h->clip_count);
        if ((h->view_count ? r->view >= h->view_count : r->view != 0) || r->mirrored > 1 || r->pose_known > 1 ||
            r->patch_first != v->patch_total || r->patch_count > TM_BICE_DB_GRID * TM_BICE_DB_GRID)
            return tm_db_fail(db, TM_DB_ERR_IMAGE, "image %u has a field out of range", i);
        float bad;
        if (r->pose_known && !all_within(&r->pose[0][0], 2 * TM_DB_POSE_JOINTS, TM_DB_POSE_MIN, TM_DB_POSE_MAX, &bad))
            return tm_db_fail(db, TM_DB_ERR_VALUE, "image %u's pose has the value %g, outside [%g, %g] pixels", i,
                              (double)bad, (double)TM_DB_POSE_MIN, (double)TM_DB_POSE_MAX);
        if (r->edge_offset < streams || r->edge_offset > edges_size || r->edge_size > edges_size - r->edge_offset ||
            tm_db_edges_decode(dict, dict_count, edges + r->edge_offset, r->edge_size, NULL) != 0)
            return tm_db_fail(db, TM_DB_ERR_EDGES, "image %u's edge image is damaged", i);
        v->patch_total += r->patch_count;
    }
    if (v->cursor < h->image_count) return TM_DB_OK;
    db->images = images;
    db->edges = edges;
    db->edge_dict = dict;
    db->edge_dict_count = dict_count;
    *done = 1;
    return TM_DB_OK;
}

/* Sketch table t's header and counts (stage 1), keys (2), directory (3)
 * and postings (4); the table is built in v->table and published whole. */
static tm_db_status_t check_table(tm_db_t *db, uint32_t t, uint64_t budget, uint64_t *spent, int *done)
{
    tm_db_verify_t *v = &db->verify;
    tm_db_table_t *tb = &v->table;
    const tm_db_section_t *s = db->sec_tables[t];
    if (v->sub == 0) {
        if (s->size < 16) return tm_db_fail(db, TM_DB_ERR_TABLE, "sketch table %u is too small", t);
        const uint32_t *w = (const uint32_t *)sec_data(db, s);
        uint32_t idx = w[0], keys = w[1], posts = w[2], dbits = w[3];
        if (idx != t || dbits > TM_DB_MAX_DIR_BITS)
            return tm_db_fail(db, TM_DB_ERR_TABLE, "sketch table %u has a bad header", t);
        /* header, directory, keys, starts, offsets, then the lists */
        uint64_t words = 4 + ((uint64_t)1 << dbits) + 1 + (uint64_t)keys + 2 * ((uint64_t)keys + 1);
        if (keys > TM_DB_MAX_KEYS || s->size < words * 4 || w[words - 1] != s->size - words * 4)
            return tm_db_fail(db, TM_DB_ERR_COUNT, "sketch table %u holds %llu bytes for %u keys and %u postings", t,
                              (unsigned long long)s->size, keys, posts);
        if (posts != v->patch_total)
            return tm_db_fail(db, TM_DB_ERR_COUNT, "sketch table %u has %u postings for %llu indexed patches", t,
                              posts, (unsigned long long)v->patch_total);
        tb->key_count = keys;
        tb->posting_count = posts;
        tb->dir_bits = dbits;
        tb->dir = w + 4;
        tb->keys = tb->dir + ((size_t)1 << dbits) + 1;
        tb->starts = tb->keys + keys;
        tb->offs = tb->starts + keys + 1;
        tb->stream = (const uint8_t *)(w + words);
        v->sub = 1;
        v->cursor = v->cursor2 = 0;
    }
    uint32_t keys = tb->key_count;
    if (v->sub == 1) {   /* keys strictly increasing sketch values; every key has postings */
        for (; v->cursor < keys && *spent < budget; v->cursor++) {
            uint32_t k = (uint32_t)v->cursor;
            *spent += TM_DB_VERIFY_COST_KEY;
            if (tb->keys[k] >= SKETCH_VALUE_LIMIT || (k && tb->keys[k] <= tb->keys[k - 1]))
                return tm_db_fail(db, TM_DB_ERR_TABLE, "sketch table %u's keys are not sorted sketch values", t);
            if (tb->starts[k + 1] <= tb->starts[k] || tb->offs[k + 1] <= tb->offs[k])
                return tm_db_fail(db, TM_DB_ERR_TABLE, "sketch table %u's posting ranges are not increasing", t);
        }
        if (v->cursor < keys) return TM_DB_OK;
        if (tb->starts[0] != 0 || tb->starts[keys] != tb->posting_count || tb->offs[0] != 0)
            return tm_db_fail(db, TM_DB_ERR_TABLE, "sketch table %u's posting ranges do not cover its postings", t);
        v->sub = 2;
        v->cursor = v->cursor2 = 0;
    }
    if (v->sub == 2) {   /* directory: dir[b] = first key whose top dir_bits bits are ≥ b */
        uint32_t nb = 1u << tb->dir_bits, k = (uint32_t)v->cursor2;
        for (; v->cursor <= nb && *spent < budget; v->cursor++) {
            uint32_t b = (uint32_t)v->cursor, k0 = k;
            while (k < keys && (tb->keys[k] >> (SKETCH_KEY_BITS - tb->dir_bits)) < b) k++;
            *spent += TM_DB_VERIFY_COST_KEY + (uint64_t)(k - k0) * TM_DB_VERIFY_COST_KEY;
            if (tb->dir[b] != (b == nb ? keys : k))
                return tm_db_fail(db, TM_DB_ERR_TABLE, "sketch table %u's directory is inconsistent", t);
        }
        v->cursor2 = k;
        if (v->cursor <= nb) return TM_DB_OK;
        v->sub = 3;
        v->cursor = v->cursor2 = 0;
    }
    /* every list: its count of gaps in exactly its bytes, increasing, inside
     * the patch grid of the images (cursor key, cursor2 postings of it
     * checked, list_byte and list_last where they end) */
    uint32_t limit = db->header->image_count * TM_DB_PATCHES_PER_IMAGE;
    while (v->cursor < keys && *spent < budget) {
        uint32_t k = (uint32_t)v->cursor, count = tb->starts[k + 1] - tb->starts[k];
        if (v->cursor2 == 0) {
            v->list_byte = tb->offs[k];
            v->list_last = 0;
        }
        uint64_t room = (budget - *spent) / TM_DB_VERIFY_COST_POSTING + 1, left = count - v->cursor2;
        uint32_t n = (uint32_t)(left > room ? room : left), bad;
        const uint8_t *end = tb->stream + tb->offs[k + 1];
        const uint8_t *q = tm_db_postings_check_part(tb->stream + v->list_byte, end, n, v->cursor2 == 0,
                                                     &v->list_last, limit, &bad);
        *spent += (uint64_t)n * TM_DB_VERIFY_COST_POSTING;
        if (!q || (v->cursor2 + n == count && q != end))
            return tm_db_fail(db, TM_DB_ERR_POSTING,
                              "sketch table %u has a damaged posting list, or posting 0x%08x (image count %u, grid %d)",
                              t, bad, db->header->image_count, TM_BICE_DB_GRID);
        v->list_byte = (uint64_t)(q - tb->stream);
        v->cursor2 += n;
        if (v->cursor2 == count) {
            v->cursor++;
            v->cursor2 = 0;
        }
    }
    if (v->cursor < keys) return TM_DB_OK;
    db->tables[t] = *tb;
    *done = 1;
    return TM_DB_OK;
}

/* The patch sketches (FORMAT.md §5.9): the indexed patches of all images
 * in image order (each image's patch_first and patch_count were checked
 * with the images), every one its 20 key indices, each inside its table's
 * keys (stage 1, cursor a patch), and its position, increasing within its
 * image (stage 2, cursor an image).  That they agree with the sketch
 * tables is the writer's promise; a file that breaks it gives poorer
 * hints, never a read outside the mapping. */
static tm_db_status_t check_patches(tm_db_t *db, uint64_t budget, uint64_t *spent, int *done)
{
    tm_db_verify_t *v = &db->verify;
    const tm_db_header_t *h = db->header;
    const tm_db_section_t *s = db->sec_patches;
    const uint32_t *w = (const uint32_t *)sec_data(db, s);
    uint64_t total = v->patch_total;
    if (v->sub == 0) {
        if (s->size < TM_DB_PATCH_HEAD || w[0] != total || w[1] != 0 ||
            s->size != TM_DB_PATCH_HEAD + total * TM_DB_PATCH_BYTES)
            return tm_db_fail(db, TM_DB_ERR_COUNT, "its patch sketches hold %llu bytes for %llu indexed patches",
                              (unsigned long long)s->size, (unsigned long long)total);
        v->sub = 1;
        v->cursor = 0;
    }
    const uint16_t *keys = (const uint16_t *)(w + 2);
    const uint8_t *pos = (const uint8_t *)(keys + (size_t)total * TM_MINHASH_N);
    if (v->sub == 1) {
        for (; v->cursor < total && *spent < budget; v->cursor++) {
            uint64_t p = v->cursor;
            *spent += TM_MINHASH_N * TM_DB_VERIFY_COST_VALUE;
            for (int t = 0; t < TM_MINHASH_N; t++)
                if (keys[p * TM_MINHASH_N + t] >= db->tables[t].key_count)
                    return tm_db_fail(db, TM_DB_ERR_TABLE, "its patch %llu has a sketch outside table %d",
                                      (unsigned long long)p, t);
        }
        if (v->cursor < total) return TM_DB_OK;
        v->sub = 2;
        v->cursor = 0;
    }
    for (; v->cursor < h->image_count && *spent < budget; v->cursor++) {
        uint32_t i = (uint32_t)v->cursor;
        const tm_db_image_rec_t *r = &db->images[i];
        *spent += TM_DB_VERIFY_COST_RECORD + (uint64_t)r->patch_count * TM_DB_VERIFY_COST_VALUE;
        for (uint32_t k = 0; k < r->patch_count; k++) {
            uint8_t q = pos[r->patch_first + k];
            if (q >= TM_DB_PATCHES_PER_IMAGE || (k && q <= pos[r->patch_first + k - 1]))
                return tm_db_fail(db, TM_DB_ERR_TABLE, "image %u's patch positions are out of order or range", i);
        }
    }
    if (v->cursor < h->image_count) return TM_DB_OK;
    db->patch_total = (uint32_t)total;
    db->patch_keys = keys;
    db->patch_pos = pos;
    *done = 1;
    return TM_DB_OK;
}

static tm_db_status_t job_check(tm_db_t *db, uint32_t j, uint64_t budget, uint64_t *spent, int *done)
{
    switch (j) {
    case JOB_SMALL: *spent += TM_DB_VERIFY_COST_RECORD; *done = 1; return check_small(db);
    case JOB_CLIPS: return check_clips(db, budget, spent, done);
    case JOB_IMAGES: return check_images(db, budget, spent, done);
    case JOB_PATCHES: return check_patches(db, budget, spent, done);
    default: return check_table(db, j - JOB_TABLE0, budget, spent, done);
    }
}

/* The parts whose jobs are all done once `jobs` are. */
static uint32_t parts_done(uint32_t jobs)
{
    return (jobs > JOB_CLIPS ? TM_DB_PART_MOTION : 0u) | (jobs >= JOB_COUNT ? TM_DB_PART_STATIC : 0u);
}

/* Asks the kernel to read [from, from + TM_DB_VERIFY_READAHEAD) of a
 * mapped file in the background, unless the last request covers most of
 * it.  Advice only: a failure changes nothing. */
static void read_ahead(tm_db_t *db, uint64_t from)
{
    tm_db_verify_t *v = &db->verify;
    if (from >= v->advised_from && from + TM_DB_VERIFY_READAHEAD / 2 < v->advised) return;
    uint64_t page = (uint64_t)sysconf(_SC_PAGESIZE), a = from & ~(page - 1);
    uint64_t end = from + TM_DB_VERIFY_READAHEAD < db->size ? from + TM_DB_VERIFY_READAHEAD : db->size;
    if (end <= a) return;
    madvise((void *)(db->map + a), (size_t)(end - a), MADV_WILLNEED);
    v->advised_from = from;
    v->advised = end;
}

/* Of the n bytes of a mapped file at `from`, how many from the start are
 * in memory (page granular; all of them when the kernel cannot say). */
static uint64_t resident_prefix(const tm_db_t *db, uint64_t from, uint64_t n)
{
    unsigned char vec[4096];
    uint64_t page = (uint64_t)sysconf(_SC_PAGESIZE), a = from & ~(page - 1);
    uint64_t len = from + n - a;
    if (len > sizeof vec * page) len = sizeof vec * page;
    if (mincore((void *)(db->map + a), (size_t)len, vec) != 0) return n;
    uint64_t k = 0, pages = (len + page - 1) / page;
    while (k < pages && (vec[k] & 1)) k++;
    uint64_t r = a + k * page > from ? a + k * page - from : 0;
    return r < n ? r : n;
}

/* Checksums the next bytes of the job's current section.  In a lazy open
 * of a mapped file a step takes only bytes the kernel has already read
 * and asks for the next ones, so it does not wait on slow storage; after
 * TM_DB_VERIFY_MAX_WAITS steps without any it reads a little anyway. */
static tm_db_status_t crc_step(tm_db_t *db, const tm_db_section_t *s, uint64_t budget, uint64_t *spent)
{
    tm_db_verify_t *v = &db->verify;
    int armv8 = (v->flags & TM_DB_OPEN_CRC_ARMV8) != 0;
    uint64_t per_kb = armv8 ? TM_DB_VERIFY_COST_CRC_KB_ARMV8 : TM_DB_VERIFY_COST_CRC_KB;
    uint64_t room = budget > *spent ? (budget - *spent) / per_kb * 1024 : 0;
    if (room < 4096) room = 4096;
    uint64_t n = s->size - v->pos < room ? s->size - v->pos : room;
    if (db->ops && n && (v->flags & TM_DB_OPEN_LAZY) && !v->eager) {
        read_ahead(db, s->offset + v->pos);
        uint64_t r = resident_prefix(db, s->offset + v->pos, n);
        if (r == 0 && v->waits < TM_DB_VERIFY_MAX_WAITS) {
            v->waits++;
            *spent = budget;   /* this step is over: the next one looks again */
            return TM_DB_OK;
        }
        n = r ? r : (n < TM_DB_VERIFY_WAIT_READ ? n : TM_DB_VERIFY_WAIT_READ);
    }
    v->waits = 0;
    v->crc = tm_db_crc32(v->crc, db->map + s->offset + v->pos, n, armv8);
    v->pos += n;
    *spent += (n * per_kb + 1023) / 1024 + 1;
    if (v->pos < s->size) return TM_DB_OK;
    if (v->crc != s->crc)
        return tm_db_fail(db, TM_DB_ERR_SECTION_CRC, "section %u (%s) is damaged; rebuild the file",
                          (unsigned)(s - db->sections), tm_db_section_name(s->kind));
    v->crc_sec++;
    v->pos = 0;
    v->crc = 0;
    return TM_DB_OK;
}

/* Spends about `budget` units, stopping early once `parts` (0: none) are
 * verified. */
static tm_db_status_t verify_run(tm_db_t *db, uint64_t budget, unsigned parts)
{
    tm_db_verify_t *v = &db->verify;
    if (db->err != TM_DB_OK) return db->err;
    if (!db->header) return TM_DB_ERR_ARGUMENT;
    uint64_t spent = 0;
    if (v->job < JOB_COUNT) v->steps++;
    while (v->job < JOB_COUNT && spent < budget) {
        const tm_db_section_t *s = job_section(db, v->job, v->crc_sec);
        tm_db_status_t e;
        int done = 0;
        if (s) e = crc_step(db, s, budget, &spent);
        else e = job_check(db, v->job, budget, &spent, &done);
        if (e != TM_DB_OK) {
            v->parts = 0;
            v->job = JOB_COUNT;
            v->units += spent;
            return e;
        }
        if (done) {
            v->job++;
            v->sub = v->crc_sec = 0;
            v->cursor = v->cursor2 = 0;
            v->parts = parts_done(v->job);
            if (parts && (v->parts & parts) == parts) break;
        }
    }
    v->units += spent;
    return TM_DB_OK;
}

tm_db_status_t tm_db_verify_step(tm_db_t *db, uint64_t budget) { return verify_run(db, budget, 0); }

tm_db_status_t tm_db_verify(tm_db_t *db, unsigned parts)
{
    if (db->err != TM_DB_OK || tm_db_verified(db, parts)) return db->err;
    db->verify.eager = 1;   /* the caller waits: read what is not in memory */
    tm_db_status_t e = verify_run(db, UINT64_MAX / 2, parts ? parts : TM_DB_PART_ALL);
    db->verify.eager = 0;
    return e;
}

int tm_db_verified(const tm_db_t *db, unsigned parts)
{
    return db->header && db->err == TM_DB_OK && (db->verify.parts & parts) == parts;
}

int tm_db_verify_done(const tm_db_t *db) { return !db->header || db->err != TM_DB_OK || db->verify.job >= JOB_COUNT; }
