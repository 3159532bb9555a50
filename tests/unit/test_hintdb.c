/* test_hintdb.c — the hint database file (design §5):
 * round trip, reproducibility, the corruption sweep (truncation and bit
 * flips: every damaged file refused with a message, never a crash, by the
 * eager open and by the lazy one checked in small steps alike), the
 * version / byte-order / parameter refusals, failing system calls through
 * the ops table, and a real build over 50 of the shared edge images with a
 * self-query (a tiny vote loop, not the query engine of static_hint.h).
 *
 * Run once by hand under valgrind or with -fsanitize=address. */
#include "tm_test.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#include "draw_helpers.h"
#include "shadow/hintdb.h"
#include "io/hintdb_writer.h"

static tm_edgemap_work_t g_ework;
static tm_bice_work_t g_bwork;
static tm_minhash_t g_mh;
static tm_edgemap_t g_em;
static uint8_t g_img[TM_EDGE_PIXELS];
static char g_dir[1024];

static int setup(void **state)
{
    tm_edgemap_work_init(&g_ework);
    tm_bice_work_init(&g_bwork);
    tm_minhash_init(&g_mh, TM_MINHASH_SEED);
    const char *d = tm_test_tmpdir("hintdb");
    if (!d) return -1;
    snprintf(g_dir, sizeof g_dir, "%s", d);
    return 0;
}

static const char *tmp_path(const char *name)
{
    static char p[2][1200];
    static int k;
    k ^= 1;
    snprintf(p[k], sizeof p[k], "%s/%s", g_dir, name);
    return p[k];
}

/* A synthetic stick figure, different per seed. */
static void image_figure(uint8_t *img, int seed)
{
    memset(img, 255, TM_EDGE_PIXELS);
    float s = (float)(seed % 7) * 6.0f;
    image_line(img, 150, 60, 150 + s, 170, 3);          /* body */
    image_line(img, 150, 90, 100 - s, 140, 2);          /* arms */
    image_line(img, 150, 90, 200, 140 + s, 2);
    image_line(img, 150 + s, 170, 110, 260 - s, 3);     /* legs */
    image_line(img, 150 + s, 170, 190 + s, 260, 3);
    image_line(img, 135, 45, 165, 45, 2);                /* head */
    image_line(img, 135, 45, 150, 25 + s / 2, 2);
}

static void grey_to_darkness(const uint8_t *grey, uint8_t *dark)
{
    for (int i = 0; i < TM_EDGE_PIXELS; i++) dark[i] = (uint8_t)(255 - grey[i]);
}

/* ---- a small database with everything in it -------------------------------- */

#define SMALL_IMAGES 3
static const char *const k_joint_names[TM_DB_POSE_JOINTS] = {
    "root", "spine", "neck", "head", "l_shoulder", "l_elbow", "l_wrist",
    "r_shoulder", "r_elbow", "r_wrist", "l_hip", "l_knee", "l_ankle",
    "r_hip", "r_knee", "r_ankle",
};
static const int k_parents[TM_DB_POSE_JOINTS] = { -1, 0, 1, 2, 1, 4, 5, 1, 7, 8, 0, 10, 11, 0, 13, 14 };
static const float k_views[3] = { 0.0f, 90.0f, 270.0f };

typedef struct {
    float joints[4 * 3 * TM_DB_POSE_JOINTS * 2];
    float bones[TM_DB_POSE_JOINTS];
    float root[4 * 6];
    float yaw[3];
} clip_arrays_t;
static clip_arrays_t g_clip;
static tm_db_patch_t g_patches[SMALL_IMAGES][TM_BICE_DB_GRID * TM_BICE_DB_GRID];
static uint32_t g_patch_n[SMALL_IMAGES];
static uint8_t g_dark[SMALL_IMAGES][TM_EDGE_PIXELS];

static void small_db_write(const char *path, int images)
{
    tm_db_writer_t *w;
    tm_db_writer_params_t p = { 12 };
    assert_int_equal(tm_db_writer_open(&w, path, &p), TM_DB_OK);
    assert_int_equal(tm_db_writer_set_views(w, k_views, 3), TM_DB_OK);
    assert_int_equal(tm_db_writer_set_skeleton(w, k_joint_names, k_parents, TM_DB_POSE_JOINTS), TM_DB_OK);
    for (size_t i = 0; i < sizeof g_clip.joints / 4; i++) g_clip.joints[i] = (float)i * 0.25f - 3.0f;
    for (int i = 0; i < TM_DB_POSE_JOINTS; i++) g_clip.bones[i] = i ? 0.1f * (float)i : 0.0f;
    for (int i = 0; i < 24; i++) g_clip.root[i] = (float)i * 0.01f;
    memcpy(g_clip.yaw, k_views, sizeof g_clip.yaw);
    tm_db_clip_in_t c = { "walk 02_01", "walk", 12.0f, 4, 3, TM_DB_POSE_JOINTS, 6,
                          g_clip.joints, g_clip.bones, g_clip.root, g_clip.yaw };
    uint32_t ci = 99;
    assert_int_equal(tm_db_writer_add_clip(w, &c, &ci), TM_DB_OK);
    assert_int_equal(ci, 0);
    tm_db_clip_in_t c2 = { "jump", "jump", 30.0f, 0, 0, 0, 0, NULL, NULL, NULL, NULL };
    assert_int_equal(tm_db_writer_add_clip(w, &c2, &ci), TM_DB_OK);
    assert_int_equal(ci, 1);
    for (int i = 0; i < images; i++) {
        image_figure(g_img, i);
        tm_edgemap_compute(&g_em, g_img, &g_ework);
        int k = i % SMALL_IMAGES;
        g_patch_n[k] = tm_db_describe_image(&g_em, &g_bwork, &g_mh, g_patches[k]);
        assert_true(g_patch_n[k] > 0);
        grey_to_darkness(g_img, g_dark[k]);
        tm_db_image_in_t m;
        memset(&m, 0, sizeof m);
        char src[64];
        snprintf(src, sizeof src, "synthetic/figure-%d.png", i);
        m.source = src;
        m.clip = i == 1 ? 0 : TM_DB_NO_CLIP;
        m.frame = (uint32_t)i * 3;
        m.view = (unsigned)i % 3;
        m.mirrored = i == 2;
        m.pose_known = i == 1;
        for (int j = 0; j < TM_DB_POSE_JOINTS; j++) { m.pose[j][0] = 100.0f + j; m.pose[j][1] = 50.0f + 2 * j; }
        uint32_t id;
        assert_int_equal(tm_db_writer_add_image(w, &m, g_dark[k], g_patches[k], g_patch_n[k], &id), TM_DB_OK);
        assert_int_equal(id, (uint32_t)i);
    }
    char msg[TM_DB_MESSAGE_MAX];
    tm_db_status_t e = tm_db_writer_finish(w, msg, sizeof msg);
    if (e) fail_msg("%s", msg);
}

