/* hintdb_access.c — reading an open hint database (hintdb.h): sketch-table
 * lookups (the static hint's hot path: a descriptor's twenty lookups are
 * interleaved so their cache misses overlap), image, view, skeleton, clip
 * and label records.  Everything points into the mapping, which the loader
 * (hintdb.c) has validated, so nothing here can read outside it; the
 * records of a part a lazy open has not verified yet read as absent.
 *
 * Depends on hintdb.h. */
#include "hintdb_internal.h"

#include <string.h>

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
    if (!tb->dir) return 0;   /* not verified yet */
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

uint32_t tm_db_image_count(const tm_db_t *db) { return db->header ? db->header->image_count : 0; }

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
    return tm_db_rle4_decode(db->edges + r->edge_offset, r->edge_size, out);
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

uint32_t tm_db_clip_count(const tm_db_t *db) { return db->header ? db->header->clip_count : 0; }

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
