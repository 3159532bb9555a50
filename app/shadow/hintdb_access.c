/* hintdb_access.c — reading an open hint database (hintdb.h): sketch-table
 * lookups (the static hint's hot path: a descriptor's twenty lookups are
 * interleaved so their cache misses overlap), the forward index of patch
 * sketches, image, view, skeleton, clip and label records.  Everything
 * points into the mapping, which the loader (hintdb.c) has validated, so
 * nothing here can read outside it; the records of a part a lazy open has
 * not verified yet read as absent.
 *
 * Depends on hintdb.h. */
#include "hintdb_internal.h"

#include <string.h>

/* ---- accessors ------------------------------------------------------------- */

/* Binary search of key among table keys [lo, hi) (the directory's range):
 * its index, or UINT32_MAX when absent. */
static inline uint32_t key_search(const tm_db_table_t *tb, uint32_t key, uint32_t lo, uint32_t hi)
{
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        uint32_t k = tb->keys[mid];
        if (k == key) return mid;
        if (k < key) lo = mid + 1; else hi = mid;
    }
    return UINT32_MAX;
}

/* The same, and the key's posting count, *out its list (left alone when
 * absent). */
static inline uint32_t table_search(const tm_db_table_t *tb, uint32_t key, uint32_t lo, uint32_t hi,
                                    const uint8_t **out)
{
    uint32_t k = key_search(tb, key, lo, hi);
    if (k == UINT32_MAX) return 0;
    *out = tb->stream + tb->offs[k];
    return tb->starts[k + 1] - tb->starts[k];
}

static uint32_t key_find(const tm_db_t *db, int t, uint32_t key)
{
    if (!db->header || t < 0 || t >= TM_MINHASH_N || key >= SKETCH_VALUE_LIMIT) return UINT32_MAX;
    const tm_db_table_t *tb = &db->tables[t];
    if (!tb->dir) return UINT32_MAX;   /* not verified yet */
    uint32_t b = key >> (SKETCH_KEY_BITS - tb->dir_bits);
    return key_search(tb, key, tb->dir[b], tb->dir[b + 1]);
}

uint32_t tm_db_lookup(const tm_db_t *db, int t, uint32_t key, const uint8_t **out)
{
    *out = NULL;
    uint32_t k = key_find(db, t, key);
    if (k == UINT32_MAX) return 0;
    const tm_db_table_t *tb = &db->tables[t];
    *out = tb->stream + tb->offs[k];
    return tb->starts[k + 1] - tb->starts[k];
}

uint32_t tm_db_lookup_postings(const tm_db_t *db, int t, uint32_t key, uint32_t *out, uint32_t cap)
{
    const uint8_t *l;
    uint32_t n = tm_db_lookup(db, t, key, &l), prev = 0;
    if (n) tm_db_postings_next(l, n < cap ? n : cap, &prev, out);
    return n;
}

uint32_t tm_db_key_index(const tm_db_t *db, int t, uint32_t key)
{
    uint32_t k = key_find(db, t, key);
    return k == UINT32_MAX ? TM_DB_NO_KEY : k;
}

uint32_t tm_db_image_patches(const tm_db_t *db, uint32_t i, const uint8_t **pos, const uint16_t **keys)
{
    *pos = NULL;
    *keys = NULL;
    if (i >= tm_db_image_count(db) || !db->patch_keys) return 0;
    const tm_db_image_rec_t *r = &db->images[i];
    *pos = db->patch_pos + r->patch_first;
    *keys = db->patch_keys + (size_t)r->patch_first * TM_MINHASH_N;
    return r->patch_count;
}

int tm_db_patch_sketch(const tm_db_t *db, uint32_t i, unsigned pos, uint32_t out[TM_MINHASH_N])
{
    const uint8_t *ps;
    const uint16_t *ks;
    uint32_t n = tm_db_image_patches(db, i, &ps, &ks);
    for (int t = 0; t < TM_MINHASH_N; t++) out[t] = TM_MINHASH_EMPTY;
    for (uint32_t k = 0; k < n; k++)
        if (ps[k] == pos) {
            for (int t = 0; t < TM_MINHASH_N; t++) out[t] = db->tables[t].keys[ks[k * TM_MINHASH_N + t]];
            return 0;
        }
    return -1;
}

