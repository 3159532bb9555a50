/* hintdb_writer.c — the hint database writer (io/hintdb_writer.h,
 * db-builder/FORMAT.md, design §5), used by db-builder and tests only; it
 * allocates.  Images, clips, views and skeleton are streamed to temporary
 * files here, and laid out at tm_db_writer_finish (hintdb_layout.c);
 * sketch-table postings are sorted externally (bounded memory).  Output is
 * deterministic: the same calls in the same order give the same bytes.
 *
 * Depends on shadow/hintdb.h (the format), zlib (crc32), stdio. */
#include "io/hintdb_writer.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "io/hintdb_writer_internal.h"
#include "shadow/hintdb_internal.h"



tm_db_status_t tm_dbw_fail(tm_db_writer_t *w, tm_db_status_t e, const char *fmt, ...)
{
    char detail[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(detail, sizeof detail, fmt, ap);
    va_end(ap);
    if (w->err == TM_DB_OK) {       /* keep the first failure */
        w->err = e;
        snprintf(w->message, sizeof w->message, "%.200s %s: %s.", w->path, tm_db_status_text(e), detail);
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

void tm_dbw_free(tm_db_writer_t *w)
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
    for (int t = 0; t < TM_MINHASH_N; t++) free(w->tkeys[t]);
    free(w->pat_key);
    free(w->pat_count);
    free(w->clips);
    free(w->views);
    free(w->str);
    free(w->slots);
    free(w);
}

tm_db_status_t tm_db_writer_open(tm_db_writer_t **out, const char *path,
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
        return tm_dbw_fail(w, TM_DB_ERR_BYTE_ORDER, "the writer only runs on little-endian machines");
    if (params->fps == 0 || params->fps > 1000)
        return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "the frame rate %u is out of range", params->fps);
    w->str_cap = 4096;
    w->str = malloc(w->str_cap);
    if (!w->str) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for the string table");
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
            return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for the posting buffers");
    if (!ok) return tm_dbw_fail(w, TM_DB_ERR_WRITE, "temporary files cannot be created (%s)", strerror(errno));
    return TM_DB_OK;
}

void tm_db_writer_set_run_size(tm_db_writer_t *w, uint32_t pairs)
{
    if (pairs < 16) pairs = 16;
    w->run_pairs = pairs < TM_DB_WRITER_RUN ? pairs : TM_DB_WRITER_RUN;
}

tm_db_status_t tm_db_writer_set_views(tm_db_writer_t *w, const float *yaw, uint32_t n)
{
    if (w->err) return w->err;
    if (w->views || n > 4096 || (n && !yaw)) return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "views set twice or too many");
    float bad;
    if (!all_within(yaw, n, -TM_DB_MAX_YAW, TM_DB_MAX_YAW, &bad))
        return tm_dbw_fail(w, TM_DB_ERR_VALUE, "a view angle is %g, not a number of degrees within ±%g", (double)bad,
                      (double)TM_DB_MAX_YAW);
    w->views = malloc((n ? n : 1) * sizeof *yaw);
    if (!w->views) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for the views");
    if (n) memcpy(w->views, yaw, n * sizeof *yaw);
    w->view_count = n;
    return TM_DB_OK;
}

tm_db_status_t tm_db_writer_set_skeleton(tm_db_writer_t *w, const char *const *names,
                                      const int *parents, uint32_t n)
{
    if (w->err) return w->err;
    if (n != TM_DB_POSE_JOINTS || !names || !parents)
        return tm_dbw_fail(w, TM_DB_ERR_SKELETON, "a skeleton needs exactly %d joints", TM_DB_POSE_JOINTS);
    for (uint32_t j = 0; j < n; j++) {
        if (parents[j] < -1 || parents[j] >= (int)j || (j == 0) != (parents[j] == -1))
            return tm_dbw_fail(w, TM_DB_ERR_SKELETON, "joint %u has parent %d (parents must come first)", j, parents[j]);
        uint32_t off;
        if (str_intern(w, names[j], &off)) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
        int32_t p = parents[j];
        w->joints[2 * j] = off;
        memcpy(&w->joints[2 * j + 1], &p, 4);
    }
    w->joint_count = n;
    return TM_DB_OK;
}

int tm_dbw_tmp_write(FILE *f, const void *p, size_t n)
{
    return n == 0 || fwrite(p, 1, n, f) == n ? 0 : -1;
}

