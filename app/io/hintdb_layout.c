/* hintdb_layout.c — the hint database writer's last step,
 * tm_db_writer_finish (io/hintdb_writer.h, db-builder/FORMAT.md): header,
 * section table and sections laid out in order; each sketch table k-way
 * merged from its sorted runs and written with gap-coded lists; the edge
 * images coded with the dictionary of their commonest run patterns; the
 * patch sketches as key indices.  Used by db-builder and tests; it
 * allocates.
 *
 * Depends on io/hintdb_writer_internal.h, shadow/hintdb (codecs), zlib. */
#include "io/hintdb_writer_internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "shadow/hintdb_internal.h"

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
    qsort(w->buf[t], w->buf_len[t], sizeof *w->buf[t], tm_dbw_cmp_u64);
    run_cursor_t *cur = calloc((size_t)runs + 1, sizeof *cur);
    uint32_t *heap = calloc((size_t)runs + 1, sizeof *heap);
    tm_db_status_t e = TM_DB_OK;
    if (!cur || !heap) { e = tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory to merge sketch table %d", t); goto done; }
    if (fflush(w->pairs[t])) { e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back"); goto done; }
    uint64_t pos = 0;
    for (uint32_t r = 0; r < runs; r++) {
        cur[r].fd = fileno(w->pairs[t]);
        cur[r].pos = pos;
        cur[r].left = w->run_len[t][r];
        pos += w->run_len[t][r] * sizeof(uint64_t);
        if (!(cur[r].buf = malloc(TM_DB_WRITER_READ * sizeof(uint64_t)))) {
            e = tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory to merge sketch table %d", t);
            goto done;
        }
    }
    cur[runs].fd = -1;
    cur[runs].buf = w->buf[t];
    cur[runs].n = w->buf_len[t];
    uint32_t hn = 0;
    for (uint32_t r = 0; r <= runs; r++) {
        int got = cursor_fill(&cur[r]);
        if (got < 0) { e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back"); goto done; }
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
            failed |= tm_dbw_tmp_write(scratch[0], &key, 4) | tm_dbw_tmp_write(scratch[1], &start, 4) |
                      tm_dbw_tmp_write(scratch[3], &off, 4);
            keys++;
            prev = key;
            last = 0;
        }
        /* the list's gaps (the first from 0), LEB128 (FORMAT.md §5.8) */
        uint8_t gap[TM_DB_POSTING_BYTES];
        unsigned g = tm_db_posting_gap_put(posting - last, gap);
        failed |= tm_dbw_tmp_write(scratch[2], gap, g);
        bytes += g;
        last = posting;
        n++;
        int got = cursor_fill(c);
        if (got < 0) { e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back"); goto done; }
        if (!got) heap[0] = heap[--hn];
        if (hn) heap_down(heap, hn, 0, cur);
    }
    uint32_t end = (uint32_t)n, bend = (uint32_t)bytes;
    failed |= tm_dbw_tmp_write(scratch[1], &end, 4) | tm_dbw_tmp_write(scratch[3], &bend, 4);
    if (failed) { e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be written (%s)", strerror(errno)); goto done; }
    if (n != w->patch_total) { e = tm_dbw_fail(w, TM_DB_ERR_COUNT, "sketch table %d lost postings", t); goto done; }
    if (keys > TM_DB_MAX_KEYS || bytes > UINT32_MAX) {
        e = tm_dbw_fail(w, TM_DB_ERR_TABLE, "sketch table %d has %u distinct values, more than the format's %u", t, keys,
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
    if (!w->tkeys[t]) { e = tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for the keys of sketch table %d", t); goto done; }
    if (fflush(scratch[0]) || fseek(scratch[0], 0, SEEK_SET) || fread(w->tkeys[t], 4, keys, scratch[0]) != keys) {
        e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "the postings cannot be read back");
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
    if (!c) return tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory to pick the edge patterns");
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
        return tm_dbw_fail(w, TM_DB_ERR_EDGES, "the edge patterns cannot be listed");
    return TM_DB_OK;
}

/* Every image's scratch edge stream coded with the dictionary into eout,
 * and its record, with the new stream's place, into iout. */
static tm_db_status_t edges_transcode(tm_db_writer_t *w, const tm_db_edge_dict_t *d, FILE *eout, FILE *iout,
                                      uint64_t *size)
{
    if (fflush(w->images) || fseek(w->images, 0, SEEK_SET) || fflush(w->edges) || fseek(w->edges, 0, SEEK_SET))
        return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the edge images cannot be read back");
    uint64_t off = TM_DB_EDGE_HEAD + (uint64_t)d->count * TM_DB_EDGE_PATTERN;
    for (uint32_t i = 0; i < w->image_count; i++) {
        tm_db_image_rec_t r;
        if (fread(&r, sizeof r, 1, w->images) != 1 || r.edge_size > sizeof w->rle ||
            fread(w->rle, 1, r.edge_size, w->edges) != r.edge_size ||
            tm_db_edges_decode(NULL, 0, w->rle, r.edge_size, w->dark) != 0)
            return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the edge images cannot be read back");
        size_t len = tm_db_edges_encode(w->dark, d, w->rle, sizeof w->rle, NULL, NULL);
        if (len > sizeof w->rle || off + len > UINT32_MAX)
            return tm_dbw_fail(w, TM_DB_ERR_EDGES, "the edge images exceed 4 GiB");
        r.edge_offset = (uint32_t)off;
        r.edge_size = (uint32_t)len;
        off += len;
        if (tm_dbw_tmp_write(eout, w->rle, len) || tm_dbw_tmp_write(iout, &r, sizeof r))
            return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the edge images cannot be written (%s)", strerror(errno));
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
            return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the patch sketches cannot be read back");
        for (uint64_t p = 0; p < w->patch_total; p++) {
            uint32_t rec[TM_MINHASH_N + 1];
            if (fread(rec, sizeof rec, 1, w->patches) != 1)
                return tm_dbw_fail(w, TM_DB_ERR_WRITE, "the patch sketches cannot be read back");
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
                    return tm_dbw_fail(w, TM_DB_ERR_COUNT, "a patch sketch is missing from sketch table %d", t);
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
        e = tm_dbw_fail(w, TM_DB_ERR_COUNT, "more than 2^32 patches");
    /* the loader's bound on distinct labels (interned: one offset each) */
    uint32_t labels[TM_DB_MAX_LABELS], n_labels = 0;
    for (uint32_t c = 0; c < w->clip_count && e == TM_DB_OK; c++) {
        uint32_t l = 0;
        while (l < n_labels && labels[l] != w->clips[c].label) l++;
        if (l < n_labels || w->clips[c].label == 0) continue;
        if (n_labels == TM_DB_MAX_LABELS)
            e = tm_dbw_fail(w, TM_DB_ERR_CLIP, "its clips have more than %u different motion labels", TM_DB_MAX_LABELS);
        else labels[n_labels++] = w->clips[c].label;
    }
    if (e == TM_DB_OK && !(f = fopen(w->tmp_path, "wb")))
        e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "%s", strerror(errno));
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
        if (!dict) e = tm_dbw_fail(w, TM_DB_ERR_NOMEM, "no memory for the edge dictionary");
        else if (!eout || !iout) e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "temporary files cannot be created (%s)", strerror(errno));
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
            e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "temporary files cannot be created (%s)", strerror(errno));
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
            e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "writing failed (%s); is the disk full?", strerror(errno));
        if (e == TM_DB_OK && rename(w->tmp_path, w->path) != 0)
            e = tm_dbw_fail(w, TM_DB_ERR_WRITE, "%s", strerror(errno));
    }
    if (f) fclose(f);
    if (e != TM_DB_OK) remove(w->tmp_path);
    if (msg && msg_len) snprintf(msg, msg_len, "%s", e == TM_DB_OK ? "" : w->message);
    tm_dbw_free(w);
    return e;
}

