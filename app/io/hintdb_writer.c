/* hintdb_writer.c — the hint database writer (io/hintdb_writer.h,
 * db-builder/FORMAT.md, design §5), used by db-builder and tests only; it
 * allocates.  Images, clips, views and skeleton are streamed to temporary
 * files and laid out at tm_db_writer_finish; sketch-table postings are
 * sorted externally (bounded memory) and k-way merged.  Output is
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

#include "shadow/hintdb_internal.h"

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
    /* edge images: kept as literal run code in `edges` while added, their
     * run patterns counted (pattern key -> count, open addressing), and
     * coded with the dictionary of the commonest at finish (FORMAT.md §6) */
    uint64_t *pat_key, *pat_count;
    size_t pat_cap, pat_used;
    int pat_failed;
    uint8_t rle[3 * TM_EDGE_PIXELS];   /* > worst case (2 bytes/pixel) */
    uint8_t dark[TM_EDGE_PIXELS];
    uint32_t *tkeys[TM_MINHASH_N];     /* each table's keys, at finish     */
    uint32_t tkey_count[TM_MINHASH_N];
    tm_db_status_t err;
    char message[TM_DB_MESSAGE_MAX];
};

static tm_db_status_t w_fail(tm_db_writer_t *w, tm_db_status_t e, const char *fmt, ...)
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

tm_db_status_t tm_db_writer_set_views(tm_db_writer_t *w, const float *yaw, uint32_t n)
{
    if (w->err) return w->err;
    if (w->views || n > 4096 || (n && !yaw)) return w_fail(w, TM_DB_ERR_ARGUMENT, "views set twice or too many");
    float bad;
    if (!all_within(yaw, n, -TM_DB_MAX_YAW, TM_DB_MAX_YAW, &bad))
        return w_fail(w, TM_DB_ERR_VALUE, "a view angle is %g, not a number of degrees within ±%g", (double)bad,
                      (double)TM_DB_MAX_YAW);
    w->views = malloc((n ? n : 1) * sizeof *yaw);
    if (!w->views) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for the views");
    if (n) memcpy(w->views, yaw, n * sizeof *yaw);
    w->view_count = n;
    return TM_DB_OK;
}