int tm_dbw_cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static int run_record(tm_db_writer_t *w, int t, uint64_t len)
{
    if (w->run_count[t] == w->run_cap[t]) {
        uint32_t ncap = w->run_cap[t] ? w->run_cap[t] * 2 : 16;
        uint64_t *nr = realloc(w->run_len[t], ncap * sizeof *nr);
        if (!nr) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for the run list"), -1;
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
    qsort(w->buf[t], n, sizeof *w->buf[t], tm_dbw_cmp_u64);
    if (tm_dbw_tmp_write(w->pairs[t], w->buf[t], (size_t)n * sizeof *w->buf[t]))
        return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno)), -1;
    w->buf_len[t] = 0;
    return run_record(w, t, n);
}

tm_db_status_t tm_db_writer_add_clip(tm_db_writer_t *w, const tm_db_clip_in_t *c, uint32_t *out_index)
{
    return tm_db_writer_add_clip_flags(w, c, 0u, out_index);
}

tm_db_status_t tm_db_writer_add_clip_flags(tm_db_writer_t *w, const tm_db_clip_in_t *c,
                                        uint32_t flags, uint32_t *out_index)
{
    if (w->err) return w->err;
    if (flags & ~TM_DB_CLIP_FLAGS_KNOWN) return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "unknown clip flags 0x%x", flags);
    if (!c || !isfinite(c->fps) || c->fps <= 0.0f || c->fps > 10000.0f ||
        c->frame_count >= (1u << 24) || c->view_count >= (1u << 12) ||
        c->joint_count >= (1u << 12) || c->root_dim >= (1u << 12))
        return tm_dbw_fail(w, TM_DB_ERR_CLIP, "clip \"%s\" has a bad frame rate or counts", c && c->name ? c->name : "?");
    if (w->clip_count == w->clip_cap) {
        uint32_t ncap = w->clip_cap ? w->clip_cap * 2 : 16;
        tm_db_clip_rec_t *nc = realloc(w->clips, ncap * sizeof *nc);
        if (!nc) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for clip records");
        w->clips = nc;
        w->clip_cap = ncap;
    }
    tm_db_clip_rec_t r;
    memset(&r, 0, sizeof r);
    if (str_intern(w, c->name, &r.name) || str_intern(w, c->label, &r.label))
        return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
    r.fps = c->fps;
    r.flags = flags;
    r.frame_count = c->frame_count;
    r.view_count = c->view_count;
    r.joint_count = c->joint_count;
    r.root_dim = c->root_dim;
    /* the loader's bounds (hintdb.h, FORMAT.md §8): what is written loads */
    struct { const float *p; uint64_t n; uint64_t *off; const char *what; float lo, hi; } a[] = {
        { c->joints, (uint64_t)c->frame_count * c->view_count * c->joint_count * 2, &r.joints_offset, "joints",
          -TM_DB_MAX_LENGTH, TM_DB_MAX_LENGTH },
        { c->bones, c->joint_count, &r.bones_offset, "bone lengths", 0.0f, TM_DB_MAX_LENGTH },
        { c->root, (uint64_t)c->frame_count * c->root_dim, &r.root_offset, "root trajectory",
          -TM_DB_MAX_TRAVEL, TM_DB_MAX_TRAVEL },
        { c->view_yaw, c->view_count, &r.views_offset, "view angles", -TM_DB_MAX_YAW, TM_DB_MAX_YAW },
    };
    for (int k = 0; k < 4; k++) {
        if (a[k].n && !a[k].p) return tm_dbw_fail(w, TM_DB_ERR_CLIP, "clip \"%s\" lacks an array", c->name ? c->name : "?");
        float bad;
        if (a[k].n && !all_within(a[k].p, a[k].n, a[k].lo, a[k].hi, &bad))
            return tm_dbw_fail(w, TM_DB_ERR_VALUE, "clip \"%s\"'s %s hold the value %g, outside [%g, %g]",
                          c->name ? c->name : "?", a[k].what, (double)bad, (double)a[k].lo, (double)a[k].hi);
        *a[k].off = w->clip_data_size;
        if (tm_dbw_tmp_write(w->clip_data, a[k].p, a[k].n * 4))
            return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the clip data cannot be written (%s)", strerror(errno));
        w->clip_data_size += a[k].n * 4;
    }
    w->clips[w->clip_count] = r;
    if (out_index) *out_index = w->clip_count;
    w->clip_count++;
    return TM_DB_OK;
}

