/* test_kill_during_save.c — the station killed in the middle of a save
 * loses nothing that was saved before (session.h's atomic replace).
 *
 * A child process grows a document step by step (strokes of more and more
 * samples, a new frame every few steps) and saves it after every step.
 * Its fs ops table kills the child with SIGKILL at a chosen point, swept
 * deterministically: after N bytes written in total (a sweep over every
 * part of every save, and the bytes around each save's end), and before
 * the M-th system call (every call: open, write, fsync, close, rename, the
 * folder's open and fsync).  After each kill the parent loads the path:
 * the load succeeds (or finds no file, before the first save completed)
 * and yields exactly the last document whose save had completed — never a
 * partial one — and never opens the "<path>.tmp" leftover; a new save over
 * the leftover succeeds and removes it.
 *
 * SIGKILL is a process death, not a power cut: the kernel keeps what
 * write() handed it, so this tests the write-to-temporary-then-rename
 * protocol, not fsync's durability (test_session.c fails fsync itself).
 * POSIX fork/waitpid; uses the real file system under $TMPDIR. */
#include "tm_test.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include "doc/doc.h"
#include "doc/session.h"

#define STEPS 10                    /* saves the child makes */

static tm_doc_t doc, loaded;
static tm_session_scratch_t sc;
static char path[600], tmp_path[620];

/* ---- the growing document ----------------------------------------------------- */
/* Step k (1-based): every fourth step opens a new frame, then one stroke of
 * 20 + 40·k samples, a spiral so that no samples merge. */
static void grow(tm_doc_t *d, int k)
{
    if (k % 4 == 0) assert_int_equal(tm_doc_frame_add(d), TM_DOC_OK);
    int n = 20 + 40 * k;
    float cx = 100 + 37.0f * (float)k, cy = 300;
    tm_sample_t s = { cx, cy, 0.5f, 0 };
    assert_int_equal(tm_doc_draw_begin(d, s, 4.0f), TM_DOC_OK);
    for (int i = 1; i < n; i++) {
        float a = (float)i * 0.11f, r = 5 + (float)i * 0.45f;
        tm_sample_t p = { cx + r * cosf(a), cy + r * sinf(a), 0.2f + 0.7f * (float)(i % 10) / 10, (uint32_t)(i * 5) };
        int added;
        assert_int_equal(tm_doc_draw_add(d, p, &added), TM_DOC_OK);
    }
    tm_stroke_id_t id;
    assert_int_equal(tm_doc_draw_end(d, &id), TM_DOC_OK);
    assert_true(id != 0);
}

/* What a save keeps of a document, as one number. */
static uint32_t digest(const tm_doc_t *d)
{
    uint32_t c = (uint32_t)crc32(0, NULL, 0);
    c = (uint32_t)crc32(c, (const Bytef *)&d->n_frames, sizeof d->n_frames);
    c = (uint32_t)crc32(c, (const Bytef *)&d->cur, sizeof d->cur);
    for (uint32_t f = 0; f < d->n_frames; f++) {
        const tm_frame_t *fr = tm_doc_frame_at_c(d, f);
        c = (uint32_t)crc32(c, (const Bytef *)&fr->n, sizeof fr->n);
        for (uint32_t i = 0; i < fr->n; i++) {
            const tm_stroke_t *s = tm_doc_stroke_c(d, fr->strokes[i]);
            assert_non_null(s);
            c = (uint32_t)crc32(c, (const Bytef *)&s->n_samples, sizeof s->n_samples);
            c = (uint32_t)crc32(c, (const Bytef *)tm_doc_stroke_samples(d, s), s->n_samples * sizeof(tm_sample_t));
            c = (uint32_t)crc32(c, (const Bytef *)&s->n_curve, sizeof s->n_curve);
            c = (uint32_t)crc32(c, (const Bytef *)tm_doc_stroke_curve(d, s), s->n_curve * sizeof(tm_vec2_t));
            c = (uint32_t)crc32(c, (const Bytef *)&s->width, sizeof s->width);
        }
    }
    return c;
}

