/* hintdb_writer_internal.h — what the database writer's two files share:
 * hintdb_writer.c (adding images, clips, shards to temporary files) and
 * hintdb_layout.c (laying the file out at tm_db_writer_finish).  Not for
 * other users.
 *
 * Depends on io/hintdb_writer.h, stdio. */
#ifndef TM_HINTDB_WRITER_INTERNAL_H
#define TM_HINTDB_WRITER_INTERNAL_H

#include <stdio.h>

#include "io/hintdb_writer.h"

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

/* Records the first failure (one sentence naming the file) and returns e. */
tm_db_status_t tm_dbw_fail(tm_db_writer_t *w, tm_db_status_t e, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Writes n bytes to a temporary file; 0 ok. */
int tm_dbw_tmp_write(FILE *f, const void *p, size_t n);
/* qsort order of u64 pairs (key << 32 | posting). */
int tm_dbw_cmp_u64(const void *a, const void *b);
/* Closes the temporary files and frees w. */
void tm_dbw_free(tm_db_writer_t *w);

#endif