static tm_db_status_t image_put(tm_db_writer_t *w, const char *source, uint32_t clip, uint32_t frame,
                                unsigned view, unsigned mirrored, unsigned pose_known, const float *pose,
                                const uint8_t *darkness, const uint32_t (*fwd)[TM_MINHASH_N], uint32_t kept,
                                uint32_t *out_id);

tm_db_status_t tm_db_writer_add_image(tm_db_writer_t *w, const tm_db_image_in_t *img,
                                   const uint8_t *darkness,
                                   const tm_db_patch_t *patches, uint32_t patch_count,
                                   uint32_t *out_id)
{
    if (w->err) return w->err;
    if (!img || !darkness || (patch_count && !patches))
        return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "an image was added without its data");
    if (w->image_count >= TM_DB_MAX_IMAGES)
        return tm_dbw_fail(w, TM_DB_ERR_IMAGE, "more than %u images", TM_DB_MAX_IMAGES);
    if (img->mirrored > 1 || img->pose_known > 1 || img->view > 0xffff ||
        (img->clip != TM_DB_NO_CLIP && img->clip >= w->clip_count))
        return tm_dbw_fail(w, TM_DB_ERR_IMAGE, "image \"%s\" has a field out of range", img->source ? img->source : "?");
    float bad;
    if (img->pose_known && !all_within(&img->pose[0][0], 2 * TM_DB_POSE_JOINTS, TM_DB_POSE_MIN, TM_DB_POSE_MAX, &bad))
        return tm_dbw_fail(w, TM_DB_ERR_VALUE, "image \"%s\"'s pose has the value %g, outside [%g, %g] pixels",
                      img->source ? img->source : "?", (double)bad, (double)TM_DB_POSE_MIN, (double)TM_DB_POSE_MAX);
    uint32_t id = w->image_count;
    uint8_t used[TM_BICE_DB_GRID * TM_BICE_DB_GRID] = { 0 };
    uint32_t kept = 0;
    uint32_t fwd[TM_DB_PATCHES_PER_IMAGE][TM_MINHASH_N];
    memset(fwd, 0xff, sizeof fwd);          /* TM_MINHASH_EMPTY: not indexed */
    for (uint32_t p = 0; p < patch_count; p++) {
        const tm_db_patch_t *pt = &patches[p];
        if (pt->px >= TM_BICE_DB_GRID || pt->py >= TM_BICE_DB_GRID || used[pt->py * TM_BICE_DB_GRID + pt->px])
            return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "image \"%s\" has a repeated or out-of-grid patch", img->source ? img->source : "?");
        used[pt->py * TM_BICE_DB_GRID + pt->px] = 1;
        if (pt->sketch[0] == TM_MINHASH_EMPTY) continue;   /* empty descriptor: not indexed */
        uint32_t posting = tm_db_posting_make(id, pt->px, pt->py);
        for (int t = 0; t < TM_MINHASH_N; t++) {
            if (pt->sketch[t] >= SKETCH_VALUE_LIMIT)
                return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "a sketch value is out of range");
            if (w->buf_len[t] >= w->run_pairs && run_flush(w, t))
                return w->err;
            w->buf[t][w->buf_len[t]++] = (uint64_t)pt->sketch[t] << 32 | posting;
        }
        memcpy(fwd[pt->py * TM_BICE_DB_GRID + pt->px], pt->sketch, sizeof fwd[0]);
        kept++;
    }
    return image_put(w, img->source, img->clip, img->frame, img->view, img->mirrored, img->pose_known,
                     &img->pose[0][0], darkness, (const uint32_t (*)[TM_MINHASH_N])fwd, kept, out_id);
}