static void test_roundtrip(void **state)
{
    const char *path = tmp_path("small.tmdb");
    small_db_write(path, SMALL_IMAGES);
    tm_db_t db;
    tm_db_status_t e = tm_db_open(&db, path, NULL);
    if (e) fail_msg("%s", tm_db_message(&db));
    const tm_db_header_t *h = db.header;
    assert_int_equal(h->version, TM_DB_VERSION);
    assert_int_equal(h->patch_size, 60);
    assert_int_equal(h->db_stride, 30);
    assert_int_equal(h->query_stride, 15);
    assert_int_equal(h->sketch_n, 20);
    assert_int_equal(h->sketch_k, 3);
    assert_int_equal(h->desc_bits, 432);
    assert_int_equal(h->image_size, 300);
    assert_int_equal(h->fps, 12);
    assert_int_equal(h->minhash_seed, TM_MINHASH_SEED);
    for (uint32_t i = 0; i < h->section_count; i++) assert_int_equal(db.sections[i].offset % 64, 0);
    /* views and skeleton */
    assert_int_equal(tm_db_view_count(&db), 3);
    for (int v = 0; v < 3; v++) assert_true(tm_db_view_yaw(&db, (uint32_t)v) == k_views[v]);
    assert_int_equal(tm_db_joint_count(&db), TM_DB_POSE_JOINTS);
    for (uint32_t j = 0; j < TM_DB_POSE_JOINTS; j++) {
        assert_string_equal(tm_db_joint_name(&db, j), k_joint_names[j]);
        assert_int_equal(tm_db_joint_parent(&db, j), k_parents[j]);
    }
    assert_null(tm_db_joint_name(&db, TM_DB_POSE_JOINTS));
    /* clips */
    assert_int_equal(tm_db_clip_count(&db), 2);
    tm_db_clip_t c;
    assert_int_equal(tm_db_clip_get(&db, 0, &c), 0);
    assert_string_equal(c.name, "walk 02_01");
    assert_string_equal(c.label, "walk");
    assert_true(c.fps == 12.0f);
    assert_int_equal(c.frame_count, 4);
    assert_int_equal(c.view_count, 3);
    assert_int_equal(c.joint_count, TM_DB_POSE_JOINTS);
    assert_int_equal(c.root_dim, 6);
    assert_memory_equal(c.joints, g_clip.joints, sizeof g_clip.joints);
    assert_memory_equal(c.bones, g_clip.bones, sizeof g_clip.bones);
    assert_memory_equal(c.root, g_clip.root, sizeof g_clip.root);
    assert_memory_equal(c.view_yaw, g_clip.yaw, sizeof g_clip.yaw);
    assert_int_equal(tm_db_clip_get(&db, 1, &c), 0);
    assert_string_equal(c.name, "jump");
    assert_int_equal(c.frame_count, 0);
    assert_int_equal(tm_db_clip_get(&db, 2, &c), -1);
    /* images */
    assert_int_equal(tm_db_image_count(&db), SMALL_IMAGES);
    static uint8_t dec[TM_EDGE_PIXELS];
    for (uint32_t i = 0; i < SMALL_IMAGES; i++) {
        tm_db_image_t m;
        assert_int_equal(tm_db_image_get(&db, i, &m), 0);
        char src[64];
        snprintf(src, sizeof src, "synthetic/figure-%u.png", i);
        assert_string_equal(m.source, src);
        assert_int_equal(m.clip, i == 1 ? 0 : TM_DB_NO_CLIP);
        assert_int_equal(m.frame, i * 3);
        assert_int_equal(m.view, i % 3);
        assert_int_equal(m.mirrored, i == 2);
        assert_int_equal(m.pose_known, i == 1);
        assert_int_equal(m.patch_count, g_patch_n[i]);
        for (int j = 0; j < TM_DB_POSE_JOINTS; j++) {
            assert_true(m.pose[j][0] == (i == 1 ? 100.0f + j : 0.0f));
            assert_true(m.pose[j][1] == (i == 1 ? 50.0f + 2 * j : 0.0f));
        }
        assert_int_equal(tm_db_image_edges(&db, i, dec), 0);
        for (int p = 0; p < TM_EDGE_PIXELS; p++)       /* 16 levels */
            assert_int_equal(dec[p], 17 * ((g_dark[i][p] + 8) / 17));
        /* every patch sketch finds this image's posting in every table */
        for (uint32_t k = 0; k < g_patch_n[i]; k++)
            for (int t = 0; t < TM_MINHASH_N; t++) {
                static uint32_t post[SMALL_IMAGES * TM_DB_PATCHES_PER_IMAGE];
                uint32_t n = tm_db_lookup_postings(&db, t, g_patches[i][k].sketch[t], post,
                                                   SMALL_IMAGES * TM_DB_PATCHES_PER_IMAGE);
                assert_true(n > 0 && n <= SMALL_IMAGES * TM_DB_PATCHES_PER_IMAGE);
                for (uint32_t q = 1; q < n; q++) assert_true(post[q] > post[q - 1]);
                uint32_t want = tm_db_posting_make(i, g_patches[i][k].px, g_patches[i][k].py);
                int found = 0;
                for (uint32_t q = 0; q < n; q++) found |= post[q] == want;
                assert_true(found);
            }
        /* the patch sketches hold each indexed patch's 20 sketches (as key
         * indices) at its position, and nothing at the others */
        uint8_t seen[TM_DB_PATCHES_PER_IMAGE] = { 0 };
        uint32_t sk[TM_MINHASH_N];
        for (uint32_t k = 0; k < g_patch_n[i]; k++) {
            int p = g_patches[i][k].py * TM_BICE_DB_GRID + g_patches[i][k].px;
            assert_int_equal(tm_db_patch_sketch(&db, i, (unsigned)p, sk), 0);
            assert_memory_equal(sk, g_patches[i][k].sketch, TM_MINHASH_N * 4);
            for (int t = 0; t < TM_MINHASH_N; t++)
                assert_int_equal(db.tables[t].keys[tm_db_key_index(&db, t, sk[t])], sk[t]);
            seen[p] = 1;
        }
        for (int p = 0; p < TM_DB_PATCHES_PER_IMAGE; p++)
            if (!seen[p]) {
                assert_int_equal(tm_db_patch_sketch(&db, i, (unsigned)p, sk), -1);
                for (int t = 0; t < TM_MINHASH_N; t++) assert_int_equal(sk[t], TM_MINHASH_EMPTY);
            }
        const uint8_t *pos;
        const uint16_t *keys;
        assert_int_equal(tm_db_image_patches(&db, i, &pos, &keys), g_patch_n[i]);
    }
    assert_int_equal(tm_db_image_get(&db, SMALL_IMAGES, &(tm_db_image_t){ 0 }), -1);
    const uint8_t *post;
    assert_int_equal(tm_db_lookup(&db, 0, TM_MINHASH_EMPTY, &post), 0);
    assert_null(post);
    assert_int_equal(tm_db_lookup(&db, 20, 0, &post), 0);
    assert_int_equal(tm_db_key_index(&db, 0, TM_MINHASH_EMPTY), TM_DB_NO_KEY);
    tm_db_close(&db);
}