tm_db_status_t tm_db_writer_set_skeleton(tm_db_writer_t *w, const char *const *names,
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

tm_db_status_t tm_db_writer_add_clip(tm_db_writer_t *w, const tm_db_clip_in_t *c, uint32_t *out_index)
{
    return tm_db_writer_add_clip_flags(w, c, 0u, out_index);
}

tm_db_status_t tm_db_writer_add_clip_flags(tm_db_writer_t *w, const tm_db_clip_in_t *c,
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
        if (a[k].n && !a[k].p) return w_fail(w, TM_DB_ERR_CLIP, "clip \"%s\" lacks an array", c->name ? c->name : "?");
        float bad;
        if (a[k].n && !all_within(a[k].p, a[k].n, a[k].lo, a[k].hi, &bad))
            return w_fail(w, TM_DB_ERR_VALUE, "clip \"%s\"'s %s hold the value %g, outside [%g, %g]",
                          c->name ? c->name : "?", a[k].what, (double)bad, (double)a[k].lo, (double)a[k].hi);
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
        return w_fail(w, TM_DB_ERR_ARGUMENT, "an image was added without its data");
    if (w->image_count >= TM_DB_MAX_IMAGES)
        return w_fail(w, TM_DB_ERR_IMAGE, "more than %u images", TM_DB_MAX_IMAGES);
    if (img->mirrored > 1 || img->pose_known > 1 || img->view > 0xffff ||
        (img->clip != TM_DB_NO_CLIP && img->clip >= w->clip_count))
        return w_fail(w, TM_DB_ERR_IMAGE, "image \"%s\" has a field out of range", img->source ? img->source : "?");
    float bad;
    if (img->pose_known && !all_within(&img->pose[0][0], 2 * TM_DB_POSE_JOINTS, TM_DB_POSE_MIN, TM_DB_POSE_MAX, &bad))
        return w_fail(w, TM_DB_ERR_VALUE, "image \"%s\"'s pose has the value %g, outside [%g, %g] pixels",
                      img->source ? img->source : "?", (double)bad, (double)TM_DB_POSE_MIN, (double)TM_DB_POSE_MAX);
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
    if (w->pat_failed) return w_fail(w, TM_DB_ERR_NOMEM, "no memory to count edge patterns");
    if (rle_len > sizeof w->rle) return w_fail(w, TM_DB_ERR_EDGES, "an edge image does not compress");
    if (w->edges_size + rle_len > UINT32_MAX)
        return w_fail(w, TM_DB_ERR_EDGES, "the edge images exceed 4 GiB");
    tm_db_image_rec_t r;
    memset(&r, 0, sizeof r);
    if (str_intern(w, source, &r.source)) return w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings");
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
    int failed = tmp_write(w->edges, rle, rle_len) || tmp_write(w->images, &r, sizeof r);
    /* scratch patch sketches: the indexed ones, in grid order, 20 values
     * and the position each */
    for (int p = 0; p < TM_DB_PATCHES_PER_IMAGE && !failed; p++) {
        if (fwd[p][0] == TM_MINHASH_EMPTY) continue;
        uint32_t pos = (uint32_t)p;
        failed = tmp_write(w->patches, fwd[p], sizeof fwd[p]) || tmp_write(w->patches, &pos, 4);
    }
    if (failed)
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

tm_db_status_t tm_db_writer_append_db(tm_db_writer_t *w, const tm_db_t *src, int share_clips)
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
    tm_db_status_t e = TM_DB_OK;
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
    /* images: their edge images decoded and added as a new image's are,
     * so a merge of shards counts the same run patterns as a direct build */
    uint32_t image_base = w->image_count;
    for (uint32_t i = 0; i < h->image_count && !e; i++) {
        const tm_db_image_rec_t *r = &src->images[i];
        uint32_t source, fwd[TM_DB_PATCHES_PER_IMAGE][TM_MINHASH_N];
        if (str_remap(w, src, map, ns, r->source, &source)) { e = w_fail(w, TM_DB_ERR_NOMEM, "no memory for strings"); break; }
        if (tm_db_image_edges(src, i, w->dark) != 0) { e = w_fail(w, TM_DB_ERR_EDGES, "a shard's edge image %u is damaged", i); break; }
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
                    if (tmp_write(w->pairs[t], chunk, sizeof chunk))
                        return w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno));
                    fill = 0;
                }
            }
        }
        if (tmp_write(w->pairs[t], chunk, fill * sizeof *chunk))
            return w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno));
        if (tb->posting_count && run_record(w, t, tb->posting_count)) return w->err;
    }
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
 * keys, range starts, gap-coded lists and their byte offsets (four
 * scratch files, since the section needs the key count and the directory
 * before the keys), then header, directory, keys, starts, offsets, lists.
 * Memory: one read buffer per run, and the keys (kept for the patch
 * sketches). */