/* Counts one run pattern of an edge image (tm_db_edges_encode's note). */
static void pattern_note(void *ctx, uint64_t key)
{
    tm_db_writer_t *w = ctx;
    if ((w->pat_used + 1) * 2 > w->pat_cap) {
        size_t ncap = w->pat_cap ? w->pat_cap * 2 : 4096;
        uint64_t *nk = calloc(ncap, sizeof *nk), *nc = calloc(ncap, sizeof *nc);
        if (!nk || !nc) { free(nk); free(nc); w->pat_failed = 1; return; }
        for (size_t i = 0; i < w->pat_cap; i++) {
            if (!w->pat_key[i]) continue;
            size_t j = (w->pat_key[i] * 0x9E3779B97F4A7C15ull) >> 20 & (ncap - 1);
            while (nk[j]) j = (j + 1) & (ncap - 1);
            nk[j] = w->pat_key[i];
            nc[j] = w->pat_count[i];
        }
        free(w->pat_key);
        free(w->pat_count);
        w->pat_key = nk;
        w->pat_count = nc;
        w->pat_cap = ncap;
    }
    size_t j = (key * 0x9E3779B97F4A7C15ull) >> 20 & (w->pat_cap - 1);   /* keys are never 0 */
    while (w->pat_key[j] && w->pat_key[j] != key) j = (j + 1) & (w->pat_cap - 1);
    if (!w->pat_key[j]) { w->pat_key[j] = key; w->pat_used++; }
    w->pat_count[j]++;
}

/* The common part of add_image and append_db: the edge image (scratch
 * copy in literal run code, its patterns counted), the record and the
 * patch sketches (fwd[81][20], TM_MINHASH_EMPTY where not indexed). */