/* The edge-image run code (FORMAT.md §6) on extremes and on its damage:
 * blank, every third pixel, a full image (runs longer than a literal),
 * with and without a dictionary; every cut and a bad token refused. */
static void test_edge_codec(void **state)
{
    (void)state;
    static uint8_t img[TM_EDGE_PIXELS], dec[TM_EDGE_PIXELS], enc[3 * TM_EDGE_PIXELS];
    memset(img, 0, sizeof img);
    size_t n = tm_db_edges_encode(img, NULL, enc, sizeof enc, NULL, NULL);
    assert_int_equal(n, 0);                               /* paper: nothing */
    assert_int_equal(tm_db_edges_decode(NULL, 0, enc, n, dec), 0);
    assert_memory_equal(dec, img, sizeof img);
    for (int p = 0; p < TM_EDGE_PIXELS; p++) img[p] = (uint8_t)(p % 3 ? 0 : 255);
    n = tm_db_edges_encode(img, NULL, enc, sizeof enc, NULL, NULL);
    assert_true(n <= 4 * (TM_EDGE_PIXELS / 3 + 1));
    assert_int_equal(tm_db_edges_decode(NULL, 0, enc, n, dec), 0);
    assert_memory_equal(dec, img, sizeof img);
    /* a run is 4 bytes here (gap, literal token, length, levels): a cut
     * inside one is refused, a cut between runs is a shorter image */
    for (size_t cut = 1; cut < 8; cut++) {
        int r = tm_db_edges_decode(NULL, 0, enc, n - cut, NULL);
        if (cut % 4) assert_int_not_equal(r, 0);
        else assert_int_equal(r, 0);
    }
    /* a dictionary of the single-pixel run of level 15 */
    uint8_t pat[2][TM_DB_EDGE_PATTERN] = { { 15 }, { 3, 7 } };
    tm_db_edge_dict_t d;
    assert_int_equal(tm_db_edge_dict_init(&d, (const uint8_t (*)[TM_DB_EDGE_PATTERN])pat, 2), 0);
    size_t nd = tm_db_edges_encode(img, &d, enc, sizeof enc, NULL, NULL);
    assert_true(nd < n);
    assert_int_equal(tm_db_edges_decode(&pat[0][0], 2, enc, nd, dec), 0);
    assert_memory_equal(dec, img, sizeof img);
    enc[1] = 2;                                           /* a token past the dictionary */
    assert_int_not_equal(tm_db_edges_decode(&pat[0][0], 2, enc, nd, NULL), 0);
    /* malformed dictionaries: a level 0 inside, two alike, too many */
    uint8_t bad[2][TM_DB_EDGE_PATTERN] = { { 3, 0, 7 }, { 15 } };
    assert_int_not_equal(tm_db_edge_dict_check(&bad[0][0], 2), 0);
    uint8_t same[2][TM_DB_EDGE_PATTERN] = { { 15 }, { 15 } };
    assert_int_not_equal(tm_db_edge_dict_check(&same[0][0], 2), 0);
    assert_int_not_equal(tm_db_edge_dict_check(&same[0][0], TM_DB_EDGE_DICT_MAX + 1), 0);
    /* a full image: literal runs of 255 back to back */
    memset(img, 255, sizeof img);
    n = tm_db_edges_encode(img, &d, enc, sizeof enc, NULL, NULL);
    assert_int_equal(tm_db_edges_decode(&pat[0][0], 2, enc, n, dec), 0);
    assert_memory_equal(dec, img, sizeof img);
    /* a stream one pixel too long is refused */
    static uint8_t over[16];
    size_t o = tm_db_posting_gap_put(TM_EDGE_PIXELS - 1, over);
    over[o++] = TM_DB_EDGE_LITERAL; over[o++] = 2; over[o++] = 0x11;
    assert_int_not_equal(tm_db_edges_decode(NULL, 0, over, o, NULL), 0);
    over[o - 2] = 1; over[o - 1] = 0x10;                 /* the last pixel: fine */
    assert_int_equal(tm_db_edges_decode(NULL, 0, over, o, NULL), 0);
    over[o - 1] = 0x11;                                   /* padding not 0 */
    assert_int_not_equal(tm_db_edges_decode(NULL, 0, over, o, NULL), 0);
}

/* Posting gaps (FORMAT.md §5.8): LEB128 round trip, and the checker's
 * refusals: a cut list, a redundant byte, a repeat, a posting past the end. */
static void test_posting_codec(void **state)
{
    (void)state;
    static const uint32_t list[] = { 0, 1, 127, 128, 16383, 16384, 2097151, 2097152, 1300000000u };
    uint8_t buf[64];
    size_t n = 0;
    uint32_t prev = 0, bad;
    for (size_t i = 0; i < sizeof list / sizeof list[0]; i++) {
        n += tm_db_posting_gap_put(list[i] - prev, buf + n);
        prev = list[i];
    }
    const uint32_t cnt = sizeof list / sizeof list[0];
    assert_int_equal(tm_db_postings_check(buf, n, cnt, 1300000001u, &bad), 0);
    uint32_t out[16];
    prev = 0;
    assert_ptr_equal(tm_db_postings_next(buf, cnt, &prev, out), buf + n);
    assert_memory_equal(out, list, sizeof list);
    assert_int_not_equal(tm_db_postings_check(buf, n - 1, cnt, 1300000001u, &bad), 0);
    assert_int_not_equal(tm_db_postings_check(buf, n, cnt, 1300000000u, &bad), 0);   /* past the end */
    assert_int_equal(bad, 1300000000u);
    assert_int_not_equal(tm_db_postings_check(buf, n, cnt - 1, 1300000001u, &bad), 0); /* bytes left over */
    uint8_t red[3] = { 0x85, 0x00, 0x01 };                /* 5 with a redundant byte, then 6 */
    assert_int_not_equal(tm_db_postings_check(red, 3, 2, 100, &bad), 0);
    uint8_t rep2[2] = { 0x05, 0x00 };                     /* 5, 5: not increasing */
    assert_int_not_equal(tm_db_postings_check(rep2, 2, 2, 100, &bad), 0);
    uint8_t big[6] = { 0xff, 0xff, 0xff, 0xff, 0xff, 0x01 };   /* more than 5 bytes */
    assert_int_not_equal(tm_db_postings_check(big, 6, 1, UINT32_MAX, &bad), 0);
    /* in two pieces, split after every posting, as the stepped checks
     * take long lists: the same verdict as the whole check */
    for (uint32_t k = 0; k <= cnt; k++) {
        uint64_t last = 0;
        const uint8_t *q = tm_db_postings_check_part(buf, buf + n, k, 1, &last, 1300000001u, &bad);
        assert_non_null(q);
        assert_int_equal(last, k ? list[k - 1] : 0);
        assert_ptr_equal(tm_db_postings_check_part(q, buf + n, cnt - k, k == 0, &last, 1300000001u, &bad), buf + n);
        assert_int_equal(last, list[cnt - 1]);
    }
    /* a repeat across the split is refused: 5 | 5 */
    uint64_t last = 0;
    const uint8_t *q = tm_db_postings_check_part(rep2, rep2 + 2, 1, 1, &last, 100, &bad);
    assert_non_null(q);
    assert_null(tm_db_postings_check_part(q, rep2 + 2, 1, 0, &last, 100, &bad));
}

