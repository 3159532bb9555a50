/* fuzz_hintdb.c — libFuzzer target for the hint database loader (design §9,
 * style.md §18).  The bytes become an anonymous in-memory file (memfd) that
 * tm_db_open opens through an ops table, so the real fstat + mmap path runs;
 * a file that passes validation is then read through every accessor, so a
 * check the loader forgot shows up as an out-of-bounds read under ASan.
 * The lazy open runs on the same bytes in small steps, the accessors
 * called between them, and must end as the eager open did.
 * Each input runs twice: as given, and with every CRC recomputed, because
 * random mutations almost never keep the checksums right and would
 * otherwise never reach the structural checks behind them.
 *
 * Build with clang -fsanitize=fuzzer,address, or without libFuzzer through
 * tests/fuzz/replay_main.c over tests/fuzz/corpus/hintdb/.  Linux (memfd). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include <zlib.h>

#include "shadow/hintdb.h"

static int g_fd = -1;

static int fuzz_open(const char *path, int flags) { return dup(g_fd); }
static int fuzz_fstat(int fd, struct stat *st) { return fstat(fd, st); }
static int fuzz_munmap(void *a, size_t l) { return munmap(a, l); }
static int fuzz_close(int fd) { return close(fd); }

static const tm_db_ops_t fuzz_ops = { fuzz_open, fuzz_fstat, mmap, fuzz_munmap, fuzz_close };

static uint8_t g_img[TM_EDGE_PIXELS];

static void db_touch_everything(const tm_db_t *db)
{
    volatile float sink = 0;
    for (uint32_t i = 0; i < tm_db_image_count(db); i++) {
        tm_db_image_t m;
        if (tm_db_image_get(db, i, &m) == 0) {
            sink += (float)strlen(m.source) + m.pose[TM_DB_POSE_JOINTS - 1][1];
            if (tm_db_image_edges(db, i, g_img) != 0) abort();   /* validated: must decode */
        }
    }
    for (uint32_t c = 0; c < tm_db_clip_count(db); c++) {
        tm_db_clip_t cl;
        if (tm_db_clip_get(db, c, &cl)) continue;
        sink += (float)strlen(cl.name) + (float)strlen(cl.label);
        uint64_t nj = (uint64_t)cl.frame_count * cl.view_count * cl.joint_count * 2;
        for (uint64_t k = 0; k < nj; k++) sink += cl.joints[k];
        for (uint32_t k = 0; k < cl.joint_count; k++) sink += cl.bones[k];
        for (uint64_t k = 0; k < (uint64_t)cl.frame_count * cl.root_dim; k++) sink += cl.root[k];
        for (uint32_t k = 0; k < cl.view_count; k++) sink += cl.view_yaw[k];
    }
    for (uint32_t j = 0; j < tm_db_joint_count(db); j++)
        sink += (float)strlen(tm_db_joint_name(db, j)) + (float)tm_db_joint_parent(db, j);
    for (uint32_t v = 0; v < tm_db_view_count(db); v++) sink += tm_db_view_yaw(db, v);
    for (int t = 0; t < TM_MINHASH_N; t++) {
        const tm_db_table_t *tb = &db->tables[t];
        for (uint32_t k = 0; k < tb->key_count; k++) {
            const uint8_t *post;
            uint32_t n = tm_db_lookup(db, t, tb->keys[k], &post), prev = 0;
            if (n == 0 || tm_db_key_index(db, t, tb->keys[k]) != k) abort();   /* every key is findable */
            for (uint32_t p = 0; p < n; p++) {
                uint32_t e;
                post = tm_db_postings_next(post, 1, &prev, &e);
                if (tm_db_posting_image(e) >= tm_db_image_count(db)) abort();
            }
            if (post != tb->stream + tb->offs[k + 1]) abort();   /* the list's bytes exactly */
        }
        const uint8_t *post;
        tm_db_lookup(db, t, 12345, &post);
    }
    /* the forward index and the edge runs, as the static hint reads them
     * (nothing while a lazy open has not verified the images) */
    for (uint32_t i = 0; i < tm_db_image_count(db); i++) {
        tm_db_edge_reader_t rd;
        if (!db->images) {
            if (tm_db_image_edges(db, i, g_img) == 0 || tm_db_edge_reader_begin(db, i, &rd) == 0) abort();
            continue;
        }
        const uint8_t *pos;
        const uint16_t *keys;
        uint32_t n = tm_db_image_patches(db, i, &pos, &keys);
        for (uint32_t k = 0; k < n; k++) {
            if (pos[k] >= TM_DB_PATCHES_PER_IMAGE) abort();
            for (int t = 0; t < TM_MINHASH_N; t++) sink += (float)db->tables[t].keys[keys[k * TM_MINHASH_N + t]];
        }
        if (tm_db_image_edges(db, i, g_img) != 0) abort();
        uint8_t lv[TM_DB_EDGE_RUN_MAX];
        uint32_t start, len, end = 0;
        if (tm_db_edge_reader_begin(db, i, &rd) != 0) abort();
        while ((len = tm_db_edge_reader_next(&rd, &start, lv)) != 0) {
            if (start < end || start + len > TM_EDGE_PIXELS) abort();
            for (uint32_t k = 0; k < len; k++)
                if (lv[k] < 1 || lv[k] > 15 || g_img[start + k] != 17 * lv[k]) abort();
            end = start + len;
        }
    }
    (void)sink;
}

