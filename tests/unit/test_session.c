/* test_session.c — the session file: round trip, shared strokes, every
 * kind of damage refused with a sentence, failing system calls that leave
 * the last good file in place, a newer format refused, a copy the reader
 * would refuse never replacing the old file, a cut file called cut short,
 * and skeleton joints out of range saved so that they load. */
#include "tm_test.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "doc/doc.h"
#include "doc/session.h"
#include <zlib.h>

static tm_doc_t doc, doc2;
static tm_session_scratch_t sc;
static char path[600];

static void draw(tm_doc_t *d, float x0, float y0, int n, float p)
{
    tm_sample_t s = { x0, y0, p, 100 };
    tm_doc_draw_begin(d, s, TM_INK_WIDTH);
    for (int i = 1; i < n; i++) {
        tm_sample_t q = { x0 + (float)i * 2.0f, y0 + (float)(i % 7), p, 100 + (uint32_t)i * 5 };
        int added;
        tm_doc_draw_add(d, q, &added);
    }
    tm_stroke_id_t id;
    tm_doc_draw_end(d, &id);
}

static void make_doc(void)
{
    tm_doc_init(&doc);
    draw(&doc, 10, 10, 50, 0.3f);
    draw(&doc, 20, 100, 80, 0.8f);
    tm_doc_frame_duplicate(&doc);
    draw(&doc, 200, 200, 30, 1.0f);
    tm_doc_frame_add(&doc);
    tm_doc_frame_goto(&doc, 1);
    doc.fps = 8;
}

static int setup(void **st)
{
    (void)st;
    snprintf(path, sizeof path, "%s/s.tmsn", tm_test_tmpdir("session"));
    make_doc();
    return 0;
}

static void assert_docs_equal(const tm_doc_t *a, const tm_doc_t *b)
{
    assert_int_equal(a->n_frames, b->n_frames);
    assert_int_equal(a->cur, b->cur);
    assert_int_equal(a->fps, b->fps);
    for (uint32_t f = 0; f < a->n_frames; f++) {
        const tm_frame_t *fa = tm_doc_frame_at_c(a, f), *fb = tm_doc_frame_at_c(b, f);
        assert_int_equal(fa->n, fb->n);
        for (uint32_t i = 0; i < fa->n; i++) {
            const tm_stroke_t *sa = tm_doc_stroke_c(a, fa->strokes[i]), *sb = tm_doc_stroke_c(b, fb->strokes[i]);
            assert_int_equal(sa->n_samples, sb->n_samples);
            assert_int_equal(sa->n_curve, sb->n_curve);
            assert_float_equal(sa->width, sb->width, 0);
            assert_memory_equal(tm_doc_stroke_samples(a, sa), tm_doc_stroke_samples(b, sb),
                                sa->n_samples * sizeof(tm_sample_t));
            assert_memory_equal(tm_doc_stroke_curve(a, sa), tm_doc_stroke_curve(b, sb),
                                sa->n_curve * sizeof(tm_vec2_t));
        }
    }
}