static void test_reproducible(void **state)
{
    const char *a = tmp_path("a.tmdb"), *b = tmp_path("b.tmdb");
    small_db_write(a, SMALL_IMAGES);
    small_db_write(b, SMALL_IMAGES);
    size_t na, nb;
    uint8_t *da = tm_test_file_read(a, &na), *db = tm_test_file_read(b, &nb);
    assert_int_equal(na, nb);
    assert_memory_equal(da, db, na);
    free(da);
    free(db);
}

/* Recomputes the header CRC after an edit, so the deeper checks are hit. */
static void header_crc_fix(uint8_t *b, size_t n)
{
    tm_db_header_t h;
    memcpy(&h, b, sizeof h);
    uint32_t count = h.section_count <= TM_DB_MAX_SECTIONS ? h.section_count : 0;
    h.header_crc = 0;
    uLong crc = crc32(0L, Z_NULL, 0);
    crc = crc32(crc, (const Bytef *)&h, sizeof h);
    if (TM_DB_HEADER_SIZE + count * TM_DB_SECTION_ENTRY <= n)
        crc = crc32(crc, b + TM_DB_HEADER_SIZE, count * TM_DB_SECTION_ENTRY);
    h.header_crc = (uint32_t)crc;
    memcpy(b, &h, sizeof h);
}

static void section_crc_fix(uint8_t *b, size_t n)
{
    tm_db_header_t h;
    memcpy(&h, b, sizeof h);
    for (uint32_t i = 0; i < h.section_count && i < TM_DB_MAX_SECTIONS &&
                         TM_DB_HEADER_SIZE + (i + 1) * (size_t)TM_DB_SECTION_ENTRY <= n; i++) {
        tm_db_section_t s;
        memcpy(&s, b + TM_DB_HEADER_SIZE + i * TM_DB_SECTION_ENTRY, sizeof s);
        if (s.offset > n || s.size > n - s.offset) continue;
        s.crc = (uint32_t)crc32_z(crc32(0L, Z_NULL, 0), b + s.offset, (z_size_t)s.size);
        memcpy(b + TM_DB_HEADER_SIZE + i * TM_DB_SECTION_ENTRY, &s, sizeof s);
    }
    header_crc_fix(b, n);
}

/* Opens a buffer the way the app opens a file (a real file, mmap) and also
 * from memory; returns the error and checks the message names the file. */
static int g_open_calls;

static tm_db_status_t open_bytes(const uint8_t *b, size_t n, char *msg)
{
    const char *path = tmp_path("damaged.tmdb");
    tm_db_t db;
    tm_db_status_t e;
    static uint64_t buf[(1 << 20) / 8];
    /* every 16th case goes through a real file and mmap; the rest through
     * the same validation on an 8-byte aligned copy (fast sweeps) */
    int through_file = g_open_calls++ % 16 == 0 || n > sizeof buf;
    if (through_file) {
        tm_test_file_write(path, b, n);
        e = tm_db_open(&db, path, NULL);
    } else {
        memcpy(buf, b, n);
        e = tm_db_open_memory(&db, path, buf, n);
    }
    /* the lazy open, checked in small steps (resumed inside records,
     * tables and checksums), refuses the same files with the same words */
    if (n <= sizeof buf) {
        static tm_db_t lazy;
        memcpy(buf, b, n);
        tm_db_status_t le = tm_db_open_memory_ex(&lazy, path, buf, n, TM_DB_OPEN_LAZY);
        while (le == TM_DB_OK && !tm_db_verify_done(&lazy)) {
            assert_false(tm_db_verified(&lazy, TM_DB_PART_STATIC));
            le = tm_db_verify_step(&lazy, 20000);
        }
        /* (a file shorter than the header is refused before its mapping,
         * in other words) */
        if (!through_file || n >= TM_DB_HEADER_SIZE) assert_int_equal(le, e);
        if (e != TM_DB_OK && !through_file) assert_string_equal(tm_db_message(&lazy), tm_db_message(&db));
        if (e == TM_DB_OK) assert_true(tm_db_verified(&lazy, TM_DB_PART_ALL));
        tm_db_close(&lazy);
    }
    if (e != TM_DB_OK) {
        assert_non_null(strstr(tm_db_message(&db), path));
        size_t len = strlen(tm_db_message(&db));
        assert_true(len > strlen(path) + 5);
        assert_int_equal(tm_db_message(&db)[len - 1], '.');
        assert_null(strchr(tm_db_message(&db), '\n'));
        if (msg) snprintf(msg, TM_DB_MESSAGE_MAX, "%s", tm_db_message(&db));
    } else {
        /* a file that passes must be fully usable */
        static uint8_t dec[TM_EDGE_PIXELS];
        for (uint32_t i = 0; i < tm_db_image_count(&db); i++)
            assert_int_equal(tm_db_image_edges(&db, i, dec), 0);
        tm_db_close(&db);
    }
    return e;
}

static void test_corruption_truncation(void **state)
{
    const char *path = tmp_path("trunc-src.tmdb");
    small_db_write(path, SMALL_IMAGES);
    size_t n;
    uint8_t *b = tm_test_file_read(path, &n);
    int tried = 0;
    for (size_t cut = 0; cut < n; cut += cut < 2048 ? 1 : 61) {
        assert_int_not_equal(open_bytes(b, cut, NULL), TM_DB_OK);
        tried++;
    }
    /* truncated files whose header is made to agree (file size and CRC):
     * the section table then points past the end */
    for (size_t cut = 1024; cut < n; cut += 997) {
        uint8_t *c = malloc(n);
        memcpy(c, b, n);
        uint64_t fs = cut;
        memcpy(c + 24, &fs, 8);
        header_crc_fix(c, cut);
        assert_int_not_equal(open_bytes(c, cut, NULL), TM_DB_OK);
        free(c);
        tried++;
    }
    print_message("%d truncations of a %zu-byte file refused\n", tried, n);
    /* one byte too many is refused too */
    uint8_t *c = malloc(n + 1);
    memcpy(c, b, n);
    c[n] = 0;
    assert_int_not_equal(open_bytes(c, n + 1, NULL), TM_DB_OK);
    free(c);
    free(b);
}