/* ---- ops that die at a chosen point ---------------------------------------------- */
static long kill_after_bytes = -1;  /* SIGKILL once this many bytes are written */
static long kill_at_call = -1;      /* SIGKILL instead of making call number M */
static long bytes_written, calls;
static long rename_calls[STEPS + 1], n_renames;   /* the log of a dry run */

static void call_point(void)
{
    if (kill_at_call >= 0 && calls == kill_at_call) raise(SIGKILL);
    calls++;
}

static int k_open(const char *p, int f, int m) { call_point(); return open(p, f, m); }
static ssize_t k_write(int fd, const void *b, size_t n)
{
    call_point();
    if (kill_after_bytes >= 0 && bytes_written + (long)n >= kill_after_bytes) {
        size_t part = (size_t)(kill_after_bytes - bytes_written);
        /* the bytes before the kill reach the file, as they would */
        if (part && write(fd, b, part) != (ssize_t)part) _exit(3);
        raise(SIGKILL);
    }
    ssize_t k = write(fd, b, n);
    if (k > 0) bytes_written += k;
    return k;
}
/* A kill is a process death, which fsync does not guard against: skipping
 * the real fsync keeps 300 kills fast and changes nothing tested here. */
static int k_fsync(int fd) { (void)fd; call_point(); return 0; }
static int no_fsync(int fd) { (void)fd; return 0; }
static int k_close(int fd) { call_point(); return close(fd); }
static int k_rename(const char *a, const char *b)
{
    if (n_renames <= STEPS) rename_calls[n_renames++] = calls;   /* before call_point counts it */
    call_point();
    return rename(a, b);
}
static int k_unlink(const char *p) { call_point(); return unlink(p); }
static const tm_fs_ops_t killing = { k_open, read, k_write, k_fsync, k_close, k_rename, k_unlink, NULL, NULL };

/* The parent's loads: the temporary file must never be opened. */
static int l_open(const char *p, int f, int m)
{
    size_t n = strlen(p);
    if (n > 4 && !strcmp(p + n - 4, ".tmp")) fail_msg("the load opened the temporary file %s", p);
    return open(p, f, m);
}
static const tm_fs_ops_t loading = { l_open, read, write, fsync, close, NULL, NULL, NULL, NULL };
static int p_open(const char *p, int f, int m) { return open(p, f, m); }
static int p_rename(const char *a, const char *b) { return rename(a, b); }
/* the restarted station's save (no fsync, as above) */
static const tm_fs_ops_t restarted = { p_open, read, write, no_fsync, close, p_rename, unlink, NULL, NULL };

static long save_end[STEPS + 1];    /* bytes written in total when save k ended */
static uint32_t want[STEPS + 1];    /* digest of the document of save k (0: none) */

static void clean(void)
{
    unlink(path);
    unlink(tmp_path);
}

/* The child's whole life: grow and save STEPS times. */
static void child_run(void)
{
    char err[400];
    tm_doc_init(&doc);
    for (int k = 1; k <= STEPS; k++) {
        grow(&doc, k);
        if (tm_session_save(path, &doc, &killing, &sc, err, sizeof err) != TM_SESSION_OK) _exit(2);
    }
    _exit(0);
}