static void test_round_trip(void **st)
{
    (void)st;
    char err[512];
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(tm_session_load(path, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    assert_docs_equal(&doc, &doc2);
    /* frames 0 and 1 share their first two strokes in memory; the file keeps
     * the sharing, so the loaded document shares them too */
    assert_int_equal(tm_doc_frame_at(&doc2, 0)->strokes[1], tm_doc_frame_at(&doc2, 1)->strokes[1]);
    /* saving the loaded document gives the same bytes */
    char path2[620];
    snprintf(path2, sizeof path2, "%s.2", path);
    assert_int_equal(tm_session_save(path2, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s'", path, path2);
    assert_int_equal(system(cmd), 0);
    char why[200];
    assert_int_equal(tm_doc_check(&doc2, why, sizeof why), 0);
}

static void test_missing_is_fresh_start(void **st)
{
    (void)st;
    char err[512];
    assert_int_equal(tm_session_load("/nonexistent/dir/x.tmsn", &doc2, &tm_fs_posix, &sc, err, sizeof err),
                     TM_SESSION_MISSING);
    assert_string_equal(err, "");
    assert_int_equal(tm_doc_frame_count(&doc2), 1);
}

static long file_bytes(const char *p, uint8_t *buf, long max)
{
    FILE *f = fopen(p, "rb");
    long n = (long)fread(buf, 1, (size_t)max, f);
    fclose(f);
    return n;
}

static void put_bytes(const char *p, const uint8_t *buf, long n)
{
    FILE *f = fopen(p, "wb");
    fwrite(buf, 1, (size_t)n, f);
    fclose(f);
}

static void test_corruption_sweep(void **st)
{
    (void)st;
    static uint8_t good[1 << 16], bad[1 << 16];
    char err[512], bpath[620];
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    long n = file_bytes(path, good, sizeof good);
    assert_true(n > 100 && n < (long)sizeof good);
    snprintf(bpath, sizeof bpath, "%s.bad", path);
    int refused = 0, tried = 0;
    /* every truncation */
    for (long cut = 0; cut < n; cut += (cut < 64 ? 1 : 7)) {
        put_bytes(bpath, good, cut);
        tm_session_status_t s = tm_session_load(bpath, &doc2, &tm_fs_posix, &sc, err, sizeof err);
        tried++;
        if (s != TM_SESSION_OK && strstr(err, bpath) && strlen(err) < 300 && !strchr(err, '\n')) refused++;
        assert_int_equal(tm_doc_frame_count(&doc2), 1);   /* left empty */
    }
    /* one flipped bit anywhere */
    for (long i = 0; i < n; i += 3) {
        memcpy(bad, good, (size_t)n);
        bad[i] ^= (uint8_t)(1u << (i % 8));
        put_bytes(bpath, bad, n);
        tm_session_status_t s = tm_session_load(bpath, &doc2, &tm_fs_posix, &sc, err, sizeof err);
        tried++;
        if (s != TM_SESSION_OK && strstr(err, bpath)) refused++;
    }
    /* trailing garbage */
    memcpy(bad, good, (size_t)n);
    bad[n] = 'x';
    put_bytes(bpath, bad, n + 1);
    tried++;
    if (tm_session_load(bpath, &doc2, &tm_fs_posix, &sc, err, sizeof err) == TM_SESSION_CORRUPT) refused++;
    assert_int_equal(refused, tried);
}

static void test_newer_version_refused(void **st)
{
    (void)st;
    static uint8_t b[1 << 16];
    char err[512];
    tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err);
    long n = file_bytes(path, b, sizeof b);
    b[8] = TM_SESSION_VERSION + 1;   /* a version from the future ... */
    uLong crc = crc32(0, b, 28);
    b[28] = (uint8_t)crc; b[29] = (uint8_t)(crc >> 8); b[30] = (uint8_t)(crc >> 16); b[31] = (uint8_t)(crc >> 24);
    put_bytes(path, b, n);
    assert_int_equal(tm_session_load(path, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_VERSION_NEWER);
    assert_non_null(strstr(err, "newer"));
}

/* Format 1 files (no skeletons) still load: the fuzz seeds are format 1. */
static void test_version_1_still_reads(void **st)
{
    (void)st;
    char err[512];
    static uint8_t b[4096];
    FILE *f = fopen("tests/fuzz/corpus/session/two-frames.tmsn", "rb");
    assert_non_null(f);
    size_t n = fread(b, 1, sizeof b, f);
    fclose(f);
    assert_true(n > 32);
    assert_int_equal(b[8], 1);
    assert_int_equal(tm_session_load("tests/fuzz/corpus/session/two-frames.tmsn", &doc2, &tm_fs_posix, &sc, err,
                                     sizeof err), TM_SESSION_OK);
    assert_int_equal(tm_doc_frame_count(&doc2), 2);
    assert_int_equal(sc.skel.has[0], 0);
}

static void test_skeletons_round_trip(void **st)
{
    (void)st;
    char err[512];
    memset(&sc.skel, 0, sizeof sc.skel);
    sc.skel.has[1] = 1;
    sc.skel.placed[1] = 0xffff;
    for (int j = 0; j < TM_SESSION_JOINTS; j++) {
        sc.skel.joints[1][j][0] = 100.0f + (float)j;
        sc.skel.joints[1][j][1] = 200.5f - (float)j;
    }
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    memset(&sc.skel, 0, sizeof sc.skel);
    assert_int_equal(tm_session_load(path, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(sc.skel.has[0], 0);
    assert_int_equal(sc.skel.has[1], 1);
    assert_int_equal(sc.skel.placed[1], 0xffff);
    assert_float_equal(sc.skel.joints[1][15][1], 185.5f, 0);
    memset(&sc.skel, 0, sizeof sc.skel);
}

static void test_quarantine_keeps_file(void **st)
{
    (void)st;
    char moved[700], moved2[700];
    put_bytes(path, (const uint8_t *)"junk", 4);
    assert_int_equal(tm_session_quarantine(path, &tm_fs_posix, moved, sizeof moved), 0);
    put_bytes(path, (const uint8_t *)"junk2", 5);
    assert_int_equal(tm_session_quarantine(path, &tm_fs_posix, moved2, sizeof moved2), 0);
    assert_string_not_equal(moved, moved2);
    assert_int_equal(access(moved, F_OK), 0);
    assert_int_equal(access(moved2, F_OK), 0);
}

/* ---- fault injection: each system call of a save can fail ------------------ */
static int fail_call = -1, fail_errno, calls;
static int maybe_fail(int which)
{
    calls++;
    if (which == fail_call) { errno = fail_errno; return 1; }
    return 0;
}
enum { C_OPEN, C_WRITE, C_FSYNC, C_CLOSE, C_RENAME };
static int f_open(const char *p, int fl, int m) { return maybe_fail(C_OPEN) && (fl & O_WRONLY) ? -1 : open(p, fl, m); }
static ssize_t f_write(int fd, const void *b, size_t n)
{
    /* a short write first, then the failure: the writer must notice both */
    if (fail_call == C_WRITE && n > 10) return write(fd, b, 10);
    return maybe_fail(C_WRITE) ? -1 : write(fd, b, n);
}
static int f_fsync(int fd) { return maybe_fail(C_FSYNC) ? -1 : fsync(fd); }
static int f_close(int fd) { int r = close(fd); return maybe_fail(C_CLOSE) ? -1 : r; }
static int f_rename(const char *a, const char *b) { return maybe_fail(C_RENAME) ? -1 : rename(a, b); }
static const tm_fs_ops_t faulty = { f_open, read, f_write, f_fsync, f_close, f_rename, unlink, NULL, NULL };

static void test_failed_save_keeps_old_file(void **st)
{
    (void)st;
    char err[512];
    static uint8_t before[1 << 16], after[1 << 16];
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    long n0 = file_bytes(path, before, sizeof before);
    draw(&doc, 300, 300, 40, 0.5f);   /* a change that the failing saves try to write */
    const int which[] = { C_OPEN, C_WRITE, C_FSYNC, C_CLOSE, C_RENAME };
    const int codes[] = { EACCES, ENOSPC, EIO, EIO, EACCES };
    for (int k = 0; k < 5; k++) {
        fail_call = which[k];
        fail_errno = codes[k];
        tm_session_status_t s = tm_session_save(path, &doc, &faulty, &sc, err, sizeof err);
        fail_call = -1;
        assert_int_equal(s, TM_SESSION_WRITE_FAILED);
        assert_non_null(strstr(err, strerror(codes[k])));
        long n1 = file_bytes(path, after, sizeof after);
        assert_int_equal(n0, n1);
        assert_memory_equal(before, after, (size_t)n0);
        char tmp[700];
        snprintf(tmp, sizeof tmp, "%s.tmp", path);
        assert_int_not_equal(access(tmp, F_OK), 0);   /* no litter */
        assert_int_equal(tm_session_load(path, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    }
    /* and once the disk is back, the save goes through */
    assert_int_equal(tm_session_save(path, &doc, &faulty, &sc, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(tm_session_load(path, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    assert_docs_equal(&doc, &doc2);
}

/* The writer checks the new copy with the reader's rules before it replaces
 * the old file: what the reader would refuse is never saved over it. */
static void test_writer_refuses_what_reader_refuses(void **st)
{
    (void)st;
    char err[512];
    static uint8_t before[1 << 16], after[1 << 16];
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    long n0 = file_bytes(path, before, sizeof before);
    doc.fps = 500;
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_WRITE_FAILED);
    doc.fps = 8;
    char want[1500];
    snprintf(want, sizeof want, "Could not save the session to %s, because the new copy would not load back "
             "(The session file %s.tmp has impossible frame settings); the last saved copy is kept.", path, path);
    assert_string_equal(err, want);
    long n1 = file_bytes(path, after, sizeof after);
    assert_int_equal(n0, n1);
    assert_memory_equal(before, after, (size_t)n0);
    char tmp[700];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    assert_int_not_equal(access(tmp, F_OK), 0);
}

/* A file cut anywhere inside its strokes says so, not "bad sample". */
static void test_truncated_says_cut_short(void **st)
{
    (void)st;
    static uint8_t good[1 << 16];
    char err[512], want[700];
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    long n = file_bytes(path, good, sizeof good);
    snprintf(want, sizeof want, "The session file %s is cut short.", path);
    for (long cut = 32 + 16 + 20; cut < n; cut += 13) {
        put_bytes(path, good, cut);
        assert_int_equal(tm_session_load(path, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_CORRUPT);
        assert_string_equal(err, want);
    }
}

/* Skeleton joints the reader would refuse: a NaN joint's skeleton is left
 * out, a huge one is clamped onto the reader's range; both files load. */
static void test_skeleton_out_of_range_still_loads(void **st)
{
    (void)st;
    char err[512];
    memset(&sc.skel, 0, sizeof sc.skel);
    sc.skel.has[0] = sc.skel.has[1] = 1;
    sc.skel.placed[0] = sc.skel.placed[1] = 0xffff;
    sc.skel.joints[0][3][0] = 3e38f;
    sc.skel.joints[1][4][1] = NAN;
    assert_int_equal(tm_session_save(path, &doc, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    memset(&sc.skel, 0, sizeof sc.skel);
    assert_int_equal(tm_session_load(path, &doc2, &tm_fs_posix, &sc, err, sizeof err), TM_SESSION_OK);
    assert_int_equal(sc.skel.has[0], 1);
    assert_int_equal(sc.skel.has[1], 0);
    assert_true(sc.skel.joints[0][3][0] == TM_DOC_SIZE * 16.0f);
    memset(&sc.skel, 0, sizeof sc.skel);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_round_trip, setup),
        cmocka_unit_test_setup(test_missing_is_fresh_start, setup),
        cmocka_unit_test_setup(test_corruption_sweep, setup),
        cmocka_unit_test_setup(test_newer_version_refused, setup),
        cmocka_unit_test_setup(test_quarantine_keeps_file, setup),
        cmocka_unit_test_setup(test_version_1_still_reads, setup),
        cmocka_unit_test_setup(test_skeletons_round_trip, setup),
        cmocka_unit_test_setup(test_failed_save_keeps_old_file, setup),
        cmocka_unit_test_setup(test_writer_refuses_what_reader_refuses, setup),
        cmocka_unit_test_setup(test_truncated_says_cut_short, setup),
        cmocka_unit_test_setup(test_skeleton_out_of_range_still_loads, setup),
    };
    return cmocka_run_group_tests_name("session", tests, NULL, NULL);
}