static void test_corruption_bitflips(void **state)
{
    const char *path = tmp_path("flip-src.tmdb");
    small_db_write(path, SMALL_IMAGES);
    size_t n;
    uint8_t *b = tm_test_file_read(path, &n);
    tm_db_header_t h;
    memcpy(&h, b, sizeof h);
    size_t head = TM_DB_HEADER_SIZE + h.section_count * TM_DB_SECTION_ENTRY;
    int flips = 0;
    /* every bit of header and section table */
    for (size_t i = 0; i < head * 8; i++) {
        b[i / 8] ^= (uint8_t)(1u << (i % 8));
        assert_int_not_equal(open_bytes(b, n, NULL), TM_DB_OK);
        b[i / 8] ^= (uint8_t)(1u << (i % 8));
        flips++;
    }
    /* bits spread over all sections and padding: the CRCs catch them */
    srand(3);
    for (int k = 0; k < 1500; k++) {
        size_t i = head * 8 + (size_t)rand() % ((n - head) * 8);
        b[i / 8] ^= (uint8_t)(1u << (i % 8));
        assert_int_not_equal(open_bytes(b, n, NULL), TM_DB_OK);
        b[i / 8] ^= (uint8_t)(1u << (i % 8));
        flips++;
    }
    /* the same with every CRC recomputed, so the structural checks see the
     * damage: a flip may be harmless (a float, a frame number) but must
     * never crash or pass with anything out of range */
    int refused = 0, fixed = 0;
    uint8_t *c = malloc(n);
    for (size_t i = 0; i < n * 8; i += (i < head * 8 ? 1 : 7)) {
        memcpy(c, b, n);
        c[i / 8] ^= (uint8_t)(1u << (i % 8));
        section_crc_fix(c, n);
        refused += open_bytes(c, n, NULL) != TM_DB_OK;
        fixed++;
    }
    free(c);
    print_message("%d flips refused by checksum; %d of %d re-checksummed flips refused by structure\n",
                  flips, refused, fixed);
    assert_true(refused > fixed / 4);
    free(b);
}

static void test_refusals(void **state)
{
    const char *path = tmp_path("ref-src.tmdb");
    small_db_write(path, 1);
    size_t n;
    uint8_t *b = tm_test_file_read(path, &n);
    uint8_t *c = malloc(n);
    char msg[TM_DB_MESSAGE_MAX];
    tm_db_header_t h;

    assert_int_equal(open_bytes(b, n, NULL), TM_DB_OK);

    memcpy(c, b, n); memcpy(&h, c, sizeof h); h.version = TM_DB_VERSION - 1; memcpy(c, &h, sizeof h); header_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_VERSION_OLD);
    assert_non_null(strstr(msg, "older"));
    assert_non_null(strstr(msg, "rebuild"));

    memcpy(c, b, n); memcpy(&h, c, sizeof h); h.version = TM_DB_VERSION + 1; memcpy(c, &h, sizeof h); header_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_VERSION_NEW);
    assert_non_null(strstr(msg, "newer"));

    memcpy(c, b, n); memcpy(&h, c, sizeof h); h.byte_order = 0x04030201u; memcpy(c, &h, sizeof h); header_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_BYTE_ORDER);

    memcpy(c, b, n); c[0] = 'X';
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_MAGIC);
    assert_non_null(strstr(msg, "not a TraceMove hint database"));

    memcpy(c, b, n); memcpy(&h, c, sizeof h); h.patch_size = 64; memcpy(c, &h, sizeof h); header_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_PARAMS);
    assert_non_null(strstr(msg, "patch size is 64"));

    memcpy(c, b, n); memcpy(&h, c, sizeof h); h.minhash_seed ^= 1; memcpy(c, &h, sizeof h); header_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_PARAMS);

    memcpy(c, b, n); c[40] ^= 1;                      /* no CRC fix */
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_HEADER_CRC);

    /* a posting list whose last posting names an image past the end, a
     * list cut short, a list whose gap repeats a posting (CRCs made
     * consistent) */
    tm_db_t db;
    assert_int_equal(tm_db_open_memory(&db, "mem", b, n), TM_DB_OK);
    const tm_db_table_t *tb = &db.tables[5];
    uint32_t kl = 0;                                      /* the longest list in bytes */
    for (uint32_t k = 1; k < tb->key_count; k++)
        if (tb->offs[k + 1] - tb->offs[k] > tb->offs[kl + 1] - tb->offs[kl]) kl = k;
    size_t off = (size_t)(tb->stream + tb->offs[kl] - b), len = tb->offs[kl + 1] - tb->offs[kl];
    size_t offs_at = (size_t)((const uint8_t *)&tb->offs[kl] - b);
    uint32_t single = tb->starts[kl + 1] - tb->starts[kl] == 1;
    const uint16_t *pk0 = db.patch_keys;
    size_t koff = (size_t)((const uint8_t *)pk0 - b), poff = (size_t)(db.patch_pos - b);
    uint32_t pcount = db.images[0].patch_count, tkeys3 = db.tables[3].key_count;
    size_t dict_off = (size_t)(db.edges - b);
    size_t eoff = (size_t)(db.edges + db.images[1].edge_offset - b), elen = db.images[1].edge_size;
    tm_db_close(&db);
    memcpy(c, b, n);
    memset(c + off, 0xff, len - 1);                       /* a huge gap, ending in range bytes */
    c[off + len - 1] = 0x7f;
    section_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_POSTING);
    assert_non_null(strstr(msg, "sketch table 5"));
    memcpy(c, b, n);
    c[off + len - 1] |= 0x80;                             /* the last gap runs past its list */
    section_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_POSTING);
    if (!single) {
        memcpy(c, b, n);
        memset(c + off, 0, len);                          /* zero gaps: postings repeat */
        section_crc_fix(c, n);
        assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_POSTING);
    }
    memcpy(c, b, n);
    uint32_t ov;
    memcpy(&ov, c + offs_at, 4);
    ov += (uint32_t)len;                                  /* the last list starts at the end */
    memcpy(c + offs_at, &ov, 4);
    section_crc_fix(c, n);
    assert_int_not_equal(open_bytes(c, n, msg), TM_DB_OK);

    /* patch sketches: a key index past its table's keys, positions out of
     * order, a bad count (CRCs consistent) */
    uint16_t kv = (uint16_t)tkeys3;
    memcpy(c, b, n); memcpy(c + koff + 3 * 2, &kv, 2); section_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_TABLE);
    assert_non_null(strstr(msg, "patch"));
    if (pcount >= 2) {
        memcpy(c, b, n); c[poff + 1] = c[poff]; section_crc_fix(c, n);
        assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_TABLE);
        assert_non_null(strstr(msg, "positions"));
    }
    memcpy(c, b, n); c[poff] = TM_DB_PATCHES_PER_IMAGE; section_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_TABLE);
    memcpy(c, b, n); c[koff - 8] ^= 1; section_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_COUNT);
    assert_non_null(strstr(msg, "patch sketches"));

    /* edge images: the dictionary's count past its patterns, a pattern
     * with a gap, a token past the dictionary in a stream */
    uint32_t dcount;
    memcpy(&dcount, b + dict_off, 4);
    memcpy(c, b, n); { uint32_t big = TM_DB_EDGE_DICT_MAX + 1; memcpy(c + dict_off, &big, 4); } section_crc_fix(c, n);
    assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_EDGES);
    assert_non_null(strstr(msg, "dictionary"));
    if (dcount > 0) {
        memcpy(c, b, n); c[dict_off + TM_DB_EDGE_HEAD] = 0; c[dict_off + TM_DB_EDGE_HEAD + 1] = 5; section_crc_fix(c, n);
        assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_EDGES);
    }
    if (dcount < TM_DB_EDGE_DICT_MAX && elen >= 2) {
        memcpy(c, b, n);
        size_t q = 0;
        while (q < elen && (c[eoff + q] & 0x80)) q++;     /* past the first run's gap */
        c[eoff + q + 1] = (uint8_t)dcount;                /* its token: past the patterns */
        section_crc_fix(c, n);
        assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_EDGES);
        assert_non_null(strstr(msg, "edge image"));
    }

    assert_int_equal(open_bytes(b, 0, msg), TM_DB_ERR_TRUNCATED);
    free(c);
    free(b);

    assert_int_equal(tm_db_open(&db, tmp_path("does-not-exist.tmdb"), NULL), TM_DB_ERR_OPEN);
    assert_non_null(strstr(tm_db_message(&db), "does-not-exist.tmdb cannot be opened: No such file"));
}

