/* test_hintdb_lazy.c — the hint database's lazy open (hintdb.h,
 * hintdb_verify.c) and its CRC-32 (hintdb_crc.c): the ARMv8 instructions
 * and zlib agree (on a CPU that has them: under qemu-aarch64 in
 * `make test-arm`); a byte flipped in any section that is not verified yet
 * leaves that section unreadable and is refused with one sentence naming
 * the file before its first use; checked in small steps, a good file gives
 * what the eager open gives; the station opens a file whose static part is
 * damaged, runs on, and turns the hints off when its idle checks reach it.
 *
 * Depends on tests/eval/hint_support.h (synthetic database), platform/cpu. */
#include "tm_test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "../eval/hint_support.h"
#include "cpu/cpu_features.h"
#include "shadow/hintdb.h"
#include "ui/app.h"

static char g_good[1200], g_bad[1200];
static uint8_t *g_bytes;
static size_t g_size;

static int setup(void **state)
{
    const char *d = tm_test_tmpdir("hintdb-lazy");
    if (!d) return -1;
    snprintf(g_good, sizeof g_good, "%s/good.tmdb", d);
    snprintf(g_bad, sizeof g_bad, "%s/damaged.tmdb", d);
    if (hs_db_synthetic(g_good, 40) != TM_DB_OK) return -1;
    FILE *f = fopen(g_good, "rb");
    if (!f) return -1;
    fseek(f, 0, SEEK_END);
    g_size = (size_t)ftell(f);
    fclose(f);
    g_bytes = tm_test_file_read(g_good, &g_size);
    return 0;
}

static int teardown(void **state)
{
    free(g_bytes);
    return 0;
}

static void test_crc_armv8_agrees_with_zlib(void **state)
{
    static uint8_t buf[70000];
    srand(7);
    for (size_t i = 0; i < sizeof buf; i++) buf[i] = (uint8_t)rand();
    int hw = tm_db_crc32_armv8_built() && tm_cpu_has_crc32();
    int cases = 0;
    /* every length to 300 at every alignment to 8, then long runs, and a
     * checksum continued over pieces */
    for (size_t off = 0; off < 8; off++)
        for (size_t n = 0; n <= 300; n++, cases++)
            assert_int_equal(tm_db_crc32(0, buf + off, n, hw), (uint32_t)crc32_z(0, buf + off, n));
    for (int k = 0; k < 50; k++, cases++) {
        size_t off = (size_t)rand() % 1000, n = (size_t)rand() % (sizeof buf - 1000);
        assert_int_equal(tm_db_crc32(0, buf + off, n, hw), (uint32_t)crc32_z(0, buf + off, n));
    }
    uint32_t c = 0;
    for (size_t pos = 0; pos < sizeof buf;) {
        size_t n = 1 + (size_t)rand() % 5000;
        if (n > sizeof buf - pos) n = sizeof buf - pos;
        c = tm_db_crc32(c, buf + pos, n, hw);
        pos += n;
    }
    assert_int_equal(c, (uint32_t)crc32_z(0, buf, sizeof buf));
    assert_int_equal(tm_db_crc32(0, "123456789", 9, hw), 0xCBF43926u);   /* the CRC-32 check value */
    print_message("%d CRC-32 cases agree with zlib, %s\n", cases,
                  hw ? "with the ARMv8 CRC32 instructions" : "without ARMv8 CRC32 on this CPU (zlib both sides)");
}

/* The part a section belongs to. */
static unsigned section_part(uint32_t kind)
{
    return kind == TM_DB_SEC_VIEWS || kind == TM_DB_SEC_SKELETON || kind == TM_DB_SEC_STRINGS ||
                   kind == TM_DB_SEC_CLIPS || kind == TM_DB_SEC_CLIP_DATA
               ? TM_DB_PART_MOTION
               : TM_DB_PART_STATIC;
}

/* What the accessors of section s find while it is not verified. */
static void section_reads_empty(const tm_db_t *db, const tm_db_section_t *s)
{
    tm_db_image_t im;
    static uint8_t dec[TM_EDGE_PIXELS];
    const uint8_t *post;
    switch (s->kind) {
    case TM_DB_SEC_IMAGES:
    case TM_DB_SEC_EDGES:
        assert_int_equal(tm_db_image_get(db, 0, &im), -1);
        assert_int_equal(tm_db_image_edges(db, 0, dec), -1);
        break;
    case TM_DB_SEC_SKETCH:
        assert_null(db->tables[s->index].dir);
        assert_int_equal(tm_db_lookup(db, (int)s->index, 5, &post), 0);
        break;
    case TM_DB_SEC_PATCHES: {
        const uint8_t *pos;
        const uint16_t *keys;
        assert_null(db->patch_keys);
        assert_int_equal(tm_db_image_patches(db, 0, &pos, &keys), 0);
        break;
    }
    case TM_DB_SEC_CLIPS:
    case TM_DB_SEC_CLIP_DATA: assert_int_equal(tm_db_label_count(db), 0); break;
    default:   /* strings, views, skeleton */
        assert_int_equal(tm_db_joint_count(db), 0);
        assert_true(tm_db_view_yaw(db, 0) == 0.0f);
        break;
    }
}