void tm_db_lookup_all(const tm_db_t *db, const uint32_t key[TM_MINHASH_N],
                      const uint8_t *out[TM_MINHASH_N], uint32_t len[TM_MINHASH_N])
{
    /* the twenty searches interleaved: every table's directory entry is
     * asked for first, then every first probe, so their cache misses
     * overlap instead of following one another */
    uint32_t lo[TM_MINHASH_N], hi[TM_MINHASH_N];
    for (int t = 0; t < TM_MINHASH_N; t++) {
        out[t] = NULL;
        len[t] = 0;
        lo[t] = hi[t] = 0;
        if (!db->header || key[t] >= SKETCH_VALUE_LIMIT || !db->tables[t].dir) continue;
        const tm_db_table_t *tb = &db->tables[t];
        __builtin_prefetch(&tb->dir[key[t] >> (SKETCH_KEY_BITS - tb->dir_bits)]);
    }
    for (int t = 0; t < TM_MINHASH_N; t++) {
        if (!db->header || key[t] >= SKETCH_VALUE_LIMIT || !db->tables[t].dir) continue;
        const tm_db_table_t *tb = &db->tables[t];
        uint32_t b = key[t] >> (SKETCH_KEY_BITS - tb->dir_bits);
        lo[t] = tb->dir[b];
        hi[t] = tb->dir[b + 1];
        __builtin_prefetch(&tb->keys[lo[t] + (hi[t] - lo[t]) / 2]);
    }
    for (int t = 0; t < TM_MINHASH_N; t++)
        if (hi[t] > lo[t]) len[t] = table_search(&db->tables[t], key[t], lo[t], hi[t], &out[t]);
}

/* The header's counts are trusted only once their records are verified:
 * before that (a lazy open) the images and the clips read as none, so a
 * loop over a damaged header's count costs nothing. */
uint32_t tm_db_image_count(const tm_db_t *db) { return db->header && db->images ? db->header->image_count : 0; }

int tm_db_image_get(const tm_db_t *db, uint32_t i, tm_db_image_t *out)
{
    if (i >= tm_db_image_count(db) || !db->images || !db->strings) return -1;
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
    if (i >= tm_db_image_count(db) || !db->images) return -1;
    const tm_db_image_rec_t *r = &db->images[i];
    return tm_db_edges_decode(db->edge_dict, db->edge_dict_count, db->edges + r->edge_offset, r->edge_size, out);
}

uint32_t tm_db_view_count(const tm_db_t *db) { return db->header ? db->header->view_count : 0; }

float tm_db_view_yaw(const tm_db_t *db, uint32_t v)
{
    return v < tm_db_view_count(db) && db->views ? db->views[v] : 0.0f;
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

uint32_t tm_db_clip_count(const tm_db_t *db) { return db->header && db->clips ? db->header->clip_count : 0; }

int tm_db_clip_get(const tm_db_t *db, uint32_t c, tm_db_clip_t *out)
{
    if (c >= tm_db_clip_count(db) || !db->clips || !db->strings) return -1;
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

uint32_t tm_db_clip_flags(const tm_db_t *db, uint32_t c)
{
    return c < tm_db_clip_count(db) && db->clips ? db->clips[c].flags : 0u;
}

/* The loader lists the distinct labels once (tm_db_t.label_clip). */
uint32_t tm_db_label_count(const tm_db_t *db) { return db->header ? db->label_count : 0; }

const char *tm_db_label_name(const tm_db_t *db, uint32_t i)
{
    if (i >= tm_db_label_count(db)) return NULL;
    return db->strings + db->clips[db->label_clip[i]].label;
}