/* ---- failing system calls (style.md §18) ---------------------------------- */

static int g_opens, g_closes, g_maps, g_unmaps;
static int ops_open(const char *p, int f) { g_opens++; return open(p, f); }
static int ops_open_fail(const char *p, int f) { errno = EACCES; return -1; }
static int ops_fstat(int fd, struct stat *st) { return fstat(fd, st); }
static int ops_fstat_fail(int fd, struct stat *st) { errno = EIO; return -1; }
static void *ops_mmap(void *a, size_t l, int pr, int fl, int fd, off_t o)
{
    g_maps++;
    return mmap(a, l, pr, fl, fd, o);
}
static void *ops_mmap_fail(void *a, size_t l, int pr, int fl, int fd, off_t o)
{
    errno = ENOMEM;
    return MAP_FAILED;
}
static int ops_munmap(void *a, size_t l) { g_unmaps++; return munmap(a, l); }
static int ops_close(int fd) { g_closes++; return close(fd); }

static void test_ops_failures(void **state)
{
    const char *path = tmp_path("ops.tmdb");
    small_db_write(path, 1);
    tm_db_t db;
    tm_db_ops_t ok = { ops_open, ops_fstat, ops_mmap, ops_munmap, ops_close };
    g_opens = g_closes = g_maps = g_unmaps = 0;
    assert_int_equal(tm_db_open(&db, path, &ok), TM_DB_OK);
    assert_int_equal(g_opens, 1);
    assert_int_equal(g_closes, 1);                   /* fd closed after mmap */
    tm_db_close(&db);
    assert_int_equal(g_unmaps, 1);

    tm_db_ops_t o = ok;
    o.open_fn = ops_open_fail;
    assert_int_equal(tm_db_open(&db, path, &o), TM_DB_ERR_OPEN);
    assert_non_null(strstr(tm_db_message(&db), path));
    assert_non_null(strstr(tm_db_message(&db), "cannot be opened: Permission denied"));

    o = ok;
    o.fstat_fn = ops_fstat_fail;
    g_opens = g_closes = 0;
    assert_int_equal(tm_db_open(&db, path, &o), TM_DB_ERR_STAT);
    assert_non_null(strstr(tm_db_message(&db), "cannot be examined: Input/output error"));
    assert_int_equal(g_opens, g_closes);

    o = ok;
    o.mmap_fn = ops_mmap_fail;
    g_opens = g_closes = 0;
    assert_int_equal(tm_db_open(&db, path, &o), TM_DB_ERR_MMAP);
    assert_non_null(strstr(tm_db_message(&db), path));
    assert_non_null(strstr(tm_db_message(&db), "cannot be mapped into memory: Cannot allocate memory"));
    assert_int_equal(g_opens, g_closes);

    /* a damaged file is unmapped again */
    size_t n;
    uint8_t *b = tm_test_file_read(path, &n);
    b[n - 1] ^= 0x40;
    const char *bad = tmp_path("ops-bad.tmdb");
    tm_test_file_write(bad, b, n);
    free(b);
    g_maps = g_unmaps = 0;
    assert_int_equal(tm_db_open(&db, bad, &ok), TM_DB_ERR_SECTION_CRC);
    assert_int_equal(g_maps, 1);
    assert_int_equal(g_unmaps, 1);
    assert_non_null(strstr(tm_db_message(&db), "section 27 (patch sketches) is damaged; rebuild the file."));
}

/* ---- a real build over the shared edge images, and a self-query ------------ */

static int png_grey_load(const char *path, uint8_t *out)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path)) return -1;
    if (im.width != TM_EDGE_SIZE || im.height != TM_EDGE_SIZE) { png_image_free(&im); return -1; }
    im.format = PNG_FORMAT_GRAY;
    if (!png_image_finish_read(&im, NULL, out, TM_EDGE_SIZE, NULL)) return -1;
    return 0;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

#define SHARED_IMAGES 50
#define TBINS ((2 * (TM_EDGE_SIZE - TM_BICE_PATCH)) / TM_BICE_QUERY_STRIDE + 1)   /* 33 */
#define VOTE_CAP 5