/* Before any checks every part reads as empty. */
static void all_read_empty(const tm_db_t *db)
{
    tm_db_image_t im;
    const uint8_t *post;
    assert_int_equal(tm_db_image_get(db, 0, &im), -1);
    assert_null(db->patch_keys);
    for (int t = 0; t < TM_MINHASH_N; t++) assert_int_equal(tm_db_lookup(db, t, 5, &post), 0);
    assert_int_equal(tm_db_joint_count(db), 0);
}

static void test_flip_in_unverified_section_refused_before_use(void **state)
{
    const tm_db_header_t *h = (const tm_db_header_t *)g_bytes;
    const tm_db_section_t *tab = (const tm_db_section_t *)(g_bytes + TM_DB_HEADER_SIZE);
    uint8_t *c = malloc(g_size);
    int tried = 0, sections = 0;
    for (uint32_t i = 0; i < h->section_count; i++) {
        const tm_db_section_t *s = &tab[i];
        if (s->size == 0) continue;
        sections++;
        for (int where = 0; where < 3; where++) {
            memcpy(c, g_bytes, g_size);
            uint64_t at = s->offset + (where == 0 ? 0 : where == 1 ? s->size / 2 : s->size - 1);
            c[at] ^= 0x10;
            tm_test_file_write(g_bad, c, g_size);
            tm_db_t db;
            /* header and table are sound: the open accepts the file */
            assert_int_equal(tm_db_open_ex(&db, g_bad, NULL, TM_DB_OPEN_LAZY), TM_DB_OK);
            assert_false(tm_db_verified(&db, TM_DB_PART_MOTION));
            assert_false(tm_db_verified(&db, TM_DB_PART_STATIC));
            all_read_empty(&db);
            tm_db_status_t e = TM_DB_OK;
            if (section_part(s->kind) == TM_DB_PART_STATIC) {
                /* the moving hint's part is sound and may be read */
                assert_int_equal(tm_db_verify(&db, TM_DB_PART_MOTION), TM_DB_OK);
                assert_true(tm_db_verified(&db, TM_DB_PART_MOTION));
            }
            int steps = 0;
            while (e == TM_DB_OK && !tm_db_verify_done(&db)) {
                assert_false(tm_db_verified(&db, TM_DB_PART_STATIC));
                section_reads_empty(&db, s);
                e = tm_db_verify_step(&db, 50000);
                steps++;
            }
            assert_int_equal(e, TM_DB_ERR_SECTION_CRC);
            const char *m = tm_db_message(&db);
            char want[64];
            snprintf(want, sizeof want, "section %u (%s) is damaged", i, tm_db_section_name(s->kind));
            assert_non_null(strstr(m, g_bad));
            assert_non_null(strstr(m, want));
            assert_int_equal(m[strlen(m) - 1], '.');
            assert_null(strchr(m, '\n'));
            assert_null(strstr(m, ". "));   /* one sentence */
            /* refused: nothing reads as verified any more, steps change nothing */
            assert_false(tm_db_verified(&db, TM_DB_PART_MOTION));
            assert_false(tm_db_verified(&db, TM_DB_PART_STATIC));
            assert_int_equal(tm_db_verify_step(&db, 50000), TM_DB_ERR_SECTION_CRC);
            tm_db_close(&db);
            tried++;
        }
    }
    free(c);
    print_message("%d flips in %d sections: each refused before its section was read\n", tried, sections);
    assert_true(sections >= TM_MINHASH_N + 5);   /* all but the empty views and clip sections */
}