/* Kills a child at one point and checks what the parent finds. */
static void kill_and_check(long after_bytes, long at_call, int expect)
{
    clean();
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        kill_after_bytes = after_bytes;
        kill_at_call = at_call;
        bytes_written = calls = n_renames = 0;
        child_run();
    }
    int st;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    if (expect < STEPS && !(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL))
        fail_msg("the child was not killed (status %#x) at byte %ld / call %ld", st, after_bytes, at_call);
    if (expect == STEPS && !(WIFSIGNALED(st) || (WIFEXITED(st) && WEXITSTATUS(st) == 0)))
        fail_msg("the child failed (status %#x)", st);

    char err[400], why[256];
    tm_session_status_t ls = tm_session_load(path, &loaded, &loading, &sc, err, sizeof err);
    if (expect == 0) {
        if (ls != TM_SESSION_MISSING)
            fail_msg("killed before the first save ended (byte %ld, call %ld): load gave %d (%s)",
                     after_bytes, at_call, ls, err);
    } else {
        if (ls != TM_SESSION_OK)
            fail_msg("killed at byte %ld / call %ld: the last save (%d) does not load: %s", after_bytes, at_call,
                     expect, err);
        if (tm_doc_check(&loaded, why, sizeof why) != 0) fail_msg("loaded document inconsistent: %s", why);
        if (digest(&loaded) != want[expect])
            fail_msg("killed at byte %ld / call %ld: the loaded document is not save %d's", after_bytes, at_call,
                     expect);
    }
    /* The station starts again and saves over whatever the kill left. */
    if (expect > 0) {
        assert_int_equal(tm_session_save(path, &loaded, &restarted, &sc, err, sizeof err), TM_SESSION_OK);
        struct stat sb;
        if (stat(tmp_path, &sb) == 0) fail_msg("%s is still there after a save", tmp_path);
        assert_int_equal(tm_session_load(path, &loaded, &loading, &sc, err, sizeof err), TM_SESSION_OK);
        assert_int_equal(digest(&loaded), want[expect]);
    }
}

static void setup_paths(const char *tag)
{
    const char *dir = tm_test_tmpdir(tag);
    snprintf(path, sizeof path, "%s/session.tmsn", dir);
    snprintf(tmp_path, sizeof tmp_path, "%s.tmp", path);
}

/* A dry run in this process: byte counts and call numbers of every save. */
static void dry_run(void)
{
    char err[400];
    clean();
    kill_after_bytes = kill_at_call = -1;
    bytes_written = calls = n_renames = 0;
    tm_doc_init(&doc);
    want[0] = 0;
    save_end[0] = 0;
    for (int k = 1; k <= STEPS; k++) {
        grow(&doc, k);
        assert_int_equal(tm_session_save(path, &doc, &killing, &sc, err, sizeof err), TM_SESSION_OK);
        save_end[k] = bytes_written;
        want[k] = digest(&doc);
    }
    assert_int_equal(n_renames, STEPS);
}

static int expect_for(long n)
{
    int e = 0;
    for (int k = 1; k <= STEPS; k++)
        if (save_end[k] < n) e = k;
    return e;
}

static void test_kill_after_n_bytes(void **state)
{
    (void)state;
    setup_paths("kill-bytes");
    dry_run();
    long total = save_end[STEPS];
    int runs = 0;
    /* N bytes: the last complete save is the last k whose end came before N
     * (at exactly save_end[k] the bytes are all there but the rename is not). */
    for (long n = 1; n <= 64; n += 7) { kill_and_check(n, -1, expect_for(n)); runs++; }
    for (int i = 1; i <= 100; i++) {
        long n = 1 + (long)((double)total * i / 101.0);
        kill_and_check(n, -1, expect_for(n));
        runs++;
    }
    for (int k = 1; k <= STEPS; k++)
        for (int j = 0; j < 5; j++) {
            /* around the end of save k, and inside the next one's header */
            static const long around[5] = { -1, 0, 1, 16, 33 };
            long n = save_end[k] + around[j];
            if (n < 1) continue;
            kill_and_check(n, -1, expect_for(n));
            runs++;
        }
    kill_and_check(total + 1, -1, STEPS);   /* never killed: all saves done */
    printf("kill: %d kills over %ld bytes of %d saves; every load gave the last complete save\n", runs + 1, total,
           STEPS);
    clean();
}

static void test_kill_before_each_call(void **state)
{
    (void)state;
    setup_paths("kill-calls");
    dry_run();
    long total_calls = calls;
    for (long m = 0; m <= total_calls; m++) {
        int expect = 0;
        for (int k = 0; k < STEPS; k++)
            if (rename_calls[k] < m) expect = k + 1;   /* rename k ran before the kill */
        kill_and_check(-1, m, expect);
    }
    printf("kill: before each of %ld system calls of %d saves; nothing saved was lost\n", total_calls, STEPS);
    clean();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kill_after_n_bytes),
        cmocka_unit_test(test_kill_before_each_call),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