static void test_shared_build_and_self_query(void **state)
{
    TM_NEED_SHARED_DATA();
    const char *dir = tm_test_shared_path("images/tracemove-edges");
    char dirpath[2048];
    snprintf(dirpath, sizeof dirpath, "%s", dir);
    DIR *d = opendir(dirpath);
    assert_non_null(d);
    char *names[700];
    int count = 0;
    struct dirent *e;
    while ((e = readdir(d)) && count < 700)
        if (strstr(e->d_name, ".png")) names[count++] = strdup(e->d_name);
    closedir(d);
    qsort(names, (size_t)count, sizeof names[0], cmp_str);
    assert_true(count >= SHARED_IMAGES);
    /* every 11th file: 50 images from all ten subjects */
    int pick[SHARED_IMAGES];
    for (int i = 0; i < SHARED_IMAGES; i++) pick[i] = (i * 11) % count;

    const char *path = tmp_path("shared50.tmdb");
    tm_db_writer_t *w;
    tm_db_writer_params_t p = { 12 };
    assert_int_equal(tm_db_writer_open(&w, path, &p), TM_DB_OK);
    static uint8_t dark[TM_EDGE_PIXELS];
    static tm_db_patch_t patches[TM_BICE_DB_GRID * TM_BICE_DB_GRID];
    uint32_t total = 0;
    for (int i = 0; i < SHARED_IMAGES; i++) {
        char file[2200];
        snprintf(file, sizeof file, "%s/%s", dirpath, names[pick[i]]);
        assert_int_equal(png_grey_load(file, g_img), 0);
        tm_edgemap_compute(&g_em, g_img, &g_ework);
        uint32_t np = tm_db_describe_image(&g_em, &g_bwork, &g_mh, patches);
        grey_to_darkness(g_img, dark);
        char src[300];
        snprintf(src, sizeof src, "tracemove-edges/%s", names[pick[i]]);
        tm_db_image_in_t m = { .source = src, .clip = TM_DB_NO_CLIP };
        assert_int_equal(tm_db_writer_add_image(w, &m, dark, patches, np, NULL), TM_DB_OK);
        total += np;
    }
    char msg[TM_DB_MESSAGE_MAX];
    assert_int_equal(tm_db_writer_finish(w, msg, sizeof msg), TM_DB_OK);
    tm_db_t db;
    if (tm_db_open(&db, path, NULL)) fail_msg("%s", tm_db_message(&db));
    assert_int_equal(tm_db_image_count(&db), SHARED_IMAGES);
    uint32_t keys = 0;
    for (int t = 0; t < TM_MINHASH_N; t++) keys += db.tables[t].key_count;
    print_message("50 shared images: %u database patches, %.1f keys per table\n",
                  total, keys / (double)TM_MINHASH_N);

    /* self-query: the indexed image, described again on the query grid,
     * votes for itself first (translation bin 0) */
    static float votes[SHARED_IMAGES][TBINS][TBINS];
    static uint8_t hits[SHARED_IMAGES * TM_BICE_DB_GRID * TM_BICE_DB_GRID];
    int correct = 0;
    for (int i = 0; i < SHARED_IMAGES; i++) {
        char file[2200];
        snprintf(file, sizeof file, "%s/%s", dirpath, names[pick[i]]);
        assert_int_equal(png_grey_load(file, g_img), 0);
        tm_edgemap_compute(&g_em, g_img, &g_ework);
        memset(votes, 0, sizeof votes);
        for (int qy = 0; qy < TM_BICE_QUERY_GRID; qy++)
            for (int qx = 0; qx < TM_BICE_QUERY_GRID; qx++) {
                tm_bice_t desc;
                if (!tm_bice_describe_patch(&g_em, qx * TM_BICE_QUERY_STRIDE, qy * TM_BICE_QUERY_STRIDE,
                                            TM_BICE_BLANK_QUERY_PERMILLE, &desc, &g_bwork))
                    continue;
                uint32_t sk[TM_MINHASH_N];
                tm_minhash_sketch(&g_mh, &desc, sk);
                if (sk[0] == TM_MINHASH_EMPTY) continue;
                memset(hits, 0, sizeof hits);
                for (int t = 0; t < TM_MINHASH_N; t++) {
                    static uint32_t post[SHARED_IMAGES * TM_DB_PATCHES_PER_IMAGE];
                    uint32_t n = tm_db_lookup_postings(&db, t, sk[t], post, SHARED_IMAGES * TM_DB_PATCHES_PER_IMAGE);
                    for (uint32_t k = 0; k < n; k++) {
                        uint32_t img = tm_db_posting_image(post[k]);
                        hits[img * 81 + tm_db_posting_py(post[k]) * 9 + tm_db_posting_px(post[k])]++;
                    }
                }
                for (int h = 0; h < SHARED_IMAGES * 81; h++) {
                    if (!hits[h]) continue;
                    int img = h / 81, px = h % 9, py = (h / 9) % 9;
                    int tx = (qx * TM_BICE_QUERY_STRIDE - px * TM_BICE_DB_STRIDE + 240) / TM_BICE_QUERY_STRIDE;
                    int ty = (qy * TM_BICE_QUERY_STRIDE - py * TM_BICE_DB_STRIDE + 240) / TM_BICE_QUERY_STRIDE;
                    votes[img][ty][tx] += hits[h] < VOTE_CAP ? hits[h] : VOTE_CAP;
                }
            }
        int best = -1;
        float best_score = -1, self_score = 0;
        for (int img = 0; img < SHARED_IMAGES; img++) {
            float s = 0;
            for (int y = 0; y < TBINS; y++)
                for (int x = 0; x < TBINS; x++) s = votes[img][y][x] > s ? votes[img][y][x] : s;
            if (s > best_score) { best_score = s; best = img; }
            if (img == i) self_score = s;
        }
        correct += best == i;
        if (best != i)
            print_message("image %d: best %d (%.0f) vs self %.0f\n", i, best, best_score, self_score);
        assert_true(votes[i][TBINS / 2][TBINS / 2] == self_score);
    }
    print_message("self-query: %d of %d images find themselves first\n", correct, SHARED_IMAGES);
    assert_int_equal(correct, SHARED_IMAGES);
    tm_db_close(&db);
    for (int i = 0; i < count; i++) free(names[i]);
}

/* ---- values, not just checksums --------------------------------------------- */

/* A file whose CRCs are right but whose values are absurd is refused with a
 * sentence naming the value, and the writer never writes one. */
static void test_values_range_checked(void **state)
{
    const char *path = tmp_path("values.tmdb");
    small_db_write(path, 2);
    size_t n;
    uint8_t *b = tm_test_file_read(path, &n);
    uint8_t *c = malloc(n);
    char msg[TM_DB_MESSAGE_MAX];
    tm_db_t db;
    assert_int_equal(tm_db_open_memory(&db, "mem", b, n), TM_DB_OK);
    tm_db_clip_t cl;
    assert_int_equal(tm_db_clip_get(&db, 0, &cl), 0);
    size_t root_off = (size_t)((const uint8_t *)&cl.root[3] - b);
    size_t joint_off = (size_t)((const uint8_t *)&cl.joints[5] - b);
    size_t pose_off = (size_t)((const uint8_t *)&db.images[1].pose[2][1] - b);
    size_t view_off = (size_t)((const uint8_t *)&db.views[1] - b);
    tm_db_close(&db);
    struct { size_t off; float v; const char *says; } cases[] = {
        { root_off, 3e38f, "clip 0's root trajectory hold the value 3e+38, outside [-1000, 1000] metres." },
        { joint_off, 1e6f, "clip 0's joints hold the value 1e+06, outside [-100, 100] metres." },
        { pose_off, 3e38f, "image 1's pose has the value 3e+38, outside [-300, 600] pixels." },
        { pose_off, 1e6f, "image 1's pose has the value 1e+06, outside [-300, 600] pixels." },
        { view_off, 1e9f, "a view angle is 1e+09, not a number of degrees within ±720." },
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        memcpy(c, b, n);
        memcpy(c + cases[k].off, &cases[k].v, 4);
        section_crc_fix(c, n);
        assert_int_equal(open_bytes(c, n, msg), TM_DB_ERR_VALUE);
        size_t ls = strlen(msg), lw = strlen(cases[k].says);
        if (ls < lw || strcmp(msg + ls - lw, cases[k].says)) fail_msg("said \"%s\", not \"…%s\"", msg, cases[k].says);
    }
    free(c);
    free(b);

    /* the writer refuses the same values */
    tm_db_writer_t *w;
    tm_db_writer_params_t p = { 12 };
    assert_int_equal(tm_db_writer_open(&w, tmp_path("values-w.tmdb"), &p), TM_DB_OK);
    assert_int_equal(tm_db_writer_set_views(w, k_views, 3), TM_DB_OK);
    float root[6] = { 0, 0, 3e38f, 0, 0, 0 }, bones[TM_DB_POSE_JOINTS] = { 0 }, joints[3 * TM_DB_POSE_JOINTS * 2] = { 0 };
    tm_db_clip_in_t ci = { "far", "walk", 12.0f, 1, 3, TM_DB_POSE_JOINTS, 6, joints, bones, root, g_clip.yaw };
    assert_int_equal(tm_db_writer_add_clip(w, &ci, NULL), TM_DB_ERR_VALUE);
    assert_non_null(strstr(tm_db_writer_message(w), "clip \"far\"'s root trajectory hold the value 3e+38"));
    tm_db_writer_abort(w);
}