static tm_db_status_t table_write(tm_db_writer_t *w, out_stream_t *o, int t, tm_db_section_t *s,
                               FILE *scratch[4])
{
    uint32_t runs = w->run_count[t];
    qsort(w->buf[t], w->buf_len[t], sizeof *w->buf[t], cmp_u64);
    run_cursor_t *cur = calloc((size_t)runs + 1, sizeof *cur);
    uint32_t *heap = calloc((size_t)runs + 1, sizeof *heap);
    tm_db_status_t e = TM_DB_OK;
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
    for (int k = 0; k < 4; k++) scratch_reset(scratch[k]);
    uint64_t n = 0, bytes = 0;
    uint32_t keys = 0, prev = 0, last = 0;
    int failed = 0;
    while (hn) {
        run_cursor_t *c = &cur[heap[0]];
        uint64_t v = c->buf[c->i++];
        uint32_t key = (uint32_t)(v >> 32), posting = (uint32_t)v;
        if (n == 0 || key != prev) {
            uint32_t start = (uint32_t)n, off = (uint32_t)bytes;
            failed |= tmp_write(scratch[0], &key, 4) | tmp_write(scratch[1], &start, 4) |
                      tmp_write(scratch[3], &off, 4);
            keys++;
            prev = key;
            last = 0;
        }
        /* the list's gaps (the first from 0), LEB128 (FORMAT.md §5.8) */
        uint8_t gap[TM_DB_POSTING_BYTES];
        unsigned g = tm_db_posting_gap_put(posting - last, gap);
        failed |= tmp_write(scratch[2], gap, g);
        bytes += g;
        last = posting;
        n++;
        int got = cursor_fill(c);
        if (got < 0) { e = w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back"); goto done; }
        if (!got) heap[0] = heap[--hn];
        if (hn) heap_down(heap, hn, 0, cur);
    }
    uint32_t end = (uint32_t)n, bend = (uint32_t)bytes;
    failed |= tmp_write(scratch[1], &end, 4) | tmp_write(scratch[3], &bend, 4);
    if (failed) { e = w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno)); goto done; }
    if (n != w->patch_total) { e = w_fail(w, TM_DB_ERR_COUNT, "sketch table %d lost postings", t); goto done; }
    if (keys > TM_DB_MAX_KEYS || bytes > UINT32_MAX) {
        e = w_fail(w, TM_DB_ERR_TABLE, "sketch table %d has %u distinct values, more than the format's %u", t, keys,
                   TM_DB_MAX_KEYS);
        goto done;
    }
    /* about 8 keys per directory bucket: a short binary search after it */
    uint32_t dbits = 0;
    while (dbits < TM_DB_MAX_DIR_BITS && ((uint64_t)8 << dbits) < keys) dbits++;
    out_begin(o, s, TM_DB_SEC_SKETCH, (uint32_t)t);
    uint32_t hdr[4] = { (uint32_t)t, keys, (uint32_t)n, dbits };
    out_write(o, hdr, sizeof hdr);
    /* the keys, kept for the patch sketches' key indices */
    w->tkeys[t] = malloc(((size_t)keys + 1) * 4);
    w->tkey_count[t] = keys;
    if (!w->tkeys[t]) { e = w_fail(w, TM_DB_ERR_NOMEM, "no memory for the keys of sketch table %d", t); goto done; }
    if (fflush(scratch[0]) || fseek(scratch[0], 0, SEEK_SET) || fread(w->tkeys[t], 4, keys, scratch[0]) != keys) {
        e = w_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back");
        goto done;
    }
    /* directory: dir[b] = first key whose top bits are ≥ b */
    uint32_t nb = 1u << dbits, b = 0;
    for (uint32_t k = 0; k < keys; k++) {
        uint32_t bucket = w->tkeys[t][k] >> (SKETCH_KEY_BITS - dbits);
        for (; b <= bucket; b++) out_write(o, &k, 4);
    }
    for (; b <= nb; b++) out_write(o, &keys, 4);
    out_write(o, w->tkeys[t], (size_t)keys * 4);
    out_copy(o, scratch[1], ((uint64_t)keys + 1) * 4);
    out_copy(o, scratch[3], ((uint64_t)keys + 1) * 4);
    out_copy(o, scratch[2], bytes);
    out_end(o, s);
done:
    if (cur)
        for (uint32_t r = 0; r < runs; r++) free(cur[r].buf);
    free(cur);
    free(heap);
    return e;
}

/* The edge images' dictionary (FORMAT.md §6): the commonest run patterns
 * used at least 5 times (a token saves 2 bytes or more a use, an entry
 * costs 8), by count, ties by key, so the choice depends only on the
 * images, not on how they were added (shards merge to the same bytes). */