static tm_db_status_t image_put(tm_db_writer_t *w, const char *source, uint32_t clip, uint32_t frame,
                                unsigned view, unsigned mirrored, unsigned pose_known, const float *pose,
                                const uint8_t *darkness, const uint32_t (*fwd)[TM_MINHASH_N], uint32_t kept,
                                uint32_t *out_id)
{
    uint32_t id = w->image_count;
    uint8_t *rle = w->rle;
    size_t rle_len = tm_db_edges_encode(darkness, NULL, rle, sizeof w->rle, pattern_note, w);
    if (w->pat_failed) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory to count edge patterns");
    if (rle_len > sizeof w->rle) return tm_dbw_fail(w, TM_DB_ERR_EDGES, "an edge image does not compress");
    if (w->edges_size + rle_len > UINT32_MAX)
        return tm_dbw_fail(w, TM_DB_ERR_EDGES, "the edge images exceed 4 GiB");
    tm_db_image_rec_t r;
    memset(&r, 0, sizeof r);
    if (str_intern(w, source, &r.source)) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
    r.clip = clip;
    r.frame = frame;
    r.view = (uint16_t)view;
    r.mirrored = (uint8_t)mirrored;
    r.pose_known = (uint8_t)pose_known;
    r.edge_offset = (uint32_t)w->edges_size;
    r.edge_size = (uint32_t)rle_len;
    r.patch_count = kept;
    r.patch_first = (uint32_t)w->patch_total;
    if (pose_known) memcpy(r.pose, pose, sizeof r.pose);
    int failed = tm_dbw_tmp_write(w->edges, rle, rle_len) || tm_dbw_tmp_write(w->images, &r, sizeof r);
    /* scratch patch sketches: the indexed ones, in grid order, 20 values
     * and the position each */
    for (int p = 0; p < TM_DB_PATCHES_PER_IMAGE && !failed; p++) {
        if (fwd[p][0] == TM_MINHASH_EMPTY) continue;
        uint32_t pos = (uint32_t)p;
        failed = tm_dbw_tmp_write(w->patches, fwd[p], sizeof fwd[p]) || tm_dbw_tmp_write(w->patches, &pos, 4);
    }
    if (failed)
        return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the image data cannot be written (%s)", strerror(errno));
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

tm_db_status_t tm_db_writer_append_db(tm_db_writer_t *w, const tm_db_t *src, int share_clips)
{
    if (w->err) return w->err;
    if (!src || !src->header) return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "no database to append");
    const tm_db_header_t *h = src->header;
    if (h->fps != w->params.fps)
        return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "a shard was built at %u fps, this file at %u", h->fps, w->params.fps);
    if (h->view_count != w->view_count ||
        (w->view_count && memcmp(src->views, w->views, w->view_count * sizeof *w->views)))
        return tm_dbw_fail(w, TM_DB_ERR_ARGUMENT, "a shard has other projection views");
    if ((uint64_t)w->image_count + h->image_count > TM_DB_MAX_IMAGES)
        return tm_dbw_fail(w, TM_DB_ERR_IMAGE, "more than %u images", TM_DB_MAX_IMAGES);
    /* strings, in src's table order (see hintdb.h) */
    size_t ns = 0, cap = 64;
    str_map_t *map = malloc(cap * sizeof *map);
    if (!map) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
    for (uint64_t off = 1; off < src->sec_strings->size;) {
        const char *s = src->strings + off;
        size_t len = strlen(s);
        if (ns == cap) {
            str_map_t *nm = realloc(map, (cap *= 2) * sizeof *map);
            if (!nm) { free(map); return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings"); }
            map = nm;
        }
        map[ns].from = (uint32_t)off;
        if (str_intern(w, s, &map[ns].to)) { free(map); return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings"); }
        ns++;
        off += len + 1;
    }
    tm_db_status_t e = TM_DB_OK;
    /* clips */
    uint32_t clip_base = w->clip_count;
    if (share_clips) {
        clip_base = 0;
        if (h->clip_count != w->clip_count)
            e = tm_dbw_fail(w, TM_DB_ERR_CLIP, "a shard has %u clips and the first one %u", h->clip_count, w->clip_count);
        for (uint32_t c = 0; c < h->clip_count && !e; c++) {
            const tm_db_clip_rec_t *a = &src->clips[c], *b = &w->clips[c];
            uint32_t name, label;
            if (str_remap(w, src, map, ns, a->name, &name) || str_remap(w, src, map, ns, a->label, &label)) {
                e = tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
                break;
            }
            if (name != b->name || label != b->label || a->frame_count != b->frame_count ||
                a->view_count != b->view_count || a->flags != b->flags)
                e = tm_dbw_fail(w, TM_DB_ERR_CLIP, "clip %u differs between shards", c);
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
    /* images: their edge images decoded and added as a new image's are,
     * so a merge of shards counts the same run patterns as a direct build */
    uint32_t image_base = w->image_count;
    for (uint32_t i = 0; i < h->image_count && !e; i++) {
        const tm_db_image_rec_t *r = &src->images[i];
        uint32_t source, fwd[TM_DB_PATCHES_PER_IMAGE][TM_MINHASH_N];
        if (str_remap(w, src, map, ns, r->source, &source)) { e = tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for strings"); break; }
        if (tm_db_image_edges(src, i, w->dark) != 0) { e = tm_dbw_fail(w, TM_DB_ERR_EDGES, "a shard's edge image %u is damaged", i); break; }
        for (unsigned p = 0; p < TM_DB_PATCHES_PER_IMAGE; p++) tm_db_patch_sketch(src, i, p, fwd[p]);
        e = image_put(w, w->str + source, r->clip == TM_DB_NO_CLIP ? r->clip : r->clip + clip_base, r->frame,
                      r->view, r->mirrored, r->pose_known, &r->pose[0][0], w->dark,
                      (const uint32_t (*)[TM_MINHASH_N])fwd, r->patch_count, NULL);
    }
    free(map);
    if (e) return e;
    /* postings: each of src's tables is sorted, so it is one run here */
    for (int t = 0; t < TM_MINHASH_N; t++) {
        if (run_flush(w, t)) return w->err;
        const tm_db_table_t *tb = &src->tables[t];
        uint64_t chunk[1024];
        uint32_t fill = 0;
        for (uint32_t k = 0; k < tb->key_count; k++) {
            const uint8_t *l = tb->stream + tb->offs[k];
            uint32_t prev = 0;
            for (uint32_t p = tb->starts[k]; p < tb->starts[k + 1]; p++) {
                uint32_t posting;
                l = tm_db_postings_next(l, 1, &prev, &posting);
                chunk[fill++] = (uint64_t)tb->keys[k] << 32 | (posting + image_base * TM_DB_PATCHES_PER_IMAGE);
                if (fill == 1024) {
                    if (tm_dbw_tmp_write(w->pairs[t], chunk, sizeof chunk))
                        return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno));
                    fill = 0;
                }
            }
        }
        if (tm_dbw_tmp_write(w->pairs[t], chunk, fill * sizeof *chunk))
            return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno));
        if (tb->posting_count && run_record(w, t, tb->posting_count)) return w->err;
    }
    return TM_DB_OK;
}

void tm_db_writer_abort(tm_db_writer_t *w)
{
    if (!w) return;
    remove(w->tmp_path);
    tm_dbw_free(w);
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