/* Rewrites every in-range section CRC and then the header CRC. */
static void crcs_fix(uint8_t *b, size_t n)
{
    if (n < TM_DB_HEADER_SIZE) return;
    tm_db_header_t h;
    memcpy(&h, b, sizeof h);
    if (h.section_count > TM_DB_MAX_SECTIONS ||
        TM_DB_HEADER_SIZE + (size_t)h.section_count * TM_DB_SECTION_ENTRY > n)
        return;
    for (uint32_t i = 0; i < h.section_count; i++) {
        tm_db_section_t s;
        uint8_t *e = b + TM_DB_HEADER_SIZE + i * TM_DB_SECTION_ENTRY;
        memcpy(&s, e, sizeof s);
        if (s.offset > n || s.size > n - s.offset) continue;
        s.crc = (uint32_t)crc32_z(crc32(0L, Z_NULL, 0), b + s.offset, (z_size_t)s.size);
        memcpy(e, &s, sizeof s);
    }
    h.header_crc = 0;
    uLong crc = crc32(crc32(0L, Z_NULL, 0), (const Bytef *)&h, sizeof h);
    crc = crc32(crc, b + TM_DB_HEADER_SIZE, h.section_count * TM_DB_SECTION_ENTRY);
    h.header_crc = (uint32_t)crc;
    memcpy(b, &h, sizeof h);
}

/* The lazy open on the same bytes: every accessor may be called between
 * its steps (an unverified part reads as empty), and it ends where the
 * eager open ended. */
static void run_lazy(tm_db_status_t eager)
{
    static tm_db_t db;
    tm_db_status_t e = tm_db_open_ex(&db, "fuzz.tmdb", &fuzz_ops, TM_DB_OPEN_LAZY);
    int steps = 0;
    while (e == TM_DB_OK && !tm_db_verify_done(&db)) {
        if ((steps & (steps - 1)) == 0) db_touch_everything(&db);   /* at steps 0, 1, 2, 4, 8, ... */
        steps++;
        e = tm_db_verify_step(&db, 4000);
    }
    if (e != eager) abort();
    if (e == TM_DB_OK) {
        if (!tm_db_verified(&db, TM_DB_PART_ALL)) abort();
        db_touch_everything(&db);
    } else if (tm_db_message(&db)[0] == 0) {
        abort();
    }
    tm_db_close(&db);
}

static void run_one(const uint8_t *data, size_t size)
{
    if (ftruncate(g_fd, 0) != 0 || pwrite(g_fd, data, size, 0) != (ssize_t)size) return;
    tm_db_t db;
    tm_db_status_t e = tm_db_open(&db, "fuzz.tmdb", &fuzz_ops);
    if (e == TM_DB_OK) {
        db_touch_everything(&db);
        tm_db_close(&db);
    } else if (tm_db_message(&db)[0] == 0) {
        abort();                                  /* every refusal says why */
    }
    run_lazy(e);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (g_fd < 0) g_fd = memfd_create("fuzz_hintdb", 0);
    if (g_fd < 0) return 0;
    run_one(data, size);
    uint8_t *copy = malloc(size ? size : 1);
    if (!copy) return 0;
    memcpy(copy, data, size);
    crcs_fix(copy, size);
    run_one(copy, size);
    free(copy);
    return 0;
}