static int pattern_cmp(const void *a, const void *b)
{
    const uint64_t *x = a, *y = b;   /* count, key */
    if (x[0] != y[0]) return x[0] > y[0] ? -1 : 1;
    return x[1] < y[1] ? -1 : x[1] > y[1];
}

static tm_db_status_t edge_dict_pick(tm_db_writer_t *w, tm_db_edge_dict_t *d)
{
    uint64_t (*c)[2] = malloc((w->pat_used + 1) * sizeof *c);
    if (!c) return w_fail(w, TM_DB_ERR_NOMEM, "no memory to pick the edge patterns");
    size_t n = 0;
    for (size_t i = 0; i < w->pat_cap; i++)
        if (w->pat_key[i] && w->pat_count[i] >= 5) {
            c[n][0] = w->pat_count[i];
            c[n][1] = w->pat_key[i];
            n++;
        }
    qsort(c, n, sizeof *c, pattern_cmp);
    if (n > TM_DB_EDGE_DICT_MAX) n = TM_DB_EDGE_DICT_MAX;
    uint8_t pat[TM_DB_EDGE_DICT_MAX][TM_DB_EDGE_PATTERN];
    memset(pat, 0, sizeof pat);
    for (size_t k = 0; k < n; k++) {
        unsigned len = (unsigned)(c[k][1] >> 32);
        for (unsigned j = 0; j < len; j++)
            pat[k][j] = (uint8_t)(c[k][1] >> (4 * (TM_DB_EDGE_PATTERN - 1 - j)) & 15);
    }
    free(c);
    if (tm_db_edge_dict_init(d, (const uint8_t (*)[TM_DB_EDGE_PATTERN])pat, (uint32_t)n))
        return w_fail(w, TM_DB_ERR_EDGES, "the edge patterns cannot be listed");
    return TM_DB_OK;
}

/* Every image's scratch edge stream coded with the dictionary into eout,
 * and its record, with the new stream's place, into iout. */
static tm_db_status_t edges_transcode(tm_db_writer_t *w, const tm_db_edge_dict_t *d, FILE *eout, FILE *iout,
                                      uint64_t *size)
{
    if (fflush(w->images) || fseek(w->images, 0, SEEK_SET) || fflush(w->edges) || fseek(w->edges, 0, SEEK_SET))
        return w_fail(w, TM_DB_ERR_WRITE, "the edge images cannot be read back");
    uint64_t off = TM_DB_EDGE_HEAD + (uint64_t)d->count * TM_DB_EDGE_PATTERN;
    for (uint32_t i = 0; i < w->image_count; i++) {
        tm_db_image_rec_t r;
        if (fread(&r, sizeof r, 1, w->images) != 1 || r.edge_size > sizeof w->rle ||
            fread(w->rle, 1, r.edge_size, w->edges) != r.edge_size ||
            tm_db_edges_decode(NULL, 0, w->rle, r.edge_size, w->dark) != 0)
            return w_fail(w, TM_DB_ERR_WRITE, "the edge images cannot be read back");
        size_t len = tm_db_edges_encode(w->dark, d, w->rle, sizeof w->rle, NULL, NULL);
        if (len > sizeof w->rle || off + len > UINT32_MAX)
            return w_fail(w, TM_DB_ERR_EDGES, "the edge images exceed 4 GiB");
        r.edge_offset = (uint32_t)off;
        r.edge_size = (uint32_t)len;
        off += len;
        if (tmp_write(eout, w->rle, len) || tmp_write(iout, &r, sizeof r))
            return w_fail(w, TM_DB_ERR_WRITE, "the edge images cannot be written (%s)", strerror(errno));
    }
    *size = off - TM_DB_EDGE_HEAD - (uint64_t)d->count * TM_DB_EDGE_PATTERN;
    return TM_DB_OK;
}

/* The patch sketches section (FORMAT.md §5.9) from the scratch records
 * (20 values and the position of every indexed patch, in image order):
 * the values as key indices of their tables, then the positions. */