/* Optional sections of kinds this reader does not know are skipped, however
 * many there are (FORMAT.md §4, §9): here 40 more after the 28. */
static void test_optional_sections_skipped(void **state)
{
    const char *path = tmp_path("optional.tmdb");
    small_db_write(path, 2);
    size_t n;
    uint8_t *b = tm_test_file_read(path, &n);
    tm_db_header_t h;
    memcpy(&h, b, sizeof h);
    const uint32_t extra = 40, old_count = h.section_count;
    const size_t shift = extra * TM_DB_SECTION_ENTRY;     /* keeps 64-byte alignment */
    size_t m = n + shift + (extra + 1) * 64;
    uint8_t *c = calloc(1, m);
    memcpy(c, b, TM_DB_HEADER_SIZE + old_count * TM_DB_SECTION_ENTRY);
    size_t body = TM_DB_HEADER_SIZE + old_count * TM_DB_SECTION_ENTRY;
    body = (body + 63) / 64 * 64;
    memcpy(c + body + shift, b + body, n - body);
    for (uint32_t i = 0; i < old_count; i++) {
        tm_db_section_t s;
        memcpy(&s, c + TM_DB_HEADER_SIZE + i * TM_DB_SECTION_ENTRY, sizeof s);
        s.offset += shift;
        memcpy(c + TM_DB_HEADER_SIZE + i * TM_DB_SECTION_ENTRY, &s, sizeof s);
    }
    size_t pos = n + shift;
    for (uint32_t i = 0; i < extra; i++) {
        pos = (pos + 63) / 64 * 64;
        tm_db_section_t s = { .kind = 100 + i, .index = 0, .offset = pos, .size = 48, .flags = TM_DB_SECTION_FLAG_OPTIONAL };
        memset(c + pos, (int)i + 1, 48);
        s.crc = (uint32_t)crc32(0L, c + pos, 48);
        memcpy(c + TM_DB_HEADER_SIZE + (old_count + i) * TM_DB_SECTION_ENTRY, &s, sizeof s);
        pos += 48;
    }
    h.section_count = old_count + extra;
    h.file_size = pos;
    memcpy(c, &h, sizeof h);
    header_crc_fix(c, pos);
    char msg[TM_DB_MESSAGE_MAX] = "";
    if (open_bytes(c, pos, msg) != TM_DB_OK) fail_msg("refused: %s", msg);
    /* the same sections without the optional flag are refused */
    tm_db_section_t s;
    memcpy(&s, c + TM_DB_HEADER_SIZE + (old_count + 30) * TM_DB_SECTION_ENTRY, sizeof s);
    s.flags = 0;
    memcpy(c + TM_DB_HEADER_SIZE + (old_count + 30) * TM_DB_SECTION_ENTRY, &s, sizeof s);
    header_crc_fix(c, pos);
    assert_int_equal(open_bytes(c, pos, msg), TM_DB_ERR_SECTION);
    assert_non_null(strstr(msg, "unknown kind 130"));
    free(c);
    free(b);
}

/* Opening and listing is linear: 20,000 clips of 30 labels open, and their
 * labels list, in well under a second. */
static void test_many_clips_linear(void **state)
{
    const char *path = tmp_path("many-clips.tmdb");
    tm_db_writer_t *w;
    tm_db_writer_params_t p = { 12 };
    assert_int_equal(tm_db_writer_open(&w, path, &p), TM_DB_OK);
    assert_int_equal(tm_db_writer_set_views(w, k_views, 3), TM_DB_OK);
    assert_int_equal(tm_db_writer_set_skeleton(w, k_joint_names, k_parents, TM_DB_POSE_JOINTS), TM_DB_OK);
    static float joints[3 * TM_DB_POSE_JOINTS * 2], root[6];
    float bones[TM_DB_POSE_JOINTS] = { 0 };
    for (int i = 0; i < 20000; i++) {
        char name[32], label[32];
        snprintf(name, sizeof name, "clip-%d", i);
        snprintf(label, sizeof label, "motion-%d", i % 30);
        tm_db_clip_in_t ci = { name, label, 12.0f, 1, 3, TM_DB_POSE_JOINTS, 6, joints, bones, root, g_clip.yaw };
        assert_int_equal(tm_db_writer_add_clip(w, &ci, NULL), TM_DB_OK);
    }
    char msg[TM_DB_MESSAGE_MAX];
    if (tm_db_writer_finish(w, msg, sizeof msg)) fail_msg("%s", msg);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    tm_db_t db;
    if (tm_db_open(&db, path, NULL) != TM_DB_OK) fail_msg("%s", tm_db_message(&db));
    assert_int_equal(tm_db_label_count(&db), 30);
    size_t total = 0;
    for (uint32_t l = 0; l < tm_db_label_count(&db); l++) total += strlen(tm_db_label_name(&db, l));
    assert_string_equal(tm_db_label_name(&db, 29), "motion-29");
    assert_null(tm_db_label_name(&db, 30));
    clock_gettime(CLOCK_MONOTONIC, &t1);
    tm_db_close(&db);
    double s = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    print_message("20,000 clips: opened and labels listed in %.3f s\n", s);
    assert_true(total > 0 && s < 1.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_edge_codec),
        cmocka_unit_test(test_posting_codec),
        cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_corruption_truncation),
        cmocka_unit_test(test_corruption_bitflips),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_values_range_checked),
        cmocka_unit_test(test_optional_sections_skipped),
        cmocka_unit_test(test_many_clips_linear),
        cmocka_unit_test(test_ops_failures),
        cmocka_unit_test(test_shared_build_and_self_query),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