static void test_stepped_equals_eager(void **state)
{
    tm_db_t eager, lazy;
    assert_int_equal(tm_db_open(&eager, g_good, NULL), TM_DB_OK);
    assert_int_equal(tm_db_open_ex(&lazy, g_good, NULL, TM_DB_OPEN_LAZY | TM_DB_OPEN_CRC_ARMV8), TM_DB_OK);
    int steps = 0;
    while (!tm_db_verify_done(&lazy)) {
        /* an unverified part reads as empty: its header count is not
         * trusted (a damaged count would make a loop over it long) */
        assert_int_equal(tm_db_image_count(&lazy), lazy.images ? tm_db_image_count(&eager) : 0);
        assert_int_equal(tm_db_clip_count(&lazy), lazy.clips ? tm_db_clip_count(&eager) : 0);
        if (steps == 0) assert_int_equal(tm_db_image_count(&lazy), 0);
        assert_int_equal(tm_db_verify_step(&lazy, 3000), TM_DB_OK);
        steps++;
    }
    assert_true(tm_db_image_count(&eager) > 0);
    assert_int_equal(tm_db_image_count(&lazy), tm_db_image_count(&eager));
    assert_int_equal(tm_db_clip_count(&lazy), tm_db_clip_count(&eager));
    assert_true(steps > 20);
    assert_true(tm_db_verified(&lazy, TM_DB_PART_ALL));
    assert_true(lazy.verify.units > 0);
    assert_int_equal(lazy.patch_total, eager.patch_total);
    assert_int_equal((const uint8_t *)lazy.patch_keys - lazy.map, (const uint8_t *)eager.patch_keys - eager.map);
    assert_int_equal(lazy.patch_pos - lazy.map, eager.patch_pos - eager.map);
    assert_int_equal(lazy.edge_dict_count, eager.edge_dict_count);
    for (int t = 0; t < TM_MINHASH_N; t++) {
        const tm_db_table_t *a = &eager.tables[t], *b = &lazy.tables[t];
        assert_int_equal(a->key_count, b->key_count);
        assert_int_equal(a->posting_count, b->posting_count);
        for (uint32_t k = 0; k < a->key_count; k += 7) {
            static uint32_t pa[1 << 20], pb[1 << 20];
            uint32_t na = tm_db_lookup_postings(&eager, t, a->keys[k], pa, 1 << 20);
            uint32_t nb = tm_db_lookup_postings(&lazy, t, a->keys[k], pb, 1 << 20);
            assert_int_equal(na, nb);
            assert_true(na > 0 && na <= 1 << 20);
            assert_memory_equal(pa, pb, (size_t)na * 4);
        }
    }
    print_message("checked in %d steps of 3000 units (%llu units in all)\n", steps,
                  (unsigned long long)lazy.verify.units);
    tm_db_close(&eager);
    tm_db_close(&lazy);
}

static tm_app_t g_app;

static void station_run(const char *db, int ticks)
{
    char err[1024];
    tm_app_config_t cfg = { .width = 1280, .height = 800, .db_path = db };
    tm_rect_t rects[TM_MAX_DIRTY];
    tm_app_init(&g_app, &cfg, err, sizeof err);
    assert_true(g_app.db_ok);          /* header and table are sound */
    assert_true(g_app.db_checking);
    assert_false(g_app.hint.ready);    /* not before its sections are checked */
    tm_app_render(&g_app, rects, TM_MAX_DIRTY);
    for (int k = 0; k < ticks && g_app.db_checking; k++) {
        tm_app_tick(&g_app, 100 + 16 * (uint32_t)k);
        tm_app_render(&g_app, rects, TM_MAX_DIRTY);
    }
    assert_false(g_app.db_checking);
}

static void test_station_turns_hints_off_when_checks_find_damage(void **state)
{
    /* the last byte of the patch sketches, the last section checked */
    const tm_db_header_t *h = (const tm_db_header_t *)g_bytes;
    const tm_db_section_t *tab = (const tm_db_section_t *)(g_bytes + TM_DB_HEADER_SIZE);
    uint8_t *c = malloc(g_size);
    memcpy(c, g_bytes, g_size);
    for (uint32_t i = 0; i < h->section_count; i++)
        if (tab[i].kind == TM_DB_SEC_PATCHES) c[tab[i].offset + tab[i].size - 1] ^= 1;
    tm_test_file_write(g_bad, c, g_size);
    free(c);
    station_run(g_bad, 10000);
    assert_false(g_app.db_ok);
    assert_false(g_app.hint.ready);
    assert_non_null(strstr(g_app.msg.text, "damaged.tmdb has a section checksum mismatch"));
    assert_non_null(strstr(g_app.msg.no_db, "Hints are off"));
    print_message("refused after %u idle slices: %s\n", g_app.db_slices, g_app.msg.text);
    /* it runs on: a stroke, a tick, a frame */
    tm_event_t ev = { .type = TM_EV_KEY, .key = TM_KEY_DUP_FRAME };
    tm_app_event(&g_app, &ev);
    tm_app_tick(&g_app, 100000);
    tm_rect_t rects[TM_MAX_DIRTY];
    tm_app_render(&g_app, rects, TM_MAX_DIRTY);
    assert_int_equal(tm_doc_frame_count(&g_app.doc), 2);
    /* the sound file: the static hint comes on once its part is checked */
    station_run(g_good, 10000);
    assert_true(g_app.db_ok);
    assert_true(g_app.hint.ready);
    print_message("the sound file: hints on after %u idle slices\n", g_app.db_slices);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_armv8_agrees_with_zlib),
        cmocka_unit_test(test_flip_in_unverified_section_refused_before_use),
        cmocka_unit_test(test_stepped_equals_eager),
        cmocka_unit_test(test_station_turns_hints_off_when_checks_find_damage),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