static tm_db_status_t patches_write(tm_db_writer_t *w, out_stream_t *o, tm_db_section_t *s)
{
    out_begin(o, s, TM_DB_SEC_PATCHES, 0);
    uint32_t head[2] = { (uint32_t)w->patch_total, 0 };
    out_write(o, head, sizeof head);
    for (int pass = 0; pass < 2; pass++) {
        if (fflush(w->patches) || fseek(w->patches, 0, SEEK_SET))
            return w_fail(w, TM_DB_ERR_WRITE, "the patch sketches cannot be read back");
        for (uint64_t p = 0; p < w->patch_total; p++) {
            uint32_t rec[TM_MINHASH_N + 1];
            if (fread(rec, sizeof rec, 1, w->patches) != 1)
                return w_fail(w, TM_DB_ERR_WRITE, "the patch sketches cannot be read back");
            if (pass == 1) {
                uint8_t pos = (uint8_t)rec[TM_MINHASH_N];
                out_write(o, &pos, 1);
                continue;
            }
            uint16_t idx[TM_MINHASH_N];
            for (int t = 0; t < TM_MINHASH_N; t++) {
                const uint32_t *k = w->tkeys[t];
                uint32_t lo = 0, hi = w->tkey_count[t];
                while (lo < hi) {
                    uint32_t mid = lo + (hi - lo) / 2;
                    if (k[mid] < rec[t]) lo = mid + 1; else hi = mid;
                }
                if (lo >= w->tkey_count[t] || k[lo] != rec[t])
                    return w_fail(w, TM_DB_ERR_COUNT, "a patch sketch is missing from sketch table %d", t);
                idx[t] = (uint16_t)lo;
            }
            out_write(o, idx, sizeof idx);
        }
    }
    out_end(o, s);
    return TM_DB_OK;
}

/* The fixed header of a finished file: the build parameters, the counts
 * and the size (its CRC is added by the caller, over the section table
 * too). */
static void header_fill(const tm_db_writer_t *w, tm_db_header_t *h, uint32_t count, uint64_t file_size)
{
    memset(h, 0, sizeof *h);
    memcpy(h->magic, TM_DB_MAGIC, 8);
    h->version = TM_DB_VERSION; h->byte_order = TM_DB_BYTE_ORDER; h->header_size = TM_DB_HEADER_SIZE;
    h->section_count = count; h->file_size = file_size;
    h->desc_variant = TM_BICE_ORIENT_BLUR; h->image_size = TM_EDGE_SIZE; h->patch_size = TM_BICE_PATCH;
    h->db_stride = TM_BICE_DB_STRIDE; h->query_stride = TM_BICE_QUERY_STRIDE;
    h->sketch_n = TM_MINHASH_N; h->sketch_k = TM_MINHASH_K; h->minhash_seed = TM_MINHASH_SEED;
    h->desc_bits = TM_BICE_BITS; h->desc_across = TM_BICE_ACROSS; h->desc_along = TM_BICE_ALONG;
    h->desc_orient = TM_BICE_ORIENT; h->desc_set_bits = TM_BICE_SET_BITS;
    h->blank_db_permille = TM_BICE_BLANK_DB_PERMILLE; h->blank_query_permille = TM_BICE_BLANK_QUERY_PERMILLE;
    h->fps = w->params.fps; h->view_count = w->view_count; h->joint_count = TM_DB_POSE_JOINTS;
    h->image_count = w->image_count; h->clip_count = w->clip_count; h->edge_format = TM_DB_EDGE_RUNS;
}

tm_db_status_t tm_db_writer_finish(tm_db_writer_t *w, char *msg, size_t msg_len)
{
    tm_db_status_t e = w->err;
    FILE *f = NULL;
    if (e == TM_DB_OK && w->patch_total > UINT32_MAX)
        e = w_fail(w, TM_DB_ERR_COUNT, "more than 2^32 patches");
    /* the loader's bound on distinct labels (interned: one offset each) */
    uint32_t labels[TM_DB_MAX_LABELS], n_labels = 0;
    for (uint32_t c = 0; c < w->clip_count && e == TM_DB_OK; c++) {
        uint32_t l = 0;
        while (l < n_labels && labels[l] != w->clips[c].label) l++;
        if (l < n_labels || w->clips[c].label == 0) continue;
        if (n_labels == TM_DB_MAX_LABELS)
            e = w_fail(w, TM_DB_ERR_CLIP, "its clips have more than %u different motion labels", TM_DB_MAX_LABELS);
        else labels[n_labels++] = w->clips[c].label;
    }
    if (e == TM_DB_OK && !(f = fopen(w->tmp_path, "wb")))
        e = w_fail(w, TM_DB_ERR_WRITE, "%s", strerror(errno));
    if (e == TM_DB_OK) {
        tm_db_section_t sec[TM_DB_WRITTEN_SECTIONS];
        uint32_t count = 8 + TM_MINHASH_N;
        out_stream_t o = { f, 0, 0, 0 };
        static const uint8_t zeros[TM_DB_HEADER_SIZE + TM_DB_WRITTEN_SECTIONS * TM_DB_SECTION_ENTRY];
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

        /* the edge images coded with their dictionary, and the image
         * records with the new streams' places */
        tm_db_edge_dict_t *dict = malloc(sizeof *dict);
        FILE *eout = tmpfile(), *iout = tmpfile();
        uint64_t edges_size = 0;
        if (!dict) e = w_fail(w, TM_DB_ERR_NOMEM, "no memory for the edge dictionary");
        else if (!eout || !iout) e = w_fail(w, TM_DB_ERR_WRITE, "temporary files cannot be created (%s)", strerror(errno));
        if (e == TM_DB_OK) e = edge_dict_pick(w, dict);
        if (e == TM_DB_OK) e = edges_transcode(w, dict, eout, iout, &edges_size);

        out_begin(&o, &sec[3], TM_DB_SEC_IMAGES, 0);
        if (e == TM_DB_OK) out_copy(&o, iout, (uint64_t)w->image_count * TM_DB_IMAGE_RECORD);
        out_end(&o, &sec[3]);

        out_begin(&o, &sec[4], TM_DB_SEC_CLIPS, 0);
        out_write(&o, w->clips, (size_t)w->clip_count * TM_DB_CLIP_RECORD);
        out_end(&o, &sec[4]);

        out_begin(&o, &sec[5], TM_DB_SEC_CLIP_DATA, 0);
        out_copy(&o, w->clip_data, w->clip_data_size);
        out_end(&o, &sec[5]);

        out_begin(&o, &sec[6], TM_DB_SEC_EDGES, 0);
        if (e == TM_DB_OK) {
            uint32_t ehead[2] = { dict->count, 0 };
            out_write(&o, ehead, sizeof ehead);
            out_write(&o, dict->pattern, (size_t)dict->count * TM_DB_EDGE_PATTERN);
            out_copy(&o, eout, edges_size);
        }
        out_end(&o, &sec[6]);
        free(dict);
        if (eout) fclose(eout);
        if (iout) fclose(iout);

        FILE *scratch[4] = { tmpfile(), tmpfile(), tmpfile(), tmpfile() };
        if (!scratch[0] || !scratch[1] || !scratch[2] || !scratch[3])
            e = w_fail(w, TM_DB_ERR_WRITE, "temporary files cannot be created (%s)", strerror(errno));
        for (int t = 0; t < TM_MINHASH_N && e == TM_DB_OK; t++)
            e = table_write(w, &o, t, &sec[7 + t], scratch);
        for (int k = 0; k < 4; k++)
            if (scratch[k]) fclose(scratch[k]);

        if (e == TM_DB_OK) e = patches_write(w, &o, &sec[7 + TM_MINHASH_N]);

        if (e == TM_DB_OK) {
            tm_db_header_t h;
            header_fill(w, &h, count, o.pos);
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
